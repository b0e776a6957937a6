"""plot_fig02_geodesic_parallels: draw Figure 2 from the saved table and arrays only."""

import pandas as pd

from covder.core.io import load_npz
from covder.plots.transport import fig02_geodesic
from covder.tools.provenance import log_to

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
fig02_geodesic(pd.read_csv(sm.input.table), load_npz(sm.input.arrays), sm.output[0])
log.info("wrote %s", sm.output[0])
