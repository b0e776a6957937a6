"""make_fig03_table / make_fig04_table: stack the per-level rows, fit the log-log slope
of each group (params.by) and write both tables with provenance sidecars."""

import pandas as pd

from covder.convergence import fit_slopes
from covder.io import atomic_path
from covder.provenance import log_to, write_provenance

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
by = list(sm.params.by)
rows = pd.concat([pd.read_csv(p) for p in sm.input.rows], ignore_index=True)
rows = rows.sort_values([*by, "level"], ignore_index=True)
slopes = fit_slopes(rows, by)
table = rows.merge(slopes[[*by, "slope"]], on=by, how="left")
log.info("slopes:\n%s", slopes.to_string())
for df, path in ((table, sm.output.table), (slopes, sm.output.slopes)):
    with atomic_path(path) as tmp:
        df.to_csv(tmp, index=False)
    write_provenance(path, config=sm.config, inputs=sm.input.rows)
