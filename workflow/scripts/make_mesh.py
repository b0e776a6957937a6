"""make_mesh: one mesh -> results/meshes/{shape}_L{level}.ply: covder.shapes.make(shape,
level) (the ellipsoid with the configured axes), or the fluid experiments' scan
(covder.tools.workflow.build_mesh)."""

import covder
from covder.tools.provenance import log_to
from covder.tools.workflow import build_mesh

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
shape, level, spec = sm.wildcards.shape, int(sm.wildcards.level), dict(sm.params.spec)
# a user's scan file is validated here: a MeshError stops the rule, its text in the log
mesh = build_mesh(shape, level, spec)
log.info("%s level %d %s: %r, h = %.6g, dual %s", shape, level, spec, mesh,
         mesh.mean_edge_length, covder.dec.resolve_dual(mesh))
if shape == "oloid":
    log.info("developability: %s", covder.shapes.oloid.developability(mesh))
covder.save_mesh(mesh, sm.output[0])
