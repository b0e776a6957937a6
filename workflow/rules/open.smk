# Issue 15: open surfaces (covder.open_surfaces): a hemisphere (octasphere and jittered),
# a flat disk and an annulus against their analytic answers, and pymeshlab's open bunny
# scan: config["open_surfaces"]. One job per surface, stacked into open_surfaces.csv,
# one figure.


rule run_open_surface:
    output:
        row="results/experiments/open_surfaces/{surface}.csv",
        arrays="results/experiments/open_surfaces/{surface}.npz",
    wildcard_constraints:
        surface=choice_pattern(OPEN["surfaces"]),
    params:
        cfg=OPEN,
    log:
        "results/logs/run_open_surface/{surface}.log",
    benchmark:
        "results/benchmarks/run_open_surface/{surface}.tsv"
    threads: 1
    resources:
        mem_mb=mem_mb(OPEN["level"], arrays=8, columns=3 * OPEN["n_vector"]),
        runtime=5 + 2 * runtime_min(OPEN["level"]),
    script:
        "../scripts/run_open_surface.py"


rule make_open_table:
    input:
        rows=expand("results/experiments/open_surfaces/{surface}.csv",
                    surface=OPEN["surfaces"]),
    output:
        table="results/tables/open_surfaces.csv",
        provenance="results/tables/open_surfaces.provenance.json",
    log:
        "results/logs/make_open_table/open_surfaces.log",
    script:
        "../scripts/make_open_table.py"


rule plot_open_surfaces:
    input:
        table="results/tables/open_surfaces.csv",
        arrays=f"results/experiments/open_surfaces/{OPEN['drawn']}.npz",
        code=covder_source("open_plots.py"),
    output:
        report("results/figures/open_surfaces.png", caption="../report/open_surfaces.rst",
               category="Beyond the paper"),
    params:
        drawn=OPEN["drawn"],
    log:
        "results/logs/plot_open_surfaces/open_surfaces.log",
    script:
        "../scripts/plot_open_surfaces.py"
