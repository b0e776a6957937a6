"""plot_fluid_steady_states: the steady-state residual table as a figure (drawing only)."""

import pandas as pd

from covder.plots.fluids import fig_steady_states
from covder.tools.provenance import log_to

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
table = pd.read_csv(sm.input.table)
# the library's rotated gradients: the first variant of the table (fluids.steady.curls)
fig_steady_states(table[table["curl"] == table["curl"].iloc[0]], sm.output[0])
log.info("wrote %s", sm.output[0])
