"""run_fullres_sphere: Figure 6's Γ̃_{U,t}(U) on one unit icosphere with the sparse
full-resolution ∇̃_U of every configured method (covder.fullres) against the exact
transport -> the level's rows (csv) and arrays (npz)."""

import covder
from covder.core.io import save_npz
from covder.experiments.fullres import fullres_sphere_experiment
from covder.tools.provenance import log_to, write_csv

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
mesh = covder.load_mesh(sm.input.mesh)
table, arrays = fullres_sphere_experiment(mesh, list(sm.params.methods), sm.params.t,
                                          history=int(sm.params.history))
log.info("%r\n%s", mesh, table.to_string())
write_csv(table, sm.output.table)
save_npz(sm.output.arrays, **arrays)
