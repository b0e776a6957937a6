# Stage 4: the per-level rows stacked into one table per figure, with log-log slopes
# and a provenance sidecar (versions, git commit, resolved config) per table.


rule make_fig03_table:
    input:
        rows=experiment_paths("fig03", "sphere", config["sphere_levels"], ".csv"),
    output:
        table="results/tables/fig03_sphere_convergence.csv",
        table_provenance="results/tables/fig03_sphere_convergence.provenance.json",
        slopes="results/tables/fig03_slopes.csv",
        slopes_provenance="results/tables/fig03_slopes.provenance.json",
    params:
        by=["pair", "n_scalar"],
    log:
        "results/logs/make_fig03_table/fig03.log",
    benchmark:
        "results/benchmarks/make_fig03_table/fig03.tsv"
    script:
        "../scripts/make_table.py"


rule make_fig04_table:
    input:
        rows=experiment_paths("fig04", "ellipsoid", config["ellipsoid_levels"], ".csv"),
    output:
        table="results/tables/fig04_ellipsoid_properties.csv",
        table_provenance="results/tables/fig04_ellipsoid_properties.provenance.json",
        slopes="results/tables/fig04_slopes.csv",
        slopes_provenance="results/tables/fig04_slopes.provenance.json",
    params:
        by=["property"],
    log:
        "results/logs/make_fig04_table/fig04.log",
    benchmark:
        "results/benchmarks/make_fig04_table/fig04.tsv"
    script:
        "../scripts/make_table.py"
