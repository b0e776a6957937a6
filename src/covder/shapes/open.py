"""Open test surfaces (with boundary): hemisphere, disk, annulus, octant sphere, submeshes."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from covder.core.mesh import Mesh
from covder.shapes.rough import (
    face_angles_ok,
)


# ------------------------------------------------------------------ open surfaces
# Test surfaces with boundary (issue 15): the analytic answers of the closed sphere hold
# on the hemisphere with the boundary condition that keeps the mode even across the rim.
def submesh(mesh: Mesh, faces: NDArray) -> Mesh:
    """The open mesh of the selected faces, unreferenced vertices dropped (their order kept).

    Parameters
    ----------
    mesh : Mesh
        The mesh.
    faces : (m,) bool or (k,) int array_like
        A face mask or face indices.

    Returns
    -------
    Mesh
        The selected faces as an open mesh (``closed=False``).

    Raises
    ------
    MeshError
        If the selection is not a valid mesh (e.g. a non-manifold vertex).

    Examples
    --------
    >>> from covder.shapes import icosphere, submesh
    >>> mesh = icosphere(1)
    >>> cap = submesh(mesh, mesh.barycenters[:, 2] > 0.5)
    >>> cap.n_faces, len(cap.boundary_loops)
    (22, 1)
    """
    f = mesh.faces[np.asarray(faces)]
    used = np.unique(f)
    remap = np.full(mesh.n_vertices, -1, dtype=np.int64)
    remap[used] = np.arange(used.size)
    return Mesh(mesh.vertices[used], remap[f], closed=False)


def _midpoint_subdivide(v: NDArray, f: NDArray) -> tuple[NDArray, NDArray]:
    e = np.sort(np.concatenate([f[:, [1, 2]], f[:, [2, 0]], f[:, [0, 1]]]), axis=1)
    uniq, inv = np.unique(e, axis=0, return_inverse=True)
    inv = inv.reshape(3, -1)
    mid = v.shape[0] + inv  # new vertex opposite corner k of each face
    v = np.concatenate([v, 0.5 * (v[uniq[:, 0]] + v[uniq[:, 1]])])
    a, b, c = f[:, 0], f[:, 1], f[:, 2]
    m0, m1, m2 = mid
    f = np.concatenate([np.stack([a, m2, m1], 1), np.stack([m2, b, m0], 1),
                        np.stack([m1, m0, c], 1), np.stack([m0, m1, m2], 1)])
    return v, f


def octasphere(level: int) -> Mesh:
    """The unit sphere from the regular octahedron, midpoint-subdivided ``level`` times.

    The vertices projected onto the sphere, ``8 * 4**level`` faces. Its equator z = 0
    is a cycle of edges, so :func:`hemisphere` has its rim exactly on the great circle.

    Parameters
    ----------
    level : int
        Subdivision level, 0 to 7.

    Returns
    -------
    Mesh
        Closed, outward, vertices on the unit sphere.

    Raises
    ------
    ValueError
        If ``level`` is outside 0..7.

    Examples
    --------
    >>> from covder.shapes import octasphere
    >>> octasphere(1)
    Mesh(n_vertices=18, n_faces=32, n_edges=48, genus=0)
    """
    if not (0 <= int(level) <= 7):
        raise ValueError(f"octasphere level must be in 0..7; got {level}")
    v = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]],
                 dtype=np.float64)
    f = np.array([[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4],
                  [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]], dtype=np.int64)
    for _ in range(int(level)):
        v, f = _midpoint_subdivide(v, f)
        v /= np.linalg.norm(v, axis=1, keepdims=True)
    return Mesh(v, f)


def hemisphere(level: int = 6, jitter: float = 0.0, seed: int = 0) -> Mesh:
    """The upper unit hemisphere z ≥ 0 of :func:`octasphere`, its rim the equator.

    ``4 * 4**level`` faces (level 6: 16,384). ``jitter`` > 0 moves the interior vertices
    tangentially by up to that fraction of the local edge length (seeded; kept on the
    sphere, faces with angles under 5° undone) — a badly shaped triangulation of the
    same surface.

    Parameters
    ----------
    level : int, default 6
        Subdivision level of the octasphere.
    jitter : float, default 0.0
        Tangential displacement of the interior vertices, in local edge lengths.
    seed : int, default 0
        Seed of the jitter.

    Returns
    -------
    Mesh
        Open (one boundary loop), vertices on the unit sphere.

    Raises
    ------
    ValueError
        If ``level`` is outside 0..7.

    Examples
    --------
    >>> import numpy as np
    >>> from covder.shapes import hemisphere
    >>> h = hemisphere(2)
    >>> h.n_faces, len(h.boundary_loops), bool(np.allclose(h.vertices[h.boundary_loops[0], 2], 0))
    (64, 1, True)
    >>> rough = hemisphere(2, jitter=0.3)
    >>> bool(np.allclose(np.linalg.norm(rough.vertices, axis=1), 1.0))
    True
    """
    s = octasphere(level)
    upper = np.all(s.vertices[s.faces][:, :, 2] > -1e-12, axis=1)
    h = submesh(s, upper)
    if jitter <= 0:
        return h
    v = h.vertices.copy()
    rng = np.random.default_rng(seed)
    step = jitter * h.mean_edge_length * rng.uniform(-1, 1, size=v.shape)
    inner = ~h.boundary_vertex_mask & (v[:, 2] < 1 - 1e-9)
    t = step - np.einsum("ij,ij->i", step, v)[:, None] * v
    moved = v + t
    moved /= np.linalg.norm(moved, axis=1, keepdims=True)
    moved[:, 2] = np.maximum(moved[:, 2], 1e-3 * h.mean_edge_length)
    moved /= np.linalg.norm(moved, axis=1, keepdims=True)
    v[inner] = moved[inner]
    ok = face_angles_ok(v, h.faces, 5.0)
    bad_vertices = np.unique(h.faces[~ok])
    v[bad_vertices] = h.vertices[bad_vertices]
    return Mesh(v, h.faces, closed=False)


def disk(level: int = 6) -> Mesh:
    """The flat unit disk in the plane z = 0, rim the unit circle.

    :func:`hemisphere` mapped by the azimuthal equidistant projection (radius ∝ polar
    angle), so it has the hemisphere's faces.

    Parameters
    ----------
    level : int, default 6
        Subdivision level (``4 * 4**level`` faces).

    Returns
    -------
    Mesh
        Open, flat, rim vertices exactly on the unit circle.

    Raises
    ------
    ValueError
        If ``level`` is outside 0..7.

    Examples
    --------
    >>> import numpy as np
    >>> from covder.shapes import disk
    >>> d = disk(2)
    >>> d.n_faces, float(np.abs(d.vertices[:, 2]).max())
    (64, 0.0)
    >>> bool(np.allclose(np.linalg.norm(d.vertices[d.boundary_loops[0]], axis=1), 1.0))
    True
    """
    h = hemisphere(level)
    x = h.vertices
    theta = np.arccos(np.clip(x[:, 2], -1, 1))
    rho = np.hypot(x[:, 0], x[:, 1])
    scale = np.divide(theta / (0.5 * np.pi), rho, out=np.zeros_like(rho), where=rho > 0)
    v = np.stack([x[:, 0] * scale, x[:, 1] * scale, np.zeros_like(rho)], 1)
    # exactly on the circle at the rim
    rim = h.boundary_vertex_mask
    v[rim, :2] /= np.linalg.norm(v[rim, :2], axis=1, keepdims=True)
    return Mesh(v, h.faces, closed=False)


def annulus(n_around: int = 256, inner_radius: float = 0.5) -> Mesh:
    """The flat annulus inner_radius ≤ r ≤ 1 in z = 0 on a polar grid.

    ``n_around`` vertices per ring, rings spaced for nearly equilateral triangles,
    alternate rings shifted by half a step, both boundary circles exact; normals +z.

    Parameters
    ----------
    n_around : int, default 256
        Vertices per ring (≥ 8).
    inner_radius : float, default 0.5
        The inner radius, in (0, 1).

    Returns
    -------
    Mesh
        Open, two boundary loops (the outer one first).

    Raises
    ------
    ValueError
        If ``inner_radius`` is not in (0, 1) or ``n_around`` < 8.

    Examples
    --------
    >>> from covder.shapes import annulus
    >>> a = annulus(16, 0.5)
    >>> a.n_faces, [round(float(x), 4) for x in a.boundary_loop_lengths()]
    (96, [6.2429, 3.1214])
    """
    if not (0 < inner_radius < 1) or int(n_around) < 8:
        raise ValueError(f"need 0 < inner_radius < 1 and n_around >= 8; got {inner_radius}, "
                         f"{n_around}")
    n = int(n_around)
    # ring radii grow geometrically so that the ring gap ~ the local spacing * √3 / 2
    q = 1 + np.sqrt(3) * np.pi / n
    k = max(2, int(np.ceil(np.log(1 / inner_radius) / np.log(q))))
    r = inner_radius * (1 / inner_radius) ** (np.arange(k + 1) / k)
    t = 2 * np.pi * (np.arange(n)[None, :] + 0.5 * (np.arange(k + 1)[:, None] % 2)) / n
    v = np.stack([r[:, None] * np.cos(t), r[:, None] * np.sin(t),
                  np.zeros_like(t)], -1).reshape(-1, 3)
    idx = np.arange((k + 1) * n).reshape(k + 1, n)
    faces = []
    for i in range(k):
        a, b = idx[i], idx[i + 1]
        a1, b1 = np.roll(a, -1), np.roll(b, -1)
        if i % 2 == 0:  # ring i+1 is shifted forward by half a step
            faces += [np.stack([a, a1, b], 1), np.stack([a1, b1, b], 1)]
        else:
            faces += [np.stack([a, b1, b], 1), np.stack([a, a1, b1], 1)]
    return Mesh(v, np.concatenate(faces)[:, [0, 2, 1]], closed=False)  # normals +z
