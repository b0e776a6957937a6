"""run_fluid_viscosity: viscous against inviscid flow on the sphere (beyond the paper:
the Killing operator's viscosity, and the Hodge Laplacian for contrast) -> frames and
single-mode decay-rate tables, vorticity snapshots for the figure."""

from covder import ScalarBasis, VectorBasis, load_mesh
from covder.apps.fluids import FluidModel
from covder.core.io import save_npz
from covder.experiments.fluids import viscosity_experiment
from covder.tools.provenance import log_to, write_csv

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
cfg, per, ints = sm.params.viscosity, sm.params.periodic, sm.params.integrators
mesh = load_mesh(sm.input.mesh)
full = ScalarBasis.load(mesh, sm.input.scalar)
model = FluidModel.build(VectorBasis.load(mesh, sm.input.vector),
                         full.truncated(int(per["n_scalar"])),
                         viscous_scalar=full.truncated(int(sm.params.viscous_n_scalar)))
frames, rates, arrays = viscosity_experiment(
    model, cfg["viscosities"], methods=cfg["methods"], operators=cfg["operators"],
    degrees=cfg["degrees"], rate_viscosity=cfg["rate_viscosity"], rate_t_end=cfg["rate_t_end"],
    degree=per["degree"], amplitude=per["amplitude"], periods=cfg["periods"],
    n_frames=cfg["frames"], n_snapshots=cfg["snapshots"], seed=per["seed"], rtol=ints["rtol"],
    atol=ints["atol"], time_step=ints["time_step"])
log.info("%r\n%s\n%s", model.basis, frames.groupby(["operator", "method", "viscosity"]).tail(1)
         .T.to_string(), rates.to_string())
for df, path in ((frames, sm.output.frames), (rates, sm.output.rates)):
    write_csv(df, path)
save_npz(sm.output.fields, **arrays)
