"""run_fluid_vortices: one point-vortex experiment (Figures 14-16) on the torus or the
scan -> frames and summary tables, fields (vorticity frames, tracked cores)."""

from covder import ScalarBasis, VectorBasis, load_mesh
from covder.fluids import FluidModel, vortex_flow
from covder.io import atomic_path, save_npz
from covder.provenance import log_to

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
spec, ints = dict(sm.params.spec), sm.params.integrators
mesh = load_mesh(sm.input.mesh)
scalar = ScalarBasis.load(mesh, sm.input.scalar).truncated(int(sm.params.n_scalar))
model = FluidModel.build(VectorBasis.load(mesh, sm.input.vector), scalar, **sm.params.model)
frames, summary, arrays = vortex_flow(
    model, spec["kind"], spec["center"], spec["direction"], spec["separation"], spec["t_end"],
    circulation=spec.get("circulation", 1.0), smoothing=spec.get("smoothing", 0.0),
    n_frames=sm.params.frames, method=ints["vortex_method"], rtol=ints["rtol"],
    atol=ints["atol"], time_step=ints["time_step"])
summary.insert(0, "run", sm.wildcards.run)
log.info("%s: %r\n%s", sm.wildcards.run, mesh, summary.T.to_string())
for df, path in ((frames, sm.output.frames), (summary, sm.output.summary)):
    with atomic_path(path) as tmp:
        df.to_csv(tmp, index=False)
save_npz(sm.output.fields, **arrays)
