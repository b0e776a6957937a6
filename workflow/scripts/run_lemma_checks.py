"""run_lemma_checks: Lemma 4 (a divergence-free U has an antisymmetric ∇̃_U) and
[U, U] = 0 in the Figure 6 basis, for the rotation field U = (0, z, -y) and, as a
contrast that is not divergence-free, the gradient of z -> one table row each."""

import pandas as pd

import covder
from covder.experiments.transport import lemma_checks
from covder.shapes.analytic import (
    UNIT_SPHERE,
    linear_gradient_field,
    sample_face_field,
    sphere_transport_reference,
)
from covder.tools.provenance import log_to, write_table

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
mesh = covder.load_mesh(sm.input.mesh)
scalar = covder.ScalarBasis.load(mesh, sm.input.scalar)
basis = covder.VectorBasis.load(mesh, sm.input.vector, scalar=scalar)
fields = {"rotation (0, z, -y)": sphere_transport_reference(mesh)[0],
          "gradient of z": sample_face_field(mesh, UNIT_SPHERE, linear_gradient_field())}
table = pd.concat([lemma_checks(basis, U).assign(field=name, faces=mesh.n_faces)
                   for name, U in fields.items()], ignore_index=True)
table = table[["field", "faces", *table.columns[:-2]]]
log.info("%r\n%s", basis, table.to_string())
write_table(table, sm.output.table, config=sm.config, inputs=sm.input)
