# Beyond the paper (issue 7, items 1-2): the shape operator from ∇̃N and the
# connection Laplacian ∇*∇: config["curvature"].
#
# Shape operator: one job per (shape, level) of the sphere / ellipsoid / torus series
# (covder.curvature.curvature_experiment: covder reduced with the shared scalar basis,
# covder full resolution, adobe-lagrange), stacked into the convergence table and the
# slopes; the figure draws one configured mesh. Connection Laplacian: the spectrum of
# ∇*∇ in the shared sphere vector basis next to potpourri3d's and lagrange's, and the
# heat-flow smoothing of a noisy field (covder.connection), then its figure.
# Measured (full config): the level-6 ellipsoid job 2 s and ~900 MB (loading the
# 81,920 x 200 scalar basis dominates); the spectrum job at sphere level 5 with
# N_D = 300 about 10 s and ~700 MB.

CURV = config["curvature"]
CURV_SHAPES = ("sphere", "ellipsoid", "torus")


def _check_curvature(cfg):
    """Cross-key checks the schema cannot express."""
    c = cfg["curvature"]
    if c["spectrum_n_scalar"] > cfg["scalar_basis_size"]:
        raise ValueError(f"config: curvature.spectrum_n_scalar ({c['spectrum_n_scalar']}) "
                         f"exceeds scalar_basis_size ({cfg['scalar_basis_size']})")
    if c["drawn_level"] not in c["levels"].get(c["drawn_shape"], []):
        raise ValueError(f"config: curvature.drawn_level {c['drawn_level']} is not one of "
                         f"curvature.levels.{c['drawn_shape']}")
    if c["n_eigenvalues"] > c["spectrum_n_fields"]:
        raise ValueError(f"config: curvature.n_eigenvalues ({c['n_eigenvalues']}) exceeds "
                         f"curvature.spectrum_n_fields ({c['spectrum_n_fields']})")


_check_curvature(config)


def curvature_row_path(shape, level, suffix=".csv"):
    return f"results/experiments/curvature/{shape}_L{level}{suffix}"


def curvature_rows():
    return [curvature_row_path(shape, level)
            for shape in CURV_SHAPES for level in CURV["levels"].get(shape, [])]


def connection_inputs():
    level = CURV["spectrum_level"]
    return {
        "mesh": mesh_path("sphere", level),
        "scalar": scalar_basis_path("sphere", level),
        "vector": vector_basis_path("sphere", level, CURV["spectrum_n_fields"],
                                    CURV["spectrum_n_scalar"]),
    }


def curvature_targets():
    out = ["results/figures/beyond_shape_operator.png",
           "results/figures/beyond_connection_laplacian.png"]
    for name in ("curvature_convergence", "curvature_slopes", "connection_spectrum",
                 "connection_smoothing"):
        out += [f"results/tables/{name}.csv", f"results/tables/{name}.provenance.json"]
    return out


rule run_curvature_mesh:
    input:
        mesh="results/meshes/{shape}_L{level}.ply",
        scalar=lambda wc: scalar_basis_path(wc.shape, wc.level),
    output:
        row="results/experiments/curvature/{shape}_L{level}.csv",
        arrays="results/experiments/curvature/{shape}_L{level}.npz",
    wildcard_constraints:
        shape=choice_pattern(CURV_SHAPES),
    params:
        n_scalar=CURV["n_scalar"],
        axes=config["ellipsoid_axes"],
    log:
        "results/logs/run_curvature_mesh/{shape}_L{level}.log",
    benchmark:
        "results/benchmarks/run_curvature_mesh/{shape}_L{level}.tsv"
    threads: 1
    resources:
        mem_mb=lambda wc: mem_mb(wc.level, arrays=2, shape=wc.shape),
        runtime=lambda wc: 5 + n_faces(wc.level, wc.shape) // 100_000,
    script:
        "../scripts/run_curvature_mesh.py"


rule make_curvature_tables:
    input:
        rows=curvature_rows(),
    output:
        table="results/tables/curvature_convergence.csv",
        table_provenance="results/tables/curvature_convergence.provenance.json",
        slopes="results/tables/curvature_slopes.csv",
        slopes_provenance="results/tables/curvature_slopes.provenance.json",
    log:
        "results/logs/make_curvature_tables/curvature.log",
    script:
        "../scripts/make_curvature_tables.py"


rule run_connection_spectrum:
    input:
        **connection_inputs(),
    output:
        table="results/tables/connection_spectrum.csv",
        table_provenance="results/tables/connection_spectrum.provenance.json",
        smoothing="results/tables/connection_smoothing.csv",
        smoothing_provenance="results/tables/connection_smoothing.provenance.json",
        arrays=f"results/experiments/connection/sphere_L{CURV['spectrum_level']}.npz",
    params:
        n_eigenvalues=CURV["n_eigenvalues"],
        times=CURV["smoothing_times"],
        noise=CURV["smoothing_noise"],
        seed=CURV["smoothing_seed"],
    log:
        f"results/logs/run_connection_spectrum/sphere_L{CURV['spectrum_level']}.log",
    benchmark:
        f"results/benchmarks/run_connection_spectrum/sphere_L{CURV['spectrum_level']}.tsv"
    threads: 1
    resources:
        mem_mb=mem_mb(CURV["spectrum_level"], arrays=8,
                      columns=3 * CURV["spectrum_n_fields"]),
        runtime=runtime_min(CURV["spectrum_level"]),
    script:
        "../scripts/run_connection_spectrum.py"


rule plot_beyond_shape_operator:
    input:
        table="results/tables/curvature_convergence.csv",
        slopes="results/tables/curvature_slopes.csv",
        arrays=curvature_row_path(CURV["drawn_shape"], CURV["drawn_level"], ".npz"),
        code=covder_source("curvature_plots.py"),
    output:
        report("results/figures/beyond_shape_operator.png",
               caption="../report/beyond_shape_operator.rst", category="Beyond the paper"),
    log:
        "results/logs/plot_beyond_shape_operator/figure.log",
    script:
        "../scripts/plot_curvature_shape_operator.py"


rule plot_beyond_connection_laplacian:
    input:
        table="results/tables/connection_spectrum.csv",
        smoothing="results/tables/connection_smoothing.csv",
        arrays=f"results/experiments/connection/sphere_L{CURV['spectrum_level']}.npz",
        code=covder_source("curvature_plots.py"),
    output:
        report("results/figures/beyond_connection_laplacian.png",
               caption="../report/beyond_connection_laplacian.rst",
               category="Beyond the paper"),
    log:
        "results/logs/plot_beyond_connection_laplacian/figure.log",
    script:
        "../scripts/plot_connection_laplacian.py"
