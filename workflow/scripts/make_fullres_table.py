"""make_fullres_table: join the per-level full-resolution rows and the basis row into
results/tables/fullres_transport.csv and fit the angle-error slopes over the levels
(results/tables/fullres_slopes.csv), each with provenance."""

import pandas as pd

from covder.experiments.fullres import fullres_table
from covder.tools.provenance import log_to, write_table

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
parts = [pd.read_csv(p) for p in [*sm.input.levels, sm.input.basis]]
table, slopes = fullres_table(parts)
log.info("%s\n%s", table.to_string(), slopes.to_string())
for df, path in ((table, sm.output.table), (slopes, sm.output.slopes)):
    write_table(df, path, config=sm.config, inputs=sm.input)
