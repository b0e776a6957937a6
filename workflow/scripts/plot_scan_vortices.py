"""plot_scan_vortices: Figure 15 (the counter-rotating pair) and Figure 16 (colliding
pairs, triangle) of one scan from the saved frames, summaries and fields only."""

import pandas as pd

from covder.core.io import load_npz
from covder.plots.fluids import fig_vortices
from covder.tools.provenance import log_to

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
for figure, titles in sm.params.panels.items():
    panels = [(title, pd.read_csv(sm.input[f"{run}_frames"]),
               pd.read_csv(sm.input[f"{run}_summary"]), load_npz(sm.input[f"{run}_fields"]))
              for run, title in titles.items()]
    fig_vortices(panels, sm.output[figure])
    log.info("wrote %s", sm.output[figure])
