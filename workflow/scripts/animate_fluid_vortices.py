"""animate_fluid_vortices: a GIF of one vortex experiment's saved vorticity frames
(Figures 14-16), seen along the normal of its tangent frame (written atomically through
matplotlib's PillowWriter)."""

import numpy as np

from covder.core.io import load_npz
from covder.plots.fluids import animate_vorticity, view_towards
from covder.tools.provenance import log_to

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
z, cfg = load_npz(sm.input.fields), sm.params.animation
animate_vorticity(z["vertices"], z["faces"], z["times"], z["vorticity"], sm.output[0],
                  view=view_towards(np.asarray(z["frame"])[3]), fps=cfg["fps"],
                  max_frames=cfg["max_frames"], size=cfg["size"], title=sm.params.title)
log.info("wrote %s (%d frames available)", sm.output[0], len(z["times"]))
