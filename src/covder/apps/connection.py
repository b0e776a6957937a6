"""The connection (Bochner) Laplacian ∇*∇ from the discrete ∇ (beyond the paper, issue 7).

In a :class:`~covder.basis.VectorBasis` Ψ_1..Ψ_k (orthonormal: ``∫⟨Ψ_i, Ψ_j⟩ = δ_ij``)
the connection Laplacian is the k × k matrix of its energy form,

    L_ij = ∫ ⟨∇̃Ψ_i, ∇̃Ψ_j⟩       (∫⟨∇*∇V, V⟩ = ∫‖∇V‖² = aᵀ L a for V = Σ a_i Ψ_i),

with ∇̃ the paper's covariant derivative (eq. 10) in its reduced form (Section 5.1).
This is exactly the pointwise Dirichlet form that :func:`covder.design.energy_matrices`
already assembles for field design (the Frobenius norm of the 2 × 2 matrix
``⟨∇̃_{e_a} V, e_b⟩`` per face, area-weighted; frame-independent), so it is reused, not
re-derived: its normalisation is per unit ``∫|V|²``, so the eigenvalues of L are the
generalised Rayleigh quotients ``∫‖∇V‖² / ∫|V|²`` (1 / length²), directly comparable
with a vertex-based connection Laplacian's generalised eigenvalues ``K x = λ M x``.

On the unit sphere ∇*∇ = Δ_Hodge - K (Bochner–Weitzenböck, K = 1) and the Hodge
eigenvalues are ℓ(ℓ + 1) with multiplicity 2(2ℓ + 1), so the spectrum is ℓ(ℓ + 1) - 1:
6 × 1, 10 × 5, 14 × 11, ... (:func:`sphere_connection_spectrum`). Measured at level 5
(20,480 faces) with N_D = 300, N_f = 200: 0.9997-1.0002 / 4.9964-4.9979 /
10.981-10.985 with exactly these multiplicities.

Heat flow ``∂_t V = -∇*∇ V`` smooths a field: :func:`smooth_field` projects on the
basis, multiplies the coefficients by ``expm(-t L)`` (or one implicit Euler step
``(I + t L)⁻¹``) and maps back to faces.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla
from numpy.typing import NDArray

from covder.core.checks import removed_keywords
from covder.reduced.basis import VectorBasis, check_vector_basis
from covder.reduced.energies import ENERGY_REMOVED, design_energies

__all__ = [
    "connection_laplacian",
    "connection_spectrum",
    "smooth_field",
    "SMOOTHING_METHODS",
]

SMOOTHING_METHODS = ("expm", "implicit")


@removed_keywords(energy=ENERGY_REMOVED)
def connection_laplacian(basis: VectorBasis) -> NDArray[np.float64]:
    """The connection Laplacian ∇*∇ in ``basis``: (k, k) symmetric PSD, ``L_ij = ∫⟨∇̃Ψ_i, ∇̃Ψ_j⟩``.

    The Dirichlet/Bochner energy form of the reduced covariant derivative (eq. 10
    with Section 5.1's Π and the basis's own gradient; k = N_D). Units 1 / length²
    (the basis is L²-orthonormal, so the eigenvalues are ∫‖∇V‖² / ``∫|V|²``).

    It is the Dirichlet form of :func:`covder.design.design_energies` (see this
    module's docstring), which follows the basis's construction: the Weitzenböck form
    of a P1 basis (with the boundary's turning angles) for a tangential basis on an
    open mesh (the pointwise Jacobian's Neumann-projected components converge slowly
    at the boundary), the pointwise Jacobian form otherwise; the other form is
    ``design.bochner_energy_matrices(basis).dirichlet`` /
    ``design.energy_matrices(basis).dirichlet``.

    Parameters
    ----------
    basis : VectorBasis
        k orthonormal fields.

    Returns
    -------
    (k, k) float64
        Symmetric positive semi-definite.

    Raises
    ------
    ValueError
        For something other than a VectorBasis, and (from
        :func:`covder.design.check_sizes`) when N_D ≥ 3 (N_f - 1), which guarantees
        spurious zero-energy fields.
    TypeError
        For the removed keyword ``energy=``.

    Examples
    --------
    On the unit sphere the smallest eigenvalue of ∇*∇ is 1, six times (the
    Killing and the conformal Killing fields):

    >>> import numpy as np
    >>> import covder
    >>> basis = covder.VectorBasis(covder.shapes.icosphere(2), 6, n_scalar=20)
    >>> L = covder.connection_laplacian(basis)
    >>> L.shape, bool(np.allclose(L, L.T))
    ((6, 6), True)
    >>> np.round(np.linalg.eigvalsh(L), 1)
    array([1., 1., 1., 1., 1., 1.])
    """

    return design_energies(check_vector_basis(basis)).dirichlet


def connection_spectrum(
    basis: VectorBasis, count: int | None = None, L: NDArray[np.float64] | None = None
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The ``count`` smallest eigenpairs of :func:`connection_laplacian`.

    Parameters
    ----------
    basis : VectorBasis
        k orthonormal fields.
    count : int, optional
        How many pairs, 1..k (default all k).
    L : (k, k) float64, optional
        A connection Laplacian already assembled, to reuse.

    Returns
    -------
    eigenvalues : (count,) float64
        Ascending; units 1 / length².
    vectors : (k, count) float64
        Orthonormal coefficient vectors, each with its largest-magnitude entry
        positive (for determinism); ``basis.field(vectors[:, i])`` is the i-th
        eigenfield.

    Raises
    ------
    ValueError
        When ``count`` is outside 1..k.

    Examples
    --------
    >>> import numpy as np
    >>> import covder
    >>> basis = covder.VectorBasis(covder.shapes.icosphere(2), 6, n_scalar=20)
    >>> w, X = covder.connection.connection_spectrum(basis, 3)
    >>> np.round(w, 1), X.shape
    (array([1., 1., 1.]), (6, 3))
    >>> bool(np.allclose(X.T @ X, np.eye(3)))
    True
    """
    L = connection_laplacian(basis) if L is None else np.asarray(L, dtype=np.float64)
    k = L.shape[0]
    count = k if count is None else int(count)
    if not 1 <= count <= k:
        raise ValueError(f"count must be in 1..{k}; got {count}")
    w, X = sla.eigh(L, subset_by_index=(0, count - 1))
    X = X * np.where(X[np.argmax(np.abs(X), axis=0), np.arange(count)] < 0, -1.0, 1.0)
    return w, X


def smooth_field(
    basis: VectorBasis, V: NDArray[np.float64], t: float, *, method: str = "expm",
    L: NDArray[np.float64] | None = None,
) -> NDArray[np.float64]:
    """Heat-flow smoothing ``∂_t V = -∇*∇ V`` of a tangent face field for time ``t``.

    The field is projected on the basis (``a = ∫⟨V, Ψ_i⟩``; what lies outside the span
    is dropped — itself a low-pass filter), its coefficients multiplied by
    ``expm(-t L)`` (``method="expm"``, exact flow in the basis) or ``(I + t L)⁻¹``
    (``"implicit"``, one backward Euler step, unconditionally stable), and mapped back.
    L follows the basis's construction (:func:`connection_laplacian`).

    Parameters
    ----------
    basis : VectorBasis
        k orthonormal fields.
    V : (m, 3) float64
        A face field tangent to ``basis.mesh``.
    t : float
        Time (length²), ≥ 0; t = 0 returns the projection.
    method : {"expm", "implicit"}
        The exact exponential or one implicit Euler step.
    L : (k, k) float64, optional
        A precomputed :func:`connection_laplacian`.

    Returns
    -------
    (m, 3) float64
        The smoothed tangent face field, same units as V.

    Raises
    ------
    ValueError
        For a negative or non-finite ``t``, an unknown ``method``, an ``L`` of the
        wrong shape, or a V that is not a tangent face field.

    Examples
    --------
    The six fields of eigenvalue 1 decay by ``exp(-t)``:

    >>> import numpy as np
    >>> import covder
    >>> basis = covder.VectorBasis(covder.shapes.icosphere(2), 6, n_scalar=20)
    >>> V = basis.field(np.ones(6))
    >>> S = covder.smooth_field(basis, V, 0.5)
    >>> S.shape
    (320, 3)
    >>> round(float(np.linalg.norm(S) / np.linalg.norm(V)), 2)
    0.61
    """
    basis = check_vector_basis(basis)
    t = float(t)
    if not (np.isfinite(t) and t >= 0):
        raise ValueError(f"t must be a finite non-negative time; got {t}")
    if method not in SMOOTHING_METHODS:
        raise ValueError(f"method must be one of {', '.join(SMOOTHING_METHODS)}; got {method!r}")
    a = basis.coefficients(V)  # checks shape and tangency
    L = connection_laplacian(basis) if L is None else np.asarray(L, dtype=np.float64)
    if L.shape != (basis.size, basis.size):
        raise ValueError(f"L must be ({basis.size}, {basis.size}); got {L.shape}")
    if method == "expm":
        # L is symmetric: exp(-tL) through its eigendecomposition (stable, no Padé)
        w, X = np.linalg.eigh(L)
        b = X @ (np.exp(-t * w) * (X.T @ a))
    else:
        b = np.linalg.solve(np.eye(basis.size) + t * L, a)
    return basis.field(b)


