"""make_fluid_mesh: the torus or the (remeshed) real scan of the fluid experiments ->
results/meshes/fluids/{surface}.ply."""

import covder
from covder.provenance import log_to

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
spec = dict(sm.params.spec)
if sm.wildcards.surface == "torus":
    mesh = covder.shapes.torus(int(spec["level"]))
else:
    # a user's file is validated here: a MeshError stops the rule, its text in the log
    mesh = (covder.load_mesh(spec["file"]) if spec.get("file")
            else covder.shapes.sample_scan(spec["name"]))
    if float(spec["target_edge_length"]) > 0:
        mesh = covder.shapes.remeshed(mesh, float(spec["target_edge_length"]))
log.info("%s %s: %r, h = %.4g, dual %s", sm.wildcards.surface, spec, mesh,
         mesh.mean_edge_length, covder.dec.resolve_dual(mesh))
covder.save_mesh(mesh, sm.output[0])
