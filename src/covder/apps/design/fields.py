"""Smoothest, Killing and as-gradient fields, and constant-norm fields (Sections 4.2 and 5.2;
Figures 5, 9, 11 and 12): eigenvectors of the design energies of
:mod:`covder.reduced.energies` in a VectorBasis.

Spurious zero modes
-------------------
The energies see V only through the projections Π v_c. When N_D is too large for
N_f the map from the N_D coefficients to the 3 (N_f - 1) non-constant component
coefficients has a kernel: fields whose components all project to constants have
zero energy. :func:`check_sizes` refuses N_D ≥ 3 (N_f - 1). The kernel appears even
earlier in practice (tangency constrains the components: measured at N_D = 146 for
N_f = 50, N_D = 56 for N_f = 20 on the sphere), and before that fields whose
components are only partly resolved get too small an energy; so every solver also
checks the *represented fraction* ``ρ = ∫|Π V|² / ∫|V|²`` of each returned field and
raises when it is below ``min_represented`` (default :data:`MIN_REPRESENTED` = 0.8).
Measured ρ of genuine minimisers: ≥ 0.9999 on the sphere and ellipsoids, 0.998 on the
torus, 0.98–0.99 on the Oloid (its creases), 0.87–0.97 on pymeshlab's rough cow scan
with N_f = 300–1000 (there Π also filters the face-normal jitter, and the energies
grow with N_f); spurious modes: 0–0.55 (the cow with N_f ≤ 200 gives 0.05–0.38).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
from numpy.typing import NDArray

from covder.core.checks import removed_keywords
from covder.core.mesh import Mesh
from covder.reduced.basis import VectorBasis
from covder.reduced.eigensolver import canonical_rotation, cluster_ranges
from covder.reduced.energies import ENERGY_REMOVED, EnergyMatrices, design_energies

__all__ = [
    "smoothest_fields",
    "killing_fields",
    "as_gradient_fields",
    "boundary_alignment_matrix",
    "ConstantNormField",
    "constant_norm_fields",
    "norm_deviation",
    "MIN_REPRESENTED",
]

log = logging.getLogger(__name__)

#: default lower bound on the represented fraction ∫|ΠV|² / ∫|V|² of a returned field
MIN_REPRESENTED = 0.8




# =========================================================================== solvers
def _negative_floor(basis: VectorBasis) -> float:
    """The most negative energy accepted as O(h²) consistency error of the Bochner form:
    5 % of λ_1 of the round sphere of the same area (4π / area); a spurious mesh-scale
    mode lies far below."""
    return -0.05 * 4.0 * np.pi / basis.mesh.total_area


#: seed of the coefficient-space probes that pick a canonical basis of a degenerate
#: eigenspace (:func:`_lowest`)
CLUSTER_PROBE_SEED = 20150101


def _lowest(Q: NDArray[np.float64], count: int, represented: NDArray[np.float64],
            min_represented: float, what: str, floor: float = -np.inf
            ) -> tuple[NDArray, NDArray]:
    k = Q.shape[0]
    if not 1 <= int(count) <= k:
        raise ValueError(f"count must be in 1..{k} (the basis size); got {count}")
    w, A = _complete_clusters(Q, int(count))
    # an energy below zero is a discretisation mode (possible with the Bochner form)
    neg = np.flatnonzero(w < floor)
    if neg.size:
        i = int(neg[0])
        raise ValueError(
            f"{what}: minimiser {i} has negative energy {w[i]:.4g}: a spurious mesh-scale "
            f"mode; use fewer fields (N_D) or the pointwise energy")
    rho = np.einsum("ki,kl,li->i", A, represented, A)
    bad = np.flatnonzero(rho < min_represented)
    if bad.size:
        i = int(bad[0])
        raise ValueError(
            f"{what}: minimiser {i} (energy {w[i]:.4g}) has only {rho[i]:.3f} of its L2 "
            f"mass represented by the scalar basis (need >= {min_represented}): a spurious "
            f"low-energy mode; use more scalar functions (N_f), fewer fields (N_D), or "
            f"energies=bochner_energy_matrices(basis) with a P1 basis (no scalar basis)")
    # deterministic signs: the largest-magnitude coefficient positive
    idx = np.argmax(np.abs(A), axis=0)
    A = A * np.sign(A[idx, np.arange(A.shape[1])])
    return w, A


def _complete_clusters(Q: NDArray[np.float64], count: int) -> tuple[NDArray, NDArray]:
    """The ``count`` lowest eigenpairs of the symmetric Q, every degenerate eigenspace
    among them in a canonical basis (the eigensolver's rule,
    :func:`~covder.reduced.eigensolver.canonical_rotation`, on seeded coefficient
    probes): a symmetric sphere's triple eigenvalues give the same fields whatever
    rotation ``eigh`` returns, so round-off in the energies does not turn them. The
    eigenpairs are computed past ``count`` until the cluster at the cut is complete."""
    k = Q.shape[0]
    m = min(k, count + 8)
    while True:
        w, A = sla.eigh(Q, subset_by_index=[0, m - 1])
        last = cluster_ranges(w)[-1]
        if m == k or last[0] >= count:  # the cut's cluster ends inside the computed set
            break
        m = min(k, 2 * m)
    ranges = cluster_ranges(w)
    size = max(j - i for i, j in ranges)
    if size > 1:
        probes = np.random.default_rng(CLUSTER_PROBE_SEED).normal(size=(size, k)).T
        A = A @ canonical_rotation(w, A.T @ probes)
    return w[:count], A[:, :count]


def energies_of(basis: VectorBasis, energies: EnergyMatrices | None) -> EnergyMatrices:
    """``energies`` checked against ``basis``, or the basis's own design energies when None.

    Parameters
    ----------
    basis : VectorBasis
        k fields.
    energies : EnergyMatrices or None
        Prebuilt forms (checked to be of size k), or None for
        :func:`~covder.design.design_energies` (which follows the basis's
        construction).

    Returns
    -------
    EnergyMatrices

    Raises
    ------
    ValueError
        When ``energies`` are for another number of fields.

    Examples
    --------
    >>> import numpy as np
    >>> import covder
    >>> basis = covder.VectorBasis(covder.shapes.icosphere(2), 8, n_scalar=20)
    >>> covder.design.energies_of(basis, None).size
    8
    """
    if energies is not None:
        if energies.size != basis.size:
            raise ValueError(f"energies are for {energies.size} fields, basis has {basis.size}")
        return energies
    return design_energies(basis)


def _fields(basis: VectorBasis, A: NDArray[np.float64]) -> NDArray[np.float64]:
    # one field at a time (basis.field): with frame storage basis.fields would form
    # the whole (k, F, 3) ambient array
    return np.stack([basis.field(A[:, i]) for i in range(A.shape[1])])


def boundary_alignment_matrix(basis: VectorBasis) -> NDArray[np.float64]:
    """The boundary term ``B_ij = Σ_e |e| ⟨Ψ_i, ν_e⟩⟨Ψ_j, ν_e⟩`` over an open mesh's boundary edges.

    ν_e is the in-plane unit normal of e in its face, Ψ the fields in that face:
    ``aᵀ B a = ∮ ⟨V, ν⟩² ds``, the squared normal component of ``V = Σ a_i Ψ_i``
    along the boundary. The ``alignment`` weight of the design solvers adds it to
    their energy, turning the fields along the boundary (the tangential basis's
    gradients satisfy V·ν = 0 only weakly).

    Parameters
    ----------
    basis : VectorBasis
        k fields on an open mesh.

    Returns
    -------
    (k, k) float64
        Symmetric PSD; units 1 / length for an L²-unit field.

    Raises
    ------
    ValueError
        When the mesh has no boundary.

    Examples
    --------
    >>> import numpy as np
    >>> import covder
    >>> basis = covder.VectorBasis(covder.shapes.hemisphere(2), 8, n_scalar=20)
    >>> B = covder.design.boundary_alignment_matrix(basis)
    >>> B.shape, bool(np.allclose(B, B.T)), bool(np.linalg.eigvalsh(B).min() > -1e-12)
    ((8, 8), True, True)
    """
    mesh = basis.mesh
    if not mesh.boundary_edges.size:
        raise ValueError("boundary alignment needs an open mesh (this one has no boundary)")
    f, nu = mesh.boundary_edge_normals()
    P = np.einsum("kec,ec->ke", basis.fields[:, f], nu)  # (k, boundary edges)
    B = (P * mesh.edge_lengths[mesh.boundary_edges]) @ P.T
    return 0.5 * (B + B.T)


def _aligned(Q: NDArray[np.float64], basis: VectorBasis, alignment: float
             ) -> NDArray[np.float64]:
    if not alignment >= 0:
        raise ValueError(f"alignment must be >= 0; got {alignment}")
    return Q + alignment * boundary_alignment_matrix(basis) if alignment else Q


@removed_keywords(energy=ENERGY_REMOVED)
def smoothest_fields(
    basis: VectorBasis, count: int = 1, *,
    energies: EnergyMatrices | None = None, min_represented: float = MIN_REPRESENTED,
    alignment: float = 0.0,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The ``count`` smoothest fields: minimisers of ``∫‖∇V‖² / ∫|V|²`` over the span.

    The energies default to the basis's own (:func:`covder.design.design_energies`),
    which follow its construction.

    Parameters
    ----------
    basis : VectorBasis
        With a scalar basis for the reduced Jacobian, or full resolution.
    count : int
        How many fields, 1..k.
    energies : EnergyMatrices, optional
        The energy forms (default: the basis's own, :func:`design_energies`: the Bochner
        form for a tangential P1 basis of an open mesh, the pointwise Jacobian
        otherwise; pass ``bochner_energy_matrices(basis)`` or ``energy_matrices(basis)``
        for the other, a prebuilt one to skip the assembly).
    min_represented : float
        Refuse minimisers whose represented fraction ``∫|ΠV|² / ∫|V|²`` is lower.
    alignment : float >= 0
        On an open mesh, the weight (length) of ``∮⟨V, ν⟩² ds`` added to the energy
        (:func:`boundary_alignment_matrix`): fields turned along the boundary.

    Returns
    -------
    fields : (count, m, 3) float64
        Each with ``∫|V|² = 1``; signs fixed (the largest coefficient positive).
    energies : (count,) float64
        Nondecreasing, units 1 / length². On the unit sphere the analytic values
        are 1 (six-fold: three Killing fields and three gradients of linear
        functions) and then 5.

    Raises
    ------
    ValueError
        On spurious modes (:func:`check_sizes`, ``min_represented``), a negative
        minimiser of the Bochner form, ``count`` outside 1..k, or a negative
        ``alignment``.
    TypeError
        For the removed keyword ``energy=``.

    Examples
    --------
    >>> import numpy as np
    >>> import covder
    >>> basis = covder.VectorBasis(covder.shapes.icosphere(2), 8, n_scalar=20)
    >>> fields, energies = covder.design.smoothest_fields(basis, 6)
    >>> fields.shape, np.round(energies, 1)
    ((6, 320, 3), array([1., 1., 1., 1., 1., 1.]))
    """
    E = energies_of(basis, energies)
    w, A = _lowest(_aligned(E.dirichlet, basis, alignment), count, E.represented,
                   min_represented, "smoothest_fields", _negative_floor(basis))
    return _fields(basis, A), w


@removed_keywords(energy=ENERGY_REMOVED)
def killing_fields(
    basis: VectorBasis, count: int = 1, *,
    energies: EnergyMatrices | None = None, min_represented: float = MIN_REPRESENTED,
    alignment: float = 0.0,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """As-Killing-as-possible fields (Figure 5): minimisers of ``∫‖∇V + (∇V)ᵀ‖² / ∫|V|²``.

    An exact Killing field scores 0; on the unit sphere three do, and the next value
    is 4 (the gradients of linear functions). The energies default to the basis's own
    (:func:`covder.design.design_energies`), which follow its construction.

    Parameters
    ----------
    basis : VectorBasis
        As :func:`smoothest_fields`.
    count : int
        How many fields, 1..k.
    energies : EnergyMatrices, optional
        As in :func:`smoothest_fields`.
    min_represented : float
        As in :func:`smoothest_fields`.
    alignment : float >= 0
        As in :func:`smoothest_fields`.

    Returns
    -------
    fields : (count, m, 3) float64
        Each with ``∫|V|² = 1``.
    energies : (count,) float64
        Nondecreasing, units 1 / length².

    Raises
    ------
    ValueError
        As :func:`smoothest_fields`.
    TypeError
        For the removed keyword ``energy=``.

    Examples
    --------
    The three rotations of the sphere, then a gradient:

    >>> import numpy as np
    >>> import covder
    >>> basis = covder.VectorBasis(covder.shapes.icosphere(2), 8, n_scalar=20)
    >>> fields, energies = covder.design.killing_fields(basis, 4)
    >>> np.round(energies, 1) + 0.0
    array([0. , 0. , 0. , 3.9])
    """
    E = energies_of(basis, energies)
    w, A = _lowest(_aligned(E.killing, basis, alignment), count, E.represented,
                   min_represented, "killing_fields", _negative_floor(basis))
    return _fields(basis, A), w


@removed_keywords(energy=ENERGY_REMOVED)
def as_gradient_fields(
    basis: VectorBasis, count: int = 1, *, smoothness: float = 1e-2,
    symmetry: NDArray[np.float64] | None = None, symmetry_weight: float = 0.0,
    energies: EnergyMatrices | None = None,
    min_represented: float = MIN_REPRESENTED, alignment: float = 0.0,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """As-gradient-as-possible fields (Figures 9 and 10).

    Minimisers of

    ``(∫‖∇V - (∇V)ᵀ‖² + smoothness · ∫‖∇V‖² + symmetry_weight · ∫|V - S V|²) / ∫|V|²``.

    ``∫‖∇V - ∇Vᵀ‖² = 2 ∫ curl² V`` vanishes on *every* gradient field, so alone it
    selects nothing (in the paper the choice is left to the discretisation error);
    the small ``smoothness`` term picks the smoothest near-gradient fields
    (``smoothness → 0``: the gradient ∇f minimising ``∫‖∇∇f‖² / ∫|∇f|²``), which on a
    developable surface are nearly geodesic. The energies default to the basis's own
    (:func:`covder.design.design_energies`), which follow its construction.

    Parameters
    ----------
    basis : VectorBasis
        As :func:`smoothest_fields`.
    count : int
        How many fields, 1..k.
    smoothness : float >= 0
        The Dirichlet tie-breaker weight (dimensionless).
    symmetry : (k, k) float64, optional
        The form of :func:`symmetry_matrix` (units: none, so ``symmetry_weight`` is
        in 1 / length²).
    symmetry_weight : float >= 0
        Its weight; non-zero needs ``symmetry``.
    energies : EnergyMatrices, optional
        As in :func:`smoothest_fields`.
    min_represented : float
        As in :func:`smoothest_fields`.
    alignment : float >= 0
        As in :func:`smoothest_fields`.

    Returns
    -------
    fields : (count, m, 3) float64
        Each with ``∫|V|² = 1``.
    values : (count,) float64
        The minimised objective's values (1 / length²).

    Raises
    ------
    ValueError
        For negative weights, a ``symmetry`` of the wrong shape, a
        ``symmetry_weight`` without ``symmetry``, and as :func:`smoothest_fields`.
    TypeError
        For the removed keyword ``energy=``.

    Examples
    --------
    The gradients of the linear functions score ``smoothness`` times their Dirichlet
    energy 1:

    >>> import numpy as np
    >>> import covder
    >>> basis = covder.VectorBasis(covder.shapes.icosphere(2), 8, n_scalar=20)
    >>> fields, values = covder.design.as_gradient_fields(basis, 3, smoothness=1e-2)
    >>> fields.shape, np.round(values, 2)
    ((3, 320, 3), array([0.01, 0.01, 0.01]))
    """
    E = energies_of(basis, energies)
    if not smoothness >= 0 or not symmetry_weight >= 0:
        raise ValueError(f"smoothness and symmetry_weight must be >= 0; got {smoothness}, "
                         f"{symmetry_weight}")
    Q = E.antisymmetric + smoothness * E.dirichlet
    if symmetry is not None:
        if symmetry.shape != Q.shape:
            raise ValueError(f"symmetry must be ({basis.size}, {basis.size}); got "
                             f"{symmetry.shape}")
        Q = Q + symmetry_weight * symmetry
    elif symmetry_weight:
        raise ValueError("symmetry_weight needs a symmetry matrix")
    Q = _aligned(Q, basis, alignment)
    w, A = _lowest(Q, count, E.represented, min_represented, "as_gradient_fields",
                   _negative_floor(basis))
    return _fields(basis, A), w


def norm_deviation(mesh: Mesh, V: NDArray[np.float64]) -> float:
    """Relative spread of the norm of a face field.

    The area-weighted standard deviation of ``|V|`` over the faces divided by its
    area-weighted mean (0 for a constant-norm field).

    Parameters
    ----------
    mesh : Mesh
        The surface.
    V : (m, 3) float64
        A face field.

    Returns
    -------
    float
        Dimensionless.

    Examples
    --------
    >>> import numpy as np
    >>> import covder
    >>> mesh = covder.shapes.icosphere(2)
    >>> U = mesh.project_to_faces(np.cross(mesh.barycenters, [0.0, 0.0, 1.0]))
    >>> round(covder.design.norm_deviation(mesh, U), 2)
    0.28
    >>> covder.design.norm_deviation(mesh, 2.0 * mesh.face_normals)
    0.0
    """
    a = mesh.face_areas
    n = np.linalg.norm(V, axis=1)
    mean = float(np.sum(a * n) / mesh.total_area)
    return float(np.sqrt(np.sum(a * (n - mean) ** 2) / mesh.total_area)) / mean


@dataclass(frozen=True)
class ConstantNormField:
    """The result of :func:`constant_norm_fields`.

    Parameters
    ----------
    field : (m, 3) float64
        ``V = Σ a_i Ψ_i`` scaled to ``∫|V|² = 1``.
    coefficients : (k,) float64
        Its coefficients.
    objective : (iterations + 1,) float64
        The alternating objective ``G(a, U)`` after each half-step pair
        (non-increasing; 1 / length² at the target norm).
    antisymmetric : float
        ``∫‖∇V - ∇Vᵀ‖² / ∫|V|²`` of the result (1 / length²).
    dirichlet : float
        ``∫‖∇V‖² / ∫|V|²`` of the result (1 / length²).
    norm_deviation : float
        Its :func:`norm_deviation`.
    iterations : int
        The linear solves done.
    converged : bool
        Whether the step criterion was met within ``max_iterations``.

    Examples
    --------
    >>> import numpy as np
    >>> import covder
    >>> basis = covder.VectorBasis(covder.shapes.icosphere(2), 8, n_scalar=20)
    >>> result = covder.design.constant_norm_fields(basis, tol=1e-4)
    >>> type(result).__name__, result.field.shape, result.coefficients.shape
    ('ConstantNormField', (320, 3), (8,))
    """

    field: NDArray[np.float64]
    coefficients: NDArray[np.float64]
    objective: NDArray[np.float64]
    antisymmetric: float
    dirichlet: float
    norm_deviation: float
    iterations: int
    converged: bool


@removed_keywords(energy=ENERGY_REMOVED)
def constant_norm_fields(
    basis: VectorBasis, *, smoothness: float = 1e-2, norm_weight: float = 1.0,
    start: NDArray[np.float64] | None = None, energies: EnergyMatrices | None = None,
    tol: float = 1e-6, max_iterations: int = 2000,
    min_represented: float = MIN_REPRESENTED,
) -> ConstantNormField:
    """An as-gradient field of (nearly) constant norm, by alternating minimisation.

    An approximate geodesic vector field in the sense of Pottmann et al. [2010]
    (Section 4.2: ∇V symmetric *and* ``|V|`` constant), in the reduced basis.

    With ``V(a) = Σ a_i Ψ_i`` (orthonormal basis, so ``∫|V|² = aᵀa``), the as-gradient
    form ``Q = antisymmetric + smoothness · dirichlet`` of :func:`as_gradient_fields`
    and the target norm ``c = area^(-1/2)`` (a unit-norm field then has ``∫|V|² = 1``),
    minimise over the coefficients a and a face field U of norm c on every face

        G(a, U) = aᵀ Q a + μ ∫ ``|V(a) - U|²``,        μ = ``norm_weight`` (1 / length²),

    i.e. the as-gradient energy plus μ times the squared L² distance of V to the
    constant-norm fields. The iteration alternates the two exact block minimisers,
    so G never increases:

    1. ``U_k = c V(a_k) / |V(a_k)|`` face by face (the nearest constant-norm field;
       a face with V = 0 gets U = 0);
    2. ``a_{k+1} = μ (Q + μ I)⁻¹ b_k`` with ``b_k = ∫⟨Ψ_i, U_k⟩`` (the projection of U_k
       back into the basis; ``Q + μ I`` is factored once).

    It stops when ``‖a_{k+1} - a_k‖ ≤ tol ‖a_{k+1}‖`` or after ``max_iterations``
    solves (then ``converged`` is False and a warning is logged). The flow lines of V
    depend only on its direction; the norm term selects, among near-gradient fields,
    the ones whose norm varies least, which on a developable surface is what keeps
    their flow lines straight in the development. In a truncated basis ``|V|`` cannot be
    exactly constant, so μ trades the residual curl against the norm spread.
    The energies default to the basis's own (:func:`covder.design.design_energies`),
    which follow its construction.

    Parameters
    ----------
    basis : VectorBasis
        Reduced or full resolution, as :func:`as_gradient_fields`.
    smoothness : float ≥ 0
        The Dirichlet tie-breaker weight s in Q (dimensionless).
    norm_weight : float > 0
        μ (1 / length²).
    start : (k,) float64, optional
        Starting coefficients; default the plain as-gradient minimiser
        (:func:`as_gradient_fields` with the same ``smoothness``). Deterministic.
    energies : EnergyMatrices, optional
        As :func:`as_gradient_fields`.
    tol : float > 0
        The relative step of the convergence criterion above.
    max_iterations : int ≥ 1
        The most linear solves.
    min_represented : float
        Refuse a result whose represented fraction ``∫|ΠV|² / ∫|V|²`` is lower (a
        spurious mode, see the module docstring).

    Returns
    -------
    ConstantNormField
        The field (m, 3) float64 with ``∫|V|² = 1``, its coefficients, the
        objective's history and the diagnostics.

    Raises
    ------
    ValueError
        For ``smoothness < 0``, ``norm_weight ≤ 0``, ``tol ≤ 0``,
        ``max_iterations < 1``, a bad ``start``, or a spurious result.
    TypeError
        For the removed keyword ``energy=``.

    Examples
    --------
    >>> import numpy as np
    >>> import covder
    >>> basis = covder.VectorBasis(covder.shapes.icosphere(2), 8, n_scalar=20)
    >>> result = covder.design.constant_norm_fields(basis, tol=1e-4)
    >>> result.converged, bool(np.all(np.diff(result.objective) <= 1e-12))
    (True, True)
    >>> bool(result.antisymmetric < 1e-6)
    True
    """
    E = energies_of(basis, energies)
    if not smoothness >= 0 or not norm_weight > 0:
        raise ValueError(f"smoothness must be >= 0 and norm_weight > 0; got {smoothness}, "
                         f"{norm_weight}")
    if not tol > 0 or int(max_iterations) < 1:
        raise ValueError(f"tol must be > 0 and max_iterations >= 1; got {tol}, "
                         f"{max_iterations}")
    k = basis.size
    Q = E.antisymmetric + smoothness * E.dirichlet
    if start is None:
        a = basis.coefficients(as_gradient_fields(basis, 1, smoothness=smoothness,
                                                  energies=E,
                                                  min_represented=min_represented)[0][0])
    else:
        a = np.asarray(start, dtype=np.float64)
        if a.shape != (k,) or not np.all(np.isfinite(a)) or not np.any(a):
            raise ValueError(f"start must be a finite non-zero ({k},) coefficient vector")
    a, V, history, it, converged = _alternate(basis, Q, a / np.linalg.norm(a),
                                              float(norm_weight), tol, int(max_iterations))
    mass = float(a @ a)
    rho = float(a @ E.represented @ a) / mass
    if rho < min_represented:
        raise ValueError(f"constant_norm_fields: only {rho:.3f} of the result's L2 mass is "
                         f"represented by the scalar basis (need >= {min_represented}); use "
                         f"more scalar functions (N_f) or fewer fields (N_D)")
    a_unit = a / np.sqrt(mass)
    return ConstantNormField(
        field=basis.field(a_unit), coefficients=a_unit, objective=np.asarray(history),
        antisymmetric=float(a_unit @ E.antisymmetric @ a_unit),
        dirichlet=float(a_unit @ E.dirichlet @ a_unit),
        norm_deviation=norm_deviation(basis.mesh, V), iterations=it, converged=converged)


def _alternate(basis: VectorBasis, Q: NDArray[np.float64], a: NDArray[np.float64], mu: float,
               tol: float, max_iterations: int
               ) -> tuple[NDArray, NDArray, list[float], int, bool]:
    """The alternating minimisation of :func:`constant_norm_fields` from the unit
    coefficients ``a``: ``(a, V(a), objective history, solves, converged)``."""
    mesh = basis.mesh
    c = 1.0 / np.sqrt(mesh.total_area)
    area = mesh.face_areas[:, None]
    factor = sla.cho_factor(Q + mu * np.eye(basis.size))
    # The iteration runs in the orthonormal face frames, where V(a) = a @ P, |V| and
    # ∫⟨Ψ_i, U⟩ = P_i · (area U) are those of the ambient fields (tangent to the faces)
    # with 2 components instead of 3, each a matrix-vector product: a view of the
    # storage with frame storage, one (k, m, 2) array with ambient storage.
    P = basis.face_frame_coefficients(slice(None)).reshape(basis.size, -1)

    def nearest(a):
        V = (a @ P).reshape(-1, 2)
        n = np.linalg.norm(V, axis=1, keepdims=True)
        return V, np.divide(c * V, n, out=np.zeros_like(V), where=n > 0)

    def objective(a, V, U):
        return float(a @ Q @ a + mu * np.sum(area * (V - U) ** 2))

    V, U = nearest(a)
    history = [objective(a, V, U)]
    converged = False
    it = 0
    while it < max_iterations:
        a_new = sla.cho_solve(factor, mu * (P @ (area * U).ravel()))
        it += 1
        step = np.linalg.norm(a_new - a) / max(np.linalg.norm(a_new), 1e-300)
        a = a_new
        V, U = nearest(a)
        history.append(objective(a, V, U))
        if step <= tol:
            converged = True
            break
    if not converged:
        log.warning("constant_norm_fields: no convergence in %d iterations (last relative "
                    "step %.3g > tol %.3g)", it, step, tol)
    return a, basis.field(a), history, it, converged


