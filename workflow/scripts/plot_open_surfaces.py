"""plot_open_surfaces: the open-surface figure from the saved table and arrays
(drawing only)."""

import pandas as pd

from covder.core.io import load_npz
from covder.plots.open_surfaces import fig_open_surfaces
from covder.tools.provenance import log_to

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
fig_open_surfaces(pd.read_csv(sm.input.table), load_npz(sm.input.arrays), sm.output[0],
                  scan=sm.params.drawn)
log.info("wrote %s", sm.output[0])
