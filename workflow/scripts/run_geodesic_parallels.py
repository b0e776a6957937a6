"""run_geodesic_parallels: Figure 2, ‖∇̃_U U‖ for the unit field U around the axis of
the wavy surface of revolution, on the geodesic parallels and elsewhere, against the
exact geodesic curvature of the parallels (params.n_scalar 0: full resolution)."""

import covder
from covder.core.io import save_npz
from covder.experiments.parallels import geodesic_parallels_experiment
from covder.tools.provenance import log_to, write_table

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
mesh = covder.load_mesh(sm.input.mesh)
n_scalar = int(sm.params.n_scalar)
scalar = (covder.ScalarBasis.load(mesh, sm.input.scalar[0]).truncated(n_scalar)
          if n_scalar else None)
table, arrays = geodesic_parallels_experiment(mesh, scalar)
log.info("%r, N_f = %s\n%s", mesh, n_scalar or "full", table.to_string())
write_table(table, sm.output.table, config=sm.config, inputs=sm.input)
save_npz(sm.output.arrays, **arrays)
