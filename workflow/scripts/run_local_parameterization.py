"""run_local_parameterization: Figure 8, the field V minimising ∫‖[U, V]‖² + λ∫⟨U, V⟩²
for the rotation field U about x on the ellipsoid, for each λ, and the grid of the
flows of U and V (against V = JU) -> the table (with provenance) and the arrays."""

import covder
from covder.core.io import save_npz
from covder.experiments.parameterization import parameterization_experiment
from covder.shapes.analytic import Ellipsoid, rotation_field, sample_face_field
from covder.tools.provenance import log_to, write_table

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
mesh = covder.load_mesh(sm.input.mesh)
scalar = covder.ScalarBasis.load(mesh, sm.input.scalar)
basis = covder.VectorBasis.load(mesh, sm.input.vector, scalar=scalar)
U = sample_face_field(mesh, Ellipsoid(tuple(sm.params.axes)), rotation_field((1.0, 0.0, 0.0)))
table, arrays = parameterization_experiment(basis, U, tuple(map(float, sm.params.lams)),
                                            n_scalar_check=basis.scalar)
log.info("%r, %r\n%s", mesh, basis, table.to_string())
write_table(table, sm.output.table, config=sm.config, inputs=sm.input)
save_npz(sm.output.arrays, **arrays)
