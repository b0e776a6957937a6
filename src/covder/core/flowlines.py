"""Flow lines of piecewise-constant face vector fields.

Inside face f the field is the constant vector ``X_f``, so a flow line is a straight
segment along it; where the segment meets an edge the line continues in the
neighbouring face with that face's vector. Everything is done exactly in
barycentric coordinates: with ``g_k = ⟨∇λ_k, X_f⟩`` the coordinate ``λ_k`` moves
linearly in time, the exit edge is the one opposite the corner k whose coordinate
reaches zero first (``t_k = λ_k / -g_k`` over ``g_k < 0``), and the crossing point
is written with that coordinate set to exactly 0 — so every crossing point lies on
its edge and every point on its face's plane to round-off. The barycentric
coordinates of the two shared vertices carry over to the neighbour unchanged.

A line stops at:

``"boundary"``
    an edge with one face;
``"singular"``
    a face with ``|X| <= min_norm`` (a zero of the field);
``"sink"``
    a crossing into a face whose vector points back into the shared edge (the two
    faces push against each other: a discrete sink line);
``"vertex"``
    repeated zero-length hops around a vertex;
``"closed"``
    (``stop_on_return=True``) the line re-enters its seed face after leaving it
    through at least two other faces;
``"length"``, ``"time"``, ``"steps"``
    the limits.

The tracer advances all lines together (numpy over lines), so a few hundred lines
of a few hundred steps take a fraction of a second on 20k faces.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from covder.core.dec import barycentric_gradients
from covder.core.mesh import Mesh

__all__ = ["FlowLines", "trace", "trace_both_ways", "seed_faces", "seed_points",
           "barycentric_coordinates", "join_polylines", "STOP_REASONS"]

STOP_REASONS = ("boundary", "singular", "sink", "vertex", "closed", "length", "time", "steps")

#: consecutive zero-length hops (through a vertex) after which a line stops
_MAX_ZERO_HOPS = 12


@dataclass
class FlowLines:
    """Traced flow lines (what :func:`trace` returns); ``len()`` is the number of lines.

    Attributes
    ----------
    lines : list of (n_i, 3) float64
        The polylines: the seed, then one point per step (edge crossings and, when
        ``step_length`` caps a step, points inside faces).
    faces : list of (n_i - 1,) int64
        The face of each segment (``faces[i][j]`` holds ``lines[i][j:j+2]``).
    times : list of (n_i,) float64
        Flow time at each point (length / ``|X|`` summed over the segments); negative
        when traced backwards.
    lengths : list of (n_i,) float64
        Arc length at each point.
    stops : list of str
        Why each line stopped (one of :data:`STOP_REASONS`).
    seed_faces : (s,) int64
        The face each line started in.

    Parameters
    ----------
    lines, faces, times, lengths, stops, seed_faces
        The attributes above.

    Examples
    --------
    >>> import numpy as np
    >>> from covder.core.flowlines import trace
    >>> from covder.shapes import disk
    >>> mesh = disk(2)  # the flat unit disk, 64 faces
    >>> X = np.tile([1.0, 0.0, 0.0], (mesh.n_faces, 1))  # constant: straight lines
    >>> lines = trace(mesh, X, [40])  # from the barycenter (0.083, 0.083, 0) of face 40
    >>> len(lines), lines.stops
    (1, ['boundary'])
    >>> lines.lines[0].shape, round(float(lines.lengths[0][-1]), 4)
    ((8, 3), 0.9001)
    """

    lines: list[NDArray[np.float64]]
    faces: list[NDArray[np.int64]]
    times: list[NDArray[np.float64]]
    lengths: list[NDArray[np.float64]]
    stops: list[str] = field(default_factory=list)
    seed_faces: NDArray[np.int64] = field(default_factory=lambda: np.zeros(0, np.int64))

    def __len__(self) -> int:
        return len(self.lines)

    def point_faces(self, i: int) -> NDArray[np.int64]:
        """A face holding each point of line ``i``: ``[f_0, f_0, f_1, ..., f_{n-2}]``.

        The face a point was reached in; the seed's face for the seed.

        Parameters
        ----------
        i : int
            The line.

        Returns
        -------
        numpy.ndarray
            (n_i,) int64.

        Examples
        --------
        >>> import numpy as np
        >>> from covder.core.flowlines import trace
        >>> from covder.shapes import disk
        >>> mesh = disk(2)  # the flat unit disk, 64 faces
        >>> X = np.tile([1.0, 0.0, 0.0], (mesh.n_faces, 1))  # constant: straight lines
        >>> lines = trace(mesh, X, [40])  # from the barycenter (0.083, 0.083, 0) of face 40
        >>> lines.point_faces(0).tolist()
        [40, 40, 56, 8, 28, 32, 48, 0]
        """
        f = self.faces[i]
        if f.size == 0:
            return np.full(len(self.lines[i]), self.seed_faces[i], dtype=np.int64)
        return np.concatenate([f[:1], f])

    def joined(self, min_points: int = 2) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
        """All lines with at least ``min_points`` points in one NaN-separated array.

        The storage format of the experiments' plotting arrays (:func:`join_polylines`).

        Parameters
        ----------
        min_points : int, default 2
            Shorter lines are left out.

        Returns
        -------
        points : numpy.ndarray
            (n, 3) float64, the lines one after the other, NaN rows between them.
        faces : numpy.ndarray
            (n,) int64, the face of each point, -1 on the separators.

        Examples
        --------
        >>> import numpy as np
        >>> from covder.core.flowlines import trace
        >>> from covder.shapes import disk
        >>> mesh = disk(2)  # the flat unit disk, 64 faces
        >>> X = np.tile([1.0, 0.0, 0.0], (mesh.n_faces, 1))  # constant: straight lines
        >>> lines = trace(mesh, X, [40])  # from the barycenter (0.083, 0.083, 0) of face 40
        >>> two = trace(mesh, X, [40, 0])
        >>> points, faces = two.joined()
        >>> points.shape, int(np.isnan(points[:, 0]).sum()), int((faces == -1).sum())
        ((11, 3), 1, 1)
        """
        return join_polylines([(p, self.point_faces(i)) for i, p in enumerate(self.lines)
                               if len(p) >= min_points])

    def sample(self, i: int, times: NDArray[np.float64]
               ) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
        """Points of line ``i`` at flow times ``times``, ready to seed :func:`trace`.

        Within the traced range; the position is linear in time inside each segment.

        Parameters
        ----------
        i : int
            The line.
        times : (s,) array_like of float
            Flow times in the line's range (negative for a backward line).

        Returns
        -------
        faces : numpy.ndarray
            (s,) int64, the face of each point.
        points : numpy.ndarray
            (s, 3) float64.

        Raises
        ------
        ValueError
            If a time lies outside the traced range.

        Examples
        --------
        >>> import numpy as np
        >>> from covder.core.flowlines import trace
        >>> from covder.shapes import disk
        >>> mesh = disk(2)  # the flat unit disk, 64 faces
        >>> X = np.tile([1.0, 0.0, 0.0], (mesh.n_faces, 1))  # constant: straight lines
        >>> lines = trace(mesh, X, [40])  # from the barycenter (0.083, 0.083, 0) of face 40
        >>> faces, points = lines.sample(0, [0.0, 0.25])  # |X| = 1: time is length
        >>> faces.tolist(), np.round(points[:, 0], 4).tolist()
        ([40, 8], [0.0833, 0.3333])
        """
        tt = self.times[i]
        s = np.asarray(times, dtype=np.float64)
        sgn = 1.0 if tt[-1] >= tt[0] else -1.0
        u = sgn * tt
        q = sgn * s
        if q.size and (q.min() < u[0] - 1e-12 or q.max() > u[-1] + 1e-12):
            raise ValueError(f"times outside the traced range [{tt[0]:.4g}, {tt[-1]:.4g}]")
        if tt.size < 2:
            return (np.full(s.size, -1, dtype=np.int64), np.repeat(self.lines[i], s.size, 0))
        j = np.clip(np.searchsorted(u, q, side="right") - 1, 0, tt.size - 2)
        dt = u[j + 1] - u[j]
        w = np.where(dt > 0, (q - u[j]) / np.where(dt > 0, dt, 1.0), 0.0)
        w = np.clip(w, 0.0, 1.0)[:, None]
        p = self.lines[i]
        return self.faces[i][j], (1 - w) * p[j] + w * p[j + 1]


def join_polylines(parts: Sequence[tuple[NDArray, NDArray]]
                   ) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """Join ``(points, faces)`` pairs into one NaN-separated array and its faces.

    Parameters
    ----------
    parts : sequence of (points, faces)
        Each polyline's (n_i, 3) points and (n_i,) faces.

    Returns
    -------
    points : numpy.ndarray
        (n, 3) float64, NaN rows between the parts (none after the last).
    faces : numpy.ndarray
        (n,) int64, -1 on the separators.

    Examples
    --------
    >>> import numpy as np
    >>> from covder.core.flowlines import join_polylines
    >>> points, faces = join_polylines([(np.zeros((2, 3)), [0, 0]), (np.ones((3, 3)), [1, 1, 1])])
    >>> points.shape, faces.tolist()
    ((6, 3), [0, 0, -1, 1, 1, 1])
    """
    if not parts:
        return np.zeros((0, 3)), np.zeros(0, dtype=np.int64)
    pts, fcs = [], []
    for p, f in parts:
        pts += [np.asarray(p, dtype=np.float64), np.full((1, 3), np.nan)]
        fcs += [np.asarray(f, dtype=np.int64), np.array([-1])]
    return np.concatenate(pts[:-1]), np.concatenate(fcs[:-1])


def barycentric_coordinates(mesh: Mesh, faces: NDArray[np.int64],
                            points: NDArray[np.float64]) -> NDArray[np.float64]:
    """(s, 3) barycentric coordinates of points in the given faces.

    After orthogonal projection onto each face's plane; they sum to one.

    Parameters
    ----------
    mesh : Mesh
        The triangle mesh.
    faces : (s,) numpy.ndarray of int64
        One face per point.
    points : (s, 3) numpy.ndarray of float64
        The points.

    Returns
    -------
    numpy.ndarray
        (s, 3) float64, the coordinates of each point for its face's corners.

    Examples
    --------
    >>> import numpy as np
    >>> from covder.core.flowlines import barycentric_coordinates
    >>> from covder.shapes import icosphere
    >>> mesh = icosphere(1)
    >>> f = np.array([0, 1])
    >>> lam = barycentric_coordinates(mesh, f, mesh.vertices[mesh.faces[f, 0]])
    >>> np.round(lam, 12).tolist()  # a face's first corner
    [[1.0, 0.0, 0.0], [1.0, 0.0, 0.0]]
    """
    g = barycentric_gradients(mesh)[faces]  # (s, k, 3)
    d = points - mesh.barycenters[faces]
    return 1.0 / 3.0 + np.einsum("skc,sc->sk", g, d)


def seed_faces(mesh: Mesh, count: int, rng: np.random.Generator | int | None = None
               ) -> NDArray[np.int64]:
    """``count`` face indices drawn with probability proportional to area, with replacement.

    Uniform on the surface.

    Parameters
    ----------
    mesh : Mesh
        The triangle mesh.
    count : int
        How many faces (≥ 0).
    rng : numpy.random.Generator or int, optional
        A generator or a seed (None: fresh entropy).

    Returns
    -------
    numpy.ndarray
        (count,) int64 face indices.

    Raises
    ------
    ValueError
        If ``count`` is negative.

    Examples
    --------
    >>> from covder.core.flowlines import seed_faces
    >>> from covder.shapes import icosphere
    >>> seed_faces(icosphere(2), 4, rng=0).tolist()
    [203, 85, 12, 4]
    """
    if int(count) < 0:
        raise ValueError(f"count must be non-negative; got {count}")
    rng = np.random.default_rng(rng)
    p = mesh.face_areas / mesh.total_area
    return rng.choice(mesh.n_faces, size=int(count), p=p)


def seed_points(mesh: Mesh, count: int, rng: np.random.Generator | int | None = None
                ) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
    """``count`` points uniform on the surface (area-weighted faces, uniform points inside each).

    Parameters
    ----------
    mesh : Mesh
        The triangle mesh.
    count : int
        How many points (≥ 0).
    rng : numpy.random.Generator or int, optional
        A generator or a seed (None: fresh entropy).

    Returns
    -------
    faces : numpy.ndarray
        (count,) int64.
    points : numpy.ndarray
        (count, 3) float64, each on its face.

    Examples
    --------
    >>> from covder.core.flowlines import barycentric_coordinates, seed_points
    >>> from covder.shapes import icosphere
    >>> mesh = icosphere(2)
    >>> faces, points = seed_points(mesh, 3, rng=0)
    >>> points.shape, bool((barycentric_coordinates(mesh, faces, points) >= 0).all())
    ((3, 3), True)
    """
    rng = np.random.default_rng(rng)
    f = seed_faces(mesh, count, rng)
    r1, r2 = rng.random(int(count)), rng.random(int(count))
    s = np.sqrt(r1)
    lam = np.stack([1 - s, s * (1 - r2), s * r2], axis=1)
    return f, np.einsum("sk,skc->sc", lam, mesh.vertices[mesh.faces[f]])


def _parse_seeds(mesh: Mesh, seeds) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
    """Seeds -> (faces, barycentric coordinates)."""
    if isinstance(seeds, tuple) and len(seeds) == 2 and np.ndim(seeds[1]) == 2:
        f = np.asarray(seeds[0])
        pts = np.asarray(seeds[1], dtype=np.float64)
        if f.ndim != 1 or pts.shape != (f.size, 3):
            raise ValueError(f"(faces, points) seeds need shapes (s,) and (s, 3); got "
                             f"{f.shape} and {pts.shape}")
    else:
        f = np.atleast_1d(np.asarray(seeds))
        pts = None
        if f.ndim != 1:
            raise ValueError(f"seeds must be face indices (s,) or a (faces, points) pair; "
                             f"got an array of shape {f.shape}")
    if f.size and not np.issubdtype(f.dtype, np.integer):
        raise ValueError(f"seed faces must be integers; got dtype {f.dtype}")
    f = f.astype(np.int64)
    bad = np.flatnonzero((f < 0) | (f >= mesh.n_faces))
    if bad.size:
        raise ValueError(f"seed faces out of range 0..{mesh.n_faces - 1}: seeds {bad[:5].tolist()}")
    if pts is None:
        return f, np.full((f.size, 3), 1.0 / 3.0)
    lam = barycentric_coordinates(mesh, f, pts)
    off = np.abs(np.einsum("sc,sc->s", pts - mesh.barycenters[f], mesh.face_normals[f]))
    scale = mesh.mean_edge_length
    bad = np.flatnonzero((lam.min(axis=1) < -1e-6) | (off > 1e-6 * scale))
    if bad.size:
        i = bad[0]
        raise ValueError(f"seed point {i} is not on its face {f[i]} (barycentric "
                         f"{np.round(lam[i], 6).tolist()}, distance to the plane {off[i]:.2g})")
    lam = np.clip(lam, 0.0, None)
    return f, lam / lam.sum(axis=1, keepdims=True)


def trace(
    mesh: Mesh,
    X: NDArray[np.float64],
    seeds: NDArray[np.int64] | Sequence[int] | tuple[NDArray, NDArray],
    step_length: float | None = None,
    max_steps: int = 200,
    *,
    max_length: float = np.inf,
    max_time: float = np.inf,
    direction: float = 1.0,
    min_norm: float | None = None,
    stop_on_return: bool = False,
) -> FlowLines:
    """Flow lines of the piecewise-constant face field ``X`` from ``seeds``.

    Exact in barycentric coordinates (module docstring): every crossing point lies on
    its edge; a line stops at a boundary, a zero of the field, a sink, a vertex it
    cannot leave, its seed face (``stop_on_return``) or a limit.

    Parameters
    ----------
    mesh : Mesh
        The triangle mesh (open or closed).
    X : (m, 3) numpy.ndarray of float64
        Face field tangent to the faces (checked).
    seeds : (s,) int, or (faces (s,), points (s, 3))
        Face indices (the lines start at their barycenters), or a pair of faces and
        points on those faces.
    step_length : float, optional
        Cap on one segment's length (adds points inside large faces, e.g. for even
        sampling); None: one segment per face crossed.
    max_steps : int, default 200
        Maximum number of segments per line.
    max_length, max_time : float, default inf
        Stop after this arc length / flow time (the last segment is cut to fit).
    direction : {1, -1}
        Trace along X or against it (backward in time).
    min_norm : float, optional
        Faces with ``|X| <= min_norm`` are singular; default ``1e-6 max |X|``.
    stop_on_return : bool, default False
        Stop a line that re-enters its seed face (closed flow lines).

    Returns
    -------
    FlowLines
        With ``lines`` (n_i, 3), ``faces`` (n_i - 1,), ``times``, ``lengths``, ``stops``.

    Raises
    ------
    ValueError
        On a field that is not a tangent face field, bad seeds (out of range, points off
        their faces), a direction other than ±1, or non-positive limits.

    Examples
    --------
    >>> import numpy as np
    >>> from covder.core.flowlines import trace
    >>> from covder.shapes import disk
    >>> mesh = disk(2)  # the flat unit disk, 64 faces
    >>> X = np.tile([1.0, 0.0, 0.0], (mesh.n_faces, 1))  # constant: straight lines
    >>> lines = trace(mesh, X, [40])  # from the barycenter (0.083, 0.083, 0) of face 40
    >>> lines.stops, np.round(lines.lines[0][-1], 4).tolist()
    (['boundary'], [0.9834, 0.0833, 0.0])
    >>> bool(np.allclose(lines.lines[0][:, 1], 1 / 12))  # a straight line along x
    True
    >>> trace(mesh, X, [40], max_length=0.25).stops
    ['length']
    """
    X = mesh.check_face_field(X, "X")
    if direction not in (1, -1, 1.0, -1.0):
        raise ValueError(f"direction must be +1 or -1; got {direction!r}")
    if step_length is not None and not step_length > 0:
        raise ValueError(f"step_length must be positive or None; got {step_length}")
    if int(max_steps) < 0:
        raise ValueError(f"max_steps must be non-negative; got {max_steps}")
    if not (max_length > 0 and max_time > 0):
        raise ValueError(f"max_length and max_time must be positive; got {max_length}, "
                         f"{max_time}")
    f0, lam0 = _parse_seeds(mesh, seeds)
    Xd = float(direction) * X
    speed = np.linalg.norm(Xd, axis=1)
    ctx = _Field(mesh, np.einsum("fkc,fc->fk", barycentric_gradients(mesh), Xd), speed,
                 1e-6 * float(speed.max()) if min_norm is None else float(min_norm),
                 float(direction), np.inf if step_length is None else float(step_length),
                 float(max_length), float(max_time), bool(stop_on_return), f0)
    st = _Lines.start(ctx, lam0, int(max_steps))
    for _ in range(int(max_steps)):
        idx = np.flatnonzero(st.active)
        if idx.size == 0:
            break
        _step(ctx, st, idx)
    st.stop[st.active] = "steps"
    return st.result(f0)


@dataclass
class _Field:
    """What :func:`trace` keeps fixed: the mesh, the field's barycentric rates
    ``dλ_k/dt`` (m, 3) and speeds (m,) in the traced direction, and the limits."""

    mesh: Mesh
    rates: NDArray[np.float64]
    speed: NDArray[np.float64]
    min_norm: float
    direction: float
    cap: float
    max_length: float
    max_time: float
    stop_on_return: bool
    seeds: NDArray[np.int64]

    def __post_init__(self) -> None:
        F = self.mesh.faces
        order = np.argsort(F.ravel(), kind="stable")
        self.vf_idx = order // 3  # faces around each vertex, grouped by vertex
        self.vf_ptr = np.searchsorted(F.ravel()[order], np.arange(self.mesh.n_vertices + 1))


@dataclass
class _Lines:
    """The lines being traced, advanced together (numpy over lines)."""

    pts: NDArray[np.float64]  # (s, max_steps + 1, 3)
    tim: NDArray[np.float64]
    lng: NDArray[np.float64]
    fcs: NDArray[np.int64]  # (s, max_steps)
    n: NDArray[np.int64]  # segments so far
    stop: NDArray
    face: NDArray[np.int64]
    lam: NDArray[np.float64]
    zero_hops: NDArray[np.int64]
    left_seed: NDArray[np.int64]  # faces entered since the seed face
    active: NDArray[np.bool_]

    @classmethod
    def start(cls, ctx: _Field, lam0: NDArray[np.float64], max_steps: int) -> _Lines:
        s = ctx.seeds.size
        mesh = ctx.mesh
        st = cls(np.zeros((s, max_steps + 1, 3)), np.zeros((s, max_steps + 1)),
                 np.zeros((s, max_steps + 1)), np.zeros((s, max_steps), dtype=np.int64),
                 np.zeros(s, dtype=np.int64), np.full(s, "", dtype=object), ctx.seeds.copy(),
                 lam0.copy(), np.zeros(s, dtype=np.int64), np.zeros(s, dtype=np.int64),
                 np.ones(s, dtype=bool))
        st.pts[:, 0] = np.einsum("sk,skc->sc", st.lam, mesh.vertices[mesh.faces[st.face]])
        # a seed on a singular face stops at once
        sing = ctx.speed[st.face] <= ctx.min_norm
        st.stop[sing] = "singular"
        st.active &= ~sing
        return st

    def result(self, f0: NDArray[np.int64]) -> FlowLines:
        n = self.n
        s = n.size
        return FlowLines([self.pts[i, : n[i] + 1].copy() for i in range(s)],
                         [self.fcs[i, : n[i]].copy() for i in range(s)],
                         [self.tim[i, : n[i] + 1].copy() for i in range(s)],
                         [self.lng[i, : n[i] + 1].copy() for i in range(s)],
                         [str(r) for r in self.stop], f0)


def _step(ctx: _Field, st: _Lines, idx: NDArray[np.int64]) -> None:
    """One segment of every active line ``idx``: to its face's exit edge or to a limit."""
    mesh = ctx.mesh
    f = st.face[idx]
    lm = st.lam[idx]
    rate = ctx.rates[f]  # (a, 3)
    speed = ctx.speed[f]
    with np.errstate(divide="ignore", invalid="ignore"):
        tk = np.where(rate < 0, lm / -rate, np.inf)
    k = np.argmin(tk, axis=1)
    t_exit = tk[np.arange(idx.size), k]
    # limits on this step, in time
    t_len = (ctx.max_length - st.lng[idx, st.n[idx]]) / speed
    t_tim = ctx.max_time - np.abs(st.tim[idx, st.n[idx]])
    t_cap = ctx.cap / speed
    t_lim = np.minimum(np.minimum(t_len, t_tim), t_cap)
    cross = t_exit <= t_lim
    dt = np.where(cross, t_exit, t_lim)
    lm_new = lm + dt[:, None] * rate
    ci = np.flatnonzero(cross)
    lm_new[ci, k[ci]] = 0.0
    lm_new = np.clip(lm_new, 0.0, None)
    lm_new /= lm_new.sum(axis=1, keepdims=True)
    p_new = np.einsum("sk,skc->sc", lm_new, mesh.vertices[mesh.faces[f]])
    j = st.n[idx]
    st.fcs[idx, j] = f
    st.pts[idx, j + 1] = p_new
    st.tim[idx, j + 1] = st.tim[idx, j] + ctx.direction * dt
    st.lng[idx, j + 1] = st.lng[idx, j] + dt * speed
    st.n[idx] = j + 1
    st.lam[idx] = lm_new

    # stops by limit (no crossing)
    nc = ~cross
    for reason, hit in (("length", t_len <= t_lim), ("time", t_tim <= t_lim)):
        sel = idx[nc & hit & (st.stop[idx] == "")]
        st.stop[sel] = reason
    done = idx[nc & ((t_len <= t_lim) | (t_tim <= t_lim))]
    st.active[done] = False
    if ci.size:
        _cross(ctx, st, idx[ci], f[ci], k[ci], dt[ci])


def _cross(ctx: _Field, st: _Lines, ii: NDArray[np.int64], fc: NDArray[np.int64],
           kc: NDArray[np.int64], dt: NDArray[np.float64]) -> None:
    """Lines ``ii`` crossed the edge opposite corner ``kc`` of their faces ``fc``:
    continue in the neighbour, or stop (boundary, sink, singular, vertex, closed)."""
    mesh = ctx.mesh
    F = mesh.faces
    e = mesh.face_edges[fc, kc]
    pair = mesh.edge_faces[e]
    g = np.where(pair[:, 0] == fc, pair[:, 1], pair[:, 0])
    boundary = g < 0
    st.stop[ii[boundary]] = "boundary"
    st.active[ii[boundary]] = False
    ok = ~boundary
    ii, fc, kc, g = ii[ok], fc[ok], kc[ok], g[ok]
    zero = (dt[ok] * ctx.speed[fc]) <= 1e-14 * mesh.mean_edge_length
    st.zero_hops[ii] = np.where(zero, st.zero_hops[ii] + 1, 0)
    # carry the barycentric coordinates of the two shared vertices over
    lm_f = st.lam[ii]
    lm_g = np.zeros_like(lm_f)
    Fg = F[g]
    r = np.arange(ii.size)
    for off in (1, 2):
        corner = (kc + off) % 3
        vert = F[fc, corner]
        pos = np.argmax(Fg == vert[:, None], axis=1)
        lm_g[r, pos] = lm_f[r, corner]
    opp = np.argmax(_shared(Fg, F[fc], kc), axis=1)  # g's corner off the edge
    sink = ctx.rates[g, opp] <= 0.0
    # through a vertex: continue in the face of its fan that the flow enters
    carried = np.minimum(lm_f[r, (kc + 1) % 3], lm_f[r, (kc + 2) % 3])
    for q in np.flatnonzero(carried <= 1e-12):
        c = (kc[q] + 1) % 3 if lm_f[q, (kc[q] + 1) % 3] > 0.5 else (kc[q] + 2) % 3
        h, pos = _enter_from_vertex(F, ctx.vf_ptr, ctx.vf_idx, ctx.rates, F[fc[q], c], fc[q])
        if h < 0:
            sink[q] = True
            continue
        sink[q] = False
        g[q] = h
        lm_g[q] = 0.0
        lm_g[q, pos] = 1.0
    singular = ctx.speed[g] <= ctx.min_norm
    st.stop[ii[sink]] = "sink"
    st.stop[ii[~sink & singular]] = "singular"
    many = st.zero_hops[ii] > _MAX_ZERO_HOPS
    st.stop[ii[~sink & ~singular & many]] = "vertex"
    go = ~sink & ~singular & ~many
    st.left_seed[ii[go]] += 1
    back = go & (g == ctx.seeds[ii]) & (st.left_seed[ii] >= 3) & ctx.stop_on_return
    st.stop[ii[back]] = "closed"
    st.active[ii[~go | back]] = False
    move = go & ~back
    st.face[ii[move]] = g[move]
    st.lam[ii[move]] = lm_g[move]


def trace_both_ways(mesh: Mesh, X: NDArray[np.float64], seeds, step_length=None,
                    max_steps: int = 200, **kwargs) -> tuple[NDArray, NDArray]:
    """Trace forward and backward from each seed and join the halves.

    The NaN-separated ``(points (n, 3), faces (n,))`` of :func:`join_polylines`, one
    polyline per seed (lines of a single point dropped).

    Parameters
    ----------
    mesh : Mesh
        The triangle mesh.
    X : (m, 3) numpy.ndarray of float64
        Face field tangent to the faces.
    seeds : (s,) int, or (faces (s,), points (s, 3))
        As for :func:`trace`.
    step_length : float, optional
        As for :func:`trace`.
    max_steps : int, default 200
        Per direction.
    **kwargs
        Further keywords of :func:`trace` (except ``direction``).

    Returns
    -------
    points : numpy.ndarray
        (n, 3) float64, the polylines from the backward end to the forward end.
    faces : numpy.ndarray
        (n,) int64, -1 on the separators.

    Examples
    --------
    >>> import numpy as np
    >>> from covder.core.flowlines import trace
    >>> from covder.shapes import disk
    >>> mesh = disk(2)  # the flat unit disk, 64 faces
    >>> X = np.tile([1.0, 0.0, 0.0], (mesh.n_faces, 1))  # constant: straight lines
    >>> lines = trace(mesh, X, [40])  # from the barycenter (0.083, 0.083, 0) of face 40
    >>> from covder.core.flowlines import trace_both_ways
    >>> points, faces = trace_both_ways(mesh, X, [40])
    >>> np.round(points[[0, -1], 0], 4).tolist()  # rim to rim through the seed
    [-0.9834, 0.9834]
    """
    fwd = trace(mesh, X, seeds, step_length, max_steps, direction=1.0, **kwargs)
    bwd = trace(mesh, X, seeds, step_length, max_steps, direction=-1.0, **kwargs)
    parts = []
    for i in range(len(fwd)):
        p = np.concatenate([bwd.lines[i][::-1], fwd.lines[i][1:]])
        f = np.concatenate([bwd.point_faces(i)[::-1], fwd.point_faces(i)[1:]])
        if len(p) >= 2:
            parts.append((p, f))
    return join_polylines(parts)


def _enter_from_vertex(F, vf_ptr, vf_idx, rates, vertex, current) -> tuple[int, int]:
    """The face of ``vertex``'s fan (other than ``current``) that the flow from the
    vertex enters — both other corners' coordinates non-decreasing; the most
    inward one if several — and the vertex's corner in it; (-1, -1) if none."""
    best, best_pos, best_rate = -1, -1, -np.inf
    for h in vf_idx[vf_ptr[vertex]: vf_ptr[vertex + 1]]:
        if h == current:
            continue
        pos = int(np.flatnonzero(F[h] == vertex)[0])
        others = rates[h, [(pos + 1) % 3, (pos + 2) % 3]]
        tol = 1e-9 * np.abs(rates[h]).max()
        low = others.min()
        if low >= -tol and low > best_rate:
            best, best_pos, best_rate = int(h), pos, low
    return best, best_pos


def _shared(Fg: NDArray[np.int64], Ff: NDArray[np.int64], k: NDArray[np.int64]
            ) -> NDArray[np.bool_]:
    """(a, 3) mask of the corners of faces ``Fg`` that are NOT on the edge opposite
    corner ``k`` of faces ``Ff`` (exactly one per row for a neighbour across it)."""
    r = np.arange(Ff.shape[0])
    a = Ff[r, (k + 1) % 3]
    b = Ff[r, (k + 2) % 3]
    return (Fg != a[:, None]) & (Fg != b[:, None])
