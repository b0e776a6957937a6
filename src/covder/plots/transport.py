"""Figures 2, 6, 7 and 8 from saved experiment results (drawing only).

Each ``figNN_*`` function takes the experiment's table (a DataFrame, as saved to
CSV) and its arrays (a mapping, as saved to ``.npz``), draws on a
:class:`matplotlib.figure.Figure` (Agg canvas; pyplot's backend is never touched)
and writes ``path`` atomically. Surfaces are drawn with
:func:`covder.plots.base.plot_face_field` / :func:`~covder.plots.base.plot_face_function`
(flat-shaded Poly3DCollection, back faces culled); flow lines are NaN-separated
polylines with the face of every point (``*_faces``), drawn only where that face
looks towards the camera and lifted slightly off the surface.

=================  =========================================================
function           arrays it reads
=================  =========================================================
fig02_geodesic     ``geodesic_parallels_experiment``: vertices, faces, U, ours_norm,
                   exact_norm, keep, geodesic_z, geodesic_r, lines, lines_faces
fig06_transport    ``transport_sphere_experiment``: vertices, faces, U, exact, ours,
                   ours_norm, angle_error, mask, lines_ours(_faces), lines_exact(_faces)
fig07_irregular    ``transport_smoothness_experiment``: vertices, faces, U, result,
                   result_norm_flown, flow_reference, sinks_U_points, lines_U(_faces)
fig08_grid         ``parameterization_experiment``: vertices, faces, U, V, JU,
                   iso_u_<tag>(_faces), iso_v_<tag>(_faces), seed_face
=================  =========================================================
"""

from __future__ import annotations

import os
from collections.abc import Mapping

import numpy as np
import pandas as pd
from matplotlib import colors as mcolors
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from mpl_toolkits.mplot3d.art3d import Line3DCollection
from numpy.typing import NDArray

from covder.plots.base import (
    DEFAULT_VIEW,
    colorbar,
    plot_face_field,
    plot_face_function,
    save_figure,
)

__all__ = [
    "plot_polylines",
    "fig02_geodesic",
    "fig06_transport",
    "fig07_irregular",
    "fig08_grid",
]


def _eye(view: tuple[float, float]) -> NDArray[np.float64]:
    elev, azim = np.radians(view)
    return np.array([np.cos(elev) * np.cos(azim), np.cos(elev) * np.sin(azim), np.sin(elev)])


def _normals(vertices: NDArray, faces: NDArray) -> NDArray[np.float64]:
    t = np.asarray(vertices)[np.asarray(faces)]
    c = np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])
    return c / np.linalg.norm(c, axis=1, keepdims=True)


def plot_polylines(
    ax: Axes,
    vertices: NDArray[np.float64],
    faces: NDArray[np.int64],
    points: NDArray[np.float64],
    point_faces: NDArray[np.int64],
    *,
    view: tuple[float, float] = DEFAULT_VIEW,
    color="k",
    linewidth: float = 0.6,
    lift: float = 0.004,
    zorder: int = 3,
) -> Line3DCollection:
    """Draw NaN-separated polylines lying on a surface, those facing the camera.

    Segments whose two points' faces face the camera are drawn, lifted by ``lift``
    times the surface's extent along those faces' normals.

    Parameters
    ----------
    ax : mpl_toolkits.mplot3d.Axes3D
        A 3-D axes.
    vertices : (n, 3) ndarray
    faces : (m, 3) int ndarray
    points : (k, 3) ndarray
        NaN-separated polylines.
    point_faces : (k,) int ndarray
        Each point's face (-1 on separators).
    view : (float, float), optional
        The camera's (elevation, azimuth), degrees.
    color : optional
    linewidth : float, optional
    lift : float, optional
    zorder : int, optional

    Returns
    -------
    mpl_toolkits.mplot3d.art3d.Line3DCollection

    Examples
    --------
    >>> import os, tempfile
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import numpy as np
    >>> from covder.plots.transport import plot_polylines
    >>> import matplotlib.pyplot as plt
    >>> import covder
    >>> mesh = covder.shapes.icosphere(1)
    >>> fig = plt.figure()
    >>> ax = fig.add_subplot(projection="3d")
    >>> points = np.vstack([mesh.barycenters[:2], [np.nan] * 3])
    >>> lines = plot_polylines(ax, mesh.vertices, mesh.faces, points, np.array([0, 1, -1]),
    ...                        view=(0.0, 0.0))
    >>> type(lines).__name__
    'Line3DCollection'
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = os.path.join(tmp, "fig.png")
    ...     fig.savefig(path, dpi=40)
    ...     os.path.getsize(path) > 0
    True
    >>> plt.close(fig)
    """
    pts = np.asarray(points, dtype=np.float64)
    pf = np.asarray(point_faces, dtype=np.int64)
    if pts.shape != (pf.size, 3):
        raise ValueError(f"points (n, 3) and point_faces (n,) disagree: {pts.shape}, {pf.shape}")
    n = _normals(vertices, faces)
    extent = float(np.max(np.ptp(np.asarray(vertices), axis=0)))
    ok = pf >= 0
    nn = np.zeros_like(pts)
    nn[ok] = n[pf[ok]]
    lifted = pts + lift * extent * nn
    vis = ok & (nn @ _eye(view) > 0.05) & np.all(np.isfinite(pts), axis=1)
    seg = vis[:-1] & vis[1:]
    segs = np.stack([lifted[:-1][seg], lifted[1:][seg]], axis=1)
    coll = Line3DCollection(segs, colors=color, linewidths=linewidth, zorder=zorder)
    ax.add_collection3d(coll)
    return coll


def _circle(ax: Axes, r: float, z: float, view, color="red", lw=1.6, lift=1.01):
    """A parallel (circle of radius r at height z about the z axis), front half only
    (its outward normal (cos φ, sin φ, 0) towards the camera)."""
    phi = np.linspace(0, 2 * np.pi, 361)
    e = _eye(view)
    p = np.stack([lift * r * np.cos(phi), lift * r * np.sin(phi), np.full(phi.size, z)], 1)
    vis = np.cos(phi) * e[0] + np.sin(phi) * e[1] > 0
    p[~vis] = np.nan
    ax.plot(*p.T, color=color, linewidth=lw, zorder=4)


def _arrows_by_area(ax: Axes, vertices: NDArray, faces: NDArray, field: NDArray, count: int,
                    *, view: tuple[float, float], arrow_length: float = 0.05) -> None:
    """Black arrows of a face field (m, 3) at faces spread evenly by area — one per
    occupied cell of a 3-D grid of spacing sqrt(area / count) — on the front side.
    :func:`~covder.plots.base.plot_face_field` spreads its arrows by direction from
    the centroid, which crowds them around the waist of a tall surface."""
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces, dtype=np.int64)
    X = np.asarray(field, dtype=np.float64)
    tri = v[f]
    bary = tri.mean(axis=1)
    n = _normals(v, f)
    area = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]),
                                axis=1).sum()
    cells = np.floor((bary - bary.min(axis=0)) / np.sqrt(area / count)).astype(np.int64)
    idx = np.unique(cells, axis=0, return_index=True)[1]
    idx = idx[n[idx] @ _eye(view) > 0.15]  # skip grazing faces: arrows seen edge-on
    extent = float(np.max(np.ptp(v, axis=0)))
    vec = X[idx] * (arrow_length * extent / np.linalg.norm(X, axis=1).max())
    base = bary[idx] + 0.01 * extent * n[idx]
    ax.quiver(*base.T, *vec.T, pivot="middle", arrow_length_ratio=0.35, color="k",
              linewidths=0.7, normalize=False, zorder=2)


def _get(arrays: Mapping[str, NDArray], *keys: str) -> list[NDArray]:
    missing = [k for k in keys if k not in arrays]
    if missing:
        raise ValueError(f"arrays lack {', '.join(missing)} (have {', '.join(sorted(arrays))})")
    return [np.asarray(arrays[k]) for k in keys]


# --------------------------------------------------------------------------- Figure 2
def fig02_geodesic(table: pd.DataFrame, arrays: Mapping[str, NDArray],
                   path: str | os.PathLike, *, dpi: int = 150,
                   view: tuple[float, float] = (12.0, -60.0)) -> Figure:
    """Figure 2: U = e_φ on the surface of revolution and ‖∇̃_U U‖ against the exact.

    ‖∇̃_U U‖ with the geodesic parallels in red, the flow lines of ∇̃_U U, and ‖∇̃_U U‖
    against height beside the exact geodesic curvature ``|r'| / (r sqrt(1 + r'²))``.

    Parameters
    ----------
    table : pandas.DataFrame
        The rows of :func:`covder.experiments.parallels.geodesic_parallels_experiment`.
    arrays : mapping of str to ndarray
        Its arrays.
    path : str or os.PathLike
        The image written.
    dpi : int, optional
    view : (float, float), optional
        The camera's (elevation, azimuth), degrees.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import os, tempfile
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import covder
    >>> from covder.experiments.parallels import geodesic_parallels_experiment
    >>> from covder.plots.transport import fig02_geodesic
    >>> rows, arrays = geodesic_parallels_experiment(covder.shapes.make("revolution", 1), 20,
    ...                                              n_lines=5)

    Drawing the whole figure takes seconds (its layout), so it is not run here:

    >>> with tempfile.TemporaryDirectory() as tmp:  # doctest: +SKIP
    ...     path = os.path.join(tmp, "fig.png")
    ...     _ = fig02_geodesic(rows, arrays, path, dpi=30)
    ...     os.path.getsize(path) > 0
    True
    """
    v, f, U, ours, exact, keep, zg, rg, lines, lf = _get(
        arrays, "vertices", "faces", "U", "ours_norm", "exact_norm", "keep", "geodesic_z",
        "geodesic_r", "lines", "lines_faces")
    keep = keep.astype(bool)
    fig = Figure(figsize=(15, 5.4), layout="constrained")
    axes = [fig.add_subplot(1, 4, i + 1, projection="3d") for i in range(3)]
    vmax = float(np.percentile(exact[keep], 97))
    norm = mcolors.Normalize(0.0, vmax)
    plot_face_field(axes[0], v, f, U, n_arrows=0, view=view, cmap="Greys",
                    norm=mcolors.Normalize(0, 3), title=r"$U = e_\varphi$ (unit norm)")
    _arrows_by_area(axes[0], v, f, U, 350, view=view)
    sm = plot_face_function(axes[1], v, f, np.minimum(ours, vmax), cmap="viridis", norm=norm,
                            view=view, title=r"$\|\tilde\nabla_U U\|$; geodesics in red")
    colorbar(fig, sm, axes[1], r"$\|\tilde\nabla_U U\|$ (clipped)")
    plot_face_function(axes[2], v, f, np.minimum(ours, vmax), cmap="viridis", norm=norm,
                       view=view, title=r"flow lines of $\tilde\nabla_U U$")
    plot_polylines(axes[2], v, f, lines, lf, view=view, color="white", linewidth=0.5)
    for ax in axes[1:]:
        for z, r in zip(zg, rg, strict=True):
            _circle(ax, float(r), float(z), view)
    ax = fig.add_subplot(1, 4, 4)
    z = v[f].mean(axis=1)[:, 2]
    bins = np.linspace(z[keep].min(), z[keep].max(), 80)
    idx = np.digitize(z, bins)
    mid, mo, me = [], [], []
    for b in range(1, bins.size):
        sel = keep & (idx == b)
        if sel.any():
            mid.append(z[sel].mean())
            mo.append(ours[sel].mean())
            me.append(exact[sel].mean())
    ax.plot(mid, me, "k-", lw=1.2, label="exact  $|r'| / (r\\sqrt{1+r'^2})$")
    ax.plot(mid, mo, "o", ms=3, color="C0", label=r"ours $\|\tilde\nabla_U U\|$ (ring mean)")
    for zz in zg:
        ax.axvline(zz, color="red", lw=0.8, alpha=0.7)
    ax.set_xlabel("height z")
    ax.set_ylabel("norm")
    geo = table.loc[table["region"] == "geodesic"]
    els = table.loc[table["region"] == "elsewhere"]
    if len(geo) and len(els):
        ax.set_title(f"mean on geodesic parallels {geo['mean_ours'].iloc[0]:.3f}\n"
                     f"elsewhere {els['mean_ours'].iloc[0]:.3f}", fontsize=10)
    ax.legend(fontsize=8, loc="upper center")
    ax.grid(alpha=0.3)
    save_figure(fig, path, dpi)
    return fig


# --------------------------------------------------------------------------- Figure 6
def fig06_transport(table: pd.DataFrame, arrays: Mapping[str, NDArray],
                    path: str | os.PathLike, *, dpi: int = 150,
                    view: tuple[float, float] = (20.0, 25.0)) -> Figure:
    """Figure 6: U = (0, z, -y), the exact Γ_{U,2π}(U), ours, and the angle error against N_D.

    With the basis' best approximation and the transposed-matrix mistake.

    Parameters
    ----------
    table : pandas.DataFrame
        The rows of :func:`covder.experiments.transport.transport_sphere_experiment`.
    arrays : mapping of str to ndarray
        Its arrays.
    path : str or os.PathLike
        The image written.
    dpi : int, optional
    view : (float, float), optional
        The camera's (elevation, azimuth), degrees.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import os, tempfile
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import covder
    >>> from covder.experiments.transport import transport_sphere_experiment
    >>> from covder.plots.transport import fig06_transport
    >>> basis = covder.VectorBasis(covder.shapes.icosphere(1), 16, n_scalar=20)
    >>> rows, arrays = transport_sphere_experiment(basis, (10, 16), n_lines=5, n_frames=3)

    Drawing the whole figure takes seconds (its layout), so it is not run here:

    >>> with tempfile.TemporaryDirectory() as tmp:  # doctest: +SKIP
    ...     path = os.path.join(tmp, "fig.png")
    ...     _ = fig06_transport(rows, arrays, path, dpi=30)
    ...     os.path.getsize(path) > 0
    True
    """
    v, f, U, exact, ours, onorm, ang, mask = _get(
        arrays, "vertices", "faces", "U", "exact", "ours", "ours_norm", "angle_error", "mask")
    fig = Figure(figsize=(16, 8.6), layout="constrained")
    upper, lower = fig.subfigures(2, 1, hspace=0.03)
    top = [upper.add_subplot(1, 4, i + 1, projection="3d") for i in range(4)]
    norm = mcolors.Normalize(0, float(np.linalg.norm(U, axis=1).max()))
    nd = int(table["n_d"].max())
    panels = [(U, r"$U = (0, z, -y)$", "lines_exact", False),
              (exact, r"exact $\Gamma_{U,2\pi}(U)$", "lines_exact", True),
              (ours, rf"ours $e^{{2\pi\tilde\nabla_U}}U$, $N_D$ = {nd}", "lines_ours", True)]
    for ax, (X, title, key, draw) in zip(top, panels, strict=False):
        sm = plot_face_field(ax, v, f, X, norm=norm, view=view, title=title, n_arrows=350)
        if draw and key in arrays:
            plot_polylines(ax, v, f, arrays[key], arrays[key + "_faces"], view=view,
                           color="white", linewidth=0.45)
    colorbar(upper, sm, top[:3], "norm")
    sm = plot_face_function(top[3], v, f, np.where(mask, ang, 0.0), cmap="magma",
                            symmetric=False, view=view, title="angle error (rad)")
    colorbar(upper, sm, top[3])
    bottom = [lower.add_subplot(1, 4, 1 + i, projection="3d") for i in range(2)]
    sm = plot_face_function(bottom[0], v, f, np.linalg.norm(ours, axis=1), cmap="viridis",
                            norm=norm, view=view, title=r"$\|\Gamma\|$ from the vector flow")
    plot_face_function(bottom[1], v, f, onorm, cmap="viridis", norm=norm, view=view,
                       title=r"$\|\Gamma\|$ flown with $\tilde D_U$")
    colorbar(lower, sm, bottom, "norm")
    for ax in top[1:3]:
        # singularity curves: x = 0 (geodesic, red) and x = ±1/2 (vectors reversed, blue)
        phi = np.linspace(0, 2 * np.pi, 361)
        e = _eye(view)
        for xc, col in ((0.0, "red"), (0.5, "blue"), (-0.5, "blue")):
            r = np.sqrt(1 - xc**2)
            p = np.stack([np.full(phi.size, xc), r * np.cos(phi), r * np.sin(phi)], 1) * 1.01
            p[p @ e < 0] = np.nan
            ax.plot(*p.T, color=col, lw=1.2, zorder=4)
    ax = lower.add_subplot(1, 2, 2)
    t = table.sort_values("n_d")
    ax.semilogy(t["n_d"], t["angle_error"], "o-", label="ours (action convention)")
    ax.semilogy(t["n_d"], t["best_angle_error"], "s--", label="best approximation in the basis")
    ax.semilogy(t["n_d"], t["angle_error_transposed"], "^:", color="0.5",
                label=r"exponentiating the paper's $R = C^T$")
    ax.set_xlabel("$N_D$ (basis size)")
    ax.set_ylabel("mean angle error (rad)")
    ax.set_title(rf"$\tilde\Gamma_{{U,2\pi}}(U)$ on {int(t['faces'].iloc[0]):,} faces, "
                 f"$N_f$ = {int(t['n_scalar'].iloc[0]) or 'full'}", fontsize=10)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    save_figure(fig, path, dpi)
    return fig


# --------------------------------------------------------------------------- Figure 7
def fig07_irregular(table: pd.DataFrame, arrays: Mapping[str, NDArray],
                    path: str | os.PathLike, *, dpi: int = 150,
                    view: tuple[float, float] = DEFAULT_VIEW,
                    rotation: NDArray | None = None, clip_percentile: float = 99.0) -> Figure:
    """Figure 7: the transport on an irregular mesh against the flow-line transport.

    U and its flow lines with the sinks where they merge (top), ours Γ̃_{U,2π}(U) with
    its norm flown by D̃_U and the flow-line transport it replaces (bottom), and the
    face-to-face variations against N_D (right). Arrays without ``result_norm_flown`` /
    ``flow_reference`` (older runs) draw ``result`` alone.

    Parameters
    ----------
    table : pandas.DataFrame
        The rows of :func:`covder.experiments.transport.transport_smoothness_experiment`.
    arrays : mapping of str to ndarray
        Its arrays.
    path : str or os.PathLike
        The image written.
    dpi : int, optional
    view : (float, float), optional
        The camera's (elevation, azimuth), degrees.
    rotation : (3, 3) ndarray, optional
        Turns the geometry for display only (e.g. a scan's up axis to z).
    clip_percentile : float, optional
        The colour range stops at this percentile of the norms.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import os, tempfile
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import covder
    >>> from covder.experiments.transport import (projected_rotation_field,
    ...                                          transport_smoothness_experiment)
    >>> from covder.plots.transport import fig07_irregular
    >>> mesh = covder.shapes.icosphere(1)
    >>> basis = covder.VectorBasis(mesh, 16, n_scalar=20)
    >>> U = projected_rotation_field(mesh, (0, 0, 1), (0.9, 0, 0))  # lines merge at sinks
    >>> rows, arrays = transport_smoothness_experiment(basis, U, 0.5, sizes=(10,), n_lines=5)

    Drawing the whole figure takes seconds (its layout), so it is not run here:

    >>> with tempfile.TemporaryDirectory() as tmp:  # doctest: +SKIP
    ...     path = os.path.join(tmp, "fig.png")
    ...     _ = fig07_irregular(rows, arrays, path, dpi=30)
    ...     os.path.getsize(path) > 0
    True
    """
    v, f, U, R, lu, luf = _get(arrays, "vertices", "faces", "U", "result", "lines_U",
                               "lines_U_faces")
    Rn = arrays.get("result_norm_flown", R)
    Fl = arrays.get("flow_reference")
    sinks = np.asarray(arrays.get("sinks_U_points", np.zeros((0, 3))), dtype=np.float64)
    if rotation is not None:
        Q = np.asarray(rotation, dtype=np.float64)
        v, U, Rn, lu, sinks = (x @ Q.T for x in (v, U, Rn, lu, sinks))
        Fl = None if Fl is None else Fl @ Q.T
    table = table.sort_values("n_d")
    row = table.iloc[-1]
    fig = Figure(figsize=(15, 9), layout="constrained")
    axes = [fig.add_subplot(2, 3, i + 1, projection="3d") for i in (0, 1, 3, 4)]
    norms = [np.linalg.norm(X, axis=1) for X in (U, Rn) + (() if Fl is None else (Fl,))]
    norm = mcolors.Normalize(0, float(np.percentile(np.concatenate(norms), clip_percentile)))
    u_var = row["variation_U"]
    flown = "variation_result_norm_flown" in row and np.isfinite(row["variation_result_norm_flown"])
    title = (rf"ours, $\tilde\Gamma_{{U,2\pi}}(U)$, norm flown by $\tilde D_U$"
             f"\nvariation {row['variation_result_norm_flown']:.3f} "
             f"({row['variation_result_norm_flown'] / u_var:.1f}× U's)" if flown else
             rf"$\tilde\Gamma_{{U,2\pi}}(U)$ (variation {row['variation_result']:.3f})")
    sm = plot_face_field(axes[0], v, f, U, norm=norm, view=view, n_arrows=300,
                         title=f"U (variation {u_var:.3f})")
    plot_face_function(axes[1], v, f, np.minimum(norms[0], norm.vmax), cmap="viridis",
                       norm=norm, view=view,
                       title=f"flow lines of U: {int(row.get('sinks_U', 0))} of "
                             f"{int(row.get('half_lines', 0))} half lines end in a sink (red)")
    plot_polylines(axes[1], v, f, lu, luf, view=view, color="white", linewidth=0.35)
    if len(sinks):
        axes[1].scatter(*(sinks * 1.01).T, s=9, c="red", depthshade=False, zorder=5)
    plot_face_field(axes[2], v, f, Rn, norm=norm, view=view, n_arrows=300, title=title)
    if Fl is not None:
        stopped = row.get("flow_reference_stopped", np.nan)
        plot_face_field(axes[3], v, f, Fl, norm=norm, view=view, n_arrows=300,
                        title=f"flow-line transport (lines traced, hinge maps)\nvariation "
                              f"{row['variation_flow_reference']:.3f}; {100 * stopped:.0f} % "
                              f"of its lines stop in a sink")
    colorbar(fig, sm, axes[2:], "norm")
    ax = fig.add_subplot(2, 3, (3, 6))
    n_d = table["n_d"].to_numpy()
    for col, label, style in (
            ("variation_result", r"ours, $\exp(2\pi\tilde\nabla_U)U$", "o-"),
            ("variation_result_norm_flown", r"ours, norm flown by $\tilde D_U$", "s-"),
            ("variation_flow_reference", "flow-line transport", "--"),
            ("variation_flow_reference_projected", "flow-line transport, best in the span",
             "^-"),
            ("variation_basis_last", "roughest field of the span", ":")):
        if col in table:
            ax.plot(n_d, table[col], style, label=label)
    ax.axhline(u_var, color="k", lw=0.8, label="U")
    ax.axhline(1.5 * u_var, color="k", lw=0.8, ls="--", label="1.5 × U's")
    ax.set_xlabel("$N_D$")
    ax.set_ylabel("face-to-face variation")
    ax.legend(fontsize=8)
    extra = (f"; mean angle error to the exact transport {row['angle_error']:.3f} rad"
             if "angle_error" in row and np.isfinite(row["angle_error"]) else "")
    if "angle_to_flow_reference" in row and np.isfinite(row["angle_to_flow_reference"]):
        extra += (f"; ours vs the flow-line transport {row['angle_to_flow_reference']:.2f} "
                  f"rad (its best in the span {row['angle_flow_reference_projected']:.2f})")
    fig.suptitle(f"{int(row['faces']):,} faces, $N_D$ = {int(row['n_d'])}, $N_f$ = "
                 f"{int(row['n_scalar'])}, t = 2π{extra}", fontsize=10)
    save_figure(fig, path, dpi)
    return fig


# --------------------------------------------------------------------------- Figure 8
def fig08_grid(table: pd.DataFrame, arrays: Mapping[str, NDArray],
               path: str | os.PathLike, *, tag: str | None = None, dpi: int = 150,
               view: tuple[float, float] | None = None) -> Figure:
    """Figure 8: U, the commuting V, and the grid of their flow lines around the seed face.

    Blue: iso-u = V lines, orange: iso-v = U lines; beside the grid of U and JU for
    comparison.

    Parameters
    ----------
    table : pandas.DataFrame
        The rows of :func:`covder.experiments.parameterization.parameterization_experiment`.
    arrays : mapping of str to ndarray
        Its arrays.
    path : str or os.PathLike
        The image written.
    tag : str, optional
        Which λ (``"lam1"``); default the largest λ.
    dpi : int, optional
    view : (float, float), optional
        The camera's (elevation, azimuth), degrees.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import os, tempfile
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import covder
    >>> from covder.experiments.parameterization import parameterization_experiment
    >>> from covder.plots.transport import fig08_grid
    >>> basis = covder.VectorBasis(covder.shapes.icosphere(1), 10, n_scalar=20)
    >>> rows, arrays = parameterization_experiment(basis, basis.fields[0], (0.0, 1.0),
    ...                                            n_lines=2, n_scalar_check=basis.scalar)

    Drawing the whole figure takes seconds (its layout), so it is not run here:

    >>> with tempfile.TemporaryDirectory() as tmp:  # doctest: +SKIP
    ...     path = os.path.join(tmp, "fig.png")
    ...     _ = fig08_grid(rows, arrays, path, dpi=30)
    ...     os.path.getsize(path) > 0
    True
    """
    v, f, U, V, JU = _get(arrays, "vertices", "faces", "U", "V", "JU")
    if tag is None:
        tags = sorted({k[6:] for k in arrays if k.startswith("iso_u_lam")
                       and not k.endswith("_faces")}, key=lambda s: float(s[3:]))
        tag = tags[-1]
    seed = int(np.asarray(arrays["seed_face"]))
    if view is None:
        c = v[f[seed]].mean(axis=0) - v.mean(axis=0)
        view = (float(np.degrees(np.arcsin(c[2] / np.linalg.norm(c)))),
                float(np.degrees(np.arctan2(c[1], c[0]))))
    fig = Figure(figsize=(15, 5.2), layout="constrained")
    axes = [fig.add_subplot(1, 4, i + 1, projection="3d") for i in range(4)]
    plot_face_field(axes[0], v, f, U, view=view, title="U", n_arrows=300, arrow_length=0.08)
    plot_face_field(axes[1], v, f, V, view=view, n_arrows=300, arrow_length=0.08,
                    title=r"V minimising $\int\|[U,V]\|^2+\lambda\int\langle U,V\rangle^2$")
    grey = np.zeros(f.shape[0])
    for ax, key, title in ((axes[2], tag, "grid of the flows of U and V"),
                           (axes[3], "JU", "grid of U and JU (U turned by π/2)")):
        plot_face_function(ax, v, f, grey, cmap="Greys", norm=mcolors.Normalize(-1, 3),
                           view=view, title=title)
        for iso, col in (("iso_u", "tab:blue"), ("iso_v", "tab:orange")):
            k = f"{iso}_{key}"
            if k in arrays:
                plot_polylines(ax, v, f, arrays[k], arrays[k + "_faces"], view=view, color=col,
                               linewidth=0.9)
        sel = table[table["V"] == "JU"] if key == "JU" else table[
            np.isclose(table["lam"].astype(float), float(tag[3:]))]
        if len(sel):
            ax.text2D(0.02, 0.02, f"commutator gap {sel['grid_gap'].iloc[0]:.3f} cell",
                      transform=ax.transAxes, fontsize=8)
    save_figure(fig, path, dpi)
    return fig
