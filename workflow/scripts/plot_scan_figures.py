"""plot_scan_figures: Figures 5, 7, 10 and 11 of one scan from its saved tables and
arrays only, by the figures' own drawing functions."""

import pandas as pd

from covder.core.io import load_npz
from covder.plots.design import fig05_killing, fig10_symmetry, fig11_smoothest
from covder.plots.transport import fig07_irregular
from covder.tools.provenance import log_to

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
i, o, name = sm.input, sm.output, sm.wildcards.scan
fig05_killing(pd.read_csv(i.fig05_table), {name: load_npz(i.fig05_arrays)}, o.fig05)
fig11_smoothest(pd.read_csv(i.fig11_table), {name: load_npz(i.fig11_arrays)}, o.fig11)
fig10_symmetry(pd.read_csv(i.fig10_table), load_npz(i.fig10_arrays), o.fig10, shape=name)
fig07_irregular(pd.read_csv(i.fig07_table), load_npz(i.fig07_arrays), o.fig07)
log.info("wrote %s", list(o))
