"""The full-resolution transport figure from saved results (drawing only).

:func:`fullres_transport_figure` reads the table of
:func:`covder.experiments.fullres.fullres_table` (``results/tables/fullres_transport.csv``), the
arrays of :func:`covder.experiments.fullres.fullres_sphere_experiment` at the drawn level
(``times``, ``<method>__norm_history``, ``vertices``, ``faces``,
``<method>__angle_error``, ``mask``) and the table and arrays of
:func:`covder.experiments.fullres.fullres_singularity_experiment` (``vertices, faces, V, exact``,
``<method>__result``). Agg canvas only; the file is written atomically.
"""

from __future__ import annotations

import os
from collections.abc import Mapping

import numpy as np
import pandas as pd
from matplotlib import colors as mcolors
from matplotlib.figure import Figure
from numpy.typing import NDArray

from covder.plots.base import colorbar, plot_face_field, plot_face_function, save_figure

__all__ = ["fullres_transport_figure"]

#: colours and markers per method (anything else: matplotlib's cycle)
STYLE = {
    "face-none": ("tab:red", "x", ":"),
    "face-skew": ("tab:orange", "s", "-"),
    "vertex-none": ("tab:purple", "+", ":"),
    "vertex-skew": ("tab:blue", "o", "-"),
    "vertex-skew-consistent": ("tab:cyan", "D", "--"),
    "vertex-skew-lumped": ("tab:green", "^", "-"),
}


def _style(method: str) -> dict:
    c, m, ls = STYLE.get(method, (None, "o", "-"))
    return {"color": c, "marker": m, "linestyle": ls}


def fullres_transport_figure(
    table: pd.DataFrame, arrays: Mapping[str, NDArray],
    singular: pd.DataFrame, singular_arrays: Mapping[str, NDArray],
    path: str | os.PathLike, *, dpi: int = 150, view: tuple[float, float] = (20.0, 25.0),
) -> Figure:
    """The full-resolution transport: errors per method and the many-singularity field.

    Top: mean angle error of Γ̃_{U,2π}(U) against the mean edge length per method (the
    reduced basis as stars), the operator norm ratio over t at the drawn level (log
    scale: the unstabilised face operator grows), and the angle error of vertex-skew on
    the sphere. Bottom: the many-singularity field V, its exact transport, and each
    method's result (full resolution and the basis).

    Parameters
    ----------
    table : pandas.DataFrame
        :func:`covder.experiments.fullres.fullres_table`'s table.
    arrays : mapping of str to ndarray
        The drawn level's arrays of :func:`~covder.experiments.fullres.fullres_sphere_experiment`.
    singular : pandas.DataFrame
        The rows of :func:`~covder.experiments.fullres.fullres_singularity_experiment`.
    singular_arrays : mapping of str to ndarray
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
    >>> from covder.experiments import fullres
    >>> from covder.plots.fullres import fullres_transport_figure
    >>> mesh = covder.shapes.icosphere(1)
    >>> basis = covder.VectorBasis(mesh, 10, n_scalar=20)
    >>> rows, arrays = fullres.fullres_sphere_experiment(mesh, ("vertex-skew",), history=3,
    ...                                                  measure_memory=False)
    >>> table, _ = fullres.fullres_table([rows, fullres.basis_transport_row(basis, history=3)])
    >>> singular, singular_arrays = fullres.fullres_singularity_experiment(
    ...     mesh, basis, degree=3, methods=("vertex-skew",))

    Drawing the whole figure takes seconds (its layout), so it is not run here:

    >>> with tempfile.TemporaryDirectory() as tmp:  # doctest: +SKIP
    ...     path = os.path.join(tmp, "fig.png")
    ...     _ = fullres_transport_figure(table, arrays, singular, singular_arrays, path, dpi=30)
    ...     os.path.getsize(path) > 0
    True
    """
    fig = Figure(figsize=(16, 9.2), layout="constrained")
    upper, lower = fig.subfigures(2, 1, hspace=0.03, height_ratios=[1.0, 1.05])
    ax_err = upper.add_subplot(1, 3, 1)
    full = table[table["discretisation"] != "basis"]
    for method, g in full.groupby("method", sort=False):
        g = g.sort_values("h")
        ax_err.loglog(g["h"], g["angle_error"], label=method, **_style(method))
    basis = table[table["discretisation"] == "basis"]
    for _, r in basis.iterrows():
        ax_err.loglog([r["h"]], [r["angle_error"]], "*", ms=14, color="k",
                      label=f"{r['method']}, {r['mass']}")
    ax_err.set_xlabel("mean edge length h")
    ax_err.set_ylabel("mean angle error (rad)")
    ax_err.set_title(r"$\tilde\Gamma_{U,2\pi}(U)$ on the unit sphere", fontsize=10)
    ax_err.grid(alpha=0.3, which="both")
    ax_err.legend(fontsize=7)

    ax_norm = upper.add_subplot(1, 3, 2)
    times = np.asarray(arrays["times"])
    for key in arrays:
        if key.endswith("__norm_history"):
            method = key[: -len("__norm_history")]
            hist = np.asarray(arrays[key])
            if np.all(np.isfinite(hist)):
                ax_norm.semilogy(times, hist, label=method, markevery=max(1, times.size // 10),
                                 **_style(method))
    faces = int(np.asarray(arrays["faces"]).shape[0])
    ax_norm.set_xlabel("t")
    ax_norm.set_ylabel(r"$\|e^{t\tilde\nabla_U}U\| / \|U\|$ (operator norm)")
    ax_norm.set_title(f"norm over t, {faces:,} faces", fontsize=10)
    ax_norm.grid(alpha=0.3, which="both")
    ax_norm.legend(fontsize=7)

    ax_map = upper.add_subplot(1, 3, 3, projection="3d")
    v, f = np.asarray(arrays["vertices"]), np.asarray(arrays["faces"])
    key = next((k for k in ("vertex-skew__angle_error", "vertex-skew-consistent__angle_error")
                if k in arrays), None)
    if key is not None:
        ang = np.asarray(arrays[key])
        if "mask" in arrays:  # the poles of U, where its direction is undefined
            ang = np.where(np.asarray(arrays["mask"]), ang, 0.0)
        sm = plot_face_function(ax_map, v, f, ang, cmap="magma",
                                symmetric=False, view=view,
                                title=f"angle error, {key.split('__')[0]}")
        colorbar(upper, sm, ax_map, "rad")

    sv, sf = np.asarray(singular_arrays["vertices"]), np.asarray(singular_arrays["faces"])
    V, exact = np.asarray(singular_arrays["V"]), np.asarray(singular_arrays["exact"])
    deg = int(singular["degree"].iloc[0]) if len(singular) else 0
    panels = [(V, f"V = P grad f, degree {deg}"), (exact, r"exact $\Gamma_{U,2\pi}(V)$")]
    for _, r in singular.iterrows():
        panels.append((np.asarray(singular_arrays[f"{r['method']}__result"]),
                       f"{r['method']}: rel. error {r['relative_error']:.3f}"))
    norm = mcolors.Normalize(0.0, float(np.linalg.norm(V, axis=1).max()))
    axes = [lower.add_subplot(1, len(panels), i + 1, projection="3d")
            for i in range(len(panels))]
    for ax, (X, title) in zip(axes, panels, strict=True):
        sm = plot_face_field(ax, sv, sf, X, norm=norm, view=view, title=title, n_arrows=900,
                             arrow_length=0.05)
    colorbar(lower, sm, axes, "norm")
    save_figure(fig, path, dpi)
    return fig
