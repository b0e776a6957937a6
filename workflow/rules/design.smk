# Stage 3c: vector-field design (Section 5.2): the smoothest field on the unit sphere
# beside Knöppel-style peers (Figure 12 and its table), as-Killing-as-possible fields
# (Figure 5), as-gradient fields on the Oloid with the geodesic curvature of their flow
# lines (Figure 9), the symmetry trade-off (Figure 10) and smoothest fields on a few
# shapes (Figure 11). Library: covder.design, covder.oloid, covder.peers,
# covder.design_plots.
#
# Config: the `design:` block of config/config.yaml (schema: properties.design); the
# helpers (DESIGN, design_inputs, design_figures, ...) live in common.smk.
#
# Meshes: the sphere levels are Figure 3's; ellipsoid, torus and cow come from
# make_mesh (covder.shapes.make; the cow ignores the level, which only names the file,
# and common.n_faces knows its real face count);
# the spheroid (1, 1, 0.7) and the Oloid from make_design_mesh below. Bases: the design
# N_f is a scalar basis of its own size (compute_scalar_basis takes any size); the
# vector basis is the shared vector_{N_D}_nf{scalar_size(level, shape)} file — its saved N_f is
# not used, the experiments re-bind the fields to the design scalar basis
# (covder.design.load_design_basis).
#
# Resources (measured, one thread): sphere level 5 with N_D = 100, N_f = 400 (sweep)
# and both peers <= 1.2 GB, ~40 s; Oloid level 4 ~25 s of CPU (three constant-norm runs);
# the cow with N_f = 600 ~5 s
# after its scalar basis (~25 s). Estimates below are 2-4x that.

wildcard_constraints:
    dshape="spheroid|oloid",


DESIGN_PLOT_CODE = covder_source("design_plots.py")


ruleorder: make_design_mesh > make_mesh


rule make_design_mesh:
    output:
        "results/meshes/{dshape}_L{level}.ply",
    log:
        "results/logs/make_design_mesh/{dshape}_L{level}.log",
    benchmark:
        "results/benchmarks/make_design_mesh/{dshape}_L{level}.tsv"
    threads: 1
    resources:
        mem_mb=lambda wc: mem_mb(wc.level, arrays=0) + 500,
        runtime=10,
    script:
        "../scripts/run_design_mesh.py"


# --------------------------------------------------------------------------- Figure 12
rule run_design_sphere:
    input:
        unpack(sphere_design_inputs),
    output:
        row="results/experiments/fig12/sphere_L{level}.csv",
        sweep="results/experiments/fig12/sphere_L{level}_sweep.csv",
        arrays="results/experiments/fig12/sphere_L{level}.npz",
    params:
        n_fields=DESIGN["sphere_n_fields"],
        n_scalar=DESIGN["sphere_n_scalar"],
        n_scalar_sweep=DESIGN["sphere_n_scalar_sweep"],
        operator_fields=DESIGN["operator_fields"],
        peers=DESIGN["peers"],
    log:
        "results/logs/run_design_sphere/sphere_L{level}.log",
    benchmark:
        "results/benchmarks/run_design_sphere/sphere_L{level}.tsv"
    threads: 1
    resources:
        mem_mb=lambda wc: mem_mb(wc.level, arrays=8, columns=400) + 1000,
        runtime=lambda wc: 2 * runtime_min(wc.level),
    script:
        "../scripts/run_design_sphere.py"


rule make_fig12_table:
    input:
        table=expand("results/experiments/fig12/sphere_L{level}.csv",
                     level=DESIGN["sphere_levels"]),
        sweep=expand("results/experiments/fig12/sphere_L{level}_sweep.csv",
                     level=DESIGN["sphere_levels"]),
    output:
        table="results/tables/fig12_dirichlet_energy.csv",
        table_provenance="results/tables/fig12_dirichlet_energy.provenance.json",
        sweep="results/tables/fig12_n_scalar_sweep.csv",
        sweep_provenance="results/tables/fig12_n_scalar_sweep.provenance.json",
    log:
        "results/logs/make_fig12_table/fig12.log",
    script:
        "../scripts/run_design_tables.py"


rule plot_fig12_sphere:
    input:
        table="results/tables/fig12_dirichlet_energy.csv",
        arrays=f"results/experiments/fig12/sphere_L{max(DESIGN['sphere_levels'])}.npz",
        code=DESIGN_PLOT_CODE,
    output:
        report("results/figures/fig12_sphere.png", caption="../report/fig12.rst",
               category="Figure 12"),
    params:
        peers=DESIGN["peers"],
    log:
        "results/logs/plot_fig12_sphere/fig12.log",
    benchmark:
        "results/benchmarks/plot_fig12_sphere/fig12.tsv"
    script:
        "../scripts/plot_fig12_sphere.py"


# --------------------------------------------------------------------------- Figures 5, 11
rule run_design_killing:
    input:
        unpack(lambda wc: design_inputs(wc.shape)),
    output:
        rows="results/experiments/fig05/{shape}.csv",
        arrays="results/experiments/fig05/{shape}.npz",
    params:
        n_fields=lambda wc: DESIGN["shapes"][wc.shape]["n_fields"],
        n_count=DESIGN["fig05_count"],
        operator_fields=0,
        energy=lambda wc: DESIGN["shapes"][wc.shape].get("energy", "pointwise"),
    log:
        "results/logs/run_design_killing/{shape}.log",
    benchmark:
        "results/benchmarks/run_design_killing/{shape}.tsv"
    threads: 1
    resources:
        mem_mb=lambda wc: mem_mb(design_level(wc.shape), arrays=8, columns=600, shape=wc.shape) + 500,
        runtime=lambda wc: runtime_min(design_level(wc.shape), shape=wc.shape),
    script:
        "../scripts/run_design_killing.py"


rule run_design_smoothest:
    input:
        unpack(lambda wc: design_inputs(wc.shape)),
    output:
        rows="results/experiments/fig11/{shape}.csv",
        arrays="results/experiments/fig11/{shape}.npz",
    params:
        n_fields=lambda wc: DESIGN["shapes"][wc.shape]["n_fields"],
        n_count=DESIGN["fig11_count"],
        energy=lambda wc: DESIGN["shapes"][wc.shape].get("energy", "pointwise"),
    log:
        "results/logs/run_design_smoothest/{shape}.log",
    benchmark:
        "results/benchmarks/run_design_smoothest/{shape}.tsv"
    threads: 1
    resources:
        mem_mb=lambda wc: mem_mb(design_level(wc.shape), arrays=8, columns=600, shape=wc.shape) + 500,
        runtime=lambda wc: runtime_min(design_level(wc.shape), shape=wc.shape),
    script:
        "../scripts/run_design_smoothest.py"


rule make_fig05_table:
    input:
        table=expand("results/experiments/fig05/{shape}.csv", shape=DESIGN["fig05_shapes"]),
    output:
        table="results/tables/fig05_killing.csv",
        table_provenance="results/tables/fig05_killing.provenance.json",
    log:
        "results/logs/make_fig05_table/fig05.log",
    script:
        "../scripts/run_design_tables.py"


rule make_fig11_table:
    input:
        table=expand("results/experiments/fig11/{shape}.csv", shape=DESIGN["fig11_shapes"]),
    output:
        table="results/tables/fig11_smoothest.csv",
        table_provenance="results/tables/fig11_smoothest.provenance.json",
    log:
        "results/logs/make_fig11_table/fig11.log",
    script:
        "../scripts/run_design_tables.py"


rule plot_fig05_killing:
    input:
        table="results/tables/fig05_killing.csv",
        arrays=expand("results/experiments/fig05/{shape}.npz", shape=DESIGN["fig05_shapes"]),
        code=DESIGN_PLOT_CODE,
    output:
        report("results/figures/fig05_killing.png", caption="../report/fig05.rst",
               category="Figure 5"),
    params:
        shapes=DESIGN["fig05_shapes"],
    log:
        "results/logs/plot_fig05_killing/fig05.log",
    benchmark:
        "results/benchmarks/plot_fig05_killing/fig05.tsv"
    script:
        "../scripts/plot_fig05_killing.py"


rule plot_fig11_smoothest:
    input:
        table="results/tables/fig11_smoothest.csv",
        arrays=expand("results/experiments/fig11/{shape}.npz", shape=DESIGN["fig11_shapes"]),
        code=DESIGN_PLOT_CODE,
    output:
        report("results/figures/fig11_smoothest.png", caption="../report/fig11.rst",
               category="Figure 11"),
    params:
        shapes=DESIGN["fig11_shapes"],
    log:
        "results/logs/plot_fig11_smoothest/fig11.log",
    benchmark:
        "results/benchmarks/plot_fig11_smoothest/fig11.tsv"
    script:
        "../scripts/plot_fig11_smoothest.py"


# --------------------------------------------------------------------------- Figures 9, 10
rule run_design_oloid:
    input:
        **design_inputs("oloid"),
    output:
        table="results/tables/fig09_oloid_geodesic.csv",
        table_provenance="results/tables/fig09_oloid_geodesic.provenance.json",
        arrays=f"results/experiments/fig09/oloid_L{design_level('oloid')}.npz",
    params:
        n_fields=DESIGN["shapes"]["oloid"]["n_fields"],
        smoothness=DESIGN["fig09_smoothness"],
        norm_weights=DESIGN["fig09_norm_weights"],
        norm_smoothness=DESIGN["fig09_norm_smoothness"],
        n_seeds=DESIGN["fig09_seeds"],
        crease_margin=DESIGN["fig09_crease_margin"],
        window=DESIGN["fig09_window"],
    log:
        f"results/logs/run_design_oloid/oloid_L{design_level('oloid')}.log",
    benchmark:
        f"results/benchmarks/run_design_oloid/oloid_L{design_level('oloid')}.tsv"
    threads: 1
    resources:
        mem_mb=mem_mb(design_level("oloid"), arrays=8, columns=300, shape="oloid") + 500,
        runtime=runtime_min(design_level("oloid"), shape="oloid") + 5,
    script:
        "../scripts/run_design_oloid.py"


rule run_design_symmetry:
    input:
        **design_inputs(DESIGN["fig10_shape"]),
    output:
        table="results/tables/fig10_symmetry.csv",
        table_provenance="results/tables/fig10_symmetry.provenance.json",
        arrays=f"results/experiments/fig10/{DESIGN['fig10_shape']}.npz",
    params:
        n_fields=DESIGN["shapes"][DESIGN["fig10_shape"]]["n_fields"],
        weights=DESIGN["fig10_weights"],
        smoothness=DESIGN["fig10_smoothness"],
        energy=DESIGN["shapes"][DESIGN["fig10_shape"]].get("energy", "pointwise"),
    log:
        f"results/logs/run_design_symmetry/{DESIGN['fig10_shape']}.log",
    benchmark:
        f"results/benchmarks/run_design_symmetry/{DESIGN['fig10_shape']}.tsv"
    threads: 1
    resources:
        mem_mb=mem_mb(design_level(DESIGN["fig10_shape"]), arrays=8, columns=600,
                      shape=DESIGN["fig10_shape"]) + 500,
        runtime=runtime_min(design_level(DESIGN["fig10_shape"]), shape=DESIGN["fig10_shape"]),
    script:
        "../scripts/run_design_symmetry.py"


rule plot_fig09_oloid:
    input:
        table="results/tables/fig09_oloid_geodesic.csv",
        arrays=f"results/experiments/fig09/oloid_L{design_level('oloid')}.npz",
        code=DESIGN_PLOT_CODE,
    output:
        report("results/figures/fig09_oloid.png", caption="../report/fig09.rst",
               category="Figure 9"),
    params:
        field_smoothness=DESIGN["fig09_drawn_smoothness"],
        norm_weight=DESIGN["fig09_drawn_norm_weight"],
    log:
        "results/logs/plot_fig09_oloid/fig09.log",
    benchmark:
        "results/benchmarks/plot_fig09_oloid/fig09.tsv"
    script:
        "../scripts/plot_fig09_oloid.py"


rule plot_fig10_symmetry:
    input:
        table="results/tables/fig10_symmetry.csv",
        arrays=f"results/experiments/fig10/{DESIGN['fig10_shape']}.npz",
        code=DESIGN_PLOT_CODE,
    output:
        report("results/figures/fig10_symmetry.png", caption="../report/fig10.rst",
               category="Figure 10"),
    params:
        shape=DESIGN["fig10_shape"],
    log:
        "results/logs/plot_fig10_symmetry/fig10.log",
    benchmark:
        "results/benchmarks/plot_fig10_symmetry/fig10.tsv"
    script:
        "../scripts/plot_fig10_symmetry.py"
