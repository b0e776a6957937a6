"""Drawing the vector-field design figures (Figures 5, 9, 10, 11, 12) from saved results.

Every function takes plain data — the experiment tables (:class:`pandas.DataFrame`)
and the arrays the experiments of :mod:`covder.design` save (vertices, faces, face
fields, NaN-separated flow lines) — and writes a PNG atomically; nothing is
recomputed. Surfaces are drawn with :func:`covder.plots.base.plot_face_field` (the
field's norm as face colour) with the flow lines of
:func:`covder.plots.transport.plot_polylines` on top. Built on
:class:`matplotlib.figure.Figure` (Agg), so pyplot's backend is never touched.
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence

import numpy as np
import pandas as pd
from matplotlib.figure import Figure
from numpy.typing import NDArray

from covder.plots.base import colorbar, plot_face_field, save_figure
from covder.plots.transport import plot_polylines

__all__ = ["fig05_killing", "fig09_oloid", "fig10_symmetry", "fig11_smoothest",
           "fig12_sphere", "VIEWS", "draw_field_with_lines"]

#: (elevation, azimuth) per shape
VIEWS = {"sphere": (20.0, -60.0), "ellipsoid": (20.0, -60.0), "spheroid": (20.0, -60.0),
         "torus": (45.0, -60.0), "oloid": (25.0, -60.0), "cow": (15.0, -70.0),
         "bunny": (10.0, -80.0)}
#: display rotations (applied to vertices, fields and lines before drawing): the cow
#: scan's length is along z and its up axis y, so draw (z, x, y) as (x, y, z)
DISPLAY = {"cow": np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])}
LABELS = {"sphere": "unit sphere", "ellipsoid": "ellipsoid (1, 0.85, 0.7)",
          "spheroid": "spheroid (1, 1, 0.7)", "torus": "torus", "oloid": "Oloid",
          "cow": "cow (scan)", "bunny": "bunny (scan)"}



def draw_field_with_lines(
    ax, vertices: NDArray, faces: NDArray, field: NDArray, lines: NDArray | None = None,
    line_faces: NDArray | None = None, *, view: tuple[float, float] = (20.0, -60.0),
    title: str | None = None, cmap: str = "viridis", line_color: str = "w",
    rotation: NDArray | None = None,
):
    """A face field on a 3-D Axes: its norm as colour, flow lines on top.

    Black arrows are drawn when no lines are given.

    Parameters
    ----------
    ax : mpl_toolkits.mplot3d.Axes3D
        A 3-D axes.
    vertices : (n, 3) ndarray
    faces : (m, 3) int ndarray
    field : (m, 3) ndarray
        The face field.
    lines : (k, 3) ndarray, optional
        NaN-separated flow-line points.
    line_faces : (k,) int ndarray, optional
        Each point's face (-1 on separators).
    view : (float, float), optional
        The camera's (elevation, azimuth), degrees.
    title : str, optional
    cmap : str, optional
        The norm's colour map.
    line_color : str, optional
    rotation : (3, 3) ndarray, optional
        A rotation (det +1) applied to everything for display.

    Returns
    -------
    matplotlib.cm.ScalarMappable
        For a colour bar.

    Examples
    --------
    >>> import os, tempfile
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> from covder.plots.design import draw_field_with_lines
    >>> import matplotlib.pyplot as plt
    >>> import covder
    >>> mesh = covder.shapes.icosphere(1)
    >>> fig = plt.figure()
    >>> ax = fig.add_subplot(projection="3d")
    >>> U = covder.VectorBasis(mesh, 2, n_scalar=10).fields[0]
    >>> sm = draw_field_with_lines(ax, mesh.vertices, mesh.faces, U)
    >>> bool(sm.norm.vmax > 0)
    True
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = os.path.join(tmp, "fig.png")
    ...     fig.savefig(path, dpi=40)
    ...     os.path.getsize(path) > 0
    True
    >>> plt.close(fig)
    """
    if rotation is not None:
        vertices = np.asarray(vertices) @ rotation.T
        field = np.asarray(field) @ rotation.T
        lines = None if lines is None else np.asarray(lines) @ rotation.T
    if lines is None:
        return plot_face_field(ax, vertices, faces, field, view=view, title=title, cmap=cmap,
                               n_arrows=300)
    sm = plot_face_field(ax, vertices, faces, field, view=view, title=title, cmap=cmap,
                         n_arrows=0)
    if len(lines):  # no flow line survives on very coarse meshes (smoke configs)
        plot_polylines(ax, vertices, faces, lines, line_faces, view=view, color=line_color,
                       linewidth=0.45)
    return sm


def _colorbar(fig, sm, ax, label):
    colorbar(fig, sm, ax, label, shrink=0.5, fraction=0.05, aspect=16, labelsize=6, fontsize=7)


# --------------------------------------------------------------------------- Figure 5
def fig05_killing(table: pd.DataFrame, arrays: Mapping[str, Mapping[str, NDArray]],
                  path: str | os.PathLike, *, dpi: int = 150) -> None:
    """Figure 5: the most Killing field of each shape.

    Titled with its energy and its ratio to a random unit field's.

    Parameters
    ----------
    table : pandas.DataFrame
        The rows of :func:`covder.experiments.design.killing_experiment` of every shape.
    arrays : mapping of str to mapping
        Per shape, its arrays of :func:`~covder.experiments.design.killing_experiment`.
    path : str or os.PathLike
        The image written.
    dpi : int, optional

    Returns
    -------
    None

    Examples
    --------
    >>> import os, tempfile
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> from covder.experiments.design import killing_experiment
    >>> from covder.plots.design import fig05_killing
    >>> import covder
    >>> mesh = covder.shapes.icosphere(1)
    >>> basis = covder.VectorBasis(mesh, 10, n_scalar=40)
    >>> table, arrays = killing_experiment(mesh, basis, "sphere", count=1)

    Drawing the whole figure takes seconds (its layout), so it is not run here:

    >>> with tempfile.TemporaryDirectory() as tmp:  # doctest: +SKIP
    ...     path = os.path.join(tmp, "fig.png")
    ...     _ = fig05_killing(table, {"sphere": arrays}, path, dpi=30)
    ...     os.path.getsize(path) > 0
    True
    """
    shapes = list(arrays)
    fig = Figure(figsize=(3.0 * len(shapes), 3.4), layout="constrained")
    for j, shape in enumerate(shapes):
        a = arrays[shape]
        row = table[(table["shape"] == shape) & (table["rank"] == 0)].iloc[0]
        ax = fig.add_subplot(1, len(shapes), j + 1, projection="3d")
        title = (f"{LABELS.get(shape, shape)}\nE_K = {row.energy:.2g} "
                 f"({row.ratio:.1e} of random)")
        sm = draw_field_with_lines(ax, a["vertices"], a["faces"], a["fields"][0],
                                   a.get("lines_0"), a.get("line_faces_0"),
                                   view=VIEWS.get(shape, (20.0, -60.0)), title=title,
                                   rotation=DISPLAY.get(shape))
        _colorbar(fig, sm, ax, "|V|")
    fig.suptitle(r"As-Killing-as-possible fields: minimisers of $\|\nabla V+\nabla V^T\|^2$",
                 fontsize=10)
    save_figure(fig, path, dpi)


# --------------------------------------------------------------------------- Figure 9
def _developed_lines(ax, uv: NDArray, patch: NDArray, color: str, lw: float = 0.5) -> None:
    """Draw developed NaN-separated lines, broken where the patch changes (the cut and
    the creases open up in the development)."""
    p = np.asarray(uv, dtype=np.float64).copy()
    pa = np.asarray(patch)
    brk = np.r_[False, pa[1:] != pa[:-1]]
    p[brk] = np.nan
    ax.plot(p[:, 0], p[:, 1], color=color, lw=lw)


def fig09_oloid(table: pd.DataFrame, arrays: Mapping[str, NDArray], path: str | os.PathLike,
                *, field: str = "as_gradient_0.01", constant_norm: str | None = "constant_norm_1",
                reference: str = "ruling", dpi: int = 150) -> None:
    """Figure 9: as-gradient fields on the Oloid and their flow lines' straightness.

    The paper's as-gradient field ``field`` and its constant-norm variant
    ``constant_norm`` (None: not drawn) on the Oloid, their flow lines on the isometric
    development beside the straight rulings (the reference geodesic field, whose
    curvature is the discretisation floor), and the windowed geodesic curvature of
    every field's flow lines against that floor.

    Parameters
    ----------
    table : pandas.DataFrame
        The rows of :func:`covder.experiments.design.oloid_experiment`.
    arrays : mapping of str to ndarray
        Its arrays.
    path : str or os.PathLike
        The image written.
    field : str, optional
        The as-gradient row drawn.
    constant_norm : str or None, optional
        The constant-norm row drawn.
    reference : str, optional
        The reference row (the rulings).
    dpi : int, optional

    Returns
    -------
    None

    Examples
    --------
    The Oloid experiment alone takes seconds (its development), so this example is not
    run:

    >>> import os, tempfile
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> import covder
    >>> from covder.experiments.design import oloid_experiment
    >>> from covder.plots.design import fig09_oloid
    >>> mesh = covder.shapes.make("oloid", 1)
    >>> table, arrays = oloid_experiment(mesh, covder.VectorBasis(mesh, 6, n_scalar=30),
    ...                                  smoothness=(1e-2,), norm_weights=(), n_seeds=10,
    ...                                  crease_margin=0.5)  # doctest: +SKIP
    >>> with tempfile.TemporaryDirectory() as tmp:  # doctest: +SKIP
    ...     path = os.path.join(tmp, "fig.png")
    ...     fig09_oloid(table, arrays, path, constant_norm=None, dpi=30)
    ...     os.path.getsize(path) > 0
    True
    """
    v, f = arrays["vertices"], arrays["faces"]
    uv, patch = arrays["developed"], arrays["patch"]
    drawn = [field] + ([constant_norm] if constant_norm else [])
    ncol = len(drawn) + 1
    fig = Figure(figsize=(4 * ncol + 6, 7), layout="constrained")
    gs = fig.add_gridspec(2, ncol + 2)
    for j, name in enumerate([*drawn, reference]):
        ax = fig.add_subplot(gs[0, j], projection="3d")
        sm = draw_field_with_lines(ax, v, f, arrays[f"field_{name}"], arrays[f"lines_{name}"],
                                   arrays[f"line_faces_{name}"], view=(25.0, -60.0),
                                   title=name.replace("_", " "))
        _colorbar(fig, sm, ax, "|V|")
    for j, name in enumerate([*drawn, reference]):
        ax = fig.add_subplot(gs[1, j])
        for k in range(4):
            sel = np.all(patch[f] == k, axis=1)
            ax.triplot(uv[:, 0], uv[:, 1], f[sel], lw=0.08, color="0.75")
        _developed_lines(ax, arrays[f"lines_developed_{name}"], arrays[f"line_patches_{name}"],
                         "tab:blue" if name == reference else "k")
        row = table[table["field"] == name].iloc[0]
        ax.set_title(f"developed: {name.replace('_', ' ')}\nwindowed κ_g = "
                     f"{row.window_curvature:.3f}", fontsize=9)
        ax.set_aspect("equal")
        ax.tick_params(labelsize=7)
    ax = fig.add_subplot(gs[:, ncol:])
    t = table.reset_index(drop=True)
    colors = ["tab:orange" if n.startswith("constant_norm") else
              "tab:blue" if n == reference else "tab:gray" for n in t["field"]]
    ax.barh(np.arange(len(t)), t["window_curvature"], color=colors)
    ax.set_yticks(np.arange(len(t)), [n.replace("_", " ") for n in t["field"]], fontsize=8)
    ax.set_xscale("log")
    ax.set_xlabel("length-weighted windowed geodesic curvature of flow lines (1/length)",
                  fontsize=8)
    ref = t[t["field"] == reference]
    if len(ref):
        floor = float(ref["window_curvature"].iloc[0])
        ax.axvline(floor, color="tab:blue", lw=0.8, ls=":")
        ax.axvline(2 * floor, color="tab:blue", lw=0.8, ls="--", label="2 × the rulings' floor")
        ax.legend(fontsize=7, loc="lower right")
    for i, r in t.iterrows():
        nd = r.get("norm_deviation", np.nan)
        ax.text(r.window_curvature, i, f" {r.window_curvature:.3f}  (E_G = {r.antisymmetric:.2g}"
                + (f", σ|V|/|V| = {nd:.2f}" if np.isfinite(nd) else "") + ")",
                va="center", fontsize=7)
    ax.invert_yaxis()
    fig.suptitle(r"Approximate geodesic fields on the Oloid: minimisers of "
                 r"$\|\nabla V-\nabla V^T\|^2+s\|\nabla V\|^2$ (grey) and with the "
                 r"constant-norm term $+\mu\,\mathrm{dist}^2(V, \{|V| = c\})$ (orange)",
                 fontsize=10)
    save_figure(fig, path, dpi)


# --------------------------------------------------------------------------- Figure 10
def fig10_symmetry(table: pd.DataFrame, arrays: Mapping[str, NDArray],
                   path: str | os.PathLike, *, shape: str = "cow", dpi: int = 150) -> None:
    """Figure 10: the as-gradient field for each symmetry weight and the trade-off curve.

    The curve is the asymmetry against the as-gradient energy.

    Parameters
    ----------
    table : pandas.DataFrame
        The rows of :func:`covder.experiments.design.symmetry_experiment`.
    arrays : mapping of str to ndarray
        Its arrays.
    path : str or os.PathLike
        The image written.
    shape : str, optional
        The shape's name, for the title.
    dpi : int, optional

    Returns
    -------
    None

    Examples
    --------
    >>> import os, tempfile
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> from covder.experiments.design import symmetry_experiment
    >>> from covder.plots.design import fig10_symmetry
    >>> import covder
    >>> mesh = covder.shapes.icosphere(1)
    >>> basis = covder.VectorBasis(mesh, 10, n_scalar=40)
    >>> table, arrays = symmetry_experiment(mesh, basis, weights=(0.0, 1.0))

    Drawing the whole figure takes seconds (its layout), so it is not run here:

    >>> with tempfile.TemporaryDirectory() as tmp:  # doctest: +SKIP
    ...     path = os.path.join(tmp, "fig.png")
    ...     _ = fig10_symmetry(table, arrays, path, shape="sphere", dpi=30)
    ...     os.path.getsize(path) > 0
    True
    """
    w = np.asarray(arrays["weights"])
    n = w.size
    fig = Figure(figsize=(2.8 * n + 3.2, 3.4), layout="constrained")
    gs = fig.add_gridspec(1, n + 1)
    view = VIEWS.get(shape, (20.0, -60.0))
    for i in range(n):
        ax = fig.add_subplot(gs[0, i], projection="3d")
        r = table.iloc[i]
        draw_field_with_lines(ax, arrays["vertices"], arrays["faces"], arrays["fields"][i],
                              arrays.get(f"lines_{i}"), arrays.get(f"line_faces_{i}"), view=view,
                              title=f"weight {w[i]:g}\nE_G = {r.antisymmetric:.3f}, "
                                    f"asym = {r.asymmetry:.3f}", rotation=DISPLAY.get(shape))
    ax = fig.add_subplot(gs[0, n])
    ax.plot(table["antisymmetric"], table["asymmetry"], "o-", color="k")
    for _, r in table.iterrows():
        ax.annotate(f"w={r.weight:g}", (r.antisymmetric, r.asymmetry), fontsize=7,
                    textcoords="offset points", xytext=(4, 4))
    ax.set_xlabel(r"$\int\|\nabla V-\nabla V^T\|^2$", fontsize=8)
    ax.set_ylabel(r"$\int|V-SV|^2$", fontsize=8)
    ax.set_yscale("log")
    ax.tick_params(labelsize=7)
    ax.set_title("trade-off", fontsize=9)
    fig.suptitle("As-gradient fields with a reflection-symmetry term (weights increase "
                 "to the right)", fontsize=10)
    save_figure(fig, path, dpi)


# --------------------------------------------------------------------------- Figure 11
def fig11_smoothest(table: pd.DataFrame, arrays: Mapping[str, Mapping[str, NDArray]],
                    path: str | os.PathLike, *, per_shape: int = 2, dpi: int = 150) -> None:
    """Figure 11: the ``per_shape`` smoothest fields of each shape.

    Parameters
    ----------
    table : pandas.DataFrame
        The rows of :func:`covder.experiments.design.smoothest_experiment` of every shape.
    arrays : mapping of str to mapping
        Per shape, its arrays.
    path : str or os.PathLike
        The image written.
    per_shape : int, optional
        Fields drawn per shape.
    dpi : int, optional

    Returns
    -------
    None

    Examples
    --------
    >>> import os, tempfile
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> from covder.experiments.design import smoothest_experiment
    >>> from covder.plots.design import fig11_smoothest
    >>> import covder
    >>> mesh = covder.shapes.icosphere(1)
    >>> basis = covder.VectorBasis(mesh, 10, n_scalar=40)
    >>> table, arrays = smoothest_experiment(mesh, basis, "sphere")

    Drawing the whole figure takes seconds (its layout), so it is not run here:

    >>> with tempfile.TemporaryDirectory() as tmp:  # doctest: +SKIP
    ...     path = os.path.join(tmp, "fig.png")
    ...     _ = fig11_smoothest(table, {"sphere": arrays}, path, dpi=30)
    ...     os.path.getsize(path) > 0
    True
    """
    shapes = list(arrays)
    fig = Figure(figsize=(2.8 * len(shapes) * per_shape, 3.4), layout="constrained")
    col = 0
    for shape in shapes:
        a = arrays[shape]
        for r in range(min(per_shape, a["fields"].shape[0])):
            col += 1
            ax = fig.add_subplot(1, len(shapes) * per_shape, col, projection="3d")
            e = table[(table["shape"] == shape) & (table["rank"] == r)].energy.iloc[0]
            draw_field_with_lines(ax, a["vertices"], a["faces"], a["fields"][r],
                                  a.get(f"lines_{r}"), a.get(f"line_faces_{r}"),
                                  view=VIEWS.get(shape, (20.0, -60.0)),
                                  title=f"{LABELS.get(shape, shape)} #{r + 1}\nE_D = {e:.3g}",
                                  rotation=DISPLAY.get(shape))
    fig.suptitle(r"Smoothest fields: minimisers of $\int\|\nabla V\|^2/\int|V|^2$",
                 fontsize=10)
    save_figure(fig, path, dpi)


# --------------------------------------------------------------------------- Figure 12
def fig12_sphere(table: pd.DataFrame, arrays: Mapping[str, NDArray], path: str | os.PathLike,
                 *, peers: Sequence[str] = ("potpourri3d", "lagrange"), dpi: int = 150) -> None:
    """Figure 12: our smoothest field on the densest sphere beside the peers'.

    And the Dirichlet energies against the face count with the paper's values.

    Parameters
    ----------
    table : pandas.DataFrame
        The rows of :func:`covder.experiments.design.sphere_dirichlet_experiment` of every
        level.
    arrays : mapping of str to ndarray
        The densest level's arrays.
    path : str or os.PathLike
        The image written.
    peers : sequence of str, optional
        The peers drawn.
    dpi : int, optional

    Returns
    -------
    None

    Examples
    --------
    >>> import os, tempfile
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> from covder.experiments.design import sphere_dirichlet_experiment
    >>> from covder.plots.design import fig12_sphere
    >>> import covder
    >>> mesh = covder.shapes.icosphere(1)
    >>> basis = covder.VectorBasis(mesh, 10, n_scalar=40)
    >>> row, _, arrays = sphere_dirichlet_experiment(mesh, basis, 1, operator_fields=0)

    Drawing the whole figure takes seconds (its layout), so it is not run here:

    >>> with tempfile.TemporaryDirectory() as tmp:  # doctest: +SKIP
    ...     path = os.path.join(tmp, "fig.png")
    ...     _ = fig12_sphere(row, arrays, path, dpi=30)
    ...     os.path.getsize(path) > 0
    True
    """
    names = ["ours", *[p for p in peers if p in arrays]]
    fig = Figure(figsize=(3.0 * len(names) + 4.5, 3.6), layout="constrained")
    gs = fig.add_gridspec(1, len(names) + 2)
    t = table.sort_values("faces")
    last = t.iloc[-1]
    for j, name in enumerate(names):
        ax = fig.add_subplot(gs[0, j], projection="3d")
        draw_field_with_lines(ax, arrays["vertices"], arrays["faces"], arrays[name],
                              arrays.get(f"lines_{name}"), arrays.get(f"line_faces_{name}"),
                              view=VIEWS["sphere"],
                              title=f"{name}\nE_D = {last[name]:.5f}")
    ax = fig.add_subplot(gs[0, len(names):])
    x = t["faces"].to_numpy()
    err = lambda col: np.abs(t[col].to_numpy() - 1.0)  # noqa: E731
    ax.axhline(abs(t["paper"].iloc[0] - 1), color="tab:red", ls="--", lw=0.8,
               label=f"paper ({t['paper'].iloc[0]})")
    ax.axhline(abs(t["paper_knoppel"].iloc[0] - 1), color="tab:purple", ls=":", lw=0.8,
               label=f"paper's Knöppel ({t['paper_knoppel'].iloc[0]})")
    ax.plot(x, err("ours"), "o-", color="k", label="ours (smallest)")
    for p, c in zip(peers, ("tab:green", "tab:orange"), strict=False):
        if p in t:
            ax.plot(x, err(p), "s-", color=c, ms=4, label=f"{p} (our energy)")
            ax.plot(x, err(f"{p}_own"), "^:", color=c, ms=4, label=f"{p} (own eigenvalue)")
    if "ours_operator" in t:
        ax.plot(x, err("ours_operator"), "v--", color="tab:gray", ms=4,
                label="ours, k×k Hilbert–Schmidt ×2A/k")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xticks(x, [f"{int(v):,}" for v in x])
    ax.minorticks_off()
    ax.set_xlabel("faces", fontsize=8)
    ax.set_ylabel(r"$|E_D - 1|$ (analytic $E_D = 1$)", fontsize=8)
    ax.tick_params(labelsize=7)
    ax.legend(fontsize=6, loc="lower left")
    ax.set_title("error of the smallest Dirichlet energy", fontsize=9)
    fig.suptitle("Smoothest field on the unit sphere: ours beside Knöppel-style peers",
                 fontsize=10)
    save_figure(fig, path, dpi)
