# Your own scans through the paper's figures (issue 25; docs/scans.rst): every mesh of
# config `scans` ({name: path} or {name: {file: path, repair: true, ...}}, settings over
# config `scan_defaults`) gets, in results/scans/{name}/:
#   mesh.ply, check.txt                  the mesh as read (repaired if asked) and its
#                                        `covder check` report          (scan_mesh)
#   bases/scalar.npz, bases/vector.npz   N_f = n_scalar, N_D = n_fields  (scan_bases)
#   Figures 5, 10, 11 (design), 7 (transport) and, closed, 15-16 (vortices) or, open,
#   the open-surface panels: tables/*.csv (with provenance) and figures/*.png.
# The experiments and drawings are the figures' own functions (covder.experiments,
# covder.plots); the helpers are in covder.tools.workflow.scans (tests/test_scans.py).
# Every scan is loaded and checked with the config (common.smk: check_values ->
# check_scans) before any job. `snakemake scans` (make scans) builds them all; rule all
# does not (the default config lists none).
SP = ScanPlan(config)
SCAN_PLOT_CODE = [covder_source("covder.plots.design"), covder_source("covder.plots.transport")]


wildcard_constraints:
    scan=SP.names_pattern(),


rule scans:
    input:
        SP.targets(),


rule scan_mesh:
    input:
        SP.file,
    output:
        mesh=SP.path("mesh.ply"),
        check=SP.path("check.txt"),
    params:
        spec=SP.spec,
    log:
        res("logs/scan_mesh/{scan}.log"),
    resources:
        mem_mb=1000,
        runtime=10,
    script:
        "../scripts/scan_mesh.py"


rule scan_bases:
    input:
        mesh=SP.path("mesh.ply"),
    output:
        scalar=SP.path("bases/scalar.npz"),
        vector=SP.path("bases/vector.npz"),
    params:
        spec=SP.spec,
    log:
        res("logs/scan_bases/{scan}.log"),
    benchmark:
        res("benchmarks/scan_bases/{scan}.tsv")
    threads: 1
    resources:
        mem_mb=SP.mem_mb,
        runtime=SP.runtime,
    script:
        "../scripts/scan_bases.py"


rule run_scan_design:
    input:
        mesh=SP.path("mesh.ply"),
        scalar=SP.path("bases/scalar.npz"),
        vector=SP.path("bases/vector.npz"),
    output:
        # the order of covder.tools.workflow.scans.scan_design's results
        tables=[SP.path("tables/fig05_killing.csv"), SP.path("tables/fig11_smoothest.csv"),
                SP.path("tables/fig10_symmetry.csv")],
        provenance=[SP.path("tables/fig05_killing.provenance.json"),
                    SP.path("tables/fig11_smoothest.provenance.json"),
                    SP.path("tables/fig10_symmetry.provenance.json")],
        arrays=[SP.path("experiments/fig05.npz"), SP.path("experiments/fig11.npz"),
                SP.path("experiments/fig10.npz")],
    params:
        spec=SP.spec,
    log:
        res("logs/run_scan_design/{scan}.log"),
    benchmark:
        res("benchmarks/run_scan_design/{scan}.tsv")
    threads: 1
    resources:
        mem_mb=SP.mem_mb,
        runtime=SP.runtime,
    script:
        "../scripts/run_scan_design.py"


rule run_scan_transport:
    input:
        mesh=SP.path("mesh.ply"),
        scalar=SP.path("bases/scalar.npz"),
        vector=SP.path("bases/vector.npz"),
    output:
        table=SP.path("tables/fig07_transport.csv"),
        provenance=SP.path("tables/fig07_transport.provenance.json"),
        arrays=SP.path("experiments/fig07.npz"),
    params:
        spec=SP.spec,
    log:
        res("logs/run_scan_transport/{scan}.log"),
    benchmark:
        res("benchmarks/run_scan_transport/{scan}.tsv")
    threads: 1
    resources:
        mem_mb=SP.mem_mb,
        runtime=SP.runtime,
    script:
        "../scripts/run_scan_transport.py"


rule run_scan_vortices:
    input:
        mesh=SP.path("mesh.ply"),
        scalar=SP.path("bases/scalar.npz"),
        vector=SP.path("bases/vector.npz"),
    output:
        **SP.vortex_files(),
        table=SP.path("tables/fig15_16_vortices.csv"),
        provenance=SP.path("tables/fig15_16_vortices.provenance.json"),
    params:
        spec=SP.spec,
        integrators=FLUIDS["integrators"],
    log:
        res("logs/run_scan_vortices/{scan}.log"),
    benchmark:
        res("benchmarks/run_scan_vortices/{scan}.tsv")
    threads: 1
    resources:
        mem_mb=SP.mem_mb,
        runtime=SP.runtime,
    script:
        "../scripts/run_scan_vortices.py"


rule run_scan_open_surface:
    input:
        mesh=SP.path("mesh.ply"),
    output:
        table=SP.path("tables/open_surface.csv"),
        provenance=SP.path("tables/open_surface.provenance.json"),
        arrays=SP.path("experiments/open_surface.npz"),
    params:
        cfg=config["open_surfaces"],
    log:
        res("logs/run_scan_open_surface/{scan}.log"),
    benchmark:
        res("benchmarks/run_scan_open_surface/{scan}.tsv")
    threads: 1
    resources:
        mem_mb=SP.mem_mb,
        runtime=SP.runtime,
    script:
        "../scripts/run_scan_open_surface.py"


rule plot_scan_figures:
    input:
        fig05_table=SP.path("tables/fig05_killing.csv"),
        fig05_arrays=SP.path("experiments/fig05.npz"),
        fig10_table=SP.path("tables/fig10_symmetry.csv"),
        fig10_arrays=SP.path("experiments/fig10.npz"),
        fig11_table=SP.path("tables/fig11_smoothest.csv"),
        fig11_arrays=SP.path("experiments/fig11.npz"),
        fig07_table=SP.path("tables/fig07_transport.csv"),
        fig07_arrays=SP.path("experiments/fig07.npz"),
        code=SCAN_PLOT_CODE,
    output:
        fig05=report(SP.path("figures/fig05_killing.png"), caption="../report/scans.rst",
                     category="Your scans", subcategory="{scan}"),
        fig07=report(SP.path("figures/fig07_transport.png"), caption="../report/scans.rst",
                     category="Your scans", subcategory="{scan}"),
        fig10=report(SP.path("figures/fig10_symmetry.png"), caption="../report/scans.rst",
                     category="Your scans", subcategory="{scan}"),
        fig11=report(SP.path("figures/fig11_smoothest.png"), caption="../report/scans.rst",
                     category="Your scans", subcategory="{scan}"),
    log:
        res("logs/plot_scan_figures/{scan}.log"),
    script:
        "../scripts/plot_scan_figures.py"


rule plot_scan_vortices:
    input:
        **SP.vortex_files(),
        code=covder_source("covder.plots.fluids"),
    output:
        fig15=report(SP.path("figures/fig15_pair.png"), caption="../report/scans.rst",
                     category="Your scans", subcategory="{scan}"),
        fig16=report(SP.path("figures/fig16_vortices.png"), caption="../report/scans.rst",
                     category="Your scans", subcategory="{scan}"),
    params:
        panels=SP.vortex_panels(),
    log:
        res("logs/plot_scan_vortices/{scan}.log"),
    script:
        "../scripts/plot_scan_vortices.py"


rule plot_scan_open_surface:
    input:
        table=SP.path("tables/open_surface.csv"),
        arrays=SP.path("experiments/open_surface.npz"),
        code=covder_source("covder.plots.open_surfaces"),
    output:
        report(SP.path("figures/open_surface.png"), caption="../report/scans.rst",
               category="Your scans", subcategory="{scan}"),
    log:
        res("logs/plot_scan_open_surface/{scan}.log"),
    script:
        "../scripts/plot_scan_open_surface.py"
