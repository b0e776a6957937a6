# Section 5.1, limitations (issue 24): how ∇̃_U V and the parallel transport change when
# the mesh moves rigidly (a closed mesh and its rotated, shifted image) and when it bends
# isometrically (a flat strip and the same strip folded onto a cylinder), against N_f and
# h, with the face-based and the P1 gradient (covder.experiments.invariance):
# config["invariance"]. One job per deformation, stacked into invariance.csv, one
# figure. Every basis is computed in the job, on both meshes (the point is to recompute
# it on the moved one). Measured peaks: about 300 MB and 10-20 s each.
INV = config["invariance"]
INV_RIGID_MESH = P.mesh(INV["rigid"]["shape"], INV["rigid"]["level"])


rule run_invariance_rigid:
    input:
        mesh=INV_RIGID_MESH,
    output:
        row=res("experiments/invariance/rigid.csv"),
    params:
        cfg=INV["rigid"],
    log:
        res("logs/run_invariance_rigid/invariance.log"),
    benchmark:
        res("benchmarks/run_invariance_rigid/invariance.tsv")
    threads: 1
    resources:
        mem_mb=1500,
        runtime=15,
    script:
        "../scripts/run_invariance_rigid.py"


rule run_invariance_cylinder:
    output:
        row=res("experiments/invariance/cylinder.csv"),
    params:
        cfg=INV["cylinder"],
    log:
        res("logs/run_invariance_cylinder/invariance.log"),
    benchmark:
        res("benchmarks/run_invariance_cylinder/invariance.tsv")
    threads: 1
    resources:
        mem_mb=1500,
        runtime=15,
    script:
        "../scripts/run_invariance_cylinder.py"


rule make_invariance_table:
    input:
        rows=[res("experiments/invariance/rigid.csv"),
              res("experiments/invariance/cylinder.csv")],
    output:
        table=res("tables/invariance.csv"),
        provenance=res("tables/invariance.provenance.json"),
    log:
        res("logs/make_invariance_table/invariance.log"),
    script:
        "../scripts/make_invariance_table.py"


rule plot_invariance:
    input:
        table=res("tables/invariance.csv"),
        code=covder_source("covder.plots.invariance"),
    output:
        report(res("figures/invariance.png"), caption="../report/invariance.rst",
               category="Section 5.1 limitations"),
    log:
        res("logs/plot_invariance/invariance.log"),
    script:
        "../scripts/plot_invariance.py"
