"""make_fig05_table: Figure 5: the per-shape rows of the most Killing fields,
stacked into one table with its provenance sidecar."""

from covder.tools.provenance import log_to
from covder.tools.workflow.stacking import write_stacked

sm = snakemake  # noqa: F821  (injected by snakemake)
write_stacked([(sm.input.table, sm.output.table)], config=sm.config, inputs=sm.input.table,
              log=log_to(sm.log[0]), head=None)
