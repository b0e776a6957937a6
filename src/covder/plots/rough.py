"""Drawing the rough-mesh figure (issue 12) from the saved table and arrays only.

:func:`fig_rough_meshes`: on one badly shaped unit sphere, the angle error of the
transport ``Γ_{U,π/2}(U)`` per face with the paper's Hodge bases (barycentric dual)
and with the default (P1) bases; beside it, per mesh, the transport error, the
connection-Laplacian error, the steady-state residual and ``|E1 − 1|`` of the
smoothest field, for covder's two constructions and the peers.
"""

from __future__ import annotations

import os
from collections.abc import Mapping

import numpy as np
import pandas as pd
from matplotlib import colors as mcolors
from matplotlib.figure import Figure
from numpy.typing import NDArray

from covder.plots.base import colorbar, plot_face_function, save_figure

__all__ = ["fig_rough_meshes", "METHOD_COLORS"]

METHOD_COLORS = {"covder hodge": "0.6", "covder auto": "C0", "lagrange": "C3",
                 "potpourri3d": "C2"}
_PANELS = (
    ("transport_error", "transport Γ$_{U,π/2}$U\nmean angle error [rad]", "sphere"),
    ("connection_error", "connection Laplacian ℓ = 1, 2\nlargest relative error", "sphere"),
    ("steady_residual", "steady-state residual\nof a Killing field", "sphere"),
    ("e1_error", "smoothest field\n|E$_1$ − 1|", "sphere"),
    ("derivative_error", "∇̃$_U$V against ∇$_U$V\nrelative RMSE", None),
)


def _bars(ax, table: pd.DataFrame, column: str, title: str, surface: str | None) -> None:
    t = table if surface is None else table[table["surface"] == surface]
    meshes = list(dict.fromkeys(t["mesh"]))
    methods = [m for m in METHOD_COLORS if m in set(t["method"])
               and t.loc[t["method"] == m, column].notna().any()]
    width = 0.8 / max(1, len(methods))
    x = np.arange(len(meshes))
    for i, method in enumerate(methods):
        sub = t[t["method"] == method].set_index("mesh").reindex(meshes)
        vals = sub[column].to_numpy(float)
        ax.bar(x + (i - (len(methods) - 1) / 2) * width, np.where(vals > 0, vals, np.nan),
               width, color=METHOD_COLORS[method], label=method)
        failed = sub["design_error"].fillna("").astype(str).str.len().to_numpy() > 0
        if column == "e1_error":
            for j in np.flatnonzero(failed & ~np.isfinite(vals)):
                ax.text(x[j] + (i - (len(methods) - 1) / 2) * width, 1e-5, "×",
                        ha="center", va="bottom", color=METHOD_COLORS[method], fontsize=9)
    ax.set_yscale("log")
    ax.set_xticks(x)
    ax.set_xticklabels([m.replace("_", "\n") for m in meshes], fontsize=7)
    ax.set_title(title, fontsize=9)
    ax.grid(True, axis="y", which="both", alpha=0.3)
    ax.tick_params(labelsize=7)


def fig_rough_meshes(
    table: pd.DataFrame, arrays: Mapping[str, NDArray], path: str | os.PathLike, *,
    mesh_name: str = "jittered_sphere", dpi: int = 130,
) -> None:
    """Write the rough-meshes figure (module docstring).

    Parameters
    ----------
    table : pandas.DataFrame
        The rows of :func:`covder.experiments.rough.rough_mesh_experiment` of every mesh.
    arrays : mapping of str to ndarray
        The saved arrays of ``mesh_name`` (vertices, faces, area, angle_error_hodge,
        angle_error_auto).
    path : str or os.PathLike
        The image written.
    mesh_name : str, optional
        The mesh drawn.
    dpi : int, optional

    Returns
    -------
    None

    Examples
    --------
    >>> import os, tempfile
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> from covder.experiments.rough import rough_mesh_experiment
    >>> from covder.plots.rough import fig_rough_meshes
    >>> table, arrays = rough_mesh_experiment(
    ...     "jittered_sphere", 1, peers=False, n_vector=16, n_scalar=20, n_derivative=10,
    ...     n_design=10, n_design_scalar=20, n_steady=16, n_steady_low=9)

    Drawing the whole figure takes seconds (its layout), so it is not run here:

    >>> with tempfile.TemporaryDirectory() as tmp:  # doctest: +SKIP
    ...     path = os.path.join(tmp, "fig.png")
    ...     _ = fig_rough_meshes(table, arrays, path, dpi=30)
    ...     os.path.getsize(path) > 0
    True
    """
    table = table.copy()
    table["e1_error"] = (table["dirichlet_e1"] - 1.0).abs().where(
        table["surface"] == "sphere")
    fig = Figure(figsize=(15, 8.6))
    gs = fig.add_gridspec(2, 4, hspace=0.5, wspace=0.32, left=0.03, right=0.98, top=0.88,
                          bottom=0.09)
    err = [np.asarray(arrays[f"angle_error_{m}"]) for m in ("hodge", "auto")]
    norm = mcolors.LogNorm(1e-4, max(1e-2, float(max(e.max() for e in err))))
    row = table[(table["mesh"] == mesh_name) & (table["method"] == "covder auto")]
    q = row.iloc[0] if len(row) else None
    for i, (e, label) in enumerate(zip(err, ("the paper's Hodge bases",
                                             "covder's default bases"), strict=True)):
        ax = fig.add_subplot(gs[0, i], projection="3d")
        mean = float(np.sum(np.asarray(arrays["area"]) * e) / np.sum(arrays["area"]))
        sm = plot_face_function(ax, arrays["vertices"], arrays["faces"], np.maximum(e, 1e-4),
                                cmap="magma", norm=norm,
                                title=f"{mesh_name}, {label}:\nangle error of "
                                      f"Γ$_{{U,π/2}}$U, mean {mean:.4f} rad")
        colorbar(fig, sm, ax, "angle error [rad]")
    panels = [gs[0, 2], gs[0, 3], gs[1, 0], gs[1, 1], gs[1, 2]]
    for spec, (col, title, surface) in zip(panels, _PANELS, strict=True):
        if col in table and table[col].notna().any():
            _bars(fig.add_subplot(spec), table, col, title, surface)
    ax = fig.add_subplot(gs[1, 3])
    ax.axis("off")
    handles = [mcolors.to_rgba(c) for c in METHOD_COLORS.values()]
    from matplotlib.patches import Patch

    ax.legend([Patch(color=h) for h in handles], list(METHOD_COLORS), loc="upper left",
              fontsize=8, frameon=False, title="method", title_fontsize=8)
    if q is not None:
        ax.text(0.0, 0.35, f"{mesh_name}: {int(q['faces'])} faces,\n"
                f"{q['obtuse_pct']:.1f} % obtuse, {int(q['non_delaunay_edges'])} "
                f"non-Delaunay edges,\nangles {q['min_angle_deg']:.1f}°–"
                f"{q['max_angle_deg']:.1f}°\n× : design refused (spurious mode)",
                fontsize=8, va="top", transform=ax.transAxes)
    fig.suptitle("Badly shaped triangulations of the unit sphere and the ellipsoid "
                 "(analytic answers): covder's bases and the peers", fontsize=11)
    save_figure(fig, path, dpi)
