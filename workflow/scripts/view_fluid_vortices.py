"""view_fluid_vortices: the interactive view of one vortex run (Figures 14-16): the
velocity of its saved frames, Σ a_i(t) Ψ_i from the saved coefficients and the run's
saved basis (nothing is simulated again)."""

import covder
from covder.core.io import load_npz
from covder.plots.interactive import vortex_view, write_view
from covder.tools.provenance import log_to

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
arrays = load_npz(sm.input.fields)
mesh = covder.Mesh(arrays["vertices"], arrays["faces"])
basis = covder.VectorBasis.load(mesh, sm.input.basis)
view = vortex_view(arrays, basis.fields, sm.params.title, up=sm.params.up)
size = write_view(view, sm.output[0])
log.info("wrote %s (%.1f MB) from %r", sm.output[0], size / 1e6, basis)
