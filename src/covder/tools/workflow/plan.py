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
           "FLUID_CHAIN_PRIORITY", "OLOID_CHAIN_PRIORITY", "mesh_shapes", "n_faces"]

#: Face counts of the scans the workflow uses (they ignore the level); ``scan`` is an
#: upper bound for the fluid scan (the raw bunny has 56,172 faces; a remesh fewer).
SCAN_FACES = {"cow": 5804, "scan": 60_000}

#: The vortex experiments' surfaces (config ``fluids.surfaces``): the torus, the scan and
#: the unit sphere (a control with room for what the scan is too small for).
FLUID_SURFACES = ("torus", "scan", "sphere")

#: The vortex runs of Figures 14-16, their meshes and bases are the longest chain of
#: make paper (about 3 of its minutes on two cores); they start first.
FLUID_CHAIN_PRIORITY = 10

#: Figure 9's Oloid run is the longest job after them (about 30 s): its mesh, bases and
#: run start as soon as they can (b753334's configuration: it started at 265 s of 324,
#: ready since about 110 s, and the build's end waited for it).
OLOID_CHAIN_PRIORITY = 5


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
    >>> plan = Plan(yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader))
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
        """``path`` under the results folder.

        Parameters
        ----------
        path : str
            A path relative to the results folder.

        Returns
        -------
        str

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> plan = Plan(yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader))
        >>> plan.res("tables/x.csv")
        'results/tables/x.csv'
        """
        return f"{self.root}/{path}"

    def scalar_size(self, level: int | str, shape: str | None = None) -> int:
        """N_f of the shared scalar basis of a mesh: scalar_basis_size, capped at faces - 2.

        Parameters
        ----------
        level : int or str
            The mesh level.
        shape : str, optional
            The shape (scans and the torus have their own face counts).

        Returns
        -------
        int

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> plan = Plan(yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader))
        >>> plan.scalar_size(0, "sphere")  # the icosahedron's 20 faces
        18
        """
        return min(self.config["scalar_basis_size"], n_faces(level, shape) - 2)

    def mesh(self, shape: str, level: int | str) -> str:
        """``meshes/{shape}_L{level}.ply`` under the results folder.

        Parameters
        ----------
        shape : str
            A mesh shape (:func:`mesh_shapes`).
        level : int or str
            The mesh level.

        Returns
        -------
        str

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> plan = Plan(yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader))
        >>> plan.mesh("sphere", 3)
        'results/meshes/sphere_L3.ply'
        """
        return self.res(f"meshes/{shape}_L{level}.ply")

    def scalar_basis(self, shape: str, level: int | str, size: int | None = None) -> str:
        """The scalar basis file of ``size`` functions (None: the shared one) of a mesh.

        Parameters
        ----------
        shape : str
            A mesh shape (:func:`mesh_shapes`).
        level : int or str
            The mesh level.
        size : int, optional
            N_f (default :meth:`scalar_size`).

        Returns
        -------
        str

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> plan = Plan(yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader))
        >>> plan.scalar_basis("sphere", 3, 100)
        'results/bases/sphere_L3/scalar_100.npz'
        """
        size = self.scalar_size(level, shape) if size is None else int(size)
        return self.res(f"bases/{shape}_L{level}/scalar_{size}.npz")

    def vector_basis(self, shape: str, level: int | str, size: int,
                     n_scalar: int | None = None) -> str:
        """The vector basis file of N_D = ``size`` eigen 1-forms with ``n_scalar`` scalar functions.

        Parameters
        ----------
        shape : str
            A mesh shape (:func:`mesh_shapes`).
        level : int or str
            The mesh level.
        size : int
            N_D.
        n_scalar : int, optional
            N_f of its operator matrices (default: the shared basis's; saved in the basis, so it
            is in the name).

        Returns
        -------
        str

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> plan = Plan(yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader))
        >>> plan.vector_basis("sphere", 3, 60, 40)
        'results/bases/sphere_L3/vector_60_nf40.npz'
        """
        n_scalar = self.scalar_size(level, shape) if n_scalar is None else int(n_scalar)
        return self.res(f"bases/{shape}_L{level}/vector_{int(size)}_nf{n_scalar}.npz")

    def experiment(self, fig: str, name: str) -> str:
        """``experiments/{fig}/{name}`` under the results folder.

        Parameters
        ----------
        fig : str
            The experiment's folder.
        name : str
            The file's name.

        Returns
        -------
        str

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> plan = Plan(yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader))
        >>> plan.experiment("fig06", "sphere_L3.npz")
        'results/experiments/fig06/sphere_L3.npz'
        """
        return self.res(f"experiments/{fig}/{name}")

    def experiment_paths(self, fig: str, shape: str, levels: Iterable[int | str],
                         suffix: str) -> list[str]:
        """``experiments/{fig}/{shape}_L{level}{suffix}`` for each level.

        Parameters
        ----------
        fig : str
            The experiment's folder.
        shape : str
            A mesh shape (:func:`mesh_shapes`).
        levels : iterable of int or str
        suffix : str
            The files' suffix (``".csv"``).

        Returns
        -------
        list of str

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> plan = Plan(yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader))
        >>> plan.experiment_paths("fig03", "sphere", [1, 2], ".csv")
        ['results/experiments/fig03/sphere_L1.csv', 'results/experiments/fig03/sphere_L2.csv']
        """
        return [self.experiment(fig, f"{shape}_L{level}{suffix}") for level in levels]

    def targets(self) -> list[str]:
        """Every target of rule all (:func:`~covder.tools.workflow.targets.all_targets`).

        Returns
        -------
        list of str

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> plan = Plan(yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader))
        >>> plan.targets()[0]
        'results/figures/fig02_geodesic_parallels.png'
        """
        return all_targets(self.root)

    def paper_table_inputs(self) -> list[str]:
        """The tables the paper-vs-ours table reads, under the results folder.

        Returns
        -------
        list of str

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> plan = Plan(yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader))
        >>> plan.paper_table_inputs()[0]
        'results/tables/fig02_geodesic_parallels.csv'
        """
        return paper_table_inputs(self.root)

    # ------------------------------------------------------------------ meshes
    def fluid_mesh(self, surface: str) -> tuple[str, int]:
        """(shape, level) of a fluid surface: the torus, the sphere or the scan (level 0).

        Parameters
        ----------
        surface : str
            One of :data:`FLUID_SURFACES`.

        Returns
        -------
        (str, int)

        Raises
        ------
        ValueError
            If ``surface`` is not a fluid surface.

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> plan = Plan(yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader))
        >>> plan.fluid_mesh("scan")
        ('scan', 0)
        """
        if surface in ("torus", "sphere"):
            return surface, int(self.fluids["surfaces"][surface]["level"])
        if surface == "scan":
            return "scan", 0
        raise ValueError(f"unknown fluid surface {surface!r}; one of {FLUID_SURFACES}")

    def is_fluid_mesh(self, shape: str, level: int | str) -> bool:
        """Whether (shape, level) is the mesh of the torus or the scan.

        Their bases have N_f of their own and are the longest chain (the sphere's are the
        shared ones of Figures 3 and 6).

        Parameters
        ----------
        shape : str
            A mesh shape (:func:`mesh_shapes`).
        level : int or str
            The mesh level.

        Returns
        -------
        bool

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> plan = Plan(yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader))
        >>> plan.is_fluid_mesh("scan", 0), plan.is_fluid_mesh("sphere", 3)
        (True, False)
        """
        return any(self.fluid_mesh(s) == (shape, int(level)) for s in ("torus", "scan"))

    def mesh_spec(self, wildcards: Any) -> dict[str, Any]:
        """params of make_mesh: the keyword arguments of covder.shapes.make, or the scan's config.

        The configured axes of the ellipsoid; nothing for the other shapes.

        Parameters
        ----------
        wildcards : object
            The job's wildcards (``shape``).

        Returns
        -------
        dict

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> plan = Plan(yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader))
        >>> sorted(plan.mesh_spec(SimpleNamespace(shape="ellipsoid")))
        ['axes']
        >>> plan.mesh_spec(SimpleNamespace(shape="sphere"))
        {}
        """
        shape = _get(wildcards, "shape")
        if shape == "ellipsoid":
            return {"axes": list(self.config["ellipsoid_axes"])}
        if shape == "scan":
            return dict(self.fluids["surfaces"]["scan"])
        return {}

    def user_mesh_file(self, wildcards: Any) -> list[str]:
        """[the user's mesh file] of the scan when it names one (editing it rebuilds).

        Parameters
        ----------
        wildcards : object
            The job's wildcards (``shape``).

        Returns
        -------
        list of str

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> plan = Plan(yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader))
        >>> plan.user_mesh_file(SimpleNamespace(shape="sphere"))
        []
        """
        if _get(wildcards, "shape") != "scan":
            return []
        path = self.fluids["surfaces"]["scan"].get("file")
        return [path] if path else []

    def chain_priority(self, wildcards: Any) -> int:
        """priority of the meshes and bases of the fluid surfaces (the longest chain), then
        of Figure 9's Oloid.

        Parameters
        ----------
        wildcards : object
            The job's wildcards (``shape``, ``level``).

        Returns
        -------
        int

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> plan = Plan(yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader))
        >>> plan.chain_priority(SimpleNamespace(shape="scan", level="0"))
        10
        >>> plan.chain_priority(SimpleNamespace(shape="oloid", level="4"))
        5
        >>> plan.chain_priority(SimpleNamespace(shape="sphere", level="3"))
        0
        """
        shape, level = _get(wildcards, "shape"), _get(wildcards, "level")
        if self.is_fluid_mesh(shape, level):
            return FLUID_CHAIN_PRIORITY
        if shape == "oloid" and "oloid" in self.design["shapes"] \
                and int(level) == self.design_level("oloid"):
            return OLOID_CHAIN_PRIORITY
        return 0

    # ------------------------------------------------------------------ bases
    def vector_scalar_size(self, shape: str, level: int | str, n_scalar: int | str) -> int:
        """N_f of the scalar basis a vector basis with ``n_scalar`` is computed from.

        The fluid surface's own N_f for its vector basis, else the shared basis's.

        Parameters
        ----------
        shape : str
            A mesh shape (:func:`mesh_shapes`).
        level : int or str
            The mesh level.
        n_scalar : int or str
            The vector basis's N_f.

        Returns
        -------
        int

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> plan = Plan(yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader))
        >>> plan.vector_scalar_size("sphere", 1, 40) == plan.scalar_size(1, "sphere")
        True
        """
        for surface in FLUID_SURFACES:
            spec = self.fluids["surfaces"][surface]
            if (self.fluid_mesh(surface) == (shape, int(level))
                    and int(spec["n_scalar"]) == int(n_scalar)):
                return int(n_scalar)
        return self.scalar_size(level, shape)

    def vector_basis_scalar(self, wildcards: Any) -> str:
        """Input function: the scalar basis compute_vector_basis starts from.

        Parameters
        ----------
        wildcards : object
            The job's wildcards (``shape``, ``level``, ``n_scalar``).

        Returns
        -------
        str

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> plan = Plan(yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader))
        >>> plan.vector_basis_scalar(SimpleNamespace(shape="sphere", level="0", n_scalar="10"))
        'results/bases/sphere_L0/scalar_18.npz'
        """
        shape, level = wildcards.shape, wildcards.level
        return self.scalar_basis(shape, level,
                                 self.vector_scalar_size(shape, level, wildcards.n_scalar))

    def scalar_basis_of(self, wildcards: Any) -> str:
        """Input function: the shared scalar basis of the wildcards' mesh.

        Parameters
        ----------
        wildcards : object
            The job's wildcards (``shape``, ``level``).

        Returns
        -------
        str

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> plan = Plan(yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader))
        >>> plan.scalar_basis_of(SimpleNamespace(shape="sphere", level="0"))
        'results/bases/sphere_L0/scalar_18.npz'
        """
        return self.scalar_basis(wildcards.shape, wildcards.level)

    def shared_scalar(self, shape: str):
        """Input function of rules with a ``{level}`` wildcard: the shape's shared scalar basis.

        Parameters
        ----------
        shape : str
            A mesh shape (:func:`mesh_shapes`).

        Returns
        -------
        callable
            ``wildcards -> path``.

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> plan = Plan(yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader))
        >>> plan.shared_scalar("sphere")(SimpleNamespace(level="0"))
        'results/bases/sphere_L0/scalar_18.npz'
        """
        def scalar_basis(wildcards: Any) -> str:
            """The path for one job."""
            return self.scalar_basis(shape, wildcards.level)
        return scalar_basis

    def shared_vector(self, shape: str, size: int, n_scalar: int | None = None):
        """Input function of rules with a ``{level}`` wildcard on one shape: its vector basis.

        Parameters
        ----------
        shape : str
            A mesh shape (:func:`mesh_shapes`).
        size : int
            N_D.
        n_scalar : int, optional
            N_f (None: the shared basis's).

        Returns
        -------
        callable
            ``wildcards -> path``.

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> plan = Plan(yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader))
        >>> plan.shared_vector("sphere", 60, 10)(SimpleNamespace(level="0"))
        'results/bases/sphere_L0/vector_60_nf10.npz'
        """
        def vector_basis(wildcards: Any) -> str:
            """The path for one job."""
            return self.vector_basis(shape, wildcards.level, size, n_scalar)
        return vector_basis

    def basis_inputs(self, shape: str, level: int | str, size: int,
                     n_scalar: int | None = None) -> dict[str, str]:
        """``{mesh, scalar, vector}`` of a one-mesh experiment (shared scalar basis).

        Parameters
        ----------
        shape : str
            A mesh shape (:func:`mesh_shapes`).
        level : int or str
            The mesh level.
        size : int
            N_D.
        n_scalar : int, optional
            N_f of the vector basis.

        Returns
        -------
        dict of str to str

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> plan = Plan(yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader))
        >>> plan.basis_inputs("sphere", 0, 8)["vector"]
        'results/bases/sphere_L0/vector_8_nf18.npz'
        """
        return {"mesh": self.mesh(shape, level), "scalar": self.scalar_basis(shape, level),
                "vector": self.vector_basis(shape, level, size, n_scalar)}

    # ------------------------------------------------------------------ Figures 2-8
    def fig07_mesh(self) -> tuple[str, int]:
        """(shape, level) of Figure 7's mesh (config fig07.mesh; the cow ignores the level).

        Returns
        -------
        (str, int)

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> plan = Plan(yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader))
        >>> shape, level = plan.fig07_mesh()
        >>> isinstance(shape, str), isinstance(level, int)
        (True, True)
        """
        shape = self.config["fig07"]["mesh"]
        return shape, 0 if shape in SCAN_FACES else int(self.config["fig07"]["level"])

    def densest(self, fig: str, shape: str, suffix: str) -> str:
        """The experiment file of the densest level of Figure ``fig``'s series.

        Parameters
        ----------
        fig : str
            A config block with ``levels`` (``"fig03"``).
        shape : str
            A mesh shape (:func:`mesh_shapes`).
        suffix : str

        Returns
        -------
        str

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> plan = Plan(yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader))
        >>> plan.densest("fig03", "sphere", ".npz")
        'results/experiments/fig03/sphere_L....npz'
        """
        level = max(int(level) for level in self.config[fig]["levels"])
        return self.experiment(fig, f"{shape}_L{level}{suffix}")

    # ------------------------------------------------------------------ design
    def design_level(self, shape: str) -> int:
        """Mesh level of design shape ``shape`` (config design.shapes).

        Parameters
        ----------
        shape : str
            A key of config design.shapes.

        Returns
        -------
        int

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> plan = Plan(yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader))
        >>> shape = next(iter(plan.design["shapes"]))
        >>> plan.design_level(shape) == int(plan.design["shapes"][shape]["level"])
        True
        """
        return int(self.design["shapes"][shape]["level"])

    def design_inputs(self, shape: str) -> dict[str, str]:
        """Mesh, design scalar basis (its own N_f) and shared vector basis of a design shape.

        Parameters
        ----------
        shape : str
            A key of config design.shapes.

        Returns
        -------
        dict of str to str

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> plan = Plan(yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader))
        >>> sorted(plan.design_inputs(next(iter(plan.design["shapes"]))))
        ['mesh', 'scalar', 'vector']
        """
        s = self.design["shapes"][shape]
        level = s["level"]
        return {"mesh": self.mesh(shape, level),
                "scalar": self.scalar_basis(shape, level, s["n_scalar"]),
                "vector": self.vector_basis(shape, level, s["n_fields"])}

    def design_inputs_of(self, wildcards: Any) -> dict[str, str]:
        """Input function (unpack): :meth:`design_inputs` of ``wildcards.shape``.

        Parameters
        ----------
        wildcards : object
            The job's wildcards (``shape``).

        Returns
        -------
        dict of str to str

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> plan = Plan(yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader))
        >>> shape = next(iter(plan.design["shapes"]))
        >>> plan.design_inputs_of(SimpleNamespace(shape=shape)) == plan.design_inputs(shape)
        True
        """
        return self.design_inputs(wildcards.shape)

    def design_shape(self, wildcards: Any) -> dict[str, Any]:
        """params: the design config of ``wildcards.shape`` (level, n_fields, n_scalar, energy).

        Parameters
        ----------
        wildcards : object
            The job's wildcards (``shape``).

        Returns
        -------
        dict

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> plan = Plan(yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader))
        >>> shape = next(iter(plan.design["shapes"]))
        >>> params = plan.design_shape(SimpleNamespace(shape=shape))
        >>> {"level", "n_fields", "n_scalar", "energy"} <= set(params)
        True
        """
        return {"energy": "pointwise", **self.design["shapes"][wildcards.shape]}

    def design_sphere_inputs(self, wildcards: Any) -> dict[str, str]:
        """Input function (unpack) of Figure 12 on sphere level ``wildcards.level``.

        The scalar basis of the largest N_f of the sweep, the shared N_D vector basis.

        Parameters
        ----------
        wildcards : object
            The job's wildcards (``level``).

        Returns
        -------
        dict of str to str

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> plan = Plan(yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader))
        >>> plan.design_sphere_inputs(SimpleNamespace(level="3"))["mesh"]
        'results/meshes/sphere_L3.ply'
        """
        d, level = self.design, int(wildcards.level)
        n_scalar = max([d["sphere_n_scalar"], *d["sphere_n_scalar_sweep"]])
        return {"mesh": self.mesh("sphere", level),
                "scalar": self.scalar_basis("sphere", level, n_scalar),
                "vector": self.vector_basis("sphere", level, d["sphere_n_fields"])}

    # ------------------------------------------------------------------ fluids
    def fluid_inputs(self, surface: str) -> dict[str, str]:
        """``{mesh, scalar, vector}`` of a fluid surface (bases of its own N_f).

        Parameters
        ----------
        surface : str
            One of :data:`FLUID_SURFACES`.

        Returns
        -------
        dict of str to str

        Raises
        ------
        ValueError
            If ``surface`` is not a fluid surface.

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> plan = Plan(yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader))
        >>> plan.fluid_inputs("scan")["mesh"]
        'results/meshes/scan_L0.ply'
        """
        spec = self.fluids["surfaces"][surface]
        shape, level = self.fluid_mesh(surface)
        return {"mesh": self.mesh(shape, level),
                "scalar": self.scalar_basis(shape, level, spec["n_scalar"]),
                "vector": self.vector_basis(shape, level, spec["vector_basis_size"],
                                            spec["n_scalar"])}

    def periodic_level(self) -> int:
        """Icosphere level of Figure 13's periodic flow.

        Returns
        -------
        int

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> plan = Plan(yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader))
        >>> plan.periodic_level() == int(plan.fluids["periodic"]["level"])
        True
        """
        return int(self.fluids["periodic"]["level"])

    def periodic_path(self, what: str) -> str:
        """``experiments/fig13/sphere_L{level}_{what}`` of the configured level.

        Parameters
        ----------
        what : str
            The file's tail.

        Returns
        -------
        str

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> plan = Plan(yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader))
        >>> plan.periodic_path("frames.csv")
        'results/experiments/fig13/sphere_L..._frames.csv'
        """
        return self.experiment("fig13", f"sphere_L{self.periodic_level()}_{what}")

    def viscosity_path(self, what: str) -> str:
        """``experiments/viscosity/sphere_L{level}_{what}`` (the Figure 13 level).

        Parameters
        ----------
        what : str
            The file's tail.

        Returns
        -------
        str

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> plan = Plan(yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader))
        >>> plan.viscosity_path("rates.csv")
        'results/experiments/viscosity/sphere_L..._rates.csv'
        """
        return self.experiment("viscosity", f"sphere_L{self.periodic_level()}_{what}")

    def viscosity_n_scalar(self) -> int:
        """N_f of the deformation form: between the model's N_f and the saved scalar basis.

        Returns
        -------
        int

        Raises
        ------
        ValueError
            If config fluids.viscosity.n_scalar is outside that range.

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> plan = Plan(yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader))
        >>> plan.viscosity_n_scalar() >= int(plan.fluids["periodic"]["n_scalar"])
        True
        """
        n = int(self.fluids["viscosity"]["n_scalar"])
        lo, hi = int(self.fluids["periodic"]["n_scalar"]), self.scalar_size(self.periodic_level())
        if not lo <= n <= hi:
            raise ValueError(f"config: fluids.viscosity.n_scalar ({n}) must be between "
                             f"fluids.periodic.n_scalar ({lo}) and the sphere's scalar basis "
                             f"size ({hi}, scalar_basis_size capped by the faces)")
        return n

    def vortex_runs(self, surface: str | None = None) -> list[str]:
        """The vortex runs (on ``surface``; None: all), in :data:`VORTEX_RUNS` order.

        Parameters
        ----------
        surface : str, optional
            One of :data:`FLUID_SURFACES`.

        Returns
        -------
        list of str

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> plan = Plan(yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader))
        >>> from covder.tools.workflow import VORTEX_RUNS
        >>> plan.vortex_runs() == list(VORTEX_RUNS)
        True
        """
        return [r for r in VORTEX_RUNS
                if surface is None or self.fluids["vortices"][r]["surface"] == surface]

    def vortex_path(self, run: str, what: str) -> str:
        """``experiments/fluids_vortices/{run}_{what}``.

        Parameters
        ----------
        run : str
            A vortex run.
        what : str
            The file's tail.

        Returns
        -------
        str

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> plan = Plan(yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader))
        >>> plan.vortex_path("fig14_pair", "frames.csv")
        'results/experiments/fluids_vortices/fig14_pair_frames.csv'
        """
        return self.experiment("fluids_vortices", f"{run}_{what}")

    def vortex_outputs(self, surface: str) -> dict[str, str]:
        """Outputs of run_fluid_vortices_{surface}: ``{run}_{frames,summary,fields}``.

        Parameters
        ----------
        surface : str
            One of :data:`FLUID_SURFACES`.

        Returns
        -------
        dict of str to str

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> plan = Plan(yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader))
        >>> outputs = plan.vortex_outputs("torus")
        >>> len(outputs) == 3 * len(plan.vortex_runs("torus"))
        True
        """
        return {f"{r}_{what}": self.vortex_path(r, f"{what}.{ext}")
                for r in self.vortex_runs(surface)
                for what, ext in (("frames", "csv"), ("summary", "csv"), ("fields", "npz"))}

    def vortex_files(self, runs: Iterable[str]) -> dict[str, list[str]]:
        """``{frames, summary, fields}``: each run's files, in the order of ``runs``.

        Parameters
        ----------
        runs : iterable of str

        Returns
        -------
        dict of str to list of str

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> plan = Plan(yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader))
        >>> plan.vortex_files(["fig14_pair"])["fields"]
        ['results/experiments/fluids_vortices/fig14_pair_fields.npz']
        """
        runs = list(runs)
        return {"frames": [self.vortex_path(r, "frames.csv") for r in runs],
                "summary": [self.vortex_path(r, "summary.csv") for r in runs],
                "fields": [self.vortex_path(r, "fields.npz") for r in runs]}

    def vortex_title(self, wildcards: Any) -> str:
        """params of animate_fluid_vortices: the run's vortex configuration.

        Parameters
        ----------
        wildcards : object
            The job's wildcards (``run``).

        Returns
        -------
        str

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> plan = Plan(yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader))
        >>> from covder.experiments.fluids import VORTEX_KINDS
        >>> plan.vortex_title(SimpleNamespace(run=plan.vortex_runs()[0])) in VORTEX_KINDS
        True
        """
        return self.fluids["vortices"][wildcards.run]["kind"]

    def vortex_basis(self, wildcards: Any) -> str:
        """input of view_fluid_vortices: the vector basis of the run's surface.

        Its saved coefficients are in it.

        Parameters
        ----------
        wildcards : object
            The job's wildcards (``run``).

        Returns
        -------
        str

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> plan = Plan(yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader))
        >>> plan.vortex_basis(SimpleNamespace(run=plan.vortex_runs()[0]))
        'results/bases/..._L.../vector_..._nf....npz'
        """
        surface = self.fluids["vortices"][wildcards.run]["surface"]
        return self.fluid_inputs(surface)["vector"]

    def vortex_view_title(self, wildcards: Any) -> str:
        """params of view_fluid_vortices: the run's figure, vortex kind and surface.

        Parameters
        ----------
        wildcards : object
            The job's wildcards (``run``).

        Returns
        -------
        str

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> plan = Plan(yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader))
        >>> plan.vortex_view_title(SimpleNamespace(run=plan.vortex_runs()[0]))
        'Figure ...: ... on the ..., velocity |V| and arrows'
        """
        spec = self.fluids["vortices"][wildcards.run]
        surface = spec["surface"]
        name = self.fluids["surfaces"]["scan"]["name"] if surface == "scan" else surface
        figure = wildcards.run.split("_")[0].replace("fig", "Figure ")
        return f"{figure}: {spec['kind']} on the {name}, velocity |V| and arrows"

    def vortex_up(self, wildcards: Any) -> str:
        """params of view_fluid_vortices: the axis drawn upwards.

        Parameters
        ----------
        wildcards : object
            The job's wildcards (``run``).

        Returns
        -------
        str
            "y" on the scan (as pymeshlab's samples are), "z" on the torus.

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> plan = Plan(yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader))
        >>> plan.vortex_up(SimpleNamespace(run=plan.vortex_runs()[0])) in ("y", "z")
        True
        """
        return "y" if self.fluids["vortices"][wildcards.run]["surface"] == "scan" else "z"

    def periodic_key(self) -> str:
        """The vorticity array animated for Figure 13: the last integrator's.

        Returns
        -------
        str

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> plan = Plan(yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader))
        >>> plan.periodic_key().startswith("vorticity_")
        True
        """
        method = self.fluids["integrators"]["periodic_methods"][-1]
        return f"vorticity_{method}".replace("-", "_")

    # ------------------------------------------------------------------ beyond the paper
    def curvature_rows(self, suffix: str = ".csv") -> list[str]:
        """The shape-operator rows, per shape and level of config curvature.levels.

        Parameters
        ----------
        suffix : str, optional

        Returns
        -------
        list of str

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> plan = Plan(yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader))
        >>> plan.curvature_rows()[0]
        'results/experiments/curvature/sphere_L....csv'
        """
        levels = self.config["curvature"]["levels"]
        return [self.experiment("curvature", f"{shape}_L{level}{suffix}")
                for shape in ("sphere", "ellipsoid", "torus") for level in levels.get(shape, [])]

    def fullres_levels(self) -> list[int]:
        """Icosphere levels of the full-resolution study.

        Returns
        -------
        list of int

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> plan = Plan(yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader))
        >>> all(isinstance(level, int) for level in plan.fullres_levels())
        True
        """
        return [int(level) for level in self.config["fullres"]["levels"]]

    def fullres_methods(self, wildcards: Any) -> list[str]:
        """params: the configured methods that run at ``wildcards.level``.

        fullres.max_level caps some.

        Parameters
        ----------
        wildcards : object
            The job's wildcards (``level``).

        Returns
        -------
        list of str

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> plan = Plan(yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader))
        >>> from covder.experiments.fullres import METHODS
        >>> set(plan.fullres_methods(SimpleNamespace(level="1"))) <= set(METHODS)
        True
        """
        caps = self.config["fullres"]["max_level"]
        return [m for m in self.config["fullres"]["methods"]
                if int(wildcards.level) <= int(caps.get(m, 99))]

    def fullres_time(self) -> float:
        """Flow time of the full-resolution transport: 2π per configured turn.

        Returns
        -------
        float

        Examples
        --------
        >>> from pathlib import Path
        >>> from types import SimpleNamespace
        >>> import yaml
        >>> import covder
        >>> from covder.tools.workflow import Plan
        >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
        >>> plan = Plan(yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader))
        >>> import math
        >>> math.isclose(plan.fullres_time(), 2 * math.pi * plan.config["fullres"]["turns"])
        True
        """
        return 2 * math.pi * float(self.config["fullres"]["turns"])
