"""Full-resolution transport experiments (beyond the paper): the sphere's convergence
against the reduced basis, and fields with singularities."""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence

import numpy as np
import pandas as pd
import scipy.sparse.linalg as spla
from numpy.typing import NDArray

from covder.apps.transport import DEFAULT_NORM_THRESHOLD
from covder.core.checks import check_mesh, check_time
from covder.core.measures import angle_between, l2_norm, masked_mean
from covder.core.mesh import Mesh
from covder.core.resources import measure
from covder.experiments.ablations import FULLRES_METHODS as METHODS
from covder.experiments.ablations import full_resolution_variant
from covder.experiments.convergence import loglog_slope
from covder.experiments.transport import transport_sphere_experiment
from covder.reduced.basis import VectorBasis
from covder.reduced.operators import nabla_u_matrix
from covder.shapes.analytic import rotation_transport_reference, sphere_transport_reference


# --------------------------------------------------------------------------- experiment
def fullres_sphere_experiment(
    mesh: Mesh,
    methods: Sequence[str] = tuple(METHODS),
    t: float = 2 * np.pi,
    *,
    threshold: float | None = None,
    history: int | None = 41,
    measure_memory: bool = True,
) -> tuple[pd.DataFrame, dict[str, NDArray]]:
    """Figure 6 at full resolution: ``Γ̃_{U,t}(U)`` on the unit sphere for each method.

    Each method of :data:`METHODS` against :func:`covder.analytic.sphere_transport_reference`
    (U = (0, z, -y)), with the same angle and norm definitions as
    :func:`covder.experiments.transport.transport_sphere_experiment`.

    Parameters
    ----------
    mesh : Mesh
        A unit-sphere mesh.
    methods : sequence of str, optional
        Names of :data:`METHODS` (:data:`~covder.experiments.ablations.FULLRES_METHODS`).
    t : float, optional
        The transport time (2π: one turn).
    threshold : float, optional
        Faces with ``|U|`` above it are averaged (default
        :data:`covder.transport.DEFAULT_NORM_THRESHOLD`).
    history : int, optional
        Times in [0, t] the operator-norm ratio is recorded at (0 or None: none).
    measure_memory : bool, optional
        Whether to measure the peak memory (:func:`covder.core.resources.measure`).

    Returns
    -------
    rows : pandas.DataFrame
        One per method: ``faces, vertices, h`` (mean edge length), ``method,
        discretisation, stabilise, mass, dofs, t``, ``angle_error`` (area-weighted mean
        angle, rad, over faces with ``|U| > threshold``), ``angle_error_max``,
        ``norm_ratio`` (‖Γ̃U‖ / ‖U‖ of the face fields, L²), ``norm_ratio_operator`` (the
        same in the operator's own mass norm: 1 to round-off for skew),
        ``norm_ratio_max`` (largest operator-norm ratio over ``history`` times in [0, t];
        NaN with ``history`` 0 or None), ``skew_defect``, ``time_assemble``,
        ``time_transport`` (s: the exponential action to t, through the ``history`` times
        when they are asked for), ``peak_mb`` (peak memory of assembly + transport above
        the baseline, MiB; NaN without ``measure_memory``).
    arrays : dict of str to ndarray
        ``vertices, faces, U, exact, times, mask`` (the faces averaged) and per method
        ``<method>__result`` (m, 3), ``<method>__angle_error`` (m,),
        ``<method>__norm_history`` (history,).

    Raises
    ------
    ValueError
        If a method is unknown.

    Examples
    --------
    >>> import covder
    >>> from covder.experiments.fullres import fullres_sphere_experiment
    >>> rows, arrays = fullres_sphere_experiment(covder.shapes.icosphere(1), ("face-skew",),
    ...                                          history=3, measure_memory=False)
    >>> rows.loc[0, "method"], int(rows.loc[0, "dofs"])
    ('face-skew', 160)
    >>> round(float(rows.loc[0, "norm_ratio_operator"]), 9)  # skew: the norm is kept
    1.0
    """

    check_mesh(mesh)
    t = check_time(t)
    threshold = DEFAULT_NORM_THRESHOLD if threshold is None else float(threshold)
    unknown = [m for m in methods if m not in METHODS]
    if unknown:
        raise ValueError(f"unknown methods {unknown}; known: {', '.join(METHODS)}")
    U, exact = sphere_transport_reference(mesh, t)
    mask = np.linalg.norm(U, axis=1) > threshold
    times = np.linspace(0.0, t, int(history) if history else 2)
    rows: list[dict] = []
    arrays: dict[str, NDArray] = {"vertices": mesh.vertices, "faces": mesh.faces, "U": U,
                                  "exact": exact, "times": times, "mask": mask}
    for name in methods:
        disc, stab, mass = METHODS[name]

        def run(disc=disc, stab=stab, mass=mass):
            op = full_resolution_variant(mesh, U, disc, stab, mass)
            t0 = time.perf_counter()
            a0 = op.coefficients(U)
            # one exponential action through the history's times: its last value is
            # the transport to t (a second action to t alone would double the cost)
            hist = (op.transport_coefficients(a0, t, num=int(history)) if history
                    else op.transport_coefficients(a0, t)[None])
            return op, hist, time.perf_counter() - t0

        if measure_memory:
            m = measure(run, keep=True, repeat=False)
            op, hist, elapsed = m.result
            peak = m.peak_mb
        else:
            op, hist, elapsed = run()
            peak = float("nan")
        c = hist[-1]
        ours = op.field(c)
        n0 = op.norm(op.coefficients(U))
        if history:
            norm_hist = np.array([op.norm(h) for h in hist]) / n0
        else:
            norm_hist = np.full(times.size, np.nan)
        ang = angle_between(ours, exact)
        rows.append({
            "faces": mesh.n_faces, "vertices": mesh.n_vertices, "h": mesh.mean_edge_length,
            "method": name, "discretisation": disc, "stabilise": stab,
            "mass": mass if disc == "vertex" else "area", "dofs": op.size, "t": t,
            "angle_error": masked_mean(mesh, ang, mask),
            "angle_error_max": float(ang[mask].max()),
            "norm_ratio": l2_norm(mesh, ours) / l2_norm(mesh, U),
            "norm_ratio_operator": op.norm(c) / n0,
            "norm_ratio_max": float(np.max(norm_hist)),
            "skew_defect": op.skew_defect(),
            "time_assemble": op.time_assemble, "time_transport": elapsed, "peak_mb": peak,
        })
        arrays[f"{name}__result"] = ours
        arrays[f"{name}__angle_error"] = ang
        arrays[f"{name}__norm_history"] = norm_hist
    return pd.DataFrame(rows), arrays


def convergence_slopes(table: pd.DataFrame, value: str = "angle_error") -> pd.DataFrame:
    """Least-squares slope of ``log value`` against ``log h`` per method.

    Rows with at least two levels; :func:`covder.experiments.convergence.loglog_slope`.

    Parameters
    ----------
    table : pandas.DataFrame
        Rows with columns method, h and ``value``.
    value : str, optional
        The column fitted.

    Returns
    -------
    pandas.DataFrame
        Columns ``method, levels, slope, first, last`` (the coarsest and the finest value).

    Examples
    --------
    >>> import pandas as pd
    >>> from covder.experiments.fullres import convergence_slopes
    >>> table = pd.DataFrame({"method": ["face-skew"] * 2, "h": [0.2, 0.1],
    ...                       "angle_error": [0.08, 0.02]})
    >>> convergence_slopes(table).round(3).to_dict("records")
    [{'method': 'face-skew', 'levels': 2, 'slope': 2.0, 'first': 0.08, 'last': 0.02}]
    """
    rows = []
    for method, g in table.dropna(subset=["h", value]).groupby("method", sort=False):
        g = g.sort_values("h", ascending=False)
        if len(g) < 2:
            continue
        rows.append({"method": method, "levels": len(g),
                     "slope": loglog_slope(g["h"], g[value]),
                     "first": float(g[value].iloc[0]), "last": float(g[value].iloc[-1])})
    return pd.DataFrame(rows, columns=["method", "levels", "slope", "first", "last"])


def basis_transport_row(basis: VectorBasis, t: float = 2 * np.pi, *,
                        history: int = 41) -> pd.DataFrame:
    """The reduced-basis reference row of the full-resolution table, same run.

    :func:`covder.experiments.transport.transport_sphere_experiment` at N_D =
    ``basis.size`` (its ``angle_error`` and ``norm_ratio``; the N_f is
    ``basis.n_scalar``), and the time and peak memory
    (:func:`covder.core.resources.measure`) of the transport alone: ``nabla_u_matrix`` +
    ``expm_multiply`` + the field.

    Parameters
    ----------
    basis : VectorBasis
        A basis on a unit-sphere mesh.
    t : float, optional
        The transport time.
    history : int, optional
        Times the coefficient norm is recorded at for ``norm_ratio_max``.

    Returns
    -------
    pandas.DataFrame
        One row, columns as in :func:`fullres_sphere_experiment` (``method`` =
        ``"basis N_D=<k>"``, ``dofs`` = N_D; the basis is orthonormal, so the operator
        norm is the coefficient norm; ``skew_defect`` is ‖C + Cᵀ‖_F / ‖C‖_F of the
        (N_D, N_D) matrix).

    Examples
    --------
    >>> import covder
    >>> from covder.experiments.fullres import basis_transport_row
    >>> basis = covder.VectorBasis(covder.shapes.icosphere(1), 10, n_scalar=20)
    >>> row = basis_transport_row(basis, history=3)
    >>> row.loc[0, "method"], int(row.loc[0, "dofs"])
    ('basis N_D=10', 10)
    """

    t = check_time(t)
    mesh = basis.mesh
    table, _ = transport_sphere_experiment(basis, [basis.size], t, n_lines=0)
    r = table.iloc[-1]
    U, _ = sphere_transport_reference(mesh, t)
    a = basis.coefficients(U)
    clock: dict[str, float] = {}

    def run():
        t0 = time.perf_counter()
        C = nabla_u_matrix(basis, U)
        t1 = time.perf_counter()
        basis.field(spla.expm_multiply(t * C, a))  # the field is part of the cost
        clock.update(assemble=t1 - t0, transport=time.perf_counter() - t1)
        return C

    m = measure(run, keep=True, repeat=False)
    C = m.result
    hist = spla.expm_multiply(C, a, start=0.0, stop=t, num=max(2, int(history)),
                              endpoint=True)
    return pd.DataFrame([{
        "faces": mesh.n_faces, "vertices": mesh.n_vertices, "h": mesh.mean_edge_length,
        "method": f"basis N_D={basis.size}", "discretisation": "basis",
        "stabilise": "none", "mass": f"N_f={int(r['n_scalar'])}", "dofs": basis.size, "t": t,
        "angle_error": float(r["angle_error"]), "angle_error_max": float(r["angle_error_max"]),
        "norm_ratio": float(r["norm_ratio"]),
        "norm_ratio_operator": float(np.linalg.norm(hist[-1]) / np.linalg.norm(a)),
        "norm_ratio_max": float(np.linalg.norm(hist, axis=1).max() / np.linalg.norm(a)),
        "skew_defect": float(np.linalg.norm(C + C.T) / np.linalg.norm(C)),
        "time_assemble": clock["assemble"], "time_transport": clock["transport"],
        "peak_mb": m.peak_mb,
    }])


def fullres_table(parts: Sequence[pd.DataFrame]) -> tuple[pd.DataFrame, pd.DataFrame]:
    """The table ``fullres_transport`` and its convergence slopes.

    The rows of :func:`fullres_sphere_experiment` and :func:`basis_transport_row` with a
    ``level`` column (log4(faces / 20)) and their :func:`convergence_slopes` of the
    angle error over the levels.

    Parameters
    ----------
    parts : sequence of pandas.DataFrame
        The rows of every level and method.

    Returns
    -------
    table : pandas.DataFrame
        The rows with ``level`` first.
    slopes : pandas.DataFrame
        :func:`convergence_slopes` of ``angle_error``.

    Examples
    --------
    >>> import covder
    >>> from covder.experiments.fullres import fullres_sphere_experiment, fullres_table
    >>> rows, _ = fullres_sphere_experiment(covder.shapes.icosphere(1), ("face-skew",),
    ...                                     history=3, measure_memory=False)
    >>> table, slopes = fullres_table([rows])
    >>> table.loc[0, ["level", "faces"]].tolist(), slopes.empty  # one level: no slope
    ([1, 80], True)
    """
    table = pd.concat(list(parts), ignore_index=True)
    table.insert(0, "level", np.round(np.log(table["faces"] / 20) / np.log(4)).astype(int))
    table = table.sort_values(["method", "level"], kind="stable").reset_index(drop=True)
    return table, convergence_slopes(table)


# --------------------------------------------------------------------------- many singularities
def singular_field(degree: int) -> Callable[[NDArray], NDArray]:
    """A gradient field with many zeros: the ambient gradient of a sum of harmonic polynomials.

    ``f(x) = Re((x₀ + i x₁)^d) + Re((x₁ + i x₂)^d) + Re((x₂ + i x₀)^d)`` (d = ``degree``):
    its tangent part on the unit sphere is a gradient field with many zeros (critical
    points of f) — far more than a basis of 300 eigenfields (spherical degree ≤ 11) can
    resolve once d ≳ 12.

    Parameters
    ----------
    degree : int
        d ≥ 1.

    Returns
    -------
    callable
        ``(n, 3) points -> (n, 3)`` ambient gradients ∇f.

    Raises
    ------
    ValueError
        If ``degree`` < 1.

    Examples
    --------
    >>> import numpy as np
    >>> from covder.experiments.fullres import singular_field
    >>> singular_field(3)(np.array([[0.6, 0.8, 0.0]])).round(2)
    array([[-0.84, -0.96, -1.08]])
    """
    d = int(degree)
    if d < 1:
        raise ValueError(f"degree must be at least 1; got {degree}")

    def grad(x: NDArray) -> NDArray:
        # (c + i s) = (x_a + i x_b)^(d-1) by the real recurrence, so that a complex
        # argument (a complex step) sees the real-analytic polynomial
        x = np.asarray(x)
        g = np.zeros(x.shape, dtype=np.result_type(x, np.float64))
        for a, b in ((0, 1), (1, 2), (2, 0)):
            c, s = np.ones_like(x[..., a]), np.zeros_like(x[..., a])
            for _ in range(d - 1):
                c, s = c * x[..., a] - s * x[..., b], c * x[..., b] + s * x[..., a]
            g[..., a] += d * c  # ∂_a Re(z^d) = d Re(z^(d-1))
            g[..., b] -= d * s  # ∂_b Re(z^d) = Re(i d z^(d-1))
        return g

    return grad


def fullres_singularity_experiment(
    mesh: Mesh,
    basis: VectorBasis | None = None,
    degree: int = 16,
    t: float = 2 * np.pi,
    methods: Sequence[str] = ("vertex-skew", "vertex-skew-consistent"),
) -> tuple[pd.DataFrame, dict[str, NDArray]]:
    """Transport of a many-singularity field along the rotation U = (0, z, -y).

    :func:`singular_field` of ``degree`` on the unit sphere for time t, full resolution
    (``methods`` of :data:`METHODS`) against the reduced basis (``basis``, if given:
    eq. 12 in its N_D fields) and the exact answer (:func:`rotation_transport_reference`).

    Parameters
    ----------
    mesh : Mesh
        A unit-sphere mesh.
    basis : VectorBasis, optional
        The reduced basis compared (None: full resolution only).
    degree : int, optional
        The field's degree d.
    t : float, optional
        The transport time.
    methods : sequence of str, optional
        Names of :data:`METHODS`.

    Returns
    -------
    rows : pandas.DataFrame
        ``method, faces, degree, t``, ``relative_error`` (‖ours − exact‖ / ‖exact‖, L²),
        ``angle_error`` (area-weighted mean angle over faces where both ``|U|`` and ``|exact|``
        exceed 0.05 / 0.2 of their maxima: away from V's zeros, where its angle is
        undefined), ``norm_ratio``, ``projection_error`` (‖V − Π V‖ / ‖V‖ of the method's
        own representation: what the basis or the hat functions can hold), ``time`` (s).
    arrays : dict of str to ndarray
        ``vertices, faces, U, V, exact`` and ``<method>__result``.

    Raises
    ------
    ValueError
        If a method is unknown or ``degree`` < 1.

    Examples
    --------
    >>> import covder
    >>> from covder.experiments.fullres import fullres_singularity_experiment
    >>> mesh = covder.shapes.icosphere(1)
    >>> rows, arrays = fullres_singularity_experiment(
    ...     mesh, covder.VectorBasis(mesh, 10, n_scalar=20), degree=3, methods=("vertex-skew",))
    >>> rows["method"].tolist()
    ['basis N_D=10', 'vertex-skew']
    """

    check_mesh(mesh)
    U, V, exact = rotation_transport_reference(mesh, singular_field(degree), t)
    nU, nE = np.linalg.norm(U, axis=1), np.linalg.norm(exact, axis=1)
    mask = (nU > 0.05 * nU.max()) & (nE > 0.2 * nE.max())
    rows, arrays = [], {"vertices": mesh.vertices, "faces": mesh.faces, "U": U, "V": V,
                        "exact": exact}

    def add(name: str, ours: NDArray, proj: NDArray, elapsed: float) -> None:
        rows.append({
            "method": name, "faces": mesh.n_faces, "degree": int(degree), "t": t,
            "relative_error": l2_norm(mesh, ours - exact) / l2_norm(mesh, exact),
            "angle_error": masked_mean(mesh, angle_between(ours, exact), mask),
            "norm_ratio": l2_norm(mesh, ours) / l2_norm(mesh, V),
            "projection_error": l2_norm(mesh, V - proj) / l2_norm(mesh, V), "time": elapsed,
        })
        arrays[f"{name}__result"] = ours

    if basis is not None:
        t0 = time.perf_counter()
        C = nabla_u_matrix(basis, U)
        ours = mesh.project_to_faces(basis.field(spla.expm_multiply(t * C,
                                                                    basis.coefficients(V))))
        add(f"basis N_D={basis.size}", ours, basis.project(V), time.perf_counter() - t0)
    for name in methods:
        if name not in METHODS:
            raise ValueError(f"unknown method {name!r}; known: {', '.join(METHODS)}")
        t0 = time.perf_counter()
        op = full_resolution_variant(mesh, U, *METHODS[name])
        a = op.coefficients(V)
        ours = op.field(op.transport_coefficients(a, t))
        add(name, ours, op.field(a), time.perf_counter() - t0)
    return pd.DataFrame(rows), arrays
