"""plot_invariance: the invariance figure (Section 5.1) from the saved table (drawing
only)."""

import pandas as pd

from covder.plots.invariance import fig_invariance
from covder.tools.provenance import log_to

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
fig_invariance(pd.read_csv(sm.input.table), sm.output[0])
log.info("wrote %s", sm.output[0])
