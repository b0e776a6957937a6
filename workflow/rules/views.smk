# Interactive figures (issue 25): self-contained HTML pages (plotly.js embedded, they
# open offline) of the mesh with the field's arrows and |V| in colour, turnable and
# zoomable, a slider over the transport's and the vortex run's frames; drawn from the
# saved experiment arrays only (covder.plots.interactive), into results/views/. The
# report's captions link to them (workflow/report/views.rst); any vortex run of
# Figures 14-16 has one on demand: snakemake --cores 1 results/views/fig14_torus_pair.html
VIEW_CODE = covder_source("covder.plots.interactive")


rule view_fig06_parallel_transport:
    input:
        arrays=P.experiment("fig06", f"sphere_L{FIG06['level']}.npz"),
        code=VIEW_CODE,
    output:
        res("views/fig06_parallel_transport.html"),
    log:
        res("logs/view_fig06_parallel_transport/fig06.log"),
    resources:
        mem_mb=EST.mem_mb(FIG06["level"], arrays=40),
        runtime=5,
    script:
        "../scripts/view_fig06_parallel_transport.py"


rule view_fig11_smoothest:
    input:
        arrays=expand(res("experiments/fig11/{shape}.npz"), shape=DESIGN["fig11_shapes"]),
        code=VIEW_CODE,
    output:
        res("views/fig11_smoothest.html"),
    params:
        shapes=DESIGN["fig11_shapes"],
    log:
        res("logs/view_fig11_smoothest/fig11.log"),
    resources:
        mem_mb=2000,
        runtime=5,
    script:
        "../scripts/view_fig11_smoothest.py"


rule view_fluid_vortices:
    input:
        fields=res("experiments/fluids_vortices/{run}_fields.npz"),
        basis=P.vortex_basis,
        code=VIEW_CODE,
    output:
        res("views/{run}.html"),
    wildcard_constraints:
        run=choice_pattern(VORTEX_RUNS),
    params:
        title=P.vortex_view_title,
        up=P.vortex_up,
    log:
        res("logs/view_fluid_vortices/{run}.log"),
    resources:
        mem_mb=EST.vortex_view_mem,
        runtime=10,
    script:
        "../scripts/view_fluid_vortices.py"


rule view_open_surfaces:
    input:
        arrays=P.experiment("open_surfaces", f"{OPEN['drawn']}.npz"),
        code=VIEW_CODE,
    output:
        res("views/open_surfaces.html"),
    params:
        drawn=OPEN["drawn"],
    log:
        res("logs/view_open_surfaces/open_surfaces.log"),
    resources:
        mem_mb=2000,
        runtime=5,
    script:
        "../scripts/view_open_surfaces.py"
