# Stage 3: the Section 3.5 experiments, one job per mesh of each refinement series.


rule run_sphere_convergence:
    input:
        mesh="results/meshes/sphere_L{level}.ply",
        scalar=lambda wc: scalar_basis_path("sphere", wc.level),
    output:
        rows="results/experiments/fig03/sphere_L{level}.csv",
        fields="results/experiments/fig03/sphere_L{level}_fields.npz",
    params:
        n_scalars=config["fig03_n_scalars"],
        n_scalar_default=config["n_scalar_default"],
    log:
        "results/logs/run_sphere_convergence/sphere_L{level}.log",
    benchmark:
        "results/benchmarks/run_sphere_convergence/sphere_L{level}.tsv"
    threads: 1
    resources:
        mem_mb=lambda wc: mem_mb(wc.level),
        runtime=lambda wc: runtime_min(wc.level),
    script:
        "../scripts/run_sphere_convergence.py"


rule run_ellipsoid_properties:
    input:
        mesh="results/meshes/ellipsoid_L{level}.ply",
        scalar=lambda wc: scalar_basis_path("ellipsoid", wc.level),
        vector=lambda wc: vector_basis_path("ellipsoid", wc.level,
                                            config["fig04_vector_basis_size"],
                                            config["fig04_n_scalar"]),
    output:
        rows="results/experiments/fig04/ellipsoid_L{level}.csv",
        fields="results/experiments/fig04/ellipsoid_L{level}_fields.npz",
    params:
        n_scalar=config["fig04_n_scalar"],
    log:
        "results/logs/run_ellipsoid_properties/ellipsoid_L{level}.log",
    benchmark:
        "results/benchmarks/run_ellipsoid_properties/ellipsoid_L{level}.tsv"
    threads: 1
    resources:
        mem_mb=lambda wc: mem_mb(wc.level),
        runtime=lambda wc: runtime_min(wc.level),
    script:
        "../scripts/run_ellipsoid_properties.py"
