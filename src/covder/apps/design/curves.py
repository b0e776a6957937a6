"""Curves on a mesh: turning angles and geodesic curvature of traced flow lines (Figure 9)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from covder.apps.design.symmetry import rotate_into
from covder.core.mesh import Mesh

if TYPE_CHECKING:
    import pandas as pd


def turning_angles(mesh: Mesh, points: NDArray[np.float64], faces: NDArray[np.int64]
                   ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.int64]]:
    """Intrinsic turning of a polyline on the mesh (a traced flow line).

    The direction of each segment is carried into the previous segment's face by the
    minimal rotation between their normals (the unfolding across a shared edge) and
    the signed angle about that face's outward normal is the turning there (positive:
    counter-clockwise). A geodesic of the mesh has zero turning at every edge.
    Zero-length segments (through vertices) are dropped first.

    Parameters
    ----------
    mesh : Mesh
        The surface.
    points : (n, 3) float64
        The polyline's points.
    faces : (n - 1,) int64
        Segment j lies in face ``faces[j]``.

    Returns
    -------
    angles : (t,) float64
        The turning angles (radians).
    lengths : (t,) float64
        The arc length attributed to each (half of each adjacent segment).
    faces : (t,) int64
        The face before each turn.

    Examples
    --------
    A circle of latitude z turns by its geodesic curvature z / √(1 − z²) per unit
    length (clockwise along the rotation about z):

    >>> import numpy as np
    >>> import covder
    >>> from covder.design import turning_angles
    >>> mesh = covder.shapes.icosphere(2)
    >>> U = mesh.project_to_faces(np.cross(mesh.barycenters, [0.0, 0.0, 1.0]))
    >>> line = covder.flowlines.trace(mesh, U, [194], max_steps=400, max_time=2 * np.pi)
    >>> angles, lengths, faces = turning_angles(mesh, line.lines[0], line.faces[0])
    >>> angles.shape == lengths.shape == faces.shape
    True
    >>> round(float(angles.sum() / lengths.sum()), 2)
    -0.69
    """
    p = np.asarray(points, dtype=np.float64)
    f = np.asarray(faces, dtype=np.int64)
    d = p[1:] - p[:-1]
    L = np.linalg.norm(d, axis=1)
    keep = L > 1e-12 * mesh.mean_edge_length
    d, L, f = d[keep], L[keep], f[keep]
    if d.shape[0] < 2:
        return np.zeros(0), np.zeros(0), np.zeros(0, dtype=np.int64)
    n = mesh.face_normals
    d1 = rotate_into(d[1:], n[f[1:]], n[f[:-1]])
    n0 = n[f[:-1]]
    ang = np.arctan2(np.einsum("ij,ij->i", n0, np.cross(d[:-1], d1)),
                     np.einsum("ij,ij->i", d[:-1], d1))
    return ang, 0.5 * (L[:-1] + L[1:]), f[:-1]


def geodesic_curvature(
    mesh: Mesh, lines, exclude: NDArray[np.bool_] | None = None, window: float = 0.25,
) -> pd.DataFrame:
    """Geodesic curvature of traced flow lines (a :class:`covder.flowlines.FlowLines`).

    A flow line of a piecewise-constant field turns a little at every edge it crosses
    (face-to-face variation of the field), so the raw ``Σ|θ| / length`` is dominated by
    that zig-zag. The *windowed* curvature ``|Θ(s + w) - Θ(s)| / w`` of the cumulative
    turning Θ(s) over arc-length windows of length ``window`` (sampled every w / 2)
    averages the zig-zag out and keeps the systematic bending; it is the number to
    compare (a circle of radius r scores 1 / r, a geodesic 0). Needs pandas.

    Parameters
    ----------
    mesh : Mesh
        The surface.
    lines : FlowLines
        Traced lines (:func:`covder.flowlines.trace`).
    exclude : (m,) bool, optional
        Turns in flagged faces (e.g. near the Oloid's creases) split a line into
        separate runs.
    window : float
        The arc-length window w (length).

    Returns
    -------
    pandas.DataFrame
        One row per run at least ``window`` long: ``line``, ``length``, ``turns``,
        ``mean_abs_curvature`` (``Σ|θ|`` / length), ``net_curvature`` (``|Σθ|`` / length) and
        ``window_curvature`` (mean over the windows), 1 / length.

    Examples
    --------
    The circle of latitude z ≈ 0.54 has geodesic curvature z / √(1 − z²) ≈ 0.64:

    >>> import numpy as np
    >>> import covder
    >>> from covder.design import geodesic_curvature
    >>> mesh = covder.shapes.icosphere(2)
    >>> U = mesh.project_to_faces(np.cross(mesh.barycenters, [0.0, 0.0, 1.0]))
    >>> lines = covder.flowlines.trace(mesh, U, [194], max_steps=400, max_time=2 * np.pi)
    >>> table = geodesic_curvature(mesh, lines)
    >>> list(table.columns)
    ['line', 'length', 'turns', 'mean_abs_curvature', 'net_curvature', 'window_curvature']
    >>> round(float(table.window_curvature[0]), 2)
    0.69
    """
    cols = ["line", "length", "turns", "mean_abs_curvature", "net_curvature",
            "window_curvature"]
    # every line at once: the turns (and then the runs and windows) of all lines are
    # ragged arrays cut by offsets, not a Python loop over thousands of lines
    ang, ln, fc, lid = _all_turns(mesh, lines)
    keep = np.ones(ang.size, dtype=bool) if exclude is None else ~exclude[fc]
    # runs of consecutive kept turns of one line
    first = keep.copy()
    first[1:] &= ~keep[:-1] | (lid[1:] != lid[:-1])
    idx = np.flatnonzero(keep)
    r0 = np.flatnonzero(first[idx])  # run starts in the kept turns
    th, L, rid = ang[idx], ln[idx], np.cumsum(first[idx]) - 1
    length = np.add.reduceat(L, r0) if r0.size else np.zeros(0)
    long = length >= window
    # per-run cumulative sums (arc position of each turn, cumulative turning)
    n_r = np.diff(np.r_[r0, th.size])
    s_pos = _run_cumsum(L, r0, n_r) - 0.5 * L
    theta = _run_cumsum(th, r0, n_r)
    # windows of the long runs: starts i w / 2 while ≤ length - w (as np.arange)
    step = 0.5 * window
    runs = np.flatnonzero(long)
    n_w = np.ceil((length[runs] - window + 1e-12) / step).astype(np.int64)
    qrun = np.repeat(runs, n_w)
    w_off = np.cumsum(n_w) - n_w
    starts = (np.arange(qrun.size) - np.repeat(w_off, n_w)) * step
    # j = #{turns of the run with s_pos ≤ x} (searchsorted side="right" per run), for
    # all runs by one search on complex keys run + i·position (numpy orders complex
    # numbers lexicographically: by run, then by position within it)
    x = np.concatenate([starts + window, starts])
    qr = np.concatenate([qrun, qrun])
    j = np.searchsorted(rid + 1j * s_pos, qr + 1j * x, side="right") - r0[qr]
    cum = np.where(j > 0, theta[np.maximum(r0[qr] + j - 1, 0)], 0.0)
    kw = np.abs(cum[:qrun.size] - cum[qrun.size:]) / window
    kw_mean = np.add.reduceat(kw, w_off) / n_w if runs.size else np.zeros(0)
    n_t = n_r[runs]
    abs_sum = np.add.reduceat(np.abs(th), r0)[runs] if r0.size else np.zeros(0)
    net = np.abs(np.add.reduceat(th, r0))[runs] if r0.size else np.zeros(0)
    Ls = length[runs]
    import pandas as pd  # an optional dependency: only this table needs it

    return pd.DataFrame({"line": lid[idx][r0][runs].astype(np.int64), "length": Ls,
                         "turns": n_t.astype(np.int64), "mean_abs_curvature": abs_sum / Ls,
                         "net_curvature": net / Ls, "window_curvature": kw_mean},
                        columns=cols)


def _all_turns(mesh: Mesh, lines) -> tuple[NDArray[np.float64], NDArray[np.float64],
                                           NDArray[np.int64], NDArray[np.int64]]:
    """:func:`turning_angles` of every line of ``lines`` concatenated, with each turn's
    line (the same row-wise arithmetic, so the same numbers)."""
    n_pts = np.array([len(p) for p in lines.lines], dtype=np.int64)
    if n_pts.sum() == 0:
        e = np.zeros(0)
        return e, e, np.zeros(0, np.int64), np.zeros(0, np.int64)
    p = np.concatenate([np.asarray(x, dtype=np.float64).reshape(-1, 3) for x in lines.lines])
    lid_p = np.repeat(np.arange(n_pts.size), n_pts)
    seg = lid_p[1:] == lid_p[:-1]  # drop the joins between consecutive lines
    d = (p[1:] - p[:-1])[seg]
    lid = lid_p[:-1][seg]
    f = np.concatenate([np.asarray(x, dtype=np.int64) for x in lines.faces]
                       + [np.zeros(0, np.int64)])
    L = np.linalg.norm(d, axis=1)
    keep = L > 1e-12 * mesh.mean_edge_length
    d, L, f, lid = d[keep], L[keep], f[keep], lid[keep]
    pair = lid[1:] == lid[:-1]
    n = mesh.face_normals
    f0, f1 = f[:-1][pair], f[1:][pair]
    d0 = d[:-1][pair]
    d1 = rotate_into(d[1:][pair], n[f1], n[f0])
    n0 = n[f0]
    ang = np.arctan2(np.einsum("ij,ij->i", n0, np.cross(d0, d1)),
                     np.einsum("ij,ij->i", d0, d1))
    return ang, (0.5 * (L[:-1] + L[1:]))[pair], f0, lid[:-1][pair]


def _run_cumsum(x: NDArray[np.float64], r0: NDArray[np.int64], n: NDArray[np.int64]
                ) -> NDArray[np.float64]:
    """``np.cumsum`` restarted at each run (runs ``x[r0[i]:r0[i] + n[i]]``), bit-identical
    to a cumsum per run: runs of similar length (within 2×) are padded at the end into
    one 2D array (memory ≤ 2 × len(x)) and accumulated along rows."""
    out = np.empty_like(x)
    if x.size == 0:
        return out
    bucket = np.ceil(np.log2(np.maximum(n, 1))).astype(np.int64)
    for b in np.unique(bucket):
        sel = np.flatnonzero(bucket == b)
        width = int(n[sel].max())
        pos = r0[sel, None] + np.arange(width)
        valid = np.arange(width) < n[sel, None]
        block = np.where(valid, x[np.where(valid, pos, 0)], 0.0)
        out[pos[valid]] = np.cumsum(block, axis=1)[valid]
    return out
