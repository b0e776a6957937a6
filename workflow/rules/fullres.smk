# Beyond the paper (issue 7, item 3): full-resolution ("hat basis") parallel transport
# with expm_multiply: config["fullres"] (covder.fullres).
#
# Per icosphere level, run_fullres_sphere transports U = (0, z, -y) along itself for
# fullres.turns turns with every configured full-resolution method; run_fullres_basis
# recomputes Figure 6's reduced-basis result (fig06_level, max(fig06_n_ds) fields,
# fig06_n_scalar) in the same workflow, with its time and memory; make_fullres_table
# joins them into results/tables/fullres_transport.csv (+ slopes over the levels);
# run_fullres_singularities transports a field with many zeros on Figure 6's mesh,
# where the basis fails; plot_fullres_transport draws from the saved files only.
# Resources (measured on a loaded 2-core machine): run_fullres_sphere 36 s / 307 MB at
# level 5 and 103 s / 545 MB at level 6; the basis row 6 s / 520 MB, the singularity
# example 17 s / 559 MB (level 5); the estimates below are about 2x that.
import math

FULLRES = config["fullres"]


def fullres_levels():
    return [int(level) for level in FULLRES["levels"]]


def fullres_methods(level):
    """The configured methods that run at ``level`` (fullres.max_level caps some)."""
    caps = FULLRES["max_level"]
    return [m for m in FULLRES["methods"] if int(level) <= int(caps.get(m, 99))]


def fullres_basis_inputs():
    level = config["fig06_level"]
    return {
        "mesh": mesh_path("sphere", level),
        "scalar": scalar_basis_path("sphere", level),
        "vector": vector_basis_path("sphere", level, max(config["fig06_n_ds"]),
                                    config["fig06_n_scalar"]),
    }


if int(FULLRES["figure_level"]) not in fullres_levels():
    raise ValueError(f"config: fullres.figure_level ({FULLRES['figure_level']}) is not one "
                     f"of fullres.levels {FULLRES['levels']}")


rule run_fullres_sphere:
    input:
        mesh=mesh_path("sphere", "{level}"),
    output:
        table="results/experiments/fullres/sphere_L{level}.csv",
        arrays="results/experiments/fullres/sphere_L{level}.npz",
    params:
        methods=lambda wc: fullres_methods(wc.level),
        t=2 * math.pi * float(FULLRES["turns"]),
        history=FULLRES["history"],
    log:
        "results/logs/run_fullres_sphere/sphere_L{level}.log",
    benchmark:
        "results/benchmarks/run_fullres_sphere/sphere_L{level}.tsv"
    threads: 1
    resources:
        # ~80 (faces x 6) float64 arrays: sparse operators, LU fill, frames, saved arrays
        mem_mb=lambda wc: mem_mb(wc.level, arrays=80, columns=6),
        runtime=lambda wc: 5 + n_faces(wc.level) // 4000,
    script:
        "../scripts/run_fullres_sphere.py"


rule run_fullres_basis:
    input:
        **fullres_basis_inputs(),
    output:
        table=f"results/experiments/fullres/basis_L{config['fig06_level']}.csv",
    params:
        t=2 * math.pi * float(FULLRES["turns"]),
        history=FULLRES["history"],
    log:
        f"results/logs/run_fullres_basis/sphere_L{config['fig06_level']}.log",
    benchmark:
        f"results/benchmarks/run_fullres_basis/sphere_L{config['fig06_level']}.tsv"
    threads: 1
    resources:
        mem_mb=mem_mb(config["fig06_level"], arrays=8, columns=3 * max(config["fig06_n_ds"])),
        runtime=runtime_min(config["fig06_level"]),
    script:
        "../scripts/run_fullres_basis.py"


rule make_fullres_table:
    input:
        levels=expand("results/experiments/fullres/sphere_L{level}.csv",
                      level=fullres_levels()),
        basis=f"results/experiments/fullres/basis_L{config['fig06_level']}.csv",
    output:
        table="results/tables/fullres_transport.csv",
        table_provenance="results/tables/fullres_transport.provenance.json",
        slopes="results/tables/fullres_slopes.csv",
        slopes_provenance="results/tables/fullres_slopes.provenance.json",
    log:
        "results/logs/make_fullres_table/fullres.log",
    resources:
        mem_mb=500,
        runtime=5,
    script:
        "../scripts/make_fullres_table.py"


rule run_fullres_singularities:
    input:
        **fullres_basis_inputs(),
    output:
        table="results/tables/fullres_singularities.csv",
        table_provenance="results/tables/fullres_singularities.provenance.json",
        arrays=f"results/experiments/fullres/singularities_L{config['fig06_level']}.npz",
    params:
        degree=FULLRES["singular_degree"],
        methods=FULLRES["singular_methods"],
        t=2 * math.pi * float(FULLRES["turns"]),
    log:
        f"results/logs/run_fullres_singularities/sphere_L{config['fig06_level']}.log",
    benchmark:
        f"results/benchmarks/run_fullres_singularities/sphere_L{config['fig06_level']}.tsv"
    threads: 1
    resources:
        mem_mb=mem_mb(config["fig06_level"], arrays=8, columns=3 * max(config["fig06_n_ds"])),
        runtime=runtime_min(config["fig06_level"]) + n_faces(config["fig06_level"]) // 4000,
    script:
        "../scripts/run_fullres_singularities.py"


rule plot_fullres_transport:
    input:
        table="results/tables/fullres_transport.csv",
        slopes="results/tables/fullres_slopes.csv",
        arrays=f"results/experiments/fullres/sphere_L{FULLRES['figure_level']}.npz",
        singular="results/tables/fullres_singularities.csv",
        singular_arrays=f"results/experiments/fullres/singularities_L{config['fig06_level']}.npz",
        code=[covder_source("fullres_plots.py"), covder_source("plotting.py")],
    output:
        report(
            "results/figures/beyond_fullres_transport.png",
            caption="../report/beyond_fullres.rst",
            category="Beyond the paper",
        ),
    log:
        "results/logs/plot_fullres_transport/fullres.log",
    benchmark:
        "results/benchmarks/plot_fullres_transport/fullres.tsv"
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/plot_fullres_transport.py"


def fullres_targets():
    tables = []
    for name in ("fullres_transport", "fullres_slopes", "fullres_singularities"):
        tables += [f"results/tables/{name}.csv", f"results/tables/{name}.provenance.json"]
    return tables + ["results/figures/beyond_fullres_transport.png"]
