"""Where the workflow's files go and how large its bases are: :class:`Plan`.

One :class:`Plan` is built from the validated config in workflow/rules/common.smk. Its
methods give the paths of meshes, bases and experiment files under the results folder
(config ``results``), and the input, params and priority functions of the rules (each
takes the job's ``wildcards``); the resource estimates are in :class:`Resources`.

Meshes are ``meshes/{shape}_L{level}.ply`` for every shape: the names of
:data:`covder.shapes.SHAPES` (built by :func:`covder.shapes.make`) and ``scan``, the
fluid experiments' scan (config ``fluids.surfaces.scan``: a pymeshlab sample or the
user's file, remeshed when ``target_edge_length`` > 0; its level is always 0).
A mesh's bases are ``bases/{shape}_L{level}/scalar_{N_f}.npz`` and
``vector_{N_D}_nf{N_f}.npz``; a vector basis is computed from the mesh's shared scalar
basis (``scalar_basis_size``, capped by the faces) truncated to its N_f, except the
fluid surfaces' (torus, scan), whose scalar basis has exactly their N_f.
"""

from __future__ import annotations

import importlib.util
import math
import os
import re
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from covder.shapes.registry import SHAPES, face_count
from covder.tools.workflow.targets import VORTEX_RUNS, all_targets, paper_table_inputs

__all__ = ["Plan", "choice_pattern", "covder_source", "SCAN_FACES", "FLUID_SURFACES",
           "FLUID_CHAIN_PRIORITY", "mesh_shapes", "n_faces"]

#: Face counts of the scans the workflow uses (they ignore the level); ``scan`` is an
#: upper bound for the fluid scan (the raw bunny has 56,172 faces; a remesh fewer).
SCAN_FACES = {"cow": 5804, "scan": 60_000}

#: The vortex experiments' surfaces (config ``fluids.surfaces``): the torus, the scan and
#: the unit sphere (a control with room for what the scan is too small for).
FLUID_SURFACES = ("torus", "scan", "sphere")

#: The vortex runs of Figures 14-16, their meshes and bases are the longest chain of
#: make paper (about 3 of its minutes on two cores); they start first.
FLUID_CHAIN_PRIORITY = 10


def choice_pattern(choices: Iterable[Any]) -> str:
    r"""Regex matching exactly one of ``choices`` (for wildcard_constraints).

    Parameters
    ----------
    choices : iterable
        The allowed values (formatted with ``str``).

    Returns
    -------
    str

    Examples
    --------
    >>> from covder.tools.workflow import choice_pattern
    >>> choice_pattern(["sphere", "bunny10k", "a.b"])
    'sphere|bunny10k|a\\.b'
    """
    return "|".join(re.escape(str(c)) for c in choices)


def mesh_shapes() -> tuple[str, ...]:
    """Every ``{shape}`` of a mesh path: covder.shapes.SHAPES and the fluid ``scan``.

    Returns
    -------
    tuple of str

    Examples
    --------
    >>> from covder.tools.workflow import mesh_shapes
    >>> mesh_shapes()[0], mesh_shapes()[-1]
    ('sphere', 'scan')
    """
    return (*SHAPES, "scan")


def n_faces(level: int | str, shape: str | None = None) -> int:
    """Face count of level ``level`` of ``shape``.

    The icosahedron's subdivision (sphere, ellipsoid, spheroid) unless ``shape`` is a
    scan (its fixed count, :data:`SCAN_FACES`) or the torus (covder.shapes.torus); an
    upper bound for the other shapes, used for the scalar-basis cap and the resource
    estimates.

    Parameters
    ----------
    level : int or str
    shape : str, optional

    Returns
    -------
    int

    Examples
    --------
    >>> from covder.tools.workflow import n_faces
    >>> n_faces(2), n_faces(0, "cow")
    (320, 5804)
    """
    if shape in SCAN_FACES:
        return SCAN_FACES[shape]
    exact = face_count(shape, int(level)) if shape is not None else None
    return exact if exact is not None else 20 * 4 ** int(level)


def covder_source(module: str) -> str:
    """Path of covder module ``module``, found without importing it.

    A figure rule lists its drawing code as an input, so restyling redraws (and only
    redraws).

    Parameters
    ----------
    module : str
        A dotted module name, ``"covder.plots.transport"``.

    Returns
    -------
    str

    Raises
    ------
    RuntimeError
        If covder is not importable.
    ValueError
        If ``module`` is not a covder module.
    FileNotFoundError
        If there is no such module.

    Examples
    --------
    >>> from covder.tools.workflow import covder_source
    >>> covder_source("covder.plots.transport").endswith("covder/plots/transport.py")
    True
    """
    spec = importlib.util.find_spec("covder")
    if spec is None or not spec.submodule_search_locations:
        raise RuntimeError("covder is not importable here: pip install -e . first")
    root = Path(spec.submodule_search_locations[0])
    parts = module.split(".")
    if parts[0] != "covder":
        raise ValueError(f"not a covder module: {module!r}")
    base = root.joinpath(*parts[1:])
    for path in (base.with_suffix(".py"), base / "__init__.py"):
        if path.is_file():
            return os.fspath(path)
    raise FileNotFoundError(f"no module {module!r} under {root}")


def _get(wildcards: Any, name: str, default: Any = None) -> Any:
    return getattr(wildcards, name, default)


class Plan:
    """Paths, basis sizes and rule functions of the workflow for one validated config.

    Parameters
    ----------
    config : mapping
        The validated config (``config/config.yaml`` with the schema's defaults).

    Examples
    --------
    >>> from pathlib import Path
    >>> import yaml
    >>> import covder
    >>> from covder.tools.workflow import Plan
    >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
    >>> plan = Plan(yaml.safe_load((root / "config/config.yaml").read_text()))
    >>> plan.mesh("sphere", 3)
    'results/meshes/sphere_L3.ply'
    """

    def __init__(self, config: Mapping[str, Any]):
        self.config = config
        self.root = str(config.get("results", "results")).rstrip("/")
        self.fluids = config["fluids"]
        self.design = config["design"]

    # ------------------------------------------------------------------ paths
    def res(self, path: str) -> str:
        """``path`` under the results folder (``res("tables/x.csv")``)."""
        return f"{self.root}/{path}"

    def scalar_size(self, level: int | str, shape: str | None = None) -> int:
        """N_f of the shared scalar basis of a mesh: scalar_basis_size, capped at
        faces - 2."""
        return min(self.config["scalar_basis_size"], n_faces(level, shape) - 2)

    def mesh(self, shape: str, level: int | str) -> str:
        """``meshes/{shape}_L{level}.ply`` under the results folder."""
        return self.res(f"meshes/{shape}_L{level}.ply")

    def scalar_basis(self, shape: str, level: int | str, size: int | None = None) -> str:
        """The scalar basis of ``size`` functions (None: the shared one) of a mesh."""
        size = self.scalar_size(level, shape) if size is None else int(size)
        return self.res(f"bases/{shape}_L{level}/scalar_{size}.npz")

    def vector_basis(self, shape: str, level: int | str, size: int,
                     n_scalar: int | None = None) -> str:
        """N_D = ``size`` eigen 1-forms whose operator matrices use the first ``n_scalar``
        scalar eigenfunctions (None: the shared basis's N_f; saved in the basis, so it
        is in the name)."""
        n_scalar = self.scalar_size(level, shape) if n_scalar is None else int(n_scalar)
        return self.res(f"bases/{shape}_L{level}/vector_{int(size)}_nf{n_scalar}.npz")

    def experiment(self, fig: str, name: str) -> str:
        """``experiments/{fig}/{name}`` under the results folder."""
        return self.res(f"experiments/{fig}/{name}")

    def experiment_paths(self, fig: str, shape: str, levels: Iterable[int | str],
                         suffix: str) -> list[str]:
        """``experiments/{fig}/{shape}_L{level}{suffix}`` for each level."""
        return [self.experiment(fig, f"{shape}_L{level}{suffix}") for level in levels]

    def targets(self) -> list[str]:
        """Every target of rule all (:func:`~covder.tools.workflow.targets.all_targets`)."""
        return all_targets(self.root)

    def paper_table_inputs(self) -> list[str]:
        """The tables the paper-vs-ours table reads, under the results folder."""
        return paper_table_inputs(self.root)

    # ------------------------------------------------------------------ meshes
    def fluid_mesh(self, surface: str) -> tuple[str, int]:
        """(shape, level) of a fluid surface: the torus or the sphere of its level, the
        scan (level 0)."""
        if surface in ("torus", "sphere"):
            return surface, int(self.fluids["surfaces"][surface]["level"])
        if surface == "scan":
            return "scan", 0
        raise ValueError(f"unknown fluid surface {surface!r}; one of {FLUID_SURFACES}")

    def is_fluid_mesh(self, shape: str, level: int | str) -> bool:
        """Whether (shape, level) is the mesh of the torus or the scan, whose bases have
        N_f of their own and are the longest chain (the sphere's are the shared ones of
        Figures 3 and 6)."""
        return any(self.fluid_mesh(s) == (shape, int(level)) for s in ("torus", "scan"))

    def mesh_spec(self, wildcards: Any) -> dict[str, Any]:
        """params of make_mesh: the keyword arguments of covder.shapes.make (the
        configured axes of the ellipsoid), or the scan's config."""
        shape = _get(wildcards, "shape")
        if shape == "ellipsoid":
            return {"axes": list(self.config["ellipsoid_axes"])}
        if shape == "scan":
            return dict(self.fluids["surfaces"]["scan"])
        return {}

    def user_mesh_file(self, wildcards: Any) -> list[str]:
        """[the user's mesh file] of the scan when it names one (editing it rebuilds)."""
        if _get(wildcards, "shape") != "scan":
            return []
        path = self.fluids["surfaces"]["scan"].get("file")
        return [path] if path else []

    def chain_priority(self, wildcards: Any) -> int:
        """priority of the meshes and bases of the fluid surfaces (the longest chain)."""
        fluid = self.is_fluid_mesh(_get(wildcards, "shape"), _get(wildcards, "level"))
        return FLUID_CHAIN_PRIORITY if fluid else 0

    # ------------------------------------------------------------------ bases
    def vector_scalar_size(self, shape: str, level: int | str, n_scalar: int | str) -> int:
        """N_f of the scalar basis a vector basis with ``n_scalar`` is computed from: the
        fluid surface's own N_f for its vector basis, else the shared basis's."""
        for surface in FLUID_SURFACES:
            spec = self.fluids["surfaces"][surface]
            if (self.fluid_mesh(surface) == (shape, int(level))
                    and int(spec["n_scalar"]) == int(n_scalar)):
                return int(n_scalar)
        return self.scalar_size(level, shape)

    def vector_basis_scalar(self, wildcards: Any) -> str:
        """Input function: the scalar basis compute_vector_basis starts from."""
        shape, level = wildcards.shape, wildcards.level
        return self.scalar_basis(shape, level,
                                 self.vector_scalar_size(shape, level, wildcards.n_scalar))

    def scalar_basis_of(self, wildcards: Any) -> str:
        """Input function: the shared scalar basis of the wildcards' mesh."""
        return self.scalar_basis(wildcards.shape, wildcards.level)

    def shared_scalar(self, shape: str):
        """Input function of rules with a ``{level}`` wildcard on one shape: its shared
        scalar basis."""
        def scalar_basis(wildcards: Any) -> str:
            """The path for one job."""
            return self.scalar_basis(shape, wildcards.level)
        return scalar_basis

    def shared_vector(self, shape: str, size: int, n_scalar: int | None = None):
        """Input function of rules with a ``{level}`` wildcard on one shape: its vector
        basis of ``size`` fields with ``n_scalar`` (None: the shared basis's N_f)."""
        def vector_basis(wildcards: Any) -> str:
            """The path for one job."""
            return self.vector_basis(shape, wildcards.level, size, n_scalar)
        return vector_basis

    def basis_inputs(self, shape: str, level: int | str, size: int,
                     n_scalar: int | None = None) -> dict[str, str]:
        """``{mesh, scalar, vector}`` of a one-mesh experiment (shared scalar basis)."""
        return {"mesh": self.mesh(shape, level), "scalar": self.scalar_basis(shape, level),
                "vector": self.vector_basis(shape, level, size, n_scalar)}

    # ------------------------------------------------------------------ Figures 2-8
    def fig07_mesh(self) -> tuple[str, int]:
        """(shape, level) of Figure 7's mesh (config fig07.mesh; the cow ignores the level)."""
        shape = self.config["fig07"]["mesh"]
        return shape, 0 if shape in SCAN_FACES else int(self.config["fig07"]["level"])

    def densest(self, fig: str, shape: str, suffix: str) -> str:
        """The experiment file of the densest level of Figure ``fig``'s series."""
        level = max(int(level) for level in self.config[fig]["levels"])
        return self.experiment(fig, f"{shape}_L{level}{suffix}")

    # ------------------------------------------------------------------ design
    def design_level(self, shape: str) -> int:
        """Mesh level of design shape ``shape`` (config design.shapes)."""
        return int(self.design["shapes"][shape]["level"])

    def design_inputs(self, shape: str) -> dict[str, str]:
        """Mesh, design scalar basis (its own N_f) and shared vector basis of a design shape."""
        s = self.design["shapes"][shape]
        level = s["level"]
        return {"mesh": self.mesh(shape, level),
                "scalar": self.scalar_basis(shape, level, s["n_scalar"]),
                "vector": self.vector_basis(shape, level, s["n_fields"])}

    def design_inputs_of(self, wildcards: Any) -> dict[str, str]:
        """Input function (unpack): :meth:`design_inputs` of ``wildcards.shape``."""
        return self.design_inputs(wildcards.shape)

    def design_shape(self, wildcards: Any) -> dict[str, Any]:
        """params: the design config of ``wildcards.shape`` (level, n_fields, n_scalar,
        energy)."""
        return {"energy": "pointwise", **self.design["shapes"][wildcards.shape]}

    def design_sphere_inputs(self, wildcards: Any) -> dict[str, str]:
        """Input function (unpack) of Figure 12 on sphere level ``wildcards.level``: the
        scalar basis of the largest N_f of the sweep, the shared N_D vector basis."""
        d, level = self.design, int(wildcards.level)
        n_scalar = max([d["sphere_n_scalar"], *d["sphere_n_scalar_sweep"]])
        return {"mesh": self.mesh("sphere", level),
                "scalar": self.scalar_basis("sphere", level, n_scalar),
                "vector": self.vector_basis("sphere", level, d["sphere_n_fields"])}

    # ------------------------------------------------------------------ fluids
    def fluid_inputs(self, surface: str) -> dict[str, str]:
        """``{mesh, scalar, vector}`` of a fluid surface (bases of its own N_f)."""
        spec = self.fluids["surfaces"][surface]
        shape, level = self.fluid_mesh(surface)
        return {"mesh": self.mesh(shape, level),
                "scalar": self.scalar_basis(shape, level, spec["n_scalar"]),
                "vector": self.vector_basis(shape, level, spec["vector_basis_size"],
                                            spec["n_scalar"])}

    def periodic_level(self) -> int:
        """Icosphere level of Figure 13's periodic flow."""
        return int(self.fluids["periodic"]["level"])

    def periodic_path(self, what: str) -> str:
        """experiments/fig13/sphere_L{level}_{what} of the configured level."""
        return self.experiment("fig13", f"sphere_L{self.periodic_level()}_{what}")

    def viscosity_path(self, what: str) -> str:
        """experiments/viscosity/sphere_L{level}_{what} (the Figure 13 level)."""
        return self.experiment("viscosity", f"sphere_L{self.periodic_level()}_{what}")

    def viscosity_n_scalar(self) -> int:
        """N_f of the deformation form: between the model's N_f and the saved scalar basis."""
        n = int(self.fluids["viscosity"]["n_scalar"])
        lo, hi = int(self.fluids["periodic"]["n_scalar"]), self.scalar_size(self.periodic_level())
        if not lo <= n <= hi:
            raise ValueError(f"config: fluids.viscosity.n_scalar ({n}) must be between "
                             f"fluids.periodic.n_scalar ({lo}) and the sphere's scalar basis "
                             f"size ({hi}, scalar_basis_size capped by the faces)")
        return n

    def vortex_runs(self, surface: str | None = None) -> list[str]:
        """The vortex runs (on ``surface``; None: all), in :data:`VORTEX_RUNS` order."""
        return [r for r in VORTEX_RUNS
                if surface is None or self.fluids["vortices"][r]["surface"] == surface]

    def vortex_path(self, run: str, what: str) -> str:
        """``experiments/fluids_vortices/{run}_{what}``."""
        return self.experiment("fluids_vortices", f"{run}_{what}")

    def vortex_outputs(self, surface: str) -> dict[str, str]:
        """Outputs of run_fluid_vortices_{surface}: ``{run}_{frames,summary,fields}``."""
        return {f"{r}_{what}": self.vortex_path(r, f"{what}.{ext}")
                for r in self.vortex_runs(surface)
                for what, ext in (("frames", "csv"), ("summary", "csv"), ("fields", "npz"))}

    def vortex_files(self, runs: Iterable[str]) -> dict[str, list[str]]:
        """``{frames, summary, fields}``: each run's files, in the order of ``runs``."""
        runs = list(runs)
        return {"frames": [self.vortex_path(r, "frames.csv") for r in runs],
                "summary": [self.vortex_path(r, "summary.csv") for r in runs],
                "fields": [self.vortex_path(r, "fields.npz") for r in runs]}

    def vortex_title(self, wildcards: Any) -> str:
        """params of animate_fluid_vortices: the run's vortex configuration."""
        return self.fluids["vortices"][wildcards.run]["kind"]

    def vortex_basis(self, wildcards: Any) -> str:
        """input of view_fluid_vortices: the vector basis of the run's surface (its
        saved coefficients are in it)."""
        surface = self.fluids["vortices"][wildcards.run]["surface"]
        return self.fluid_inputs(surface)["vector"]

    def vortex_view_title(self, wildcards: Any) -> str:
        """params of view_fluid_vortices: the run's figure, vortex kind and surface."""
        spec = self.fluids["vortices"][wildcards.run]
        surface = spec["surface"]
        name = self.fluids["surfaces"]["scan"]["name"] if surface == "scan" else surface
        figure = wildcards.run.split("_")[0].replace("fig", "Figure ")
        return f"{figure}: {spec['kind']} on the {name}, velocity |V| and arrows"

    def vortex_up(self, wildcards: Any) -> str:
        """params of view_fluid_vortices: the axis drawn upwards ("y" on the scan, as
        pymeshlab's samples are; "z" on the torus)."""
        return "y" if self.fluids["vortices"][wildcards.run]["surface"] == "scan" else "z"

    def periodic_key(self) -> str:
        """The vorticity array animated for Figure 13: the last integrator's."""
        method = self.fluids["integrators"]["periodic_methods"][-1]
        return f"vorticity_{method}".replace("-", "_")

    # ------------------------------------------------------------------ beyond the paper
    def curvature_rows(self, suffix: str = ".csv") -> list[str]:
        """The shape-operator rows, per shape and level of config curvature.levels."""
        levels = self.config["curvature"]["levels"]
        return [self.experiment("curvature", f"{shape}_L{level}{suffix}")
                for shape in ("sphere", "ellipsoid", "torus") for level in levels.get(shape, [])]

    def fullres_levels(self) -> list[int]:
        """Icosphere levels of the full-resolution study."""
        return [int(level) for level in self.config["fullres"]["levels"]]

    def fullres_methods(self, wildcards: Any) -> list[str]:
        """params: the configured methods that run at ``wildcards.level`` (fullres.max_level
        caps some)."""
        caps = self.config["fullres"]["max_level"]
        return [m for m in self.config["fullres"]["methods"]
                if int(wildcards.level) <= int(caps.get(m, 99))]

    def fullres_time(self) -> float:
        """Flow time of the full-resolution transport: 2π per configured turn."""
        return 2 * math.pi * float(self.config["fullres"]["turns"])
