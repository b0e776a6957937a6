# Stage 2: reduced eigenbases, computed once per mesh and truncated by the experiments.
# threads: 1 on purpose: ARPACK's many small BLAS calls ran 7-20x slower with two
# OpenBLAS threads than with one on a shared 2-core machine; snakemake sets
# OMP_NUM_THREADS / OPENBLAS_NUM_THREADS from `threads`, and two one-thread jobs run
# side by side instead. Raise it with --set-threads compute_scalar_basis=N.


rule compute_scalar_basis:
    input:
        mesh="results/meshes/{shape}_L{level}.ply",
    output:
        "results/bases/{shape}_L{level}/scalar_{size}.npz",
    log:
        "results/logs/compute_scalar_basis/{shape}_L{level}_{size}.log",
    benchmark:
        "results/benchmarks/compute_scalar_basis/{shape}_L{level}_{size}.tsv"
    threads: 1
    resources:
        mem_mb=lambda wc: mem_mb(wc.level),
        runtime=lambda wc: runtime_min(wc.level),
    script:
        "../scripts/compute_scalar_basis.py"


rule compute_vector_basis:
    input:
        mesh="results/meshes/{shape}_L{level}.ply",
        scalar=scalar_basis_of,
    output:
        "results/bases/{shape}_L{level}/vector_{size}.npz",
    params:
        n_scalar=config["fig04_n_scalar"],
    log:
        "results/logs/compute_vector_basis/{shape}_L{level}_{size}.log",
    benchmark:
        "results/benchmarks/compute_vector_basis/{shape}_L{level}_{size}.tsv"
    threads: 1
    resources:
        # measured 1,023 MB peak at level 6 (two eigensolves plus the Whitney sharp)
        mem_mb=lambda wc: mem_mb(wc.level, arrays=10),
        runtime=lambda wc: runtime_min(wc.level),
    script:
        "../scripts/compute_vector_basis.py"
