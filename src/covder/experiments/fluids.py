"""The fluid figures' experiments: steady states (Section 5.3), the periodic flow
(Figure 13), vortex dynamics (Figures 14–16) and the viscous decay rates."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from covder.apps.fluids import (
    VORTEX_KINDS,
    CurlProjection,
    FluidModel,
    Simulation,
    SphereRotation,
    eigenvalue_group,
    harmonic_stream_field,
    killing_field,
    mean_norm,
    merge_events,
    method_tag,
    periodic_initial_state,
    place_vortices,
    point_vortex_state,
    simulate,
    tangent_frame,
    track_cores,
    viscous_rate_coefficient,
    vorticity_histogram_distance,
)
from covder.experiments.ablations import (
    face_rotated_gradients,
    hodge_rate_coefficient,
    hodge_viscous_form,
    spectral_poisson_matrix,
)
from covder.reduced.basis import ScalarBasis
from covder.reduced.operators import covariant_derivative

#: the viscous operators the viscosity experiment compares: the library's deformation
#: (Killing) operator and, for contrast, the Hodge Laplacian (an ablation)
VISCOUS_OPERATORS = ("deformation", "hodge")
#: the rotated gradients and Poisson solves the steady-state table compares: the basis's
#: own (its construction's name: "whitney" for a Hodge basis, "p1" for a P1 one) and the
#: paper's J∇̃φ ("face_gradient"); the Galerkin solve and the paper's "spectral" one
CURLS = ("auto", "whitney", "p1", "face_gradient")
POISSON = ("galerkin", "spectral")


def curl_projection_variant(scalar: ScalarBasis, curl: str = "auto",
                            poisson: str = "galerkin") -> CurlProjection:
    """A :class:`~covder.fluids.CurlProjection` of the steady-state table.

    Parameters
    ----------
    scalar : ScalarBasis
        The stream-function basis.
    curl : {"auto", "whitney", "p1", "face_gradient"}, optional
        "auto" (or the basis's own, "whitney" / "p1") or the paper's "face_gradient"
        (:func:`~covder.experiments.ablations.face_rotated_gradients`).
    poisson : {"galerkin", "spectral"}, optional
        The library's Galerkin solve or the paper's "spectral"
        (:func:`~covder.experiments.ablations.spectral_poisson_matrix`).

    Returns
    -------
    CurlProjection
        The projection onto divergence-free fields.

    Raises
    ------
    ValueError
        If ``curl`` or ``poisson`` is unknown, or ``curl`` needs the other construction.

    Examples
    --------
    >>> import covder
    >>> from covder.experiments.fluids import curl_projection_variant
    >>> scalar = covder.ScalarBasis(covder.shapes.icosphere(1), 20)
    >>> type(curl_projection_variant(scalar, "face_gradient", "spectral")).__name__
    'CurlProjection'
    """
    _check_variant(scalar, curl, poisson)
    Z = face_rotated_gradients(scalar) if curl == "face_gradient" else None
    S = spectral_poisson_matrix(scalar) if poisson == "spectral" else None
    return CurlProjection(scalar, rotated_gradients=Z, poisson_matrix=S)


def _check_variant(scalar: ScalarBasis, curl: str, poisson: str) -> str:
    """The basis's own curl's name ("p1" or "whitney"), or a ValueError for an unknown or
    inapplicable ``curl`` / ``poisson``."""
    if curl not in CURLS:
        raise ValueError(f"curl must be one of {CURLS}; got {curl!r}")
    if poisson not in POISSON:
        raise ValueError(f"poisson must be one of {POISSON}; got {poisson!r}")
    own = "p1" if scalar.construction == "p1" else "whitney"
    if curl not in ("auto", own, "face_gradient"):
        raise ValueError(f"curl={curl!r} needs a {'P1' if curl == 'p1' else 'Hodge'} scalar "
                         f"basis; this one is {scalar.construction!r}")
    return own


def steady_states(
    scalar: ScalarBasis,
    n_scalars: list[int] | tuple[int, ...] = (25, 49, 64, 100),
    degrees: list[int] | tuple[int, ...] = (2, 3),
    *,
    axis: NDArray | tuple = (0.3, 0.5, 0.8),
    poisson: list[str] | tuple[str, ...] = ("galerkin",),
    curls: list[str] | tuple[str, ...] = ("whitney",),
    discrete: bool = True,
    level: int | None = None,
):
    """Steady-state residuals on the unit sphere (Section 5.3).

    ``mean‖P_curl(∇̃_U U)‖ / mean‖U‖`` on the mesh, with N_f = each of ``n_scalars``,
    for the Killing field ``axis × x`` (field "killing"), for ``J ∇Y`` with Y a
    spherical harmonic of each degree (:func:`harmonic_stream_field`, field
    "J grad Y"), and (``discrete``) for ``J ∇̃ φ`` with φ the first eigenfunction of
    each degree's group of the scalar basis (field "J grad phi"; the paper's choice,
    but ``∇̃`` of a face function is noisy — O(h^0.5) — so this field is rough).

    Parameters
    ----------
    scalar : ScalarBasis
        The largest scalar basis: it is truncated for each N_f, and the discrete φ come
        from it.
    n_scalars : sequence of int, optional
        The sizes N_f.
    degrees : sequence of int, optional
        The spherical-harmonic degrees.
    axis : (3,) array_like, optional
        The Killing field's axis.
    poisson : sequence of str, optional
        The Poisson solves (:func:`curl_projection_variant`).
    curls : sequence of str, optional
        The rotated gradients (:func:`curl_projection_variant`).
    discrete : bool, optional
        Whether to add the "J grad phi" fields.
    level : int, optional
        The mesh's level (written in the rows).

    Returns
    -------
    pandas.DataFrame
        Columns level, n_faces, h, n_scalar, poisson, field, degree, residual.

    Raises
    ------
    ValueError
        If a size of ``n_scalars`` exceeds the scalar basis.

    Examples
    --------
    >>> import covder
    >>> from covder.experiments.fluids import steady_states
    >>> scalar = covder.ScalarBasis(covder.shapes.icosphere(1), 20)
    >>> table = steady_states(scalar, n_scalars=(16,), degrees=(2,), discrete=False)
    >>> table["field"].tolist(), bool(table.loc[0, "residual"] < 1e-12)  # a rotation is steady
    (['killing', 'J grad Y'], True)
    """
    import pandas as pd

    mesh = scalar.mesh
    for n in n_scalars:
        if n > scalar.size:
            raise ValueError(f"n_scalar {n} exceeds the scalar basis ({scalar.size})")
    own = "p1" if scalar.construction == "p1" else "whitney"
    for curl in curls:
        for method in poisson:
            _check_variant(scalar, curl, method)
    # A function's rotated gradient is its own (the Whitney and the face-gradient ones
    # are column by column sparse products): the leading rows of one basis's Z are those
    # of every truncation, bit for bit, so Z is formed once for the largest size needed,
    # not for each N_f. (The P1 curl keeps its factored products, made per N_f, and its
    # discrete fields come from the whole basis's vertex functions.)
    groups = {ell: int(eigenvalue_group(scalar, ell)[0]) for ell in degrees} if discrete else {}
    n_top = min(scalar.size, max([int(n) for n in n_scalars] + [g + 1 for g in groups.values()]
                                 + [1]))
    top = scalar.truncated(n_top) if n_top < scalar.size else scalar
    given: dict[str, NDArray[np.float64]] = {}
    made: CurlProjection | None = None  # the Whitney projection of top, reused at N_f = n_top
    if discrete or (own == "whitney" and any(c in ("auto", own) for c in curls)):
        made = CurlProjection(top if own == "whitney" else scalar)
        given[own] = made.rotated_gradients
    if "face_gradient" in curls:
        given["face_gradient"] = face_rotated_gradients(top)
    fields = {("killing", 1): killing_field(mesh, axis)}
    for ell in degrees:
        fields[("J grad Y", ell)] = harmonic_stream_field(mesh, ell)
        if discrete:
            Z = given[own][groups[ell]]
            fields[("J grad phi", ell)] = Z / mean_norm(mesh, Z)
    rows = []
    for n in n_scalars:
        sb = scalar.truncated(int(n))
        # ∇̃_U U depends on the scalar basis only: one per field and N_f, shared by the
        # curl and Poisson variants (steady_state_residual's quotient otherwise)
        derivative = {key: covariant_derivative(mesh, U, U, sb) for key, U in fields.items()}
        for curl in curls:
            kind = own if curl == "auto" else curl
            for method in poisson:
                if kind == "p1":
                    P = curl_projection_variant(sb, curl, method)
                elif kind == "whitney" and method == "galerkin" and int(n) == n_top:
                    P = made  # the same Z, stiffness and solve as one made from given[:n]
                else:
                    S = spectral_poisson_matrix(sb) if method == "spectral" else None
                    P = CurlProjection(sb, rotated_gradients=given[kind][:int(n)],
                                       poisson_matrix=S)
                for (name, ell), U in fields.items():
                    residual = (mean_norm(mesh, P.project(derivative[(name, ell)]))
                                / mean_norm(mesh, U))
                    rows.append({"level": level, "n_faces": mesh.n_faces,
                                 "h": mesh.mean_edge_length, "n_scalar": int(n),
                                 "curl": kind, "poisson": method, "field": name,
                                 "degree": ell, "residual": residual})
    return pd.DataFrame(rows)


def viscous_form_of(model: FluidModel, operator: str) -> NDArray[np.float64] | None:
    """The ``viscous_form`` of :func:`covder.fluids.simulate` for a viscous ``operator``.

    Parameters
    ----------
    model : FluidModel
        The reduced fluid model (an r-dimensional subspace).
    operator : {"deformation", "hodge"}
        A name of :data:`VISCOUS_OPERATORS`.

    Returns
    -------
    (r, r) ndarray or None
        None (the library's deformation form) or the Hodge ablation
        (:func:`~covder.experiments.ablations.hodge_viscous_form`).

    Raises
    ------
    ValueError
        If ``operator`` is unknown.

    Examples
    --------
    >>> import covder
    >>> from covder.experiments import fluids as fx
    >>> basis = covder.VectorBasis(covder.shapes.icosphere(1), 10, n_scalar=20)
    >>> model = covder.fluids.FluidModel.build(basis)
    >>> fx.viscous_form_of(model, "deformation") is None
    True
    >>> K = fx.viscous_form_of(model, "hodge")
    >>> K.shape == (model.subspace.shape[1],) * 2
    True
    """
    if operator not in VISCOUS_OPERATORS:
        raise ValueError(f"operator must be one of {VISCOUS_OPERATORS}; got {operator!r}")
    return hodge_viscous_form(model) if operator == "hodge" else None


def rate_coefficient(degree: int, operator: str) -> float:
    """Analytic velocity decay rate over ν of a degree-ℓ mode on the unit sphere.

    Under the viscous ``operator`` (:func:`covder.fluids.viscous_rate_coefficient`,
    :func:`~covder.experiments.ablations.hodge_rate_coefficient`).

    Parameters
    ----------
    degree : int
        The spherical-harmonic degree ℓ ≥ 1.
    operator : {"deformation", "hodge"}
        A name of :data:`VISCOUS_OPERATORS`.

    Returns
    -------
    float
        ``ℓ(ℓ+1) - 2`` (deformation) or ``ℓ(ℓ+1)`` (hodge).

    Raises
    ------
    ValueError
        If ``operator`` is unknown.

    Examples
    --------
    >>> from covder.experiments.fluids import rate_coefficient
    >>> rate_coefficient(2, "deformation"), rate_coefficient(2, "hodge")
    (4.0, 6.0)
    """
    if operator not in VISCOUS_OPERATORS:
        raise ValueError(f"operator must be one of {VISCOUS_OPERATORS}; got {operator!r}")
    return (hodge_rate_coefficient(degree) if operator == "hodge"
            else viscous_rate_coefficient(degree))


@dataclass
class PeriodicFlow:
    """The runs of :func:`periodic_flow` and their measures.

    The initial state ``a0`` and its ``info`` (:func:`periodic_initial_state`),
    ``t_end``, and per run ``(operator, ν, method, Simulation)`` (operator "none" for the
    inviscid runs). Its measures: :meth:`rotation` (Figure 13) and :meth:`decay` (the
    viscosity study).

    Parameters
    ----------
    model : FluidModel
        The reduced model the runs used.
    a0 : (k,) ndarray
        The initial coefficients.
    info : dict
        What :func:`periodic_initial_state` says of ``a0``.
    t_end : float
        The end time.
    axis : (3,) ndarray
        The rotation axis.
    omega : float
        The rotation's angular speed Ω.
    degree : int
        The perturbation's degree ℓ.
    amplitude : float
        The perturbation's amplitude.
    runs : list of (str, float, str, Simulation)
        ``(operator, ν, method, simulation)`` per run.

    Examples
    --------
    >>> import covder
    >>> from covder.experiments import fluids as fx
    >>> basis = covder.VectorBasis(covder.shapes.icosphere(1), 10, n_scalar=20)
    >>> model = covder.fluids.FluidModel.build(basis)
    >>> flow = fx.periodic_flow(model, ("exponential-skew",), n_frames=3, periods=0.1)
    >>> [run[:3] for run in flow.runs]
    [('none', 0.0, 'exponential-skew')]
    """

    model: FluidModel
    a0: NDArray[np.float64]
    info: dict
    t_end: float
    axis: NDArray[np.float64]
    omega: float
    degree: int
    amplitude: float
    runs: list[tuple[str, float, str, Simulation]]

    def rotation(self, fit_degree: int | None = None):
        """Figure 13: the rotation of the vorticity, per frame and inviscid run.

        The energy ratios, enstrophy; the best-fit rotation angle θ(t) of ω(0) onto ω(t)
        (:class:`SphereRotation`, fit degree ``degree + 2`` unless given) against the
        prediction ``(1 - 2/λ) Ω t``, with the relative misfit ``‖ω(t) - ω(0)∘R_{-θ}‖ /
        ‖ω(t)‖`` (and, for contrast, without rotation). Per method: the Wasserstein distance
        of the last frame's vorticity histogram from the first.

        Parameters
        ----------
        fit_degree : int, optional
            The degree of the rotation fit (default ``degree + 2``).

        Returns
        -------
        frames : pandas.DataFrame
            One row per frame and method (method, time, energy_ratio, norm_ratio,
            enstrophy_ratio, angle, predicted_angle, angle_error, misfit, misfit_unrotated).
        summary : pandas.DataFrame
            One row per method (energy ratio extremes, the paper's ratio, histogram distance,
            worst misfit, angle error, steps, evaluations, wall time, ...).
        arrays : dict of str to ndarray
            For the figure: vertices, faces, times, axis, methods, and per method
            ``vorticity_{tag}`` (n_frames, F) float32 and ``coefficients_{tag}``, tag =
            :func:`method_tag`.

        Examples
        --------
        >>> import covder
        >>> from covder.experiments import fluids as fx
        >>> basis = covder.VectorBasis(covder.shapes.icosphere(1), 10, n_scalar=20)
        >>> model = covder.fluids.FluidModel.build(basis)
        >>> flow = fx.periodic_flow(model, ("exponential-skew",), n_frames=3, periods=0.1)
        >>> frames, summary, arrays = flow.rotation(fit_degree=2)
        >>> len(frames), len(summary)
        (3, 1)
        """
        import pandas as pd

        model, info = self.model, self.info
        mesh = model.basis.mesh
        runs = [(method, sim) for op, _, method, sim in self.runs if op == "none"]
        rot = None
        frames, summary = [], []
        arrays: dict[str, NDArray] = {"vertices": mesh.vertices, "faces": mesh.faces,
                                      "axis": info["axis"], "indices": info["indices"],
                                      "methods": np.array([m for m, _ in runs])}
        for method, sim in runs:
            vort = sim.vorticity.astype(np.float64)
            if rot is None:
                rot = SphereRotation(mesh, vort[0], info["axis"],
                                     fit_degree if fit_degree is not None else self.degree + 2)
                arrays["times"] = sim.times
            fr = _rotation_frames(method, sim, vort, rot, info["rotation_rate"])
            w1, w1_rel = vorticity_histogram_distance(mesh, vort[0], vort[-1])
            summary.append({
                "method": method, "n_faces": mesh.n_faces, "h": mesh.mean_edge_length,
                "n_vector": model.size, "n_scalar": model.n_scalar, "degree": self.degree,
                "amplitude": self.amplitude, "t_end": self.t_end, "period": info["period"],
                "energy_ratio_min": fr["energy_ratio"].min(),
                "energy_ratio_max": fr["energy_ratio"].max(),
                "energy_ratio_end": fr["energy_ratio"].iloc[-1],
                "norm_ratio_min": fr["norm_ratio"].min(),
                "norm_ratio_max": fr["norm_ratio"].max(),
                "enstrophy_ratio_end": fr["enstrophy_ratio"].iloc[-1],
                "wasserstein": w1, "wasserstein_relative": w1_rel,
                "misfit_max": fr["misfit"].max(), "misfit_fit": rot.fit_residual,
                "misfit_unrotated_max": fr["misfit_unrotated"].max(),
                "angle_error_max": fr["angle_error"].abs().max(),
                "n_steps": sim.n_steps, "nfev": sim.nfev, "wall_seconds": sim.wall_seconds,
            })
            frames.append(fr)
            tag = method_tag(method)
            arrays[f"vorticity_{tag}"] = sim.vorticity
            arrays[f"coefficients_{tag}"] = sim.coefficients
        return pd.concat(frames, ignore_index=True), pd.DataFrame(summary), arrays

    def decay(self, n_snapshots: int = 4):
        """The viscosity study: the energy per frame and run against the continuum solution.

        The vorticity equation gains ``ν(Δω + 2ω)`` ("deformation", ``2 div Def``) or
        ``νΔω`` ("hodge"); the perturbation stays in its eigenspace while it rotates, so its
        energy decays as ``exp(-2ν c_ℓ t)`` and the rotation's as ``exp(-2ν c_1 t)``, c =
        :func:`rate_coefficient`: with the deformation operator the rigid rotation keeps its
        energy and the flow relaxes to it; the Hodge Laplacian damps it too. The two parts
        are measured by splitting the state: the rotation part is the component along the
        initial rotation's coefficients, the perturbation the rest.

        Parameters
        ----------
        n_snapshots : int, optional
            Vorticity frames saved per run.

        Returns
        -------
        frames : pandas.DataFrame
            One row per frame and run: surface, n_faces, n_vector, n_scalar, operator ("none"
            for ν = 0), method, viscosity, time, energy, energy_ratio, energy_ratio_analytic
            (the continuum curve from the discrete initial split), rotation_energy_ratio,
            perturbation_energy_ratio, enstrophy, enstrophy_ratio; and per run (repeated):
            rotation_rate / perturbation_rate (measured, ``_log_rate``) with their
            ``*_analytic``, monotone (energy never rose by more than 1e-12 of its start).
        arrays : dict of str to ndarray
            vertices, faces, times, snapshot_index (frame indices), runs (names
            ``{operator}_{method_tag}_nu{ν:g}``) and per run ``vorticity_{run}``
            (n_snapshots, F) float32.

        Examples
        --------
        >>> import covder
        >>> from covder.experiments import fluids as fx
        >>> basis = covder.VectorBasis(covder.shapes.icosphere(1), 10, n_scalar=20)
        >>> model = covder.fluids.FluidModel.build(basis)
        >>> flow = fx.periodic_flow(model, ("exponential-skew",), viscosities=(0.05,),
        ...                         operators=("deformation",), n_frames=3, periods=0.1)
        >>> frames, arrays = flow.decay(n_snapshots=2)
        >>> frames["operator"].unique().tolist(), [str(run) for run in arrays["runs"]]
        (['deformation'], ['deformation_exponential_skew_nu0.05'])
        """
        import pandas as pd

        model = self.model
        mesh = model.basis.mesh
        aK = model.basis.coefficients(killing_field(mesh, self.axis, self.omega))
        kdir = model.subspace @ (model.subspace.T @ aK)
        kdir /= np.linalg.norm(kdir)
        n_frames = self.runs[0][3].times.size
        snaps = sorted({int(round(i)) for i in np.linspace(0, n_frames - 1, n_snapshots)})
        frames, names = [], []
        arrays: dict[str, NDArray] = {"vertices": mesh.vertices, "faces": mesh.faces,
                                      "snapshot_index": np.array(snaps)}
        for op, nu, method, sim in self.runs:
            frames.append(_decay_frames(model, op, nu, method, sim, kdir, self.degree))
            name = f"{op}_{method_tag(method)}_nu{nu:g}"
            names.append(name)
            arrays[f"vorticity_{name}"] = sim.vorticity[snaps]
            arrays.setdefault("times", sim.times)
        arrays["runs"] = np.array(names)
        return pd.concat(frames, ignore_index=True), arrays


def _rotation_frames(method: str, sim: Simulation, vort: NDArray, rot: SphereRotation,
                     rate: float):
    import pandas as pd

    d = sim.diagnostics
    rows = []
    for n, t in enumerate(sim.times):
        pred = (rate * t) % (2 * np.pi)
        theta, misfit = rot.best_angle(vort[n])
        err = (theta - pred + np.pi) % (2 * np.pi) - np.pi
        rows.append({"method": method, "time": t,
                     "energy_ratio": d["energy_ratio"][n],
                     "norm_ratio": d["norm_ratio"][n],
                     "enstrophy_ratio": d["enstrophy"][n] / d["enstrophy"][0],
                     "angle": theta, "predicted_angle": pred, "angle_error": err,
                     "misfit": misfit,
                     "misfit_unrotated": rot.relative_misfit(vort[n] - vort[0], vort[n])})
    return pd.DataFrame(rows)


def _decay_frames(model: FluidModel, op: str, nu: float, method: str, sim: Simulation,
                  kdir: NDArray, degree: int):
    import pandas as pd

    mesh = model.basis.mesh
    A = sim.coefficients
    d = sim.diagnostics
    e = d["energy"].to_numpy()
    ek = (A @ kdir) ** 2
    ep = e - ek
    pert = ep[0] > 1e-12 * e[0]  # amplitude 0: no perturbation to measure
    ck = 0.0 if op == "none" else nu * rate_coefficient(1, op)
    cp = 0.0 if op == "none" else nu * rate_coefficient(degree, op)
    analytic = (ek[0] * np.exp(-2 * ck * sim.times) + ep[0] * np.exp(-2 * cp * sim.times))
    return pd.DataFrame({
        "surface": "sphere", "n_faces": mesh.n_faces, "n_vector": model.size,
        "n_scalar": model.n_scalar, "operator": op, "method": method,
        "viscosity": nu, "time": sim.times, "energy": e, "energy_ratio": e / e[0],
        "energy_ratio_analytic": analytic / e[0],
        "rotation_energy_ratio": ek / ek[0],
        "perturbation_energy_ratio": ep / ep[0] if pert else np.nan,
        "enstrophy": d["enstrophy"].to_numpy(),
        "enstrophy_ratio": (d["enstrophy"] / d["enstrophy"][0]).to_numpy(),
        "rotation_rate": _log_rate(sim.times, ek), "rotation_rate_analytic": ck,
        "perturbation_rate": _log_rate(sim.times, ep) if pert else np.nan,
        "perturbation_rate_analytic": cp,
        "monotone": bool(np.all(np.diff(e) <= 1e-12 * e[0]))})


def periodic_flow(
    model: FluidModel,
    methods: list[str] | tuple[str, ...] = ("RK45", "exponential-skew"),
    *,
    viscosities: list[float] | tuple[float, ...] = (0.0,),
    operators: list[str] | tuple[str, ...] = VISCOUS_OPERATORS,
    degree: int = 2,
    amplitude: float = 0.5,
    periods: float = 1.0,
    n_frames: int = 61,
    axis: NDArray | tuple = (0.0, 0.0, 1.0),
    omega: float = 1.0,
    seed: int = 0,
    rtol: float = 1e-6,
    atol: float = 1e-9,
    n_steps: int | None = None,
    time_step: float | None = None,
    progress: Callable[[float, float], None] | None = None,
) -> PeriodicFlow:
    """The periodic solution on the unit sphere (Figure 13), integrated by each method.

    Over ``periods`` periods of the vorticity's rotation, integrated by each of
    ``methods`` for each ν of ``viscosities`` (0: the inviscid run, once per method; any
    other ν once per viscous operator of ``operators``); :meth:`PeriodicFlow.rotation`
    and :meth:`PeriodicFlow.decay` measure the runs.

    Why it is periodic: write ``U = J∇ψ``, ``ω = Δψ``, ``ψ = ψ₀ + ψ₁`` with
    ``U₀ = J∇ψ₀`` the rotation Ω about the axis (``ω₀ = 2Ω z``, z along the axis) and
    ``Δψ₁ = -λψ₁``. In ``∂ω/∂t + ⟨U, ∇ω⟩ = 0`` the terms ``⟨U₀, ∇ω₀⟩`` and
    ``⟨J∇ψ₁, ∇ψ₁⟩`` vanish, and ``⟨J∇ψ₁, ∇ω₀⟩ = 2⟨U₀, ∇ψ₁⟩``; so
    ``∂ψ₁/∂t = -(1 - 2/λ) ⟨U₀, ∇ψ₁⟩``: ψ₁, and with it ω, turns rigidly about the
    axis at the rate ``(1 - 2/λ) Ω`` while the energy stays fixed.

    Parameters
    ----------
    model : FluidModel
        A reduced fluid model on a unit sphere.
    methods : sequence of str, optional
        The time integrators (:func:`covder.fluids.simulate`).
    viscosities : sequence of float, optional
        The viscosities ν ≥ 0.
    operators : sequence of str, optional
        The viscous operators of the runs with ν > 0 (:data:`VISCOUS_OPERATORS`).
    degree, amplitude : optional
        The perturbation ψ₁'s degree and amplitude.
    periods : float, optional
        How many periods of the rotation of ω to integrate (> 0).
    n_frames : int, optional
        Frames saved per run.
    axis : (3,) array_like, optional
        The rotation axis.
    omega : float, optional
        The rotation's angular speed Ω.
    seed : int, optional
        The seed of the perturbation's spherical-harmonic mix.
    rtol, atol, n_steps, time_step : optional
        The integrators' accuracy or fixed steps (:func:`covder.fluids.simulate`).
    progress : callable, optional
        Called with (t, t_end) while integrating.

    Returns
    -------
    PeriodicFlow
        The initial state and the runs.

    Raises
    ------
    ValueError
        If ``periods`` is not positive or a viscosity is negative or not finite.

    Examples
    --------
    >>> import covder
    >>> from covder.experiments import fluids as fx
    >>> basis = covder.VectorBasis(covder.shapes.icosphere(1), 10, n_scalar=20)
    >>> model = covder.fluids.FluidModel.build(basis)
    >>> flow = fx.periodic_flow(model, ("exponential-skew",), n_frames=3, periods=0.1)
    >>> len(flow.runs), flow.degree, flow.a0.shape
    (1, 2, (10,))
    """
    if not periods > 0:
        raise ValueError(f"periods must be positive; got {periods}")
    a0, info = periodic_initial_state(model, degree, amplitude, axis=axis, omega=omega,
                                      seed=seed)
    t_end = float(periods) * info["period"]
    settings: list[tuple[str, float]] = []
    for nu in viscosities:
        nu = float(nu)
        if not (np.isfinite(nu) and nu >= 0):
            raise ValueError(f"viscosities must be finite and non-negative; got {nu}")
        settings += [("none", 0.0)] if nu == 0 else [(op, nu) for op in operators]
    runs = []
    for op, nu in settings:
        form = None if op == "none" else viscous_form_of(model, op)
        for method in methods:
            sim = simulate(model, a0, t_end, n_frames, method, rtol=rtol, atol=atol,
                           n_steps=n_steps, time_step=time_step, viscosity=nu,
                           viscous_form=form, progress=progress)
            runs.append((op, nu, method, sim))
    return PeriodicFlow(model, a0, info, t_end, np.asarray(axis, dtype=np.float64),
                        float(omega), int(degree), float(amplitude), runs)


def _log_rate(times: NDArray, energy: NDArray) -> float:
    """Decay rate r of ``energy ≈ E₀ exp(-2 r t)``: least-squares slope of log(E / E₀)
    through the origin, halved (a velocity-amplitude rate)."""
    t = np.asarray(times, dtype=np.float64)
    y = np.log(np.asarray(energy, dtype=np.float64) / energy[0])
    return float(-(t @ y) / (2.0 * (t @ t)))


def viscous_decay_rates(
    model: FluidModel,
    degrees: list[int] | tuple[int, ...] = (1, 2, 3),
    viscosity: float = 0.05,
    t_end: float = 1.0,
    *,
    methods: list[str] | tuple[str, ...] = ("exponential-skew",),
    operators: list[str] | tuple[str, ...] = VISCOUS_OPERATORS,
    axis: NDArray | tuple = (0.3, 0.5, 0.8),
    n_frames: int = 11,
    rtol: float = 1e-9,
    atol: float = 1e-12,
    time_step: float | None = None,
):
    """Decay of single steady modes under viscosity on the unit sphere.

    For each degree ℓ the rotation about ``axis`` (ℓ = 1, :func:`killing_field`) or
    ``J∇Y_ℓ`` (:func:`harmonic_stream_field`), both steady Euler flows, simulated with
    viscosity ν for each method and viscous operator. The measured rate is the
    log-energy slope (velocity rate); the analytic one ν × :func:`rate_coefficient`.
    ``rayleigh_rate`` is ν ``b₀ᵀK_Q b₀ / |b₀|²`` of the initial state (the operator's
    value, without time stepping).

    Parameters
    ----------
    model : FluidModel
        A reduced fluid model on a unit sphere.
    degrees : sequence of int, optional
        The modes' degrees ℓ.
    viscosity : float, optional
        ν > 0.
    t_end : float, optional
        The end time.
    methods : sequence of str, optional
        The time integrators.
    operators : sequence of str, optional
        The viscous operators (:data:`VISCOUS_OPERATORS`).
    axis : (3,) array_like, optional
        The axis of the rotation and of the harmonics.
    n_frames : int, optional
        Frames per run the rate is fitted on.
    rtol, atol, time_step : optional
        The integrators' accuracy or fixed step.

    Returns
    -------
    pandas.DataFrame
        One row per (operator, method, degree): surface, n_faces, h, n_vector, n_scalar,
        operator, method, degree, viscosity, t_end, analytic_rate, measured_rate,
        rayleigh_rate, relative_error (measured vs analytic; NaN where the analytic rate
        is 0), rate_coefficient (measured / ν), analytic_coefficient, energy_ratio_end,
        monotone (energy never increased beyond round-off, 1e-12 of its start), projected
        (fraction of the sampled field's norm in the divergence-free subspace), n_steps.

    Raises
    ------
    ValueError
        If ``viscosity`` is not positive and finite.

    Examples
    --------
    >>> import covder
    >>> from covder.experiments import fluids as fx
    >>> basis = covder.VectorBasis(covder.shapes.icosphere(1), 10, n_scalar=20)
    >>> model = covder.fluids.FluidModel.build(basis)
    >>> rates = fx.viscous_decay_rates(model, degrees=(1,), t_end=0.1, n_frames=3,
    ...                                operators=("deformation",))
    >>> rates.loc[0, ["degree", "analytic_rate"]].tolist()  # the deformation form keeps rotations
    [1.0, 0.0]
    """
    import pandas as pd

    if not (np.isfinite(viscosity) and viscosity > 0):
        raise ValueError(f"viscosity must be positive and finite; got {viscosity}")
    mesh = model.basis.mesh
    Q = model.subspace
    forms = {op: viscous_form_of(model, op) for op in operators}
    rows = []
    for ell in degrees:
        U = killing_field(mesh, axis) if int(ell) == 1 else harmonic_stream_field(mesh, ell)
        a0 = model.basis.coefficients(U)
        b0 = Q.T @ a0
        projected = float(np.linalg.norm(b0) / np.linalg.norm(a0))
        for op in operators:
            Kq = model.viscous_subspace_matrix() if forms[op] is None else forms[op]
            rayleigh = float(b0 @ Kq @ b0 / (b0 @ b0))
            coef = rate_coefficient(ell, op)
            for method in methods:
                sim = simulate(model, a0, t_end, n_frames, method, rtol=rtol, atol=atol,
                               time_step=time_step, keep_vorticity=False,
                               viscosity=viscosity, viscous_form=forms[op])
                e = sim.diagnostics["energy"].to_numpy()
                rate = _log_rate(sim.times, e)
                analytic = viscosity * coef
                rows.append({
                    "surface": "sphere", "n_faces": mesh.n_faces, "h": mesh.mean_edge_length,
                    "n_vector": model.size, "n_scalar": model.n_scalar,
                    "viscous_n_scalar": (model.n_scalar if model.viscous_scalar is None
                                         else model.viscous_scalar.size),
                    "operator": op, "method": method, "degree": int(ell),
                    "viscosity": viscosity, "t_end": float(t_end),
                    "analytic_rate": analytic, "measured_rate": rate,
                    "rayleigh_rate": viscosity * rayleigh,
                    "relative_error": (abs(rate - analytic) / analytic if analytic > 0
                                       else np.nan),
                    "rate_coefficient": rate / viscosity, "analytic_coefficient": coef,
                    "energy_ratio_end": float(e[-1] / e[0]),
                    "monotone": bool(np.all(np.diff(e) <= 1e-12 * e[0])), "projected": projected,
                    "n_steps": sim.n_steps})
    return pd.DataFrame(rows)


def viscosity_experiment(
    model: FluidModel,
    viscosities: list[float] | tuple[float, ...] = (0.0, 0.01, 0.05),
    *,
    methods: list[str] | tuple[str, ...] = ("exponential-skew",),
    operators: list[str] | tuple[str, ...] = VISCOUS_OPERATORS,
    degrees: list[int] | tuple[int, ...] = (1, 2, 3),
    rate_viscosity: float = 0.05,
    rate_t_end: float = 1.0,
    rate_frames: int = 11,
    n_snapshots: int = 4,
    **periodic,
):
    """The workflow's viscosity run: the periodic flow's decay and the single modes' rates.

    :func:`periodic_flow` (``viscosities``, ``methods``, ``operators`` and the keyword
    arguments ``periodic``) measured by :meth:`PeriodicFlow.decay` (``n_snapshots``), and
    :func:`viscous_decay_rates` (``degrees`` at ``rate_viscosity`` up to
    ``rate_t_end``, same methods and operators).

    Parameters
    ----------
    model : FluidModel
        A reduced fluid model on a unit sphere.
    viscosities : sequence of float, optional
        The periodic flow's viscosities.
    methods, operators : sequence of str, optional
        The time integrators and viscous operators of every run.
    degrees : sequence of int, optional
        The single modes of :func:`viscous_decay_rates`.
    rate_viscosity, rate_t_end : float, optional
        Their viscosity and end time.
    rate_frames : int, optional
        Their frames.
    n_snapshots : int, optional
        Vorticity frames saved per periodic run.
    **periodic
        Further keyword arguments of :func:`periodic_flow`.

    Returns
    -------
    frames : pandas.DataFrame
        :meth:`PeriodicFlow.decay`'s frames.
    rates : pandas.DataFrame
        :func:`viscous_decay_rates`'s rows.
    arrays : dict of str to ndarray
        :meth:`PeriodicFlow.decay`'s arrays.

    Examples
    --------
    >>> import covder
    >>> from covder.experiments import fluids as fx
    >>> basis = covder.VectorBasis(covder.shapes.icosphere(1), 10, n_scalar=20)
    >>> model = covder.fluids.FluidModel.build(basis)
    >>> frames, rates, arrays = fx.viscosity_experiment(
    ...     model, (0.05,), operators=("deformation",), degrees=(1,), rate_t_end=0.1,
    ...     rate_frames=3, n_snapshots=2, n_frames=3, periods=0.1)
    >>> len(frames), len(rates)
    (3, 1)
    """
    periodic.setdefault("n_frames", 41)
    flow = periodic_flow(model, methods, viscosities=viscosities, operators=operators,
                         **periodic)
    frames, arrays = flow.decay(n_snapshots)
    step = {k: periodic[k] for k in ("rtol", "atol", "time_step") if k in periodic}
    rates = viscous_decay_rates(model, degrees, rate_viscosity, rate_t_end, methods=methods,
                                operators=operators, n_frames=rate_frames, **step)
    return frames, rates, arrays


def vortex_layout(kind: str, separation: float, gap: float | None = None
                  ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Offsets and signs of a vortex configuration in a tangent frame (e1, e2).

    With d = ``separation``:

    * "co-rotating pair": +1 at (∓d/2, 0); the pair turns counter-clockwise.
    * "counter-rotating pair": +1 at (0, d/2), -1 at (0, -d/2); travels along +e1.
    * "colliding pairs": that pair at (-gap, ·) travelling +e1 and its mirror image
      at (+gap, ·) travelling -e1 (gap defaults to 2d); after the head-on collision
      the vortices swap partners and leave along ±e2.
    * "triangle": three +1 vortices on an equilateral triangle of side d centred at
      the origin; they turn together counter-clockwise.

    Parameters
    ----------
    kind : str
        One of :data:`VORTEX_KINDS` (above).
    separation : float
        d > 0.
    gap : float, optional
        The colliding pairs' half distance (default 2d).

    Returns
    -------
    offsets : (n, 2) ndarray
        The vortices' (e1, e2) coordinates.
    signs : (n,) ndarray
        Their circulations' signs.

    Raises
    ------
    ValueError
        If ``kind`` is unknown or ``separation`` not positive.

    Examples
    --------
    >>> from covder.experiments.fluids import vortex_layout
    >>> offsets, signs = vortex_layout("counter-rotating pair", 0.4)
    >>> offsets.tolist(), signs.tolist()
    ([[0.0, 0.2], [0.0, -0.2]], [1.0, -1.0])
    """
    d = float(separation)
    if not d > 0:
        raise ValueError(f"separation must be positive; got {separation}")
    if kind == "co-rotating pair":
        return np.array([[-d / 2, 0.0], [d / 2, 0.0]]), np.array([1.0, 1.0])
    if kind == "counter-rotating pair":
        return np.array([[0.0, d / 2], [0.0, -d / 2]]), np.array([1.0, -1.0])
    if kind == "colliding pairs":
        g = 2 * d if gap is None else float(gap)
        return (np.array([[-g, d / 2], [-g, -d / 2], [g, -d / 2], [g, d / 2]]),
                np.array([1.0, -1.0, 1.0, -1.0]))
    if kind == "triangle":
        ang = np.radians([90.0, 210.0, 330.0])
        r = d / np.sqrt(3.0)
        return np.stack([r * np.cos(ang), r * np.sin(ang)], axis=1), np.ones(3)
    raise ValueError(f"kind must be one of {VORTEX_KINDS}; got {kind!r}")


def _pair_velocity(times: NDArray, uv: NDArray, keep: NDArray) -> NDArray[np.float64]:
    """Least-squares velocity (2,) of the tangent-plane path ``uv`` (n, 2) over the
    frames ``keep``."""
    t = times[keep]
    return np.array([np.polyfit(t, uv[keep, i], 1)[0] for i in range(2)])


def _angle_deg(a: NDArray, b: NDArray) -> float:
    """Angle between two plane vectors in degrees, in [0, 180]."""
    c = float(a @ b / max(np.linalg.norm(a) * np.linalg.norm(b), 1e-300))
    return float(np.degrees(np.arccos(np.clip(c, -1.0, 1.0))))


def colliding_pairs_measures(times: NDArray, u: NDArray, v: NDArray,
                             margin: float = 0.25) -> tuple[dict[str, NDArray], dict]:
    """Head-on collision of two counter-rotating pairs: when and how the partners swap.

    :func:`vortex_layout` "colliding pairs": pair A = vortices 0 (+) and 1 (-) travelling
    +e1, pair B = 2 (+) and 3 (-) travelling -e1; after a head-on collision the vortices
    swap partners, and the upper pair 0 & 3 leaves along +e2, the lower 1 & 2 along -e2.
    The collision is the first frame at which vortex 0 is nearer to 3 than to 1 and
    vortex 2 nearer to 1 than to 3 (the partners have swapped); the directions of travel
    are the least-squares velocities of the pairs' midpoints over the frames before
    ``(1 - margin) t_c`` and after ``(1 + margin) t_c`` (or the last third of the run).

    Parameters
    ----------
    times : (n_frames,) ndarray
        The frames' times.
    u, v : (n_frames, 4) ndarray
        The cores' tangent-plane coordinates.
    margin : float, optional
        The fraction of t_c around the collision left out of the fits.

    Returns
    -------
    columns : dict of str to (n_frames,) ndarray
        ``pair_a_u/v``, ``pair_b_u/v``, ``upper_u/v``, ``lower_u/v`` (midpoints) and
        ``u_gap``.
    summary : dict
        ``t_collision`` (NaN if the partners never swap), ``partners_end`` (each vortex's
        nearest opposite-sign vortex at the end, e.g. "0-3 1-2"), the directions (degrees
        from e1 in the (e1, e2) plane) ``direction_a_before``, ``direction_b_before``,
        ``direction_upper_after``, ``direction_lower_after``, the speeds, the four turn
        angles (each vortex's pair before against its pair after: ``turn_0`` …
        ``turn_3``, 90 in the plane) with ``turn_mean`` / ``turn_min`` / ``turn_max``, and
        ``axis_angle`` (incoming axis A − B against the outgoing axis upper − lower).

    Examples
    --------
    Two pairs that meet at t = 1 and swap partners:

    >>> import numpy as np
    >>> from covder.experiments.fluids import colliding_pairs_measures
    >>> t = np.linspace(0.0, 2.0, 21)
    >>> s = np.clip(t - 1.0, 0.0, None)
    >>> x = np.clip(1.0 - t, 0.0, None)
    >>> u = np.stack([-x - 0.05 * s, -x + 0.05 * s, x - 0.05 * s, x + 0.05 * s], axis=1)
    >>> v = np.stack([0.2 + s, -0.2 - s, 0.2 + s, -0.2 - s], axis=1)
    >>> v[:, 2], v[:, 3] = -v[:, 2], -v[:, 3]
    >>> columns, summary = colliding_pairs_measures(t, u, v)
    >>> summary["partners_end"], round(summary["direction_upper_after"])
    ('0-3 1-2', 90)
    """
    t = np.asarray(times, dtype=np.float64)
    P = np.stack([np.asarray(u, dtype=np.float64), np.asarray(v, dtype=np.float64)], axis=2)
    mid = {"pair_a": 0.5 * (P[:, 0] + P[:, 1]), "pair_b": 0.5 * (P[:, 2] + P[:, 3]),
           "upper": 0.5 * (P[:, 0] + P[:, 3]), "lower": 0.5 * (P[:, 1] + P[:, 2])}
    cols: dict[str, NDArray] = {}
    for k, m in mid.items():
        cols[f"{k}_u"], cols[f"{k}_v"] = m[:, 0], m[:, 1]
    cols["u_gap"] = mid["pair_b"][:, 0] - mid["pair_a"][:, 0]

    def dist(i: int, j: int) -> NDArray:
        return np.linalg.norm(P[:, i] - P[:, j], axis=1)

    swapped = (dist(0, 3) < dist(0, 1)) & (dist(2, 1) < dist(2, 3))
    nearest = {0: (1, 3), 2: (1, 3), 1: (0, 2), 3: (0, 2)}
    ends = sorted({tuple(sorted((i, min(c, key=lambda j: float(dist(i, j)[-1])))))
                   for i, c in nearest.items()})
    summary: dict[str, float | str] = {
        "partners_end": " ".join(f"{a}-{b}" for a, b in ends),
        "t_collision": float("nan")}
    nan = float("nan")
    for k in ("direction_a_before", "direction_b_before", "direction_upper_after",
              "direction_lower_after", "speed_before", "speed_after", "turn_0", "turn_1",
              "turn_2", "turn_3", "turn_mean", "turn_min", "turn_max", "axis_angle"):
        summary[k] = nan
    if not swapped.any():
        return cols, summary
    tc = float(t[int(np.argmax(swapped))])
    summary["t_collision"] = tc
    before = t <= (1 - margin) * tc
    after = t >= max((1 + margin) * tc, t[-1] - (t[-1] - tc) * 2 / 3)
    if before.sum() < 2 or after.sum() < 2:
        return cols, summary
    vel = {"a": _pair_velocity(t, mid["pair_a"], before),
           "b": _pair_velocity(t, mid["pair_b"], before),
           "upper": _pair_velocity(t, mid["upper"], after),
           "lower": _pair_velocity(t, mid["lower"], after)}
    summary.update(
        direction_a_before=float(np.degrees(np.arctan2(vel["a"][1], vel["a"][0]))),
        direction_b_before=float(np.degrees(np.arctan2(vel["b"][1], vel["b"][0]))),
        direction_upper_after=float(np.degrees(np.arctan2(vel["upper"][1], vel["upper"][0]))),
        direction_lower_after=float(np.degrees(np.arctan2(vel["lower"][1], vel["lower"][0]))),
        speed_before=float(0.5 * (np.linalg.norm(vel["a"]) + np.linalg.norm(vel["b"]))),
        speed_after=float(0.5 * (np.linalg.norm(vel["upper"]) + np.linalg.norm(vel["lower"]))))
    # each vortex: its pair before (A for 0, 1; B for 2, 3) against its pair after
    turns = [_angle_deg(vel[b], vel[a]) for b, a in
             (("a", "upper"), ("a", "lower"), ("b", "lower"), ("b", "upper"))]
    for j, ang in enumerate(turns):
        summary[f"turn_{j}"] = ang
    summary.update(turn_mean=float(np.mean(turns)), turn_min=float(np.min(turns)),
                   turn_max=float(np.max(turns)),
                   axis_angle=_angle_deg(vel["a"] - vel["b"], vel["upper"] - vel["lower"]))
    return cols, summary


def vortex_flow(
    model: FluidModel,
    kind: str,
    center: NDArray | tuple,
    direction: NDArray | tuple,
    separation: float,
    t_end: float,
    *,
    circulation: float = 1.0,
    gap: float | None = None,
    n_frames: int = 61,
    method: str = "exponential-skew",
    smoothing: float = 0.0,
    radius: float | None = None,
    normal_radius: float = 0.0,
    rtol: float = 1e-6,
    atol: float = 1e-9,
    n_steps: int | None = None,
    time_step: float | None = None,
    progress: Callable[[float, float], None] | None = None,
):
    """Point-vortex configurations on a surface (Figures 14-16).

    Place :func:`vortex_layout` ``kind`` around ``center`` (frame of
    :func:`tangent_frame`, ``e1`` along ``direction``, normal averaged over
    ``normal_radius``), start from :func:`point_vortex_state` with circulations
    ``± circulation``, simulate, and track the cores with :func:`track_cores` (maxima
    apart by more than ``radius``: default ``separation / 2`` for the single pairs,
    ``separation / 4`` for the triangle and the colliding pairs, so that merged cores
    show).

    Per frame (columns of ``frames``): time, energy_ratio, enstrophy_ratio, and for
    each vortex j its position ``x_j, y_j, z_j``, tangent-plane coordinates
    ``u_j, v_j`` (along e1, e2 from the center) and peak vorticity ``peak_j``; plus the
    configuration's measure:

    * pairs: ``separation`` (core distance) and, for the co-rotating pair, the
      unwrapped ``angle`` of the core-to-core vector in the (e1, e2) plane;
      for the counter-rotating pair the midpoint's ``path_length``;
    * "colliding pairs": ``v_upper`` / ``v_lower``, the e2 coordinate of the
      midpoints of the re-formed pairs (vortices 0 & 3 and 1 & 2), the midpoints of
      the pairs before and after and ``cores``; the summary has the ``gap``, the
      collision, the directions of travel before and after it, the turn angles and the
      partners at the end (:func:`colliding_pairs_measures`);
    * "triangle": ``angle`` (mean unwrapped angle of the cores about their
      centroid), the sides ``side_0 .. side_2`` (core distances 0-1, 1-2, 2-0; 0 for
      merged cores), ``side_ratio`` (shortest over longest side) and ``cores``
      (distinct maxima the vortices occupy); the summary counts the ``merges`` and
      re-``separations`` (:func:`merge_events`), the first ``merge_time`` and the
      ``merged_fraction`` of the frames, gives the initial ``side_ratio_start``, and
      ``angle_end`` / ``rotation_rate`` up to the first merge (NaN if merged at once).

    Parameters
    ----------
    model : FluidModel
        The reduced fluid model on the surface.
    kind : str
        The configuration (:func:`vortex_layout`).
    center : (3,) array_like
        A point near the surface the layout is centred at.
    direction : (3,) array_like
        The direction of e1 (projected onto the tangent plane).
    separation : float
        The layout's d.
    t_end : float
        The end time.
    circulation : float, optional
        The vortices' circulation magnitude.
    gap : float, optional
        The colliding pairs' half distance.
    n_frames : int, optional
        Frames saved.
    method : str, optional
        The time integrator.
    smoothing : float, optional
        The initial vorticity's smoothing (:func:`point_vortex_state`).
    radius : float, optional
        The core tracker's separation of maxima (default above).
    normal_radius : float, optional
        The radius the frame's normal is averaged over.
    rtol, atol, n_steps, time_step : optional
        The integrator's accuracy or fixed steps.
    progress : callable, optional
        Called with (t, t_end) while integrating.

    Returns
    -------
    frames : pandas.DataFrame
        One row per frame (above).
    summary : pandas.DataFrame
        One row: the configuration, the model's sizes and the measures above.
    arrays : dict of str to ndarray
        vertices, faces, times, vorticity frames, positions, start faces, signs, …

    Raises
    ------
    ValueError
        If ``kind`` is unknown or ``separation`` not positive.

    Examples
    --------
    >>> import covder
    >>> from covder.experiments import fluids as fx
    >>> basis = covder.VectorBasis(covder.shapes.icosphere(1), 10, n_scalar=20)
    >>> model = covder.fluids.FluidModel.build(basis)
    >>> frames, summary, arrays = fx.vortex_flow(model, "counter-rotating pair", (0, 0, 1),
    ...                                          (1, 0, 0), 0.6, 0.1, n_frames=3)
    >>> len(frames), summary.loc[0, "kind"], arrays["signs"].tolist()
    (3, 'counter-rotating pair', [1.0, -1.0])
    """
    import pandas as pd

    mesh = model.basis.mesh
    offsets, signs = vortex_layout(kind, separation, gap)
    faces = place_vortices(mesh, center, direction, offsets, normal_radius)
    f0, e1, e2, nrm = tangent_frame(mesh, center, direction, normal_radius)
    c0 = mesh.barycenters[f0]
    a0 = point_vortex_state(model, faces, circulation * signs, smoothing)
    sim = simulate(model, a0, t_end, n_frames, method, rtol=rtol, atol=atol,
                   n_steps=n_steps, time_step=time_step, progress=progress)
    if kind in ("triangle", "colliding pairs"):
        r = separation / 4 if radius is None else float(radius)
        pos, peak, cores = track_cores(mesh, sim.vorticity, faces, signs, r)
    else:
        r = separation / 2 if radius is None else float(radius)
        pos, peak, _ = track_cores(mesh, sim.vorticity, faces, signs, r)
    d = sim.diagnostics
    out: dict[str, NDArray] = {"time": sim.times, "energy_ratio": d["energy_ratio"].to_numpy(),
                               "enstrophy_ratio": (d["enstrophy"] / d["enstrophy"][0]).to_numpy()}
    rel = pos - c0
    u, v = rel @ e1, rel @ e2
    for j in range(len(signs)):
        for ax, name in enumerate("xyz"):
            out[f"{name}_{j}"] = pos[:, j, ax]
        out[f"u_{j}"], out[f"v_{j}"], out[f"peak_{j}"] = u[:, j], v[:, j], peak[:, j]
    summary: dict[str, float] = {}
    if kind in ("co-rotating pair", "counter-rotating pair"):
        sep = np.linalg.norm(pos[:, 1] - pos[:, 0], axis=1)
        out["separation"] = sep
        s0 = max(sep[0], 1e-300)
        summary.update(separation_min=sep.min() / s0, separation_max=sep.max() / s0)
    if kind == "co-rotating pair":
        ang = np.unwrap(np.arctan2(v[:, 1] - v[:, 0], u[:, 1] - u[:, 0]))
        out["angle"] = ang - ang[0]
        rate = float(np.polyfit(sim.times, ang, 1)[0])
        # two point vortices Γ at distance d in the plane turn at Γ / (π d²)
        summary.update(angle_end=float(ang[-1] - ang[0]), rotation_rate=rate,
                       planar_rate=(circulation / (np.pi * s0**2) if sep[0] > 0
                                    else float("nan")))  # merged at once: no planar rate
    if kind == "counter-rotating pair":
        mid = 0.5 * (pos[:, 0] + pos[:, 1])
        path = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(mid, axis=0), axis=1))]
        out["path_length"] = path
        summary.update(path_length=float(path[-1]),
                       displacement=float(np.linalg.norm(mid[-1] - mid[0])),
                       speed=float(path[-1] / sim.times[-1]),
                       planar_speed=circulation / (2 * np.pi * separation),
                       peak_ratio_end=float(np.mean(np.abs(peak[-1]) / np.abs(peak[0]))))
    if kind == "colliding pairs":
        cols, measures = colliding_pairs_measures(sim.times, u, v)
        out.update(cols)
        out["cores"] = cores
        out["v_upper"], out["v_lower"] = cols["upper_v"], cols["lower_v"]
        summary.update(gap=2 * separation if gap is None else float(gap),
                       v_upper_end=float(out["v_upper"][-1]),
                       v_lower_end=float(out["v_lower"][-1]),
                       u_gap_min=float(out["u_gap"].min()), cores_min=int(cores.min()),
                       **measures)
    if kind == "triangle":
        cen = pos.mean(axis=1, keepdims=True)
        q = pos - cen
        ang = np.unwrap(np.arctan2(q @ e2, q @ e1), axis=0)
        mean_ang = (ang - ang[0]).mean(axis=1)
        sides = np.stack([np.linalg.norm(pos[:, i] - pos[:, (i + 1) % 3], axis=1)
                          for i in range(3)], axis=1)
        out["angle"] = mean_ang
        for i in range(3):
            out[f"side_{i}"] = sides[:, i]
        out["side_ratio"] = sides.min(axis=1) / np.maximum(sides.max(axis=1), 1e-300)
        out["cores"] = cores
        merges, splits = merge_events(cores, 3)
        merged = cores < 3
        # the angle is that of three cores only while they are apart
        n_apart = int(np.argmax(merged)) if merged.any() else len(cores)
        summary.update(angle_end=float(mean_ang[n_apart - 1]) if n_apart else float("nan"),
                       rotation_rate=float(np.polyfit(sim.times[:n_apart], mean_ang[:n_apart],
                                                      1)[0]) if n_apart > 1 else float("nan"),
                       side_ratio_start=float(out["side_ratio"][0]),
                       side_ratio_min=float(out["side_ratio"].min()),
                       side_ratio_end=float(out["side_ratio"][-1]),
                       cores_min=int(cores.min()), merges=merges, separations=splits,
                       merge_time=float(sim.times[np.argmax(merged)]) if merged.any()
                       else float("nan"),
                       merged_fraction=float(merged.mean()))
    summary = {"kind": kind, "n_faces": mesh.n_faces, "n_vector": model.size,
               "n_scalar": model.n_scalar, "method": method, "t_end": float(t_end),
               "separation": separation, "circulation": circulation, "smoothing": smoothing,
               "energy_ratio_min": float(out["energy_ratio"].min()),
               "energy_ratio_max": float(out["energy_ratio"].max()),
               "enstrophy_ratio_end": float(out["enstrophy_ratio"][-1]),
               "peak_ratio_min": float(np.min(np.abs(peak) / np.abs(peak[0]))),
               "n_steps": sim.n_steps, "wall_seconds": sim.wall_seconds, **summary}
    arrays = {"vertices": mesh.vertices, "faces": mesh.faces, "times": sim.times,
              "vorticity": sim.vorticity, "positions": pos, "start_faces": faces,
              "signs": signs, "frame": np.stack([c0, e1, e2, nrm]),
              "coefficients": sim.coefficients}
    return pd.DataFrame(out), pd.DataFrame([summary]), arrays
