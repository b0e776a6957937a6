"""make_curvature_tables: stack the per-mesh curvature rows, fit the log-log slope of
each shape and method, write both tables with provenance sidecars."""

import pandas as pd

from covder.curvature import curvature_slopes
from covder.io import atomic_path
from covder.provenance import log_to, write_provenance

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
table = pd.concat([pd.read_csv(p) for p in sm.input.rows], ignore_index=True)
slopes = curvature_slopes(table)
log.info("convergence:\n%s\nslopes:\n%s", table.to_string(), slopes.to_string())
for df, path in ((table, sm.output.table), (slopes, sm.output.slopes)):
    with atomic_path(path) as tmp:
        df.to_csv(tmp, index=False)
    write_provenance(path, config=sm.config, inputs=sm.input.rows)
