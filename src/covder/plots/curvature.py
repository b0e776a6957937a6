"""Drawing the beyond-the-paper figures (issue 7) from saved tables and arrays only.

* :func:`beyond_shape_operator`: principal curvatures from ∇N (the P1 shape operator)
  on the ellipsoid, their error next to adobe-lagrange's, and the convergence of every
  method on the sphere, ellipsoid and torus.
* :func:`beyond_connection_laplacian`: the spectrum of ∇*∇ on the unit sphere for
  covder, potpourri3d and lagrange against ℓ(ℓ + 1) - 1, and a noisy field before and
  after heat-flow smoothing.
"""

from __future__ import annotations

import os
from collections.abc import Mapping

import numpy as np
import pandas as pd
from matplotlib import colors as mcolors
from matplotlib import ticker
from matplotlib.figure import Figure
from numpy.typing import NDArray

from covder.plots.base import colorbar, plot_face_field, plot_face_function, save_figure

__all__ = ["beyond_shape_operator", "beyond_connection_laplacian", "METHOD_STYLES"]

#: line style of each method in the convergence and spectrum plots
METHOD_STYLES = {
    "covder": {"color": "C0", "marker": "o", "label": "covder $P\\,\\Pi D_U\\Pi N$ (P1)"},
    "covder_face": {"color": "C0", "marker": "d", "ls": "-.",
                    "label": "covder face-based $P\\,\\Pi\\tilde D_U\\Pi N$"},
    "covder_full": {"color": "C0", "marker": "s", "ls": "--",
                    "label": "covder full resolution"},
    "lagrange": {"color": "C3", "marker": "^", "ls": ":", "label": "lagrange polyddg"},
    "potpourri3d": {"color": "C2", "marker": "x", "ls": "-.", "label": "potpourri3d"},
}
_SHAPE_COLORS = {"sphere": "k", "ellipsoid": "C0", "torus": "C1"}


def _convergence_panel(ax, table: pd.DataFrame, slopes: pd.DataFrame | None) -> None:
    for shape, g in table.groupby("shape", sort=False):
        g = g.sort_values("h")
        for method in ("covder", "covder_face", "covder_full", "lagrange"):
            col = f"rmse_rel_{method}"
            if col not in g:
                continue
            st = dict(METHOD_STYLES[method])
            label = f"{shape}: {st.pop('label')}"
            if slopes is not None:
                s = slopes[(slopes["shape"] == shape) & (slopes["method"] == method)]
                if len(s):
                    label += f" ({float(s['slope'].iloc[0]):.2f})"
            st["color"] = _SHAPE_COLORS.get(shape, st["color"])
            ax.loglog(g["h"], g[col], ms=4, lw=1.1, label=label, **st)
    ax.xaxis.set_minor_formatter(ticker.NullFormatter())  # minor labels collide
    ax.set_xlabel("mean edge length $h$")
    ax.set_ylabel("relative RMSE of $(k_1, k_2)$")
    ax.grid(True, which="both", lw=0.3, alpha=0.5)
    ax.legend(fontsize=5.5, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
    ax.set_title("convergence (slope)", fontsize=10)


def beyond_shape_operator(
    table: pd.DataFrame, slopes: pd.DataFrame | None, arrays: Mapping[str, NDArray],
    path: str | os.PathLike, *, dpi: int = 130,
) -> None:
    """Principal curvatures on the drawn mesh, the methods' errors and their convergence.

    covder's and lagrange's absolute errors, and the convergence of ``table`` (with
    ``slopes``).

    Parameters
    ----------
    table : pandas.DataFrame
        Rows of :func:`covder.experiments.curvature.curvature_experiment` with columns
        shape and level.
    slopes : pandas.DataFrame or None
        :func:`~covder.experiments.curvature.curvature_slopes` of ``table``.
    arrays : mapping of str to ndarray
        The drawn mesh's arrays of :func:`~covder.experiments.curvature.curvature_experiment`
        (with the peers: lagrange's vertex curvatures).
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
    >>> import pandas as pd
    >>> import covder
    >>> from covder.experiments.curvature import (curvature_experiment, curvature_slopes,
    ...                                           reference_surface)
    >>> from covder.plots.curvature import beyond_shape_operator
    >>> rows = []
    >>> for level in (1, 2):
    ...     mesh = covder.shapes.icosphere(level)
    ...     row, arrays = curvature_experiment(mesh, reference_surface("sphere"), None,
    ...                                        n_scalar=20, peers=True)
    ...     rows.append({"shape": "sphere", "level": level, **row})
    >>> table = pd.DataFrame(rows)

    Drawing the whole figure takes seconds (its layout), so it is not run here:

    >>> with tempfile.TemporaryDirectory() as tmp:  # doctest: +SKIP
    ...     path = os.path.join(tmp, "fig.png")
    ...     _ = beyond_shape_operator(table, curvature_slopes(table), arrays, path, dpi=30)
    ...     os.path.getsize(path) > 0
    True
    """
    v, f = arrays["vertices"], arrays["faces"]
    fig = Figure(figsize=(17, 4.6))
    # a spacer column keeps the convergence panel's y label off the 3-D panels
    gs = fig.add_gridspec(1, 6, width_ratios=[1, 1, 1, 1, 0.28, 1.6], wspace=0.05,
                          left=0.01, right=0.85, bottom=0.12)
    k1, k2 = arrays["k1_covder"], arrays["k2_covder"]
    kn = mcolors.Normalize(float(min(k2.min(), arrays["k2_ref"].min())),
                           float(max(k1.max(), arrays["k1_ref"].max())))
    for i, (vals, title) in enumerate([(k1, "$k_1$ (covder)"), (k2, "$k_2$ (covder)")]):
        ax = fig.add_subplot(gs[0, i], projection="3d")
        sm = plot_face_function(ax, v, f, vals, cmap="viridis", norm=kn, title=title)
        colorbar(fig, sm, ax, "1 / length")
    err = np.maximum(np.abs(k1 - arrays["k1_ref"]), np.abs(k2 - arrays["k2_ref"]))
    panels = [(err, "covder $\\max_i |k_i - k_i^*|$ (faces)")]
    if "k1_lagrange" in arrays:
        ev = np.maximum(np.abs(arrays["k1_lagrange"] - arrays["k1_vertex_ref"]),
                        np.abs(arrays["k2_lagrange"] - arrays["k2_vertex_ref"]))
        panels.append((ev[f].mean(axis=1), "lagrange (at vertices)"))
    top = float(np.quantile(np.concatenate([p[0] for p in panels]), 0.995)) or 1.0
    en = mcolors.LogNorm(top * 1e-3, top)
    for i, (vals, title) in enumerate(panels):
        ax = fig.add_subplot(gs[0, 2 + i], projection="3d")
        sm = plot_face_function(ax, v, f, np.clip(vals, top * 1e-3, None), cmap="magma",
                                norm=en, title=title)
        colorbar(fig, sm, ax, "abs. error")
    ax = fig.add_subplot(gs[0, 5])
    _convergence_panel(ax, table, slopes)
    fig.suptitle(f"Shape operator $S(U) = P\\,\\Pi\\, D_U \\Pi N$ (P1 basis, vertex normals) "
                 f"({len(f):,} faces drawn)", fontsize=11)
    save_figure(fig, path, dpi)


def _spectrum_style(method: str) -> dict:
    st = {k: val for k, val in METHOD_STYLES[method].items() if k != "ls"}
    if method == "covder":
        st["label"] = r"covder $\int\langle\tilde\nabla\Psi_i, \tilde\nabla\Psi_j\rangle$"
    return st


def beyond_connection_laplacian(
    table: pd.DataFrame, smoothing: pd.DataFrame, arrays: Mapping[str, NDArray],
    path: str | os.PathLike, *, dpi: int = 130,
) -> None:
    """The connection Laplacian's spectrum against ℓ(ℓ + 1) - 1 and the smoothed fields.

    The spectrum table of :func:`covder.experiments.connection.connection_spectrum_experiment`
    (eigenvalues and relative errors) and the noisy / smoothed fields of
    :func:`covder.experiments.connection.smoothing_experiment`.

    Parameters
    ----------
    table : pandas.DataFrame
        The spectrum table.
    smoothing : pandas.DataFrame
        The smoothing rows.
    arrays : mapping of str to ndarray
        vertices, faces, noisy, smoothed_t* (of the smoothing experiment).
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
    >>> import pandas as pd
    >>> import covder
    >>> from covder.experiments import connection
    >>> from covder.plots.curvature import beyond_connection_laplacian
    >>> mesh = covder.shapes.icosphere(1)
    >>> basis = covder.VectorBasis(mesh, 10, n_scalar=10)
    >>> table, _ = connection.connection_spectrum_experiment(basis, 6)
    >>> rows, arrays = connection.smoothing_experiment(basis, basis.fields[0], [0.01])
    >>> arrays.update(vertices=mesh.vertices, faces=mesh.faces)

    Drawing the whole figure takes seconds (its layout), so it is not run here:

    >>> with tempfile.TemporaryDirectory() as tmp:  # doctest: +SKIP
    ...     path = os.path.join(tmp, "fig.png")
    ...     _ = beyond_connection_laplacian(table, pd.DataFrame(rows), arrays, path, dpi=30)
    ...     os.path.getsize(path) > 0
    True
    """
    fig = Figure(figsize=(15, 4.4))
    gs = fig.add_gridspec(1, 4, width_ratios=[1.2, 1.2, 1, 1], wspace=0.25)
    ax = fig.add_subplot(gs[0, 0])
    idx = table["index"].to_numpy()
    if table["analytic"].notna().all():
        ax.step(idx, table["analytic"], where="mid", color="k", lw=1,
                label=r"$\ell(\ell+1)-1$")
    for m in ("covder", "potpourri3d", "lagrange"):
        if m in table:
            st = _spectrum_style(m)
            ax.plot(idx, table[m], ls="none", ms=4, mfc="none", **st)
    ax.set_xlabel("eigenvalue index")
    ax.set_ylabel(r"eigenvalue of $\nabla^*\nabla$")
    ax.legend(fontsize=7)
    ax.grid(True, lw=0.3, alpha=0.5)
    ax.set_title(f"spectrum ({int(table['faces'].iloc[0]):,} faces, "
                 f"$N_D$ = {int(table['n_fields'].iloc[0])})", fontsize=10)
    ax = fig.add_subplot(gs[0, 1])
    if table["analytic"].notna().all():
        for m in ("covder", "potpourri3d", "lagrange"):
            if m in table:
                st = _spectrum_style(m)
                rel = np.abs(table[m] - table["analytic"]) / table["analytic"]
                secs = float(table[f"seconds_{m}"].iloc[0])
                st["label"] = f"{st['label']} ({secs:.2g} s)"
                ax.semilogy(idx, rel, ls="none", ms=4, mfc="none", **st)
        ax.axhline(0.01, color="0.5", lw=0.8, ls="--")
        ax.set_ylabel(r"$|\lambda - \lambda^*| / \lambda^*$")
        ax.legend(fontsize=7)
    ax.set_xlabel("eigenvalue index")
    ax.grid(True, which="both", lw=0.3, alpha=0.5)
    ax.set_title("relative error (time)", fontsize=10)
    v, f = arrays["vertices"], arrays["faces"]
    keys = sorted((k for k in arrays if k.startswith("smoothed_t")),
                  key=lambda k: float(k[len("smoothed_t"):]))
    drawn = keys[-1] if keys else None
    noisy = smoothing[smoothing["method"] == "noisy"]["rel_error"].iloc[0]
    panels = [(arrays["noisy"], f"noisy field (rel. error {noisy:.2f})")]
    if drawn is not None:
        t = float(drawn[len("smoothed_t"):])
        row = smoothing[(smoothing["method"] == "expm") & np.isclose(smoothing["t"], t)]
        panels.append((arrays[drawn], f"expm$(-tL)$, t = {t:g} "
                       f"(rel. error {float(row['rel_error'].iloc[0]):.3f})"))
    for i, (X, title) in enumerate(panels):
        ax = fig.add_subplot(gs[0, 2 + i], projection="3d")
        sm = plot_face_field(ax, v, f, X / np.abs(X).max(), n_arrows=300, title=title)
        colorbar(fig, sm, ax, "|V| (scaled)")
    fig.suptitle(r"Connection Laplacian $\nabla^*\nabla$ from $\tilde\nabla$ "
                 r"and heat-flow smoothing", fontsize=11)
    save_figure(fig, path, dpi)
