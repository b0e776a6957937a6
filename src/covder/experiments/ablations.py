"""The paper's discretisation where a basis would use another one: the ablations some
experiments compare against, passed explicitly.

The library's operators follow the discretisation their basis records (the docs'
Discretisations page): a P1 basis differentiates its P1 functions exactly, a Hodge basis uses the
paper's face gradient ``∇̃ = ∇ A`` (eq. 9). The functions here apply the paper's
choices regardless of the basis, so an experiment can measure what the P1 one changes.
Nothing in the library calls them.
"""

from __future__ import annotations

import time
from typing import TYPE_CHECKING

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from covder.apps.curvature import ShapeOperator
from covder.apps.fullres import (
    FullResolutionOperator,
    OperatorParts,
    corrected_inverse_mass,
    frame_blocks,
    lumped_inverse_mass,
    p1_advection_matrices,
    skew_part,
    vertex_frames,
)
from covder.core.checks import check_choice, check_mesh
from covder.core.mesh import Mesh
from covder.core.operators import directional_derivative, face_frames, face_gradient
from covder.reduced.basis import ScalarBasis, VectorBasis
from covder.reduced.energies import EnergyMatrices, check_sizes
from covder.reduced.operators import scalar_gradients

if TYPE_CHECKING:  # apps.fluids only for the annotation: the fluid jobs load it anyway
    from covder.apps.fluids import FluidModel

__all__ = ["face_gradient_nabla_u", "operator_energy_matrices", "face_shape_operator",
           "full_resolution_variant", "FULLRES_METHODS", "face_rotated_gradients",
           "spectral_poisson_matrix", "hodge_viscous_form", "hodge_rate_coefficient"]

#: named (discretisation, stabilise, mass) settings of the full-resolution table; the
#: library's :class:`covder.FullResolutionOperator` is "vertex-skew"
FULLRES_METHODS: dict[str, tuple[str, str, str]] = {
    "face-none": ("face", "none", "lumped"),
    "face-skew": ("face", "skew", "lumped"),
    "vertex-none": ("vertex", "none", "corrected"),
    "vertex-skew": ("vertex", "skew", "corrected"),
    "vertex-skew-consistent": ("vertex", "skew", "consistent"),
    "vertex-skew-lumped": ("vertex", "skew", "lumped"),
}


def face_gradient_nabla_u(basis: VectorBasis, U: NDArray[np.float64]) -> NDArray[np.float64]:
    """∇̃_U in a basis with the paper's face gradient, whatever the basis's construction.

    The (k, k) matrix in the action convention of :func:`covder.nabla_u_matrix`,
    ``Σ_c C_cᵀ (Φᵀ A D̃_U Φ) C_c``. Equal to :func:`covder.nabla_u_matrix` for a Hodge
    basis; for a P1 basis it is not skew for divergence-free U (Lemma 4 fails at the
    discretisation error).

    Parameters
    ----------
    basis : VectorBasis
        A reduced vector basis of k fields (built with ``n_scalar``).
    U : (F, 3) ndarray
        The tangent face field U.

    Returns
    -------
    (k, k) ndarray
        ``C[j, i] = ∫⟨∇̃_U Ψ_i, Ψ_j⟩``: coefficients a ↦ C a.

    Raises
    ------
    ValueError
        If ``basis`` has no reduced scalar basis.

    Examples
    --------
    >>> import covder
    >>> from covder.experiments.ablations import face_gradient_nabla_u
    >>> basis = covder.VectorBasis(covder.shapes.icosphere(1), 10, n_scalar=10)
    >>> C = face_gradient_nabla_u(basis, basis.fields[0])
    >>> C.shape
    (10, 10)
    >>> bool(np.allclose(C, covder.nabla_u_matrix(basis, basis.fields[0])))  # a Hodge basis
    True
    """
    sb = basis.scalar
    if sb is None:
        raise ValueError("face_gradient_nabla_u needs a reduced basis (n_scalar)")
    mesh = basis.mesh
    Phi = sb.functions
    Dhat = Phi.T @ (mesh.face_areas[:, None] * (directional_derivative(mesh, U) @ Phi))
    Cc = basis.component_coefficients()
    return np.asarray(sum(Cc[c].T @ Dhat @ Cc[c] for c in range(3)))


def operator_energy_matrices(basis: VectorBasis, *, chunk: int = 8) -> EnergyMatrices:
    """The paper's design energies: Frobenius norms of the k × k operator matrix of ∇V.

    Section 5.2 (its 0.9515 on the sphere), where the library's design energies are
    pointwise (:mod:`covder.reduced.energies`).

    With ``C(V)[j, i] = ∫⟨∇̃_{Ψ_i} V, Ψ_j⟩`` (:func:`covder.nabla_v_matrix`, action
    convention): ``dirichlet`` ≙ ``‖C‖_F²``, ``killing`` ≙ ``‖C + Cᵀ‖_F²``,
    ``antisymmetric`` ≙ ``‖C - Cᵀ‖_F²``, each multiplied by ``2·area / k`` so that a
    field resolved by the basis would score its pointwise energy if nothing of
    ``∇̃_{Ψ_i} V`` left the span: since ``Σ_i Ψ_i Ψ_iᵀ ≈ (k / 2·area) P`` on average,
    ``‖C‖² ≈ (k / 2·area) ∫‖∇V‖²`` less the part of each ``∇̃_{Ψ_i} V`` outside the
    span, which is lost. On the unit sphere the smallest value lies below the analytic 1
    (it depends on k) — the paper's "energy loss incurred by our projection on the
    basis"; the pointwise form has no such loss.

    Built from the tensor ``X[j, i, l] = ∫⟨∇̃_{Ψ_i} Ψ_l, Ψ_j⟩`` (``X[:, i, :]`` is
    :func:`covder.nabla_u_matrix` of Ψ_i): cost m·N_f²·k multiply-adds and k³ doubles
    of memory (k = 200: 64 MB).

    Parameters
    ----------
    basis : VectorBasis
        A reduced vector basis of k fields (built with ``n_scalar``).
    chunk : int, optional
        Basis fields whose derivatives are formed at once (memory m·chunk·N_f).

    Returns
    -------
    EnergyMatrices
        The (k, k) quadratic forms ``dirichlet``, ``killing``, ``antisymmetric`` and
        ``represented`` on coefficient vectors.

    Raises
    ------
    ValueError
        If ``basis`` has no reduced scalar basis, or its sizes do not fit.

    Examples
    --------
    >>> import covder
    >>> from covder.experiments.ablations import operator_energy_matrices
    >>> basis = covder.VectorBasis(covder.shapes.icosphere(1), 10, n_scalar=10)
    >>> E = operator_energy_matrices(basis)
    >>> E.dirichlet.shape, bool(np.allclose(E.killing, E.killing.T))
    ((10, 10), True)
    """
    mesh = basis.mesh
    sb = basis.scalar
    if sb is None:
        raise ValueError("operator_energy_matrices needs a reduced basis (n_scalar)")
    check_sizes(basis.size, basis.n_scalar)
    k = basis.size
    a = mesh.face_areas
    m = mesh.n_faces
    Phi = sb.functions
    nf = sb.size
    Gphi = scalar_gradients(sb)
    Cc = basis.component_coefficients()
    aPhi = a[:, None] * Phi
    X = np.empty((k, k, k))
    for i0 in range(0, k, chunk):
        i1 = min(k, i0 + chunk)
        # D̃_{Ψ_i} Φ_q = ⟨∇Φ_q, Ψ_i⟩: per face an (i, 3) @ (3, N_f) product (batched)
        H = np.matmul(basis.field_block(i0, i1).transpose(1, 0, 2), Gphi)  # [f, i, q]
        T = (aPhi.T @ H.reshape(m, -1)).reshape(nf, i1 - i0, nf)  # Φᵀ A D̃_{Ψ_i} Φ
        for ii in range(i1 - i0):
            X[:, i0 + ii, :] = sum(Cc[c].T @ T[:, ii, :] @ Cc[c] for c in range(3))
    Xf = X.reshape(k * k, k)  # row (j, i), column l: C(Ψ_l)[j, i]
    XT = X.transpose(1, 0, 2).reshape(k * k, k)
    scale = 2.0 * mesh.total_area / k
    D = scale * (Xf.T @ Xf)
    S = Xf + XT
    K = scale * (S.T @ S)
    S = Xf - XT
    R = scale * (S.T @ S)
    rep = sum(Cc[c].T @ Cc[c] for c in range(3))
    sym = lambda Y: 0.5 * (Y + Y.T)  # noqa: E731
    return EnergyMatrices(sym(D), sym(K), sym(R), sym(rep), basis.n_scalar)


def face_shape_operator(mesh: Mesh, scalar: ScalarBasis) -> ShapeOperator:
    """The face-based shape operator ``P_f Π(D̃_U Π N)`` in any scalar basis.

    The paper's D̃ (eq. 9) of the face normals: what :func:`covder.shape_operator`
    computes for a Hodge basis, here also in a P1 one (the curvature table's
    ``covder_face`` column on every mesh).

    Parameters
    ----------
    mesh : Mesh
        The surface (F faces).
    scalar : ScalarBasis
        The basis Π projects into (any construction).

    Returns
    -------
    ShapeOperator
        The Weingarten map per face (``.k1``, ``.k2``, ``.mean_curvature``, … of shape (F,)).

    Examples
    --------
    >>> import covder
    >>> from covder.experiments.ablations import face_shape_operator
    >>> mesh = covder.shapes.icosphere(1)
    >>> S = face_shape_operator(mesh, covder.ScalarBasis(mesh, 10))
    >>> S.k1.shape, round(float(S.mean_curvature.mean()), 1)  # the unit sphere: H = 1
    ((80,), 1.0)
    """
    m = mesh.n_faces
    g = (face_gradient(mesh) @ scalar.project(mesh.face_normals)).reshape(m, 3, 3)
    J = np.ascontiguousarray(g.transpose(0, 2, 1))
    J = scalar.project(J.reshape(m, 9)).reshape(m, 3, 3)
    return ShapeOperator.from_jacobian(mesh, J, face_frames(mesh), scalar.size)


def full_resolution_variant(mesh: Mesh, U: NDArray[np.float64], discretisation: str,
                            stabilise: str, mass: str) -> FullResolutionOperator:
    """A full-resolution ∇̃_U of the ablation table (:data:`FULLRES_METHODS`).

    See :mod:`covder.apps.fullres`. ``discretisation`` "face" (the paper's eqs. 9–10 on
    face frames, 2F unknowns, area mass) or "vertex" (P1 Galerkin, 2n unknowns);
    ``stabilise`` "skew" (the area-skew part, Lemma 4) or "none"; ``mass``
    "corrected", "consistent" or "lumped" (vertex only). "vertex", "skew", "corrected" is
    the library's :class:`~covder.FullResolutionOperator` itself.

    Parameters
    ----------
    mesh : Mesh
        The surface (F faces, n vertices).
    U : (F, 3) ndarray
        The tangent face field U.
    discretisation : {"face", "vertex"}
        Where the unknowns live.
    stabilise : {"none", "skew"}
        Whether the advection matrix is replaced by its skew part.
    mass : {"corrected", "consistent", "lumped"}
        The vertex mass matrix's inverse (ignored for "face").

    Returns
    -------
    FullResolutionOperator
        The operator of size 2F ("face") or 2n ("vertex").

    Raises
    ------
    ValueError
        If ``U`` is not a face field of ``mesh`` or a choice is unknown.

    Examples
    --------
    >>> import covder
    >>> from covder.experiments.ablations import full_resolution_variant
    >>> mesh = covder.shapes.icosphere(1)
    >>> U = covder.VectorBasis(mesh, 4, n_scalar=10).fields[0]
    >>> full_resolution_variant(mesh, U, "face", "skew", "lumped")
    FullResolutionOperator(face, skew=True, size=160)
    """
    check_mesh(mesh)
    U = mesh.check_face_field(U, "U")
    check_choice(discretisation, ("face", "vertex"), "discretisation")
    check_choice(stabilise, ("none", "skew"), "stabilise")
    check_choice(mass, ("corrected", "consistent", "lumped"), "mass")
    t0 = time.perf_counter()
    skew = stabilise == "skew"
    if discretisation == "face":
        D = directional_derivative(mesh, U)
        if skew:
            # skew-symmetrising D̃_U is the same as skew-symmetrising C (covder.fullres)
            D = skew_part(D, mesh.face_areas)
            D.eliminate_zeros()
        B = np.ascontiguousarray(face_frames(mesh).transpose(0, 2, 1))
        parts = OperatorParts(frame_blocks(D, B), B, on_vertices=False, skew=skew,
                              mass=sp.diags(np.repeat(mesh.face_areas, 2), format="csr"))
        return FullResolutionOperator.from_parts(mesh, parts, t0)
    N, M = p1_advection_matrices(mesh, U)
    if skew:
        N = (0.5 * (N - N.T)).tocsr()
    B = vertex_frames(mesh)[1]
    M2 = frame_blocks(M, B)
    inv_lumped = lumped_inverse_mass(M)
    Q = {"lumped": inv_lumped, "consistent": None,
         "corrected": corrected_inverse_mass(M2, inv_lumped)}[mass]
    norm_mass = {"lumped": sp.diags(1.0 / inv_lumped.diagonal(), format="csr"),
                 "consistent": M2, "corrected": None}[mass]
    parts = OperatorParts(frame_blocks(N, B), B, on_vertices=True, skew=skew, mass=norm_mass,
                          inverse_mass=Q)
    return FullResolutionOperator.from_parts(mesh, parts, t0)


# --------------------------------------------------------------------------- fluids
def face_rotated_gradients(scalar: ScalarBasis) -> NDArray[np.float64]:
    """The paper's rotated gradients ``Z_a = J∇̃φ_a = n × ∇ A φ_a`` (eq. 9's face gradient).

    For ``CurlProjection(scalar, rotated_gradients=...)``: the Polthier–Preuss rotation
    on edges; on irregular scans it shrinks the flow (:mod:`covder.apps.fluids.model`).

    Parameters
    ----------
    scalar : ScalarBasis
        N face functions φ_a.

    Returns
    -------
    (N, F, 3) ndarray
        One tangent face field per basis function.

    Examples
    --------
    >>> import covder
    >>> from covder.experiments.ablations import face_rotated_gradients
    >>> mesh = covder.shapes.icosphere(1)
    >>> Z = face_rotated_gradients(covder.ScalarBasis(mesh, 10))
    >>> Z.shape, bool(np.allclose(np.einsum("afd,fd->af", Z, mesh.face_normals), 0))
    ((10, 80, 3), True)
    """
    mesh = scalar.mesh
    G = (face_gradient(mesh) @ scalar.functions).reshape(mesh.n_faces, 3, -1)
    Z = np.cross(mesh.face_normals[:, :, None], G, axis=1)  # J = n ×
    return np.ascontiguousarray(Z.transpose(2, 0, 1))


def spectral_poisson_matrix(stream: ScalarBasis) -> NDArray[np.float64]:
    """``S = -diag(1 / λ)`` of the stream basis's eigenvalues (the paper's Poisson solve).

    The paper's "divide by the eigenvalues", the constants of a Neumann basis skipped,
    for ``CurlProjection(..., poisson_matrix=...)``; the library's Galerkin solve inverts
    the stiffness of the rotated gradients instead.

    Parameters
    ----------
    stream : ScalarBasis
        The stream-function basis of N functions.

    Returns
    -------
    (N, N) ndarray
        Diagonal; zero on the constants.

    Examples
    --------
    >>> import covder
    >>> from covder.experiments.ablations import spectral_poisson_matrix
    >>> sb = covder.ScalarBasis(covder.shapes.icosphere(1), 10)
    >>> S = spectral_poisson_matrix(sb)
    >>> S.shape, float(S[0, 0]), bool(np.allclose(S[1, 1], -1 / sb.eigenvalues[1]))
    ((10, 10), 0.0, True)
    """
    k = stream.n_constants  # the constants (one per component of a Neumann basis)
    S = np.zeros((stream.size, stream.size))
    S[k:, k:] = -np.diag(1.0 / stream.eigenvalues[k:])
    return S


def hodge_viscous_form(model: FluidModel) -> NDArray[np.float64]:
    """``bᵀ K b = ∫ω²``: the enstrophy as a viscous form on ``U = Ψ Q b``.

    The Hodge Laplacian's energy on divergence-free fields (``Qᵀ M Mᵀ Q`` from the
    vorticity coefficients ``-Mᵀ a``), for ``simulate(..., viscous_form=...)``: the
    vorticity equation's ``νΔω``, which wrongly damps the rigid rotation (rate
    :func:`hodge_rate_coefficient`).

    Parameters
    ----------
    model : FluidModel
        A reduced fluid model with an r-dimensional divergence-free subspace.

    Returns
    -------
    (r, r) ndarray
        Symmetric positive semi-definite.

    Examples
    --------
    >>> import covder
    >>> from covder.experiments.ablations import hodge_viscous_form
    >>> basis = covder.VectorBasis(covder.shapes.icosphere(1), 10, n_scalar=10)
    >>> model = covder.fluids.FluidModel.build(basis)
    >>> K = hodge_viscous_form(model)
    >>> K.shape == (model.subspace.shape[1],) * 2, bool(np.allclose(K, K.T))
    (True, True)
    """
    W = model.stream_fields.T @ model.subspace  # (N, r); the sign is irrelevant
    K = W.T @ W
    return 0.5 * (K + K.T)


def hodge_rate_coefficient(degree: int) -> float:
    """Analytic velocity decay rate over ν of a degree-ℓ mode under the Hodge Laplacian.

    On the unit sphere: ``ℓ(ℓ+1)`` (the deformation operator's is ``ℓ(ℓ+1) - 2``,
    :func:`covder.fluids.viscous_rate_coefficient`).

    Parameters
    ----------
    degree : int
        The spherical-harmonic degree ℓ ≥ 1.

    Returns
    -------
    float
        ``ℓ(ℓ+1)``.

    Raises
    ------
    ValueError
        If ``degree`` < 1.

    Examples
    --------
    >>> from covder.experiments.ablations import hodge_rate_coefficient
    >>> hodge_rate_coefficient(2)
    6.0
    """
    ell = int(degree)
    if ell < 1:
        raise ValueError(f"degree must be at least 1; got {degree}")
    return ell * (ell + 1.0)
