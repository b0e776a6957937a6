# Stage 2: reduced eigenbases, computed once per mesh and truncated by the experiments.
# threads: 1. With N threads the eigensolver solves spectrum slices side by side (the
# scripts set COVDER_THREADS from `threads`), but slices are of unequal length: in make
# paper a 2-thread basis job kept the second core busy only 17-25 % of its run and,
# since it holds both cores, serialised the workflow (one job running for half of the
# wall time). For a single large basis use --set-threads compute_scalar_basis=2.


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


# The fields do not depend on N_f, but the saved basis carries the N_f its operator
# matrices use (VectorBasis.load restores it), so N_f is part of the file name: the
# Figure 4 ellipsoids (N_D 8, fig04_n_scalar) and the Figure 6 sphere (N_D 300,
# fig06_n_scalar) each get exactly the basis they use, computed once per mesh.
rule compute_vector_basis:
    input:
        mesh="results/meshes/{shape}_L{level}.ply",
        scalar=scalar_basis_of,
    output:
        "results/bases/{shape}_L{level}/vector_{size}_nf{n_scalar}.npz",
    log:
        "results/logs/compute_vector_basis/{shape}_L{level}_{size}_nf{n_scalar}.log",
    benchmark:
        "results/benchmarks/compute_vector_basis/{shape}_L{level}_{size}_nf{n_scalar}.tsv"
    threads: 1
    resources:
        # measured 1,023 MB peak at level 6 with N_D = 8 (two eigensolves plus the
        # Whitney sharp), 523 MB and 19 s at level 5 with N_D = 300; the (N_D, faces, 3)
        # fields and the N_D / 2 + 12 eigenvectors of each Laplacian add about
        # 6 faces x 3 N_D arrays
        mem_mb=lambda wc: mem_mb(wc.level, arrays=10)
        + mem_mb(wc.level, base=0, arrays=6, columns=3 * int(wc.size)),
        runtime=lambda wc: runtime_min(wc.level) * (1 + int(wc.size) // 100),
    script:
        "../scripts/compute_vector_basis.py"
