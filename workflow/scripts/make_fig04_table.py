"""make_fig04_table: stack the per-level rows of Figure 4, fit the log-log slope of each
property and write both tables with provenance sidecars."""

from covder.tools.provenance import log_to
from covder.tools.workflow.stacking import write_slope_tables

sm = snakemake  # noqa: F821  (injected by snakemake)
write_slope_tables(sm.input.rows, sm.params.by, sm.output.table, sm.output.slopes,
                   config=sm.config, log=log_to(sm.log[0]))
