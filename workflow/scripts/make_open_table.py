"""make_open_table: stack the per-surface rows of the open-surface experiment into
open_surfaces.csv (with its provenance sidecar)."""

import pandas as pd

from covder.io import atomic_path
from covder.provenance import log_to, write_provenance

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
table = pd.concat([pd.read_csv(p) for p in sm.input.rows], ignore_index=True)
log.info("open surfaces:\n%s", table.T.to_string())
with atomic_path(sm.output.table) as tmp:
    table.to_csv(tmp, index=False)
write_provenance(sm.output.table, config=sm.config, inputs=sm.input.rows)
