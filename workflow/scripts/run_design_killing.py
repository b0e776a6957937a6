"""run_design_killing: Figure 5 on one shape — the most Killing fields, their energies
against a random unit field's, and the arrays to draw."""

from covder.design import killing_experiment, load_design_basis
from covder.io import atomic_path, save_npz
from covder.provenance import log_to

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
p = sm.params
mesh, _, basis = load_design_basis(sm.input.mesh, sm.input.scalar, sm.input.vector,
                                   p.n_fields)
rows, arrays = killing_experiment(mesh, basis, sm.wildcards.shape, count=int(p.n_count),
                                  operator_fields=int(p.operator_fields), energy=p.energy)
log.info("%r\n%s", basis, rows.to_string())
with atomic_path(sm.output.rows) as tmp:
    rows.to_csv(tmp, index=False)
save_npz(sm.output.arrays, **arrays)
