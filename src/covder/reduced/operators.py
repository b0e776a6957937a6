"""The paper's operators in reduced bases (Sections 4–5): D̃_U in a ScalarBasis, ∇̃_U V
through it (eq. 10), and ∇̃_U, ∇̃V, [U, ·] as k × k matrices in a VectorBasis.

The face operators they stand on (:mod:`covder.core.operators`) are re-exported, so
``covder.operators`` names both."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from covder.core import operators as face_operators
from covder.core.dec import p1_gradient
from covder.core.mesh import Mesh
from covder.core.operators import *  # noqa: F403  (re-exported: covder.operators names both)
from covder.core.operators import GRADIENTS, directional_derivative, face_gradient
from covder.reduced.basis import DEFAULT_N_SCALAR, ScalarBasis, VectorBasis

__all__ = [
    "covariant_derivative",
    "resolve_gradient",
    "scalar_gradients",
    "reduced_directional_matrix",
    "nabla_u_matrix",
    "nabla_v_matrix",
    "lie_bracket_matrix",
    "DEFAULT_N_SCALAR",
    *face_operators.__all__,
]


def covariant_derivative(
    mesh: Mesh,
    U: NDArray[np.float64],
    V: NDArray[np.float64],
    n_scalar: int | None | ScalarBasis = DEFAULT_N_SCALAR,
    gradient: str = "face",
) -> NDArray[np.float64]:
    """The discrete Levi-Civita covariant derivative ∇̃_U V (eq. 10).

    ``∇̃_U V = P_f (D̃_U v_x, D̃_U v_y, D̃_U v_z)``: the directional derivative (eq. 9)
    of each ambient component of V, projected onto each face's plane.

    Parameters
    ----------
    mesh : Mesh
    U, V : (m, 3) float64
        Face vector fields, tangent to their faces (checked).
    n_scalar : int, ScalarBasis or None
        ``None``: full resolution (converges only like h^0.5, because the
        area-weighted average of two face values sits at the mean of the barycenters,
        not at the edge midpoint). An integer N_f, or a prebuilt
        :class:`~covder.basis.ScalarBasis`: the paper's reduced setting (Section 5.1):
        D̃_U is represented in the first N_f eigenfunctions of the 2-form Hodge
        Laplacian, i.e. each component of V is projected on them before and after
        D̃_U. The default (``DEFAULT_N_SCALAR``) is the accurate setting.
    gradient : "face" (default, eq. 9), "p1" or "auto"
        With a reduced P1 scalar basis, "p1" differentiates the piecewise-linear
        functions behind Φ exactly (:func:`scalar_gradients`); "auto" picks it for a
        P1 basis.

    Returns
    -------
    (m, 3) float64, tangent to the faces; units |U| |V| / length.
    """
    U = mesh.check_face_field(U, "U")
    V = mesh.check_face_field(V, "V")
    D = directional_derivative(mesh, U)
    if n_scalar is None:
        W = D @ V
    else:
        sb = n_scalar if isinstance(n_scalar, ScalarBasis) else ScalarBasis(mesh, int(n_scalar))
        if resolve_gradient(sb, gradient) == "face":
            W = sb.project(D @ sb.project(V))
        else:  # Π D_U Π v with the exact gradients of the P1 functions behind Φ
            W = sb.function(reduced_directional_matrix(sb, U, "p1") @ sb.coefficients(V))
    return mesh.project_to_faces(W)


# --------------------------------------------------------------------------- in a basis
def resolve_gradient(scalar: ScalarBasis, gradient: str = "auto") -> str:
    """``"p1"`` or ``"face"``: ``"auto"`` is ``"p1"`` for a P1 scalar basis (it holds the
    piecewise-linear functions behind its face functions), ``"face"`` otherwise."""
    if gradient not in GRADIENTS:
        raise ValueError(f"gradient must be one of {GRADIENTS}; got {gradient!r}")
    if gradient == "auto":
        return "p1" if scalar.vertex_eigenvectors is not None else "face"
    if gradient == "p1" and scalar.vertex_eigenvectors is None:
        raise ValueError("gradient='p1' needs a P1 scalar basis (construction='p1'); got "
                         f"construction={scalar.construction!r}")
    return gradient


def scalar_gradients(scalar: ScalarBasis, gradient: str = "auto",
                     coefficients: NDArray[np.float64] | None = None) -> NDArray[np.float64]:
    """(F, 3, N) gradients of the scalar basis functions behind the reduced D̃_U; with
    ``coefficients`` (N, r), the (F, 3, r) gradients of the r functions ``Φ c`` (the
    sparse gradient applied to the combinations: no (F, 3, N) array).

    ``"face"``: the paper's ``∇̃ φ = ∇_CR A φ`` of the face values (eq. 9).
    ``"p1"``: the exact gradient of the piecewise-linear function behind each function
    of a P1 :class:`~covder.basis.ScalarBasis` (``vertex_functions``). With it the
    bilinear form ``Σ_T area_T φ̄_a ⟨U_T, ∇φ_b⟩`` is exactly skew for every U whose
    normal component is continuous across the edges — every ``J∇ψ`` of a P1 ψ, i.e.
    every divergence-free field of a P1 :class:`~covder.basis.VectorBasis` on a
    genus-0 surface (on a triangle ``∫⟨U, ∇(fg)⟩ = area (ḡ⟨U,∇f⟩ + f̄⟨U,∇g⟩)`` for P1
    f, g; summed, the edge fluxes cancel): Lemma 4 holds discretely, so
    ``exp(t ∇̃_U)`` is orthogonal and the transport keeps the L² norm to round-off.
    ``"auto"``: ``"p1"`` for a P1 basis, else ``"face"``."""
    mesh = scalar.mesh
    if resolve_gradient(scalar, gradient) == "p1":

        G, X = p1_gradient(mesh), scalar.vertex_functions
    else:
        G, X = face_gradient(mesh), scalar.functions
    if coefficients is not None:
        X = X @ coefficients
    return np.asarray(G @ X).reshape(mesh.n_faces, 3, -1)


def reduced_directional_matrix(
    scalar: ScalarBasis, U: NDArray[np.float64], gradient: str = "auto"
) -> NDArray[np.float64]:
    """(N, N) ``D̂ = Φᵀ A D̃_U Φ`` (action convention) with the chosen gradient
    (:func:`scalar_gradients`); ``"face"`` is the paper's eq. 9 exactly."""
    mesh = scalar.mesh
    Phi = scalar.functions
    if resolve_gradient(scalar, gradient) == "face":
        D = directional_derivative(mesh, U)
        return Phi.T @ (mesh.face_areas[:, None] * (D @ Phi))
    U = mesh.check_face_field(U, "U")
    DU = np.einsum("fdn,fd->fn", scalar_gradients(scalar, "p1"), U)
    return Phi.T @ (mesh.face_areas[:, None] * DU)


def _as_action(C: NDArray[np.float64], convention: str) -> NDArray[np.float64]:
    if convention == "action":
        return C
    if convention == "paper":
        return C.T
    raise ValueError(f"convention must be 'action' or 'paper'; got {convention!r}")


def nabla_u_matrix(
    basis: VectorBasis, U: NDArray[np.float64], convention: str = "action",
    gradient: str = "auto",
) -> NDArray[np.float64]:
    """The operator ∇̃_U (fixed direction U, Section 4.3) in a VectorBasis: (k, k).

    ``convention="action"`` (default) returns C with ``C[j, i] = ∫⟨∇̃_U Ψ_i, Ψ_j⟩``,
    so that the coefficients of ∇̃_U V are ``C @ a`` for ``V = Σ a_i Ψ_i``; this is the
    matrix to exponentiate for parallel transport (eq. 12). ``convention="paper"``
    returns the paper's ``R_ij = ∫⟨R(Ψ_i), Ψ_j⟩ = Cᵀ`` (it maps a to ``Rᵀ a``;
    exponentiating R itself transports backwards). Units |U| / length.

    With a reduced scalar basis Φ (``basis.n_scalar``) only N_f × N_f work touches
    the mesh: ``C = Σ_c C_cᵀ (Φᵀ A D̃_U Φ) C_c`` with ``C_c`` the scalar coefficients
    of the fields' component c (the face projection drops out against tangent Ψ_j).
    ``gradient`` (reduced basis only): the gradient of the scalar functions in D̃_U
    (:func:`scalar_gradients`; ``"auto"``: the exact P1 gradient for a P1 scalar basis,
    which makes C exactly skew for divergence-free U of a P1 basis, else the paper's
    face gradient).
    """
    mesh = basis.mesh
    if basis.scalar is None:
        D = directional_derivative(mesh, U)
        a = mesh.face_areas[:, None]
        C = sum((basis.fields[:, :, c] * a.T) @ (D @ basis.fields[:, :, c].T) for c in range(3))
    else:
        Dhat = reduced_directional_matrix(basis.scalar, U, gradient)
        Cc = basis.component_coefficients()
        C = sum(Cc[c].T @ Dhat @ Cc[c] for c in range(3))
    return _as_action(np.asarray(C), convention)


def nabla_v_matrix(
    basis: VectorBasis, V: NDArray[np.float64], convention: str = "action"
) -> NDArray[np.float64]:
    """The operator ∇̃V (fixed field V, direction varies; Section 4.2) in a
    VectorBasis: (k, k), ``C[j, i] = ∫⟨∇̃_{Ψ_i} V, Ψ_j⟩`` (``convention="action"``; see
    :func:`nabla_u_matrix`). Its symmetric part is the Killing operator K_V, its
    antisymmetric part G_V. Units |V| / length."""
    mesh = basis.mesh
    V = mesh.check_face_field(V, "V")
    G = face_gradient(mesh)
    a = mesh.face_areas
    sb = basis.scalar
    Vp = V if sb is None else sb.project(V)
    Q = np.zeros((basis.size, basis.size))
    for c in range(3):
        g = (G @ Vp[:, c]).reshape(-1, 3)  # gradient of component c
        H = np.einsum("fd,kfd->fk", g, basis.fields)  # D_{Ψ_i} v_c, column i
        if sb is None:
            Q += (H * a[:, None]).T @ basis.fields[:, :, c].T
        else:
            Q += (sb.coefficients(H)).T @ basis.component_coefficients()[c]
    return _as_action(Q.T, convention)


def lie_bracket_matrix(
    basis: VectorBasis, U: NDArray[np.float64], convention: str = "action"
) -> NDArray[np.float64]:
    """The Lie bracket [U, ·] = ∇̃_U · − ∇̃_· U (Section 4.4) in a VectorBasis: (k, k),
    ``nabla_u_matrix(U) - nabla_v_matrix(U)``. Units |U| / length."""
    return nabla_u_matrix(basis, U, convention) - nabla_v_matrix(basis, U, convention)
