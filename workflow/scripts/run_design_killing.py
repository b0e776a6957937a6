"""run_design_killing: Figure 5 on one shape — the most Killing fields, their energies
against a random unit field's, and the arrays to draw."""

from covder.core.io import save_npz
from covder.experiments.design import killing_experiment, load_design_basis
from covder.tools.provenance import log_to, write_csv

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
p = sm.params
spec = p.spec  # the shape's design config: n_fields, energy
mesh, _, basis = load_design_basis(sm.input.mesh, sm.input.scalar, sm.input.vector,
                                   spec["n_fields"])
rows, arrays = killing_experiment(mesh, basis, sm.wildcards.shape, count=int(p.n_count),
                                  operator_fields=int(p.operator_fields), energy=spec["energy"])
log.info("%r\n%s", basis, rows.to_string())
write_csv(rows, sm.output.rows)
save_npz(sm.output.arrays, **arrays)
