"""run_ellipsoid_properties: Figure 4 (Properties 3-7) on one ellipsoid level."""

import covder
from covder.core.io import save_npz
from covder.experiments import convergence
from covder.tools.provenance import log_to, write_csv

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
mesh = covder.load_mesh(sm.input.mesh)
scalar = covder.ScalarBasis.load(mesh, sm.input.scalar).truncated(int(sm.params.n_scalar))
vector = covder.VectorBasis.load(mesh, sm.input.vector, scalar=scalar)
rows, fields = convergence.ellipsoid_properties_level(mesh, vector, scalar,
                                                      int(sm.wildcards.level))
index = convergence.select_property_fields(vector)
log.info("%r, N_f = %d, fields %s\n%s", mesh, scalar.size, index, rows.to_string())
write_csv(rows, sm.output.rows)
save_npz(sm.output.fields, vertices=mesh.vertices, faces=mesh.faces, n_scalar=scalar.size,
         **{f"index_{k}": i for k, i in index.items()}, **fields)
