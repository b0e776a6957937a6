"""make_paper_table: the paper-vs-ours table (CSV + Markdown) from the saved tables."""

from pathlib import Path

import pandas as pd

from covder.core.io import atomic_path
from covder.tools.paper_table import build_paper_table, to_markdown
from covder.tools.provenance import log_to, write_table

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
tables = {Path(p).stem: pd.read_csv(p) for p in sm.input.tables}
table = build_paper_table(tables, sm.config)
log.info("paper vs ours (%d rows):\n%s", len(table), table.to_string())
with atomic_path(sm.output.markdown) as tmp:
    Path(tmp).write_text(to_markdown(table))
write_table(table, sm.output.table, config=sm.config, inputs=sm.input.tables)
