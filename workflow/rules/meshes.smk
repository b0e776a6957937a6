# Every mesh: results/meshes/{shape}_L{level}.ply, one job each, shared by every
# experiment on it. {shape} is a name of covder.shapes.SHAPES (covder.shapes.make: the
# refinement series, the design spheroid and Oloid, the torus, the raw scans, ...) or
# `scan`, the fluid experiments' scan (config fluids.surfaces.scan: the pymeshlab sample
# or your file, remeshed when target_edge_length > 0; level 0). The scans ignore the
# level, which only names the file (covder.tools.workflow.n_faces knows their faces).


rule make_mesh:
    input:
        # a user's scan file (fluids.surfaces.scan.file) is an input: editing it reruns
        P.user_mesh_file,
    output:
        res("meshes/{shape}_L{level}.ply"),
    params:
        spec=P.mesh_spec,
    log:
        res("logs/make_mesh/{shape}_L{level}.log"),
    benchmark:
        res("benchmarks/make_mesh/{shape}_L{level}.tsv")
    threads: 1
    priority: P.chain_priority
    resources:
        mem_mb=1000,
        runtime=10,
    script:
        "../scripts/make_mesh.py"
