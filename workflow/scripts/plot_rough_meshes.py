"""plot_rough_meshes: the rough-mesh figure from the saved table and arrays (drawing
only)."""

import pandas as pd

from covder.core.io import load_npz
from covder.plots.rough import fig_rough_meshes
from covder.tools.provenance import log_to

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
fig_rough_meshes(pd.read_csv(sm.input.table), load_npz(sm.input.arrays), sm.output[0],
                 mesh_name=sm.params.drawn)
log.info("wrote %s", sm.output[0])
