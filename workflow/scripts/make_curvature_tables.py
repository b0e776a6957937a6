"""make_curvature_tables: stack the per-mesh curvature rows, fit the log-log slope of
each shape and method, write both tables with provenance sidecars."""

import pandas as pd

from covder.experiments.curvature import curvature_slopes
from covder.tools.provenance import log_to, write_table

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
table = pd.concat([pd.read_csv(p) for p in sm.input.rows], ignore_index=True)
slopes = curvature_slopes(table)
log.info("convergence:\n%s\nslopes:\n%s", table.to_string(), slopes.to_string())
for df, path in ((table, sm.output.table), (slopes, sm.output.slopes)):
    write_table(df, path, config=sm.config, inputs=sm.input.rows)
