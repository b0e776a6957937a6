"""run_fluid_vortices_<surface>: every point-vortex experiment (Figures 14-16) on one
surface (torus, scan or sphere), sharing one fluid model -> per run the frames and summary
tables and the fields (vorticity frames, tracked cores)."""

from threadpoolctl import threadpool_limits

from covder import ScalarBasis, VectorBasis, load_mesh
from covder.apps.fluids import FluidModel
from covder.core.io import save_npz
from covder.tools.provenance import log_to, write_csv
from covder.tools.workflow.scans import run_vortex_experiments

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
ints = sm.params.integrators
mesh = load_mesh(sm.input.mesh)
scalar = ScalarBasis.load(mesh, sm.input.scalar).truncated(int(sm.params.n_scalar))
# the model's mesh-sized products are large GEMMs: use the rule's threads
with threadpool_limits(sm.threads, user_api="blas"):
    model = FluidModel.build(VectorBasis.load(mesh, sm.input.vector), scalar)
    model.reduced()
specs = {run: sm.params.specs[run] for run in sm.params.runs}
for run, frames, summary, arrays in run_vortex_experiments(model, specs, ints,
                                                           sm.params.frames):
    log.info("%s: %r\n%s", run, mesh, summary.T.to_string())
    for df, key in ((frames, "frames"), (summary, "summary")):
        write_csv(df, sm.output[f"{run}_{key}"])
    save_npz(sm.output[f"{run}_fields"], **arrays)
