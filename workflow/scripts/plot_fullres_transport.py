"""plot_fullres_transport: draw the full-resolution transport figure from the saved
tables and arrays only."""

import pandas as pd

from covder.core.io import load_npz
from covder.plots.fullres import fullres_transport_figure
from covder.tools.provenance import log_to

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
fullres_transport_figure(pd.read_csv(sm.input.table), load_npz(sm.input.arrays),
                         pd.read_csv(sm.input.singular), load_npz(sm.input.singular_arrays),
                         sm.output[0])
log.info("wrote %s", sm.output[0])
