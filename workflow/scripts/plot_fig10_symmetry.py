"""plot_fig10_symmetry: draw Figure 10 from the saved table and arrays only."""

import pandas as pd

from covder.core.io import load_npz
from covder.plots.design import fig10_symmetry
from covder.tools.provenance import log_to

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
fig10_symmetry(pd.read_csv(sm.input.table), load_npz(sm.input.arrays), sm.output[0],
               shape=sm.params.shape)
log.info("wrote %s", sm.output[0])
