"""Drawing the open-surface figure (issue 15) from the saved table and arrays only.

:func:`fig_open_surfaces`: on the open scan, its boundary loops with the smoothest and
the most Killing field (flow lines) and the vorticity of a wall-bounded Euler flow;
beside them, per analytic surface, the measured errors against their exact answers.
"""

from __future__ import annotations

import os
from collections.abc import Mapping

import numpy as np
import pandas as pd
from matplotlib.figure import Figure
from numpy.typing import NDArray

from covder.core.io import atomic_path
from covder.plots.base import plot_face_function
from covder.plots.design import draw_field_with_lines

__all__ = ["fig_open_surfaces", "ERROR_COLUMNS"]

#: the table columns drawn as bars (label, column)
ERROR_COLUMNS = (
    ("Neumann eigenvalues", "neumann_error"),
    ("Dirichlet eigenvalues", "dirichlet_error"),
    ("transport angle [rad]", "transport_error"),
    ("connection ∇*∇, Bochner", "connection_error_bochner"),
    ("connection ∇*∇, pointwise", "connection_error_pointwise"),
    ("steady residual (wall)", "steady_residual"),
    ("steady residual (closed)", "steady_residual_closed"),
    ("Killing / random energy", "killing_ratio"),
    ("1 − |harmonic · e_θ/r|", "harmonic_defect"),
)

_VIEW = (15.0, -70.0)
#: pymeshlab's scans have y up; matplotlib's 3-D axes z: (x, y, z) -> (x, -z, y)
_UP = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])


def _loops(ax, points: NDArray[np.float64]) -> None:
    ax.plot(*points.T, color="C3", lw=1.3, zorder=5)


def fig_open_surfaces(table: pd.DataFrame, arrays: Mapping[str, NDArray],
                      path: str | os.PathLike, *, scan: str = "bunny10k",
                      dpi: int = 120) -> None:
    """The open-surfaces figure (module docstring).

    Parameters
    ----------
    table : pandas.DataFrame
        Every surface's row of :func:`covder.experiments.open_surfaces.open_surface_experiment`.
    arrays : mapping of str to ndarray
        The scan's arrays (its smoothest and most Killing fields with their flow lines,
        the fluid's vorticity, the boundary loops).
    path : str or os.PathLike
        The image written.
    scan : str, optional
        The scan's name, for the titles.
    dpi : int, optional

    Returns
    -------
    None

    Examples
    --------
    An open scan's experiment takes seconds, so this example is not run:

    >>> import os, tempfile
    >>> import matplotlib
    >>> matplotlib.use("Agg")
    >>> from pathlib import Path
    >>> import yaml
    >>> import covder
    >>> from covder.experiments.open_surfaces import open_surface_experiment
    >>> from covder.plots.open_surfaces import fig_open_surfaces
    >>> root = Path(covder.__file__).parents[2]  # the repository (a source checkout)
    >>> config = yaml.load((root / "config/config.yaml").read_text(), yaml.CSafeLoader)
    >>> cfg = {**config["open_surfaces"], "n_vector": 40, "n_scalar": 40,
    ...        "design_n_vector": 40, "design_n_scalar": 100, "fluid_n_vector": 40,
    ...        "fluid_n_scalar": 16, "fluid_t_end": 0.2}
    >>> row, arrays = open_surface_experiment("bunny10k", cfg, peers=False)  # doctest: +SKIP
    >>> with tempfile.TemporaryDirectory() as tmp:  # doctest: +SKIP
    ...     path = os.path.join(tmp, "fig.png")
    ...     fig_open_surfaces(row, arrays, path, dpi=30)
    ...     os.path.getsize(path) > 0
    True
    """
    v, f = arrays["vertices"] @ _UP.T, arrays["faces"]
    loops = arrays["loops"] @ _UP.T
    fig = Figure(figsize=(17, 4.8))
    gs = fig.add_gridspec(1, 4, width_ratios=[1, 1, 1, 1.5], wspace=0.08, left=0.01,
                          right=0.98, bottom=0.22)
    panels = [("smoothest", "smoothest field"), ("killing", "most Killing field")]
    for i, (name, title) in enumerate(panels):
        ax = fig.add_subplot(gs[0, i], projection="3d")
        if f"field_{name}" in arrays:
            draw_field_with_lines(ax, v, f, arrays[f"field_{name}"] @ _UP.T,
                                  arrays[f"lines_{name}"] @ _UP.T,
                                  arrays[f"line_faces_{name}"], view=_VIEW, title=title,
                                  line_color="k")
        _loops(ax, loops)
    ax = fig.add_subplot(gs[0, 2], projection="3d")
    sm = plot_face_function(ax, v, f, arrays["fluid_vorticity"], view=_VIEW,
                            title="Euler flow with walls: vorticity")
    _loops(ax, loops)
    cb = fig.colorbar(sm, ax=ax, orientation="horizontal", shrink=0.5, fraction=0.05,
                      pad=0.0, aspect=16)
    cb.ax.tick_params(labelsize=6)
    ax = fig.add_subplot(gs[0, 3])
    t = table.copy()
    if "harmonic_correlation" in t:
        t["harmonic_defect"] = 1.0 - t["harmonic_correlation"]
    cols = [(label, c) for label, c in ERROR_COLUMNS if c in t and t[c].notna().any()]
    surfaces = [s for s in t["surface"] if s != scan]
    width = 0.8 / max(1, len(surfaces))
    x = np.arange(len(cols))
    for i, s in enumerate(surfaces):
        r = t[t["surface"] == s].iloc[0]
        vals = np.array([float(r[c]) if pd.notna(r[c]) else np.nan for _, c in cols])
        ax.bar(x + (i - (len(surfaces) - 1) / 2) * width,
               np.where(vals > 0, vals, np.nan), width,
               label=f"{s.replace('_', ' ')} ({int(r['faces']):,} faces)")
    ax.set_yscale("log")
    ax.set_xticks(x)
    ax.set_xticklabels([label for label, _ in cols], rotation=35, ha="right", fontsize=7)
    ax.tick_params(axis="y", labelsize=7)
    ax.grid(True, axis="y", which="both", alpha=0.3)
    ax.legend(fontsize=7, frameon=False)
    ax.set_title("analytic checks (relative errors unless marked)", fontsize=9)
    row = t[t["surface"] == scan]
    if len(row):
        r = row.iloc[0]
        fig.suptitle(f"Open surfaces: {scan} ({int(r['faces']):,} faces, {int(r['loops'])} "
                     f"boundary loops, red); fluid energy drift {r['energy_drift_skew']:.1e} "
                     f"(exponential-skew), wall flux {r['wall_flux']:.1e}", fontsize=10)
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=dpi, format=os.path.splitext(os.fspath(path))[1][1:] or "png")
