# Stage 5: drawing only. Figure rules read the saved tables and field files, so
# restyling a figure never recomputes an experiment.


rule plot_fig03_sphere_convergence:
    input:
        table="results/tables/fig03_sphere_convergence.csv",
        slopes="results/tables/fig03_slopes.csv",
        fields=lambda wc: experiment_paths(
            "fig03", "sphere", [densest(config["sphere_levels"])], "_fields.npz"
        ),
        code=covder_source("plotting.py"),
    output:
        report(
            "results/figures/fig03_sphere_convergence.png",
            caption="../report/fig03.rst",
            category="Figure 3",
        ),
    log:
        "results/logs/plot_fig03_sphere_convergence/fig03.log",
    benchmark:
        "results/benchmarks/plot_fig03_sphere_convergence/fig03.tsv"
    script:
        "../scripts/plot_fig03_sphere_convergence.py"


rule plot_fig04_ellipsoid_properties:
    input:
        table="results/tables/fig04_ellipsoid_properties.csv",
        slopes="results/tables/fig04_slopes.csv",
        fields=lambda wc: experiment_paths(
            "fig04", "ellipsoid", [densest(config["ellipsoid_levels"])], "_fields.npz"
        ),
        code=covder_source("plotting.py"),
    output:
        report(
            "results/figures/fig04_ellipsoid_properties.png",
            caption="../report/fig04.rst",
            category="Figure 4",
        ),
    log:
        "results/logs/plot_fig04_ellipsoid_properties/fig04.log",
    benchmark:
        "results/benchmarks/plot_fig04_ellipsoid_properties/fig04.tsv"
    script:
        "../scripts/plot_fig04_ellipsoid_properties.py"
