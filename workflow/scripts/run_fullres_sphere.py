"""run_fullres_sphere: Figure 6's Γ̃_{U,t}(U) on one unit icosphere with the sparse
full-resolution ∇̃_U of every configured method (covder.fullres) against the exact
transport -> the level's rows (csv) and arrays (npz)."""

import covder
from covder.fullres import fullres_sphere_experiment
from covder.io import atomic_path, save_npz
from covder.provenance import log_to

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
mesh = covder.load_mesh(sm.input.mesh)
table, arrays = fullres_sphere_experiment(mesh, list(sm.params.methods), sm.params.t,
                                          history=int(sm.params.history))
log.info("%r\n%s", mesh, table.to_string())
with atomic_path(sm.output.table) as tmp:
    table.to_csv(tmp, index=False)
save_npz(sm.output.arrays, **arrays)
