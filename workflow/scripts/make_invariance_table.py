"""make_invariance_table: the rigid-motion and isometric-bending rows stacked into
invariance.csv (with its provenance sidecar)."""

from covder.tools.provenance import log_to
from covder.tools.workflow.stacking import write_stacked

sm = snakemake  # noqa: F821  (injected by snakemake)
write_stacked([(sm.input.rows, sm.output.table)], config=sm.config, inputs=sm.input.rows,
              log=log_to(sm.log[0]), head=None)
