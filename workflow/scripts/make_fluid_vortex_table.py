"""make_fluid_vortex_table: the summaries of the vortex experiments of Figures 14-16 (one
row each) stacked into one table with its provenance sidecar."""

import pandas as pd

from covder.tools.provenance import log_to, write_table

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
table = pd.concat([pd.read_csv(p) for p in sm.input.rows], ignore_index=True)
log.info("%s:\n%s", sm.output.table, table.head(40).to_string())
write_table(table, sm.output.table, config=sm.config, inputs=list(sm.input))
