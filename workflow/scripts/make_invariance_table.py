"""make_invariance_table: stack the rigid-motion and isometric-bending rows into
invariance.csv (with its provenance sidecar)."""

import pandas as pd

from covder.tools.provenance import log_to, write_table

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
table = pd.concat([pd.read_csv(p) for p in sm.input.rows], ignore_index=True)
log.info("invariance:\n%s", table.to_string())
write_table(table, sm.output.table, config=sm.config, inputs=sm.input.rows)
