"""plot_fig09_oloid: draw Figure 9 from the saved table and arrays only."""

import pandas as pd

from covder.core.io import load_npz
from covder.plots.design import fig09_oloid
from covder.tools.provenance import log_to

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
fig09_oloid(pd.read_csv(sm.input.table), load_npz(sm.input.arrays), sm.output[0],
            field=f"as_gradient_{sm.params.field_smoothness:g}",
            constant_norm=f"constant_norm_{sm.params.norm_weight:g}")
log.info("wrote %s", sm.output[0])
