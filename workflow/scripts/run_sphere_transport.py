"""run_sphere_transport: Figure 6, the discrete parallel transport exp(2π ∇̃_U) U of
U = (0, z, -y) on the unit sphere against the exact answer, for each N_D -> the table
(with provenance) and the arrays of the largest N_D."""

import covder
from covder.core.io import save_npz
from covder.experiments.transport import transport_sphere_experiment
from covder.tools.provenance import log_to, write_table

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
mesh = covder.load_mesh(sm.input.mesh)
scalar = covder.ScalarBasis.load(mesh, sm.input.scalar)
basis = covder.VectorBasis.load(mesh, sm.input.vector, scalar=scalar)
table, arrays = transport_sphere_experiment(basis, list(sm.params.n_ds))
log.info("%r, N_f = %s\n%s", basis, basis.n_scalar, table.to_string())
write_table(table, sm.output.table, config=sm.config, inputs=sm.input)
save_npz(sm.output.arrays, **arrays)
