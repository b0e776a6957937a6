# Stage 1: the refinement series of analytic surfaces.


rule make_mesh:
    output:
        "results/meshes/{shape}_L{level}.ply",
    params:
        kwargs=lambda wc: {"axes": config["ellipsoid_axes"]} if wc.shape == "ellipsoid" else {},
    log:
        "results/logs/make_mesh/{shape}_L{level}.log",
    benchmark:
        "results/benchmarks/make_mesh/{shape}_L{level}.tsv"
    resources:
        mem_mb=lambda wc: mem_mb(wc.level, arrays=0),
        runtime=5,
    script:
        "../scripts/make_mesh.py"
