# Stage 3b: geometry from operators (Sections 2.3, 4.2-4.4): parallel transport on the
# unit sphere (Figure 6) and on an irregular sphere (Figure 7), the lemma checks, the
# geodesic parallels of a surface of revolution (Figure 2) and the local
# parameterization from commuting flows (Figure 8); then their figures.
#
# Each experiment runs on one mesh, so its rule writes the figure's table (with a
# provenance sidecar) next to the raw arrays the figure is drawn from; the plot rules
# at the end only read those two files. Meshes and bases come from meshes.smk and
# bases.smk and are shared: Figure 6 and the lemma checks use the same sphere basis,
# and the Figure 6 / Figure 8 meshes and scalar bases are those of Figures 3 / 4.
# Resources: measured peaks at the full config are 520 MB / 5 s (Figure 6), 550 MB /
# 4 s (lemma checks), 365 MB / 3 s (Figure 7), 216 MB / 2 s (Figure 8) and
# 186 MB / 2 s (Figure 2); the estimates below are 2.5-4x that (they use the
# icosphere face count of the level).


rule run_sphere_transport:
    input:
        mesh=mesh_path("sphere", config["fig06_level"]),
        scalar=scalar_basis_path("sphere", config["fig06_level"]),
        vector=vector_basis_path("sphere", config["fig06_level"], max(config["fig06_n_ds"]),
                                 config["fig06_n_scalar"]),
    output:
        table="results/tables/fig06_transport.csv",
        table_provenance="results/tables/fig06_transport.provenance.json",
        arrays=f"results/experiments/fig06/sphere_L{config['fig06_level']}.npz",
    params:
        n_ds=config["fig06_n_ds"],
    log:
        f"results/logs/run_sphere_transport/sphere_L{config['fig06_level']}.log",
    benchmark:
        f"results/benchmarks/run_sphere_transport/sphere_L{config['fig06_level']}.tsv"
    threads: 1
    resources:
        mem_mb=mem_mb(config["fig06_level"], arrays=8, columns=3 * max(config["fig06_n_ds"])),
        runtime=runtime_min(config["fig06_level"]),
    script:
        "../scripts/run_sphere_transport.py"


rule run_lemma_checks:
    input:
        mesh=mesh_path("sphere", config["fig06_level"]),
        scalar=scalar_basis_path("sphere", config["fig06_level"]),
        vector=vector_basis_path("sphere", config["fig06_level"], max(config["fig06_n_ds"]),
                                 config["fig06_n_scalar"]),
    output:
        table="results/tables/lemma_checks.csv",
        table_provenance="results/tables/lemma_checks.provenance.json",
    log:
        f"results/logs/run_lemma_checks/sphere_L{config['fig06_level']}.log",
    benchmark:
        f"results/benchmarks/run_lemma_checks/sphere_L{config['fig06_level']}.tsv"
    threads: 1
    resources:
        mem_mb=mem_mb(config["fig06_level"], arrays=6, columns=3 * max(config["fig06_n_ds"])),
        runtime=runtime_min(config["fig06_level"]),
    script:
        "../scripts/run_lemma_checks.py"


rule run_transport_smoothness:
    input:
        mesh=mesh_path(*fig07_mesh()),
        scalar=scalar_basis_path(*fig07_mesh()),
        vector=vector_basis_path(*fig07_mesh(), config["fig07_vector_basis_size"],
                                 config["fig07_n_scalar"]),
    output:
        table="results/tables/fig07_transport_smoothness.csv",
        table_provenance="results/tables/fig07_transport_smoothness.provenance.json",
        arrays="results/experiments/fig07/{}_L{}.npz".format(*fig07_mesh()),
    params:
        field=config["fig07_field"],
        killing_fields=config["fig07_killing_fields"],
    log:
        "results/logs/run_transport_smoothness/{}_L{}.log".format(*fig07_mesh()),
    benchmark:
        "results/benchmarks/run_transport_smoothness/{}_L{}.tsv".format(*fig07_mesh())
    threads: 1
    resources:
        mem_mb=mem_mb(fig07_mesh()[1], arrays=6, columns=3 * config["fig07_vector_basis_size"],
                      shape=fig07_mesh()[0]),
        runtime=runtime_min(fig07_mesh()[1], shape=fig07_mesh()[0]),
    script:
        "../scripts/run_transport_smoothness.py"


rule run_geodesic_parallels:
    input:
        mesh=mesh_path("revolution", config["fig02_level"]),
        # full resolution (fig02_n_scalar 0) needs no basis
        scalar=[scalar_basis_path("revolution", config["fig02_level"])]
        if config["fig02_n_scalar"]
        else [],
    output:
        table="results/tables/fig02_geodesic_parallels.csv",
        table_provenance="results/tables/fig02_geodesic_parallels.provenance.json",
        arrays=f"results/experiments/fig02/revolution_L{config['fig02_level']}.npz",
    params:
        n_scalar=config["fig02_n_scalar"],
    log:
        f"results/logs/run_geodesic_parallels/revolution_L{config['fig02_level']}.log",
    benchmark:
        f"results/benchmarks/run_geodesic_parallels/revolution_L{config['fig02_level']}.tsv"
    threads: 1
    resources:
        mem_mb=mem_mb(config["fig02_level"]),
        runtime=runtime_min(config["fig02_level"]),
    script:
        "../scripts/run_geodesic_parallels.py"


rule run_local_parameterization:
    input:
        mesh=mesh_path("ellipsoid", config["fig08_level"]),
        scalar=scalar_basis_path("ellipsoid", config["fig08_level"]),
        vector=vector_basis_path("ellipsoid", config["fig08_level"],
                                 config["fig08_vector_basis_size"], config["fig08_n_scalar"]),
    output:
        table="results/tables/fig08_parameterization.csv",
        table_provenance="results/tables/fig08_parameterization.provenance.json",
        arrays=f"results/experiments/fig08/ellipsoid_L{config['fig08_level']}.npz",
    params:
        axes=config["ellipsoid_axes"],
        lams=config["fig08_lams"],
    log:
        f"results/logs/run_local_parameterization/ellipsoid_L{config['fig08_level']}.log",
    benchmark:
        f"results/benchmarks/run_local_parameterization/ellipsoid_L{config['fig08_level']}.tsv"
    threads: 1
    resources:
        mem_mb=mem_mb(config["fig08_level"], arrays=6,
                      columns=3 * config["fig08_vector_basis_size"]),
        runtime=runtime_min(config["fig08_level"]),
    script:
        "../scripts/run_local_parameterization.py"


# --------------------------------------------------------------------------- drawing
# Figure rules read the saved table and arrays only, and list the drawing code as an
# input, so restyling redraws without recomputing.
TRANSPORT_PLOT_CODE = [covder_source("transport_plots.py"), covder_source("plotting.py")]


rule plot_fig02_geodesic_parallels:
    input:
        table="results/tables/fig02_geodesic_parallels.csv",
        arrays=f"results/experiments/fig02/revolution_L{config['fig02_level']}.npz",
        code=TRANSPORT_PLOT_CODE,
    output:
        report(
            "results/figures/fig02_geodesic_parallels.png",
            caption="../report/fig02.rst",
            category="Figure 2",
        ),
    log:
        "results/logs/plot_fig02_geodesic_parallels/fig02.log",
    benchmark:
        "results/benchmarks/plot_fig02_geodesic_parallels/fig02.tsv"
    script:
        "../scripts/plot_fig02_geodesic_parallels.py"


rule plot_fig06_parallel_transport:
    input:
        table="results/tables/fig06_transport.csv",
        arrays=f"results/experiments/fig06/sphere_L{config['fig06_level']}.npz",
        code=TRANSPORT_PLOT_CODE,
    output:
        report(
            "results/figures/fig06_parallel_transport.png",
            caption="../report/fig06.rst",
            category="Figure 6",
        ),
    log:
        "results/logs/plot_fig06_parallel_transport/fig06.log",
    benchmark:
        "results/benchmarks/plot_fig06_parallel_transport/fig06.tsv"
    script:
        "../scripts/plot_fig06_parallel_transport.py"


rule plot_fig07_irregular_transport:
    input:
        table="results/tables/fig07_transport_smoothness.csv",
        arrays="results/experiments/fig07/{}_L{}.npz".format(*fig07_mesh()),
        code=TRANSPORT_PLOT_CODE,
    output:
        report(
            "results/figures/fig07_irregular_transport.png",
            caption="../report/fig07.rst",
            category="Figure 7",
        ),
    log:
        "results/logs/plot_fig07_irregular_transport/fig07.log",
    benchmark:
        "results/benchmarks/plot_fig07_irregular_transport/fig07.tsv"
    script:
        "../scripts/plot_fig07_irregular_transport.py"


rule plot_fig08_local_parameterization:
    input:
        table="results/tables/fig08_parameterization.csv",
        arrays=f"results/experiments/fig08/ellipsoid_L{config['fig08_level']}.npz",
        code=TRANSPORT_PLOT_CODE,
    output:
        report(
            "results/figures/fig08_local_parameterization.png",
            caption="../report/fig08.rst",
            category="Figure 8",
        ),
    log:
        "results/logs/plot_fig08_local_parameterization/fig08.log",
    benchmark:
        "results/benchmarks/plot_fig08_local_parameterization/fig08.tsv"
    script:
        "../scripts/plot_fig08_local_parameterization.py"
