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
    rows = []
    for i in range(len(lines)):
        ang, ln, fc = turning_angles(mesh, lines.lines[i], lines.faces[i])
        if ang.size == 0:
            continue
        keep = np.ones(ang.size, dtype=bool) if exclude is None else ~exclude[fc]
        # runs of consecutive kept turns
        edges = np.flatnonzero(np.diff(np.r_[0, keep.astype(np.int8), 0]))
        for r0, r1 in zip(edges[::2], edges[1::2], strict=True):
            th, L = ang[r0:r1], ln[r0:r1]
            length = float(L.sum())
            if length < window:
                continue
            s_pos = np.cumsum(L) - 0.5 * L  # arc position of each turn
            theta = np.cumsum(th)
            starts = np.arange(0.0, length - window + 1e-12, 0.5 * window)

            def cum(x, s_pos=s_pos, theta=theta):
                j = np.searchsorted(s_pos, x, side="right")
                return np.where(j > 0, theta[np.maximum(j - 1, 0)], 0.0)

            kw = np.abs(cum(starts + window) - cum(starts)) / window
            rows.append({"line": i, "length": length, "turns": int(th.size),
                         "mean_abs_curvature": float(np.abs(th).sum() / length),
                         "net_curvature": float(abs(th.sum()) / length),
                         "window_curvature": float(kw.mean())})
    import pandas as pd  # an optional dependency: only this table needs it

    return pd.DataFrame(rows, columns=["line", "length", "turns", "mean_abs_curvature",
                                       "net_curvature", "window_curvature"])
