"""plot_fig14_torus_pair / plot_fig15_scan_pair / plot_fig16_structures: vortex figures
from the saved tables and fields only (one row per experiment)."""

import pandas as pd

from covder.fluid_plots import fig_vortices
from covder.io import load_npz
from covder.provenance import log_to

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
panels = [(title, pd.read_csv(fr), pd.read_csv(su), load_npz(fi)) for title, fr, su, fi in
          zip(sm.params.titles, sm.input.frames, sm.input.summary, sm.input.fields,
              strict=True)]
fig_vortices(panels, sm.output[0])
log.info("wrote %s", sm.output[0])
