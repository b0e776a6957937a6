"""plot_beyond_viscosity: draw the viscous-flow figure from the saved tables and
vorticity snapshots only."""

import pandas as pd

from covder.core.io import load_npz
from covder.plots.fluids import fig_viscosity
from covder.tools.provenance import log_to

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
fig_viscosity(pd.read_csv(sm.input.frames), pd.read_csv(sm.input.rates),
              load_npz(sm.input.fields), sm.output[0])
log.info("wrote %s", sm.output[0])
