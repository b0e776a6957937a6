# Config validation, wildcard constraints, path helpers and target functions.

import difflib
import os
import re

import yaml
from snakemake.exceptions import WorkflowError
from snakemake.utils import validate


def _check_keys(cfg, schema_file):
    """Fail on unknown top-level keys with a one-line message that names them and
    suggests the closest known key (the schema's own message dumps the whole schema)."""
    with open(schema_file) as fh:
        known = list(yaml.safe_load(fh)["properties"])
    unknown = [k for k in cfg if k not in known]
    if unknown:
        hints = []
        for key in unknown:
            close = difflib.get_close_matches(str(key), known, n=1)
            hints.append(f"{key!r}" + (f" (did you mean {close[0]!r}?)" if close else ""))
        raise ValueError(f"config: unknown key {', '.join(hints)}; "
                         f"known keys: {', '.join(known)}")


_check_keys(config, os.path.join(workflow.basedir, "config", "schemas", "config.schema.yaml"))
# Types, ranges and defaults. The schema path is relative to this .smk file (snakemake
# resolves it against the directory of the file calling validate, current_basedir).
validate(config, "../../config/schemas/config.schema.yaml")


def _check_sizes(cfg):
    """Cross-key checks the schema cannot express: every N_f must fit the basis."""
    size = cfg["scalar_basis_size"]
    for key in ("fig04_n_scalar", "n_scalar_default", "fig06_n_scalar", "fig07_n_scalar",
                "fig08_n_scalar", "fig02_n_scalar"):
        if cfg[key] > size:
            raise ValueError(f"config: {key} ({cfg[key]}) exceeds scalar_basis_size ({size})")
    too_big = [n for n in cfg["fig03_n_scalars"] if n > size]
    if too_big:
        raise ValueError(f"config: fig03_n_scalars {too_big} exceed scalar_basis_size ({size})")
    fluids = cfg["fluids"]
    too_big = [n for n in fluids["steady"]["n_scalars"] if n > size]
    if too_big:
        raise ValueError(f"config: fluids.steady.n_scalars {too_big} exceed "
                         f"scalar_basis_size ({size})")
    if fluids["periodic"]["n_scalar"] > size:
        raise ValueError(f"config: fluids.periodic.n_scalar ({fluids['periodic']['n_scalar']})"
                         f" exceeds scalar_basis_size ({size})")


_check_sizes(config)


def _check_files(cfg):
    """Mesh files named in the config must exist (before any job runs)."""
    path = cfg["fluids"]["surfaces"]["scan"].get("file")
    if path is not None and not os.path.isfile(path):
        raise ValueError(f"config: fluids.surfaces.scan.file: no such mesh file {path!r} "
                         f"(relative paths are from {os.getcwd()})")


_check_files(config)


# --------------------------------------------------------------------------- wildcards
# covder.shapes.make names: icospheres and ellipsoids (Figures 3, 4, 6, 8), the remeshed
# irregular unit sphere (Figure 7) and the wavy surface of revolution (Figure 2); the
# design shapes (Figures 5, 9-11): the spheroid (1, 1, 0.7) and the Oloid
# (covder.design.design_mesh, rule make_design_mesh), the torus and pymeshlab's cow scan.
SHAPES = ("sphere", "ellipsoid", "irregular_sphere", "revolution",
          "spheroid", "oloid", "torus", "cow")


def choice_pattern(choices):
    """Regex matching exactly one of ``choices`` (for wildcard_constraints)."""
    return "|".join(re.escape(str(c)) for c in choices)


wildcard_constraints:
    shape=choice_pattern(SHAPES),
    level=r"\d+",
    size=r"\d+",
    n_scalar=r"\d+",


# --------------------------------------------------------------------------- paths
# Face counts of the shapes whose count is not the icosphere's: the scans ignore the
# level (covder.shapes.sample_scan), the torus is a (16 * 2**L) x k grid.
SCAN_FACES = {"cow": 5804}


def n_faces(level, shape=None):
    """Face count of level ``level`` of ``shape``: the icosahedron's subdivision (sphere,
    ellipsoid, spheroid) unless ``shape`` is a scan (its fixed count, SCAN_FACES) or the
    torus (covder.shapes.torus); an upper bound for the other shapes (level 5:
    irregular_sphere 12,344 faces, revolution 7,300; level 4: oloid about 4,800), used for
    the scalar-basis cap and the resource estimates."""
    if shape in SCAN_FACES:
        return SCAN_FACES[shape]
    if shape == "torus":
        n = 16 * 2 ** int(level)
        return 2 * n * max(8, round(n * 0.4))
    return 20 * 4 ** int(level)


# The vortex runs of Figures 14-16 and the bases and mesh they need are the longest
# chain of make paper (about 3 of its minutes on two cores); they start first.
FLUID_CHAIN_PRIORITY = 10


def scalar_size(level, shape=None):
    """N_f of the shared scalar basis of a mesh: the configured size, capped at faces - 2."""
    return min(config["scalar_basis_size"], n_faces(level, shape) - 2)


def mesh_path(shape, level):
    return f"results/meshes/{shape}_L{level}.ply"


def scalar_basis_path(shape, level):
    return f"results/bases/{shape}_L{level}/scalar_{scalar_size(level, shape)}.npz"


def vector_basis_path(shape, level, size, n_scalar):
    """N_D = ``size`` eigen 1-forms whose operator matrices use the first ``n_scalar``
    scalar eigenfunctions (the N_f is saved in the basis, so it is in the name)."""
    return f"results/bases/{shape}_L{level}/vector_{size}_nf{n_scalar}.npz"


def scalar_basis_of(wildcards):
    """Input function: the scalar basis of the wildcards' mesh."""
    return scalar_basis_path(wildcards.shape, wildcards.level)


def experiment_paths(fig, shape, levels, suffix):
    return [f"results/experiments/{fig}/{shape}_L{level}{suffix}" for level in levels]


def densest(levels):
    return max(int(level) for level in levels)


def covder_source(module):
    """Absolute path of a covder module, found without importing covder. A figure rule
    lists its drawing code as an input, so restyling redraws (and only redraws)."""
    import importlib.util

    spec = importlib.util.find_spec("covder")
    if spec is None or not spec.submodule_search_locations:
        raise WorkflowError("covder is not importable here: pip install -e . first")
    return os.path.join(spec.submodule_search_locations[0], module)


# --------------------------------------------------------------------------- design
# Vector-field design (Figures 5, 9-12; workflow/rules/design.smk): config["design"].
DESIGN = config["design"]


def design_level(shape):
    return DESIGN["shapes"][shape]["level"]


def design_scalar_path(shape, level, n_scalar):
    return f"results/bases/{shape}_L{level}/scalar_{n_scalar}.npz"


def design_inputs(shape):
    """Mesh, design scalar basis and shared vector basis of a design shape."""
    s = DESIGN["shapes"][shape]
    level = s["level"]
    return {
        "mesh": mesh_path(shape, level),
        "scalar": design_scalar_path(shape, level, s["n_scalar"]),
        "vector": vector_basis_path(shape, level, s["n_fields"], scalar_size(level, shape)),
    }


def sphere_design_inputs(wildcards):
    level = int(wildcards.level)
    n_scalar = max([DESIGN["sphere_n_scalar"], *DESIGN["sphere_n_scalar_sweep"]])
    return {
        "mesh": mesh_path("sphere", level),
        "scalar": design_scalar_path("sphere", level, n_scalar),
        "vector": vector_basis_path("sphere", level, DESIGN["sphere_n_fields"],
                                    scalar_size(level)),
    }


# --------------------------------------------------------------------------- fluids
# Euler fluids (Section 5.3, Figures 13-16; workflow/rules/fluids.smk): config["fluids"].
FLUIDS = config["fluids"]
FLUID_SURFACES = ("torus", "scan")
FLUID_VORTEX_RUNS = ("fig14_torus_pair", "fig15_scan_pair", "fig16_colliding_pairs",
                     "fig16_triangle", "fig16_triangle_paper")


wildcard_constraints:
    surface=choice_pattern(FLUID_SURFACES),
    run=choice_pattern(FLUID_VORTEX_RUNS),


# --------------------------------------------------------------------------- paths
def fluid_surface(name):
    return FLUIDS["surfaces"][name]


def fluid_user_file(surface):
    """[the user's mesh file] of a surface that names one (fluids.surfaces.scan.file)."""
    path = fluid_surface(surface).get("file") if surface == "scan" else None
    return [path] if path else []


def fluid_mesh_path(surface):
    return f"results/meshes/fluids/{surface}.ply"


def fluid_scalar_path(surface):
    return f"results/bases/fluids/{surface}/scalar_{fluid_surface(surface)['n_scalar']}.npz"


def fluid_vector_path(surface):
    spec = fluid_surface(surface)
    return (f"results/bases/fluids/{surface}/"
            f"vector_{spec['vector_basis_size']}_nf{spec['n_scalar']}.npz")


def periodic_level():
    return int(FLUIDS["periodic"]["level"])


def periodic_path(what):
    """results/experiments/fig13/sphere_L{level}_{what} of the configured level."""
    return f"results/experiments/fig13/sphere_L{periodic_level()}_{what}"


def viscosity_path(what):
    """results/experiments/viscosity/sphere_L{level}_{what} (the Figure 13 level)."""
    return f"results/experiments/viscosity/sphere_L{periodic_level()}_{what}"


def viscosity_n_scalar():
    """N_f of the deformation form: between the model's N_f and the saved scalar basis."""
    n = int(FLUIDS["viscosity"]["n_scalar"])
    lo, hi = int(FLUIDS["periodic"]["n_scalar"]), scalar_size(periodic_level())
    if not lo <= n <= hi:
        raise ValueError(f"config: fluids.viscosity.n_scalar ({n}) must be between "
                         f"fluids.periodic.n_scalar ({lo}) and the sphere's scalar basis "
                         f"size ({hi}, scalar_basis_size capped by the faces)")
    return n


def vortex_surface(run):
    return FLUIDS["vortices"][run]["surface"]


def vortex_path(run, what):
    return f"results/experiments/fluids_vortices/{run}_{what}"


def fluid_faces(surface):
    """Face-count estimate for resources: exact for the torus, the raw scan's count
    (an upper bound after remeshing) for the scan."""
    if surface == "torus":
        n = 16 * 2 ** int(fluid_surface("torus")["level"])
        return 2 * n * max(8, round(n * 0.4))
    return 60_000


def fluid_mem_mb(faces, n_vector, n_scalar):
    """Memory (MB) of a fluid run: the reduced tensor D̂ (k N² doubles), the rotated
    gradients and gradients (6 F N), the vector fields (3 F k) and work space."""
    doubles = n_vector * n_scalar**2 + 6 * faces * n_scalar + 6 * faces * n_vector
    return int(600 + 8 * doubles / 1e6)


def fluid_runtime_min(faces, n_vector, n_scalar, steps=1000):
    """Wall-time estimate (minutes): building D̂ (measured ~10-14 s for F N² k =
    6e10 on a shared 2-core machine) plus the steps and the frames, with a margin."""
    return int(10 + 4 * (faces * n_scalar**2 * n_vector / 6e10 * 14
                         + steps * n_vector * n_scalar**2 / 3e6 * 3e-3) / 60)


def fluid_targets():
    runs = FLUID_VORTEX_RUNS
    return [
        "results/figures/fluid_steady_states.png",
        "results/tables/fluid_steady_states.csv",
        "results/tables/fluid_steady_slopes.csv",
        "results/figures/fig13_periodic.png",
        "results/animations/fig13_periodic.gif",
        "results/tables/fig13_periodic.csv",
        "results/tables/fig13_periodic_frames.csv",
        "results/figures/fig14_torus_pair.png",
        "results/figures/fig15_scan_pair.png",
        "results/figures/fig16_vortex_structures.png",
        "results/tables/fig14_16_vortices.csv",
        *[f"results/animations/{run}.gif" for run in runs],
        # beyond the paper: viscosity from the Killing operator
        "results/figures/beyond_viscosity.png",
        "results/tables/beyond_viscosity.csv",
        "results/tables/beyond_viscosity.provenance.json",
        "results/tables/beyond_viscosity_rates.csv",
        "results/tables/beyond_viscosity_rates.provenance.json",
    ]


# --------------------------------------------------------------------------- resources
def mem_mb(level, base=500, arrays=5, columns=None, shape=None):
    """Memory estimate (MB) of a job on a level-``level`` mesh: ``base`` for the
    interpreter and libraries plus ``arrays`` dense (faces x ``columns``) float64
    arrays (eigensolver work space, basis functions; ``columns`` defaults to N_f;
    pass ``3 * N_D`` for the (N_D, faces, 3) fields of a vector basis)."""
    columns = scalar_size(level, shape) if columns is None else int(columns)
    return int(base + arrays * 8 * n_faces(level, shape) * columns / 1e6)


def runtime_min(level, base=5, seconds_per_mface_nf=10.0, shape=None):
    """Wall-time estimate (minutes) of a job on a level-``level`` mesh, from measured
    eigensolver times (about 50 s for 81,920 faces and N_f = 200), with a margin."""
    return int(base + seconds_per_mface_nf * n_faces(level, shape)
               * scalar_size(level, shape) / 1e6 / 60)


# --------------------------------------------------------------------------- targets
def all_figures():
    return [
        "results/figures/fig02_geodesic_parallels.png",
        "results/figures/fig03_sphere_convergence.png",
        "results/figures/fig04_ellipsoid_properties.png",
        "results/figures/fig06_parallel_transport.png",
        "results/figures/fig07_irregular_transport.png",
        "results/figures/fig08_local_parameterization.png",
    ]


def all_tables():
    tables = []
    for name in ("fig02_geodesic_parallels",
                 "fig03_sphere_convergence", "fig03_slopes",
                 "fig04_ellipsoid_properties", "fig04_slopes",
                 "fig06_transport", "lemma_checks",
                 "fig07_transport_smoothness", "fig08_parameterization"):
        tables += [f"results/tables/{name}.csv", f"results/tables/{name}.provenance.json"]
    return tables


def design_figures():
    return [f"results/figures/{name}.png" for name in (
        "fig05_killing", "fig09_oloid", "fig10_symmetry", "fig11_smoothest",
        "fig12_sphere")]


def design_tables():
    out = []
    for name in ("fig05_killing", "fig09_oloid_geodesic", "fig10_symmetry",
                 "fig11_smoothest", "fig12_dirichlet_energy", "fig12_n_scalar_sweep"):
        out += [f"results/tables/{name}.csv", f"results/tables/{name}.provenance.json"]
    return out


def paper_table_targets():
    """The paper-vs-ours table (rule make_paper_table, issue 6)."""
    return ["results/tables/paper_vs_ours.csv", "results/tables/paper_vs_ours.md",
            "results/tables/paper_vs_ours.provenance.json", "results/report/tables.html"]


def all_targets():
    return (all_figures() + all_tables() + design_figures() + design_tables()
            + fluid_targets() + curvature_targets() + fullres_targets()
            + rough_targets() + open_targets() + paper_table_targets())


# --------------------------------------------------------------------------- Figure 7, rough meshes
def fig07_mesh():
    """(shape, level) of Figure 7's mesh (config fig07_mesh)."""
    shape = config["fig07_mesh"]
    return shape, 0 if shape in SCAN_FACES else int(config["fig07_level"])


# Issue 12's badly shaped meshes (rules/rough.smk).
ROUGH = config["rough_meshes"]


def rough_targets():
    return ["results/figures/rough_meshes.png", "results/tables/rough_meshes.csv",
            "results/tables/rough_meshes.provenance.json"]


# Issue 15's open surfaces (rules/open.smk).
OPEN = config["open_surfaces"]


def open_targets():
    return ["results/figures/open_surfaces.png", "results/tables/open_surfaces.csv",
            "results/tables/open_surfaces.provenance.json"]
