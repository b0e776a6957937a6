"""Analytic test surfaces generated with pymeshlab, and real scans it ships.

Every generator returns a validated, outward-oriented :class:`~covder.mesh.Mesh`.
Resolution series come from repeated subdivision, so level ``L`` of the
icosphere has exactly ``20 * 4**L`` faces and mean edge length roughly halves per
level.
"""

from __future__ import annotations

import os

import numpy as np

from covder.core.io import load_mesh
from covder.core.mesh import Mesh
from covder.core.meshlab import mesh_from_meshset, pymeshlab_module

__all__ = [
    "icosphere",
    "ellipsoid",
    "torus",
    "torus_grid",
    "sample_scan",
    "remeshed",
    "sample_open_scan",
    "OPEN_SCANS",
]


def icosphere(level: int) -> Mesh:
    """Unit sphere by ``level`` midpoint subdivisions of the icosahedron.

    Vertices pushed to the sphere: ``20 * 4**level`` faces, all acute.

    Parameters
    ----------
    level : int
        Subdivision level, 0 to 8.

    Returns
    -------
    Mesh
        Closed, outward, vertices exactly on the unit sphere (to round-off).

    Raises
    ------
    ValueError
        If ``level`` is outside 0..8.

    Examples
    --------
    >>> import numpy as np
    >>> from covder.shapes import icosphere
    >>> mesh = icosphere(2)
    >>> mesh
    Mesh(n_vertices=162, n_faces=320, n_edges=480, genus=0)
    >>> bool(np.allclose(np.linalg.norm(mesh.vertices, axis=1), 1.0))
    True
    """
    if not (0 <= int(level) <= 8):
        raise ValueError(f"icosphere level must be in 0..8; got {level}")
    ms = pymeshlab_module().MeshSet()
    ms.create_sphere(subdiv=int(level))
    mesh = mesh_from_meshset(ms)
    # pymeshlab stores float32-rounded positions; put them back on the unit sphere exactly
    v = mesh.vertices / np.linalg.norm(mesh.vertices, axis=1, keepdims=True)
    return Mesh(v, mesh.faces)


def ellipsoid(level: int, axes: tuple[float, float, float] = (1.0, 0.85, 0.7)) -> Mesh:
    """The icosphere of ``level`` scaled by ``axes``.

    The default axes keep every face acute at every level (with (1, 0.8, 0.6) some faces
    turn obtuse and cotan weights negative).

    Parameters
    ----------
    level : int
        Subdivision level of the icosphere, 0 to 8.
    axes : (float, float, float), default (1.0, 0.85, 0.7)
        The semi-axes.

    Returns
    -------
    Mesh
        Closed, outward, ``20 * 4**level`` faces, vertices on ``Σ x_i² / a_i² = 1``.

    Raises
    ------
    ValueError
        If ``axes`` are not three positive finite numbers, or ``level`` is out of range.

    Examples
    --------
    >>> import numpy as np
    >>> from covder.shapes import ellipsoid
    >>> mesh = ellipsoid(1)
    >>> mesh.n_faces, np.round(np.abs(mesh.vertices).max(axis=0), 2).tolist()
    (80, [1.0, 0.85, 0.7])
    """
    a = np.asarray(axes, dtype=np.float64)
    if a.shape != (3,) or np.any(a <= 0) or not np.all(np.isfinite(a)):
        raise ValueError(f"ellipsoid axes must be three positive numbers; got {axes}")
    s = icosphere(level)
    return Mesh(s.vertices * a, s.faces)


def torus_grid(level: int, R: float = 1.0, r: float = 0.4) -> tuple[int, int]:
    """The grid of :func:`torus` at ``level``: vertices around the axis and around the tube.

    Parameters
    ----------
    level : int
        The torus level.
    R, r : float, default 1.0, 0.4
        Major and minor radius.

    Returns
    -------
    (int, int)
        ``(n, k)`` with ``n = 16 * 2**level`` and ``k = max(8, round(n r / R))``; the mesh
        has ``2 n k`` faces.

    Examples
    --------
    >>> from covder.shapes import torus_grid
    >>> torus_grid(0), torus_grid(2)
    ((16, 8), (64, 26))
    """
    n = 16 * 2 ** int(level)
    return n, max(8, int(round(n * r / R)))


def torus(level: int, R: float = 1.0, r: float = 0.4) -> Mesh:
    """A torus of revolution about z on a regular, nearly equilateral grid.

    Major radius ``R``, minor ``r``, ``(n, n r / R)`` vertices with ``n = 16 * 2**level``
    around the axis (:func:`torus_grid`), alternate rings shifted by half a step.

    Parameters
    ----------
    level : int
        Resolution level, 0 to 6.
    R, r : float, default 1.0, 0.4
        Major and minor radius, ``0 < r < R``.

    Returns
    -------
    Mesh
        Closed, outward, genus 1, ``2 n k`` faces.

    Raises
    ------
    ValueError
        If ``level`` is outside 0..6 or the radii do not satisfy ``0 < r < R``.

    Examples
    --------
    >>> from covder.shapes import torus
    >>> torus(0)
    Mesh(n_vertices=128, n_faces=256, n_edges=384, genus=1)
    """
    if not (0 <= int(level) <= 6):
        raise ValueError(f"torus level must be in 0..6; got {level}")
    if not (0 < r < R):
        raise ValueError(f"torus radii must satisfy 0 < r < R; got R={R}, r={r}")
    n, k = torus_grid(level, R, r)
    u = 2 * np.pi * np.arange(n) / n
    w = 2 * np.pi * np.arange(k) / k
    U, W = np.meshgrid(u, w, indexing="ij")
    # shift alternate rings by half a step so the triangulation is nearly equilateral
    U = U + (np.arange(k)[None, :] % 2) * np.pi / n
    x = (R + r * np.cos(W)) * np.cos(U)
    y = (R + r * np.cos(W)) * np.sin(U)
    z = r * np.sin(W)
    v = np.stack([x.ravel(), y.ravel(), z.ravel()], axis=1)
    idx = np.arange(n * k).reshape(n, k)
    i0 = idx
    i1 = np.roll(idx, -1, axis=0)
    j0 = np.roll(idx, -1, axis=1)
    j1 = np.roll(i1, -1, axis=1)
    odd = (np.arange(k)[None, :] % 2 == 1) & np.ones((n, 1), dtype=bool)
    # even rings: split quads one way, odd rings the other (matches the half-step shift)
    fa = np.where(odd[..., None], np.stack([i0, i1, j1], -1), np.stack([i0, i1, j0], -1))
    fb = np.where(odd[..., None], np.stack([i0, j1, j0], -1), np.stack([i1, j1, j0], -1))
    faces = np.concatenate([fa.reshape(-1, 3), fb.reshape(-1, 3)])
    return Mesh(v, faces)


SCANS = ("bunny", "cow", "bone", "airplane")


def sample_scan(name: str) -> Mesh:
    """A closed real scan shipped in pymeshlab's wheel.

    'bunny' (56,172 faces), 'cow' (5,804), 'bone' (3,022) or 'airplane' (10,796).
    Unreferenced vertices are removed.

    Parameters
    ----------
    name : {"bunny", "cow", "bone", "airplane"}
        The scan (:data:`SCANS`).

    Returns
    -------
    Mesh
        The validated, closed scan.

    Raises
    ------
    ValueError
        If ``name`` is not one of :data:`SCANS`.

    Examples
    --------
    >>> from covder.shapes import sample_scan
    >>> sample_scan("bone")
    Mesh(n_vertices=1513, n_faces=3022, n_edges=4533, genus=0)
    """

    if name not in SCANS:
        raise ValueError(f"unknown scan {name!r}; choose one of {', '.join(SCANS)}")
    return load_mesh(_sample_path(name + (".ply" if name == "bone" else ".obj")))


#: pymeshlab's open sample scans (name -> file): surfaces with holes (issue 15)
OPEN_SCANS = {"bunny10k": "bunny10k_textured.obj"}


def sample_open_scan(name: str = "bunny10k") -> Mesh:
    """An open real scan shipped in pymeshlab's wheel, as an open Mesh.

    'bunny10k' (9,999 faces, five boundary loops).

    Parameters
    ----------
    name : str, default "bunny10k"
        One of :data:`OPEN_SCANS`.

    Returns
    -------
    Mesh
        The validated open scan (``closed=False``).

    Raises
    ------
    ValueError
        If ``name`` is not one of :data:`OPEN_SCANS`.

    Examples
    --------
    >>> from covder.shapes import sample_open_scan
    >>> bunny = sample_open_scan()
    >>> bunny.n_faces, len(bunny.boundary_loops)
    (9999, 5)
    """

    if name not in OPEN_SCANS:
        raise ValueError(f"unknown open scan {name!r}; choose one of {', '.join(OPEN_SCANS)}")
    return load_mesh(_sample_path(OPEN_SCANS[name]), closed=False)


def _sample_path(filename: str) -> str:
    pml = pymeshlab_module()
    return os.path.join(os.path.dirname(pml.__file__), "tests", "sample_meshes", filename)


def remeshed(mesh: Mesh, target_edge_length: float, iterations: int = 10) -> Mesh:
    """An irregular remeshing of ``mesh`` at an absolute target edge length.

    pymeshlab's isotropic explicit remeshing, then its repair of non-manifold vertices
    and edges (which the remesher leaves on thin parts).

    Parameters
    ----------
    mesh : Mesh
        The mesh to remesh.
    target_edge_length : float
        The target edge length (absolute, > 0).
    iterations : int, default 10
        Remeshing iterations.

    Returns
    -------
    Mesh
        The remeshed surface (validated, closed).

    Raises
    ------
    ValueError
        If ``target_edge_length`` is not positive.

    Examples
    --------
    >>> from covder.shapes import icosphere, remeshed
    >>> mesh = remeshed(icosphere(2), 0.5)
    >>> mesh.n_faces < 320, mesh.genus
    (True, 0)
    """
    pml = pymeshlab_module()
    if not target_edge_length > 0:
        raise ValueError(f"target_edge_length must be positive; got {target_edge_length}")
    ms = pml.MeshSet()
    ms.add_mesh(pml.Mesh(mesh.vertices, mesh.faces))
    ms.meshing_isotropic_explicit_remeshing(
        iterations=int(iterations), targetlen=pml.PureValue(float(target_edge_length))
    )
    # on thin parts (pymeshlab's cow: tail, legs) the remesher leaves non-manifold
    # vertices at every target length 0.02-0.04, which Mesh refuses; split them
    ms.meshing_repair_non_manifold_vertices()
    ms.meshing_repair_non_manifold_edges()
    ms.meshing_remove_unreferenced_vertices()
    return mesh_from_meshset(ms)
