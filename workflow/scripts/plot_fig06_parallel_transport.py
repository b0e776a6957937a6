"""plot_fig06_parallel_transport: draw Figure 6 from the saved table and arrays only."""

import pandas as pd

from covder.core.io import load_npz
from covder.plots.transport import fig06_transport
from covder.tools.provenance import log_to

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
fig06_transport(pd.read_csv(sm.input.table), load_npz(sm.input.arrays), sm.output[0])
log.info("wrote %s", sm.output[0])
