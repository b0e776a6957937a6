# Issue 12: the unit sphere and the ellipsoid triangulated badly (covder.rough), with
# the paper's Hodge bases, the default (P1 on non-Delaunay meshes) and the peers:
# config["rough_meshes"]. One job per mesh, stacked into rough_meshes.csv, one figure.

rule run_rough_mesh:
    output:
        row="results/experiments/rough_meshes/{name}.csv",
        arrays="results/experiments/rough_meshes/{name}.npz",
    wildcard_constraints:
        name=choice_pattern(ROUGH["meshes"]),
    params:
        cfg=ROUGH,
    log:
        "results/logs/run_rough_mesh/{name}.log",
    benchmark:
        "results/benchmarks/run_rough_mesh/{name}.tsv"
    threads: 1
    resources:
        mem_mb=mem_mb(ROUGH["level"], arrays=8, columns=3 * ROUGH["n_vector"]),
        runtime=5 + 2 * runtime_min(ROUGH["level"]),
    script:
        "../scripts/run_rough_mesh.py"


rule make_rough_table:
    input:
        rows=expand("results/experiments/rough_meshes/{name}.csv", name=ROUGH["meshes"]),
    output:
        table="results/tables/rough_meshes.csv",
        provenance="results/tables/rough_meshes.provenance.json",
    log:
        "results/logs/make_rough_table/rough_meshes.log",
    script:
        "../scripts/make_rough_table.py"


rule plot_rough_meshes:
    input:
        table="results/tables/rough_meshes.csv",
        arrays=f"results/experiments/rough_meshes/{ROUGH['drawn']}.npz",
        code=covder_source("rough_plots.py"),
    output:
        report("results/figures/rough_meshes.png", caption="../report/rough_meshes.rst",
               category="Beyond the paper"),
    params:
        drawn=ROUGH["drawn"],
    log:
        "results/logs/plot_rough_meshes/rough_meshes.log",
    script:
        "../scripts/plot_rough_meshes.py"
