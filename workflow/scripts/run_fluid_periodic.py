"""run_fluid_periodic: the periodic Euler flow on the sphere (Figure 13), integrated by
each configured method -> frames and summary tables, fields for the figure."""

from covder import ScalarBasis, VectorBasis, load_mesh
from covder.apps.fluids import FluidModel
from covder.core.io import save_npz
from covder.experiments.fluids import periodic_flow
from covder.tools.provenance import log_to, write_csv

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
cfg, ints = sm.params.periodic, sm.params.integrators
mesh = load_mesh(sm.input.mesh)
scalar = ScalarBasis.load(mesh, sm.input.scalar).truncated(int(cfg["n_scalar"]))
vector = VectorBasis.load(mesh, sm.input.vector)
model = FluidModel.build(vector, scalar)
frames, summary, arrays = periodic_flow(
    model, ints["periodic_methods"], degree=cfg["degree"], amplitude=cfg["amplitude"],
    periods=cfg["periods"], n_frames=cfg["frames"], seed=cfg["seed"], rtol=ints["rtol"],
    atol=ints["atol"], time_step=ints["time_step"]).rotation()
log.info("%r\n%s", model.basis, summary.T.to_string())
for df, path in ((frames, sm.output.frames), (summary, sm.output.summary)):
    write_csv(df, path)
save_npz(sm.output.fields, **arrays)
