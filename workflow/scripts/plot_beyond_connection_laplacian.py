"""plot_beyond_connection_laplacian: draw the connection-Laplacian figure from saved
results only."""

import pandas as pd

from covder.core.io import load_npz
from covder.plots.curvature import beyond_connection_laplacian
from covder.tools.provenance import log_to

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
beyond_connection_laplacian(pd.read_csv(sm.input.table), pd.read_csv(sm.input.smoothing),
                            load_npz(sm.input.arrays), sm.output[0])
log.info("wrote %s", sm.output[0])
