"""Badly shaped triangulations of the unit sphere and the ellipsoid, vertices exactly on
the surface (so the analytic references apply).

Obtuse, non-Delaunay, slivers, graded sizes (issue 12, "Right on any mesh"): the same
smooth surface under bad triangles, so the sphere's analytic answers apply."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from covder.core.mesh import Mesh, MeshError
from covder.shapes.generated import icosphere, remeshed


def face_angles_ok(v: NDArray, f: NDArray, min_angle: float) -> NDArray:
    """(m,) bool: the face is outward and all its angles are at least ``min_angle`` degrees.

    Outward: on a surface star-shaped around the origin.

    Parameters
    ----------
    v : (n, 3) numpy.ndarray of float64
        Vertex positions.
    f : (m, 3) numpy.ndarray of int64
        Faces.
    min_angle : float
        The smallest angle allowed (degrees).

    Returns
    -------
    numpy.ndarray
        (m,) bool.

    Examples
    --------
    >>> from covder.shapes import face_angles_ok, icosphere
    >>> s = icosphere(1)
    >>> int(face_angles_ok(s.vertices, s.faces, 50).sum())  # all angles above 50°
    80
    >>> int(face_angles_ok(s.vertices, s.faces[:, ::-1], 5).sum())  # inward
    0
    """
    p = v[f]
    cr = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    ok = np.einsum("ij,ij->i", cr, p.mean(axis=1)) > 0
    c = np.cos(np.radians(min_angle))
    for k in range(3):
        u = p[:, (k + 1) % 3] - p[:, k]
        w = p[:, (k + 2) % 3] - p[:, k]
        cosang = np.einsum("ij,ij->i", u, w) / (
            np.linalg.norm(u, axis=1) * np.linalg.norm(w, axis=1))
        ok &= cosang <= c
    return ok


def _random_rotation(seed: int) -> NDArray:
    q, r = np.linalg.qr(np.random.default_rng(int(seed)).normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    if np.linalg.det(q) < 0:
        q[:, 0] *= -1
    return q


def jittered_sphere(level: int = 5, amount: float = 0.37, seed: int = 0,
                    min_angle: float = 5.0) -> Mesh:
    """The icosphere of ``level`` with every vertex moved along the surface.

    A random tangent displacement, uniform in a disc of radius ``amount`` times the
    vertex's mean edge length, then re-projected onto the unit sphere (same
    connectivity, vertices exactly on the sphere). Displacements that would fold a face
    or make an angle below ``min_angle`` degrees are halved (repeatedly) at that face's
    vertices.

    The issue-12 benchmark is ``jittered_sphere(5)`` (measured with
    :func:`triangulation_quality`): 20,480 faces, 24.1 % obtuse, 1,156 non-Delaunay
    edges, smallest angle 9.0°, largest 153.7°, area ratio 24 (seed 1: 24.0 %, 1,151,
    10.6°). ``amount=0.2``: 2.9 % obtuse, 48 non-Delaunay edges, smallest angle 28°.
    The obtuse fraction hardly depends on the level (24.7 / 22.8 / 23.8 % at 2 / 3 / 4).

    Parameters
    ----------
    level : int, default 5
        Icosphere level.
    amount : float, default 0.37
        Displacement radius in mean incident edge lengths (≥ 0).
    seed : int, default 0
        Seed of the displacements.
    min_angle : float, default 5.0
        The smallest angle allowed (degrees).

    Returns
    -------
    Mesh
        Closed, ``20 * 4**level`` faces, vertices on the unit sphere.

    Raises
    ------
    ValueError
        If ``amount`` is negative.
    MeshError
        If folded faces cannot be avoided.

    Examples
    --------
    >>> import numpy as np
    >>> from covder.shapes import jittered_sphere
    >>> from covder.shapes import triangulation_quality
    >>> mesh = jittered_sphere(2)
    >>> q = triangulation_quality(mesh)
    >>> mesh.n_faces, round(q["obtuse_fraction"], 3), q["non_delaunay_edges"]
    (320, 0.247, 16)
    >>> bool(np.allclose(np.linalg.norm(mesh.vertices, axis=1), 1.0))
    True
    """
    if not amount >= 0:
        raise ValueError(f"amount must be >= 0; got {amount}")
    s = icosphere(level)
    v0, f = s.vertices, s.faces
    rng = np.random.default_rng(int(seed))
    n = v0.shape[0]
    # mean incident edge length per vertex
    e = s.edges
    L = s.edge_lengths
    h = np.bincount(e.ravel(), weights=np.repeat(L, 2), minlength=n) / np.bincount(
        e.ravel(), minlength=n)
    # random tangent directions, uniform radius in a disc
    g = rng.normal(size=(n, 3))
    g -= np.einsum("ij,ij->i", g, v0)[:, None] * v0
    g /= np.linalg.norm(g, axis=1, keepdims=True)
    r = np.sqrt(rng.uniform(size=n)) * amount * h
    d = g * r[:, None]
    scale = np.ones(n)
    for _ in range(60):
        v = v0 + d * scale[:, None]
        v /= np.linalg.norm(v, axis=1, keepdims=True)
        bad = ~face_angles_ok(v, f, min_angle)
        if not bad.any():
            break
        scale[np.unique(f[bad])] *= 0.5
    else:
        raise MeshError("jittered_sphere: could not avoid folded faces; lower amount")
    return Mesh(v, f)


def _flip_edges(v: NDArray, f: NDArray, fraction: float, seed: int,
                min_angle: float) -> NDArray:
    """Flip about ``fraction`` of the edges of the closed triangle mesh (v, f), each
    face at most once (so flips never interact), only where the new edge is not
    already an edge and both new faces keep their orientation and all angles
    ≥ ``min_angle`` degrees. Returns the new faces."""
    mesh = Mesh(v, f)
    f = np.array(mesh.faces)
    ne = mesh.n_edges
    target = int(round(fraction * ne))
    rng = np.random.default_rng(int(seed))
    ef = mesh.edge_faces
    edges = mesh.edges
    used = np.zeros(f.shape[0], dtype=bool)
    adj = {tuple(e) for e in edges.tolist()}
    flipped = 0
    for ei in rng.permutation(ne):
        if flipped >= target:
            break
        f0, f1 = ef[ei]
        if used[f0] or used[f1]:
            continue
        a, b = edges[ei]
        # f0 traverses a -> b: f0 = (a, b, c) up to rotation; f1 = (b, a, d)
        c = int(np.setdiff1d(f[f0], [a, b])[0])
        d = int(np.setdiff1d(f[f1], [a, b])[0])
        if (min(c, d), max(c, d)) in adj:
            continue
        new = np.array([[c, d, b], [d, c, a]])
        # orientation: in f0 = (a, b, c) order; new faces (c, d, b) and (d, c, a)
        # keep the orientation when f0 runs a -> b -> c
        k = int(np.flatnonzero(f[f0] == a)[0])
        if f[f0][(k + 1) % 3] != b:
            new = new[:, [0, 2, 1]]
        if not face_angles_ok(v, new, min_angle).all():
            continue
        f[f0], f[f1] = new
        used[f0] = used[f1] = True
        adj.discard((min(a, b), max(a, b)))
        adj.add((min(c, d), max(c, d)))
        flipped += 1
    return f


def flipped_sphere(level: int = 5, fraction: float = 0.1, seed: int = 0,
                   min_angle: float = 5.0) -> Mesh:
    """The icosphere of ``level`` with about ``fraction`` of its edges flipped at random.

    Each face in at most one flip; flips creating an existing edge, a folded face or an
    angle below ``min_angle`` degrees are skipped. Vertices are the icosphere's (exactly
    on the unit sphere); a flip turns two near-equilateral faces into two 30-30-120 faces
    with a non-Delaunay edge, so the default (10 % of the edges) gives 30 % obtuse faces
    at every level; level 5 (measured): 3,072 non-Delaunay edges, smallest angle 18.0°,
    largest 143.9°, area ratio 2.2.

    Parameters
    ----------
    level : int, default 5
        Icosphere level.
    fraction : float, default 0.1
        The fraction of edges to flip, in [0, 0.5].
    seed : int, default 0
        Seed of the choice.
    min_angle : float, default 5.0
        The smallest angle allowed (degrees).

    Returns
    -------
    Mesh
        Closed, ``20 * 4**level`` faces.

    Raises
    ------
    ValueError
        If ``fraction`` is outside [0, 0.5].

    Examples
    --------
    >>> from covder.shapes import flipped_sphere
    >>> from covder.shapes import triangulation_quality
    >>> q = triangulation_quality(flipped_sphere(2))
    >>> q["faces"], q["obtuse_fraction"], q["non_delaunay_edges"]
    (320, 0.3, 48)
    """
    if not 0 <= fraction <= 0.5:
        raise ValueError(f"fraction must be in [0, 0.5]; got {fraction}")
    s = icosphere(level)
    f = _flip_edges(np.array(s.vertices), np.array(s.faces), fraction, seed, min_angle)
    return Mesh(s.vertices, f)


def uv_sphere(level: int = 5, seed: int | None = 0) -> Mesh:
    """A latitude-longitude unit sphere with pole fans, as many faces as the icosphere.

    Slivers at the poles, right or obtuse faces elsewhere; exactly ``20 * 4**level``
    faces and ``10 * 4**level + 2`` vertices, like the icosphere of ``level`` (``4 *
    2**level`` meridians, ``2.5 * 2**level + 1`` latitude bands; level >= 1). Each quad
    is split along a random diagonal (``seed``; None: always the same diagonal) and the
    whole sphere is turned by a random rotation of the same seed (None: poles on ±z), so
    no symmetry axis of the test fields lines up with the grid.

    Level 5 (measured): 20,480 faces, 49.5 % obtuse (by at most 1.4°: the cells are
    cyclic trapezoids, so the diagonal's cotan weight is 0 up to round-off: 4,996 edges
    with weight < 0, 10,112 with weight ≤ 0), smallest angle 2.8° (the pole fans),
    area ratio 26.

    Parameters
    ----------
    level : int, default 5
        Resolution level, 1 to 7.
    seed : int or None, default 0
        Seed of the diagonals and the rotation; None: fixed diagonals, poles on ±z.

    Returns
    -------
    Mesh
        Closed, vertices on the unit sphere.

    Raises
    ------
    ValueError
        If ``level`` is outside 1..7.

    Examples
    --------
    >>> from covder.shapes import uv_sphere
    >>> uv_sphere(1)
    Mesh(n_vertices=42, n_faces=80, n_edges=120, genus=0)
    >>> uv_sphere(1, seed=None).vertices[0].tolist()  # the north pole
    [0.0, 0.0, 1.0]
    """
    lv = int(level)
    if not 1 <= lv <= 7:
        raise ValueError(f"uv_sphere level must be in 1..7; got {level}")
    n_lon = 4 * 2**lv
    n_lat = int(round(2.5 * 2**lv)) + 1
    th = np.pi * np.arange(1, n_lat) / n_lat  # interior ring colatitudes
    ph = 2 * np.pi * np.arange(n_lon) / n_lon
    T, P = np.meshgrid(th, ph, indexing="ij")
    ring = np.stack([np.sin(T) * np.cos(P), np.sin(T) * np.sin(P), np.cos(T)], -1)
    v = np.vstack([[0.0, 0.0, 1.0], ring.reshape(-1, 3), [0.0, 0.0, -1.0]])
    north, south = 0, v.shape[0] - 1
    idx = 1 + np.arange((n_lat - 1) * n_lon).reshape(n_lat - 1, n_lon)
    nxt = np.roll(idx, -1, axis=1)
    faces = [np.stack([np.full(n_lon, north), idx[0], nxt[0]], 1),
             np.stack([np.full(n_lon, south), nxt[-1], idx[-1]], 1)]
    a, b, c, d = idx[:-1], nxt[:-1], nxt[1:], idx[1:]  # quad a-b (upper), d-c (lower)
    if seed is None:
        diag = np.zeros(a.shape, dtype=bool)
    else:
        diag = np.random.default_rng(int(seed)).uniform(size=a.shape) < 0.5
    t1 = np.where(diag[..., None], np.stack([a, d, c], -1), np.stack([a, d, b], -1))
    t2 = np.where(diag[..., None], np.stack([a, c, b], -1), np.stack([b, d, c], -1))
    faces += [t1.reshape(-1, 3), t2.reshape(-1, 3)]
    if seed is not None:
        v = v @ _random_rotation(int(seed) + 1).T
    return Mesh(v, np.concatenate(faces))


def graded_sphere(level: int = 5, ratio: float = 2.0, seed: int = 0,
                  conformal: bool = True) -> Mesh:
    """The icosphere of ``level`` with its vertices pulled toward one pole: graded sizes.

    The triangle sizes grade smoothly. The pole is a random direction of ``seed``; a
    smooth map of the sphere onto itself shrinks edge lengths near that pole by about
    ``ratio`` and grows them by about ``ratio`` at the opposite pole (areas by
    ``ratio²``; an area ratio of about ``ratio⁴`` between the two ends).

    ``conformal=True``: the Möbius dilation ``w -> w / ratio`` of the stereographic
    coordinate, which keeps angles (the faces stay near-equilateral: mixed sizes
    only); ``False``: the colatitude map ``θ -> θ - a sin θ`` with
    ``a = (ratio² - 1) / (ratio² + 1)`` (the same end-to-end size ratio ``ratio²``),
    stretched unequally along and across the parallels (mixed sizes and shapes).

    Level 5, ratio 2 (measured): conformal: 0 obtuse faces, angles 53.3-72.8°, area
    ratio 18 (all cotan weights positive: grading only); ``conformal=False``: 0 obtuse,
    44.7-82.8°, area ratio 19 (ratio 3: 1.0 % obtuse, 108 non-Delaunay edges).

    Parameters
    ----------
    level : int, default 5
        Icosphere level.
    ratio : float, default 2.0
        The edge-length ratio toward each end (≥ 1).
    seed : int, default 0
        Seed of the pole's direction.
    conformal : bool, default True
        The Möbius dilation (True) or the colatitude map (False).

    Returns
    -------
    Mesh
        Closed, vertices on the unit sphere, the icosphere's faces.

    Raises
    ------
    ValueError
        If ``ratio`` is below 1.

    Examples
    --------
    >>> from covder.shapes import graded_sphere
    >>> from covder.shapes import triangulation_quality
    >>> q = triangulation_quality(graded_sphere(2))
    >>> q["obtuse_fraction"], round(q["area_ratio"], 1)
    (0.0, 15.5)
    """
    if not ratio >= 1:
        raise ValueError(f"ratio must be >= 1; got {ratio}")
    s = icosphere(level)
    R = _random_rotation(seed)
    x = s.vertices @ R  # the pole is R's third column: x[:, 2] = <v, R e_z>
    z = x[:, 2]
    th = np.arccos(np.clip(z, -1, 1))
    if conformal:
        th2 = 2 * np.arctan(np.tan(th / 2) / ratio)
    else:
        a = (ratio**2 - 1) / (ratio**2 + 1)
        th2 = th - a * np.sin(th)
    rho = np.hypot(x[:, 0], x[:, 1])
    c = np.where(rho > 0, np.sin(th2) / np.where(rho > 0, rho, 1), 0.0)
    y = np.stack([x[:, 0] * c, x[:, 1] * c, np.cos(th2)], axis=1)
    v = y @ R.T
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    return Mesh(v, s.faces)


def _to_ellipsoid(mesh: Mesh, axes) -> Mesh:
    a = np.asarray(axes, dtype=np.float64)
    if a.shape != (3,) or np.any(a <= 0) or not np.all(np.isfinite(a)):
        raise ValueError(f"ellipsoid axes must be three positive numbers; got {axes}")
    return Mesh(mesh.vertices * a, mesh.faces)


def jittered_ellipsoid(level: int = 5, amount: float = 0.37, seed: int = 0,
                       axes: tuple[float, float, float] = (1.0, 0.85, 0.7)) -> Mesh:
    """:func:`jittered_sphere` scaled by ``axes``.

    Vertices exactly on the ellipsoid ``Σ x_i² / a_i² = 1``; :func:`ellipsoid` is the
    well-shaped control. Level 5 (measured): 28.5 % obtuse, 1,695 non-Delaunay edges,
    smallest angle 7.0°.

    Parameters
    ----------
    level : int, default 5
        Icosphere level.
    amount : float, default 0.37
        As for :func:`jittered_sphere`.
    seed : int, default 0
        Seed of the displacements.
    axes : (float, float, float), default (1.0, 0.85, 0.7)
        The semi-axes.

    Returns
    -------
    Mesh
        Closed, ``20 * 4**level`` faces.

    Raises
    ------
    ValueError
        If ``axes`` are not three positive finite numbers.

    Examples
    --------
    >>> import numpy as np
    >>> from covder.shapes import jittered_ellipsoid
    >>> mesh = jittered_ellipsoid(2)
    >>> a = np.array([1.0, 0.85, 0.7])
    >>> mesh.n_faces, bool(np.allclose(np.sum((mesh.vertices / a) ** 2, axis=1), 1.0))
    (320, True)
    """
    return _to_ellipsoid(jittered_sphere(level, amount, seed), axes)


def flipped_ellipsoid(level: int = 5, fraction: float = 0.1, seed: int = 0,
                      axes: tuple[float, float, float] = (1.0, 0.85, 0.7)) -> Mesh:
    """:func:`flipped_sphere` scaled by ``axes`` (vertices exactly on the ellipsoid).

    Level 5 (measured): 30.0 % obtuse, 3,072 non-Delaunay edges, smallest angle 13.4°.

    Parameters
    ----------
    level : int, default 5
        Icosphere level.
    fraction : float, default 0.1
        As for :func:`flipped_sphere`.
    seed : int, default 0
        Seed of the flips.
    axes : (float, float, float), default (1.0, 0.85, 0.7)
        The semi-axes.

    Returns
    -------
    Mesh
        Closed, ``20 * 4**level`` faces.

    Raises
    ------
    ValueError
        If ``axes`` are not three positive finite numbers.

    Examples
    --------
    >>> from covder.shapes import flipped_ellipsoid
    >>> from covder.shapes import triangulation_quality
    >>> q = triangulation_quality(flipped_ellipsoid(2))
    >>> q["obtuse_fraction"], q["non_delaunay_edges"]
    (0.3, 48)
    """
    return _to_ellipsoid(flipped_sphere(level, fraction, seed), axes)


def uv_ellipsoid(level: int = 5, seed: int | None = 0,
                 axes: tuple[float, float, float] = (1.0, 0.85, 0.7)) -> Mesh:
    """:func:`uv_sphere` scaled by ``axes`` (vertices exactly on the ellipsoid).

    Level 5 (measured): 51.7 % obtuse, 5,080 non-Delaunay edges, smallest angle 2.3°.

    Parameters
    ----------
    level : int, default 5
        Resolution level, 1 to 7.
    seed : int or None, default 0
        As for :func:`uv_sphere`.
    axes : (float, float, float), default (1.0, 0.85, 0.7)
        The semi-axes.

    Returns
    -------
    Mesh
        Closed, ``20 * 4**level`` faces.

    Raises
    ------
    ValueError
        If ``axes`` are not three positive finite numbers.

    Examples
    --------
    >>> from covder.shapes import uv_ellipsoid
    >>> uv_ellipsoid(1)
    Mesh(n_vertices=42, n_faces=80, n_edges=120, genus=0)
    """
    return _to_ellipsoid(uv_sphere(level, seed), axes)


ROUGH_SPHERES = {
    "jittered": jittered_sphere,
    "flipped": flipped_sphere,
    "uv": uv_sphere,
    "graded": graded_sphere,
}


def irregular_sphere(level: int = 4, scale: float = 1.3, iterations: int = 3) -> Mesh:
    """An irregular unit sphere: :func:`covder.shapes.remeshed` of the icosphere of ``level``.

    Remeshed at ``scale`` times its mean edge length with few ``iterations`` (so the
    remeshing does not settle into a regular pattern), vertices pushed back onto the
    unit sphere so the exact transport applies. At the defaults: 2,860 faces, edge
    lengths' coefficient of variation 0.14, 80 obtuse corners (barycentric dual).

    Parameters
    ----------
    level : int, default 4
        Level of the icosphere remeshed.
    scale : float, default 1.3
        Target edge length over the icosphere's mean edge length.
    iterations : int, default 3
        Remeshing iterations.

    Returns
    -------
    Mesh
        Closed, vertices on the unit sphere.

    Examples
    --------
    >>> import numpy as np
    >>> from covder.shapes import irregular_sphere
    >>> mesh = irregular_sphere(2)
    >>> mesh.n_faces, bool(np.allclose(np.linalg.norm(mesh.vertices, axis=1), 1.0))
    (198, True)
    """

    s = icosphere(level)
    m = remeshed(s, scale * s.mean_edge_length, iterations)
    v = m.vertices / np.linalg.norm(m.vertices, axis=1, keepdims=True)
    return Mesh(v, m.faces)
