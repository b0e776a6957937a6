"""Parallel transport along the flow of a vector field (Section 4.3, eq. 12).

``Γ_{U,t}(V)(p)`` is the vector ``V(Φ^t_U(p))`` parallel transported along the flow
line of U from ``Φ^t_U(p)`` back to ``p``. Its derivative at t = 0 is ∇_U V (eq. 11),
and the family is a one-parameter group, so ``Γ_{U,t} = exp(t ∇_U)``. Discretely
(eq. 12) ``Γ̃_{U,t} = exp(t ∇̃_U)`` with ∇̃_U the k × k matrix of the covariant
derivative in an orthonormal :class:`~covder.basis.VectorBasis`.

Conventions
-----------
* The matrix exponentiated here is :func:`covder.nabla_u_matrix` in the *action*
  convention: ``C[j, i] = ∫⟨∇̃_U Ψ_i, Ψ_j⟩``, so the coefficients of ∇̃_U V are
  ``C @ a``. The paper's ``R_ij = ∫⟨R(Ψ_i), Ψ_j⟩`` is ``Cᵀ``; exponentiating it
  transports backwards (for a divergence-free U it is close to ``exp(-t C)``) —
  see :func:`transport_sphere_experiment`, whose ``angle_error_transposed`` column
  measures exactly that mistake.
* Sphere reference (do Carmo): for the rotation field ``U = x × w`` (|w| = 1; for
  ``w = e_x`` the paper's ``U = (0, z, -y)``) the flow is the rotation by ``-t``
  about ``w``, the flow lines are the circles ``⟨x, w⟩ = cos θ``, and along an arc of
  angle t a parallel vector turns by ``t cos θ`` against the circle's tangent (its
  geodesic curvature is cot θ, the arc length t sin θ). As U is invariant under its
  flow, ``Γ_{U,t}(U)(p)`` is ``U(p)`` turned by ``-t ⟨p, w⟩`` about the outward normal
  (check: d/dt at 0 gives ``⟨p, w⟩ ∇⟨x, w⟩ = ∇_U U``). At t = 2π this is the
  holonomy ``2π (1 - cos θ)`` of the cap enclosed counter-clockwise by the reversed
  flow line, modulo 2π.

Functions return face fields ``(m, 3)`` float64 tangent to the faces and
coefficient vectors ``(k,)``; time ``t`` is in the units of ``length / |U|``.
"""

from __future__ import annotations

import time
from collections.abc import Sequence

import numpy as np
import pandas as pd
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numpy.typing import NDArray

from . import analytic as an
from .basis import ScalarBasis, VectorBasis
from .flowlines import seed_faces, trace, trace_both_ways
from .mesh import Mesh
from .operators import directional_derivative, lie_bracket_matrix, nabla_u_matrix
from .progress import track

__all__ = [
    "METHODS",
    "transport_operator",
    "transport_coefficients",
    "parallel_transport",
    "scalar_derivative_matrix",
    "transport_norm",
    "sphere_transport_reference",
    "angle_between",
    "face_variation",
    "with_scalar_basis",
    "transport_sphere_experiment",
    "scalar_basis_study",
    "lemma_checks",
    "transport_smoothness_experiment",
    "principal_axis",
    "projected_rotation_field",
    "cogradient_field",
    "irregular_sphere",
]

METHODS = ("expm", "expm_multiply")

#: Figure 6 angle errors are averaged over faces with |U| above this (|U| = sin θ on
#: the unit sphere; 0.05 drops the two polar caps of about 0.25 % of the area, where
#: the direction of U, and hence its angle, is undefined at the poles)
DEFAULT_NORM_THRESHOLD = 0.05


# --------------------------------------------------------------------------- checks
def _check_basis(basis: VectorBasis) -> VectorBasis:
    if not isinstance(basis, VectorBasis):
        raise ValueError(f"basis must be a covder.VectorBasis; got {type(basis).__name__}")
    return basis


def _check_time(t: float) -> float:
    try:
        t = float(t)
    except (TypeError, ValueError):
        raise ValueError(f"t must be a real number; got {t!r}") from None
    if not np.isfinite(t):
        raise ValueError(f"t must be finite; got {t}")
    return t


def _check_method(method: str) -> str:
    if method not in METHODS:
        raise ValueError(f"method must be one of {', '.join(METHODS)}; got {method!r}")
    return method


def _check_matrix(C: NDArray, k: int) -> NDArray[np.float64]:
    C = np.asarray(C, dtype=np.float64)
    if C.shape != (k, k):
        raise ValueError(f"C must be the ({k}, {k}) matrix of nabla_u_matrix; got {C.shape}")
    return C


# --------------------------------------------------------------------------- transport
def transport_operator(
    basis: VectorBasis, U: NDArray[np.float64], t: float, *, C: NDArray | None = None
) -> NDArray[np.float64]:
    """The discrete parallel transport ``Γ̃_{U,t} = exp(t ∇̃_U)`` (eq. 12) as a dense
    (k, k) float64 matrix acting on coefficient columns (action convention:
    coefficients of ``Γ̃ V`` are ``Γ̃ @ a``).

    ``U``: (m, 3) face field tangent to ``basis.mesh``. ``C``: a precomputed
    ``nabla_u_matrix(basis, U)`` (action convention) to skip its assembly.
    """
    _check_basis(basis)
    t = _check_time(t)
    if C is None:
        C = nabla_u_matrix(basis, basis.mesh.check_face_field(U, "U"))
    C = _check_matrix(C, basis.size)
    return sla.expm(t * C)


def transport_coefficients(
    C: NDArray[np.float64], a: NDArray[np.float64], t: float, method: str = "expm"
) -> NDArray[np.float64]:
    """``exp(t C) a`` for a (k, k) matrix C and coefficients a (k,): ``"expm"`` forms
    the dense exponential (scipy's scaling and squaring), ``"expm_multiply"`` only its
    action (Al-Mohy & Higham 2011), which never forms exp(t C)."""
    method = _check_method(method)
    t = _check_time(t)
    a = np.asarray(a, dtype=np.float64)
    C = _check_matrix(C, a.shape[0])
    if method == "expm":
        return sla.expm(t * C) @ a
    return spla.expm_multiply(t * C, a)


def parallel_transport(
    basis: VectorBasis,
    U: NDArray[np.float64],
    V: NDArray[np.float64],
    t: float,
    method: str = "expm",
    *,
    C: NDArray | None = None,
) -> NDArray[np.float64]:
    """Discrete parallel transport ``Γ̃_{U,t}(V) = exp(t ∇̃_U) V`` (eq. 12).

    Parameters
    ----------
    basis : VectorBasis
        Orthonormal basis of N_D fields; ∇̃_U is its (N_D, N_D) matrix
        :func:`covder.nabla_u_matrix` (action convention, reduced scalar basis
        ``basis.scalar``).
    U, V : (m, 3) float64
        Face fields tangent to ``basis.mesh`` (checked). V enters through its L²
        projection on the basis (coefficients ``basis.coefficients(V)``).
    t : float
        Flow time (``t = 2π`` is one turn of the unit rotation field).
    method : "expm" or "expm_multiply"
        Dense matrix exponential, or its action on the coefficient vector only.
    C : (N_D, N_D) array, optional
        Precomputed ``nabla_u_matrix(basis, U)``.

    Returns
    -------
    (m, 3) float64: ``basis.field(exp(t C) a)``, in the span of the basis. It is
    V carried *backwards* along the flow: ``Γ_{U,t}(V)(p)`` is V at ``Φ^t_U(p)``
    transported to p.
    """
    _check_basis(basis)
    mesh = basis.mesh
    V = mesh.check_face_field(V, "V")
    if C is None:
        C = nabla_u_matrix(basis, mesh.check_face_field(U, "U"))
    return basis.field(transport_coefficients(C, basis.coefficients(V), t, method))


def scalar_derivative_matrix(
    mesh: Mesh, U: NDArray[np.float64], scalar: ScalarBasis | None, gradient: str = "auto"
) -> NDArray[np.float64] | sp.csr_matrix:
    """D̃_U (eq. 9) on face functions in a ScalarBasis Φ, action convention: the
    (N_f, N_f) dense ``D̂ = Φᵀ diag(area) D̃_U Φ`` maps the coefficients ``c`` of f
    (``f = Φ c``) to those of ``Π D̃_U f`` (Φ is area-orthonormal, so the
    coefficients of g are ``Φᵀ diag(area) g``). With ``scalar=None``: the sparse
    (F, F) full-resolution D̃_U itself. ``gradient``: see
    :func:`covder.operators.scalar_gradients`."""
    if scalar is None:
        return directional_derivative(mesh, U)
    from .operators import reduced_directional_matrix

    return reduced_directional_matrix(scalar, U, gradient)


def transport_norm(
    basis: VectorBasis,
    U: NDArray[np.float64],
    V: NDArray[np.float64],
    t: float,
    method: str = "expm",
    *,
    scalar: ScalarBasis | None | str = "basis",
) -> NDArray[np.float64]:
    """The norm of the transported field flown separately with D̃_U on functions
    (Section 4.3): parallel transport keeps lengths, so
    ``|Γ_{U,t}(V)|(p) = |V|(Φ^t_U(p)) = (exp(t D_U) |V|)(p)``.

    ``|V|`` (a face function) is projected on the scalar basis Φ and flown by
    ``exp(t D̂)``, D̂ from :func:`scalar_derivative_matrix` (action convention).
    ``scalar``: ``"basis"`` (default) uses ``basis.scalar``; a ScalarBasis uses that
    one; None the sparse full-resolution D̃_U (``expm_multiply`` only — the dense
    exponential of an F × F matrix is not formed). Returns the (m,) float64 face
    function ``Φ exp(t D̂) Φᵀ A |V|``.
    """
    _check_basis(basis)
    mesh = basis.mesh
    U = mesh.check_face_field(U, "U")
    V = mesh.check_face_field(V, "V")
    t = _check_time(t)
    method = _check_method(method)
    sb = basis.scalar if isinstance(scalar, str) and scalar == "basis" else scalar
    if sb is not None and not isinstance(sb, ScalarBasis):
        raise ValueError(f"scalar must be 'basis', a ScalarBasis or None; got {scalar!r}")
    if sb is not None and sb.mesh.n_faces != mesh.n_faces:
        raise ValueError(f"scalar basis has {sb.mesh.n_faces} faces, mesh {mesh.n_faces}")
    f = np.linalg.norm(V, axis=1)
    D = scalar_derivative_matrix(mesh, U, sb)
    if sb is None:
        return spla.expm_multiply(t * D, f)
    c = sb.coefficients(f)
    c = sla.expm(t * D) @ c if method == "expm" else spla.expm_multiply(t * D, c)
    return sb.function(c)


# --------------------------------------------------------------------------- reference
def _check_unit_sphere(mesh: Mesh, tol: float = 1e-6) -> None:
    r = np.linalg.norm(mesh.vertices, axis=1)
    if np.max(np.abs(r - 1.0)) > tol:
        raise ValueError(
            f"the sphere reference needs a unit sphere: vertex {int(np.argmax(np.abs(r - 1)))} "
            f"has radius {r[np.argmax(np.abs(r - 1))]:.6g}"
        )


def sphere_transport_reference(
    mesh: Mesh, t: float = 2 * np.pi, axis: Sequence[float] = (1.0, 0.0, 0.0),
    *, sign: float = 1.0,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Exact ``Γ_{U,t}(U)`` for the rotation field ``U = x × w`` on the unit sphere.

    ``Γ_{U,t}(U)(p) = Rot_{p}(-t ⟨p, w⟩) U(p)``: U turned about the outward normal p by
    ``-t cos θ`` (module docstring). ``sign=-1`` gives the wrong-sign answer (turn by
    ``+t cos θ``), for tests that must tell the two apart. Both fields are sampled
    as ``P_face(P_smooth ·)`` at the faces' surface points. Returns ``(U, exact)``,
    each (m, 3).
    """
    _check_unit_sphere(mesh)
    w = np.asarray(axis, dtype=np.float64)
    w = w / np.linalg.norm(w)
    x = an.face_points(mesh, an.UNIT_SPHERE)
    Ux = np.cross(x, w)
    ang = -sign * _check_time(t) * (x @ w)
    exact = np.cos(ang)[:, None] * Ux + np.sin(ang)[:, None] * np.cross(x, Ux)
    return mesh.project_to_faces(Ux), mesh.project_to_faces(exact)


def angle_between(X: NDArray[np.float64], Y: NDArray[np.float64]) -> NDArray[np.float64]:
    """Unsigned angle in [0, π] between the vectors of two (m, 3) fields (rad);
    ``atan2(|X × Y|, ⟨X, Y⟩)`` (accurate for small angles)."""
    return np.arctan2(np.linalg.norm(np.cross(X, Y), axis=1), np.einsum("ij,ij->i", X, Y))


def _l2(mesh: Mesh, X: NDArray) -> float:
    return float(np.sqrt(np.sum(mesh.face_areas * np.einsum("ij,ij->i", X, X))))


def _masked_mean(mesh: Mesh, values: NDArray, mask: NDArray) -> float:
    a = mesh.face_areas * mask
    return float(np.sum(a * values) / np.sum(a))


def face_variation(mesh: Mesh, X: NDArray[np.float64], *, intrinsic: bool = True) -> float:
    """Smoothness of a face field: mean over interior edges of ``|X_f - R X_g|`` (the
    two faces of the edge) divided by the area-weighted mean of ``|X|``.

    ``intrinsic=True`` (default): R is the hinge map — the rotation about the shared
    edge that unfolds g onto f's plane (the discrete Levi-Civita connection across
    the edge), so the bending of a bumpy mesh does not count as variation;
    ``False``: R = I (ambient jump). Dimensionless; ~ h |∇X| / |X| for a smooth
    field, O(1) for noise."""
    X = np.asarray(X, dtype=np.float64)
    ef = mesh.edge_faces
    keep = np.all(ef >= 0, axis=1)
    f, g = ef[keep, 0], ef[keep, 1]
    Xg = X[g]
    if intrinsic:
        e = mesh.edges[keep]
        d = mesh.vertices[e[:, 1]] - mesh.vertices[e[:, 0]]
        d /= np.linalg.norm(d, axis=1, keepdims=True)
        nf, ng = mesh.face_normals[f], mesh.face_normals[g]
        cos = np.einsum("ij,ij->i", nf, ng)[:, None]
        sin = np.einsum("ij,ij->i", d, np.cross(ng, nf))[:, None]
        Xg = (Xg * cos + np.cross(d, Xg) * sin
              + d * np.einsum("ij,ij->i", d, Xg)[:, None] * (1 - cos))
    jump = np.linalg.norm(X[f] - Xg, axis=1).mean()
    mean_norm = np.sum(mesh.face_areas * np.linalg.norm(X, axis=1)) / mesh.total_area
    return float(jump / mean_norm)


def with_scalar_basis(basis: VectorBasis, scalar: ScalarBasis | None) -> VectorBasis:
    """The same vector fields with another reduced scalar basis for the operator
    matrices (``None``: full resolution). No recomputation:
    :meth:`VectorBasis.with_scalar`."""
    return basis.with_scalar(scalar)


def transport_sphere_experiment(
    basis: VectorBasis,
    sizes: Sequence[int] = (50, 100, 200, 300),
    t: float = 2 * np.pi,
    *,
    threshold: float = DEFAULT_NORM_THRESHOLD,
    scalar: ScalarBasis | None | str = "basis",
    n_lines: int = 250,
) -> tuple[pd.DataFrame, dict[str, NDArray]]:
    """Figure 6: ``Γ̃_{U,t}(U)`` on the unit sphere against the exact transport, for
    the first N_D fields of ``basis`` (N_D in ``sizes``; sizes above ``basis.size``
    are skipped), U = (0, z, -y). ``scalar``: the reduced scalar basis of the
    operator (``"basis"``: ``basis.scalar``; a ScalarBasis; None: full resolution).
    Measured at 20,480 faces, N_D = 300: N_f = 100 gives 0.021 rad, N_f >= 150
    0.0177 rad, the best-approximation floor (0.0176).

    Rows (one per N_D): ``n_d, faces, n_scalar`` (0 = full resolution), ``t``,
    ``angle_error`` (area-weighted mean angle in rad between ours and the exact
    answer over faces with ``|U| > threshold``), ``angle_error_max``,
    ``best_angle_error`` (the same for ``basis.project(exact)``: what the basis can
    represent), ``angle_error_transposed`` (exponentiating the paper-convention
    matrix Cᵀ: the transposition mistake), ``norm_ratio`` (‖Γ̃U‖ / ‖U‖, L²),
    ``norm_error_vector`` and ``norm_error_scalar`` (area-weighted mean of
    ``| |Γ̃U| - |U| |`` over the same faces, for the norm of the transported field and
    for the norm flown with D̃_U by :func:`transport_norm`), ``expm_multiply_rel``
    (relative difference of the two methods' coefficients), ``time_assemble``,
    ``time_expm``, ``time_expm_multiply`` (s).

    Arrays (for the largest N_D): ``vertices, faces, U, exact, ours, ours_norm``
    (scalar-flown norm), ``angle_error`` (m,), ``mask`` (the faces averaged),
    ``exact_wrong_sign`` (turned by +t x), and flow lines (NaN-joined, with
    ``*_faces``) ``lines_ours`` and ``lines_exact`` from ``n_lines`` seeds.
    """
    _check_basis(basis)
    mesh = basis.mesh
    _check_unit_sphere(mesh)
    t = _check_time(t)
    if not (isinstance(scalar, str) and scalar == "basis"):
        basis = with_scalar_basis(basis, scalar)
    U, exact = sphere_transport_reference(mesh, t)
    mask = np.linalg.norm(U, axis=1) > threshold
    normU = np.linalg.norm(U, axis=1)
    sizes = sorted({int(n) for n in sizes if int(n) <= basis.size})
    if not sizes:
        raise ValueError(f"no size in {sizes} fits the {basis.size}-field basis")
    rows, arrays = [], {}
    for nd in track(sizes, "Figure 6 N_D", info=lambda n: f"N_D = {n}"):
        b = basis.truncated(nd)
        t0 = time.perf_counter()
        C = nabla_u_matrix(b, U)
        t1 = time.perf_counter()
        a = b.coefficients(U)
        c_expm = sla.expm(t * C) @ a
        t2 = time.perf_counter()
        c_mult = spla.expm_multiply(t * C, a)
        t3 = time.perf_counter()
        ours = mesh.project_to_faces(b.field(c_expm))
        wrong = b.field(sla.expm(t * C.T) @ a)
        best = b.project(exact)
        ang = angle_between(ours, exact)
        norm_scalar = transport_norm(b, U, U, t)
        rows.append({
            "n_d": nd, "faces": mesh.n_faces,
            "n_scalar": 0 if b.n_scalar is None else int(b.n_scalar), "t": t,
            "angle_error": _masked_mean(mesh, ang, mask),
            "angle_error_max": float(ang[mask].max()),
            "best_angle_error": _masked_mean(mesh, angle_between(best, exact), mask),
            "angle_error_transposed": _masked_mean(mesh, angle_between(wrong, exact), mask),
            "norm_ratio": _l2(mesh, ours) / _l2(mesh, U),
            "norm_error_vector": _masked_mean(
                mesh, np.abs(np.linalg.norm(ours, axis=1) - normU), mask),
            "norm_error_scalar": _masked_mean(mesh, np.abs(norm_scalar - normU), mask),
            "expm_multiply_rel": float(np.linalg.norm(c_mult - c_expm) / np.linalg.norm(c_expm)),
            "time_assemble": t1 - t0, "time_expm": t2 - t1, "time_expm_multiply": t3 - t2,
        })
        if nd == sizes[-1]:
            arrays = {"vertices": mesh.vertices, "faces": mesh.faces, "U": U,
                      "exact": exact, "ours": ours, "ours_norm": norm_scalar,
                      "angle_error": ang, "mask": mask,
                      "exact_wrong_sign": sphere_transport_reference(mesh, t, sign=-1.0)[1]}
            seeds = seed_faces(mesh, n_lines, 0)
            for key, X in (("lines_ours", ours), ("lines_exact", exact)):
                arrays[key], arrays[key + "_faces"] = trace_both_ways(mesh, X, seeds, None, 150)
    return pd.DataFrame(rows), arrays


def scalar_basis_study(
    basis: VectorBasis,
    scalar: ScalarBasis,
    n_scalars: Sequence[int | None] = (50, 100, 200, None),
    t: float = 2 * np.pi,
    *,
    threshold: float = DEFAULT_NORM_THRESHOLD,
) -> pd.DataFrame:
    """Figure 6 at the full N_D of ``basis`` for several scalar-basis sizes N_f of
    the reduced operator (truncations of ``scalar``; None = full resolution). Rows:
    ``n_scalar`` (0 = full), ``angle_error``, ``norm_ratio``, ``skew_defect``
    (‖C + Cᵀ‖ / ‖C‖), ``max_real_eig`` (largest real part of C's eigenvalues)."""
    _check_basis(basis)
    mesh = basis.mesh
    U, exact = sphere_transport_reference(mesh, t)
    mask = np.linalg.norm(U, axis=1) > threshold
    rows = []
    for ns in n_scalars:
        if ns is not None and ns > scalar.size:
            continue
        b = with_scalar_basis(basis, None if ns is None else scalar.truncated(int(ns)))
        C = nabla_u_matrix(b, U)
        ours = mesh.project_to_faces(b.field(sla.expm(t * C) @ b.coefficients(U)))
        rows.append({
            "n_d": basis.size, "n_scalar": 0 if ns is None else int(ns),
            "angle_error": _masked_mean(mesh, angle_between(ours, exact), mask),
            "norm_ratio": _l2(mesh, ours) / _l2(mesh, U),
            "skew_defect": float(np.linalg.norm(C + C.T) / np.linalg.norm(C)),
            "max_real_eig": float(np.linalg.eigvals(C).real.max()),
        })
    return pd.DataFrame(rows)


# --------------------------------------------------------------------------- lemmas
def lemma_checks(
    basis: VectorBasis, U: NDArray[np.float64], *, null_rtol: float = 1e-2
) -> pd.DataFrame:
    """Lemma 4 and [U, U] = 0 in the basis, one row.

    * ``skew_defect`` = ‖C + Cᵀ‖_F / ‖C‖_F for C = ``nabla_u_matrix(basis, U)``:
      ≈ 0 when U is divergence-free (Lemma 4). ``max_real_eig``: the largest real
      part of C's eigenvalues relative to its spectral radius (≤ 0 for exact skew).
    * With B = ``lie_bracket_matrix(basis, U)`` and a = ``basis.coefficients(U)``:
      ``bracket_residual`` = ‖B a‖ / (σ_max ‖a‖) (0 when a is a singular vector of
      value 0), ``sigma_min_rel`` = σ_min / σ_max, ``alignment_min`` = |⟨v_min, â⟩|
      for the right singular vector v_min of σ_min, and — because a Killing field
      commutes with a whole family (f(x) U + g(x) ∇x on the sphere) — ``n_null``, the
      number of singular values below ``null_rtol`` σ_max, and ``alignment_null``,
      the norm of the projection of â on their right singular vectors (1 = a lies
      in the near-null space).
    """
    _check_basis(basis)
    U = basis.mesh.check_face_field(U, "U")
    C = nabla_u_matrix(basis, U)
    ev = np.linalg.eigvals(C)
    B = lie_bracket_matrix(basis, U)
    a = basis.coefficients(U)
    ahat = a / np.linalg.norm(a)
    _, s, Vt = np.linalg.svd(B)
    null = s < null_rtol * s[0]
    return pd.DataFrame([{
        "n_d": basis.size, "n_scalar": 0 if basis.n_scalar is None else int(basis.n_scalar),
        "skew_defect": float(np.linalg.norm(C + C.T) / np.linalg.norm(C)),
        "max_real_eig": float(ev.real.max() / np.abs(ev).max()),
        "bracket_residual": float(np.linalg.norm(B @ a) / (s[0] * np.linalg.norm(a))),
        "sigma_min_rel": float(s[-1] / s[0]),
        "alignment_min": float(abs(Vt[-1] @ ahat)),
        "n_null": int(null.sum()),
        "alignment_null": float(np.linalg.norm(Vt[null] @ ahat)),
    }])


# --------------------------------------------------------------------------- Figure 7
def principal_axis(mesh: Mesh) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``(centroid (3,), unit axis (3,))``: the vertices' mean and the direction of
    their largest variance (the long axis of a scan)."""
    v = mesh.vertices
    c = v.mean(axis=0)
    _, vec = np.linalg.eigh(np.cov((v - c).T))
    return c, vec[:, -1]


def _unit_rms(mesh: Mesh, X: NDArray) -> NDArray[np.float64]:
    return X / np.sqrt(np.sum(mesh.face_areas * np.einsum("ij,ij->i", X, X)) / mesh.total_area)


def projected_rotation_field(mesh: Mesh, axis: Sequence[float] | None = None,
                             center: Sequence[float] | None = None) -> NDArray[np.float64]:
    """The rotation field ``(x - c) × axis`` at the barycenters projected onto the faces,
    scaled to unit RMS norm (default axis and center: :func:`principal_axis`). Not
    divergence-free on a general surface; its discrete flow lines merge at sinks.
    (m, 3)."""
    c0, a0 = principal_axis(mesh)
    c = c0 if center is None else np.asarray(center, dtype=np.float64)
    a = a0 if axis is None else np.asarray(axis, dtype=np.float64) / np.linalg.norm(axis)
    return _unit_rms(mesh, mesh.project_to_faces(np.cross(mesh.barycenters - c, a)))


def cogradient_field(mesh: Mesh, axis: Sequence[float] | None = None) -> NDArray[np.float64]:
    """``J ∇φ`` for the piecewise-linear height ``φ = ⟨x, axis⟩`` (default axis:
    :func:`principal_axis`): divergence-free, its flow lines are the level sets of
    φ (they never merge). Unit RMS norm, (m, 3)."""
    from .dec import barycentric_gradients

    a = principal_axis(mesh)[1] if axis is None else np.asarray(axis, dtype=np.float64)
    phi = mesh.vertices @ a
    grad = np.einsum("fk,fkc->fc", phi[mesh.faces], barycentric_gradients(mesh))
    return _unit_rms(mesh, np.cross(mesh.face_normals, grad))


def irregular_sphere(level: int = 4, scale: float = 1.3, iterations: int = 3) -> Mesh:
    """An irregular unit sphere: :func:`covder.shapes.remeshed` of the icosphere of
    ``level`` at ``scale`` times its mean edge length with few ``iterations`` (so the
    remeshing does not settle into a regular pattern), vertices pushed back onto the
    unit sphere so the exact transport applies. At the defaults: 2,860 faces, edge
    lengths' coefficient of variation 0.14, 80 obtuse corners (barycentric dual)."""
    from .shapes import icosphere, remeshed

    s = icosphere(level)
    m = remeshed(s, scale * s.mean_edge_length, iterations)
    v = m.vertices / np.linalg.norm(m.vertices, axis=1, keepdims=True)
    return Mesh(v, m.faces)


def transport_smoothness_experiment(
    basis: VectorBasis,
    U: NDArray[np.float64],
    t: float = 2 * np.pi,
    *,
    method: str = "expm",
    reference: NDArray[np.float64] | None = None,
    threshold: float = DEFAULT_NORM_THRESHOLD,
    n_lines: int = 150,
) -> tuple[pd.DataFrame, dict[str, NDArray]]:
    """Figure 7: ``Γ̃_{U,t}(U)`` on an irregular mesh and its smoothness.

    One row: ``faces, n_d, n_scalar, t``; :func:`face_variation` (intrinsic) of
    ``U``, of its projection ``U_proj`` on the basis, of the ``result``, and of the
    roughest field in the span (``basis_last``: the last basis field) as
    ``variation_*``; the ambient variations ``variation_U_ambient`` and
    ``variation_result_ambient``; ``norm_ratio`` (‖Γ̃U‖ / ‖U‖; not 1 when U is not
    divergence-free: the flow compresses area), ``skew_defect`` (‖C + Cᵀ‖ / ‖C‖),
    ``time`` (s). With an exact ``reference`` (m, 3) also ``variation_reference``
    and ``angle_error`` (area-weighted mean over faces with ``|U| > threshold ·
    max |U|``). Arrays: ``vertices, faces, U, result`` (and ``reference``), and
    ``n_lines`` flow lines of U and of the result, ``lines_U``, ``lines_result``
    (NaN-joined, with ``*_faces``). The row's ``sinks_U`` counts how many of U's
    ``half_lines`` (forward and backward from each seed) end in a sink: merging
    flow lines.
    """
    _check_basis(basis)
    mesh = basis.mesh
    U = mesh.check_face_field(U, "U")
    t = _check_time(t)
    t0 = time.perf_counter()
    C = nabla_u_matrix(basis, U)
    result = mesh.project_to_faces(
        basis.field(transport_coefficients(C, basis.coefficients(U), t, method)))
    elapsed = time.perf_counter() - t0
    row = {
        "faces": mesh.n_faces, "n_d": basis.size,
        "n_scalar": 0 if basis.n_scalar is None else int(basis.n_scalar), "t": t,
        "variation_U": face_variation(mesh, U),
        "variation_U_proj": face_variation(mesh, basis.project(U)),
        "variation_result": face_variation(mesh, result),
        "variation_basis_last": face_variation(mesh, basis.fields[-1]),
        "variation_U_ambient": face_variation(mesh, U, intrinsic=False),
        "variation_result_ambient": face_variation(mesh, result, intrinsic=False),
        "norm_ratio": _l2(mesh, result) / _l2(mesh, U),
        "skew_defect": float(np.linalg.norm(C + C.T) / np.linalg.norm(C)),
        "time": elapsed,
    }
    arrays = {"vertices": mesh.vertices, "faces": mesh.faces, "U": U, "result": result}
    if reference is not None:
        reference = mesh.check_face_field(reference, "reference")
        nU = np.linalg.norm(U, axis=1)
        mask = nU > threshold * nU.max()
        row["variation_reference"] = face_variation(mesh, reference)
        row["angle_error"] = _masked_mean(mesh, angle_between(result, reference), mask)
        arrays["reference"] = reference
    seeds = seed_faces(mesh, n_lines, 0)
    sinks = sum(r == "sink" for d in (1.0, -1.0)
                for r in trace(mesh, U, seeds, None, 300, direction=d).stops)
    row["sinks_U"] = int(sinks)
    row["half_lines"] = 2 * len(seeds)
    for key, X in (("lines_U", U), ("lines_result", result)):
        arrays[key], arrays[key + "_faces"] = trace_both_ways(mesh, X, seeds, None, 300)
    return pd.DataFrame([row]), arrays
