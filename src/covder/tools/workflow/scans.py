"""Your own scans through the paper's figures (issue 25; workflow/rules/scans.smk,
docs/scans.rst): config ``scans: {name: path}`` (or ``{name: {file: path, repair: true,
...}}``) runs the design experiments of Figures 5, 10 and 11, the transport of Figure 7
and, on a closed mesh, the vortex runs of Figures 15-16 (on an open one the open-surface
panels) on each listed mesh, into ``results/scans/{name}/``.

The functions here are the rules' helpers: the config check that loads every scan before
any job (:func:`check_scans`: a bad path or an unusable mesh stops the workflow with a
one-line message), the per-scan settings (:func:`scan_specs`), the mesh as the rules see
it (:func:`load_scan`), the energy form, the vortex placement, the design experiments of
one scan and the paths of its products.
"""

from __future__ import annotations

import difflib
import functools
import math
import os
from collections.abc import Iterator, Mapping
from typing import Any

import numpy as np
import pandas as pd
from numpy.typing import NDArray

__all__ = ["SAMPLE_PREFIX", "SCAN_RUNS", "ScanPlan", "basis_sizes", "check_scans",
           "flattest_face", "load_scan", "load_scan_bases", "read_scan_mesh",
           "run_vortex_experiments", "scan_design", "scan_energy", "scan_file",
           "scan_is_open", "scan_killing_field", "scan_products", "scan_specs",
           "scan_targets", "scan_vortex_specs"]

#: The vortex runs on a closed scan: Figure 15's counter-rotating pair and Figure 16's
#: colliding pairs and co-rotating triangle -> their vortex configuration.
SCAN_RUNS = {"fig15_pair": "counter-rotating pair",
             "fig16_colliding_pairs": "colliding pairs",
             "fig16_triangle": "triangle"}

#: The keys a scan entry may set besides ``file``: every key of config ``scan_defaults``.
_ENTRY_KEYS = ("file",)


#: A scan file ``pymeshlab:NAME`` is NAME in the sample meshes pymeshlab's wheel ships
#: (``pymeshlab/tests/sample_meshes/``), wherever it is installed.
SAMPLE_PREFIX = "pymeshlab:"


def scan_file(path: str | os.PathLike) -> str:
    """The file a scan entry names: ``path``, or for ``pymeshlab:airplane.obj`` that
    sample mesh of the installed pymeshlab.

    Parameters
    ----------
    path : str or os.PathLike
        A scan entry's ``file``: a path, or ``pymeshlab:NAME`` (:data:`SAMPLE_PREFIX`) for
        NAME of pymeshlab's sample meshes.

    Returns
    -------
    str
        The path of the mesh file.

    Examples
    --------
    >>> import os
    >>> from covder.tools.workflow.scans import scan_file
    >>> scan_file("scans/bunny.ply")
    'scans/bunny.ply'
    >>> path = scan_file("pymeshlab:airplane.obj")
    >>> path.endswith(os.path.join("sample_meshes", "airplane.obj"))
    True
    """
    path = os.fspath(path)
    if not path.startswith(SAMPLE_PREFIX):
        return path
    from covder.core.meshlab import pymeshlab_module

    root = os.path.dirname(pymeshlab_module().__file__)
    return os.path.join(root, "tests", "sample_meshes", path.removeprefix(SAMPLE_PREFIX))


def scan_specs(config: Mapping[str, Any]) -> dict[str, dict[str, Any]]:
    """``{name: settings}`` of config ``scans``: an entry ``name: path`` or ``name: {file:
    path, ...}`` over config ``scan_defaults`` (the entry's keys win); ``file`` resolved
    by :func:`scan_file`.

    Parameters
    ----------
    config : mapping
        The config, with ``scans`` and ``scan_defaults`` (either may be missing or empty).

    Returns
    -------
    dict of str to dict
        Each scan's name -> its settings.

    Examples
    --------
    >>> from covder.tools.workflow.scans import scan_specs
    >>> config = {"scans": {"a": "a.ply", "b": {"file": "b.ply", "repair": True}},
    ...           "scan_defaults": {"repair": False, "n_fields": 100}}
    >>> specs = scan_specs(config)
    >>> specs["a"]
    {'repair': False, 'n_fields': 100, 'file': 'a.ply'}
    >>> specs["b"]["repair"]
    True
    """
    defaults = dict(config.get("scan_defaults") or {})
    out = {}
    for name, entry in (config.get("scans") or {}).items():
        entry = {"file": entry} if isinstance(entry, str) else dict(entry or {})
        spec = {**defaults, **entry}
        if spec.get("file"):
            spec["file"] = scan_file(spec["file"])
        out[str(name)] = spec
    return out


def _read(path: str, repair: bool, components: str):
    """The mesh of a scan file: loaded (open or closed, as it is) and validated."""
    from covder.core.io import load_mesh
    from covder.core.mesh import Mesh

    mesh = load_mesh(path, closed=False, components=components, repair=repair)
    if not mesh.boundary_loops:  # closed: the closed Mesh (the Hodge bases are possible)
        mesh = Mesh(mesh.vertices, mesh.faces, closed=True)
    return mesh


@functools.lru_cache(maxsize=16)
def _read_cached(path: str, mtime: float, repair: bool, components: str):
    return _read(path, repair, components)


def read_scan_mesh(path: str | os.PathLike):
    """A scan's checked mesh file (``scans/{name}/mesh.ply``) as the rules use it:
    closed when it has no boundary, open otherwise.

    Parameters
    ----------
    path : str or os.PathLike
        The checked mesh file.

    Returns
    -------
    Mesh
        The mesh, ``closed=True`` when it has no boundary loop.

    Examples
    --------
    >>> import os, tempfile
    >>> import covder
    >>> tmp = tempfile.TemporaryDirectory()
    >>> path = os.path.join(tmp.name, "mesh.ply")
    >>> covder.save_mesh(covder.shapes.icosphere(2), path)
    >>> from covder.tools.workflow.scans import read_scan_mesh
    >>> mesh = read_scan_mesh(path)
    >>> mesh.n_faces, mesh.boundary_loops
    (320, ())
    >>> tmp.cleanup()
    """
    return _read(os.fspath(path), False, "all")


def load_scan(spec: Mapping[str, Any]):
    """The :class:`~covder.core.mesh.Mesh` of one scan's settings: its ``file`` read by
    :func:`covder.load_mesh` with ``repair`` and ``components``; closed (``Mesh(closed=
    True)``) when it has no boundary, open otherwise.

    Parameters
    ----------
    spec : mapping
        One scan's settings (:func:`scan_specs`): ``file`` and optionally ``repair``
        (default False) and ``components`` (default "all").

    Returns
    -------
    Mesh
        The scan's mesh (read once per file version: cached by path and modification time).

    Raises
    ------
    MeshError
        The file is missing, unreadable or fails validation (the message names it).

    Examples
    --------
    >>> import os, tempfile
    >>> import covder
    >>> tmp = tempfile.TemporaryDirectory()
    >>> path = os.path.join(tmp.name, "mesh.ply")
    >>> covder.save_mesh(covder.shapes.icosphere(2), path)
    >>> from covder.tools.workflow.scans import load_scan
    >>> load_scan({"file": path, "repair": False, "components": "all"}).n_faces
    320
    >>> tmp.cleanup()
    """
    path = os.fspath(spec["file"])
    return _read_cached(path, os.path.getmtime(path) if os.path.exists(path) else 0.0,
                        bool(spec.get("repair", False)), str(spec.get("components", "all")))


def scan_is_open(spec: Mapping[str, Any]) -> bool:
    """Whether the scan's mesh has a boundary (then it gets the open-surface panels
    instead of the vortex runs).

    Parameters
    ----------
    spec : mapping
        One scan's settings (:func:`scan_specs`), read by :func:`load_scan`.

    Returns
    -------
    bool

    Examples
    --------
    >>> import os, tempfile
    >>> import covder
    >>> tmp = tempfile.TemporaryDirectory()
    >>> path = os.path.join(tmp.name, "mesh.ply")
    >>> covder.save_mesh(covder.shapes.icosphere(2), path)
    >>> from covder.tools.workflow.scans import scan_is_open
    >>> scan_is_open({"file": path})
    False
    >>> tmp.cleanup()
    """
    return bool(load_scan(spec).boundary_loops)


def _unknown_keys(name: str, entry: Mapping[str, Any], known: list[str]) -> None:
    for key in entry:
        if key not in known:
            close = difflib.get_close_matches(str(key), known, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            raise ValueError(f"config: unknown key 'scans.{name}.{key}'{hint}; known keys of "
                             f"a scan: {', '.join(known)}")


def _check_types(name: str, entry: Mapping[str, Any], defaults: Mapping[str, Any]) -> None:
    """An entry's value of a scan_defaults key has the default's type (a number for a
    number, a list for a list; the schema checks the defaults themselves)."""
    for key, value in entry.items():
        default = defaults.get(key)
        if default is None or key in ("repair", "components"):
            continue
        if isinstance(default, bool):
            ok = isinstance(value, bool)
        elif isinstance(default, (int, float)):
            ok = isinstance(value, (int, float)) and not isinstance(value, bool) and (
                isinstance(value, int) or not isinstance(default, int))
        else:
            ok = isinstance(value, type(default))
        if not ok:
            raise ValueError(f"config: scans.{name}.{key} must be like scan_defaults.{key} "
                             f"({default!r}); got {value!r}")


def _check_entry(name: str, spec: Mapping[str, Any]) -> None:
    """The checks of one scan that do not need its mesh."""
    if not spec.get("file"):
        raise ValueError(f"config: scans.{name}: no mesh file (write `{name}: path/to/mesh.ply`"
                         f" or `{name}: {{file: path/to/mesh.ply}}`)")
    if not isinstance(spec["repair"], bool):
        raise ValueError(f"config: scans.{name}.repair must be true or false; got "
                         f"{spec['repair']!r}")
    if spec["components"] not in ("all", "largest"):
        raise ValueError(f"config: scans.{name}.components must be 'all' or 'largest'; got "
                         f"{spec['components']!r}")
    path = os.fspath(spec["file"])
    if not os.path.isfile(path):
        raise ValueError(f"config: scans.{name}.file: no such mesh file {path!r} (relative "
                         f"paths are from {os.getcwd()})")


def check_scans(config: Mapping[str, Any]) -> None:
    """Check every scan of config ``scans`` before any job: each entry's keys, its file,
    and that its mesh passes :func:`covder.load_mesh` (``covder check``) with the
    entry's ``repair`` / ``components``, has one connected component and enough faces for
    its bases (more than N_f + 2 and 3 N_D).

    Parameters
    ----------
    config : mapping
        The config, with ``scans`` and ``scan_defaults`` (which must hold ``repair``,
        ``components`` and the basis sizes of :func:`basis_sizes`).

    Raises
    ------
    ValueError
        With a one-line message ``config: scans.NAME: ...``: an unknown key, a value of
        the wrong type, no or a missing file, a mesh that fails validation, more than one
        connected component, or too few faces for the scan's bases.

    Examples
    --------
    >>> import os, tempfile
    >>> import covder
    >>> tmp = tempfile.TemporaryDirectory()
    >>> path = os.path.join(tmp.name, "mesh.ply")
    >>> covder.save_mesh(covder.shapes.icosphere(2), path)
    >>> from covder.tools.workflow.scans import check_scans
    >>> defaults = {"repair": False, "components": "all", "n_fields": 10, "n_scalar": 20,
    ...                       "fluid_n_fields": 12, "fluid_n_scalar": 30}
    >>> check_scans({"scans": {"s": path}, "scan_defaults": defaults})  # passes: no output
    >>> check_scans({"scans": {"s": {"file": path, "n_field": 5}}, "scan_defaults": defaults})
    Traceback (most recent call last):
        ...
    ValueError: config: unknown key 'scans.s.n_field' (did you mean 'n_fields'?); ...
    >>> covder.save_mesh(covder.shapes.icosphere(1), path)  # 80 faces
    >>> check_scans({"scans": {"s": path}, "scan_defaults": defaults})
    Traceback (most recent call last):
        ...
    ValueError: config: scans.s: 80 faces, too few for its bases (N_f 30, N_D 12: ...)
    >>> tmp.cleanup()
    """
    from covder.core.mesh import MeshError

    specs = scan_specs(config)
    known = [*_ENTRY_KEYS, *(config.get("scan_defaults") or {})]
    for name, entry in (config.get("scans") or {}).items():
        if isinstance(entry, Mapping):
            _unknown_keys(name, entry, known)
            _check_types(name, entry, config.get("scan_defaults") or {})
        elif not isinstance(entry, str):
            raise ValueError(f"config: scans.{name}: a mesh path or a mapping with `file:`; "
                             f"got {entry!r}")
    for name, spec in specs.items():
        _check_entry(name, spec)
        try:
            mesh = load_scan(spec)
        except MeshError as exc:
            hint = "" if spec["repair"] else f" (or set scans.{name}.repair: true)"
            raise ValueError(f"config: scans.{name}: {' '.join(str(exc).split())}{hint}"
                             ) from None
        if mesh.n_components > 1:
            raise ValueError(f"config: scans.{name}: {mesh.n_components} connected components"
                             f" ({mesh.components[0].n_faces} faces in the largest); set "
                             f"scans.{name}.components: largest")
        n_fields, n_scalar = basis_sizes(spec)
        need = max(n_scalar + 3, 3 * n_fields, 100)
        if mesh.n_faces < need:
            raise ValueError(f"config: scans.{name}: {mesh.n_faces} faces, too few for its "
                             f"bases (N_f {n_scalar}, N_D {n_fields}: at least {need} faces)")


def basis_sizes(spec: Mapping[str, Any]) -> tuple[int, int]:
    """(N_D, N_f) of a scan's saved bases: the larger of the design / transport sizes
    (``n_fields``, ``n_scalar``) and the fluid's (``fluid_n_fields``,
    ``fluid_n_scalar``); each experiment takes its truncation.

    Parameters
    ----------
    spec : mapping
        One scan's settings (:func:`scan_specs`) with ``n_fields``, ``n_scalar``,
        ``fluid_n_fields`` and ``fluid_n_scalar``.

    Returns
    -------
    tuple of int
        ``(N_D, N_f)``.

    Examples
    --------
    >>> from covder.tools.workflow.scans import basis_sizes
    >>> basis_sizes({"n_fields": 100, "n_scalar": 200, "fluid_n_fields": 300,
    ...              "fluid_n_scalar": 150})
    (300, 200)
    """
    return (max(int(spec["n_fields"]), int(spec["fluid_n_fields"])),
            max(int(spec["n_scalar"]), int(spec["fluid_n_scalar"])))


def load_scan_bases(mesh_path, scalar_path, vector_path, n_fields: int, n_scalar: int):
    """``(mesh, scalar, vector)`` of a scan from its saved files, truncated to
    ``n_fields`` fields and ``n_scalar`` scalar functions (the vector basis's operators
    bound to that scalar basis).

    Parameters
    ----------
    mesh_path : str or os.PathLike
        The checked mesh file (:func:`read_scan_mesh`).
    scalar_path : str or os.PathLike
        The saved :class:`~covder.reduced.basis.ScalarBasis`.
    vector_path : str or os.PathLike
        The saved :class:`~covder.reduced.basis.VectorBasis`.
    n_fields : int
        N_D of the returned vector basis (at most the saved one's).
    n_scalar : int
        N_f of the returned scalar basis (at most the saved one's).

    Returns
    -------
    tuple
        ``(mesh, scalar, vector)``: the :class:`~covder.core.mesh.Mesh`, the truncated
        ScalarBasis and the truncated VectorBasis bound to it.

    Examples
    --------
    >>> import os, tempfile
    >>> import covder
    >>> from covder.tools.workflow.scans import load_scan_bases
    >>> tmp = tempfile.TemporaryDirectory()
    >>> files = [os.path.join(tmp.name, f) for f in ("mesh.ply", "scalar.npz", "vector.npz")]
    >>> mesh = covder.shapes.icosphere(1)
    >>> basis = covder.VectorBasis(mesh, 6, n_scalar=12)
    >>> covder.save_mesh(mesh, files[0])
    >>> basis.scalar.save(files[1])
    >>> basis.save(files[2])
    >>> mesh, scalar, vector = load_scan_bases(*files, n_fields=4, n_scalar=10)
    >>> mesh.n_faces, scalar.size, vector.size, vector.n_scalar
    (80, 10, 4, 10)
    >>> tmp.cleanup()
    """
    from covder.reduced.basis import ScalarBasis, VectorBasis

    mesh = read_scan_mesh(mesh_path)
    scalar = ScalarBasis.load(mesh, scalar_path).truncated(int(n_scalar))
    vector = VectorBasis.load(mesh, vector_path).truncated(int(n_fields)).with_scalar(scalar)
    return mesh, scalar, vector


def scan_energy(basis, energy: str = "auto") -> str:
    """The design energy form of a scan: ``energy`` unless "auto", which is "bochner"
    for P1 bases of a closed genus-0 mesh (there the pointwise minimisers circle thin
    parts, measured on the cow: config design.shapes.cow) and "pointwise" otherwise.

    Parameters
    ----------
    basis : VectorBasis
        The scan's vector basis (its ``construction`` and ``mesh`` are read).
    energy : str, optional
        Config ``scan_defaults.energy``: "auto", "pointwise" or "bochner".

    Returns
    -------
    str
        "pointwise" or "bochner" (or ``energy`` as given when not "auto").

    Examples
    --------
    >>> import covder
    >>> from covder.tools.workflow.scans import scan_energy
    >>> mesh = covder.shapes.icosphere(1)
    >>> scan_energy(covder.VectorBasis(mesh, 4, n_scalar=10, construction="p1"))
    'bochner'
    >>> basis = covder.VectorBasis(mesh, 4, n_scalar=10)  # the Hodge construction
    >>> scan_energy(basis), scan_energy(basis, "bochner")
    ('pointwise', 'bochner')
    """
    if energy != "auto":
        return energy
    mesh = basis.mesh
    closed = not mesh.boundary_loops
    return "bochner" if basis.construction == "p1" and closed and mesh.genus == 0 \
        else "pointwise"


def scan_design(mesh, basis, name: str, spec: Mapping[str, Any]
                ) -> dict[str, tuple[pd.DataFrame, dict[str, NDArray]]]:
    """The design experiments of Figures 5, 11 and 10 on one scan, ``{"fig05": (rows,
    arrays), "fig11": ..., "fig10": ...}``: :func:`~covder.experiments.design.
    killing_experiment`, :func:`~covder.experiments.design.smoothest_experiment` and
    :func:`~covder.experiments.design.symmetry_experiment` with the scan's settings
    (``killing_count``, ``smoothest_count``, ``symmetry_weights``,
    ``symmetry_smoothness``, ``energy``).

    Parameters
    ----------
    mesh : Mesh
        The scan's mesh.
    basis : VectorBasis
        Its vector basis on ``mesh``.
    name : str
        The scan's name (the shape column of the tables).
    spec : mapping
        The scan's settings (:func:`scan_specs`): ``energy`` (:func:`scan_energy`),
        ``killing_count``, ``smoothest_count``, ``symmetry_weights`` and
        ``symmetry_smoothness``.

    Returns
    -------
    dict of str to tuple
        ``"fig05"``, ``"fig11"``, ``"fig10"`` (in that order) -> ``(rows, arrays)``: a
        DataFrame and a dict of arrays, as the experiments return them.

    Examples
    --------
    >>> import covder
    >>> from covder.tools.workflow.scans import scan_design
    >>> mesh = covder.shapes.icosphere(1)
    >>> basis = covder.VectorBasis(mesh, 4, n_scalar=10)
    >>> spec = {"energy": "auto", "killing_count": 1, "smoothest_count": 1,
    ...         "symmetry_weights": [0, 1], "symmetry_smoothness": 0.01}
    >>> out = scan_design(mesh, basis, "sphere", spec)  # doctest: +SKIP
    >>> list(out), len(out["fig05"][0])  # doctest: +SKIP
    (['fig05', 'fig11', 'fig10'], 1)
    """
    from covder.experiments.design import (
        killing_experiment,
        smoothest_experiment,
        symmetry_experiment,
    )

    energy = scan_energy(basis, spec["energy"])
    return {  # the order of the rule's outputs
        "fig05": killing_experiment(mesh, basis, name, count=int(spec["killing_count"]),
                                    energy=energy),
        "fig11": smoothest_experiment(mesh, basis, name, count=int(spec["smoothest_count"]),
                                      energy=energy),
        "fig10": symmetry_experiment(mesh, basis,
                                     weights=tuple(float(w) for w in spec["symmetry_weights"]),
                                     smoothness=float(spec["symmetry_smoothness"]),
                                     energy=energy),
    }


def scan_killing_field(basis, energy: str = "auto") -> NDArray[np.float64]:
    """Figure 7's U on a scan: its most Killing field (energy form :func:`scan_energy`),
    as run_transport_smoothness takes on the cow. (m, 3).

    Parameters
    ----------
    basis : VectorBasis
        The scan's vector basis.
    energy : str, optional
        The energy form, or "auto" (:func:`scan_energy`).

    Returns
    -------
    ndarray of shape (m, 3)
        The field, one vector per face.

    Examples
    --------
    >>> import covder
    >>> from covder.tools.workflow.scans import scan_killing_field
    >>> basis = covder.VectorBasis(covder.shapes.icosphere(1), 4, n_scalar=10)
    >>> scan_killing_field(basis).shape
    (80, 3)
    """
    from covder.apps.design import killing_fields
    from covder.experiments.design import energy_forms

    form = scan_energy(basis, energy)
    return killing_fields(basis, 1, energies=energy_forms(basis, form))[0][0]


def flattest_face(mesh, radius: float, candidates: int = 400) -> int:
    """The face whose neighbourhood (barycenters within ``radius``) is flattest: the
    largest length of its area-weighted mean normal over its area, among ``candidates``
    faces evenly spread over the face indices (ties to the lowest index). Room for a
    vortex configuration of that size.

    Parameters
    ----------
    mesh : Mesh
        The mesh.
    radius : float
        The neighbourhood's radius, in the mesh's length units.
    candidates : int, optional
        How many faces are tried (all when the mesh has fewer).

    Returns
    -------
    int
        The face index.

    Examples
    --------
    On a sphere squashed along z the flattest spots are the poles:

    >>> import covder
    >>> from covder.tools.workflow.scans import flattest_face
    >>> sphere = covder.shapes.icosphere(2)
    >>> mesh = covder.Mesh(sphere.vertices * [1.0, 1.0, 0.3], sphere.faces, closed=True)
    >>> face = flattest_face(mesh, 0.5)
    >>> bool(abs(mesh.face_normals[face, 2]) > 0.95)
    True
    """
    from scipy.spatial import cKDTree

    x = mesh.barycenters
    w = mesh.face_areas[:, None] * mesh.face_normals
    faces = np.unique(np.linspace(0, mesh.n_faces - 1, min(candidates, mesh.n_faces)
                                  ).astype(np.int64))
    near = cKDTree(x).query_ball_point(x[faces], float(radius))
    flat = [np.linalg.norm(w[n].sum(0)) / mesh.face_areas[n].sum() for n in near]
    return int(faces[int(np.argmax(flat))])


def scan_vortex_specs(mesh, spec: Mapping[str, Any]) -> dict[str, dict[str, Any]]:
    """``{run: vortex spec}`` of :data:`SCAN_RUNS` on a closed scan, as config
    ``fluids.vortices`` entries (:func:`covder.fluids.vortex_flow`'s arguments). The
    separation is ``vortex_separation`` × √area (Figure 15's 0.12 on the bunny); the
    time lets the planar pair travel ``vortex_travel`` separations (t = 2π k d² / Γ);
    the smoothing is ``vortex_smoothing`` × d²; the center is ``vortex_center`` or the
    flattest spot over 2 separations (:func:`flattest_face`), e1 ``vortex_direction`` or
    the mesh's long axis; the mean normal over one separation sets the frame.

    Parameters
    ----------
    mesh : Mesh
        The closed scan's mesh.
    spec : mapping
        The scan's settings (:func:`scan_specs`): ``vortex_separation``,
        ``vortex_travel``, ``vortex_smoothing`` and optionally ``vortex_center`` and
        ``vortex_direction`` ([x, y, z] or None).

    Returns
    -------
    dict of str to dict
        Each run of :data:`SCAN_RUNS` -> its vortex spec (surface, kind, center,
        direction, separation, t_end, smoothing, normal_radius, circulation).

    Examples
    --------
    >>> import math
    >>> import covder
    >>> from covder.tools.workflow.scans import scan_vortex_specs
    >>> mesh = covder.shapes.icosphere(2)
    >>> specs = scan_vortex_specs(mesh, {"vortex_separation": 0.2, "vortex_travel": 4.0,
    ...                                  "vortex_smoothing": 0.07,
    ...                                  "vortex_center": [0.0, 0.0, 1.0]})
    >>> list(specs)
    ['fig15_pair', 'fig16_colliding_pairs', 'fig16_triangle']
    >>> pair = specs["fig15_pair"]
    >>> pair["kind"], pair["center"]
    ('counter-rotating pair', [0.0, 0.0, 1.0])
    >>> math.isclose(pair["separation"], 0.2 * math.sqrt(mesh.total_area))
    True
    """
    from covder.experiments.transport import principal_axis

    d = float(spec["vortex_separation"]) * math.sqrt(mesh.total_area)
    center = spec.get("vortex_center")
    if center is None:
        center = mesh.barycenters[flattest_face(mesh, 2 * d)]
    direction = spec.get("vortex_direction")
    if direction is None:
        direction = principal_axis(mesh)[1]
    t_end = float(spec["vortex_travel"]) * 2 * math.pi * d**2
    base = {"center": [float(c) for c in center], "direction": [float(c) for c in direction],
            "separation": d, "t_end": t_end, "smoothing": float(spec["vortex_smoothing"]) * d**2,
            "normal_radius": d, "circulation": 1.0}
    return {run: {"surface": "scan", "kind": kind, **base} for run, kind in SCAN_RUNS.items()}


def scan_products(is_open: bool) -> list[str]:
    """The products of one scan, relative to its folder ``scans/{name}/``: the checked
    mesh and its report, the tables and the figures (Figures 5, 7, 10, 11 and, closed,
    15-16 or, open, the open-surface panels).

    Parameters
    ----------
    is_open : bool
        Whether the scan's mesh has a boundary (:func:`scan_is_open`).

    Returns
    -------
    list of str
        Paths relative to the scan's folder.

    Examples
    --------
    >>> from covder.tools.workflow.scans import scan_products
    >>> scan_products(False)[:2]
    ['mesh.ply', 'check.txt']
    >>> scan_products(True)[-2:]
    ['tables/open_surface.csv', 'figures/open_surface.png']
    """
    out = ["mesh.ply", "check.txt", "tables/fig05_killing.csv", "tables/fig10_symmetry.csv",
           "tables/fig11_smoothest.csv", "tables/fig07_transport.csv",
           "figures/fig05_killing.png", "figures/fig07_transport.png",
           "figures/fig10_symmetry.png", "figures/fig11_smoothest.png"]
    if is_open:
        out += ["tables/open_surface.csv", "figures/open_surface.png"]
    else:
        out += ["tables/fig15_16_vortices.csv", "figures/fig15_pair.png",
                "figures/fig16_vortices.png"]
    return out


def scan_targets(config: Mapping[str, Any]) -> list[str]:
    """Every product of every scan (rule ``scans``), under the results folder.

    Parameters
    ----------
    config : mapping
        The config: ``scans``, ``scan_defaults`` and ``results`` (default "results").

    Returns
    -------
    list of str
        The paths, ``{results}/scans/{name}/...`` for each scan and product.

    Examples
    --------
    >>> import os, tempfile
    >>> import covder
    >>> tmp = tempfile.TemporaryDirectory()
    >>> path = os.path.join(tmp.name, "mesh.ply")
    >>> covder.save_mesh(covder.shapes.icosphere(2), path)
    >>> from covder.tools.workflow.scans import scan_targets
    >>> targets = scan_targets({"scans": {"s": path}, "results": "out"})
    >>> targets[:2]
    ['out/scans/s/mesh.ply', 'out/scans/s/check.txt']
    >>> "out/scans/s/figures/fig15_pair.png" in targets  # closed: the vortex runs
    True
    >>> tmp.cleanup()
    """
    root = str(config.get("results", "results")).rstrip("/")
    return [f"{root}/scans/{name}/{p}" for name, spec in scan_specs(config).items()
            for p in scan_products(scan_is_open(spec))]


def run_vortex_experiments(model, specs: Mapping[str, Mapping[str, Any]],
                           integrators: Mapping[str, Any], frames: int
                           ) -> Iterator[tuple[str, pd.DataFrame, pd.DataFrame, dict]]:
    """``(run, frames, summary, arrays)`` one run at a time (a run's arrays can be
    written before the next starts): :func:`covder.fluids.vortex_flow` of each
    vortex spec (config ``fluids.vortices`` entries: kind, center, direction,
    separation, t_end, and optionally circulation, smoothing, normal_radius, gap,
    frames) on one fluid model, with the integrator settings of config
    ``fluids.integrators``; each summary starts with its ``run``. Shared by the vortex
    runs of Figures 14-16 and of the scans.

    Parameters
    ----------
    model : FluidModel
        The fluid model (:meth:`covder.fluids.FluidModel.build`).
    specs : mapping
        Run name -> its vortex spec (e.g. :func:`scan_vortex_specs`).
    integrators : mapping
        Config ``fluids.integrators``: ``vortex_method``, ``rtol``, ``atol`` and
        ``time_step``.
    frames : int
        The number of frames of a run whose spec sets no ``frames``.

    Yields
    ------
    tuple
        ``(run, frames, summary, arrays)``: the run's name, its frames and one-row
        summary (DataFrames) and its arrays (a dict).

    Examples
    --------
    >>> import covder
    >>> from covder.tools.workflow.scans import run_vortex_experiments, scan_vortex_specs
    >>> mesh = covder.shapes.icosphere(1)
    >>> model = covder.fluids.FluidModel.build(covder.VectorBasis(mesh, 4, n_scalar=10))
    >>> specs = scan_vortex_specs(mesh, {"vortex_separation": 0.2, "vortex_travel": 0.1,
    ...                                  "vortex_smoothing": 0.07})
    >>> integrators = {"vortex_method": "exponential-skew", "rtol": 1e-6, "atol": 1e-9,
    ...                "time_step": 0.1}
    >>> for run, frames, summary, arrays in run_vortex_experiments(
    ...         model, {"fig15_pair": specs["fig15_pair"]}, integrators, frames=3):
    ...     print(run, len(frames), summary["run"].iloc[0])
    fig15_pair 3 fig15_pair
    """
    from covder.experiments.fluids import vortex_flow

    for run, spec in specs.items():
        fr, summary, arrays = vortex_flow(
            model, spec["kind"], spec["center"], spec["direction"], spec["separation"],
            spec["t_end"], circulation=spec.get("circulation", 1.0),
            smoothing=spec.get("smoothing", 0.0), normal_radius=spec.get("normal_radius", 0.0),
            gap=spec.get("gap"), n_frames=spec.get("frames", frames),
            method=integrators["vortex_method"], rtol=integrators["rtol"],
            atol=integrators["atol"], time_step=integrators["time_step"])
        summary.insert(0, "run", run)
        yield run, fr, summary, arrays


def _name(wildcards: Any) -> str:
    return str(wildcards.scan)


class ScanPlan:
    """The rules' functions of workflow/rules/scans.smk for one validated config: paths
    under ``scans/{name}/``, and the input / params functions of a job's ``wildcards``.

    Parameters
    ----------
    config : mapping
        The validated config: ``scans``, ``scan_defaults`` and ``results``.

    Examples
    --------
    >>> from covder.tools.workflow.scans import ScanPlan
    >>> plan = ScanPlan({"scans": {"s": "s.ply"}, "results": "out"})
    >>> plan.names(), plan.path("mesh.ply")
    (['s'], 'out/scans/{scan}/mesh.ply')
    """

    def __init__(self, config: Mapping[str, Any]):
        self.config = config
        self.root = str(config.get("results", "results")).rstrip("/")
        self.specs = scan_specs(config)

    def path(self, what: str) -> str:
        """``scans/{scan}/what`` under the results folder (``{scan}`` left a wildcard).

        Parameters
        ----------
        what : str
            A path relative to a scan's folder.

        Returns
        -------
        str

        Examples
        --------
        >>> from covder.tools.workflow.scans import ScanPlan
        >>> ScanPlan({"scans": {}}).path("tables/fig05_killing.csv")
        'results/scans/{scan}/tables/fig05_killing.csv'
        """
        return f"{self.root}/scans/{{scan}}/{what}"

    def names(self) -> list[str]:
        """The scans' names (config ``scans``).

        Returns
        -------
        list of str

        Examples
        --------
        >>> from covder.tools.workflow.scans import ScanPlan
        >>> ScanPlan({"scans": {"bunny": "bunny.ply", "cow": "cow.obj"}}).names()
        ['bunny', 'cow']
        """
        return list(self.specs)

    def names_pattern(self) -> str:
        """The wildcard constraint of ``{scan}``: one of the names (never matches when
        there are none).

        Returns
        -------
        str
            A regular expression.

        Examples
        --------
        >>> from covder.tools.workflow.scans import ScanPlan
        >>> ScanPlan({"scans": {"bunny": "bunny.ply", "cow": "cow.obj"}}).names_pattern()
        'bunny|cow'
        >>> ScanPlan({"scans": {}}).names_pattern()
        '(?!)'
        """
        import re

        return "|".join(re.escape(n) for n in self.specs) or "(?!)"

    def file(self, wildcards: Any) -> list[str]:
        """Input function: [the scan's file] (editing it reruns the scan).

        Parameters
        ----------
        wildcards : object
            The job's wildcards (its ``scan``).

        Returns
        -------
        list of str

        Examples
        --------
        >>> from types import SimpleNamespace
        >>> from covder.tools.workflow.scans import ScanPlan
        >>> ScanPlan({"scans": {"s": "scans/s.ply"}}).file(SimpleNamespace(scan="s"))
        ['scans/s.ply']
        """
        return [os.fspath(self.specs[_name(wildcards)]["file"])]

    def spec(self, wildcards: Any) -> dict[str, Any]:
        """params: the scan's settings (:func:`scan_specs`).

        Parameters
        ----------
        wildcards : object
            The job's wildcards (its ``scan``).

        Returns
        -------
        dict
            A copy of the scan's settings.

        Examples
        --------
        >>> from types import SimpleNamespace
        >>> from covder.tools.workflow.scans import ScanPlan
        >>> plan = ScanPlan({"scans": {"s": "s.ply"}, "scan_defaults": {"n_fields": 100}})
        >>> plan.spec(SimpleNamespace(scan="s"))
        {'n_fields': 100, 'file': 's.ply'}
        """
        return dict(self.specs[_name(wildcards)])

    def targets(self) -> list[str]:
        """Every product of every scan (:func:`scan_targets`).

        Returns
        -------
        list of str

        Examples
        --------
        >>> import os, tempfile
        >>> import covder
        >>> tmp = tempfile.TemporaryDirectory()
        >>> path = os.path.join(tmp.name, "mesh.ply")
        >>> covder.save_mesh(covder.shapes.icosphere(2), path)
        >>> from covder.tools.workflow.scans import ScanPlan
        >>> ScanPlan({"scans": {"s": path}}).targets()[0]
        'results/scans/s/mesh.ply'
        >>> tmp.cleanup()
        """
        return scan_targets(self.config)

    def open_names(self, is_open: bool) -> list[str]:
        """The names of the open (or closed) scans.

        Parameters
        ----------
        is_open : bool
            True for the scans with a boundary, False for the closed ones.

        Returns
        -------
        list of str

        Examples
        --------
        >>> import os, tempfile
        >>> import covder
        >>> tmp = tempfile.TemporaryDirectory()
        >>> path = os.path.join(tmp.name, "mesh.ply")
        >>> covder.save_mesh(covder.shapes.icosphere(2), path)
        >>> from covder.tools.workflow.scans import ScanPlan
        >>> plan = ScanPlan({"scans": {"s": path}})
        >>> plan.open_names(True), plan.open_names(False)
        ([], ['s'])
        >>> tmp.cleanup()
        """
        return [n for n, s in self.specs.items() if scan_is_open(s) == is_open]

    def _faces(self, wildcards: Any) -> int:
        return int(load_scan(self.specs[_name(wildcards)]).n_faces)

    def mem_mb(self, wildcards: Any) -> int:
        """resources: memory of a scan's basis or experiment job, from its face count
        and basis sizes (about six mesh-sized arrays of N_f + 3 N_D columns).

        Parameters
        ----------
        wildcards : object
            The job's wildcards (its ``scan``).

        Returns
        -------
        int
            Megabytes.

        Examples
        --------
        >>> import os, tempfile
        >>> import covder
        >>> tmp = tempfile.TemporaryDirectory()
        >>> path = os.path.join(tmp.name, "mesh.ply")
        >>> covder.save_mesh(covder.shapes.icosphere(2), path)
        >>> from types import SimpleNamespace
        >>> from covder.tools.workflow.scans import ScanPlan
        >>> plan = ScanPlan({"scans": {"s": path}, "scan_defaults": {"n_fields": 10, "n_scalar": 20,
        ...                       "fluid_n_fields": 12, "fluid_n_scalar": 30}})
        >>> plan.mem_mb(SimpleNamespace(scan="s"))  # 1000 + 6 * 8 * 320 * (30 + 36) / 1e6
        1001
        >>> tmp.cleanup()
        """
        n_fields, n_scalar = basis_sizes(self.specs[_name(wildcards)])
        columns = n_scalar + 3 * n_fields
        return 1000 + int(6 * 8 * self._faces(wildcards) * columns / 1e6)

    def runtime(self, wildcards: Any) -> int:
        """resources: minutes of a scan's basis or experiment job (10 + 1 per 1,000
        faces; measured well under it on the 10,796-face airplane).

        Parameters
        ----------
        wildcards : object
            The job's wildcards (its ``scan``).

        Returns
        -------
        int
            Minutes.

        Examples
        --------
        >>> import os, tempfile
        >>> import covder
        >>> tmp = tempfile.TemporaryDirectory()
        >>> path = os.path.join(tmp.name, "mesh.ply")
        >>> covder.save_mesh(covder.shapes.icosphere(2), path)
        >>> from types import SimpleNamespace
        >>> from covder.tools.workflow.scans import ScanPlan
        >>> ScanPlan({"scans": {"s": path}}).runtime(SimpleNamespace(scan="s"))  # 320 faces
        10
        >>> tmp.cleanup()
        """
        return 10 + self._faces(wildcards) // 1000

    def vortex_files(self) -> dict[str, str]:
        """Outputs of run_scan_vortices: ``{run}_{frames,summary,fields}`` per run of
        :data:`SCAN_RUNS`.

        Returns
        -------
        dict of str to str
            Output name -> path (``{scan}`` left a wildcard).

        Examples
        --------
        >>> from covder.tools.workflow.scans import ScanPlan
        >>> files = ScanPlan({"scans": {}}).vortex_files()
        >>> len(files), files["fig15_pair_fields"]
        (9, 'results/scans/{scan}/experiments/fig15_pair_fields.npz')
        """
        return {f"{r}_{what}": self.path(f"experiments/{r}_{what}.{ext}") for r in SCAN_RUNS
                for what, ext in (("frames", "csv"), ("summary", "csv"), ("fields", "npz"))}

    @staticmethod
    def vortex_panels() -> dict[str, dict[str, str]]:
        """params of plot_scan_vortices: figure -> {run: panel title}.

        Returns
        -------
        dict of str to dict

        Examples
        --------
        >>> from covder.tools.workflow.scans import ScanPlan
        >>> ScanPlan.vortex_panels()["fig15"]
        {'fig15_pair': 'Counter-rotating vortex pair'}
        """
        return {"fig15": {"fig15_pair": "Counter-rotating vortex pair"},
                "fig16": {"fig16_colliding_pairs": "Two colliding counter-rotating pairs",
                          "fig16_triangle": "Three co-rotating vortices"}}
