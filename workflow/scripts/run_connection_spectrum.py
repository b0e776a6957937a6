"""run_connection_spectrum: the spectrum of covder's connection Laplacian ∇*∇ on the unit
sphere beside potpourri3d's and lagrange's, and heat-flow smoothing of a noisy Killing
field -> two tables (with provenance) and the arrays of the figure."""

import pandas as pd

import covder
from covder.core.io import save_npz
from covder.experiments.connection import connection_spectrum_experiment, smoothing_experiment
from covder.shapes.analytic import UNIT_SPHERE, rotation_field, sample_face_field
from covder.tools.provenance import log_to, write_table

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
mesh = covder.load_mesh(sm.input.mesh)
scalar = covder.ScalarBasis.load(mesh, sm.input.scalar)
basis = covder.VectorBasis.load(mesh, sm.input.vector, scalar=scalar)
table, L = connection_spectrum_experiment(basis, int(sm.params.n_eigenvalues))
clean = sample_face_field(mesh, UNIT_SPHERE, rotation_field((0.3, 0.5, 0.8)))
rows, arrays = smoothing_experiment(basis, clean, list(sm.params.times),
                                    noise=float(sm.params.noise), seed=int(sm.params.seed), L=L)
smoothing = pd.DataFrame(rows)
log.info("%r, N_f = %s\n%s\n%s", basis, basis.n_scalar, table.to_string(),
         smoothing.to_string())
for df, path in ((table, sm.output.table), (smoothing, sm.output.smoothing)):
    write_table(df, path, config=sm.config, inputs=sm.input)
save_npz(sm.output.arrays, vertices=mesh.vertices, faces=mesh.faces, **arrays)
