"""Analytic test surfaces generated with pymeshlab, and real scans it ships.

Every generator returns a validated, outward-oriented :class:`~covder.mesh.Mesh`.
Resolution series come from repeated subdivision, so level ``L`` of the
icosphere has exactly ``20 * 4**L`` faces and mean edge length roughly halves per
level.
"""

from __future__ import annotations

import importlib.util
import os

import numpy as np

from .mesh import Mesh, MeshError

__all__ = [
    "icosphere",
    "ellipsoid",
    "torus",
    "sample_scan",
    "remeshed",
    "wavy_vase",
    "make",
    "SHAPES",
]


def _pymeshlab():
    # lagrange and pymeshlab ship conflicting TBB builds: lagrange must be imported first.
    if importlib.util.find_spec("lagrange") is not None:
        import lagrange  # noqa: F401
    import pymeshlab

    return pymeshlab


def _from_meshset(ms) -> Mesh:
    m = ms.current_mesh()
    return Mesh(np.asarray(m.vertex_matrix(), dtype=np.float64),
                np.asarray(m.face_matrix(), dtype=np.int64))


def icosphere(level: int) -> Mesh:
    """Unit sphere by ``level`` midpoint subdivisions of the icosahedron, vertices
    pushed to the sphere: ``20 * 4**level`` faces, all acute."""
    if not (0 <= int(level) <= 8):
        raise ValueError(f"icosphere level must be in 0..8; got {level}")
    ms = _pymeshlab().MeshSet()
    ms.create_sphere(subdiv=int(level))
    mesh = _from_meshset(ms)
    # pymeshlab stores float32-rounded positions; put them back on the unit sphere exactly
    v = mesh.vertices / np.linalg.norm(mesh.vertices, axis=1, keepdims=True)
    return Mesh(v, mesh.faces)


def ellipsoid(level: int, axes: tuple[float, float, float] = (1.0, 0.85, 0.7)) -> Mesh:
    """The icosphere of ``level`` scaled by ``axes``. The default axes keep every face
    acute at every level (with (1, 0.8, 0.6) some faces turn obtuse and cotan
    weights negative)."""
    a = np.asarray(axes, dtype=np.float64)
    if a.shape != (3,) or np.any(a <= 0) or not np.all(np.isfinite(a)):
        raise ValueError(f"ellipsoid axes must be three positive numbers; got {axes}")
    s = icosphere(level)
    return Mesh(s.vertices * a, s.faces)


def torus(level: int, R: float = 1.0, r: float = 0.4) -> Mesh:
    """A torus of revolution about z (major radius ``R``, minor ``r``) on a regular
    ``(n, n*r/R)`` grid with ``n = 16 * 2**level`` around the axis."""
    if not (0 <= int(level) <= 6):
        raise ValueError(f"torus level must be in 0..6; got {level}")
    if not (0 < r < R):
        raise ValueError(f"torus radii must satisfy 0 < r < R; got R={R}, r={r}")
    n = 16 * 2 ** int(level)
    k = max(8, int(round(n * r / R)))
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
    """A closed real scan shipped in pymeshlab's wheel: 'bunny' (56,172 faces), 'cow'
    (5,804), 'bone' (3,022) or 'airplane' (10,796). Unreferenced vertices are removed."""
    from .io import load_mesh

    if name not in SCANS:
        raise ValueError(f"unknown scan {name!r}; choose one of {', '.join(SCANS)}")
    pml = _pymeshlab()
    folder = os.path.join(os.path.dirname(pml.__file__), "tests", "sample_meshes")
    ext = ".ply" if name == "bone" else ".obj"
    return load_mesh(os.path.join(folder, name + ext))


def remeshed(mesh: Mesh, target_edge_length: float, iterations: int = 10) -> Mesh:
    """An irregular remeshing of ``mesh`` by pymeshlab's isotropic explicit remeshing
    at an absolute target edge length."""
    pml = _pymeshlab()
    if not target_edge_length > 0:
        raise ValueError(f"target_edge_length must be positive; got {target_edge_length}")
    ms = pml.MeshSet()
    ms.add_mesh(pml.Mesh(mesh.vertices, mesh.faces))
    ms.meshing_isotropic_explicit_remeshing(
        iterations=int(iterations), targetlen=pml.PureValue(float(target_edge_length))
    )
    return _from_meshset(ms)


def wavy_vase(level: int) -> Mesh:
    """The Figure 2 vase: :func:`covder.revolution.surface_of_revolution` of
    :func:`~covder.revolution.wavy_profile` with ``3 * 2**level`` vertices around the
    widest ring and ``2**(level + 1)`` rings (level 5: 96 x 64, 7,300 faces; about
    four times the faces per level)."""
    from .revolution import surface_of_revolution, wavy_profile

    if not (1 <= int(level) <= 7):
        raise ValueError(f"wavy_vase level must be in 1..7; got {level}")
    return surface_of_revolution(wavy_profile(), 3 * 2 ** int(level), 2 ** (int(level) + 1))


SHAPES = ("sphere", "ellipsoid", "torus", "irregular_sphere", "revolution", *SCANS)


def make(shape: str, level: int = 0, **kwargs) -> Mesh:
    """Build a named shape: ``sphere``, ``ellipsoid``, ``torus``, ``irregular_sphere``
    (:func:`covder.transport.irregular_sphere`, the Figure 7 mesh) and ``revolution``
    (:func:`wavy_vase`, the Figure 2 mesh) take a ``level``; the scans ignore it."""
    if shape == "sphere":
        return icosphere(level)
    if shape == "ellipsoid":
        return ellipsoid(level, **kwargs)
    if shape == "torus":
        return torus(level, **kwargs)
    if shape == "irregular_sphere":
        from .transport import irregular_sphere

        return irregular_sphere(level, **kwargs)
    if shape == "revolution":
        return wavy_vase(level)
    if shape in SCANS:
        return sample_scan(shape)
    raise MeshError(f"unknown shape {shape!r}; choose one of {', '.join(SHAPES)}")
