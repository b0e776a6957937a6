# Section 5.3: Euler fluids on surfaces (Figures 13-16), the steady-state residual table,
# and (beyond the paper, at the end) viscous flow with the Killing operator:
# config["fluids"]. Paths and sizes: Plan (covder.tools.workflow.plan).
#
# Meshes and bases come from make_mesh / compute_scalar_basis / compute_vector_basis.
# The sphere runs use the shared sphere meshes and bases: the fluid model takes N_f from
# config["fluids"] and reads only the fields from a vector basis file, whose N_f does not
# change them; the sphere basis is therefore vector_{N_D}_nf{shared N_f}.npz, the same
# file as Figure 6's when fig06.level / fig06.n_scalar match (then it is computed once).
# The torus (torus_L{level}, the same mesh as the other torus experiments of that level)
# and the scan (scan_L0: the raw or remeshed sample, or your file) get a scalar basis of
# their own N_f and a vector basis computed from it.

# --------------------------------------------------------------------------- steady states
rule run_fluid_steady_states:
    input:
        mesh=res("meshes/sphere_L{level}.ply"),
        scalar=P.shared_scalar("sphere"),
    output:
        res("experiments/fluids_steady/sphere_L{level}.csv"),
    params:
        steady=FLUIDS["steady"],
    log:
        res("logs/run_fluid_steady_states/sphere_L{level}.log"),
    benchmark:
        res("benchmarks/run_fluid_steady_states/sphere_L{level}.tsv")
    threads: 1
    resources:
        mem_mb=EST.steady_mem,
        runtime=EST.steady_runtime,
    script:
        "../scripts/run_fluid_steady_states.py"


rule make_fluid_steady_table:
    input:
        rows=P.experiment_paths("fluids_steady", "sphere", FLUIDS["steady"]["levels"], ".csv"),
    output:
        table=res("tables/fluid_steady_states.csv"),
        table_provenance=res("tables/fluid_steady_states.provenance.json"),
        slopes=res("tables/fluid_steady_slopes.csv"),
        slopes_provenance=res("tables/fluid_steady_slopes.provenance.json"),
    params:
        by=["field", "degree", "curl", "poisson", "n_scalar"],
        y="residual",
    log:
        res("logs/make_fluid_steady_table/fluid_steady_states.log"),
    script:
        "../scripts/make_fluid_steady_table.py"


rule plot_fluid_steady_states:
    input:
        table=res("tables/fluid_steady_states.csv"),
        code=covder_source("covder.plots.fluids"),
    output:
        report(
            res("figures/fluid_steady_states.png"),
            caption="../report/fluid_steady_states.rst",
            category="Section 5.3 fluids",
        ),
    log:
        res("logs/plot_fluid_steady_states/fluid_steady_states.log"),
    script:
        "../scripts/plot_fluid_steady_states.py"


# --------------------------------------------------------------------------- Figure 13
rule run_fluid_periodic:
    input:
        mesh=res("meshes/sphere_L{level}.ply"),
        scalar=P.shared_scalar("sphere"),
        vector=P.shared_vector("sphere", FLUIDS["periodic"]["vector_basis_size"]),
    output:
        frames=res("experiments/fig13/sphere_L{level}_frames.csv"),
        summary=res("experiments/fig13/sphere_L{level}_summary.csv"),
        fields=res("experiments/fig13/sphere_L{level}_fields.npz"),
    params:
        periodic=FLUIDS["periodic"],
        integrators=FLUIDS["integrators"],
    log:
        res("logs/run_fluid_periodic/sphere_L{level}.log"),
    benchmark:
        res("benchmarks/run_fluid_periodic/sphere_L{level}.tsv")
    threads: 1
    resources:
        mem_mb=EST.periodic_mem,
        runtime=EST.periodic_runtime,
    script:
        "../scripts/run_fluid_periodic.py"


rule make_fig13_table:
    input:
        rows=[P.periodic_path("summary.csv")],
        frames=[P.periodic_path("frames.csv")],
    output:
        table=res("tables/fig13_periodic.csv"),
        table_provenance=res("tables/fig13_periodic.provenance.json"),
        frames=res("tables/fig13_periodic_frames.csv"),
        frames_provenance=res("tables/fig13_periodic_frames.provenance.json"),
    log:
        res("logs/make_fig13_table/fig13.log"),
    script:
        "../scripts/make_fig13_table.py"


rule plot_fig13_periodic:
    input:
        frames=res("tables/fig13_periodic_frames.csv"),
        summary=res("tables/fig13_periodic.csv"),
        fields=P.periodic_path("fields.npz"),
        code=covder_source("covder.plots.fluids"),
    output:
        report(
            res("figures/fig13_periodic.png"),
            caption="../report/fig13.rst",
            category="Section 5.3 fluids",
        ),
    log:
        res("logs/plot_fig13_periodic/fig13.log"),
    script:
        "../scripts/plot_fig13_periodic.py"


rule animate_fig13_periodic:
    input:
        fields=P.periodic_path("fields.npz"),
        code=covder_source("covder.plots.fluids"),
    output:
        report(
            res("animations/fig13_periodic.gif"),
            caption="../report/fig13.rst",
            category="Section 5.3 animations",
        ),
    params:
        animation=FLUIDS["animation"],
        key=P.periodic_key(),
        title="periodic flow",
    log:
        res("logs/animate_fig13_periodic/fig13.log"),
    script:
        "../scripts/animate_fig13_periodic.py"


# --------------------------------------------------------------------------- Figures 14-16
# One job per surface runs all of its vortex experiments: they share one fluid model
# (the bases, the projection and the subspace's advection tensor are built once). So the
# rule is written once per surface, run_fluid_vortices_{torus,scan,sphere}; all run
# workflow/scripts/run_fluid_vortices.py.
for _surface in FLUID_SURFACES:
    if not P.vortex_runs(_surface):
        continue

    rule:
        name:
            f"run_fluid_vortices_{_surface}"
        input:
            **P.fluid_inputs(_surface),
        output:
            **P.vortex_outputs(_surface),
        params:
            runs=P.vortex_runs(_surface),
            specs={r: dict(FLUIDS["vortices"][r]) for r in P.vortex_runs(_surface)},
            n_scalar=FLUIDS["surfaces"][_surface]["n_scalar"],
            frames=FLUIDS["vortices"]["frames"],
                integrators=FLUIDS["integrators"],
        log:
            res(f"logs/run_fluid_vortices/{_surface}.log"),
        benchmark:
            res(f"benchmarks/run_fluid_vortices/{_surface}.tsv")
        # one thread: a 2-thread job waits until both cores are free at once, which in
        # make paper happened only at the end (measured: the scan's run started at
        # 369 s of 485 although ready at 81 s)
        threads: 1
        priority: FLUID_CHAIN_PRIORITY
        resources:
            mem_mb=EST.vortex_mem(_surface),
            runtime=EST.vortex_runtime(_surface),
        script:
            "../scripts/run_fluid_vortices.py"


rule make_fluid_vortex_table:
    input:
        rows=P.vortex_files(VORTEX_RUNS)["summary"],
    output:
        table=res("tables/fig14_16_vortices.csv"),
        table_provenance=res("tables/fig14_16_vortices.provenance.json"),
    log:
        res("logs/make_fluid_vortex_table/fig14_16.log"),
    script:
        "../scripts/make_fluid_vortex_table.py"


# One job draws the three figures (each panel is one run's saved frames, summary and
# fields), each with its caption in the report.
rule plot_fig14_16_vortices:
    input:
        **P.vortex_files(VORTEX_RUNS),
        code=covder_source("covder.plots.fluids"),
    output:
        fig14=report(res("figures/fig14_torus_pair.png"), caption="../report/fig14.rst",
                     category="Section 5.3 fluids"),
        fig15=report(res("figures/fig15_scan_pair.png"), caption="../report/fig15.rst",
                     category="Section 5.3 fluids"),
        fig16=report(res("figures/fig16_vortex_structures.png"),
                     caption="../report/fig16.rst", category="Section 5.3 fluids"),
    params:
        runs=list(VORTEX_RUNS),
        panels={
            "fig14": {"fig14_torus_pair": "Co-rotating vortex pair on the torus"},
            "fig15": {"fig15_scan_pair": "Counter-rotating vortex pair on the "
                                         f"{FLUIDS['surfaces']['scan']['name']}"},
            "fig16": {"fig16_colliding_pairs": "Two colliding counter-rotating pairs",
                      "fig16_colliding_pairs_sphere":
                          "Two colliding counter-rotating pairs on the unit sphere "
                          "(control: room for the collision)",
                      "fig16_triangle": "Three co-rotating vortices",
                      "fig16_triangle_merge":
                          "Three co-rotating vortices: two merge and part again",
                      "fig16_triangle_paper":
                          "Three co-rotating vortices, the earlier placement"},
        },
    log:
        res("logs/plot_fig14_16_vortices/fig14_16.log"),
    script:
        "../scripts/plot_fig14_16_vortices.py"


rule animate_fluid_vortices:
    input:
        fields=res("experiments/fluids_vortices/{run}_fields.npz"),
        code=covder_source("covder.plots.fluids"),
    output:
        report(
            res("animations/{run}.gif"),
            caption="../report/fluid_animation.rst",
            category="Section 5.3 animations",
        ),
    params:
        animation=FLUIDS["animation"],
        title=P.vortex_title,
    log:
        res("logs/animate_fluid_vortices/{run}.log"),
    script:
        "../scripts/animate_fluid_vortices.py"


# --------------------------------------------------------------------------- viscosity
# Beyond the paper: viscous flow with ν P_curl(2 div Def U) (the Killing operator of
# Section 4.2) against the Hodge Laplacian and the inviscid flow, on the Figure 13 sphere
# setup (same mesh, bases, N_f and perturbation): config["fluids"]["viscosity"].
rule run_fluid_viscosity:
    input:
        mesh=res("meshes/sphere_L{level}.ply"),
        scalar=P.shared_scalar("sphere"),
        vector=P.shared_vector("sphere", FLUIDS["periodic"]["vector_basis_size"]),
    output:
        frames=res("experiments/viscosity/sphere_L{level}_frames.csv"),
        rates=res("experiments/viscosity/sphere_L{level}_rates.csv"),
        fields=res("experiments/viscosity/sphere_L{level}_fields.npz"),
    params:
        viscosity=FLUIDS["viscosity"],
        viscous_n_scalar=P.viscosity_n_scalar(),
        periodic=FLUIDS["periodic"],
        integrators=FLUIDS["integrators"],
    log:
        res("logs/run_fluid_viscosity/sphere_L{level}.log"),
    benchmark:
        res("benchmarks/run_fluid_viscosity/sphere_L{level}.tsv")
    threads: 1
    resources:
        mem_mb=EST.viscosity_mem,
        runtime=EST.viscosity_runtime,
    script:
        "../scripts/run_fluid_viscosity.py"


rule make_viscosity_table:
    input:
        rows=[P.viscosity_path("frames.csv")],
        rates=[P.viscosity_path("rates.csv")],
    output:
        table=res("tables/beyond_viscosity.csv"),
        table_provenance=res("tables/beyond_viscosity.provenance.json"),
        rates=res("tables/beyond_viscosity_rates.csv"),
        rates_provenance=res("tables/beyond_viscosity_rates.provenance.json"),
    log:
        res("logs/make_viscosity_table/beyond_viscosity.log"),
    script:
        "../scripts/make_viscosity_table.py"


rule plot_beyond_viscosity:
    input:
        frames=res("tables/beyond_viscosity.csv"),
        rates=res("tables/beyond_viscosity_rates.csv"),
        fields=P.viscosity_path("fields.npz"),
        code=covder_source("covder.plots.fluids"),
    output:
        report(
            res("figures/beyond_viscosity.png"),
            caption="../report/beyond_viscosity.rst",
            category="Beyond the paper",
        ),
    log:
        res("logs/plot_beyond_viscosity/beyond_viscosity.log"),
    script:
        "../scripts/plot_beyond_viscosity.py"
