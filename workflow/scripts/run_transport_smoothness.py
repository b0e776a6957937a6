"""run_transport_smoothness: Figure 7, exp(2π ∇̃_U) U on a mesh whose discrete flow
lines merge (the raw cow, U its most Killing field; or the irregular unit sphere with
the rotation field and its exact transport): the face-to-face variation of U and of the
result (also with its norm flown by D̃_U, and at smaller N_D), against the flow-line
transport, the merging flow lines, and the angle error where the answer is known."""

import covder
from covder.apps.design import killing_fields
from covder.core.io import save_npz
from covder.experiments.design import energy_forms
from covder.experiments.transport import transport_smoothness_experiment
from covder.shapes.analytic import sphere_transport_reference
from covder.tools.provenance import log_to, write_table

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
mesh = covder.load_mesh(sm.input.mesh)
scalar = covder.ScalarBasis.load(mesh, sm.input.scalar)
basis = covder.VectorBasis.load(mesh, sm.input.vector, scalar=scalar)
if sm.params.field == "rotation":
    U, exact = sphere_transport_reference(mesh)
else:  # the most Killing field of the first fields (P1 bases: the Bochner energy)
    small = basis.truncated(int(sm.params.killing_fields))
    energy = "bochner" if small.construction == "p1" and mesh.genus == 0 else "pointwise"
    U, exact = killing_fields(small, 1, energies=energy_forms(small, energy))[0][0], None
    log.info("U: the most Killing field of %r (%s energy)", small, energy)
table, arrays = transport_smoothness_experiment(basis, U, sizes=sm.params.n_ds,
                                                reference=exact)
table.insert(0, "mesh", sm.params.mesh)
table.insert(1, "field", sm.params.field)
log.info("%r, %r\n%s", mesh, basis, table.T.to_string())
write_table(table, sm.output.table, config=sm.config, inputs=sm.input)
save_npz(sm.output.arrays, **arrays)
