"""plot_fig13_periodic: draw Figure 13 from the saved tables and fields only."""

import pandas as pd

from covder.core.io import load_npz
from covder.plots.fluids import fig13_periodic
from covder.tools.provenance import log_to

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
fig13_periodic(pd.read_csv(sm.input.frames), pd.read_csv(sm.input.summary),
               load_npz(sm.input.fields), sm.output[0])
log.info("wrote %s", sm.output[0])
