"""plot_beyond_shape_operator: draw the shape-operator figure from saved results only."""

import pandas as pd

from covder.core.io import load_npz
from covder.plots.curvature import beyond_shape_operator
from covder.tools.provenance import log_to

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
beyond_shape_operator(pd.read_csv(sm.input.table), pd.read_csv(sm.input.slopes),
                      load_npz(sm.input.arrays), sm.output[0])
log.info("wrote %s", sm.output[0])
