# Geometry from operators (Sections 2.3, 4.2-4.4): the geodesic parallels of a surface of
# revolution (Figure 2), parallel transport on the unit sphere (Figure 6) with the lemma
# checks, on a mesh whose flow lines merge (Figure 7), and the local parameterization from
# commuting flows (Figure 8): config fig02, fig06, fig07, fig08.
#
# Each experiment runs on one mesh, so its rule writes the figure's table (with a
# provenance sidecar) next to the raw arrays the figure is drawn from; the plot rule
# after it only reads those two files, and lists the drawing code as an input, so
# restyling redraws without recomputing. Meshes and bases are shared: Figure 6 and the
# lemma checks use the same sphere basis, and the Figure 6 / Figure 8 meshes and scalar
# bases are those of Figures 3 / 4.
# Resources: measured peaks at the full config are 520 MB / 5 s (Figure 6), 550 MB /
# 4 s (lemma checks), 490 MB / 15 s under load (Figure 7, with its flow-line transport of every
# face), 216 MB / 2 s (Figure 8) and
# 186 MB / 2 s (Figure 2); the estimates below are 2.5-4x that (they use the
# icosphere face count of the level).
FIG02, FIG06, FIG07, FIG08 = (config[f] for f in ("fig02", "fig06", "fig07", "fig08"))
FIG07_SHAPE, FIG07_LEVEL = P.fig07_mesh()
TRANSPORT_PLOT_CODE = [covder_source("covder.plots.transport"),
                       covder_source("covder.plots.base")]


# --------------------------------------------------------------------------- Figure 2
rule run_geodesic_parallels:
    input:
        mesh=P.mesh("revolution", FIG02["level"]),
        # full resolution (fig02.n_scalar 0) needs no basis
        scalar=[P.scalar_basis("revolution", FIG02["level"])] if FIG02["n_scalar"] else [],
    output:
        table=res("tables/fig02_geodesic_parallels.csv"),
        table_provenance=res("tables/fig02_geodesic_parallels.provenance.json"),
        arrays=P.experiment("fig02", f"revolution_L{FIG02['level']}.npz"),
    params:
        n_scalar=FIG02["n_scalar"],
    log:
        res(f"logs/run_geodesic_parallels/revolution_L{FIG02['level']}.log"),
    benchmark:
        res(f"benchmarks/run_geodesic_parallels/revolution_L{FIG02['level']}.tsv")
    threads: 1
    resources:
        mem_mb=EST.mem_mb(FIG02["level"]),
        runtime=EST.runtime_min(FIG02["level"]),
    script:
        "../scripts/run_geodesic_parallels.py"


rule plot_fig02_geodesic_parallels:
    input:
        table=res("tables/fig02_geodesic_parallels.csv"),
        arrays=P.experiment("fig02", f"revolution_L{FIG02['level']}.npz"),
        code=TRANSPORT_PLOT_CODE,
    output:
        report(
            res("figures/fig02_geodesic_parallels.png"),
            caption="../report/fig02.rst",
            category="Figure 2",
        ),
    log:
        res("logs/plot_fig02_geodesic_parallels/fig02.log"),
    benchmark:
        res("benchmarks/plot_fig02_geodesic_parallels/fig02.tsv")
    script:
        "../scripts/plot_fig02_geodesic_parallels.py"


# --------------------------------------------------------------------------- Figure 6
rule run_sphere_transport:
    input:
        **P.basis_inputs("sphere", FIG06["level"], max(FIG06["n_ds"]), FIG06["n_scalar"]),
    output:
        table=res("tables/fig06_transport.csv"),
        table_provenance=res("tables/fig06_transport.provenance.json"),
        arrays=P.experiment("fig06", f"sphere_L{FIG06['level']}.npz"),
    params:
        n_ds=FIG06["n_ds"],
    log:
        res(f"logs/run_sphere_transport/sphere_L{FIG06['level']}.log"),
    benchmark:
        res(f"benchmarks/run_sphere_transport/sphere_L{FIG06['level']}.tsv")
    threads: 1
    resources:
        mem_mb=EST.mem_mb(FIG06["level"], arrays=8, columns=3 * max(FIG06["n_ds"])),
        runtime=EST.runtime_min(FIG06["level"]),
    script:
        "../scripts/run_sphere_transport.py"


rule run_lemma_checks:
    input:
        **P.basis_inputs("sphere", FIG06["level"], max(FIG06["n_ds"]), FIG06["n_scalar"]),
    output:
        table=res("tables/lemma_checks.csv"),
        table_provenance=res("tables/lemma_checks.provenance.json"),
    log:
        res(f"logs/run_lemma_checks/sphere_L{FIG06['level']}.log"),
    benchmark:
        res(f"benchmarks/run_lemma_checks/sphere_L{FIG06['level']}.tsv")
    threads: 1
    resources:
        mem_mb=EST.mem_mb(FIG06["level"], arrays=6, columns=3 * max(FIG06["n_ds"])),
        runtime=EST.runtime_min(FIG06["level"]),
    script:
        "../scripts/run_lemma_checks.py"


rule plot_fig06_parallel_transport:
    input:
        table=res("tables/fig06_transport.csv"),
        arrays=P.experiment("fig06", f"sphere_L{FIG06['level']}.npz"),
        code=TRANSPORT_PLOT_CODE,
    output:
        report(
            res("figures/fig06_parallel_transport.png"),
            caption="../report/fig06.rst",
            category="Figure 6",
        ),
    log:
        res("logs/plot_fig06_parallel_transport/fig06.log"),
    benchmark:
        res("benchmarks/plot_fig06_parallel_transport/fig06.tsv")
    script:
        "../scripts/plot_fig06_parallel_transport.py"


# --------------------------------------------------------------------------- Figure 7
rule run_transport_smoothness:
    input:
        **P.basis_inputs(FIG07_SHAPE, FIG07_LEVEL, FIG07["vector_basis_size"],
                         FIG07["n_scalar"]),
    output:
        table=res("tables/fig07_transport_smoothness.csv"),
        table_provenance=res("tables/fig07_transport_smoothness.provenance.json"),
        arrays=P.experiment("fig07", f"{FIG07_SHAPE}_L{FIG07_LEVEL}.npz"),
    params:
        mesh=FIG07["mesh"],
        field=FIG07["field"],
        killing_fields=FIG07["killing_fields"],
        n_ds=FIG07["n_ds"],
    log:
        res(f"logs/run_transport_smoothness/{FIG07_SHAPE}_L{FIG07_LEVEL}.log"),
    benchmark:
        res(f"benchmarks/run_transport_smoothness/{FIG07_SHAPE}_L{FIG07_LEVEL}.tsv")
    threads: 1
    resources:
        mem_mb=EST.mem_mb(FIG07_LEVEL, arrays=6, columns=3 * FIG07["vector_basis_size"],
                          shape=FIG07_SHAPE),
        runtime=EST.runtime_min(FIG07_LEVEL, shape=FIG07_SHAPE),
    script:
        "../scripts/run_transport_smoothness.py"


rule plot_fig07_irregular_transport:
    input:
        table=res("tables/fig07_transport_smoothness.csv"),
        arrays=P.experiment("fig07", f"{FIG07_SHAPE}_L{FIG07_LEVEL}.npz"),
        code=TRANSPORT_PLOT_CODE,
    output:
        report(
            res("figures/fig07_irregular_transport.png"),
            caption="../report/fig07.rst",
            category="Figure 7",
        ),
    log:
        res("logs/plot_fig07_irregular_transport/fig07.log"),
    benchmark:
        res("benchmarks/plot_fig07_irregular_transport/fig07.tsv")
    script:
        "../scripts/plot_fig07_irregular_transport.py"


# --------------------------------------------------------------------------- Figure 8
rule run_local_parameterization:
    input:
        **P.basis_inputs("ellipsoid", FIG08["level"], FIG08["vector_basis_size"],
                         FIG08["n_scalar"]),
    output:
        table=res("tables/fig08_parameterization.csv"),
        table_provenance=res("tables/fig08_parameterization.provenance.json"),
        arrays=P.experiment("fig08", f"ellipsoid_L{FIG08['level']}.npz"),
    params:
        axes=config["ellipsoid_axes"],
        lams=FIG08["lams"],
    log:
        res(f"logs/run_local_parameterization/ellipsoid_L{FIG08['level']}.log"),
    benchmark:
        res(f"benchmarks/run_local_parameterization/ellipsoid_L{FIG08['level']}.tsv")
    threads: 1
    resources:
        mem_mb=EST.mem_mb(FIG08["level"], arrays=6, columns=3 * FIG08["vector_basis_size"]),
        runtime=EST.runtime_min(FIG08["level"]),
    script:
        "../scripts/run_local_parameterization.py"


rule plot_fig08_local_parameterization:
    input:
        table=res("tables/fig08_parameterization.csv"),
        arrays=P.experiment("fig08", f"ellipsoid_L{FIG08['level']}.npz"),
        code=TRANSPORT_PLOT_CODE,
    output:
        report(
            res("figures/fig08_local_parameterization.png"),
            caption="../report/fig08.rst",
            category="Figure 8",
        ),
    log:
        res("logs/plot_fig08_local_parameterization/fig08.log"),
    benchmark:
        res("benchmarks/plot_fig08_local_parameterization/fig08.tsv")
    script:
        "../scripts/plot_fig08_local_parameterization.py"
