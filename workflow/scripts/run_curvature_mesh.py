"""run_curvature_mesh: principal curvatures of one mesh of the sphere / ellipsoid /
torus series (covder's P1 shape operator, its face-based variant in the shared scalar
basis, full resolution, adobe-lagrange) against the analytic ones -> one table row and
the arrays of the figure."""

import pandas as pd

import covder
from covder.core.io import atomic_path, save_npz
from covder.experiments.curvature import curvature_experiment, reference_surface
from covder.tools.provenance import log_to

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
mesh = covder.load_mesh(sm.input.mesh)
scalar = covder.ScalarBasis.load(mesh, sm.input.scalar)
scalar = scalar.truncated(min(int(sm.params.n_scalar), scalar.size))
surface = reference_surface(sm.wildcards.shape, tuple(sm.params.axes))
row, arrays = curvature_experiment(mesh, surface, scalar, n_scalar=int(sm.params.n_scalar))
row = {"shape": sm.wildcards.shape, "level": int(sm.wildcards.level), **row}
log.info("%r, N_f = %d (face-based: %d): %s", mesh, row["n_scalar"], scalar.size, row)
with atomic_path(sm.output.row) as tmp:
    pd.DataFrame([row]).to_csv(tmp, index=False)
save_npz(sm.output.arrays, **arrays)
