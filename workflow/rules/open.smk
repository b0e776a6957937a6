# Issue 15: open surfaces (covder.experiments.open_surfaces): a hemisphere (octasphere and
# jittered), a flat disk and an annulus against their analytic answers, and pymeshlab's
# open bunny scan: config["open_surfaces"]. One job per surface, stacked into
# open_surfaces.csv, one figure.
OPEN = config["open_surfaces"]


rule run_open_surface:
    output:
        row=res("experiments/open_surfaces/{surface}.csv"),
        arrays=res("experiments/open_surfaces/{surface}.npz"),
    wildcard_constraints:
        surface=choice_pattern(OPEN["surfaces"]),
    params:
        cfg=OPEN,
    log:
        res("logs/run_open_surface/{surface}.log"),
    benchmark:
        res("benchmarks/run_open_surface/{surface}.tsv")
    threads: 1
    resources:
        mem_mb=EST.mem_mb(OPEN["level"], arrays=8, columns=3 * OPEN["n_vector"]),
        runtime=5 + 2 * EST.runtime_min(OPEN["level"]),
    script:
        "../scripts/run_open_surface.py"


rule make_open_table:
    input:
        rows=expand(res("experiments/open_surfaces/{surface}.csv"), surface=OPEN["surfaces"]),
    output:
        table=res("tables/open_surfaces.csv"),
        provenance=res("tables/open_surfaces.provenance.json"),
    log:
        res("logs/make_open_table/open_surfaces.log"),
    script:
        "../scripts/make_open_table.py"


rule plot_open_surfaces:
    input:
        table=res("tables/open_surfaces.csv"),
        arrays=P.experiment("open_surfaces", f"{OPEN['drawn']}.npz"),
        code=covder_source("covder.plots.open_surfaces"),
    output:
        report(res("figures/open_surfaces.png"), caption="../report/open_surfaces.rst",
               category="Beyond the paper"),
    params:
        drawn=OPEN["drawn"],
    log:
        res("logs/plot_open_surfaces/open_surfaces.log"),
    script:
        "../scripts/plot_open_surfaces.py"
