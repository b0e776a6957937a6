"""animate_fig13_periodic / animate_fluid_vortices: a GIF of saved vorticity frames
(written atomically through matplotlib's PillowWriter)."""

import numpy as np

from covder.fluid_plots import SPHERE_VIEW, animate_vorticity, view_towards
from covder.io import load_npz
from covder.provenance import log_to

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
z, cfg = load_npz(sm.input.fields), sm.params.animation
view = view_towards(np.asarray(z["frame"])[3]) if "frame" in z else SPHERE_VIEW
animate_vorticity(z["vertices"], z["faces"], z["times"], z[sm.params.key], sm.output[0],
                  view=view, fps=cfg["fps"], max_frames=cfg["max_frames"], size=cfg["size"],
                  title=sm.params.title)
log.info("wrote %s (%d frames available)", sm.output[0], len(z["times"]))
