"""plot_scan_open_surface: the open-surface panels of one open scan from its saved
table and arrays only (covder.plots.open_surfaces)."""

import pandas as pd

from covder.core.io import load_npz
from covder.plots.open_surfaces import fig_open_surfaces
from covder.tools.provenance import log_to

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
fig_open_surfaces(pd.read_csv(sm.input.table), load_npz(sm.input.arrays), sm.output[0],
                  scan=sm.wildcards.scan)
log.info("wrote %s", sm.output[0])
