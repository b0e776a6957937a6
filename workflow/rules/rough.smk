# Issue 12: the unit sphere and the ellipsoid triangulated badly (covder.shapes.rough),
# with the paper's Hodge bases, the default (P1 on non-Delaunay meshes) and the peers:
# config["rough_meshes"]. One job per mesh, stacked into rough_meshes.csv, one figure.
ROUGH = config["rough_meshes"]


rule run_rough_mesh:
    output:
        row=res("experiments/rough_meshes/{name}.csv"),
        arrays=res("experiments/rough_meshes/{name}.npz"),
    wildcard_constraints:
        name=choice_pattern(ROUGH["meshes"]),
    params:
        cfg=ROUGH,
    log:
        res("logs/run_rough_mesh/{name}.log"),
    benchmark:
        res("benchmarks/run_rough_mesh/{name}.tsv")
    threads: 1
    resources:
        mem_mb=EST.mem_mb(ROUGH["level"], arrays=8, columns=3 * ROUGH["n_vector"]),
        runtime=5 + 2 * EST.runtime_min(ROUGH["level"]),
    script:
        "../scripts/run_rough_mesh.py"


rule make_rough_table:
    input:
        rows=expand(res("experiments/rough_meshes/{name}.csv"), name=ROUGH["meshes"]),
    output:
        table=res("tables/rough_meshes.csv"),
        provenance=res("tables/rough_meshes.provenance.json"),
    log:
        res("logs/make_rough_table/rough_meshes.log"),
    script:
        "../scripts/make_rough_table.py"


rule plot_rough_meshes:
    input:
        table=res("tables/rough_meshes.csv"),
        arrays=P.experiment("rough_meshes", f"{ROUGH['drawn']}.npz"),
        code=covder_source("covder.plots.rough"),
    output:
        report(res("figures/rough_meshes.png"), caption="../report/rough_meshes.rst",
               category="Beyond the paper"),
    params:
        drawn=ROUGH["drawn"],
    log:
        res("logs/plot_rough_meshes/rough_meshes.log"),
    script:
        "../scripts/plot_rough_meshes.py"
