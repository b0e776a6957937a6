"""plot_fig05_killing: draw Figure 5 from the saved table and per-shape arrays only."""

import pandas as pd

from covder.core.io import load_npz
from covder.plots.design import fig05_killing
from covder.tools.provenance import log_to

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
arrays = {s: load_npz(p) for s, p in zip(sm.params.shapes, sm.input.arrays, strict=True)}
fig05_killing(pd.read_csv(sm.input.table), arrays, sm.output[0])
log.info("wrote %s", sm.output[0])
