"""run_sphere_convergence: Figure 3 on one sphere level -> rows (csv) + fields (npz)."""

import covder
from covder.core.io import save_npz
from covder.experiments.convergence import sphere_convergence_level
from covder.tools.provenance import log_to, write_csv

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
mesh = covder.load_mesh(sm.input.mesh)
scalar = covder.ScalarBasis.load(mesh, sm.input.scalar)
n_ours = min(int(sm.params.n_scalar_default), scalar.size)
rows, fields = sphere_convergence_level(mesh, scalar, list(sm.params.n_scalars),
                                        int(sm.wildcards.level), n_ours=n_ours)
log.info("%r, N_f of ours = %d\n%s", mesh, n_ours, rows.to_string())
write_csv(rows, sm.output.rows)
save_npz(sm.output.fields, vertices=mesh.vertices, faces=mesh.faces, n_scalar=n_ours, **fields)
