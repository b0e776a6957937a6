# Reduced eigenbases, computed once per mesh and truncated by the experiments:
#   results/bases/{shape}_L{level}/scalar_{N_f}.npz        (compute_scalar_basis)
#   results/bases/{shape}_L{level}/vector_{N_D}_nf{N_f}.npz (compute_vector_basis)
# The shared scalar basis of a mesh has scalar_basis_size functions (capped by the faces);
# the design figures and the fluid surfaces ask for their own N_f.
#
# threads: 1. With N threads the eigensolver solves spectrum slices side by side (the
# scripts set COVDER_THREADS from `threads`), but slices are of unequal length: in make
# paper a 2-thread basis job kept the second core busy only 17-25 % of its run and,
# since it holds both cores, serialised the workflow (one job running for half of the
# wall time). For a single large basis use --set-threads compute_scalar_basis=2.


rule compute_scalar_basis:
    input:
        mesh=res("meshes/{shape}_L{level}.ply"),
    output:
        res("bases/{shape}_L{level}/scalar_{size}.npz"),
    log:
        res("logs/compute_scalar_basis/{shape}_L{level}_{size}.log"),
    benchmark:
        res("benchmarks/compute_scalar_basis/{shape}_L{level}_{size}.tsv")
    threads: 1
    priority: P.chain_priority
    resources:
        mem_mb=EST.scalar_basis_mem,
        runtime=EST.scalar_basis_runtime,
    script:
        "../scripts/compute_scalar_basis.py"


# The fields do not depend on N_f, but the saved basis carries the N_f its operator
# matrices use (VectorBasis.load restores it), so N_f is part of the file name: the
# Figure 4 ellipsoids (N_D 8, fig04.n_scalar) and the Figure 6 sphere (N_D 300,
# fig06.n_scalar) each get exactly the basis they use, computed once per mesh. It starts
# from the mesh's shared scalar basis, the fluid surfaces' from their own N_f
# (Plan.vector_scalar_size).
rule compute_vector_basis:
    input:
        mesh=res("meshes/{shape}_L{level}.ply"),
        scalar=P.vector_basis_scalar,
    output:
        res("bases/{shape}_L{level}/vector_{size}_nf{n_scalar}.npz"),
    log:
        res("logs/compute_vector_basis/{shape}_L{level}_{size}_nf{n_scalar}.log"),
    benchmark:
        res("benchmarks/compute_vector_basis/{shape}_L{level}_{size}_nf{n_scalar}.tsv")
    threads: 1
    priority: P.chain_priority
    resources:
        mem_mb=EST.vector_basis_mem,
        runtime=EST.vector_basis_runtime,
    script:
        "../scripts/compute_vector_basis.py"
