"""make_fluid_steady_table: the per-level steady-state residuals stacked into one table,
with the log-log slopes of the residual against h per (field, degree, curl, Poisson
solve, N_f); both with provenance sidecars."""

import pandas as pd

from covder.experiments.convergence import fit_slopes
from covder.tools.provenance import log_to, write_table

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
by = list(sm.params.by)
table = pd.concat([pd.read_csv(p) for p in sm.input.rows], ignore_index=True)
table = table.sort_values([*by, "level"], ignore_index=True)
slopes = fit_slopes(table, by, y=sm.params.y)
for df, path in ((table, sm.output.table), (slopes, sm.output.slopes)):
    log.info("%s:\n%s", path, df.head(40).to_string())
    write_table(df, path, config=sm.config, inputs=list(sm.input))
