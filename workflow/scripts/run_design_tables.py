"""make_fig05_table / make_fig11_table / make_fig12_table: stack per-shape or per-level
rows into one table per output (input lists in the same order as the outputs) and
write each with a provenance sidecar."""

import pandas as pd

from covder.io import atomic_path
from covder.provenance import log_to, write_provenance

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
for name, out in sm.output.items():
    if name.endswith("_provenance"):
        continue
    paths = list(sm.input[name])
    table = pd.concat([pd.read_csv(p) for p in paths], ignore_index=True)
    log.info("%s:\n%s", out, table.to_string())
    with atomic_path(out) as tmp:
        table.to_csv(tmp, index=False)
    write_provenance(out, config=sm.config, inputs=paths)
