"""Drawing the invariance figure (Section 5.1, limitations) from the saved table only.

:func:`fig_invariance`: (a) the change of ∇̃_U V and of Γ̃_{U,t}(V) under a rigid
motion against N_f (full resolution at the right), per construction; (b, c) the same
under the isometric bending of a strip onto a cylinder, per grid (h) and gradient;
(d) the bending's change at full resolution against h, with its log-log slope.
Reads :func:`covder.experiments.invariance.rigid_motion_experiment` /
``isometric_bending_experiment`` rows (``results/tables/invariance.csv``).
"""

from __future__ import annotations

import os

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from covder.plots.base import save_figure

__all__ = ["fig_invariance"]

_QUANTITY = {"covariant_derivative": r"$\tilde\nabla_U V$", "transport": r"$\tilde\Gamma_{U,t}(V)$"}
_GRADIENT_STYLE = {"face": "-", "p1": "--", "vertex": ":"}


def _slope(h: np.ndarray, y: np.ndarray) -> float:
    ok = (y > 0) & np.isfinite(y)
    return float(np.polyfit(np.log(h[ok]), np.log(y[ok]), 1)[0]) if ok.sum() >= 2 else np.nan


def _against_nf(ax, t: pd.DataFrame, groups: list[str], label) -> None:
    """One line per group: change against N_f, the full-resolution value (N_f = 0)
    drawn at the right end as a marker."""
    right = 2 * t.loc[t["n_scalar"] > 0, "n_scalar"].max() if (t["n_scalar"] > 0).any() else 1
    colours: dict = {}
    for key, g in t.groupby(groups, sort=True):
        k = dict(zip(groups, key if isinstance(key, tuple) else (key,), strict=True))
        red = g[g["n_scalar"] > 0].sort_values("n_scalar")
        full = g[g["n_scalar"] == 0]
        # one colour per group but for the gradient, which sets the line style
        ck = tuple(v for name, v in k.items() if name != "gradient")
        colour = colours.setdefault(ck, f"C{len(colours)}")
        line, = ax.plot(red["n_scalar"], red["change"], _GRADIENT_STYLE.get(k.get("gradient"), "-"),
                        marker="o", ms=3, color=colour, label=label(k))
        if len(full):
            ax.plot([right], full["change"].iloc[:1], marker="*", ms=9, color=line.get_color(),
                    ls="none")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(r"$N_f$ (★ at the right: full resolution)")
    ax.set_ylabel(r"relative change $\|T X - X'\| / \|X\|$")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)


def fig_invariance(table: pd.DataFrame, path: str | os.PathLike, *, dpi: int = 130) -> Figure:
    """Write the invariance figure (module docstring) to ``path``.

    Parameters
    ----------
    table : pandas.DataFrame
        The rows of :func:`covder.experiments.invariance.rigid_motion_experiment` and
        :func:`~covder.experiments.invariance.isometric_bending_experiment` together.
    path : str or os.PathLike
        The image written.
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
    >>> from covder.experiments import invariance
    >>> from covder.plots.invariance import fig_invariance
    >>> mesh = covder.shapes.icosphere(1)
    >>> U, V = covder.VectorBasis(mesh, 2, n_scalar=10).fields
    >>> table = pd.concat([
    ...     invariance.rigid_motion_experiment(mesh, U, V, n_scalars=(10,), n_vector=6),
    ...     invariance.isometric_bending_experiment((4,), n_scalars=(5,), n_vector=4)])

    Drawing the whole figure takes seconds (its layout), so it is not run here:

    >>> with tempfile.TemporaryDirectory() as tmp:  # doctest: +SKIP
    ...     path = os.path.join(tmp, "fig.png")
    ...     _ = fig_invariance(table, path, dpi=30)
    ...     os.path.getsize(path) > 0
    True
    """
    fig = Figure(figsize=(13, 9.5), layout="constrained")
    axes = [fig.add_subplot(2, 2, i + 1) for i in range(4)]
    rigid = table[table["deformation"] == "rigid"]
    bend = table[table["deformation"] == "cylinder"]
    if len(rigid):
        _against_nf(axes[0], rigid, ["construction", "quantity"],
                    lambda k: f"{_QUANTITY[k['quantity']]}, {k['construction']} bases")
        r = rigid.iloc[0]
        axes[0].set_title(f"(a) rigid motion of {r['surface']} ({int(r['faces']):,} faces): "
                          "bases recomputed on the moved mesh", fontsize=9)
    for ax, q, letter in ((axes[1], "covariant_derivative", "b"), (axes[2], "transport", "c")):
        sub = bend[bend["quantity"] == q]
        if len(sub):
            h_of = dict(zip(sub["level"], sub["h"], strict=False))
            _against_nf(ax, sub, ["level", "gradient"],
                        lambda k, h_of=h_of: f"h = {h_of[k['level']]:.3f}, "
                                             f"{k['gradient']} gradient")
            ax.set_title(f"({letter}) strip rolled onto a cylinder (isometric): "
                         f"{_QUANTITY[q]}", fontsize=9)
    full = bend[bend["n_scalar"] == 0]
    ax = axes[3]
    for i, (q, g) in enumerate(full.groupby("quantity", sort=True)):
        g = g.sort_values("h")
        h, y = g["h"].to_numpy(float), g["change"].to_numpy(float)
        ax.loglog(h, y, "o-", color=f"C{i}",
                  label=f"{_QUANTITY[q]} (slope {_slope(h, y):.2f})")
    ax.set_xlabel("mean edge length h")
    ax.set_ylabel("relative change at full resolution")
    ax.set_title("(d) the isometric bending at full resolution (∇̃_U V: eq. 9; "
                 "Γ̃: the sparse P1 operator)", fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    if len(full):
        ax.legend(fontsize=8)
    save_figure(fig, path, dpi)
    return fig
