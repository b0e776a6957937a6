"""make_fig13_table: Figure 13's summary (one row per integrator) and frames tables of
the periodic sphere flow, with provenance sidecars."""

from covder.tools.provenance import log_to
from covder.tools.workflow.stacking import write_stacked

sm = snakemake  # noqa: F821  (injected by snakemake)
write_stacked([(sm.input.rows, sm.output.table), (sm.input.frames, sm.output.frames)],
              config=sm.config, inputs=list(sm.input), log=log_to(sm.log[0]))
