"""plot_fig12_sphere: draw Figure 12 from the saved table and the densest level's
arrays only."""

import pandas as pd

from covder.core.io import load_npz
from covder.plots.design import fig12_sphere
from covder.tools.provenance import log_to

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
fig12_sphere(pd.read_csv(sm.input.table), load_npz(sm.input.arrays), sm.output[0],
             peers=tuple(sm.params.peers))
log.info("wrote %s", sm.output[0])
