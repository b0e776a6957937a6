"""animate_fig13_periodic: a GIF of the saved vorticity frames of Figure 13's periodic
flow (the last integrator's), seen from the sphere's standard view (written atomically
through matplotlib's PillowWriter)."""

from covder.core.io import load_npz
from covder.plots.fluids import SPHERE_VIEW, animate_vorticity
from covder.tools.provenance import log_to

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
z, cfg = load_npz(sm.input.fields), sm.params.animation
animate_vorticity(z["vertices"], z["faces"], z["times"], z[sm.params.key], sm.output[0],
                  view=SPHERE_VIEW, fps=cfg["fps"], max_frames=cfg["max_frames"],
                  size=cfg["size"], title=sm.params.title)
log.info("wrote %s (%d frames available)", sm.output[0], len(z["times"]))
