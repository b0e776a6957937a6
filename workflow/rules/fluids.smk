# Stage 3-5 for Section 5.3: Euler fluids on surfaces (Figures 13-16), the
# steady-state residual table, and (beyond the paper, at the end) viscous flow with the
# Killing operator: config["fluids"]. The paths, wildcard constraints, resource
# estimates and fluid_targets() are in common.smk ("fluids").
#
# The sphere runs reuse make_mesh / compute_scalar_basis / compute_vector_basis. The
# fluid model takes N_f from config["fluids"] and reads only the fields from a vector
# basis file, whose N_f does not change them; the sphere basis is therefore requested
# as vector_{N_D}_nf{scalar_size(level)}.npz, the same file as Figure 6's when
# fig06_level / fig06_n_scalar match (then it is computed once). The torus and the
# remeshed scan get their own mesh and basis rules below, under results/meshes/fluids/
# and results/bases/fluids/ (the basis rules reuse the existing scripts): the scan is
# remeshed (not covder.shapes.make's raw scan) and each surface's scalar basis has its
# own N_f (not scalar_basis_size), so the shared make_mesh / compute_*_basis paths
# would not name them.

# --------------------------------------------------------------------------- meshes, bases
rule make_fluid_mesh:
    input:
        # a user's scan file (fluids.surfaces.scan.file) is an input: editing it reruns
        lambda wc: fluid_user_file(wc.surface),
    output:
        "results/meshes/fluids/{surface}.ply",
    params:
        spec=lambda wc: dict(fluid_surface(wc.surface)),
    log:
        "results/logs/make_fluid_mesh/{surface}.log",
    benchmark:
        "results/benchmarks/make_fluid_mesh/{surface}.tsv"
    priority: FLUID_CHAIN_PRIORITY
    resources:
        mem_mb=1000,
        runtime=10,
    script:
        "../scripts/run_fluid_mesh.py"


rule compute_fluid_scalar_basis:
    input:
        mesh="results/meshes/fluids/{surface}.ply",
    output:
        "results/bases/fluids/{surface}/scalar_{size}.npz",
    log:
        "results/logs/compute_fluid_scalar_basis/{surface}_{size}.log",
    benchmark:
        "results/benchmarks/compute_fluid_scalar_basis/{surface}_{size}.tsv"
    threads: 1
    priority: FLUID_CHAIN_PRIORITY
    resources:
        mem_mb=lambda wc: int(600 + 5 * 8 * fluid_faces(wc.surface) * int(wc.size) / 1e6),
        runtime=30,
    script:
        "../scripts/compute_scalar_basis.py"


rule compute_fluid_vector_basis:
    input:
        mesh="results/meshes/fluids/{surface}.ply",
        scalar=lambda wc: fluid_scalar_path(wc.surface),
    output:
        "results/bases/fluids/{surface}/vector_{size}_nf{n_scalar}.npz",
    log:
        "results/logs/compute_fluid_vector_basis/{surface}_{size}_nf{n_scalar}.log",
    benchmark:
        "results/benchmarks/compute_fluid_vector_basis/{surface}_{size}_nf{n_scalar}.tsv"
    threads: 1
    priority: FLUID_CHAIN_PRIORITY
    resources:
        # the (N_D, faces, 3) fields and two Laplacians' N_D / 2 + 12 eigenvectors
        mem_mb=lambda wc: int(600 + 12 * 8 * fluid_faces(wc.surface) * int(wc.size) / 1e6),
        runtime=60,
    script:
        "../scripts/compute_vector_basis.py"


# --------------------------------------------------------------------------- steady states
rule run_fluid_steady_states:
    input:
        mesh="results/meshes/sphere_L{level}.ply",
        scalar=lambda wc: scalar_basis_path("sphere", wc.level),
    output:
        "results/experiments/fluids_steady/sphere_L{level}.csv",
    params:
        steady=FLUIDS["steady"],
        poisson=FLUIDS["model"]["poisson"],
    log:
        "results/logs/run_fluid_steady_states/sphere_L{level}.log",
    benchmark:
        "results/benchmarks/run_fluid_steady_states/sphere_L{level}.tsv"
    threads: 1
    resources:
        mem_mb=lambda wc: fluid_mem_mb(n_faces(wc.level), 0, max(FLUIDS["steady"]["n_scalars"])),
        runtime=lambda wc: max(5, n_faces(wc.level) // 4000),
    script:
        "../scripts/run_fluid_steady_states.py"


rule make_fluid_steady_table:
    input:
        rows=experiment_paths("fluids_steady", "sphere", FLUIDS["steady"]["levels"], ".csv"),
    output:
        table="results/tables/fluid_steady_states.csv",
        table_provenance="results/tables/fluid_steady_states.provenance.json",
        slopes="results/tables/fluid_steady_slopes.csv",
        slopes_provenance="results/tables/fluid_steady_slopes.provenance.json",
    params:
        by=["field", "degree", "curl", "poisson", "n_scalar"],
        y="residual",
    log:
        "results/logs/make_fluid_steady_table/fluid_steady_states.log",
    script:
        "../scripts/run_fluid_table.py"


rule plot_fluid_steady_states:
    input:
        table="results/tables/fluid_steady_states.csv",
        code=covder_source("fluid_plots.py"),
    output:
        report(
            "results/figures/fluid_steady_states.png",
            caption="../report/fluid_steady_states.rst",
            category="Section 5.3 fluids",
        ),
    params:
        curl=FLUIDS["model"]["curl"],
    log:
        "results/logs/plot_fluid_steady_states/fluid_steady_states.log",
    script:
        "../scripts/plot_fig13_steady_states.py"


# --------------------------------------------------------------------------- Figure 13
rule run_fluid_periodic:
    input:
        mesh="results/meshes/sphere_L{level}.ply",
        scalar=lambda wc: scalar_basis_path("sphere", wc.level),
        vector=lambda wc: vector_basis_path("sphere", wc.level,
                                            FLUIDS["periodic"]["vector_basis_size"],
                                            scalar_size(wc.level)),
    output:
        frames="results/experiments/fig13/sphere_L{level}_frames.csv",
        summary="results/experiments/fig13/sphere_L{level}_summary.csv",
        fields="results/experiments/fig13/sphere_L{level}_fields.npz",
    params:
        periodic=FLUIDS["periodic"],
        model=FLUIDS["model"],
        integrators=FLUIDS["integrators"],
    log:
        "results/logs/run_fluid_periodic/sphere_L{level}.log",
    benchmark:
        "results/benchmarks/run_fluid_periodic/sphere_L{level}.tsv"
    threads: 1
    resources:
        mem_mb=lambda wc: fluid_mem_mb(n_faces(wc.level), FLUIDS["periodic"]["vector_basis_size"],
                                       FLUIDS["periodic"]["n_scalar"]),
        runtime=lambda wc: fluid_runtime_min(n_faces(wc.level),
                                             FLUIDS["periodic"]["vector_basis_size"],
                                             FLUIDS["periodic"]["n_scalar"], steps=6000),
    script:
        "../scripts/run_fluid_periodic.py"


rule make_fig13_table:
    input:
        rows=[periodic_path("summary.csv")],
        frames=[periodic_path("frames.csv")],
    output:
        table="results/tables/fig13_periodic.csv",
        table_provenance="results/tables/fig13_periodic.provenance.json",
        frames="results/tables/fig13_periodic_frames.csv",
        frames_provenance="results/tables/fig13_periodic_frames.provenance.json",
    log:
        "results/logs/make_fig13_table/fig13.log",
    script:
        "../scripts/run_fluid_table.py"


rule plot_fig13_periodic:
    input:
        frames="results/tables/fig13_periodic_frames.csv",
        summary="results/tables/fig13_periodic.csv",
        fields=periodic_path("fields.npz"),
        code=covder_source("fluid_plots.py"),
    output:
        report(
            "results/figures/fig13_periodic.png",
            caption="../report/fig13.rst",
            category="Section 5.3 fluids",
        ),
    log:
        "results/logs/plot_fig13_periodic/fig13.log",
    script:
        "../scripts/plot_fig13_periodic.py"


rule animate_fig13_periodic:
    input:
        fields=periodic_path("fields.npz"),
        code=covder_source("fluid_plots.py"),
    output:
        report(
            "results/animations/fig13_periodic.gif",
            caption="../report/fig13.rst",
            category="Section 5.3 animations",
        ),
    params:
        animation=FLUIDS["animation"],
        key=lambda wc: f"vorticity_{FLUIDS['integrators']['periodic_methods'][-1]}".replace(
            "-", "_"),
        title="periodic flow",
    log:
        "results/logs/animate_fig13_periodic/fig13.log",
    script:
        "../scripts/plot_fig13_16_animation.py"


# --------------------------------------------------------------------------- Figures 14-16
# One job per surface runs all of its vortex experiments: they share one fluid model
# (the bases, the projection and the subspace's advection tensor are built once).
for _surface in FLUID_SURFACES:
    _runs = [r for r in FLUID_VORTEX_RUNS if vortex_surface(r) == _surface]
    if not _runs:
        continue

    rule:
        name:
            f"run_fluid_vortices_{_surface}"
        input:
            mesh=fluid_mesh_path(_surface),
            scalar=fluid_scalar_path(_surface),
            vector=fluid_vector_path(_surface),
        output:
            **{f"{r}_{what}": vortex_path(r, f"{what}.{ext}") for r in _runs
               for what, ext in (("frames", "csv"), ("summary", "csv"), ("fields", "npz"))},
        params:
            runs=_runs,
            specs={r: dict(FLUIDS["vortices"][r]) for r in _runs},
            n_scalar=fluid_surface(_surface)["n_scalar"],
            frames=FLUIDS["vortices"]["frames"],
            model=FLUIDS["model"],
            integrators=FLUIDS["integrators"],
        log:
            f"results/logs/run_fluid_vortices/{_surface}.log",
        benchmark:
            f"results/benchmarks/run_fluid_vortices/{_surface}.tsv"
        # one thread: a 2-thread job waits until both cores are free at once, which in
        # make paper happened only at the end (measured: the scan's run started at
        # 369 s of 485 although ready at 81 s)
        threads: 1
        priority: FLUID_CHAIN_PRIORITY
        resources:
            mem_mb=fluid_mem_mb(fluid_faces(_surface),
                                fluid_surface(_surface)["vector_basis_size"],
                                fluid_surface(_surface)["n_scalar"]),
            runtime=sum(fluid_runtime_min(
                fluid_faces(_surface), fluid_surface(_surface)["vector_basis_size"],
                fluid_surface(_surface)["n_scalar"],
                steps=int(FLUIDS["vortices"][r]["t_end"] / FLUIDS["integrators"]["time_step"]))
                for r in _runs),
        script:
            "../scripts/run_fluid_vortices.py"


rule make_fluid_vortex_table:
    input:
        rows=[vortex_path(run, "summary.csv") for run in FLUID_VORTEX_RUNS],
    output:
        table="results/tables/fig14_16_vortices.csv",
        table_provenance="results/tables/fig14_16_vortices.provenance.json",
    log:
        "results/logs/make_fluid_vortex_table/fig14_16.log",
    script:
        "../scripts/run_fluid_table.py"


def _vortex_plot_inputs(runs):
    return {
        "frames": [vortex_path(r, "frames.csv") for r in runs],
        "summary": [vortex_path(r, "summary.csv") for r in runs],
        "fields": [vortex_path(r, "fields.npz") for r in runs],
        "code": covder_source("fluid_plots.py"),
    }


rule plot_fig14_torus_pair:
    input:
        **_vortex_plot_inputs(["fig14_torus_pair"]),
    output:
        report(
            "results/figures/fig14_torus_pair.png",
            caption="../report/fig14.rst",
            category="Section 5.3 fluids",
        ),
    params:
        titles=["Co-rotating vortex pair on the torus"],
    log:
        "results/logs/plot_fig14_torus_pair/fig14.log",
    script:
        "../scripts/plot_fig14_16_vortices.py"


rule plot_fig15_scan_pair:
    input:
        **_vortex_plot_inputs(["fig15_scan_pair"]),
    output:
        report(
            "results/figures/fig15_scan_pair.png",
            caption="../report/fig15.rst",
            category="Section 5.3 fluids",
        ),
    params:
        titles=[f"Counter-rotating vortex pair on the {FLUIDS['surfaces']['scan']['name']}"],
    log:
        "results/logs/plot_fig15_scan_pair/fig15.log",
    script:
        "../scripts/plot_fig14_16_vortices.py"


rule plot_fig16_structures:
    input:
        **_vortex_plot_inputs(["fig16_colliding_pairs", "fig16_triangle",
                               "fig16_triangle_paper"]),
    output:
        report(
            "results/figures/fig16_vortex_structures.png",
            caption="../report/fig16.rst",
            category="Section 5.3 fluids",
        ),
    params:
        titles=["Two colliding counter-rotating pairs", "Three co-rotating vortices",
                "Three co-rotating vortices, the earlier placement"],
    log:
        "results/logs/plot_fig16_structures/fig16.log",
    script:
        "../scripts/plot_fig14_16_vortices.py"


rule animate_fluid_vortices:
    input:
        fields="results/experiments/fluids_vortices/{run}_fields.npz",
        code=covder_source("fluid_plots.py"),
    output:
        report(
            "results/animations/{run}.gif",
            caption="../report/fluid_animation.rst",
            category="Section 5.3 animations",
        ),
    params:
        animation=FLUIDS["animation"],
        key="vorticity",
        title=lambda wc: FLUIDS["vortices"][wc.run]["kind"],
    log:
        "results/logs/animate_fluid_vortices/{run}.log",
    script:
        "../scripts/plot_fig13_16_animation.py"


# --------------------------------------------------------------------------- viscosity
# Beyond the paper: viscous flow with ν P_curl(2 div Def U) (the Killing operator of
# Section 4.2) against the Hodge Laplacian and the inviscid flow, on the Figure 13 sphere
# setup (same mesh, bases, N_f and perturbation): config["fluids"]["viscosity"].
rule run_fluid_viscosity:
    input:
        mesh="results/meshes/sphere_L{level}.ply",
        scalar=lambda wc: scalar_basis_path("sphere", wc.level),
        vector=lambda wc: vector_basis_path("sphere", wc.level,
                                            FLUIDS["periodic"]["vector_basis_size"],
                                            scalar_size(wc.level)),
    output:
        frames="results/experiments/viscosity/sphere_L{level}_frames.csv",
        rates="results/experiments/viscosity/sphere_L{level}_rates.csv",
        fields="results/experiments/viscosity/sphere_L{level}_fields.npz",
    params:
        viscosity=FLUIDS["viscosity"],
        viscous_n_scalar=viscosity_n_scalar(),
        periodic=FLUIDS["periodic"],
        model=FLUIDS["model"],
        integrators=FLUIDS["integrators"],
    log:
        "results/logs/run_fluid_viscosity/sphere_L{level}.log",
    benchmark:
        "results/benchmarks/run_fluid_viscosity/sphere_L{level}.tsv"
    threads: 1
    resources:
        mem_mb=lambda wc: fluid_mem_mb(n_faces(wc.level), FLUIDS["periodic"]["vector_basis_size"],
                                       FLUIDS["viscosity"]["n_scalar"]),
        # one period is about 1000 steps of 0.01; one run per (ν > 0, operator, method)
        runtime=lambda wc: fluid_runtime_min(
            n_faces(wc.level), FLUIDS["periodic"]["vector_basis_size"],
            FLUIDS["periodic"]["n_scalar"],
            steps=1000 * len(FLUIDS["viscosity"]["methods"])
            * (1 + len(FLUIDS["viscosity"]["viscosities"]) * len(FLUIDS["viscosity"]["operators"]))),
    script:
        "../scripts/run_fluid_viscosity.py"


rule make_viscosity_table:
    input:
        rows=[viscosity_path("frames.csv")],
        rates=[viscosity_path("rates.csv")],
    output:
        table="results/tables/beyond_viscosity.csv",
        table_provenance="results/tables/beyond_viscosity.provenance.json",
        rates="results/tables/beyond_viscosity_rates.csv",
        rates_provenance="results/tables/beyond_viscosity_rates.provenance.json",
    log:
        "results/logs/make_viscosity_table/beyond_viscosity.log",
    script:
        "../scripts/run_fluid_table.py"


rule plot_beyond_viscosity:
    input:
        frames="results/tables/beyond_viscosity.csv",
        rates="results/tables/beyond_viscosity_rates.csv",
        fields=viscosity_path("fields.npz"),
        code=covder_source("fluid_plots.py"),
    output:
        report(
            "results/figures/beyond_viscosity.png",
            caption="../report/beyond_viscosity.rst",
            category="Beyond the paper",
        ),
    log:
        "results/logs/plot_beyond_viscosity/beyond_viscosity.log",
    script:
        "../scripts/plot_fluid_viscosity.py"
