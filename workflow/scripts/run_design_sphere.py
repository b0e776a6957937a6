"""run_design_sphere: Figure 12 on one unit-sphere level — our smoothest field, the
paper-style operator energy, the peers' fields in our energy, and the N_f sweep."""

from covder.core.io import save_npz
from covder.experiments.design import load_design_basis, sphere_dirichlet_experiment
from covder.tools.provenance import log_to, write_csv

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
p = sm.params
mesh, scalar, basis = load_design_basis(sm.input.mesh, sm.input.scalar, sm.input.vector,
                                        p.n_fields, p.n_scalar)
row, sweep, arrays = sphere_dirichlet_experiment(
    mesh, basis, int(sm.wildcards.level), operator_fields=int(p.operator_fields),
    n_scalars=tuple(p.n_scalar_sweep), scalar=scalar, peers=tuple(p.peers))
log.info("%r\n%s\n%s", basis, row.T.to_string(), sweep.to_string())
for df, path in ((row, sm.output.row), (sweep, sm.output.sweep)):
    write_csv(df, path)
save_npz(sm.output.arrays, **arrays)
