"""Time integration of the reduced Euler (and viscous) model: explicit Runge–Kutta or
exponential integrators (:func:`simulate`), with energy diagnostics and progress.

Methods
-------
``"RK45"``, ``"DOP853"``
    :func:`scipy.integrate.solve_ivp` (Dormand–Prince 5(4), the paper's ode45; and
    8(5,3)) on the full k-dimensional model, adaptive steps with ``rtol``/``atol``
    (and at most ``max_step``).
``"exponential"``
    The exponential integrator the paper proposes: the velocity is advected by
    ``exp(-h B(U))`` where ``B(U) = P_curl ∇̃_U`` in the basis
    (:meth:`FluidModel.curl_advection`) restricted to the divergence-free
    subspace Q, with ``U`` taken at the step's midpoint (``iterations``
    fixed-point sweeps of ``b₁ = exp(-h B((b₀ + b₁)/2)) b₀``): second order and
    time-symmetric. ``n_steps`` fixed steps, or steps of at most ``time_step``
    (default: 0.01 time units), at least 4 per frame.
``"exponential-skew"``
    The same with B replaced by its skew-symmetric part, so every step is an
    orthogonal map: kinetic energy is conserved to round-off.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from covder.apps.fluids.model import VISCOUS_REMOVED, FluidModel
from covder.core.checks import check_choice, removed_keywords
from covder.core.progress import Bar

# --------------------------------------------------------------------------- time stepping
log = logging.getLogger(__name__)

METHODS = ("RK45", "DOP853", "exponential", "exponential-skew")

#: wall seconds between progress reports (log lines and ``progress`` calls)
PROGRESS_EVERY = 10.0


@dataclass
class Simulation:
    """Frames and diagnostics of :func:`simulate`.

    Parameters
    ----------
    times, coefficients, diagnostics, vorticity, method, n_steps, nfev, wall_seconds, info
        The attributes below (a dataclass; :func:`simulate` builds it).

    Attributes
    ----------
    times : (n,) float64
        Frame times, ``linspace(0, t_end, n_frames)``.
    coefficients : (n, k) float64
        The state ``a(t)`` of ``U = Ψ a`` at each frame.
    diagnostics : pandas.DataFrame
        One row per frame: ``time``, ``energy`` (∫‖U‖² = ``|a|²``), ``energy_ratio``
        (energy / energy at t = 0), ``norm_ratio`` (the paper's ∫‖U(t)‖ / ∫‖U(0)‖),
        ``enstrophy`` (∫ω²), ``total_vorticity`` (∫ω, zero by construction),
        ``vorticity_min`` / ``vorticity_max``, ``divergence_free`` (``|Q Qᵀ a|`` / ``|a|``).
    vorticity : (n, F) float32 or None
        The vorticity function of each frame (``keep_vorticity``).
    method, n_steps, nfev, wall_seconds, info
        What ran: the integrator, its steps (for RK45 / DOP853 estimated from the
        evaluations, 6 / 12 per step, rejected steps included), right-hand-side (or
        generator) evaluations, wall time and the solver's settings.

    Examples
    --------
    >>> import numpy as np
    >>> import covder
    >>> basis = covder.VectorBasis(covder.shapes.icosphere(1), 8, n_scalar=16)
    >>> model = covder.fluids.FluidModel.build(basis)
    >>> a0 = basis.coefficients(covder.fluids.killing_field(basis.mesh))
    >>> sim = covder.fluids.simulate(model, a0, 1.0, 3)
    >>> sim.times, sim.coefficients.shape, sim.vorticity.shape
    (array([0. , 0.5, 1. ]), (3, 8), (3, 80))
    """

    times: NDArray[np.float64]
    coefficients: NDArray[np.float64]
    diagnostics: object
    vorticity: NDArray[np.float32] | None
    method: str
    n_steps: int
    nfev: int
    wall_seconds: float
    info: dict = field(default_factory=dict)

    def arrays(self, prefix: str = "") -> dict[str, NDArray]:
        """The arrays to save (``covder.io.save_npz(path, **sim.arrays())``).

        Parameters
        ----------
        prefix : str
            Prepended to every key.

        Returns
        -------
        dict of str to ndarray
            ``times``, ``coefficients``, ``n_steps``, ``nfev``, ``wall_seconds``,
            ``method``, every diagnostics column and ``vorticity`` when kept.

        Examples
        --------
        >>> import numpy as np
        >>> import covder
        >>> basis = covder.VectorBasis(covder.shapes.icosphere(1), 8, n_scalar=16)
        >>> model = covder.fluids.FluidModel.build(basis)
        >>> a0 = basis.coefficients(covder.fluids.killing_field(basis.mesh))
        >>> arrays = covder.fluids.simulate(model, a0, 1.0, 3).arrays("rk_")
        >>> sorted(arrays)[:4], arrays["rk_times"].shape
        (['rk_coefficients', 'rk_divergence_free', 'rk_energy', 'rk_energy_ratio'], (3,))
        """
        out = {"times": self.times, "coefficients": self.coefficients,
               "n_steps": np.array(self.n_steps), "nfev": np.array(self.nfev),
               "wall_seconds": np.array(self.wall_seconds), "method": np.array(self.method)}
        for col in self.diagnostics.columns:
            out[col] = self.diagnostics[col].to_numpy()
        if self.vorticity is not None:
            out["vorticity"] = self.vorticity
        return {prefix + k: v for k, v in out.items()}


class _Progress:
    """Calls ``progress(t, energy)`` and logs at most every ``every`` wall seconds; draws
    a bar of simulated time when :mod:`covder.progress` bars are on (interactive runs)."""

    def __init__(self, progress: Callable[[float, float], None] | None, t_end: float,
                 e0: float, every: float) -> None:

        self.progress, self.t_end, self.e0, self.every = progress, t_end, e0, every
        self.last = time.perf_counter()
        self.bar = Bar("simulate", t_end)

    def __call__(self, t: float, a: NDArray[np.float64], force: bool = False) -> None:
        self.bar.draw(t, f"t = {t:.4g}")
        if force and t >= self.t_end:
            self.bar.close()
        now = time.perf_counter()
        if not force and now - self.last < self.every:
            return
        self.last = now
        e = float(a @ a)
        log.info("t = %.4g / %.4g, energy %.8g (ratio %.6f)", t, self.t_end, e,
                 e / self.e0 if self.e0 else np.nan)
        if self.progress is not None:
            self.progress(float(t), e)


@removed_keywords(
    viscous_operator=VISCOUS_REMOVED,
    project="the initial state is always projected on the divergence-free subspace",
    progress_every=f"progress is logged every PROGRESS_EVERY = {PROGRESS_EVERY:g} s",
)
def simulate(
    model: FluidModel,
    a0: NDArray[np.float64],
    t_end: float,
    n_frames: int = 101,
    method: str = "RK45",
    *,
    rtol: float = 1e-6,
    atol: float = 1e-9,
    max_step: float = np.inf,
    n_steps: int | None = None,
    time_step: float | None = None,
    iterations: int = 2,
    viscosity: float = 0.0,
    viscous_form: NDArray[np.float64] | None = None,
    keep_vorticity: bool = True,
    progress: Callable[[float, float], None] | None = None,
) -> Simulation:
    """Integrate ``da/dt = model.rhs(a) - ν K a`` from ``a0`` to ``t_end``.

    ``viscosity`` ν ≥ 0 (length² / time) scales the viscous term K = Q K_Q Qᵀ, K_Q the
    deformation (Killing) form :meth:`FluidModel.viscous_subspace_matrix` (module
    docstring, "Viscosity") or ``viscous_form``, any symmetric PSD (r, r) form on the
    divergence-free subspace (the Hodge ablation of the experiments); ν = 0 (default)
    is the inviscid Euler equation (eq. 13), computed by exactly the same code as
    without the argument.

    Methods (RK45, DOP853, exponential, exponential-skew): see the module docstring. With
    ν > 0 the exponential methods exponentiate ``B + ν K_Q`` (the viscous term
    exactly; with the skew B every step is a contraction, so the energy decreases
    monotonically), and RK45 / DOP853 add ``-ν K a`` to the right-hand side.

    a0 is replaced by its orthogonal projection on the divergence-free subspace first
    (the removed fraction is logged). Progress: ``progress(t, energy)`` and a log line
    every :data:`PROGRESS_EVERY` wall seconds. Only the frames touch mesh-sized arrays
    (the norm ratio and the vorticity field); a step does ``O(k N²)`` work. The
    model follows its bases' construction (:meth:`FluidModel.build`).

    Parameters
    ----------
    model : FluidModel
        The reduced model (k fields, divergence-free subspace Q of r dimensions).
    a0 : (k,) float64
        The initial state (projected on Q first).
    t_end : float
        The final time (> 0).
    n_frames : int
        Frames saved at ``linspace(0, t_end, n_frames)`` (≥ 2).
    method : {"RK45", "DOP853", "exponential", "exponential-skew"}
        The integrator (module docstring).
    rtol, atol, max_step : float
        solve_ivp's tolerances and largest step (RK45, DOP853).
    n_steps : int, optional
        Fixed total number of steps of the exponential methods.
    time_step : float, optional
        Their largest step (default 0.01; at least 4 steps per frame).
    iterations : int
        Midpoint fixed-point sweeps per exponential step.
    viscosity : float
        ν ≥ 0 (length² / time).
    viscous_form : (r, r) float64, optional
        Another symmetric PSD viscous form on Q.
    keep_vorticity : bool
        Keep each frame's vorticity function (``Simulation.vorticity``).
    progress : callable, optional
        ``progress(t, energy)``, called every :data:`PROGRESS_EVERY` wall seconds.

    Returns
    -------
    Simulation
        Frames, diagnostics and what ran.

    Raises
    ------
    ValueError
        For an unknown ``method``, an ``a0`` of the wrong shape or not finite, a
        ``t_end`` that is not positive, ``n_frames < 2``, a negative viscosity, a
        ``viscous_form`` of the wrong shape or a non-positive ``time_step``.
    RuntimeError
        When solve_ivp fails.
    TypeError
        For the removed keywords ``viscous_operator=``, ``project=`` and
        ``progress_every=``.

    Examples
    --------
    A rigid rotation is steady; the skew exponential integrator conserves the
    energy to round-off:

    >>> import numpy as np
    >>> import covder
    >>> basis = covder.VectorBasis(covder.shapes.icosphere(1), 8, n_scalar=16)
    >>> model = covder.fluids.FluidModel.build(basis)
    >>> a0 = basis.coefficients(covder.fluids.killing_field(basis.mesh))
    >>> sim = covder.fluids.simulate(model, a0, 1.0, 3, "exponential-skew", n_steps=4)
    >>> sim.coefficients.shape, sim.n_steps
    ((3, 8), 4)
    >>> bool(np.allclose(sim.diagnostics.energy_ratio, 1.0, atol=1e-12))
    True
    >>> bool(np.allclose(sim.coefficients[-1], sim.coefficients[0], atol=1e-10))
    True
    """
    import pandas as pd

    check_choice(method, METHODS, "method")
    a0, n_frames = _checked_start(model, a0, t_end, n_frames)
    Kq = _viscous_form(model, viscosity, viscous_form)
    Q = model.subspace
    b0 = Q.T @ a0
    pa = Q @ b0
    lost = float(np.linalg.norm(a0 - pa) / max(np.linalg.norm(a0), 1e-300))
    log.info("initial state projected on the divergence-free subspace: "
             "removed %.3g of its norm", lost)
    a0 = pa
    times = np.linspace(0.0, float(t_end), n_frames)
    report = _Progress(progress, float(t_end), float(a0 @ a0), PROGRESS_EVERY)
    t_start = time.perf_counter()
    info: dict = {"method": method}
    if Kq is not None:
        info.update(viscosity=float(viscosity),
                    viscous_form="deformation" if viscous_form is None else "given")
    if method in ("RK45", "DOP853"):
        A, nfev, n_acc = _integrate_ivp(model, a0, times, method, (rtol, atol, max_step),
                                        float(viscosity), Kq, report)
        info.update(rtol=rtol, atol=atol, max_step=max_step)
    else:
        per_frame = _steps_per_frame(t_end, n_frames, n_steps, time_step)
        h = float(t_end) / ((n_frames - 1) * per_frame)
        A, nfev = _integrate_exponential(model, a0, times, h, per_frame, iterations,
                                         method == "exponential-skew",
                                         None if Kq is None else float(viscosity) * Kq, report)
        n_acc = (n_frames - 1) * per_frame
        info.update(step=h, iterations=iterations)
    wall = time.perf_counter() - t_start
    report(float(t_end), A[-1], force=True)
    diag, vort = _diagnostics(model, times, A, keep_vorticity)
    log.info("%s: %d steps, %d evaluations, %.2f s; energy ratio %.6f .. %.6f", method,
             n_acc, nfev, wall, diag["energy_ratio"].min(), diag["energy_ratio"].max())
    return Simulation(times=times, coefficients=A, diagnostics=pd.DataFrame(diag),
                      vorticity=vort, method=method, n_steps=n_acc, nfev=nfev,
                      wall_seconds=wall, info=info)


def _checked_start(model: FluidModel, a0: NDArray, t_end: float, n_frames: int
                   ) -> tuple[NDArray[np.float64], int]:
    a0 = np.asarray(a0, dtype=np.float64)
    if a0.shape != (model.size,):
        raise ValueError(f"a0 must have shape ({model.size},); got {a0.shape}")
    if not np.all(np.isfinite(a0)):
        raise ValueError("a0 has non-finite entries")
    if not (np.isfinite(t_end) and t_end > 0):
        raise ValueError(f"t_end must be positive and finite; got {t_end}")
    if int(n_frames) < 2:
        raise ValueError(f"n_frames must be at least 2; got {n_frames}")
    return a0, int(n_frames)


def _viscous_form(model: FluidModel, viscosity: float, form: NDArray | None
                  ) -> NDArray[np.float64] | None:
    """The (r, r) viscous form on the subspace, or None: ν = 0 runs exactly the
    inviscid code."""
    try:
        nu = float(viscosity)
    except (TypeError, ValueError):
        raise ValueError(f"viscosity must be a number; got {viscosity!r}") from None
    if not (np.isfinite(nu) and nu >= 0):
        raise ValueError(f"viscosity must be finite and non-negative; got {nu}")
    if nu == 0:
        return None
    if form is None:
        return model.viscous_subspace_matrix()
    r = model.subspace.shape[1]
    form = np.asarray(form, dtype=np.float64)
    if form.shape != (r, r):
        raise ValueError(f"viscous_form must be ({r}, {r}) (the divergence-free subspace); "
                         f"got {form.shape}")
    return form


def _integrate_ivp(model: FluidModel, a0: NDArray, times: NDArray, method: str,
                   tolerances: tuple[float, float, float], viscosity: float,
                   Kq: NDArray | None, report: _Progress) -> tuple[NDArray, int, int]:
    """solve_ivp on the full model: (frames (n, k), evaluations, accepted steps)."""
    from scipy.integrate import solve_ivp

    rtol, atol, max_step = tolerances
    Q = model.subspace
    nfev = 0

    def f(t, a):
        nonlocal nfev
        nfev += 1
        report(t, a)
        if Kq is None:
            return model.rhs(a)
        return model.rhs(a) - viscosity * (Q @ (Kq @ (Q.T @ a)))

    sol = solve_ivp(f, (0.0, float(times[-1])), a0, method=method, t_eval=times,
                    rtol=rtol, atol=atol, max_step=max_step)
    if sol.status != 0:
        raise RuntimeError(f"solve_ivp ({method}) failed: {sol.message}")
    return sol.y.T, nfev, _accepted_steps(method, sol.nfev)


def _integrate_exponential(model: FluidModel, a0: NDArray, times: NDArray, h: float,
                           per_frame: int, iterations: int, skew: bool,
                           nuK: NDArray | None, report: _Progress) -> tuple[NDArray, int]:
    """The exponential integrators on the subspace: (frames (n, k), evaluations)."""
    R = model.reduced()
    Q = model.subspace
    b = Q.T @ a0
    B = np.empty((times.size, b.size))
    B[0] = b
    nfev = 0
    if nuK is None:
        generator = R.generator
    else:

        def generator(b, skew):
            return R.generator(b, skew) + nuK

    for fr in range(1, times.size):
        for s in range(per_frame):
            b1 = _expm_action(-h * generator(b, skew), b)
            nfev += 1
            for _ in range(iterations):
                b1 = _expm_action(-h * generator(0.5 * (b + b1), skew), b)
                nfev += 1
            b = b1
            report(times[fr - 1] + (s + 1) * h, b)
        B[fr] = b
    return B @ Q.T, nfev


def _expm_action(A: NDArray[np.float64], v: NDArray[np.float64]) -> NDArray[np.float64]:
    """``exp(A) v`` (r,) of a small dense (r, r) matrix to round-off: a truncated Taylor
    series with scaling (Al-Mohy and Higham 2011, the scheme of
    scipy.sparse.linalg.expm_multiply), ``(exp(A / s))^s v`` with ``s = ⌈‖A‖₁⌉`` so each
    factor's series converges like ``1 / k!``, stopped when two consecutive terms
    together fall below the unit roundoff of the partial sum (2-norm). Matrix-vector
    products only: ``O(r²)`` a term, where a Padé expm of the generator is ``O(r³)``."""
    A = np.asarray(A, dtype=np.float64)
    out = np.array(v, dtype=np.float64)
    norm = float(np.abs(A).sum(axis=0).max()) if A.size else 0.0
    if not np.isfinite(norm):
        raise ValueError("A has non-finite entries")
    s = max(1, int(np.ceil(norm)))
    tol = 2.0 ** -53
    for _ in range(s):
        term = out
        prev = np.inf
        for k in range(1, 60):
            term = (A @ term) * (1.0 / (s * k))
            out = out + term
            # 2-norms by dot products: one BLAS call each (the steps of a small r are
            # Python-bound)
            size = math.sqrt(term @ term)
            if prev + size <= tol * math.sqrt(out @ out):
                break
            prev = size
    return out


def method_tag(method: str) -> str:
    """The method's name as an identifier (for array keys).

    Parameters
    ----------
    method : str
        One of :data:`METHODS`.

    Returns
    -------
    str
        ``"-"`` replaced by ``"_"``.

    Examples
    --------
    >>> from covder.fluids import method_tag
    >>> method_tag("exponential-skew")
    'exponential_skew'
    """
    return method.replace("-", "_")


def _steps_per_frame(t_end: float, n_frames: int, n_steps: int | None,
                     time_step: float | None) -> int:
    frames = n_frames - 1
    if n_steps is None:
        dt = 0.01 if time_step is None else float(time_step)
        if not dt > 0:
            raise ValueError(f"time_step must be positive; got {time_step}")
        n_steps = max(int(np.ceil(t_end / dt - 1e-9)), 4 * frames)
    return max(1, int(np.ceil(int(n_steps) / frames)))


def _accepted_steps(method: str, nfev: int) -> int:
    # Dormand-Prince with FSAL: 6 evaluations per step (RK45), 12 (DOP853); solve_ivp
    # does not report the step count itself
    return int(round(nfev / (6 if method == "RK45" else 12)))


def _speed_integrals(model: FluidModel, A: NDArray) -> NDArray:
    # ∫|U| of every frame's velocity: the frames a block at a time through one GEMM with
    # the basis's (N, F·3) fields, or its (N, F·2) frame coefficients (|U| is the norm of
    # the orthonormal-frame coordinates), instead of one (N, F, 3) contraction a frame
    basis = model.basis
    area = basis.mesh.face_areas
    ambient = basis.storage == "ambient"
    coords = (basis.fields if ambient else basis.frame_fields).reshape(basis.size, -1)
    per_face = 3 if ambient else 2
    block = max(1, (1 << 23) // coords.shape[1])  # (block, F·3) float64 ≤ 64 MiB
    out = np.empty(len(A))
    for i in range(0, len(A), block):
        U = (A[i:i + block] @ coords).reshape(-1, area.size, per_face)
        out[i:i + block] = np.linalg.norm(U, axis=2) @ area
    return out


def _diagnostics(model: FluidModel, times: NDArray, A: NDArray, keep: bool):
    mesh = model.basis.mesh
    area = mesh.face_areas
    W = model.vorticity_coefficients(A)  # (n, N)
    energy = np.einsum("ij,ij->i", A, A)
    l1 = _speed_integrals(model, A)
    vort = model.stream_basis.functions @ W.T  # (F, n)
    Q = model.subspace
    div_free = np.linalg.norm(A @ Q, axis=1) / np.maximum(np.linalg.norm(A, axis=1), 1e-300)
    diag = {
        "time": times,
        "energy": energy,
        "energy_ratio": energy / energy[0],
        "norm_ratio": l1 / l1[0],
        "enstrophy": np.einsum("ij,ij->i", W, W),
        "total_vorticity": area @ vort,
        "vorticity_min": vort.min(axis=0),
        "vorticity_max": vort.max(axis=0),
        "divergence_free": div_free,
    }
    return diag, (np.ascontiguousarray(vort.T, dtype=np.float32) if keep else None)


