"""make_viscosity_table: the viscous-flow frames (energies over time per operator,
method and ν) and the single-mode decay rates, with provenance sidecars."""

from covder.tools.provenance import log_to
from covder.tools.workflow.stacking import write_stacked

sm = snakemake  # noqa: F821  (injected by snakemake)
write_stacked([(sm.input.rows, sm.output.table), (sm.input.rates, sm.output.rates)],
              config=sm.config, inputs=list(sm.input), log=log_to(sm.log[0]))
