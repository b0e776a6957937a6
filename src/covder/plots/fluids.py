"""Figures and animations of the fluid experiments (Section 5.3, Figures 13-16, and the
viscous flows beyond the paper).

Everything here reads saved results — the tables and arrays that the functions of
:mod:`covder.fluids` return and the workflow writes — and only draws. Figures use
:class:`matplotlib.figure.Figure` with the Agg canvas (pyplot's backend is never
touched); surfaces are flat-coloured triangles (:func:`covder.plots.base.plot_face_function`
style, the faces turned towards the camera) coloured by vorticity on a symmetric
red-blue scale. PNGs and GIFs are written atomically: to a temporary file in the
destination folder, then renamed.

Animations (:func:`animate_vorticity`) build the surface once and only recolour it
per frame, and go through :class:`matplotlib.animation.PillowWriter`.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd
from matplotlib import colormaps
from matplotlib import colors as mcolors
from matplotlib.axes import Axes
from matplotlib.cm import ScalarMappable
from matplotlib.figure import Figure
from mpl_toolkits.mplot3d.art3d import Poly3DCollection
from numpy.typing import NDArray

from covder.core.io import atomic_path
from covder.plots.base import colorbar, plot_convergence, save_figure, setup_3d

__all__ = [
    "view_towards",
    "plot_vorticity",
    "fig_steady_states",
    "fig13_periodic",
    "fig_vortices",
    "fig_viscosity",
    "animate_vorticity",
    "SPHERE_VIEW",
]

#: (elevation, azimuth) for the sphere flows: the rotation axis z tilted towards us
SPHERE_VIEW = (35.0, -60.0)
VORTICITY_CMAP = "RdBu_r"


# --------------------------------------------------------------------------- helpers
def view_towards(normal: NDArray | Sequence[float], lift: float = 20.0) -> tuple[float, float]:
    """The camera angles looking at a surface point from outside, raised by ``lift``.

    Parameters
    ----------
    normal : (3,) array_like
        The point's outward normal.
    lift : float, optional
        Degrees added to the elevation.

    Returns
    -------
    (float, float)
        (elevation, azimuth) in degrees.

    Examples
    --------
    >>> from covder.plots.fluids import view_towards
    >>> tuple(round(a, 6) for a in view_towards((1.0, 0.0, 0.0)))
    (20.0, 0.0)
    """
    n = np.asarray(normal, dtype=np.float64)
    n = n / np.linalg.norm(n)
    elev = float(np.degrees(np.arcsin(np.clip(n[2], -1, 1))))
    azim = float(np.degrees(np.arctan2(n[1], n[0])))
    return float(np.clip(elev + lift, -89.0, 89.0)), azim


def _eye(view: tuple[float, float]) -> NDArray[np.float64]:
    elev, azim = np.radians(view)
    return np.array([np.cos(elev) * np.cos(azim), np.cos(elev) * np.sin(azim), np.sin(elev)])


def _surface(ax: Axes, vertices: NDArray, faces: NDArray, view: tuple[float, float]):
    """Add the camera-facing triangles to a 3-D Axes; returns (collection, mask)."""
    v = np.asarray(vertices, dtype=np.float64)
    tri = v[np.asarray(faces, dtype=np.int64)]
    nrm = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    front = nrm @ _eye(view) > 0
    coll = Poly3DCollection(tri[front], linewidths=0.1, antialiased=False)
    ax.add_collection3d(coll)
    setup_3d(ax, v, view, None)
    return coll, front


def _norm(values: NDArray, limit: float | None = None) -> mcolors.Normalize:
    a = float(limit) if limit is not None else float(np.quantile(np.abs(values), 0.995))
    a = a if a > 0 else 1.0
    return mcolors.Normalize(-a, a)


def _colour(coll: Poly3DCollection, values: NDArray, front: NDArray,
            norm: mcolors.Normalize) -> None:
    rgba = colormaps[VORTICITY_CMAP](norm(np.asarray(values)[front]))
    coll.set_facecolor(rgba)
    coll.set_edgecolor(rgba)


def plot_vorticity(
    ax: Axes,
    vertices: NDArray[np.float64],
    faces: NDArray[np.int64],
    vorticity: NDArray[np.float64],
    *,
    norm: mcolors.Normalize | None = None,
    view: tuple[float, float] = SPHERE_VIEW,
    title: str | None = None,
    points: NDArray | None = None,
) -> ScalarMappable:
    """Draw a vorticity face function on a 3-D Axes (symmetric red-blue scale).

    Parameters
    ----------
    ax : mpl_toolkits.mplot3d.Axes3D
        A 3-D axes.
    vertices : (n, 3) ndarray
    faces : (F, 3) int ndarray
    vorticity : (F,) ndarray
        ω per face.
    norm : matplotlib.colors.Normalize, optional
        Fixes the scale (default ±99.5 % quantile of ``|ω|``).
    view : (float, float), optional
        The camera's (elevation, azimuth), degrees.
    title : str, optional
    points : (k, 3) ndarray, optional
        Points drawn on top, e.g. tracked vortex cores.

    Returns
    -------
    matplotlib.cm.ScalarMappable
        For a colour bar.

    Examples
    --------
    >>> import os, tempfile
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> from covder.plots.fluids import plot_vorticity
    >>> import matplotlib.pyplot as plt
    >>> import covder
    >>> mesh = covder.shapes.icosphere(1)
    >>> fig = plt.figure()
    >>> ax = fig.add_subplot(projection="3d")
    >>> sm = plot_vorticity(ax, mesh.vertices, mesh.faces, mesh.barycenters[:, 2],
    ...                     points=mesh.vertices[:2])
    >>> bool(sm.norm.vmin == -sm.norm.vmax)
    True
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = os.path.join(tmp, "fig.png")
    ...     fig.savefig(path, dpi=40)
    ...     os.path.getsize(path) > 0
    True
    >>> plt.close(fig)
    """
    values = np.asarray(vorticity, dtype=np.float64)
    if values.shape != (np.asarray(faces).shape[0],):
        raise ValueError(f"vorticity must have shape ({np.asarray(faces).shape[0]},); "
                         f"got {values.shape}")
    norm = _norm(values) if norm is None else norm
    coll, front = _surface(ax, vertices, faces, view)
    _colour(coll, values, front, norm)
    ax.computed_zorder = False
    if points is not None and len(points):
        p = np.atleast_2d(points)
        ax.plot(*p.T, color="k", lw=1.0, zorder=5)
    if title:
        ax.set_title(title, fontsize=9, pad=0)
    return ScalarMappable(norm=norm, cmap=colormaps[VORTICITY_CMAP])


def _colorbar(fig, mappable, ax, label: str = "vorticity") -> None:
    colorbar(fig, mappable, ax, label, shrink=0.6, fraction=0.05, aspect=20)



def _snapshots(n_frames: int, count: int) -> list[int]:
    return sorted({int(round(i)) for i in np.linspace(0, n_frames - 1, count)})


# --------------------------------------------------------------------------- figures
def fig_steady_states(table: pd.DataFrame, path: str | os.PathLike, *,
                      target: float = 5e-5, dpi: int = 150) -> Figure:
    """Steady-state residuals ``mean‖P_curl(∇̃_U U)‖ / mean‖U‖`` against the mean edge length.

    The Killing field for each N_f (left), and every field at the largest N_f (right).

    Parameters
    ----------
    table : pandas.DataFrame
        Rows of :func:`covder.experiments.fluids.steady_states` for all levels.
    path : str or os.PathLike
        The image written.
    target : float, optional
        Drawn as a dotted line.
    dpi : int, optional

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import os, tempfile
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import pandas as pd
    >>> import covder
    >>> from covder.experiments.fluids import steady_states
    >>> from covder.plots.fluids import fig_steady_states
    >>> table = pd.concat([steady_states(covder.ScalarBasis(covder.shapes.icosphere(level), 20),
    ...                                  n_scalars=(16,), degrees=(2,), level=level)
    ...                    for level in (1, 2)])

    Drawing the whole figure takes seconds (its layout), so it is not run here:

    >>> with tempfile.TemporaryDirectory() as tmp:  # doctest: +SKIP
    ...     path = os.path.join(tmp, "fig.png")
    ...     _ = fig_steady_states(table, path, dpi=30)
    ...     os.path.getsize(path) > 0
    True
    """

    fig = Figure(figsize=(11.5, 4.6), layout="constrained")
    left, right = fig.subplots(1, 2)
    kill = table[table["field"] == "killing"]
    ns = sorted(kill["n_scalar"].unique())
    colours = colormaps["viridis"](np.linspace(0.0, 0.85, max(len(ns), 1)))
    plot_convergence(left, kill, ["n_scalar"], y="residual",
                     label=lambda k: f"$N_f$ = {k[0]}",
                     style=lambda k: {"color": colours[ns.index(k[0])]})
    left.set_title("Killing field on the unit sphere", fontsize=10)
    nmax = max(ns)
    sub = table[table["n_scalar"] == nmax]
    plot_convergence(right, sub, ["field", "degree"], y="residual",
                     label=lambda k: k[0] if k[0] == "killing" else f"{k[0]}, ℓ = {k[1]}")
    right.set_title(f"steady fields, $N_f$ = {nmax}", fontsize=10)
    for ax in (left, right):
        ax.axhline(target, color="0.3", ls=":", lw=1)
        ax.set_xlabel("mean edge length $h$")
        ax.set_ylabel(r"mean$\|P_{curl}(\tilde\nabla_U U)\|$ / mean$\|U\|$")
        ax.legend(fontsize=7.5, frameon=False)
    save_figure(fig, path, dpi)
    return fig


def _method_label(method: str) -> str:
    return {"RK45": "RK45 (ode45)", "DOP853": "DOP853",
            "exponential": "exponential", "exponential-skew": "exponential (skew)"}.get(
                method, method)


def fig13_periodic(
    frames: pd.DataFrame,
    summary: pd.DataFrame,
    arrays: Mapping[str, NDArray],
    path: str | os.PathLike,
    *,
    method: str | None = None,
    n_snapshots: int = 4,
    view: tuple[float, float] = SPHERE_VIEW,
    dpi: int = 150,
) -> Figure:
    """Figure 13: the periodic flow on the sphere.

    Top: vorticity snapshots of ``method`` (default: the last of the summary's methods).
    Bottom: the kinetic energy ratio and the paper's ratio ∫‖U(t)‖/∫‖U(0)‖ for every
    method; the vorticity histograms of the first and last frames; the best-fit rotation
    angle against the prediction (1 - 2/λ)Ωt with the misfit after rotating.

    Parameters
    ----------
    frames, summary : pandas.DataFrame
        :meth:`covder.experiments.fluids.PeriodicFlow.rotation`'s tables.
    arrays : mapping of str to ndarray
        Its arrays.
    path : str or os.PathLike
        The image written.
    method : str, optional
        The run whose snapshots are drawn.
    n_snapshots : int, optional
    view : (float, float), optional
        The camera's (elevation, azimuth), degrees.
    dpi : int, optional

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import os, tempfile
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> from covder.plots.fluids import fig13_periodic
    >>> import covder
    >>> from covder.experiments import fluids as fx
    >>> basis = covder.VectorBasis(covder.shapes.icosphere(1), 10, n_scalar=20)
    >>> model = covder.fluids.FluidModel.build(basis)
    >>> flow = fx.periodic_flow(model, ("exponential-skew",), n_frames=3, periods=0.1)
    >>> frames, summary, arrays = flow.rotation(fit_degree=2)

    Drawing the whole figure takes seconds (its layout), so it is not run here:

    >>> with tempfile.TemporaryDirectory() as tmp:  # doctest: +SKIP
    ...     path = os.path.join(tmp, "fig.png")
    ...     _ = fig13_periodic(frames, summary, arrays, path, n_snapshots=2, dpi=30)
    ...     os.path.getsize(path) > 0
    True
    """

    from covder.apps.fluids import method_tag  # the fluids package only where it is named

    methods = list(summary["method"])
    method = methods[-1] if method is None else method
    tag = method_tag(method)
    V = np.asarray(arrays[f"vorticity_{tag}"], dtype=np.float64)
    v, f, times = arrays["vertices"], arrays["faces"], np.asarray(arrays["times"])
    fig = Figure(figsize=(13.0, 7.4), layout="constrained")
    top, bottom = fig.subfigures(2, 1, height_ratios=[1.0, 0.95])
    idx = _snapshots(len(times), n_snapshots)
    axes = top.subplots(1, len(idx), subplot_kw={"projection": "3d"})
    norm = _norm(V[0])
    for ax, i in zip(np.atleast_1d(axes), idx, strict=True):
        sm = plot_vorticity(ax, v, f, V[i], norm=norm, view=view, title=f"t = {times[i]:.2f}")
    _colorbar(top, sm, list(np.atleast_1d(axes)))
    row = summary[summary["method"] == method].iloc[0]
    top.suptitle(f"Periodic Euler flow on the unit sphere ({int(row['n_faces']):,} faces, "
                 f"$N_D$ = {int(row['n_vector'])}, $N_f$ = {int(row['n_scalar'])}, "
                 f"ℓ = {int(row['degree'])}): vorticity, {_method_label(method)}", fontsize=10)
    a1, a2, a3 = bottom.subplots(1, 3)
    for m in methods:
        fr = frames[frames["method"] == m]
        (line,) = a1.plot(fr["time"], fr["energy_ratio"], lw=1.4,
                          label=f"{_method_label(m)}: ∫‖U‖²")
        a1.plot(fr["time"], fr["norm_ratio"], lw=1.0, ls="--", color=line.get_color(),
                label=f"{_method_label(m)}: ∫‖U‖ (paper)")
    a1.set_xlabel("time")
    a1.set_ylabel("ratio to t = 0")
    a1.set_title("relative kinetic energy", fontsize=10)
    a1.legend(fontsize=7, frameon=False)
    a1.ticklabel_format(axis="y", useOffset=False)
    area = np.linalg.norm(np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]]), axis=1) / 2
    bins = np.linspace(min(V[0].min(), V[-1].min()), max(V[0].max(), V[-1].max()), 60)
    a2.hist(V[0], bins=bins, weights=area, alpha=0.55, color="tab:blue", label="first frame")
    a2.hist(V[-1], bins=bins, weights=area, alpha=0.55, color="tab:red", label="last frame")
    a2.set_xlabel("vorticity")
    a2.set_ylabel("area")
    a2.set_title(f"vorticity histogram: $W_1$ / spread = {row['wasserstein_relative']:.2e}",
                 fontsize=10)
    a2.legend(fontsize=7.5, frameon=False)
    fr = frames[frames["method"] == method]
    a3.plot(fr["time"], np.unwrap(fr["angle"]), label="best-fit rotation angle")
    a3.plot(fr["time"], np.unwrap(fr["predicted_angle"]), ls="--", color="0.3",
            label=r"$(1 - 2/\lambda)\,\Omega t$")
    a3.set_xlabel("time")
    a3.set_ylabel("angle (rad)")
    tw = a3.twinx()
    tw.plot(fr["time"], fr["misfit"], color="tab:red", lw=1.0, label="misfit after rotation")
    tw.set_ylabel("relative misfit", color="tab:red")
    tw.tick_params(axis="y", colors="tab:red", labelsize=7)
    a3.set_title("vorticity moves by a pure rotation", fontsize=10)
    h1, l1 = a3.get_legend_handles_labels()
    h2, l2 = tw.get_legend_handles_labels()
    a3.legend(h1 + h2, l1 + l2, fontsize=7, frameon=False, loc="upper left")
    save_figure(fig, path, dpi)
    return fig


def fig_vortices(
    panels: Sequence[tuple[str, pd.DataFrame, pd.DataFrame, Mapping[str, NDArray]]],
    path: str | os.PathLike,
    *,
    n_snapshots: int = 4,
    view: tuple[float, float] | None = None,
    dpi: int = 150,
) -> Figure:
    """Figures 14-16: vorticity snapshots and the configuration's measure per vortex run.

    For each ``(title, frames, summary, arrays)`` of
    :func:`covder.experiments.fluids.vortex_flow`, a row of vorticity snapshots with the
    tracked cores' paths so far, and a plot of the configuration's measure over time
    (pair angle and separation, path length, pair midpoints, triangle angle, shape and
    number of distinct cores) with the peak vorticities. The camera looks at the start
    region unless ``view`` is given.

    Parameters
    ----------
    panels : sequence of (str, DataFrame, DataFrame, mapping)
        One row of the figure per run.
    path : str or os.PathLike
        The image written.
    n_snapshots : int, optional
    view : (float, float), optional
        The camera's (elevation, azimuth), degrees.
    dpi : int, optional

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import os, tempfile
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> from covder.plots.fluids import fig_vortices
    >>> import covder
    >>> from covder.experiments import fluids as fx
    >>> basis = covder.VectorBasis(covder.shapes.icosphere(1), 10, n_scalar=20)
    >>> model = covder.fluids.FluidModel.build(basis)
    >>> run = fx.vortex_flow(model, "counter-rotating pair", (0, 0, 1), (1, 0, 0), 0.6, 0.1,
    ...                      n_frames=3)

    Drawing the whole figure takes seconds (its layout), so it is not run here:

    >>> with tempfile.TemporaryDirectory() as tmp:  # doctest: +SKIP
    ...     path = os.path.join(tmp, "fig.png")
    ...     _ = fig_vortices([("pair", *run)], path, n_snapshots=2, dpi=30)
    ...     os.path.getsize(path) > 0
    True
    """
    fig = Figure(figsize=(3.0 * (n_snapshots + 1.3), 3.3 * len(panels)), layout="constrained")
    rows = fig.subfigures(len(panels), 1) if len(panels) > 1 else [fig]
    for sub, (title, frames, summary, arrays) in zip(rows, panels, strict=True):
        V = np.asarray(arrays["vorticity"], dtype=np.float64)
        v, f, times = arrays["vertices"], arrays["faces"], np.asarray(arrays["times"])
        pos = np.asarray(arrays["positions"])
        cam = view if view is not None else view_towards(np.asarray(arrays["frame"])[3])
        idx = _snapshots(len(times), n_snapshots)
        axes = sub.subplots(1, len(idx) + 1, width_ratios=[1.0] * len(idx) + [1.3])
        norm = _norm(V[0])
        panels3d = []
        for k, i in enumerate(idx):
            axes[k].remove()
            ax = sub.add_subplot(1, len(idx) + 1, k + 1, projection="3d")
            sm = plot_vorticity(ax, v, f, V[i], norm=norm, view=cam, title=f"t = {times[i]:.2f}")
            # the whole model in view (the default zoom crops an elongated scan)
            ax.set_box_aspect(np.ptp(v, axis=0), zoom=1.0)
            lift = 0.01 * np.ptp(v, axis=0).max() * np.asarray(arrays["frame"])[3]
            for j in range(pos.shape[1]):
                ax.plot(*(pos[: i + 1, j] + lift).T, color="k", lw=0.9, zorder=5)
            panels3d.append(ax)
        _colorbar(sub, sm, panels3d)
        ax = axes[-1]
        kind = summary["kind"].iloc[0]
        if kind == "colliding pairs" and "pair_a_u" in frames:
            _collision_paths(ax, frames, summary.iloc[0])
            row = summary.iloc[0]
            sub.suptitle(f"{title} ({int(row['n_faces']):,} faces, $N_D$ = "
                         f"{int(row['n_vector'])}, $N_f$ = {int(row['n_scalar'])}, "
                         f"{_method_label(row['method'])})", fontsize=10)
            continue
        if "angle" in frames:
            angle = frames["angle"]
            if "cores" in frames:  # a triangle's angle only while its three cores are apart
                angle = angle.where(frames["cores"] >= pos.shape[1])
            ax.plot(frames["time"], angle, label="rotation angle (rad)")
        if "separation" in frames:
            ax.plot(frames["time"], frames["separation"] / frames["separation"].iloc[0],
                    label="separation / initial")
        if "path_length" in frames:
            ax.plot(frames["time"], frames["path_length"], label="midpoint path length")
        if "v_upper" in frames:
            ax.plot(frames["time"], frames["v_upper"], label="upper pair, $e_2$ coordinate")
            ax.plot(frames["time"], frames["v_lower"], label="lower pair, $e_2$ coordinate")
        if "side_ratio" in frames:
            ax.plot(frames["time"], frames["side_ratio"], label="shortest / longest side")
        if "cores" in frames:
            ax.step(frames["time"], frames["cores"], where="post", ls="--",
                    label="distinct cores (vorticity maxima)")
        peaks = [c for c in frames.columns if c.startswith("peak_")]
        tw = ax.twinx()
        for c in peaks:
            tw.plot(frames["time"], np.abs(frames[c]) / abs(frames[c].iloc[0]), color="0.6",
                    lw=0.8)
        tw.set_ylabel("|peak vorticity| / initial (grey)", fontsize=8)
        tw.tick_params(labelsize=7)
        ax.set_xlabel("time")
        ax.legend(fontsize=7, frameon=False, loc="upper left")
        ax.set_title(kind, fontsize=9)
        row = summary.iloc[0]
        sub.suptitle(f"{title} ({int(row['n_faces']):,} faces, $N_D$ = {int(row['n_vector'])}, "
                     f"$N_f$ = {int(row['n_scalar'])}, {_method_label(row['method'])})",
                     fontsize=10)
    save_figure(fig, path, dpi)
    return fig


def _collision_paths(ax: Axes, frames: pd.DataFrame, row: pd.Series) -> None:
    """The colliding pairs in the tangent plane (e1, e2) of the start: each core's path
    (+ red, − blue), the incoming pairs' midpoints and the outgoing pairs' (grey), the
    collision marked, the turn angles and partners in the title."""
    signs = (1, -1, 1, -1)  # vortex_layout("colliding pairs")
    tc = row.get("t_collision", np.nan)
    at = int(np.argmin(np.abs(frames["time"] - tc))) if np.isfinite(tc) else None
    for j, sg in enumerate(signs):
        u, v = frames[f"u_{j}"], frames[f"v_{j}"]
        ax.plot(u, v, color="tab:red" if sg > 0 else "tab:blue", lw=1.0)
        ax.plot(u.iloc[0], v.iloc[0], "o", ms=3, color="k")
        ax.annotate(str(j), (u.iloc[0], v.iloc[0]), fontsize=7, xytext=(2, 2),
                    textcoords="offset points")
        if at is not None:
            ax.plot(u.iloc[at], v.iloc[at], "x", ms=5, color="k")
    before = frames["time"] <= (tc if np.isfinite(tc) else np.inf)
    for pair, keep, style in (("pair_a", before, "-"), ("pair_b", before, "-"),
                              ("upper", ~before, "--"), ("lower", ~before, "--")):
        ax.plot(frames[f"{pair}_u"][keep], frames[f"{pair}_v"][keep], style, color="0.5",
                lw=1.4)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("$e_1$")
    ax.set_ylabel("$e_2$")
    ax.tick_params(labelsize=7)
    if np.isfinite(tc) and np.isfinite(row.get("turn_0", np.nan)):
        turns = [row[f"turn_{j}"] for j in range(4)]
        ax.set_title(f"paths; collision (×) at t = {tc:.2f}, partners after "
                     f"{row['partners_end']}\nturns {min(turns):.0f}°–{max(turns):.0f}° "
                     f"(expected 90°): before {row['direction_a_before']:.0f}° / "
                     f"{row['direction_b_before']:.0f}°, after "
                     f"{row['direction_upper_after']:.0f}° / "
                     f"{row['direction_lower_after']:.0f}°", fontsize=8)
    else:
        ax.set_title("paths; the partners never swap", fontsize=8)


_OPERATOR_LABEL = {"none": "inviscid", "deformation": r"$2\,\mathrm{div}\,\mathrm{Def}$",
                   "hodge": "Hodge Laplacian"}


def _run_label(operator: str, viscosity: float) -> str:
    if operator == "none":
        return "inviscid (ν = 0)"
    return f"{_OPERATOR_LABEL.get(operator, operator)}, ν = {viscosity:g}"


def fig_viscosity(
    frames: pd.DataFrame,
    rates: pd.DataFrame,
    arrays: Mapping[str, NDArray],
    path: str | os.PathLike,
    *,
    method: str | None = None,
    view: tuple[float, float] = SPHERE_VIEW,
    dpi: int = 150,
) -> Figure:
    """Viscous against inviscid flow on the unit sphere.

    From the saved results of :meth:`covder.experiments.fluids.PeriodicFlow.decay`
    (``frames``, ``arrays``) and :func:`covder.experiments.fluids.viscous_decay_rates`
    (``rates``). Top: vorticity snapshots of the inviscid run and of the largest ν with
    each viscous operator (``method``, default the first of the frames; one colour
    scale, the inviscid first frame's). Bottom: the energy ratio of every run against
    the continuum curve (dashed); the rotation and perturbation parts of the energy (log
    scale; the deformation operator keeps the rotation); the single-mode decay rates
    over ν against ℓ(ℓ+1) - 2 (deformation) and ℓ(ℓ+1) (Hodge).

    Parameters
    ----------
    frames : pandas.DataFrame
    rates : pandas.DataFrame
    arrays : mapping of str to ndarray
        The three results of :func:`covder.experiments.fluids.viscosity_experiment`.
    path : str or os.PathLike
        The image written.
    method : str, optional
        The integrator whose runs are drawn.
    view : (float, float), optional
        The camera's (elevation, azimuth), degrees.
    dpi : int, optional

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> import os, tempfile
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> from covder.plots.fluids import fig_viscosity
    >>> import covder
    >>> from covder.experiments import fluids as fx
    >>> basis = covder.VectorBasis(covder.shapes.icosphere(1), 10, n_scalar=20)
    >>> model = covder.fluids.FluidModel.build(basis)
    >>> frames, rates, arrays = fx.viscosity_experiment(
    ...     model, (0.0, 0.05), operators=("deformation",), degrees=(1, 2), rate_t_end=0.1,
    ...     rate_frames=3, n_snapshots=2, n_frames=3, periods=0.1)

    Drawing the whole figure takes seconds (its layout), so it is not run here:

    >>> with tempfile.TemporaryDirectory() as tmp:  # doctest: +SKIP
    ...     path = os.path.join(tmp, "fig.png")
    ...     _ = fig_viscosity(frames, rates, arrays, path, dpi=30)
    ...     os.path.getsize(path) > 0
    True
    """

    from covder.apps.fluids import method_tag

    methods = list(dict.fromkeys(frames["method"]))
    method = methods[0] if method is None else method
    fr = frames[frames["method"] == method]
    runs = list(dict.fromkeys(zip(fr["operator"], fr["viscosity"], strict=True)))
    numax = max(nu for _, nu in runs)
    shown = [r for r in runs if r[0] == "none" or r[1] == numax]
    v, f = arrays["vertices"], arrays["faces"]
    times = np.asarray(arrays["times"])
    snaps = np.asarray(arrays["snapshot_index"], dtype=np.int64)
    fig = Figure(figsize=(max(3.0 * len(snaps) + 0.5, 13.0), 2.7 * len(shown) + 3.6),
                 layout="constrained")
    top, bottom = fig.subfigures(2, 1, height_ratios=[2.7 * len(shown), 3.6])
    grid = np.atleast_2d(top.subplots(len(shown), len(snaps), squeeze=False,
                                      subplot_kw={"projection": "3d"}))
    norm = None
    sm = None
    for axes, (op, nu) in zip(grid, shown, strict=True):
        V = np.asarray(arrays[f"vorticity_{op}_{method_tag(method)}_nu{nu:g}"],
                       dtype=np.float64)
        norm = _norm(V[0]) if norm is None else norm
        for ax, j, i in zip(axes, range(len(snaps)), snaps, strict=True):
            sm = plot_vorticity(ax, v, f, V[j], norm=norm, view=view,
                                title=f"{_run_label(op, nu)}\nt = {times[i]:.2f}")
    _colorbar(top, sm, list(grid.ravel()))
    row = fr.iloc[0]
    fig.suptitle(f"Viscous flow on the unit sphere ({int(row['n_faces']):,} faces, "
                 f"$N_D$ = {int(row['n_vector'])}, $N_f$ = {int(row['n_scalar'])}, "
                 f"{_method_label(method)}): rotation + perturbation of Figure 13",
                 fontsize=10)
    a1, a2, a3 = bottom.subplots(1, 3)
    colours = colormaps["tab10"]
    for c, (op, nu) in enumerate(runs):
        g = fr[(fr["operator"] == op) & (fr["viscosity"] == nu)]
        (line,) = a1.plot(g["time"], g["energy_ratio"], lw=1.4, color=colours(c),
                          label=_run_label(op, nu))
        a1.plot(g["time"], g["energy_ratio_analytic"], lw=1.0, ls="--", color="k", alpha=0.6)
        if op != "none":
            a2.semilogy(g["time"], g["rotation_energy_ratio"], lw=1.4, color=line.get_color(),
                        label=f"{_run_label(op, nu)}: rotation")
            a2.semilogy(g["time"], g["perturbation_energy_ratio"], lw=1.0, ls=":",
                        color=line.get_color())
    a1.set_xlabel("time")
    a1.set_ylabel("kinetic energy / initial")
    a1.set_title("energy (dashed: continuum solution)", fontsize=10)
    a1.legend(fontsize=7, frameon=False)
    a2.set_xlabel("time")
    a2.set_ylabel("energy / initial")
    a2.set_title("rotation (solid) and perturbation (dotted)", fontsize=10)
    a2.legend(fontsize=7, frameon=False)
    ell = np.arange(1, int(rates["degree"].max()) + 1)
    for op, marker in (("deformation", "o"), ("hodge", "s")):
        g = rates[rates["operator"] == op]
        if g.empty:
            continue
        coef = ell * (ell + 1.0) - (2.0 if op == "deformation" else 0.0)
        a3.plot(ell, coef, color="0.3", ls="--" if op == "deformation" else ":", lw=1.0)
        for m, gm in g.groupby("method", sort=False):
            a3.plot(gm["degree"], gm["rate_coefficient"], marker=marker, ls="none", ms=5,
                    mfc="none", label=f"{_OPERATOR_LABEL[op]}, {_method_label(m)}")
    a3.set_xticks(ell)
    a3.set_xlabel(r"degree ℓ of the mode $J\nabla Y_\ell$ (ℓ = 1: rotation)")
    a3.set_ylabel("decay rate / ν")
    a3.set_title("single modes (lines: analytic)", fontsize=10)
    a3.legend(fontsize=7, frameon=False)
    save_figure(fig, path, dpi)
    return fig


# --------------------------------------------------------------------------- animation
def animate_vorticity(
    vertices: NDArray[np.float64],
    faces: NDArray[np.int64],
    times: NDArray[np.float64],
    vorticity: NDArray,
    path: str | os.PathLike,
    *,
    view: tuple[float, float] = SPHERE_VIEW,
    fps: int = 12,
    max_frames: int | None = None,
    title: str = "",
    size: float = 4.0,
    dpi: int = 90,
) -> None:
    """Write a GIF of the vorticity frames through matplotlib's PillowWriter, atomically.

    A temporary file, then a rename. The surface is built once and only recoloured per
    frame; the colour scale is fixed by the first frame.

    Parameters
    ----------
    vertices : (n, 3) ndarray
    faces : (F, 3) int ndarray
    times : (k,) ndarray
        The frames' times (in the titles).
    vorticity : (k, F) ndarray
        ω per frame and face.
    path : str or os.PathLike
        The GIF written.
    view : (float, float), optional
        The camera's (elevation, azimuth), degrees.
    fps : int, optional
    max_frames : int, optional
        Subsamples the frames evenly.
    title : str, optional
    size : float, optional
        The figure's size, inches.
    dpi : int, optional

    Returns
    -------
    None

    Examples
    --------
    >>> import os, tempfile
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import numpy as np
    >>> import covder
    >>> from covder.plots.fluids import animate_vorticity
    >>> mesh = covder.shapes.icosphere(1)
    >>> z = mesh.barycenters[:, 2]
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = os.path.join(tmp, "vorticity.gif")
    ...     animate_vorticity(mesh.vertices, mesh.faces, np.arange(2.0), np.stack([z, -z]),
    ...                       path, size=1.5, dpi=30)
    ...     os.path.getsize(path) > 0
    True
    """
    from matplotlib.animation import PillowWriter

    V = np.asarray(vorticity)
    t = np.asarray(times)
    if V.ndim != 2 or V.shape[0] != t.shape[0]:
        raise ValueError(f"vorticity must be (n_frames, F) matching {t.shape[0]} times; got "
                         f"{V.shape}")
    idx = np.arange(V.shape[0])
    if max_frames is not None and V.shape[0] > max_frames:
        idx = np.unique(np.linspace(0, V.shape[0] - 1, int(max_frames)).round().astype(int))
    fig = Figure(figsize=(size, size))
    ax = fig.add_axes((0, 0, 1, 0.93), projection="3d")
    coll, front = _surface(ax, vertices, faces, view)
    norm = _norm(V[0])
    label = fig.text(0.5, 0.96, "", ha="center", va="center", fontsize=9)
    writer = PillowWriter(fps=int(fps))
    with atomic_path(path, suffix=".gif") as tmp:
        with writer.saving(fig, tmp, dpi):
            for i in idx:
                _colour(coll, V[i], front, norm)
                label.set_text(f"{title}  t = {t[i]:.2f}".strip())
                writer.grab_frame()
