"""plot_fig03_sphere_convergence: draw Figure 3 from the saved table and fields only."""

import pandas as pd

from covder.core.io import load_npz
from covder.plots.base import fig03
from covder.tools.provenance import log_to

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
fields = load_npz(sm.input.fields)
fig03(pd.read_csv(sm.input.table), fields, sm.output[0], slopes=pd.read_csv(sm.input.slopes),
      n_scalar=int(fields["n_scalar"]))
log.info("wrote %s", sm.output[0])
