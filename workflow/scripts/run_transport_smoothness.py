"""run_transport_smoothness: Figure 7, exp(2π ∇̃_U) U for the rotation field on the
irregular unit sphere (its discrete flow lines merge at sinks): the face-to-face
variation of U and of the result, and the angle error to the exact transport."""

import covder
from covder.io import atomic_path, save_npz
from covder.provenance import log_to, write_provenance
from covder.transport import sphere_transport_reference, transport_smoothness_experiment

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
mesh = covder.load_mesh(sm.input.mesh)
scalar = covder.ScalarBasis.load(mesh, sm.input.scalar)
basis = covder.VectorBasis.load(mesh, sm.input.vector, scalar=scalar)
U, exact = sphere_transport_reference(mesh)
table, arrays = transport_smoothness_experiment(basis, U, reference=exact)
log.info("%r, %r\n%s", mesh, basis, table.T.to_string())
with atomic_path(sm.output.table) as tmp:
    table.to_csv(tmp, index=False)
write_provenance(sm.output.table, config=sm.config, inputs=sm.input)
save_npz(sm.output.arrays, **arrays)
