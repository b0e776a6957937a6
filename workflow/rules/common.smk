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


_check_sizes(config)


# --------------------------------------------------------------------------- wildcards
# covder.shapes.make names: icospheres and ellipsoids (Figures 3, 4, 6, 8), the remeshed
# irregular unit sphere (Figure 7) and the wavy surface of revolution (Figure 2).
SHAPES = ("sphere", "ellipsoid", "irregular_sphere", "revolution")


def choice_pattern(choices):
    """Regex matching exactly one of ``choices`` (for wildcard_constraints)."""
    return "|".join(re.escape(str(c)) for c in choices)


wildcard_constraints:
    shape=choice_pattern(SHAPES),
    level=r"\d+",
    size=r"\d+",
    n_scalar=r"\d+",


# --------------------------------------------------------------------------- paths
def n_faces(level):
    """Face count of subdivision level ``level`` of the icosahedron (sphere, ellipsoid);
    an upper bound for the other shapes (level 5: irregular_sphere 12,344 faces,
    revolution 7,300), used for the scalar-basis cap and the resource estimates."""
    return 20 * 4 ** int(level)


def scalar_size(level):
    """N_f of the scalar basis of a level: the configured size, capped at faces - 2."""
    return min(config["scalar_basis_size"], n_faces(level) - 2)


def mesh_path(shape, level):
    return f"results/meshes/{shape}_L{level}.ply"


def scalar_basis_path(shape, level):
    return f"results/bases/{shape}_L{level}/scalar_{scalar_size(level)}.npz"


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


# --------------------------------------------------------------------------- resources
def mem_mb(level, base=500, arrays=5, columns=None):
    """Memory estimate (MB) of a job on a level-``level`` mesh: ``base`` for the
    interpreter and libraries plus ``arrays`` dense (faces x ``columns``) float64
    arrays (eigensolver work space, basis functions; ``columns`` defaults to N_f;
    pass ``3 * N_D`` for the (N_D, faces, 3) fields of a vector basis)."""
    columns = scalar_size(level) if columns is None else int(columns)
    return int(base + arrays * 8 * n_faces(level) * columns / 1e6)


def runtime_min(level, base=5, seconds_per_mface_nf=10.0):
    """Wall-time estimate (minutes) of a job on a level-``level`` mesh, from measured
    eigensolver times (about 50 s for 81,920 faces and N_f = 200), with a margin."""
    return int(base + seconds_per_mface_nf * n_faces(level) * scalar_size(level) / 1e6 / 60)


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


def all_targets():
    return all_figures() + all_tables()
