"""plot_fig14_16_vortices: Figures 14, 15 and 16 from the saved tables and fields only,
one panel per vortex experiment (params.panels: figure -> {run: title})."""

import pandas as pd

from covder.core.io import load_npz
from covder.plots.fluids import fig_vortices
from covder.tools.provenance import log_to

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
index = {run: i for i, run in enumerate(sm.params.runs)}  # the order of the inputs
for figure, titles in sm.params.panels.items():
    panels = [(title, pd.read_csv(sm.input.frames[index[run]]),
               pd.read_csv(sm.input.summary[index[run]]), load_npz(sm.input.fields[index[run]]))
              for run, title in titles.items()]
    fig_vortices(panels, sm.output[figure])
    log.info("wrote %s", sm.output[figure])
