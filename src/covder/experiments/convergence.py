"""Convergence experiments of Section 3.5: Figure 3 (sphere, analytic ∇_U V) and
Figure 4 (ellipsoid, properties 3–7 of the covariant derivative).

Each ``*_level`` function runs one mesh of a refinement series and returns a tidy
``pandas.DataFrame`` (one row per measured quantity) plus the fields its figure
draws; :func:`fit_slopes` turns the stacked rows of a series into log–log slopes.
Errors are area-weighted: ``rmse(X) = sqrt(Σ_f area_f |X_f|² / Σ_f area_f)``.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from covder.core.mesh import Mesh
from covder.core.operators import directional_derivative, face_gradient
from covder.core.progress import track
from covder.reduced.basis import COEXACT, DEFAULT_N_SCALAR, EXACT, ScalarBasis, VectorBasis
from covder.reduced.operators import covariant_derivative
from covder.shapes import analytic as an

__all__ = [
    "rmse",
    "SPHERE_PAIRS",
    "sphere_convergence_level",
    "ellipsoid_properties_level",
    "select_property_fields",
    "fit_slopes",
    "loglog_slope",
]


def rmse(mesh: Mesh, X: NDArray[np.float64]) -> float:
    """Area-weighted root mean square of a face function or face field.

    Parameters
    ----------
    mesh : Mesh
        The surface (F faces).
    X : (F,) or (F, 3) ndarray
        The function or field.

    Returns
    -------
    float
        ``sqrt(Σ_f a_f |X_f|² / Σ_f a_f)``.

    Examples
    --------
    >>> import covder
    >>> from covder.experiments.convergence import rmse
    >>> mesh = covder.shapes.icosphere(1)
    >>> rmse(mesh, np.full(mesh.n_faces, 2.0))
    2.0
    """
    a = mesh.face_areas
    sq = X**2 if X.ndim == 1 else np.sum(X**2, axis=1)
    return float(np.sqrt(np.sum(a * sq) / a.sum()))


#: The Figure 3 pairs (U, V) as ambient maps on the unit sphere: the paper-like pair
#: (U the rotation (0, z, -y) about x, V the gradient of the linear function z) and a
#: generic pair of seeded quadratic ambient fields.
SPHERE_PAIRS: dict[str, tuple[an.AmbientField, an.AmbientField]] = {
    "paper": (an.rotation_field((1.0, 0.0, 0.0)), an.linear_gradient_field((0.0, 0.0, 1.0))),
    "generic": (an.quadratic_field(1), an.quadratic_field(2)),
}


def sphere_convergence_level(
    mesh: Mesh, scalar: ScalarBasis, n_scalars: list[int], level: int,
    n_ours: int = DEFAULT_N_SCALAR,
) -> tuple[pd.DataFrame, dict[str, NDArray]]:
    """Figure 3 on one unit-sphere mesh: ∇̃_U V against the analytic ∇_U V.

    For every pair of :data:`SPHERE_PAIRS`, at full resolution and for each reduced N_f
    in ``n_scalars`` (truncations of ``scalar``).

    Parameters
    ----------
    mesh : Mesh
        A unit-sphere mesh.
    scalar : ScalarBasis
        The largest scalar basis; the sizes ``n_scalars`` are its truncations.
    n_scalars : list of int
        The reduced sizes N_f (those above ``scalar.size`` skipped).
    level : int
        The mesh's level (written in the rows).
    n_ours : int, optional
        N_f of the saved field ``ours`` (capped at the basis size).

    Returns
    -------
    rows : pandas.DataFrame
        level, faces, h, pair, n_scalar (0 = full resolution), rmse, rel_rmse.
    fields : dict of str to (F, 3) ndarray
        The paper pair's U, V, reference and ours.

    Examples
    --------
    >>> import covder
    >>> from covder.experiments.convergence import sphere_convergence_level
    >>> mesh = covder.shapes.icosphere(1)
    >>> rows, fields = sphere_convergence_level(mesh, covder.ScalarBasis(mesh, 10), [10], 1)
    >>> rows[["pair", "n_scalar"]].values.tolist()
    [['paper', 0], ['paper', 10], ['generic', 0], ['generic', 10]]
    >>> sorted(fields)
    ['U', 'V', 'ours', 'reference']
    """
    rows, fields = [], {}
    settings = [None, *[n for n in n_scalars if n <= scalar.size]]
    pairs = track(SPHERE_PAIRS.items(), f"Figure 3, level {level}",
                  info=lambda kv: f"pair {kv[0]}")
    for name, (aU, aV) in pairs:
        U = an.sample_face_field(mesh, an.UNIT_SPHERE, aU)
        V = an.sample_face_field(mesh, an.UNIT_SPHERE, aV)
        ref = an.covariant_derivative_reference(mesh, an.UNIT_SPHERE, aU, aV)
        ref_norm = rmse(mesh, ref)
        for ns in settings:
            sb = None if ns is None else scalar.truncated(ns)
            W = covariant_derivative(mesh, U, V, n_scalar=sb)
            err = rmse(mesh, W - ref)
            rows.append({"level": level, "faces": mesh.n_faces, "h": mesh.mean_edge_length,
                         "pair": name, "n_scalar": 0 if ns is None else ns,
                         "rmse": err, "rel_rmse": err / ref_norm})
        if name == "paper":
            fields = {"U": U, "V": V, "reference": ref,
                      "ours": covariant_derivative(
                          mesh, U, V, n_scalar=scalar.truncated(min(n_ours, scalar.size)))}
    return pd.DataFrame(rows), fields


def select_property_fields(basis: VectorBasis) -> dict[str, int]:
    """Indices of the Figure 4 fields U, V, W in ``basis``.

    The paper uses eigen 1-forms 4, 3 and 1 as U, V, W. Forms 3 and 4 are an exact /
    co-exact pair with nearly equal eigenvalues whose order can swap between levels, so
    they are chosen by kind: U is the co-exact and V the exact member of the first pair
    after form 1, W is form 1.

    Parameters
    ----------
    basis : VectorBasis
        A Hodge basis (its ``kinds``), of at least four fields.

    Returns
    -------
    dict of str to int
        ``{"U": …, "V": …, "W": 0}``.

    Examples
    --------
    >>> import covder
    >>> from covder.experiments.convergence import select_property_fields
    >>> basis = covder.VectorBasis(covder.shapes.icosphere(1), 10, n_scalar=10)
    >>> idx = select_property_fields(basis)
    >>> sorted(idx), idx["W"]
    (['U', 'V', 'W'], 0)
    """
    kinds = basis.kinds
    ex = next(i for i in range(2, basis.size) if kinds[i] == EXACT)
    co = next(i for i in range(2, basis.size) if kinds[i] == COEXACT)
    return {"U": co, "V": ex, "W": 0}


def ellipsoid_properties_level(
    mesh: Mesh, vector: VectorBasis, scalar: ScalarBasis, level: int,
    f_index: int = 7, g_index: int = 9,
) -> tuple[pd.DataFrame, dict[str, NDArray]]:
    """Figure 4 on one mesh: RMSE of LHS − RHS of properties 3–7 (eqs. 3–7).

    With the reduced covariant derivative in ``scalar``. f, g are scalar eigenfunctions
    ``f_index``, ``g_index`` (0-based; the paper's eighth and tenth), U, V, W the
    fields of :func:`select_property_fields`.

    Parameters
    ----------
    mesh : Mesh
        The surface.
    vector : VectorBasis
        The basis U, V, W are taken from.
    scalar : ScalarBasis
        The scalar basis of ∇̃ and of f, g (more than ``g_index`` functions).
    level : int
        The mesh's level (written in the rows).
    f_index, g_index : int, optional
        The scalar eigenfunctions f and g.

    Returns
    -------
    rows : pandas.DataFrame
        level, faces, h, property, rmse, rel_rmse (relative to the RMS of the equation's
        first RHS term).
    fields : dict of str to ndarray
        U, V, W (F, 3) and f, g (F,).

    Examples
    --------
    >>> import covder
    >>> from covder.experiments.convergence import ellipsoid_properties_level
    >>> mesh = covder.shapes.icosphere(1)
    >>> vector = covder.VectorBasis(mesh, 10, n_scalar=10)
    >>> rows, fields = ellipsoid_properties_level(mesh, vector, vector.scalar, 1)
    >>> rows["property"].tolist(), bool(rows.loc[0, "rel_rmse"] < 1e-12)  # (3) is exact
    ([3, 4, 5, 6, 7], True)
    """
    idx = select_property_fields(vector)
    U, V, W = (vector.fields[idx[k]] for k in ("U", "V", "W"))
    f = scalar.functions[:, f_index]
    g = scalar.functions[:, g_index]

    def nab(X, Y):
        return covariant_derivative(mesh, X, Y, n_scalar=scalar)

    def Df(X, h):
        return scalar.project(directional_derivative(mesh, X) @ scalar.project(h))

    def dot(X, Y):
        return np.einsum("ij,ij->i", X, Y)

    nUV = nab(U, V)
    nUW = nab(U, W)
    res = {}
    # (3) linearity in V, exact by construction
    lhs = nab(U, V + 2.5 * W)
    res[3] = (lhs - nUV - 2.5 * nUW, lhs)
    # (4) product rule
    rhs = f[:, None] * nUV + V * Df(U, f)[:, None]
    res[4] = (nab(U, f[:, None] * V) - rhs, rhs)
    # (5) locality: linearity over functions in the direction
    rhs = f[:, None] * nUV + g[:, None] * nab(W, V)
    res[5] = (nab(f[:, None] * U + g[:, None] * W, V) - rhs, rhs)
    # (6) metric compatibility
    rhs = dot(nUV, W) + dot(V, nUW)
    res[6] = (Df(U, dot(V, W)) - rhs, rhs)
    # (7) symmetric Hessian
    grad_f = mesh.project_to_faces((face_gradient(mesh) @ f).reshape(-1, 3))
    lhs = dot(nab(U, grad_f), V)
    res[7] = (lhs - dot(nab(V, grad_f), U), lhs)
    rows = [{"level": level, "faces": mesh.n_faces, "h": mesh.mean_edge_length,
             "property": p, "rmse": rmse(mesh, r), "rel_rmse": rmse(mesh, r) / rmse(mesh, ref)}
            for p, (r, ref) in res.items()]
    fields = {"U": U, "V": V, "W": W, "f": f, "g": g}
    return pd.DataFrame(rows), fields


def loglog_slope(h: NDArray[np.float64], y: NDArray[np.float64]) -> float:
    """Least-squares slope of ``log y`` against ``log h``.

    The convergence order when y is an error and h the mean edge length.

    Parameters
    ----------
    h, y : array_like
        Positive values of equal length.

    Returns
    -------
    float
        The slope; NaN with fewer than two points.

    Examples
    --------
    >>> from covder.experiments.convergence import loglog_slope
    >>> round(loglog_slope([0.1, 0.05, 0.025], [0.02, 0.005, 0.00125]), 6)
    2.0
    """
    h, y = np.asarray(h, dtype=np.float64), np.asarray(y, dtype=np.float64)
    if h.size < 2:
        return float("nan")
    return float(np.polyfit(np.log(h), np.log(y), 1)[0])


def fit_slopes(df: pd.DataFrame, by: list[str], y: str = "rmse") -> pd.DataFrame:
    """Least-squares slope of log(y) against log(h) for each group of ``by``.

    :func:`loglog_slope` over the rows with y > 0.

    Parameters
    ----------
    df : pandas.DataFrame
        Rows with a column ``h``, the column ``y`` and the columns ``by``.
    by : list of str
        The grouping columns.
    y : str, optional
        The error column.

    Returns
    -------
    pandas.DataFrame
        Columns ``by``, ``slope``, ``levels`` and ``finest_<y>`` (y at the smallest h).

    Examples
    --------
    >>> import pandas as pd
    >>> from covder.experiments.convergence import fit_slopes
    >>> df = pd.DataFrame({"pair": ["a"] * 3, "h": [0.1, 0.05, 0.025],
    ...                    "rmse": [0.01, 0.005, 0.0025]})
    >>> fit_slopes(df, ["pair"]).round(6).to_dict("records")
    [{'pair': 'a', 'slope': 1.0, 'levels': 3, 'finest_rmse': 0.0025}]
    """
    out = []
    for key, grp in df.groupby(by, sort=True):
        grp = grp.sort_values("h")
        ok = grp[y] > 0
        slope = loglog_slope(grp["h"][ok], grp[y][ok])
        key = key if isinstance(key, tuple) else (key,)
        out.append({**dict(zip(by, key, strict=True)), "slope": slope,
                    "levels": len(grp), "finest_" + y: float(grp[y].iloc[0])})
    return pd.DataFrame(out)
