# Beyond the paper (issue 7, item 3): full-resolution ("hat basis") parallel transport
# with expm_multiply: config["fullres"] (covder.experiments.fullres).
#
# Per icosphere level, run_fullres_sphere transports U = (0, z, -y) along itself for
# fullres.turns turns with every configured full-resolution method; run_fullres_basis
# recomputes Figure 6's reduced-basis result (fig06.level, max(fig06.n_ds) fields,
# fig06.n_scalar) in the same workflow, with its time and memory; make_fullres_table
# joins them into results/tables/fullres_transport.csv (+ slopes over the levels);
# run_fullres_singularities transports a field with many zeros on Figure 6's mesh,
# where the basis fails; plot_fullres_transport draws from the saved files only.
# Resources (measured on a loaded 2-core machine): run_fullres_sphere 36 s / 307 MB at
# level 5 and 103 s / 545 MB at level 6; the basis row 6 s / 520 MB, the singularity
# example 17 s / 559 MB (level 5); the estimates below are about 2x that.
FULLRES = config["fullres"]
FIG06_LEVEL = config["fig06"]["level"]
FIG06_BASIS = P.basis_inputs("sphere", FIG06_LEVEL, max(config["fig06"]["n_ds"]),
                             config["fig06"]["n_scalar"])
FIG06_MEM_MB = EST.mem_mb(FIG06_LEVEL, arrays=8, columns=3 * max(config["fig06"]["n_ds"]))


rule run_fullres_sphere:
    input:
        mesh=res("meshes/sphere_L{level}.ply"),
    output:
        table=res("experiments/fullres/sphere_L{level}.csv"),
        arrays=res("experiments/fullres/sphere_L{level}.npz"),
    params:
        methods=P.fullres_methods,
        t=P.fullres_time(),
        history=FULLRES["history"],
    log:
        res("logs/run_fullres_sphere/sphere_L{level}.log"),
    benchmark:
        res("benchmarks/run_fullres_sphere/sphere_L{level}.tsv")
    threads: 1
    resources:
        # ~80 (faces x 6) float64 arrays: sparse operators, LU fill, frames, saved arrays
        mem_mb=EST.mem(arrays=80, columns=6),
        runtime=EST.fullres_runtime,
    script:
        "../scripts/run_fullres_sphere.py"


rule run_fullres_basis:
    input:
        **FIG06_BASIS,
    output:
        table=P.experiment("fullres", f"basis_L{FIG06_LEVEL}.csv"),
    params:
        t=P.fullres_time(),
        history=FULLRES["history"],
    log:
        res(f"logs/run_fullres_basis/sphere_L{FIG06_LEVEL}.log"),
    benchmark:
        res(f"benchmarks/run_fullres_basis/sphere_L{FIG06_LEVEL}.tsv")
    threads: 1
    resources:
        mem_mb=FIG06_MEM_MB,
        runtime=EST.runtime_min(FIG06_LEVEL),
    script:
        "../scripts/run_fullres_basis.py"


rule make_fullres_table:
    input:
        levels=P.experiment_paths("fullres", "sphere", P.fullres_levels(), ".csv"),
        basis=P.experiment("fullres", f"basis_L{FIG06_LEVEL}.csv"),
    output:
        table=res("tables/fullres_transport.csv"),
        table_provenance=res("tables/fullres_transport.provenance.json"),
        slopes=res("tables/fullres_slopes.csv"),
        slopes_provenance=res("tables/fullres_slopes.provenance.json"),
    log:
        res("logs/make_fullres_table/fullres.log"),
    resources:
        mem_mb=500,
        runtime=5,
    script:
        "../scripts/make_fullres_table.py"


rule run_fullres_singularities:
    input:
        **FIG06_BASIS,
    output:
        table=res("tables/fullres_singularities.csv"),
        table_provenance=res("tables/fullres_singularities.provenance.json"),
        arrays=P.experiment("fullres", f"singularities_L{FIG06_LEVEL}.npz"),
    params:
        degree=FULLRES["singular_degree"],
        methods=FULLRES["singular_methods"],
        t=P.fullres_time(),
    log:
        res(f"logs/run_fullres_singularities/sphere_L{FIG06_LEVEL}.log"),
    benchmark:
        res(f"benchmarks/run_fullres_singularities/sphere_L{FIG06_LEVEL}.tsv")
    threads: 1
    resources:
        mem_mb=FIG06_MEM_MB,
        runtime=EST.runtime_min(FIG06_LEVEL) + n_faces(FIG06_LEVEL) // 4000,
    script:
        "../scripts/run_fullres_singularities.py"


rule plot_fullres_transport:
    input:
        table=res("tables/fullres_transport.csv"),
        slopes=res("tables/fullres_slopes.csv"),
        arrays=P.experiment("fullres", f"sphere_L{FULLRES['figure_level']}.npz"),
        singular=res("tables/fullres_singularities.csv"),
        singular_arrays=P.experiment("fullres", f"singularities_L{FIG06_LEVEL}.npz"),
        code=[covder_source("covder.plots.fullres"), covder_source("covder.plots.base")],
    output:
        report(
            res("figures/beyond_fullres_transport.png"),
            caption="../report/beyond_fullres.rst",
            category="Beyond the paper",
        ),
    log:
        res("logs/plot_fullres_transport/fullres.log"),
    benchmark:
        res("benchmarks/plot_fullres_transport/fullres.tsv")
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/plot_fullres_transport.py"
