"""The Oloid (Figure 9): generation, developability checks and isometric flattening.

The Oloid is the convex hull of two unit circles in perpendicular planes, each through
the other's centre. Here

    C1 = {(-1/2 + cos s, sin s, 0)}   (in the plane z = 0, centre (-1/2, 0, 0)),
    C2 = {( 1/2 + cos t, 0, sin t)}   (in the plane y = 0, centre ( 1/2, 0, 0)).

Its surface is developable: it is ruled by segments from C1 to C2 along which the
tangent plane is constant. The segment from ``p1(s)`` joins ``p2(t)`` with
``cos t = cos s / (1 - cos s)`` (the tangent lines at both ends and the segment are
coplanar), for ``s`` on the 240° arc ``[π/3, 5π/3]`` of C1 outside the other disc;
every ruling has length √3, the surface area is 4π (that of the unit sphere). The
Gaussian curvature is zero except on the two arcs (the creases), which carry 2π each.

The surface is the union of four ruled *patches* ``(σ_y, σ_z) ∈ {±1}²``: patch
``(σ_y, σ_z)`` holds the points with ``sign y = σ_y`` and ``sign z = σ_z``, ruled by
``(1 - u) p1(s) + u p2(t)`` with ``p1 = (-1/2 + cos s, σ_y sin s, 0)``,
``p2 = (1/2 + cos t, 0, σ_z sin t)``, ``s ∈ [π/3, π]``, ``t ∈ [0, 2π/3]``. The ruling
parameter ``v ∈ [0, 1]`` used throughout is ``s + t = π/3 + 4π v / 3`` (both end
points move at bounded speed). Patches meet smoothly along the end rulings ``v = 0``
(to the arc end ``(3/2, 0, 0)``) and ``v = 1`` (from the arc end ``(-3/2, 0, 0)``) and
across a crease along the arcs.

* :func:`oloid` — a fine, regular triangulation (pymeshlab isotropic remeshing of an
  exact ruled triangulation) for the design experiments;
* :func:`ruled_mesh` — the exact ruled triangulation (planar strips, poor angles);
* :func:`develop` — isometric flattening of points on the surface into one planar
  region (the four patches unfolded and glued, cut along the ruling ``v = 0`` of patch
  (+, +));
* :func:`angle_defects`, :func:`crease_distance`, :func:`developability` — checks.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
from numpy.typing import NDArray
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from covder.core.measures import angle_defects
from covder.core.mesh import Mesh
from covder.shapes.generated import remeshed

__all__ = [
    "AREA",
    "VOLUME",
    "RULING_LENGTH",
    "PATCHES",
    "ruling_angles",
    "ruling_points",
    "ruled_mesh",
    "oloid",
    "target_edge_length",
    "crease_distance",
    "developability",
    "Development",
    "development",
    "develop",
    "ruling_field",
]

#: surface area of the Oloid (equal to the unit sphere's)
AREA = 4.0 * np.pi
#: enclosed volume of the Oloid, 3.0524184684... (Dirnböck and Stachel 1997)
VOLUME = 3.0524184684
#: every ruling segment has this length
RULING_LENGTH = np.sqrt(3.0)
#: patch order along the glued development: (+,+), (-,+), (-,-), (+,-)
PATCHES = ((1, 1), (-1, 1), (-1, -1), (1, -1))


def _t_of_s(s: NDArray[np.float64]) -> NDArray[np.float64]:
    c = np.cos(s)
    return np.arccos(np.clip(c / (1.0 - c), -1.0, 1.0))


def _newton_t(target: NDArray[np.float64], t: NDArray[np.float64], steps: int
              ) -> NDArray[np.float64]:
    """``steps`` Newton steps on ``h(t) = cos t (1 - cos(target - t)) - cos(target - t)``
    (the ruling condition with ``s = target - t``) from ``t``, unclipped."""
    for _ in range(steps):
        ct, st = np.cos(t), np.sin(t)
        c, sn = np.cos(target - t), np.sin(target - t)
        h = ct * (1.0 - c) - c
        dh = -st * (1.0 - c) - ct * sn - sn
        t = t - h / np.where(dh == 0.0, -1.0, dh)
    return t


def _root_bracket(target: NDArray[np.float64], width: float = 1e-13
                  ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``[s_lo, s_hi]`` around the root of ``s + t(s) = target``, ``s ∈ [π/3, π]``.

    Newton steps on ``h(t) = cos t (1 - cos(target - t)) - cos(target - t)``, whose root
    t is simple and smooth up to the arc end (where t(s) has a square-root branch),
    from a 513-point table's interpolation; ``s = target - t`` widened by ``width``.
    Where the evaluated ends do not enclose the root the bracket is the whole line
    (those midpoints are all evaluated)."""
    grid = np.linspace(np.pi / 3, np.pi, 513)
    tg = _t_of_s(grid)
    t = _newton_t(target, np.interp(target, grid + tg, tg), 3)
    s = np.clip(target - t, np.pi / 3, np.pi)
    s_lo, s_hi = s - width, s + width
    ok = (s_lo + _t_of_s(s_lo) < target) & (s_hi + _t_of_s(s_hi) >= target)
    return np.where(ok, s_lo, -np.inf), np.where(ok, s_hi, np.inf)


def ruling_angles(v: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Circle angles ``(s, t)`` of the ruling with parameter ``v ∈ [0, 1]`` (any shape).

    ``s ∈ [π/3, π]`` on C1, ``t ∈ [0, 2π/3]`` on C2, with ``s + t = π/3 + 4πv/3``.
    Solved by bisection (``s + t(s)`` increases with ``s``) to round-off.

    Parameters
    ----------
    v : array_like of float
        Ruling parameters (clipped to [0, 1]).

    Returns
    -------
    s, t : numpy.ndarray
        Of ``v``'s shape, in radians.

    Examples
    --------
    >>> import numpy as np
    >>> from covder.shapes.oloid import ruling_angles
    >>> s, t = ruling_angles(np.array([0.0, 0.5, 1.0]))
    >>> np.round(s / np.pi, 6).tolist(), np.round(t / np.pi, 6).tolist()
    ([0.333333, 0.5, 1.0], [0.0, 0.5, 0.666667])
    """
    v = np.clip(np.asarray(v, dtype=np.float64), 0.0, 1.0)
    target = np.pi / 3 + 4 * np.pi / 3 * v
    lo = np.full(v.shape, np.pi / 3)
    hi = np.full(v.shape, np.pi)
    # The bisection's comparisons are only evaluated near the root: a safeguarded
    # Newton solve brackets it in [s_lo, s_hi] (checked: f(s_lo) < target < f(s_hi)),
    # and a midpoint outside that bracket compares as it must (f increases, with a
    # float error ~1e-16 far below the bracket's 1e-13), so the 60 halvings, and the
    # result, are the plain bisection's to the bit at a fraction of the evaluations.
    s_lo, s_hi = _root_bracket(target)
    mid = np.empty(v.shape)
    below = np.empty(v.shape, dtype=bool)
    for k in range(60):
        np.add(lo, hi, out=mid)
        mid *= 0.5
        if k < 42:  # the half-width (2π/3) 2^-(k+1) is still above the bracket's
            near = (mid > s_lo) & (mid < s_hi)
            np.less_equal(mid, s_lo, out=below)
            if near.any():
                m = mid[near]
                below[near] = m + _t_of_s(m) < target[near]
        else:
            below = mid + _t_of_s(mid) < target
        np.copyto(lo, mid, where=below)
        np.copyto(hi, mid, where=~below)
    s = 0.5 * (lo + hi)
    # t from the defining sum, not from t(s): arccos is square-root sensitive at the
    # arc end (v = 0), where t(s) would carry an error of ~1e-8
    return s, np.clip(target - s, 0.0, 2 * np.pi / 3)


def ruling_points(v: NDArray[np.float64], patch: tuple[int, int] = (1, 1)
                  ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """End points ``p1`` (on C1) and ``p2`` (on C2) of the rulings ``v`` of ``patch``.

    Parameters
    ----------
    v : array_like of float
        Ruling parameters in [0, 1].
    patch : (int, int), default (1, 1)
        ``(σ_y, σ_z)``, one of :data:`PATCHES`.

    Returns
    -------
    p1, p2 : numpy.ndarray
        Each ``(*v.shape, 3)`` float64.

    Examples
    --------
    Every ruling has length √3:

    >>> import numpy as np
    >>> from covder.shapes.oloid import ruling_points
    >>> p1, p2 = ruling_points(np.array([0.0, 0.5, 1.0]))
    >>> np.round(np.linalg.norm(p2 - p1, axis=1), 12).tolist()
    [1.732050807569, 1.732050807569, 1.732050807569]
    """
    sy, sz = patch
    s, t = ruling_angles(v)
    z = np.zeros_like(s)
    p1 = np.stack([-0.5 + np.cos(s), sy * np.sin(s), z], axis=-1)
    p2 = np.stack([0.5 + np.cos(t), z, sz * np.sin(t)], axis=-1)
    return p1, p2


def _orient_outward(v: NDArray[np.float64], f: NDArray[np.int64]) -> NDArray[np.int64]:
    # the Oloid is convex and centred at the origin: a face is outward when its normal
    # points away from the origin
    p = v[f]
    n = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    flip = np.einsum("ij,ij->i", n, p.mean(axis=1)) < 0
    f = f.copy()
    f[flip] = f[flip][:, [0, 2, 1]]
    return f


def ruled_mesh(n_rulings: int = 120, n_along: int = 48) -> Mesh:
    """The exact ruled triangulation of the Oloid.

    Each patch is an ``n_rulings × n_along`` grid in ``(v, u)``, every quad between two
    neighbouring rulings split along its shorter diagonal, duplicate vertices on the
    shared rulings and arcs merged.

    Neighbouring rulings are coplanar to O(Δv²), so the angle defect at vertices off
    the creases is round-off small (measured ≤ 6e-9 for 40 × 30, ≤ 5e-12 for
    240 × 80), but the triangles near the four arc end points are needles (minimum
    angle 0.001°–0.1°). Use :func:`oloid` for computations.

    Parameters
    ----------
    n_rulings : int, default 120
        Rulings per patch (≥ 2).
    n_along : int, default 48
        Segments along each ruling (≥ 1).

    Returns
    -------
    Mesh
        Closed, outward, genus 0.

    Raises
    ------
    ValueError
        On fewer than 2 rulings or 1 segment.

    Examples
    --------
    >>> from covder.shapes.oloid import AREA, ruled_mesh
    >>> mesh = ruled_mesh(24, 8)
    >>> mesh.n_faces, round(mesh.total_area / AREA, 4)
    (1536, 0.9984)
    """
    if n_rulings < 2 or n_along < 1:
        raise ValueError(f"need n_rulings >= 2 and n_along >= 1; got {n_rulings}, {n_along}")
    v = np.linspace(0.0, 1.0, int(n_rulings) + 1)
    u = np.linspace(0.0, 1.0, int(n_along) + 1)
    pts, quads = [], []
    base = 0
    for patch in PATCHES:
        p1, p2 = ruling_points(v, patch)
        grid = (1 - u)[None, :, None] * p1[:, None] + u[None, :, None] * p2[:, None]
        pts.append(grid.reshape(-1, 3))
        idx = base + np.arange(grid.shape[0] * grid.shape[1]).reshape(grid.shape[:2])
        quads.append(np.stack([idx[:-1, :-1], idx[1:, :-1], idx[1:, 1:], idx[:-1, 1:]], -1)
                     .reshape(-1, 4))
        base += idx.size
    P = np.concatenate(pts)
    Q = np.concatenate(quads)
    # merge coincident vertices (shared rulings, arcs and the degenerate arc ends)
    from scipy.spatial import cKDTree  # here, not at the top: it loads scipy.special

    pairs = cKDTree(P).query_pairs(1e-9, output_type="ndarray")
    graph = coo_matrix((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])),
                       shape=(P.shape[0], P.shape[0]))
    _, label = connected_components(graph, directed=False)
    _, first = np.unique(label, return_index=True)
    P = P[first]  # one representative per class, in label order
    Q = label[Q]
    a, b, c, d = Q.T
    diag_ac = np.linalg.norm(P[a] - P[c], axis=1) < np.linalg.norm(P[b] - P[d], axis=1)
    t1 = np.where(diag_ac[:, None], np.stack([a, b, c], 1), np.stack([a, b, d], 1))
    t2 = np.where(diag_ac[:, None], np.stack([a, c, d], 1), np.stack([b, c, d], 1))
    F = np.concatenate([t1, t2])
    F = F[(F[:, 0] != F[:, 1]) & (F[:, 1] != F[:, 2]) & (F[:, 2] != F[:, 0])]
    used = np.zeros(P.shape[0], dtype=bool)
    used[F.ravel()] = True
    remap = np.cumsum(used) - 1
    return Mesh(P[used], _orient_outward(P[used], remap[F]))


def target_edge_length(level: int) -> float:
    """The mean edge length of the icosphere of ``level``.

    The Oloid and the unit sphere have the same area, so equal edge lengths give similar
    face counts: 1.2086 / 2^L to 0.2 % for L = 2..6 (measured 0.1507 / 0.0755 / 0.0378 at
    levels 3 / 4 / 5).

    Parameters
    ----------
    level : int
        The icosphere level.

    Returns
    -------
    float
        ``1.2086 / 2**level``.

    Examples
    --------
    >>> from covder.shapes.oloid import target_edge_length
    >>> target_edge_length(4)
    0.0755375
    """
    return 1.2086 / 2.0 ** int(level)


def oloid(level: int = 4, iterations: int = 10) -> Mesh:
    """A fine, regular triangulation of the Oloid.

    The exact ruled triangulation (:func:`ruled_mesh`, at about 2.5 times the target
    resolution) is remeshed by pymeshlab's isotropic explicit remeshing
    (:func:`covder.shapes.remeshed`, which reprojects onto it) at the target edge
    length :func:`target_edge_length` of ``level``. Measured at level 4 (h = 0.0755,
    about 4,600 faces) and at h = 0.04 (16,714 faces): minimum angle 13°–19°,
    a few per cent of the faces obtuse (so the bases use the barycentric dual), area
    low by 3e-4 relative, mean ``|angle defect|`` at vertices more than 2h from the creases
    3e-5 (the sphere at that edge length has 2.8e-3 per vertex).

    Parameters
    ----------
    level : int, default 4
        Resolution level, 1 to 6.
    iterations : int, default 10
        Remeshing iterations.

    Returns
    -------
    Mesh
        Closed, genus 0.

    Raises
    ------
    ValueError
        If ``level`` is outside 1..6.

    Examples
    --------
    >>> from covder.shapes import make
    >>> mesh = make("oloid", 1)
    >>> mesh.genus, mesh.n_faces > 100
    (0, True)
    """

    if not 1 <= int(level) <= 6:
        raise ValueError(f"oloid level must be in 1..6; got {level}")
    h = target_edge_length(level)
    n_rul = max(24, int(np.ceil(2.5 * (2 * np.pi / 3) / h)))
    n_along = max(12, int(np.ceil(2.5 * RULING_LENGTH / h)))
    return remeshed(ruled_mesh(n_rul, n_along), h, iterations=iterations)


# --------------------------------------------------------------------------- checks
def crease_distance(points: NDArray[np.float64]) -> NDArray[np.float64]:
    """Distance of points to the nearer crease arc.

    The arc of C1 with ``cos s <= 1/2`` or the arc of C2 with ``cos t >= -1/2``.

    Parameters
    ----------
    points : (n, 3) array_like of float
        The points.

    Returns
    -------
    numpy.ndarray
        (n,) float64.

    Examples
    --------
    >>> import numpy as np
    >>> from covder.shapes.oloid import crease_distance
    >>> np.round(crease_distance([[-1.5, 0.0, 0.0], [0.0, 0.0, 0.0]]), 6).tolist()
    [0.0, 0.866025]
    """
    x = np.asarray(points, dtype=np.float64)

    def arc(centre, normal_axis, other_axis, sign):
        # circle of radius 1 about `centre` in the plane normal to `normal_axis`; the
        # crease is the arc with sign * cos(angle) <= 1/2 (angle measured from +x)
        rel = x - centre
        r_in = np.hypot(rel[:, 0], rel[:, other_axis])
        cos_ang = rel[:, 0] / np.maximum(r_in, 1e-300)
        on_arc = sign * cos_ang <= 0.5
        d_circle = np.hypot(r_in - 1.0, rel[:, normal_axis])
        ends = []
        for sg in (1.0, -1.0):
            e = np.zeros(3)
            e[0], e[other_axis] = sign * 0.5, sg * np.sqrt(0.75)
            ends.append(np.linalg.norm(rel - e, axis=1))
        return np.where(on_arc, d_circle, np.minimum(*ends))

    d1 = arc(np.array([-0.5, 0.0, 0.0]), 2, 1, 1.0)  # C1: cos s <= 1/2
    d2 = arc(np.array([0.5, 0.0, 0.0]), 1, 2, -1.0)  # C2: cos t >= -1/2
    return np.minimum(d1, d2)


def developability(mesh: Mesh, margin: float = 2.0) -> dict[str, float]:
    """Angle-defect statistics of an Oloid mesh.

    At vertices farther than ``margin × mean edge length`` from the creases
    (``interior_*``, should be ≈ 0) and the total near the creases (≈ 4π), plus the area
    error.

    Parameters
    ----------
    mesh : Mesh
        A mesh of the Oloid.
    margin : float, default 2.0
        The distance from the creases, in mean edge lengths, that counts as interior.

    Returns
    -------
    dict of str to float
        ``interior_max_abs_defect``, ``interior_mean_abs_defect``, ``interior_vertices``,
        ``crease_total_defect``, ``total_defect``, ``area_relative_error``.

    Examples
    --------
    >>> from covder.shapes.oloid import developability, ruled_mesh
    >>> d = developability(ruled_mesh(24, 8))
    >>> d["interior_max_abs_defect"] < 1e-6, round(d["crease_total_defect"], 4)  # 4π
    (True, 12.5664)
    """
    d = angle_defects(mesh)
    far = crease_distance(mesh.vertices) > margin * mesh.mean_edge_length
    return {
        "interior_max_abs_defect": float(np.abs(d[far]).max()),
        "interior_mean_abs_defect": float(np.abs(d[far]).mean()),
        "interior_vertices": int(far.sum()),
        "crease_total_defect": float(d[~far].sum()),
        "total_defect": float(d.sum()),
        "area_relative_error": float(mesh.total_area / AREA - 1.0),
    }


# --------------------------------------------------------------------------- flattening
@dataclass(frozen=True)
class Development:
    """The isometric development of the Oloid on a fine grid of rulings.

    ``v`` (n,) ruling parameters; ``ends[k]`` (n, 2, 2): the developed end points
    ``(d1, d2)`` of the rulings of patch ``PATCHES[k]``, glued in order (patch k+1 is
    attached to patch k along their shared end ruling; patch 3 and patch 0 meet along
    the cut).

    Parameters
    ----------
    v : (n,) numpy.ndarray of float64
        Ruling parameters.
    ends : (4, n, 2, 2) numpy.ndarray of float64
        The developed ruling ends per patch.

    Examples
    --------
    >>> from covder.shapes.oloid import development
    >>> dev = development(201)
    >>> dev.v.shape, dev.ends.shape
    ((201,), (4, 201, 2, 2))
    """

    v: NDArray[np.float64]
    ends: NDArray[np.float64]


def _needle_angle(e: NDArray, d: NDArray) -> NDArray:
    """Row-wise angle between ``e`` and ``e + d`` (``d`` the short side of a triangle).

    ``atan2(|e × d|, e · (e + d))``: the strips' triangles are needles (sides √3, √3 and
    O(1/n), at the arc ends nearly collinear), where the law of cosines keeps only half
    the digits (an error of 4e-8 in the 4001-ruling development); the cross product with
    the short side keeps them (1e-13)."""
    return np.arctan2(np.linalg.norm(np.cross(e, d), axis=1),
                      np.einsum("ij,ij->i", e, e + d))


def _develop_patch(v: NDArray[np.float64]) -> NDArray[np.float64]:
    """(n, 2, 2) developed ruling ends of patch (+, +), orientation preserving (the
    outward normal maps to +z), ruling v = 0 on the positive x axis from the origin.

    The strip between rulings i and i+1 is the triangles ``(a, b, a1)`` and
    ``(a1, b, b1)`` (``a = p1_i``, ``b = p2_i``, ``a1 = p1_{i+1}``, ``b1 = p2_{i+1}``),
    unfolded in order: the developed ruling i+1 turns from ruling i by the angle at
    ``a1`` of the second triangle less the angle at ``b`` of the first, each signed by its
    triangle's orientation seen from outside, so the rulings' directions are a cumulative
    sum and ``d1_{i+1} = d2_i - |a1 - b| (cos φ_i, sin φ_i)`` with φ_i the direction of
    the shared side ``a1 -> b``."""
    p1, p2 = ruling_points(v, (1, 1))
    a, b, a1, b1 = p1[:-1], p2[:-1], p1[1:], p2[1:]

    def side(x, y, z):
        # +1 where (x, y, z) is counter-clockwise seen from outside (the Oloid is convex
        # about the origin)
        nrm = np.cross(y - x, z - x)
        sg = np.sign(np.einsum("ij,ij->i", nrm, (x + y + z) / 3.0))
        return np.where(sg == 0, 1.0, sg)

    beta = _needle_angle(a - b, a1 - a) * side(a, b, a1)  # at b, from b -> a to b -> a1
    alpha = _needle_angle(b - a1, b1 - b) * side(a1, b, b1)  # at a1, a1 -> b to a1 -> b1
    theta = np.concatenate([[0.0], np.cumsum(alpha - beta)])  # ruling directions
    phi = theta[:-1] - beta  # directions of a1 -> b
    ruling = np.linalg.norm(p2 - p1, axis=1)
    diagonal = np.linalg.norm(a1 - b, axis=1)
    step = (ruling[:-1, None] * np.stack([np.cos(theta[:-1]), np.sin(theta[:-1])], axis=1)
            - diagonal[:, None] * np.stack([np.cos(phi), np.sin(phi)], axis=1))
    d1 = np.concatenate([np.zeros((1, 2)), np.cumsum(step, axis=0)])
    d2 = d1 + ruling[:, None] * np.stack([np.cos(theta), np.sin(theta)], axis=1)
    return np.stack([d1, d2], axis=1)


def _rigid(src: NDArray, dst: NDArray) -> tuple[NDArray, NDArray]:
    """Rotation R (2x2, det +1) and translation t with R src_i + t = dst_i (two points)."""
    a = src[1] - src[0]
    b = dst[1] - dst[0]
    ang = np.arctan2(b[1], b[0]) - np.arctan2(a[1], a[0])
    R = np.array([[np.cos(ang), -np.sin(ang)], [np.sin(ang), np.cos(ang)]])
    return R, dst[0] - R @ src[0]


def development(n: int = 4001) -> Development:
    """Develop the four patches (strip by strip, ``n`` rulings each) and glue them.

    Mirrored patches (an odd number of reflections of patch (+, +)) develop to the
    mirror image of its development, so orientation is preserved throughout.

    Parameters
    ----------
    n : int, default 4001
        Rulings per patch.

    Returns
    -------
    Development
        The glued development.

    Examples
    --------
    Developed rulings keep their length √3:

    >>> import numpy as np
    >>> from covder.shapes.oloid import development
    >>> dev = development(201)
    >>> d = np.linalg.norm(dev.ends[:, :, 1] - dev.ends[:, :, 0], axis=-1)
    >>> bool(np.allclose(d, np.sqrt(3)))
    True
    """
    v = np.linspace(0.0, 1.0, int(n))
    base = _develop_patch(v)
    ends = np.empty((4, v.size, 2, 2))
    ends[0] = base
    for k in range(1, 4):
        sy, sz = PATCHES[k]
        e = base.copy()
        if sy * sz < 0:
            e[..., 1] *= -1.0
        # the ruling shared with the previous patch: v = 1 after patches 0 and 2, v = 0
        # after patch 1
        shared = -1 if k in (1, 3) else 0
        R, t = _rigid(e[shared], ends[k - 1][shared])
        ends[k] = e @ R.T + t
    return Development(v, ends)


#: index in PATCHES of the patch ``(sign y, sign z)``, looked up as ``[y >= 0, z >= 0]``
_PATCH_OF_SIGNS = np.array([[2, 1], [3, 0]], dtype=np.int64)
#: ``d(s + t) / dv``
_DSUM = 4.0 * np.pi / 3.0


#: the largest Gauss–Newton step in v and in u: the initial guess is within ~1e-6, and
#: near the arc ends, where the rulings fan out and the 2 x 2 system is nearly singular,
#: an uncapped step could leave for another ruling ~1 away
_MAX_STEP = 0.01


@lru_cache(maxsize=2)
def _rulings(n: int) -> tuple[NDArray, NDArray, NDArray, NDArray, NDArray]:
    """``n`` rulings of patch (+, +), evenly spaced in v: ``v``, ``t``, ``p1``, the ruling
    vectors ``p2 - p1`` and the unit tangents ``w`` normal to them, towards increasing
    v (the tangent plane is constant along a ruling). Built once (a job develops the
    mesh and then each field's flow lines)."""
    v = np.linspace(0.0, 1.0, n)
    s, t = ruling_angles(v)
    cs, ss, ct, st = np.cos(s), np.sin(s), np.cos(t), np.sin(t)
    ds = _DSUM * st * (1.0 - cs) / (st * (1.0 - cs) + ss * (1.0 + ct))
    dt = _DSUM - ds
    z = np.zeros_like(s)
    p1 = np.stack([-0.5 + cs, ss, z], axis=1)
    r = np.stack([0.5 + ct, z, st], axis=1) - p1
    # ∂X/∂v at the ruling's midpoint (p1' vanishes at v = 0, p2' at v = 1, never both)
    w = np.stack([-ss * ds - st * dt, cs * ds, ct * dt], axis=1)
    rh = r / np.linalg.norm(r, axis=1, keepdims=True)
    w -= np.einsum("ij,ij->i", w, rh)[:, None] * rh
    return v, t, p1, r, w / np.linalg.norm(w, axis=1, keepdims=True)


def _initial_guess(q: NDArray[np.float64], n: int = 801
                   ) -> tuple[NDArray, NDArray, NDArray]:
    """``(v, u, t)`` near the foot of points ``q`` near patch (+, +).

    The foot of q is on the ruling whose normal plane (spanned by the ruling and the
    surface normal) contains q: ``f(v) = (q - p1(v)) · w(v)`` decreases through 0 there
    (the rulings sweep the patch). Bisection over the sign of f on :func:`_rulings`'
    table, then linear interpolation of f (v to O(Δv²)) and projection on the
    interpolated ruling for u."""
    vg, tg, p1, r, w = _rulings(n)
    lo = np.zeros(q.shape[0], dtype=np.intp)
    hi = np.full(q.shape[0], n - 1, dtype=np.intp)
    for _ in range(int(np.ceil(np.log2(n - 1)))):
        mid = (lo + hi) // 2
        ahead = np.einsum("ij,ij->i", q - p1[mid], w[mid]) >= 0
        lo = np.where(ahead, mid, lo)
        hi = np.where(ahead, hi, mid)
    f0 = np.einsum("ij,ij->i", q - p1[lo], w[lo])
    f1 = np.einsum("ij,ij->i", q - p1[hi], w[hi])
    den = f0 - f1
    lam = np.clip(np.divide(f0, den, out=np.zeros_like(f0), where=den != 0), 0.0, 1.0)
    a = p1[lo] + lam[:, None] * (p1[hi] - p1[lo])
    b = r[lo] + lam[:, None] * (r[hi] - r[lo])
    u = np.clip(np.einsum("ij,ij->i", q - a, b) / np.einsum("ij,ij->i", b, b), 0.0, 1.0)
    return vg[lo] + lam * (vg[hi] - vg[lo]), u, tg[lo] + lam * (tg[hi] - tg[lo])


def _gauss_newton_step(q: NDArray, v: NDArray, u: NDArray, t: NDArray
                       ) -> tuple[NDArray, NDArray, NDArray]:
    """One Gauss–Newton step of ``min |X(v, u) - q|`` on patch (+, +) (clipped to the
    unit square): the new ``(v, u)`` and the predicted ``t`` of the new ``v``.

    ``t`` is a first-order guess of the ruling angle of ``v``, made exact by two Newton
    steps on the ruling condition; the steps are capped at ``_MAX_STEP``. The Jacobian
    is analytic: ``∂X/∂u = p2 - p1`` and ``∂X/∂v = (1 - u) p1'(s) s'(v) + u p2'(t) t'(v)``
    with ``s' + t' = 4π/3`` and ``s' / t' = -h_t / h_s`` from the implicit
    ``h(s, t) = cos t (1 - cos s) - cos s = 0``; the denominator
    ``sin t (1 - cos s) + sin s (1 + cos t)`` is ≥ √3 on the patch (its value on both
    end rulings)."""
    target = np.pi / 3 + _DSUM * v
    t = np.clip(_newton_t(target, t, 2), 0.0, 2 * np.pi / 3)
    s = target - t
    cs, ss, ct, st = np.cos(s), np.sin(s), np.cos(t), np.sin(t)
    ds = _DSUM * st * (1.0 - cs) / (st * (1.0 - cs) + ss * (1.0 + ct))
    dt = _DSUM - ds
    a = np.stack([-0.5 + cs, ss, np.zeros_like(s)], axis=1)
    Ju = np.stack([0.5 + ct, np.zeros_like(s), st], axis=1) - a
    r = a + u[:, None] * Ju - q
    w = 1.0 - u
    Jv = np.stack([-w * ss * ds - u * st * dt, w * cs * ds, u * ct * dt], axis=1)
    # 2x2 normal equations per point; a singular one (Jv = 0 at the arc ends) moves u only
    A11 = np.einsum("ij,ij->i", Jv, Jv)
    A12 = np.einsum("ij,ij->i", Jv, Ju)
    A22 = np.einsum("ij,ij->i", Ju, Ju)
    g1 = np.einsum("ij,ij->i", Jv, r)
    g2 = np.einsum("ij,ij->i", Ju, r)
    det = A11 * A22 - A12**2
    ok = det > 1e-14 * (A11 * A22 + 1e-300)
    dv = np.where(ok, (A22 * g1 - A12 * g2) / np.where(ok, det, 1), 0.0)
    du = np.where(ok, (A11 * g2 - A12 * g1) / np.where(ok, det, 1), g2 / A22)
    v_new = np.clip(v - np.clip(dv, -_MAX_STEP, _MAX_STEP), 0, 1)
    u_new = np.clip(u - np.clip(du, -_MAX_STEP, _MAX_STEP), 0, 1)
    return v_new, u_new, t + dt * (v_new - v)


def _locate(points: NDArray[np.float64], n_v: int = 801, tol: float = 1e-14,
            max_steps: int = 40
            ) -> tuple[NDArray[np.int64], NDArray[np.float64], NDArray[np.float64]]:
    """Patch index, ruling parameter v and position u along the ruling of points on (or
    within O(h²) of) the Oloid: :func:`_initial_guess` on patch (+, +) after mirroring
    into it, refined by Gauss–Newton on (v, u).

    Each point iterates until its step in both v and u is at most ``tol`` (most take
    three steps; the ill-conditioned ones near the arc ends, where the rulings fan out,
    up to about twenty) or ``max_steps``; the result is the nearest point to round-off
    (checked against an extended-precision solve)."""
    x = np.asarray(points, dtype=np.float64)
    patch = _PATCH_OF_SIGNS[(x[:, 1] >= 0).astype(np.intp), (x[:, 2] >= 0).astype(np.intp)]
    q = np.stack([x[:, 0], np.abs(x[:, 1]), np.abs(x[:, 2])], axis=1)
    v, u, t = _initial_guess(q, n_v)
    active = np.arange(v.size)
    for _ in range(max_steps):
        va, ua = v[active], u[active]
        vn, un, tn = _gauss_newton_step(q[active], va, ua, t[active])
        v[active], u[active], t[active] = vn, un, tn
        active = active[(np.abs(vn - va) > tol) | (np.abs(un - ua) > tol)]
        if not active.size:
            break
    return patch, v, u


def develop(points: NDArray[np.float64], dev: Development | None = None
            ) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """Flatten points (n, 3) on the Oloid isometrically: ``(uv (n, 2), patch (n,))``.

    A point on ruling v of patch k at fraction u maps to
    ``(1 - u) d1_k(v) + u d2_k(v)`` (developed rulings are straight, developed strips
    planar). Distances along the surface inside one patch, and across the shared
    rulings, are preserved to the grid resolution; the creases and the cut (patch 3 to
    patch 0) open up. Points are located on the ruling whose normal plane holds them
    (a search over 801 rulings), then by Gauss–Newton to round-off, so mesh vertices
    that the remeshing moved off the surface by O(h²) are mapped to their nearest
    surface point.

    Parameters
    ----------
    points : (n, 3) numpy.ndarray of float64
        Points on (or within O(h²) of) the Oloid.
    dev : Development, optional
        The development to use (default: :func:`development`).

    Returns
    -------
    uv : numpy.ndarray
        (n, 2) float64 developed positions.
    patch : numpy.ndarray
        (n,) int64, the index in :data:`PATCHES` of each point's patch.

    Examples
    --------
    Two points on one ruling keep their distance:

    >>> import numpy as np
    >>> from covder.shapes.oloid import develop, development, ruling_points
    >>> p1, p2 = ruling_points(np.array([0.3]))
    >>> pts = np.vstack([0.7 * p1 + 0.3 * p2, 0.2 * p1 + 0.8 * p2])
    >>> uv, patch = develop(pts, development(201))
    >>> round(float(np.linalg.norm(uv[0] - uv[1])), 6), patch.tolist()
    (0.866025, [0, 0])
    """
    dev = development() if dev is None else dev
    patch, v, u = _locate(points)
    out = np.empty((patch.size, 2))
    for k in range(4):
        sel = patch == k
        d1 = np.stack([np.interp(v[sel], dev.v, dev.ends[k][:, 0, c]) for c in range(2)], 1)
        d2 = np.stack([np.interp(v[sel], dev.v, dev.ends[k][:, 1, c]) for c in range(2)], 1)
        out[sel] = (1 - u[sel])[:, None] * d1 + u[sel][:, None] * d2
    return out, patch


def ruling_field(mesh: Mesh) -> NDArray[np.float64]:
    """(m, 3) the unit direction of the ruling through each face's barycenter, on the face.

    From C1 to C2, projected onto the face: a geodesic field of the smooth Oloid (its
    flow lines are the straight rulings), the reference for flow-line straightness.

    Parameters
    ----------
    mesh : Mesh
        A mesh of the Oloid.

    Returns
    -------
    numpy.ndarray
        (m, 3) float64 unit vectors tangent to the faces.

    Examples
    --------
    >>> import numpy as np
    >>> from covder.shapes.oloid import ruled_mesh, ruling_field
    >>> mesh = ruled_mesh(12, 4)
    >>> R = ruling_field(mesh)
    >>> R.shape, bool(np.allclose(np.linalg.norm(R, axis=1), 1.0))
    ((384, 3), True)
    """
    patch, v, _ = _locate(mesh.barycenters)
    d = np.empty((patch.size, 3))
    for k in range(4):
        sel = patch == k
        p1, p2 = ruling_points(v[sel], PATCHES[k])
        d[sel] = p2 - p1
    d = mesh.project_to_faces(d)
    return d / np.linalg.norm(d, axis=1, keepdims=True)
