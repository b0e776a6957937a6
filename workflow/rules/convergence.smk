# The Section 3.5 experiments: one job per mesh of each refinement series, the rows
# stacked into the figure's table with log-log slopes (and a provenance sidecar), then
# the figure, drawn from the saved table and the densest mesh's fields only (restyling
# never recomputes). Figure 3: config fig03; Figure 4: config fig04.

# --------------------------------------------------------------------------- Figure 3
rule run_sphere_convergence:
    input:
        mesh=res("meshes/sphere_L{level}.ply"),
        scalar=P.shared_scalar("sphere"),
    output:
        rows=res("experiments/fig03/sphere_L{level}.csv"),
        fields=res("experiments/fig03/sphere_L{level}_fields.npz"),
    params:
        n_scalars=config["fig03"]["n_scalars"],
        n_scalar_default=config["fig03"]["n_scalar_default"],
    log:
        res("logs/run_sphere_convergence/sphere_L{level}.log"),
    benchmark:
        res("benchmarks/run_sphere_convergence/sphere_L{level}.tsv")
    threads: 1
    resources:
        mem_mb=EST.mem(),
        runtime=EST.runtime(),
    script:
        "../scripts/run_sphere_convergence.py"


rule make_fig03_table:
    input:
        rows=P.experiment_paths("fig03", "sphere", config["fig03"]["levels"], ".csv"),
    output:
        table=res("tables/fig03_sphere_convergence.csv"),
        table_provenance=res("tables/fig03_sphere_convergence.provenance.json"),
        slopes=res("tables/fig03_slopes.csv"),
        slopes_provenance=res("tables/fig03_slopes.provenance.json"),
    params:
        by=["pair", "n_scalar"],
    log:
        res("logs/make_fig03_table/fig03.log"),
    benchmark:
        res("benchmarks/make_fig03_table/fig03.tsv")
    script:
        "../scripts/make_fig03_table.py"


rule plot_fig03_sphere_convergence:
    input:
        table=res("tables/fig03_sphere_convergence.csv"),
        slopes=res("tables/fig03_slopes.csv"),
        fields=P.densest("fig03", "sphere", "_fields.npz"),
        code=covder_source("covder.plots.base"),
    output:
        report(
            res("figures/fig03_sphere_convergence.png"),
            caption="../report/fig03.rst",
            category="Figure 3",
        ),
    log:
        res("logs/plot_fig03_sphere_convergence/fig03.log"),
    benchmark:
        res("benchmarks/plot_fig03_sphere_convergence/fig03.tsv")
    script:
        "../scripts/plot_fig03_sphere_convergence.py"


# --------------------------------------------------------------------------- Figure 4
rule run_ellipsoid_properties:
    input:
        mesh=res("meshes/ellipsoid_L{level}.ply"),
        scalar=P.shared_scalar("ellipsoid"),
        vector=P.shared_vector("ellipsoid", config["fig04"]["vector_basis_size"],
                               config["fig04"]["n_scalar"]),
    output:
        rows=res("experiments/fig04/ellipsoid_L{level}.csv"),
        fields=res("experiments/fig04/ellipsoid_L{level}_fields.npz"),
    params:
        n_scalar=config["fig04"]["n_scalar"],
    log:
        res("logs/run_ellipsoid_properties/ellipsoid_L{level}.log"),
    benchmark:
        res("benchmarks/run_ellipsoid_properties/ellipsoid_L{level}.tsv")
    threads: 1
    resources:
        mem_mb=EST.mem(),
        runtime=EST.runtime(),
    script:
        "../scripts/run_ellipsoid_properties.py"


rule make_fig04_table:
    input:
        rows=P.experiment_paths("fig04", "ellipsoid", config["fig04"]["levels"], ".csv"),
    output:
        table=res("tables/fig04_ellipsoid_properties.csv"),
        table_provenance=res("tables/fig04_ellipsoid_properties.provenance.json"),
        slopes=res("tables/fig04_slopes.csv"),
        slopes_provenance=res("tables/fig04_slopes.provenance.json"),
    params:
        by=["property"],
    log:
        res("logs/make_fig04_table/fig04.log"),
    benchmark:
        res("benchmarks/make_fig04_table/fig04.tsv")
    script:
        "../scripts/make_fig04_table.py"


rule plot_fig04_ellipsoid_properties:
    input:
        table=res("tables/fig04_ellipsoid_properties.csv"),
        slopes=res("tables/fig04_slopes.csv"),
        fields=P.densest("fig04", "ellipsoid", "_fields.npz"),
        code=covder_source("covder.plots.base"),
    output:
        report(
            res("figures/fig04_ellipsoid_properties.png"),
            caption="../report/fig04.rst",
            category="Figure 4",
        ),
    log:
        res("logs/plot_fig04_ellipsoid_properties/fig04.log"),
    benchmark:
        res("benchmarks/plot_fig04_ellipsoid_properties/fig04.tsv")
    script:
        "../scripts/plot_fig04_ellipsoid_properties.py"
