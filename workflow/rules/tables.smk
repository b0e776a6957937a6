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


# Paper vs ours (issue 6): one row per number the paper states or plots, read from
# every table CSV that all_targets() lists (this rule's own outputs excluded).
def paper_table_inputs():
    own = set(paper_table_targets())
    return [t for t in all_targets()
            if t.startswith("results/tables/") and t.endswith(".csv") and t not in own]


rule make_paper_table:
    input:
        tables=paper_table_inputs(),
        code=covder_source("paper_table.py"),
    output:
        table="results/tables/paper_vs_ours.csv",
        markdown="results/tables/paper_vs_ours.md",
        table_provenance="results/tables/paper_vs_ours.provenance.json",
    log:
        "results/logs/make_paper_table/paper_vs_ours.log",
    benchmark:
        "results/benchmarks/make_paper_table/paper_vs_ours.tsv"
    script:
        "../scripts/make_paper_table.py"


# The tables page of the report (make report): every table with its caption and
# provenance, paper vs ours first (covder.report).
rule report_tables:
    input:
        tables=paper_table_inputs() + ["results/tables/paper_vs_ours.csv"],
        code=covder_source("report.py"),
    output:
        report("results/report/tables.html", caption="../report/tables.rst",
               category="Tables"),
    log:
        "results/logs/report_tables/tables.log",
    script:
        "../scripts/make_report_tables.py"
