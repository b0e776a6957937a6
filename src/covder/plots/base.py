"""Drawing the paper's figures from saved results (no computation beyond norms).

The building blocks take an Axes and plain data — a tidy :class:`pandas.DataFrame` of
errors, or vertex/face arrays with a face field or function — so they work in a
notebook as well as in the workflow; :func:`fig03` and :func:`fig04` compose them
into the Figure 3 and Figure 4 panels and save a PNG atomically. Figures are built
on :class:`matplotlib.figure.Figure` directly (the Agg canvas), so importing this
module never changes pyplot's backend.

Face data are drawn as one flat-coloured triangle per face. Only the faces turned
towards the camera are drawn (the surfaces here are closed and convex or nearly
so), which halves the work and keeps the depth order trivially right; the arrows of
a face field are drawn on top of the surface.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd
from matplotlib import colormaps, ticker
from matplotlib import colors as mcolors
from matplotlib.axes import Axes
from matplotlib.cm import ScalarMappable
from matplotlib.figure import Figure
from mpl_toolkits.mplot3d.art3d import Poly3DCollection
from numpy.typing import NDArray

from covder.core.io import atomic_path

__all__ = [
    "plot_convergence",
    "plot_face_field",
    "plot_face_function",
    "fig03",
    "fig04",
    "PROPERTY_NAMES",
    "DEFAULT_VIEW",
]

#: (elevation, azimuth) in degrees of the 3-D panels
DEFAULT_VIEW = (22.0, -58.0)

#: the covariant-derivative properties of Section 2.4 (equation numbers)
PROPERTY_NAMES = {
    3: "linearity",
    4: "product rule",
    5: "locality",
    6: "metric compatibility",
    7: "symmetric Hessian",
}

_PROPERTY_EQUATIONS = {
    4: r"$\nabla_U(fV) = f\nabla_U V + V D_U f$",
    5: r"$\nabla_{fU+gW} V = f\nabla_U V + g\nabla_W V$",
    6: r"$D_U\langle V,W\rangle = \langle\nabla_U V,W\rangle + \langle V,\nabla_U W\rangle$",
    7: r"$\langle\nabla_U\nabla f,V\rangle = \langle\nabla_V\nabla f,U\rangle$",
}


# --------------------------------------------------------------------------- 2-D plots
def _slope_lookup(df: pd.DataFrame, by: Sequence[str],
                  slopes: pd.DataFrame | None) -> dict[tuple, float]:
    src = slopes if slopes is not None else (df if "slope" in df.columns else None)
    if src is None:
        return {}
    src = src.drop_duplicates(list(by))
    return {tuple(row[list(by)]): float(row["slope"]) for _, row in src.iterrows()}


def plot_convergence(
    ax: Axes,
    df: pd.DataFrame,
    by: Sequence[str],
    *,
    slopes: pd.DataFrame | None = None,
    x: str = "h",
    y: str = "rmse",
    label: Callable[[tuple], str] | None = None,
    style: Callable[[tuple], Mapping[str, Any]] | None = None,
) -> dict[tuple, Any]:
    """Log-log lines of ``y`` against ``x``, one per group of the columns ``by``.

    ``slopes`` (columns ``by`` + ``slope``, as :func:`covder.experiments.convergence.fit_slopes`
    returns) — or a ``slope`` column of ``df`` itself — adds ``m = slope`` to each
    legend label. Groups whose ``y`` is never positive are skipped (they cannot be drawn
    on a log axis).

    Parameters
    ----------
    ax : matplotlib.axes.Axes
        The axes drawn on.
    df : pandas.DataFrame
        Rows with the columns ``by``, ``x`` and ``y``.
    by : sequence of str
        The grouping columns.
    slopes : pandas.DataFrame, optional
        The fitted slopes per group.
    x, y : str, optional
        The columns drawn.
    label : callable, optional
        ``label(key)``: the legend label of a group, ``key`` the tuple of its ``by`` values.
    style : callable, optional
        ``style(key)``: the group's line keyword arguments.

    Returns
    -------
    dict of tuple to Line2D
        The line of each group.

    Examples
    --------
    >>> import os, tempfile
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import matplotlib.pyplot as plt
    >>> import pandas as pd
    >>> from covder.plots.base import plot_convergence
    >>> df = pd.DataFrame({"pair": ["a", "a", "b", "b"], "h": [0.2, 0.1, 0.2, 0.1],
    ...                    "rmse": [0.04, 0.01, 0.0, 0.0]})
    >>> fig, ax = plt.subplots()
    >>> sorted(plot_convergence(ax, df, ["pair"]))  # "b" is never positive
    [('a',)]
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = os.path.join(tmp, "fig.png")
    ...     fig.savefig(path, dpi=40)
    ...     os.path.getsize(path) > 0
    True
    >>> plt.close(fig)
    """
    by = list(by)
    m = _slope_lookup(df, by, slopes)
    lines = {}
    for key, grp in df.groupby(by, sort=True):
        key = key if isinstance(key, tuple) else (key,)
        grp = grp.sort_values(x)
        grp = grp[grp[y] > 0]
        if grp.empty:
            continue
        text = label(key) if label else ", ".join(f"{b}={k}" for b, k in zip(by, key,
                                                                              strict=True))
        slope = m.get(key, np.nan)
        if np.isfinite(slope):
            text += f"  (m = {slope:.2f})".replace("m = -0.00", "m = 0.00")
        kw = {"marker": "o", "markersize": 4}
        kw.update(style(key) if style else {})
        (lines[key],) = ax.plot(grp[x], grp[y], label=text, **kw)
    ax.set_xscale("log")
    ax.set_yscale("log")
    # h spans about one decade: label 1-2-3-5 ticks in plain numbers, not powers of ten
    ax.xaxis.set_major_locator(ticker.LogLocator(subs=(1.0, 2.0, 3.0, 5.0)))
    ax.xaxis.set_major_formatter(ticker.FormatStrFormatter("%g"))
    ax.xaxis.set_minor_formatter(ticker.NullFormatter())
    ax.grid(True, which="major", alpha=0.35)
    ax.grid(True, which="minor", alpha=0.12)
    return lines


# --------------------------------------------------------------------------- 3-D panels
def _eye(view: tuple[float, float]) -> NDArray[np.float64]:
    elev, azim = np.radians(view)
    return np.array([np.cos(elev) * np.cos(azim), np.cos(elev) * np.sin(azim), np.sin(elev)])


def _face_geometry(vertices: NDArray, faces: NDArray):
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces, dtype=np.int64)
    tri = v[f]
    cross = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    normals = cross / np.linalg.norm(cross, axis=1, keepdims=True)
    return v, f, tri, normals, tri.mean(axis=1)


def _spread_faces(bary: NDArray, count: int) -> NDArray[np.int64]:
    """About ``count`` faces spread evenly over a closed, star-shaped surface: the
    faces nearest (in direction from the centroid) to a Fibonacci sphere of points."""
    from scipy.spatial import cKDTree

    d = bary - bary.mean(axis=0)
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    k = np.arange(count) + 0.5
    z = 1 - 2 * k / count
    phi = np.pi * (1 + 5**0.5) * k
    r = np.sqrt(1 - z**2)
    pts = np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=1)
    return np.unique(cKDTree(d).query(pts)[1])


def setup_3d(ax: Axes, v: NDArray, view: tuple[float, float], title: str | None) -> None:
    """Limits, aspect and view of a 3-d axis around the vertices ``v``; no axes drawn."""
    lo, hi = v.min(axis=0), v.max(axis=0)
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_zlim(lo[2], hi[2])
    ax.set_box_aspect(hi - lo, zoom=1.3)
    ax.view_init(*view)
    ax.set_axis_off()
    ax.computed_zorder = False
    if title:
        ax.set_title(title, fontsize=10, pad=0)


def _draw_faces(ax, tri, front, rgba, zorder=1):
    coll = Poly3DCollection(tri[front], facecolors=rgba[front], edgecolors=rgba[front],
                            linewidths=0.15, antialiased=False, zorder=zorder)
    ax.add_collection3d(coll)
    return coll


def plot_face_function(
    ax: Axes,
    vertices: NDArray[np.float64],
    faces: NDArray[np.int64],
    values: NDArray[np.float64],
    *,
    cmap: str = "RdBu_r",
    norm: mcolors.Normalize | None = None,
    symmetric: bool = True,
    view: tuple[float, float] = DEFAULT_VIEW,
    title: str | None = None,
) -> ScalarMappable:
    """Draw a face function on a 3-D Axes as flat face colours.

    Parameters
    ----------
    ax : mpl_toolkits.mplot3d.Axes3D
        A 3-D axes.
    vertices : (n, 3) ndarray
    faces : (m, 3) int ndarray
    values : (m,) ndarray
        The face function.
    cmap : str, optional
        The colour map.
    norm : matplotlib.colors.Normalize, optional
        Overrides the range.
    symmetric : bool, optional
        Centre the colour range on 0 (for eigenfunctions).
    view : (float, float), optional
        The camera's (elevation, azimuth), degrees.
    title : str, optional

    Returns
    -------
    matplotlib.cm.ScalarMappable
        For a colour bar.

    Examples
    --------
    >>> import os, tempfile
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> from covder.plots.base import plot_face_function
    >>> import matplotlib.pyplot as plt
    >>> import covder
    >>> mesh = covder.shapes.icosphere(1)
    >>> fig = plt.figure()
    >>> ax = fig.add_subplot(projection="3d")
    >>> sm = plot_face_function(ax, mesh.vertices, mesh.faces, mesh.barycenters[:, 2])
    >>> bool(sm.norm.vmin == -sm.norm.vmax)  # symmetric about 0
    True
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = os.path.join(tmp, "fig.png")
    ...     fig.savefig(path, dpi=40)
    ...     os.path.getsize(path) > 0
    True
    >>> plt.close(fig)
    """
    v, f, tri, normals, _ = _face_geometry(vertices, faces)
    values = np.asarray(values, dtype=np.float64)
    if values.shape != (f.shape[0],):
        raise ValueError(f"values must have shape ({f.shape[0]},); got {values.shape}")
    if norm is None:
        if symmetric:
            a = float(np.max(np.abs(values))) or 1.0
            norm = mcolors.Normalize(-a, a)
        else:
            norm = mcolors.Normalize(float(values.min()), float(values.max()))
    cm = colormaps[cmap]
    front = normals @ _eye(view) > 0
    _draw_faces(ax, tri, front, cm(norm(values)))
    setup_3d(ax, v, view, title)
    return ScalarMappable(norm=norm, cmap=cm)


def plot_face_field(
    ax: Axes,
    vertices: NDArray[np.float64],
    faces: NDArray[np.int64],
    field: NDArray[np.float64],
    *,
    n_arrows: int = 400,
    arrow_length: float = 0.13,
    cmap: str = "viridis",
    norm: mcolors.Normalize | None = None,
    view: tuple[float, float] = DEFAULT_VIEW,
    title: str | None = None,
) -> ScalarMappable:
    """Draw a face vector field on a 3-D Axes: its norm as face colour and black arrows.

    The arrows sit at about ``n_arrows`` / 2 visible faces spread evenly over the
    surface. Arrow lengths are proportional to the norm, the longest ``arrow_length``
    times the surface's largest extent; arrows are centred on their face's barycenter.

    Parameters
    ----------
    ax : mpl_toolkits.mplot3d.Axes3D
        A 3-D axes.
    vertices : (n, 3) ndarray
    faces : (m, 3) int ndarray
    field : (m, 3) ndarray
        The face field.
    n_arrows : int, optional
        About twice the arrows drawn.
    arrow_length : float, optional
        The longest arrow over the surface's largest extent.
    cmap : str, optional
        The colour map of the norm.
    norm : matplotlib.colors.Normalize, optional
        Fixes the colour range (share one between panels to compare them).
    view : (float, float), optional
        The camera's (elevation, azimuth), degrees.
    title : str, optional

    Returns
    -------
    matplotlib.cm.ScalarMappable
        For a colour bar.

    Examples
    --------
    >>> import os, tempfile
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> from covder.plots.base import plot_face_field
    >>> import matplotlib.pyplot as plt
    >>> import covder
    >>> mesh = covder.shapes.icosphere(1)
    >>> fig = plt.figure()
    >>> ax = fig.add_subplot(projection="3d")
    >>> U = covder.VectorBasis(mesh, 2, n_scalar=10).fields[0]
    >>> sm = plot_face_field(ax, mesh.vertices, mesh.faces, U, n_arrows=40)
    >>> bool(sm.norm.vmax > 0)
    True
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = os.path.join(tmp, "fig.png")
    ...     fig.savefig(path, dpi=40)
    ...     os.path.getsize(path) > 0
    True
    >>> plt.close(fig)
    """
    v, f, tri, normals, bary = _face_geometry(vertices, faces)
    field = np.asarray(field, dtype=np.float64)
    if field.shape != (f.shape[0], 3):
        raise ValueError(f"field must have shape ({f.shape[0]}, 3); got {field.shape}")
    mag = np.linalg.norm(field, axis=1)
    if norm is None:
        norm = mcolors.Normalize(0.0, float(mag.max()) or 1.0)
    cm = colormaps[cmap]
    eye = _eye(view)
    front = normals @ eye > 0
    _draw_faces(ax, tri, front, cm(norm(mag)))
    if n_arrows > 0 and mag.max() > 0:
        idx = _spread_faces(bary, n_arrows)
        idx = idx[normals[idx] @ eye > 0.15]  # skip grazing faces: arrows seen edge-on
        extent = float(np.max(v.max(axis=0) - v.min(axis=0)))
        vec = field[idx] * (arrow_length * extent / mag.max())
        base = bary[idx] + 0.01 * extent * normals[idx]  # lift off the surface
        ax.quiver(*base.T, *vec.T, pivot="middle", arrow_length_ratio=0.35, color="k",
                  linewidths=0.7, normalize=False, zorder=2)
    setup_3d(ax, v, view, title)
    return ScalarMappable(norm=norm, cmap=cm)


def colorbar(fig: Figure, mappable, ax, label: str | None = None, *, shrink: float = 0.55,
             fraction: float = 0.06, aspect: float = 18, labelsize: float = 7,
             fontsize: float = 8):
    """A horizontal colour bar under ``ax`` in the figures' style; returns it."""
    cb = fig.colorbar(mappable, ax=ax, orientation="horizontal", shrink=shrink,
                      fraction=fraction, pad=0.0, aspect=aspect)
    cb.ax.tick_params(labelsize=labelsize)
    if label:
        cb.set_label(label, fontsize=fontsize)
    return cb


def save_figure(fig: Figure, path: str | os.PathLike, dpi: int) -> None:
    """Write ``fig`` to ``path`` atomically, in the format of its extension (png default)."""
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=dpi, format=os.path.splitext(os.fspath(path))[1][1:] or "png")


# --------------------------------------------------------------------------- figures
def _n_scalar_label(n: int) -> str:
    return "full resolution" if int(n) == 0 else f"$N_f$ = {int(n)}"


def fig03(
    table: pd.DataFrame,
    fields: Mapping[str, NDArray],
    path: str | os.PathLike,
    *,
    slopes: pd.DataFrame | None = None,
    n_scalar: int | None = None,
    dpi: int = 150,
) -> Figure:
    """Figure 3: convergence of ∇̃_U V to the analytic ∇_U V on the unit sphere.

    Parameters
    ----------
    table : pandas.DataFrame
        The rows of :func:`covder.experiments.convergence.sphere_convergence_level` for all
        levels (columns level, faces, h, pair, n_scalar, rmse).
    fields : mapping of str to ndarray
        ``vertices``, ``faces``, ``U``, ``V``, ``reference``, ``ours`` of the densest mesh.
    path : str or os.PathLike
        The image written.
    slopes : pandas.DataFrame, optional
        :func:`~covder.experiments.convergence.fit_slopes` by (pair, n_scalar).
    n_scalar : int, optional
        The N_f of "ours", for its title.
    dpi : int, optional

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import os, tempfile
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import covder
    >>> from covder.experiments.convergence import sphere_convergence_level
    >>> from covder.plots.base import fig03
    >>> mesh = covder.shapes.icosphere(1)
    >>> rows, fields = sphere_convergence_level(mesh, covder.ScalarBasis(mesh, 10), [10], 1)
    >>> fields.update(vertices=mesh.vertices, faces=mesh.faces)

    Drawing the whole figure takes seconds (its layout), so it is not run here:

    >>> with tempfile.TemporaryDirectory() as tmp:  # doctest: +SKIP
    ...     path = os.path.join(tmp, "fig.png")
    ...     _ = fig03(rows, fields, path, dpi=30)
    ...     os.path.getsize(path) > 0
    True
    """
    fig = Figure(figsize=(14.5, 6.4), layout="constrained")
    left, right = fig.subfigures(1, 2, width_ratios=[1.05, 1.0], wspace=0.02)
    ax = left.subplots()
    settings = sorted(table["n_scalar"].unique())
    reduced = [n for n in settings if n != 0]
    palette = colormaps["plasma"](np.linspace(0.05, 0.8, max(len(reduced), 1)))
    color = {n: palette[i] for i, n in enumerate(reduced)} | {0: "0.35"}
    markers = {"paper": "o", "generic": "s"}

    def style(key):
        pair, n = key
        return {"color": color[n], "linestyle": "--" if n == 0 else "-",
                "marker": markers.get(pair, "^"),
                "markerfacecolor": "white" if pair != "paper" else color[n]}

    plot_convergence(ax, table, ["pair", "n_scalar"], slopes=slopes, style=style,
                     label=lambda k: f"{k[0]}, {_n_scalar_label(k[1])}")
    levels = sorted(table["level"].unique())
    ax.set_xlabel("mean edge length $h$")
    ax.set_ylabel(r"RMSE of $\tilde\nabla_U V - \nabla_U V$")
    ax.set_title(r"Unit sphere: $\tilde\nabla_U V$ against the analytic $\nabla_U V$"
                 f"\n(levels {levels[0]}–{levels[-1]}, up to {int(table['faces'].max()):,} "
                 "faces)", fontsize=11)
    ax.legend(fontsize=8.5, loc="upper center", bbox_to_anchor=(0.5, -0.11), ncol=2,
              frameon=False, title="pair, setting (m = log-log slope)", title_fontsize=8.5)

    v, f = fields["vertices"], fields["faces"]
    axes = right.subplots(2, 2, subplot_kw={"projection": "3d"})
    right.suptitle(f"Densest mesh ({f.shape[0]:,} faces), paper pair", fontsize=11)
    shared = mcolors.Normalize(0.0, float(max(np.linalg.norm(fields[k], axis=1).max()
                                              for k in ("reference", "ours"))))
    ours = "ours " + (rf"$\tilde\nabla_U V$, $N_f$ = {n_scalar}" if n_scalar
                      else r"$\tilde\nabla_U V$")
    panels = [("U", r"$U$ = rotation about $x$", None),
              ("V", r"$V = \nabla z$", None),
              ("reference", r"analytic $\nabla_U V$", shared),
              ("ours", ours, shared)]
    for a, (key, title, norm) in zip(axes.ravel(), panels, strict=True):
        sm = plot_face_field(a, v, f, fields[key], norm=norm, title=title)
        colorbar(right, sm, a, "norm")
    save_figure(fig, path, dpi)
    return fig


def fig04(
    table: pd.DataFrame,
    fields: Mapping[str, NDArray],
    path: str | os.PathLike,
    *,
    slopes: pd.DataFrame | None = None,
    n_scalar: int | None = None,
    dpi: int = 150,
) -> Figure:
    """Figure 4: Properties 4–7 of the covariant derivative under refinement.

    Property 3 (exact by construction) is stated as its largest RMSE instead of drawn.

    Parameters
    ----------
    table : pandas.DataFrame
        The rows of :func:`covder.experiments.convergence.ellipsoid_properties_level` for
        all levels (columns level, faces, h, property, rmse).
    fields : mapping of str to ndarray
        ``vertices``, ``faces``, ``U``, ``V``, ``W``, ``f``, ``g`` of the densest mesh.
    path : str or os.PathLike
        The image written.
    slopes : pandas.DataFrame, optional
        :func:`~covder.experiments.convergence.fit_slopes` by property.
    n_scalar : int, optional
        The N_f, for the title.
    dpi : int, optional

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import os, tempfile
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import covder
    >>> from covder.experiments.convergence import ellipsoid_properties_level
    >>> from covder.plots.base import fig04
    >>> mesh = covder.shapes.icosphere(1)
    >>> vector = covder.VectorBasis(mesh, 10, n_scalar=10)
    >>> rows, fields = ellipsoid_properties_level(mesh, vector, vector.scalar, 1)
    >>> fields.update(vertices=mesh.vertices, faces=mesh.faces)

    Drawing the whole figure takes seconds (its layout), so it is not run here:

    >>> with tempfile.TemporaryDirectory() as tmp:  # doctest: +SKIP
    ...     path = os.path.join(tmp, "fig.png")
    ...     _ = fig04(rows, fields, path, dpi=30)
    ...     os.path.getsize(path) > 0
    True
    """
    fig = Figure(figsize=(15.5, 6.4), layout="constrained")
    left, right = fig.subfigures(1, 2, width_ratios=[1.0, 1.25], wspace=0.02)
    ax = left.subplots()
    props = table[table["property"] != 3]
    colors = dict(zip([4, 5, 6, 7], colormaps["tab10"].colors, strict=False))
    plot_convergence(ax, props, ["property"], slopes=slopes,
                     label=lambda k: f"({k[0]}) {PROPERTY_NAMES.get(k[0], '')}",
                     style=lambda k: {"color": colors.get(k[0], "k")})
    ax.set_xlabel("mean edge length $h$")
    ax.set_ylabel("RMSE of left-hand minus right-hand side")
    ns = f", $N_f$ = {n_scalar}" if n_scalar else ""
    p3 = table.loc[table["property"] == 3, "rmse"]
    p3_text = (f"\n(3) linearity holds to round-off: RMSE ≤ {p3.max():.1e} at every level"
               if len(p3) else "")
    ax.set_title(f"Ellipsoid: Properties 4–7 under refinement{ns}{p3_text}", fontsize=11)
    ax.legend(fontsize=9, loc="upper center", bbox_to_anchor=(0.5, -0.11), ncol=2,
              frameon=False, title="property (m = log-log slope)", title_fontsize=9)

    v, f = fields["vertices"], fields["faces"]
    axes = right.subplots(2, 3, subplot_kw={"projection": "3d"})
    right.suptitle(f"Densest mesh ({f.shape[0]:,} faces)", fontsize=11)
    paper_form = {"U": 4, "V": 3, "W": 1}  # 1-based, as the paper counts them
    for a, key in zip(axes[0], ("U", "V", "W"), strict=True):
        form = int(fields[f"index_{key}"]) + 1 if f"index_{key}" in fields else paper_form[key]
        title = f"${key}$ (eigen 1-form {form})"
        sm = plot_face_field(a, v, f, fields[key], title=title)
        colorbar(right, sm, a, "norm")
    for a, (key, title) in zip(axes[1, :2], [("f", "$f$ (eigenfunction 8)"),
                                             ("g", "$g$ (eigenfunction 10)")], strict=True):
        sm = plot_face_function(a, v, f, fields[key], title=title)
        colorbar(right, sm, a)
    text_ax = axes[1, 2]
    text_ax.remove()
    text_ax = right.add_subplot(2, 3, 6)
    text_ax.set_axis_off()
    lines = [f"({p}) {PROPERTY_NAMES[p]}\n      {eq}" for p, eq in _PROPERTY_EQUATIONS.items()]
    text_ax.text(0.0, 0.95, "\n".join(lines), va="top", ha="left", fontsize=8.5,
                 transform=text_ax.transAxes, linespacing=1.6)
    save_figure(fig, path, dpi)
    return fig
