# Vector-field design (Section 5.2): the smoothest field on the unit sphere beside
# Knöppel-style peers (Figure 12 and its table), as-Killing-as-possible fields (Figure 5),
# smoothest fields on a few shapes (Figure 11), as-gradient fields on the Oloid with the
# geodesic curvature of their flow lines (Figure 9) and the symmetry trade-off
# (Figure 10). Library: covder.experiments.design, covder.plots.design.
#
# Config: the `design:` block of config/config.yaml (schema: properties.design); the
# inputs are Plan.design_inputs (covder.tools.workflow).
#
# Meshes (make_mesh): the sphere levels are Figure 3's; ellipsoid, spheroid (1, 1, 0.7),
# torus, Oloid and cow from covder.shapes.make (the cow ignores the level, which only
# names the file). Bases: the design N_f is a scalar basis of its own size
# (compute_scalar_basis takes any size); the vector basis is the shared
# vector_{N_D}_nf{shared N_f} file — its saved N_f is not used, the experiments re-bind
# the fields to the design scalar basis (covder.experiments.design.load_design_basis).
#
# Resources (measured, one thread): sphere level 5 with N_D = 100, N_f = 400 (sweep)
# and both peers <= 1.2 GB, ~40 s; Oloid level 4 ~25 s of CPU (three constant-norm runs);
# the cow with N_f = 600 ~5 s after its scalar basis (~25 s). Estimates below are 2-4x
# that.
DESIGN_PLOT_CODE = covder_source("covder.plots.design")
OLOID_LEVEL = P.design_level("oloid")
FIG10_SHAPE = DESIGN["fig10_shape"]


# --------------------------------------------------------------------------- Figure 12
rule run_design_sphere:
    input:
        unpack(P.design_sphere_inputs),
    output:
        row=res("experiments/fig12/sphere_L{level}.csv"),
        sweep=res("experiments/fig12/sphere_L{level}_sweep.csv"),
        arrays=res("experiments/fig12/sphere_L{level}.npz"),
    params:
        n_fields=DESIGN["sphere_n_fields"],
        n_scalar=DESIGN["sphere_n_scalar"],
        n_scalar_sweep=DESIGN["sphere_n_scalar_sweep"],
        operator_fields=DESIGN["operator_fields"],
        peers=DESIGN["peers"],
    log:
        res("logs/run_design_sphere/sphere_L{level}.log"),
    benchmark:
        res("benchmarks/run_design_sphere/sphere_L{level}.tsv")
    threads: 1
    resources:
        mem_mb=EST.mem(arrays=8, columns=400, extra=1000),
        runtime=EST.runtime(factor=2),
    script:
        "../scripts/run_design_sphere.py"


rule make_fig12_table:
    input:
        table=P.experiment_paths("fig12", "sphere", DESIGN["sphere_levels"], ".csv"),
        sweep=P.experiment_paths("fig12", "sphere", DESIGN["sphere_levels"], "_sweep.csv"),
    output:
        table=res("tables/fig12_dirichlet_energy.csv"),
        table_provenance=res("tables/fig12_dirichlet_energy.provenance.json"),
        sweep=res("tables/fig12_n_scalar_sweep.csv"),
        sweep_provenance=res("tables/fig12_n_scalar_sweep.provenance.json"),
    log:
        res("logs/make_fig12_table/fig12.log"),
    script:
        "../scripts/make_fig12_table.py"


rule plot_fig12_sphere:
    input:
        table=res("tables/fig12_dirichlet_energy.csv"),
        arrays=P.experiment("fig12", f"sphere_L{max(DESIGN['sphere_levels'])}.npz"),
        code=DESIGN_PLOT_CODE,
    output:
        report(res("figures/fig12_sphere.png"), caption="../report/fig12.rst",
               category="Figure 12"),
    params:
        peers=DESIGN["peers"],
    log:
        res("logs/plot_fig12_sphere/fig12.log"),
    benchmark:
        res("benchmarks/plot_fig12_sphere/fig12.tsv")
    script:
        "../scripts/plot_fig12_sphere.py"


# --------------------------------------------------------------------------- Figure 5
rule run_design_killing:
    input:
        unpack(P.design_inputs_of),
    output:
        rows=res("experiments/fig05/{shape}.csv"),
        arrays=res("experiments/fig05/{shape}.npz"),
    params:
        spec=P.design_shape,
        n_count=DESIGN["fig05_count"],
        operator_fields=0,
    log:
        res("logs/run_design_killing/{shape}.log"),
    benchmark:
        res("benchmarks/run_design_killing/{shape}.tsv")
    threads: 1
    resources:
        mem_mb=EST.design_mem,
        runtime=EST.design_runtime,
    script:
        "../scripts/run_design_killing.py"


rule make_fig05_table:
    input:
        table=expand(res("experiments/fig05/{shape}.csv"), shape=DESIGN["fig05_shapes"]),
    output:
        table=res("tables/fig05_killing.csv"),
        table_provenance=res("tables/fig05_killing.provenance.json"),
    log:
        res("logs/make_fig05_table/fig05.log"),
    script:
        "../scripts/make_fig05_table.py"


rule plot_fig05_killing:
    input:
        table=res("tables/fig05_killing.csv"),
        arrays=expand(res("experiments/fig05/{shape}.npz"), shape=DESIGN["fig05_shapes"]),
        code=DESIGN_PLOT_CODE,
    output:
        report(res("figures/fig05_killing.png"), caption="../report/fig05.rst",
               category="Figure 5"),
    params:
        shapes=DESIGN["fig05_shapes"],
    log:
        res("logs/plot_fig05_killing/fig05.log"),
    benchmark:
        res("benchmarks/plot_fig05_killing/fig05.tsv")
    script:
        "../scripts/plot_fig05_killing.py"


# --------------------------------------------------------------------------- Figure 11
rule run_design_smoothest:
    input:
        unpack(P.design_inputs_of),
    output:
        rows=res("experiments/fig11/{shape}.csv"),
        arrays=res("experiments/fig11/{shape}.npz"),
    params:
        spec=P.design_shape,
        n_count=DESIGN["fig11_count"],
    log:
        res("logs/run_design_smoothest/{shape}.log"),
    benchmark:
        res("benchmarks/run_design_smoothest/{shape}.tsv")
    threads: 1
    resources:
        mem_mb=EST.design_mem,
        runtime=EST.design_runtime,
    script:
        "../scripts/run_design_smoothest.py"


rule make_fig11_table:
    input:
        table=expand(res("experiments/fig11/{shape}.csv"), shape=DESIGN["fig11_shapes"]),
    output:
        table=res("tables/fig11_smoothest.csv"),
        table_provenance=res("tables/fig11_smoothest.provenance.json"),
    log:
        res("logs/make_fig11_table/fig11.log"),
    script:
        "../scripts/make_fig11_table.py"


rule plot_fig11_smoothest:
    input:
        table=res("tables/fig11_smoothest.csv"),
        arrays=expand(res("experiments/fig11/{shape}.npz"), shape=DESIGN["fig11_shapes"]),
        code=DESIGN_PLOT_CODE,
    output:
        report(res("figures/fig11_smoothest.png"), caption="../report/fig11.rst",
               category="Figure 11"),
    params:
        shapes=DESIGN["fig11_shapes"],
    log:
        res("logs/plot_fig11_smoothest/fig11.log"),
    benchmark:
        res("benchmarks/plot_fig11_smoothest/fig11.tsv")
    script:
        "../scripts/plot_fig11_smoothest.py"


# --------------------------------------------------------------------------- Figure 9
rule run_design_oloid:
    input:
        **P.design_inputs("oloid"),
    output:
        table=res("tables/fig09_oloid_geodesic.csv"),
        table_provenance=res("tables/fig09_oloid_geodesic.provenance.json"),
        arrays=P.experiment("fig09", f"oloid_L{OLOID_LEVEL}.npz"),
    params:
        n_fields=DESIGN["shapes"]["oloid"]["n_fields"],
        smoothness=DESIGN["fig09_smoothness"],
        norm_weights=DESIGN["fig09_norm_weights"],
        norm_smoothness=DESIGN["fig09_norm_smoothness"],
        n_seeds=DESIGN["fig09_seeds"],
        crease_margin=DESIGN["fig09_crease_margin"],
        window=DESIGN["fig09_window"],
    log:
        res(f"logs/run_design_oloid/oloid_L{OLOID_LEVEL}.log"),
    benchmark:
        res(f"benchmarks/run_design_oloid/oloid_L{OLOID_LEVEL}.tsv")
    threads: 1
    priority: OLOID_CHAIN_PRIORITY
    resources:
        mem_mb=EST.mem_mb(OLOID_LEVEL, arrays=8, columns=300, shape="oloid") + 500,
        runtime=EST.runtime_min(OLOID_LEVEL, shape="oloid") + 5,
    script:
        "../scripts/run_design_oloid.py"


rule plot_fig09_oloid:
    input:
        table=res("tables/fig09_oloid_geodesic.csv"),
        arrays=P.experiment("fig09", f"oloid_L{OLOID_LEVEL}.npz"),
        code=DESIGN_PLOT_CODE,
    output:
        report(res("figures/fig09_oloid.png"), caption="../report/fig09.rst",
               category="Figure 9"),
    params:
        field_smoothness=DESIGN["fig09_drawn_smoothness"],
        norm_weight=DESIGN["fig09_drawn_norm_weight"],
    log:
        res("logs/plot_fig09_oloid/fig09.log"),
    benchmark:
        res("benchmarks/plot_fig09_oloid/fig09.tsv")
    script:
        "../scripts/plot_fig09_oloid.py"


# --------------------------------------------------------------------------- Figure 10
rule run_design_symmetry:
    input:
        **P.design_inputs(FIG10_SHAPE),
    output:
        table=res("tables/fig10_symmetry.csv"),
        table_provenance=res("tables/fig10_symmetry.provenance.json"),
        arrays=P.experiment("fig10", f"{FIG10_SHAPE}.npz"),
    params:
        n_fields=DESIGN["shapes"][FIG10_SHAPE]["n_fields"],
        weights=DESIGN["fig10_weights"],
        smoothness=DESIGN["fig10_smoothness"],
        energy=DESIGN["shapes"][FIG10_SHAPE].get("energy", "pointwise"),
    log:
        res(f"logs/run_design_symmetry/{FIG10_SHAPE}.log"),
    benchmark:
        res(f"benchmarks/run_design_symmetry/{FIG10_SHAPE}.tsv")
    threads: 1
    resources:
        mem_mb=EST.mem_mb(P.design_level(FIG10_SHAPE), arrays=8, columns=600,
                          shape=FIG10_SHAPE) + 500,
        runtime=EST.runtime_min(P.design_level(FIG10_SHAPE), shape=FIG10_SHAPE),
    script:
        "../scripts/run_design_symmetry.py"


rule plot_fig10_symmetry:
    input:
        table=res("tables/fig10_symmetry.csv"),
        arrays=P.experiment("fig10", f"{FIG10_SHAPE}.npz"),
        code=DESIGN_PLOT_CODE,
    output:
        report(res("figures/fig10_symmetry.png"), caption="../report/fig10.rst",
               category="Figure 10"),
    params:
        shape=FIG10_SHAPE,
    log:
        res("logs/plot_fig10_symmetry/fig10.log"),
    benchmark:
        res("benchmarks/plot_fig10_symmetry/fig10.tsv")
    script:
        "../scripts/plot_fig10_symmetry.py"
