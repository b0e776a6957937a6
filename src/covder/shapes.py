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
from numpy.typing import NDArray

from .dec import triangulation_quality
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
    "triangulation_quality",
    "jittered_sphere",
    "flipped_sphere",
    "uv_sphere",
    "graded_sphere",
    "jittered_ellipsoid",
    "flipped_ellipsoid",
    "uv_ellipsoid",
    "ROUGH_SPHERES",
    "submesh",
    "sample_open_scan",
    "OPEN_SCANS",
    "octasphere",
    "hemisphere",
    "disk",
    "annulus",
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
    return load_mesh(_sample_path(name + (".ply" if name == "bone" else ".obj")))


#: pymeshlab's open sample scans (name -> file): surfaces with holes (issue 15)
OPEN_SCANS = {"bunny10k": "bunny10k_textured.obj"}


def sample_open_scan(name: str = "bunny10k") -> Mesh:
    """An open real scan shipped in pymeshlab's wheel, as an open Mesh: 'bunny10k'
    (9,999 faces, five boundary loops)."""
    from .io import load_mesh

    if name not in OPEN_SCANS:
        raise ValueError(f"unknown open scan {name!r}; choose one of {', '.join(OPEN_SCANS)}")
    return load_mesh(_sample_path(OPEN_SCANS[name]), closed=False)


def _sample_path(filename: str) -> str:
    pml = _pymeshlab()
    return os.path.join(os.path.dirname(pml.__file__), "tests", "sample_meshes", filename)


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
    # on thin parts (pymeshlab's cow: tail, legs) the remesher leaves non-manifold
    # vertices at every target length 0.02-0.04, which Mesh refuses; split them
    ms.meshing_repair_non_manifold_vertices()
    ms.meshing_repair_non_manifold_edges()
    ms.meshing_remove_unreferenced_vertices()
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


# ------------------------------------------------------------------ rough triangulations
# Test meshes of the same smooth surface (unit sphere, ellipsoid) with bad triangles:
# obtuse, non-Delaunay, slivers, graded sizes (issue 12, "Right on any mesh"). Every
# vertex lies exactly on the smooth surface, so the sphere's analytic answers apply.


def _face_angles_ok(v: NDArray, f: NDArray, min_angle: float) -> NDArray:
    """(m,) bool: the face is outward oriented on a star-shaped surface around 0 and
    all its angles are at least ``min_angle`` degrees."""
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
    """The icosphere of ``level`` with every vertex moved along the surface: a random
    tangent displacement, uniform in a disc of radius ``amount`` times the vertex's mean
    edge length, then re-projected onto the unit sphere (same connectivity, vertices
    exactly on the sphere). Displacements that would fold a face or make an angle
    below ``min_angle`` degrees are halved (repeatedly) at that face's vertices.

    The issue-12 benchmark is ``jittered_sphere(5)`` (measured with
    :func:`triangulation_quality`): 20,480 faces, 24.1 % obtuse, 1,156 non-Delaunay
    edges, smallest angle 9.0°, largest 153.7°, area ratio 24 (seed 1: 24.0 %, 1,151,
    10.6°). ``amount=0.2``: 2.9 % obtuse, 48 non-Delaunay edges, smallest angle 28°.
    The obtuse fraction hardly depends on the level (24.7 / 22.8 / 23.8 % at 2 / 3 / 4)."""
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
        bad = ~_face_angles_ok(v, f, min_angle)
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
        if not _face_angles_ok(v, new, min_angle).all():
            continue
        f[f0], f[f1] = new
        used[f0] = used[f1] = True
        adj.discard((min(a, b), max(a, b)))
        adj.add((min(c, d), max(c, d)))
        flipped += 1
    return f


def flipped_sphere(level: int = 5, fraction: float = 0.1, seed: int = 0,
                   min_angle: float = 5.0) -> Mesh:
    """The icosphere of ``level`` with about ``fraction`` of its edges flipped at
    random (each face in at most one flip; flips creating an existing edge, a folded
    face or an angle below ``min_angle`` degrees are skipped). Vertices are the
    icosphere's (exactly on the unit sphere); a flip turns two near-equilateral faces
    into two 30-30-120 faces with a non-Delaunay edge, so the default (10 % of the
    edges) gives 30 % obtuse faces at every level; level 5 (measured): 3,072
    non-Delaunay edges, smallest angle 18.0°, largest 143.9°, area ratio 2.2."""
    if not 0 <= fraction <= 0.5:
        raise ValueError(f"fraction must be in [0, 0.5]; got {fraction}")
    s = icosphere(level)
    f = _flip_edges(np.array(s.vertices), np.array(s.faces), fraction, seed, min_angle)
    return Mesh(s.vertices, f)


def uv_sphere(level: int = 5, seed: int | None = 0) -> Mesh:
    """A latitude-longitude unit sphere with pole fans (slivers at the poles, right or
    obtuse faces elsewhere) of exactly ``20 * 4**level`` faces and ``10 * 4**level + 2``
    vertices, like the icosphere of ``level`` (``4 * 2**level`` meridians, ``2.5 *
    2**level + 1`` latitude bands; level >= 1). Each quad is split along a random
    diagonal (``seed``; None: always the same diagonal) and the whole sphere is turned
    by a random rotation of the same seed (None: poles on ±z), so no symmetry axis of
    the test fields lines up with the grid.

    Level 5 (measured): 20,480 faces, 49.5 % obtuse (by at most 1.4°: the cells are
    cyclic trapezoids, so the diagonal's cotan weight is 0 up to round-off: 4,996 edges
    with weight < 0, 10,112 with weight ≤ 0), smallest angle 2.8° (the pole fans),
    area ratio 26."""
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
    """The icosphere of ``level`` with its vertices pulled toward one pole (a random
    direction of ``seed``) by a smooth map of the sphere onto itself, so the triangle
    sizes grade smoothly: edge lengths near that pole shrink by about ``ratio`` and
    grow by about ``ratio`` at the opposite pole (areas by ``ratio²``; an area ratio of
    about ``ratio⁴`` between the two ends).

    ``conformal=True``: the Möbius dilation ``w -> w / ratio`` of the stereographic
    coordinate, which keeps angles (the faces stay near-equilateral: mixed sizes
    only); ``False``: the colatitude map ``θ -> θ - a sin θ`` with
    ``a = (ratio² - 1) / (ratio² + 1)`` (the same end-to-end size ratio ``ratio²``),
    stretched unequally along and across the parallels (mixed sizes and shapes).

    Level 5, ratio 2 (measured): conformal: 0 obtuse faces, angles 53.3-72.8°, area
    ratio 18 (all cotan weights positive: grading only); ``conformal=False``: 0 obtuse,
    44.7-82.8°, area ratio 19 (ratio 3: 1.0 % obtuse, 108 non-Delaunay edges)."""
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
    """:func:`jittered_sphere` scaled by ``axes`` (vertices exactly on the ellipsoid
    ``Σ x_i² / a_i² = 1``; :func:`ellipsoid` is the well-shaped control). Level 5
    (measured): 28.5 % obtuse, 1,695 non-Delaunay edges, smallest angle 7.0°."""
    return _to_ellipsoid(jittered_sphere(level, amount, seed), axes)


def flipped_ellipsoid(level: int = 5, fraction: float = 0.1, seed: int = 0,
                      axes: tuple[float, float, float] = (1.0, 0.85, 0.7)) -> Mesh:
    """:func:`flipped_sphere` scaled by ``axes`` (vertices exactly on the ellipsoid).
    Level 5 (measured): 30.0 % obtuse, 3,072 non-Delaunay edges, smallest angle 13.4°."""
    return _to_ellipsoid(flipped_sphere(level, fraction, seed), axes)


def uv_ellipsoid(level: int = 5, seed: int | None = 0,
                 axes: tuple[float, float, float] = (1.0, 0.85, 0.7)) -> Mesh:
    """:func:`uv_sphere` scaled by ``axes`` (vertices exactly on the ellipsoid).
    Level 5 (measured): 51.7 % obtuse, 5,080 non-Delaunay edges, smallest angle 2.3°."""
    return _to_ellipsoid(uv_sphere(level, seed), axes)


ROUGH_SPHERES = {
    "jittered": jittered_sphere,
    "flipped": flipped_sphere,
    "uv": uv_sphere,
    "graded": graded_sphere,
}


# ------------------------------------------------------------------ open surfaces
# Test surfaces with boundary (issue 15): the analytic answers of the closed sphere hold
# on the hemisphere with the boundary condition that keeps the mode even across the rim.
def submesh(mesh: Mesh, faces: NDArray) -> Mesh:
    """The open mesh of the selected faces (a boolean mask or indices), unreferenced
    vertices dropped (their order kept)."""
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
    """The unit sphere from the regular octahedron, midpoint-subdivided ``level``
    times and projected (``8 * 4**level`` faces). Its equator z = 0 is a cycle of
    edges, so :func:`hemisphere` has its rim exactly on the great circle."""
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
    """The upper unit hemisphere z ≥ 0 of :func:`octasphere` (``4 * 4**level`` faces,
    6: 16,384), its rim the equator. ``jitter`` > 0 moves the interior vertices
    tangentially by up to that fraction of the local edge length (seeded; kept on the
    sphere, faces with angles under 5° undone) — a badly shaped triangulation of the
    same surface."""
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
    ok = _face_angles_ok(v, h.faces, 5.0)
    bad_vertices = np.unique(h.faces[~ok])
    v[bad_vertices] = h.vertices[bad_vertices]
    return Mesh(v, h.faces, closed=False)


def disk(level: int = 6) -> Mesh:
    """The flat unit disk in the plane z = 0: :func:`hemisphere` mapped by the
    azimuthal equidistant projection (radius ∝ polar angle), rim the unit circle."""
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
    """The flat annulus inner_radius ≤ r ≤ 1 in z = 0 on a polar grid (``n_around``
    vertices per ring, rings spaced for nearly equilateral triangles, alternate rings
    shifted by half a step), both boundary circles exact."""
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
