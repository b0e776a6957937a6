"""make_design_mesh: a design-only shape (the spheroid (1, 1, 0.7) or the Oloid) ->
results/meshes/{shape}_L{level}.ply, via covder.design.design_mesh."""

import covder
from covder.design import design_mesh
from covder.provenance import log_to

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
mesh = design_mesh(sm.wildcards.dshape, int(sm.wildcards.level))
log.info("%s level %s: %r, h = %.6g, dual %s", sm.wildcards.dshape, sm.wildcards.level, mesh,
         mesh.mean_edge_length, covder.dec.resolve_dual(mesh))
if sm.wildcards.dshape == "oloid":
    log.info("developability: %s", covder.oloid.developability(mesh))
covder.save_mesh(mesh, sm.output[0])
