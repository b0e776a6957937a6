# Beyond the paper (issue 7, items 1-2): the shape operator from ∇̃N and the
# connection Laplacian ∇*∇: config["curvature"].
#
# Shape operator: one job per (shape, level) of the sphere / ellipsoid / torus series
# (covder.experiments.curvature.curvature_experiment: covder reduced with the shared
# scalar basis, covder full resolution, adobe-lagrange), stacked into the convergence
# table and the slopes; the figure draws one configured mesh. Connection Laplacian: the
# spectrum of ∇*∇ in the shared sphere vector basis next to potpourri3d's and lagrange's,
# and the heat-flow smoothing of a noisy field (covder.experiments.connection), then its
# figure. Measured (full config): the level-6 ellipsoid job 2 s and ~900 MB (loading the
# 81,920 x 200 scalar basis dominates); the spectrum job at sphere level 5 with
# N_D = 300 about 10 s and ~700 MB.
CURV = config["curvature"]
CURVATURE_PLOT_CODE = covder_source("covder.plots.curvature")


# --------------------------------------------------------------------------- shape operator
rule run_curvature_mesh:
    input:
        mesh=res("meshes/{shape}_L{level}.ply"),
        scalar=P.scalar_basis_of,
    output:
        row=res("experiments/curvature/{shape}_L{level}.csv"),
        arrays=res("experiments/curvature/{shape}_L{level}.npz"),
    wildcard_constraints:
        shape="sphere|ellipsoid|torus",
    params:
        n_scalar=CURV["n_scalar"],
        axes=config["ellipsoid_axes"],
    log:
        res("logs/run_curvature_mesh/{shape}_L{level}.log"),
    benchmark:
        res("benchmarks/run_curvature_mesh/{shape}_L{level}.tsv")
    threads: 1
    resources:
        mem_mb=EST.mem(arrays=2),
        runtime=EST.curvature_runtime,
    script:
        "../scripts/run_curvature_mesh.py"


rule make_curvature_tables:
    input:
        rows=P.curvature_rows(),
    output:
        table=res("tables/curvature_convergence.csv"),
        table_provenance=res("tables/curvature_convergence.provenance.json"),
        slopes=res("tables/curvature_slopes.csv"),
        slopes_provenance=res("tables/curvature_slopes.provenance.json"),
    log:
        res("logs/make_curvature_tables/curvature.log"),
    script:
        "../scripts/make_curvature_tables.py"


rule plot_beyond_shape_operator:
    input:
        table=res("tables/curvature_convergence.csv"),
        slopes=res("tables/curvature_slopes.csv"),
        arrays=P.experiment("curvature", f"{CURV['drawn_shape']}_L{CURV['drawn_level']}.npz"),
        code=CURVATURE_PLOT_CODE,
    output:
        report(res("figures/beyond_shape_operator.png"),
               caption="../report/beyond_shape_operator.rst", category="Beyond the paper"),
    log:
        res("logs/plot_beyond_shape_operator/figure.log"),
    script:
        "../scripts/plot_beyond_shape_operator.py"


# --------------------------------------------------------------------------- connection Laplacian
rule run_connection_spectrum:
    input:
        **P.basis_inputs("sphere", CURV["spectrum_level"], CURV["spectrum_n_fields"],
                         CURV["spectrum_n_scalar"]),
    output:
        table=res("tables/connection_spectrum.csv"),
        table_provenance=res("tables/connection_spectrum.provenance.json"),
        smoothing=res("tables/connection_smoothing.csv"),
        smoothing_provenance=res("tables/connection_smoothing.provenance.json"),
        arrays=P.experiment("connection", f"sphere_L{CURV['spectrum_level']}.npz"),
    params:
        n_eigenvalues=CURV["n_eigenvalues"],
        times=CURV["smoothing_times"],
        noise=CURV["smoothing_noise"],
        seed=CURV["smoothing_seed"],
    log:
        res(f"logs/run_connection_spectrum/sphere_L{CURV['spectrum_level']}.log"),
    benchmark:
        res(f"benchmarks/run_connection_spectrum/sphere_L{CURV['spectrum_level']}.tsv")
    threads: 1
    resources:
        mem_mb=EST.mem_mb(CURV["spectrum_level"], arrays=8,
                          columns=3 * CURV["spectrum_n_fields"]),
        runtime=EST.runtime_min(CURV["spectrum_level"]),
    script:
        "../scripts/run_connection_spectrum.py"


rule plot_beyond_connection_laplacian:
    input:
        table=res("tables/connection_spectrum.csv"),
        smoothing=res("tables/connection_smoothing.csv"),
        arrays=P.experiment("connection", f"sphere_L{CURV['spectrum_level']}.npz"),
        code=CURVATURE_PLOT_CODE,
    output:
        report(res("figures/beyond_connection_laplacian.png"),
               caption="../report/beyond_connection_laplacian.rst",
               category="Beyond the paper"),
    log:
        res("logs/plot_beyond_connection_laplacian/figure.log"),
    script:
        "../scripts/plot_beyond_connection_laplacian.py"
