"""make_mesh: one mesh of a refinement series -> results/meshes/{shape}_L{level}.ply."""

import covder
from covder.provenance import log_to

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
kwargs = dict(sm.params.kwargs)
if "axes" in kwargs:
    kwargs["axes"] = tuple(kwargs["axes"])
mesh = covder.shapes.make(sm.wildcards.shape, int(sm.wildcards.level), **kwargs)
log.info("%s level %s %s: %r, h = %.6g", sm.wildcards.shape, sm.wildcards.level, kwargs,
         mesh, mesh.mean_edge_length)
covder.save_mesh(mesh, sm.output[0])
