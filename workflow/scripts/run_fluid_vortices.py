"""run_fluid_vortices_<surface>: every point-vortex experiment (Figures 14-16) on one
surface (torus, scan or sphere), sharing one fluid model -> per run the frames and summary
tables and the fields (vorticity frames, tracked cores)."""

from threadpoolctl import threadpool_limits

from covder import ScalarBasis, VectorBasis, load_mesh
from covder.apps.fluids import FluidModel
from covder.core.io import save_npz
from covder.experiments.fluids import vortex_flow
from covder.tools.provenance import log_to, write_csv

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
ints = sm.params.integrators
mesh = load_mesh(sm.input.mesh)
scalar = ScalarBasis.load(mesh, sm.input.scalar).truncated(int(sm.params.n_scalar))
# the model's mesh-sized products are large GEMMs: use the rule's threads
with threadpool_limits(sm.threads, user_api="blas"):
    model = FluidModel.build(VectorBasis.load(mesh, sm.input.vector), scalar)
    model.reduced()
for run in sm.params.runs:
    spec = dict(sm.params.specs[run])
    frames, summary, arrays = vortex_flow(
        model, spec["kind"], spec["center"], spec["direction"], spec["separation"],
        spec["t_end"], circulation=spec.get("circulation", 1.0),
        smoothing=spec.get("smoothing", 0.0), normal_radius=spec.get("normal_radius", 0.0),
        gap=spec.get("gap"),
        n_frames=spec.get("frames", sm.params.frames),
        method=ints["vortex_method"], rtol=ints["rtol"], atol=ints["atol"],
        time_step=ints["time_step"])
    summary.insert(0, "run", run)
    log.info("%s: %r\n%s", run, mesh, summary.T.to_string())
    for df, key in ((frames, "frames"), (summary, "summary")):
        write_csv(df, sm.output[f"{run}_{key}"])
    save_npz(sm.output[f"{run}_fields"], **arrays)
