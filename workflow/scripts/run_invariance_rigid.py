"""run_invariance_rigid: ∇̃_U V and the transport on a closed mesh and on its image under
a rotation and translation, every basis recomputed there (Section 5.1, limitations) ->
the rows of the rigid motion."""

import numpy as np

from covder import load_mesh
from covder.experiments.invariance import rigid_motion_experiment
from covder.tools.provenance import log_to, write_csv

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
c = sm.params.cfg
mesh = load_mesh(sm.input.mesh)
# U a rotation about a tilted axis, V a quadratic field, both projected on the faces
b = mesh.barycenters
U = mesh.project_to_faces(np.cross(b, [0.2, 0.3, 1.0]))
V = mesh.project_to_faces(np.stack([b[:, 1] * b[:, 2], b[:, 0] ** 2, b[:, 1]], 1))
rows = rigid_motion_experiment(mesh, U, V, n_scalars=c["n_scalars"], n_vector=c["n_vector"],
                               t=c["t"], axis=c["axis"], angle=c["angle"], shift=c["shift"],
                               label=f"{c['shape']} L{c['level']}")
rows["level"] = c["level"]
log.info("%r:\n%s", mesh, rows.to_string())
write_csv(rows, sm.output.row)
