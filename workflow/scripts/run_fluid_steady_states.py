"""run_fluid_steady_states: steady-state residuals mean‖P_curl(∇̃_U U)‖ / mean‖U‖ of the
Killing field and J∇Y_ℓ on one sphere level, for each N_f and curl variant."""

from covder import ScalarBasis, load_mesh
from covder.experiments.fluids import steady_states
from covder.tools.provenance import log_to, write_csv

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
cfg = sm.params.steady
mesh = load_mesh(sm.input.mesh)
scalar = ScalarBasis.load(mesh, sm.input.scalar)
sizes = [n for n in cfg["n_scalars"] if n <= scalar.size]
if len(sizes) < len(cfg["n_scalars"]):
    log.warning("N_f above the basis size (%d) skipped: %s", scalar.size,
                sorted(set(cfg["n_scalars"]) - set(sizes)))
rows = steady_states(scalar, sizes, [d for d in cfg["degrees"] if (d + 1) ** 2 < scalar.size],
                     poisson=cfg["poisson"], curls=cfg["curls"],
                     level=int(sm.wildcards.level))
log.info("%r\n%s", mesh, rows.to_string())
write_csv(rows, sm.output[0])
