"""The paper's operators in reduced bases (Sections 4–5): D̃_U in a ScalarBasis, ∇̃_U V
through it (eq. 10), and ∇̃_U, ∇̃V, [U, ·] as k × k matrices in a VectorBasis.

Every operator here follows the discretisation its basis records (``construction``):

* ``"hodge"`` (the paper's): the scalar functions are face functions and D̃_U is the
  paper's ``⟨U, ∇ A f⟩`` (eq. 9, :func:`covder.face_gradient`);
* ``"p1"``: each face function is the face average of a piecewise-linear function, and
  D̃_U is ``⟨U, ∇φ⟩`` with the exact gradient of that function
  (:func:`covder.dec.p1_gradient`).

The same gradient enters D̃_U (:func:`nabla_u_matrix`), the Jacobian of V's components
(:func:`nabla_v_matrix`) and so the bracket (:func:`lie_bracket_matrix`): ``[U, U] = 0``
and ``[U, V] = −[V, U]`` hold to round-off for fields of the basis in either
construction, and ``∇̃_U`` is exactly skew for every divergence-free field of a P1 basis
(Lemma 4; :func:`scalar_gradients`). Without a scalar basis (full resolution) the
fields' components are piecewise constant and the face gradient is the only one.

Matrices act on coefficient columns: ``C[j, i] = ∫⟨R(Ψ_i), Ψ_j⟩`` so that the
coefficients of R(V) are ``C @ a`` (the paper's ``R_ij`` is ``Cᵀ``; the docs'
Conventions page).
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
from numpy.typing import NDArray

from covder.core.checks import removed_keywords
from covder.core.dec import barycentric_gradients, p1_gradient
from covder.core.mesh import Mesh
from covder.core.operators import directional_derivative, face_gradient
from covder.reduced.basis import DEFAULT_N_SCALAR, ScalarBasis, VectorBasis
from covder.reduced.forms import face_chunks

__all__ = [
    "covariant_derivative",
    "scalar_gradients",
    "scalar_gradient_factors",
    "face_chunks",
    "reduced_directional_matrix",
    "nabla_u_matrix",
    "nabla_v_matrix",
    "lie_bracket_matrix",
    "DEFAULT_N_SCALAR",
]

#: faces per chunk of the sums over faces (:func:`reduced_directional_matrix`): the
#: working set is a (chunk, 3, N) gradient block, not the (F, 3, N) gradients
FACE_CHUNK = 2048
#: vertex rows per chunk of the P1 vertex-space products (a (chunk, N) block)
VERTEX_CHUNK = 8192

#: what replaces the removed keywords (their message; the docs' Discretisations page)
GRADIENT_REMOVED = ("the gradient follows the basis's construction (basis.construction: "
                    "'p1' differentiates the P1 functions exactly, 'hodge' uses the paper's "
                    "face gradient); the paper's face gradient on a P1 basis is an ablation "
                    "in covder.experiments.ablations")
CONVENTION_REMOVED = ("matrices act on coefficient columns (C @ a); the paper's R_ij is "
                      "the transpose, C.T")


@removed_keywords(gradient=GRADIENT_REMOVED)
def covariant_derivative(
    mesh: Mesh,
    U: NDArray[np.float64],
    V: NDArray[np.float64],
    n_scalar: int | None | ScalarBasis = DEFAULT_N_SCALAR,
) -> NDArray[np.float64]:
    """The discrete Levi-Civita covariant derivative ∇̃_U V (eq. 10).

    ``∇̃_U V = P_f (D̃_U v_x, D̃_U v_y, D̃_U v_z)``: the directional derivative (eq. 9)
    of each ambient component of V, projected onto each face's plane.

    Parameters
    ----------
    mesh : Mesh
        The surface; m = ``mesh.n_faces``.
    U, V : (m, 3) float64
        Face vector fields, tangent to their faces (checked).
    n_scalar : int, ScalarBasis or None
        ``None``: full resolution, the paper's face operator on piecewise-constant
        components (converges only like h^0.5, because the area-weighted average of
        two face values sits at the mean of the barycenters, not at the edge midpoint).
        An integer N_f (a :class:`~covder.ScalarBasis` of that size is built, its
        construction picked by the mesh) or a prebuilt ScalarBasis: the reduced
        setting of Section 5.1, ``Π D̃_U Π v_c`` with the basis's own D̃_U (module
        docstring): it follows the scalar basis's construction (``"hodge"``: the
        paper's face gradient; ``"p1"``: the exact gradient of its P1 functions).
        The default (``DEFAULT_N_SCALAR``) is the accurate setting.

    Returns
    -------
    (m, 3) float64
        ∇̃_U V, tangent to the faces; units ``|U|`` ``|V|`` / length.

    Raises
    ------
    ValueError
        When U or V is not an (m, 3) field tangent to the faces.
    TypeError
        For the removed keyword ``gradient=`` (the message names the replacement).

    Examples
    --------
    On the unit sphere the rotation field U = x × e_z has ∇_U U = −(x, y, 0)
    tangentially; 20 scalar functions reach it to a few per cent:

    >>> import numpy as np
    >>> import covder
    >>> mesh = covder.shapes.icosphere(2)
    >>> U = mesh.project_to_faces(np.cross(mesh.barycenters, [0.0, 0.0, 1.0]))
    >>> W = covder.covariant_derivative(mesh, U, U, n_scalar=20)
    >>> W.shape
    (320, 3)
    >>> exact = -mesh.project_to_faces(mesh.barycenters * [1.0, 1.0, 0.0])
    >>> bool(np.linalg.norm(W - exact) < 0.05 * np.linalg.norm(exact))
    True
    """
    U = mesh.check_face_field(U, "U")
    V = mesh.check_face_field(V, "V")
    if n_scalar is None:
        W = directional_derivative(mesh, U) @ V
    else:
        sb = n_scalar if isinstance(n_scalar, ScalarBasis) else ScalarBasis(mesh, int(n_scalar))
        if sb.construction == "p1":
            W = sb.function(reduced_directional_matrix(sb, U) @ sb.coefficients(V))
        else:
            W = sb.project(directional_derivative(mesh, U) @ sb.project(V))
    return mesh.project_to_faces(W)


# --------------------------------------------------------------------------- in a basis
def scalar_gradients(scalar: ScalarBasis,
                     coefficients: NDArray[np.float64] | None = None) -> NDArray[np.float64]:
    """The gradients of a ScalarBasis's functions that D̃_U differentiates.

    ``"hodge"``: the paper's ``∇̃ φ = ∇_CR A φ`` of the face values (eq. 9).
    ``"p1"``: the exact gradient of the piecewise-linear function behind each face
    function (``vertex_functions``). The gradient follows the basis's construction
    (``scalar.construction``). With it the bilinear form
    ``Σ_T area_T φ̄_a ⟨U_T, ∇φ_b⟩`` is exactly skew for every U whose normal component
    is continuous across the edges — every ``J∇ψ`` of a P1 ψ, i.e. every
    divergence-free field of a P1 :class:`~covder.VectorBasis` on a genus-0 surface
    (on a triangle ``∫⟨U, ∇(fg)⟩ = area (ḡ⟨U,∇f⟩ + f̄⟨U,∇g⟩)`` for P1 f, g; summed,
    the edge fluxes cancel): Lemma 4 holds discretely, so ``exp(t ∇̃_U)`` is orthogonal
    and the transport keeps the L² norm to round-off.

    Parameters
    ----------
    scalar : ScalarBasis
        The basis Φ of N functions on the F faces of ``scalar.mesh``.
    coefficients : (N, r) float64, optional
        Combinations ``Φ c`` to differentiate instead of the basis functions: the
        sparse gradient is applied to the combinations (no (F, 3, N) array).

    Returns
    -------
    (F, 3, N) or (F, 3, r) float64
        Tangent to the faces, units 1 / length.

    Examples
    --------
    The first function of a closed mesh's basis is the constant: its gradient is zero.

    >>> import numpy as np
    >>> import covder
    >>> scalar = covder.ScalarBasis(covder.shapes.icosphere(2), 10)
    >>> g = covder.operators.scalar_gradients(scalar)
    >>> g.shape
    (320, 3, 10)
    >>> bool(np.abs(g[:, :, 0]).max() < 1e-10), bool(np.abs(g[:, :, 1]).max() > 0.1)
    (True, True)
    """
    G, X = scalar_gradient_factors(scalar, coefficients)
    return np.asarray(G @ X).reshape(scalar.mesh.n_faces, 3, -1)


def scalar_gradient_factors(scalar: ScalarBasis,
                            coefficients: NDArray[np.float64] | None = None
                            ) -> tuple[sp.csr_matrix, NDArray[np.float64]]:
    """The factors of :func:`scalar_gradients`: ``∇̃Φ = (G @ X).reshape(F, 3, N)``.

    Rows ``3 f .. 3 f + 2`` of G give face f, so a face chunk ``f0:f1`` of the gradients
    is ``G[3 f0:3 f1] @ X``: the callers that sum over faces (:func:`face_chunks`) never
    hold the (F, 3, N) array.

    Parameters
    ----------
    scalar : ScalarBasis
        The basis Φ (N functions).
    coefficients : (N, r) float64, optional
        Combinations ``Φ c``: X is then ``X @ c`` (n, r), for a P1 basis with L⁻ᵀ on
        the small side (``scalar.vertex_function(c)``), so the (V, N) vertex functions,
        a triangular solve on every access, are never formed.

    Returns
    -------
    G : (3F, n) scipy.sparse.csr_matrix
        ``"p1"``: the P1 gradient of vertex functions (n = V); ``"hodge"``: the paper's
        face gradient ``∇_CR A`` (n = F). Units 1 / length.
    X : (n, N) or (n, r) float64
        ``vertex_functions`` or ``functions`` (times ``coefficients``).

    Examples
    --------
    >>> import numpy as np
    >>> import covder
    >>> scalar = covder.ScalarBasis(covder.shapes.icosphere(2), 10)
    >>> G, X = covder.operators.scalar_gradient_factors(scalar)
    >>> g = covder.operators.scalar_gradients(scalar)
    >>> bool(np.allclose((G[30:60] @ X).reshape(10, 3, 10), g[10:20]))
    True
    """
    if scalar.construction == "p1":
        X = (scalar.vertex_functions if coefficients is None
             else scalar.vertex_function(coefficients))
        return p1_gradient(scalar.mesh), X
    X = scalar.functions if coefficients is None else scalar.functions @ coefficients
    return face_gradient(scalar.mesh), X


@removed_keywords(gradient=GRADIENT_REMOVED)
def reduced_directional_matrix(scalar: ScalarBasis, U: NDArray[np.float64]
                               ) -> NDArray[np.float64]:
    """D̃_U (eq. 9) in a ScalarBasis Φ: the (N, N) matrix ``D̂ = Φᵀ diag(area) D̃_U Φ``.

    It maps the coefficients c of ``f = Φ c`` to those of ``Π D̃_U f`` (action
    convention), with the basis's gradient (:func:`scalar_gradients`): it follows the
    scalar basis's construction; for a Hodge basis it is the paper's eq. 9 exactly.
    For a P1 basis (``Φ = A_avg Xv L⁻ᵀ``, :class:`~covder.ScalarBasis`) it is
    assembled over the vertices, ``D̂ = L⁻¹ (Xvᵀ S Xv) L⁻ᵀ`` with the sparse (V, V)
    form ``S = A_avgᵀ diag(area) ⟨U, ∇·⟩``, without the (V, N) vertex functions.

    Parameters
    ----------
    scalar : ScalarBasis
        The basis Φ (N functions).
    U : (m, 3) float64
        A face field tangent to ``scalar.mesh``.

    Returns
    -------
    (N, N) float64
        Units ``|U|`` / length.

    Raises
    ------
    ValueError
        When U is not a tangent (m, 3) face field.

    Examples
    --------
    A rotation field is divergence-free, so D̃_U is (close to) skew; constants have
    derivative zero (the first column):

    >>> import numpy as np
    >>> import covder
    >>> mesh = covder.shapes.icosphere(2)
    >>> scalar = covder.ScalarBasis(mesh, 10)
    >>> U = mesh.project_to_faces(np.cross(mesh.barycenters, [0.0, 0.0, 1.0]))
    >>> D = covder.operators.reduced_directional_matrix(scalar, U)
    >>> D.shape
    (10, 10)
    >>> bool(np.abs(D[:, 0]).max() < 1e-10)
    True
    >>> bool(np.linalg.norm(D + D.T) < 0.05 * np.linalg.norm(D))
    True
    """
    mesh = scalar.mesh
    Phi = scalar.functions
    if scalar.construction != "p1":
        D = directional_derivative(mesh, U)
        return Phi.T @ (mesh.face_areas[:, None] * (D @ Phi))
    U = mesh.check_face_field(U, "U")
    # Φ = A_avg Xv L⁻ᵀ and ∇ acts on the vertex values, so D̂ = L⁻¹ (Xvᵀ S Xv) L⁻ᵀ with
    # the sparse vertex form S = A_avgᵀ diag(area) ⟨U, ∇·⟩: the dense product runs over
    # the V ≈ F / 2 vertices instead of the faces, and the (V, N) vertex functions
    # (a triangular solve) are never formed
    S = _p1_directional_form(mesh, U)
    Xv = np.ascontiguousarray(scalar.vertex_eigenvectors)
    out = np.zeros((scalar.size, scalar.size))
    for sl in face_chunks(mesh.n_vertices, VERTEX_CHUNK):
        out += Xv[sl].T @ (S[sl] @ Xv)
    L = scalar.cholesky
    out = sla.solve_triangular(L, out, lower=True)
    return sla.solve_triangular(L, out.T, lower=True).T


def _p1_directional_form(mesh: Mesh, U: NDArray[np.float64]) -> sp.csr_matrix:
    """(V, V) sparse ``A_avgᵀ diag(area) ⟨U, ∇·⟩``: entry (v, w) sums, over the faces
    holding both, ``area / 3 · ⟨U, ∇λ_w⟩`` (the P1 gradient of :func:`p1_gradient`)."""
    du = np.einsum("fkc,fc->fk", barycentric_gradients(mesh), U)
    du *= (mesh.face_areas / 3.0)[:, None]
    f = mesh.faces
    rows = np.repeat(f, 3, axis=1)  # pair (i, k) of corners at 3 i + k
    cols = np.tile(f, (1, 3))
    return sp.csr_matrix((np.tile(du, (1, 3)).ravel(), (rows.ravel(), cols.ravel())),
                         shape=(mesh.n_vertices, mesh.n_vertices))


@removed_keywords(gradient=GRADIENT_REMOVED, convention=CONVENTION_REMOVED)
def nabla_u_matrix(basis: VectorBasis, U: NDArray[np.float64]) -> NDArray[np.float64]:
    """The operator ∇̃_U (fixed direction U, Section 4.3) as a (k, k) matrix in a VectorBasis.

    ``C[j, i] = ∫⟨∇̃_U Ψ_i, Ψ_j⟩``, so that the coefficients of ∇̃_U V are ``C @ a``
    for ``V = Σ a_i Ψ_i``; this is the matrix to exponentiate for parallel
    transport (eq. 12; the paper's ``R_ij`` is ``Cᵀ``).

    It follows the basis's construction (``basis.discretisation``, the docs' Discretisations page):
    with a reduced scalar basis Φ (``basis.scalar``) only N_f × N_f work touches the
    mesh: ``C = Σ_c C_cᵀ D̂ C_c`` with ``D̂`` of :func:`reduced_directional_matrix` and
    ``C_c`` the scalar coefficients of the fields' component c (the face projection
    drops out against tangent Ψ_j). For a P1 basis C is exactly skew for every
    divergence-free U of the basis (Lemma 4, :func:`scalar_gradients`). Without a
    scalar basis the face operator D̃_U acts on the piecewise-constant components.

    Parameters
    ----------
    basis : VectorBasis
        k orthonormal fields Ψ_i.
    U : (m, 3) float64
        The direction field, tangent to ``basis.mesh``.

    Returns
    -------
    (k, k) float64
        Units ``|U|`` / length.

    Raises
    ------
    ValueError
        When U is not a tangent (m, 3) face field.
    TypeError
        For the removed keywords ``gradient=`` and ``convention=``.

    Examples
    --------
    A rotation of the sphere is a Killing field: ∇̃_U is skew (Lemma 4):

    >>> import numpy as np
    >>> import covder
    >>> mesh = covder.shapes.icosphere(2)
    >>> basis = covder.VectorBasis(mesh, 8, n_scalar=20)
    >>> U = mesh.project_to_faces(np.cross(mesh.barycenters, [0.0, 0.0, 1.0]))
    >>> C = covder.nabla_u_matrix(basis, U)
    >>> C.shape
    (8, 8)
    >>> bool(np.linalg.norm(C + C.T) < 1e-12 * np.linalg.norm(C))
    True
    """
    mesh = basis.mesh
    if basis.scalar is None:
        D = directional_derivative(mesh, U)
        a = mesh.face_areas[:, None]
        C = sum((P * a.T) @ (D @ P.T) for P in map(basis.component, range(3)))
    else:
        Dhat = reduced_directional_matrix(basis.scalar, U)
        Cc = basis.component_coefficients()
        C = sum(Cc[c].T @ Dhat @ Cc[c] for c in range(3))
    return np.asarray(C)


@removed_keywords(convention=CONVENTION_REMOVED)
def nabla_v_matrix(basis: VectorBasis, V: NDArray[np.float64]) -> NDArray[np.float64]:
    """The operator ∇̃V (fixed field V, direction varies; Section 4.2) as a (k, k) matrix.

    ``C[j, i] = ∫⟨∇̃_{Ψ_i} V, Ψ_j⟩`` (action convention, as :func:`nabla_u_matrix`).
    Its symmetric part is the Killing operator K_V, its antisymmetric part G_V.

    The Jacobian of V's components is taken with the basis's gradient
    (:func:`scalar_gradients` of ``Π v_c``), the one ∇̃_U uses: it follows the
    basis's construction, so that ``nabla_v_matrix(V) @ b`` is
    ``nabla_u_matrix(Ψ b) @ coefficients(V)`` for V in the span: ``∇̃_{Ψ b} V``
    either way.

    Parameters
    ----------
    basis : VectorBasis
        k orthonormal fields Ψ_i.
    V : (m, 3) float64
        The fixed field, tangent to ``basis.mesh``.

    Returns
    -------
    (k, k) float64
        Units ``|V|`` / length.

    Raises
    ------
    ValueError
        When V is not a tangent (m, 3) face field.
    TypeError
        For the removed keyword ``convention=``.

    Examples
    --------
    ``∇̃V`` applied to the coefficients of U is ``∇̃_U V`` of :func:`nabla_u_matrix`:

    >>> import numpy as np
    >>> import covder
    >>> basis = covder.VectorBasis(covder.shapes.icosphere(2), 8, n_scalar=20)
    >>> a, b = np.linspace(1.0, 2.0, 8), np.linspace(-1.0, 1.0, 8)
    >>> U, V = basis.field(a), basis.field(b)
    >>> G = covder.nabla_v_matrix(basis, V)
    >>> G.shape
    (8, 8)
    >>> bool(np.allclose(G @ a, covder.nabla_u_matrix(basis, U) @ b))
    True
    """
    mesh = basis.mesh
    V = mesh.check_face_field(V, "V")
    a = mesh.face_areas
    sb = basis.scalar
    if sb is None:
        g = (face_gradient(mesh) @ V).reshape(mesh.n_faces, 3, 3)
    else:
        g = scalar_gradients(sb, sb.coefficients(V))
    g = g.transpose(0, 2, 1)  # [f, component c, direction d]: the gradient of v_c
    Q = np.zeros((basis.size, basis.size))
    for c in range(3):
        gc = np.ascontiguousarray(g[:, c])  # (F, 3), as einsum summed it before issue 22
        H = basis.pointwise_dot(gc)  # D_{Ψ_i} v_c, column i
        if sb is None:
            Q += (H * a[:, None]).T @ basis.component(c).T
        else:
            Q += (sb.coefficients(H)).T @ basis.component_coefficients()[c]
    return Q.T


@removed_keywords(convention=CONVENTION_REMOVED)
def lie_bracket_matrix(basis: VectorBasis, U: NDArray[np.float64]) -> NDArray[np.float64]:
    """The Lie bracket [U, ·] = ∇̃_U · − ∇̃_· U (Section 4.4) as a (k, k) matrix.

    ``nabla_u_matrix(U) - nabla_v_matrix(U)`` (action convention). Both terms use the
    basis's gradient (they follow its construction), so ``[U, U] = 0`` and
    ``[U, V] = −[V, U]`` to round-off for fields of the basis.

    Parameters
    ----------
    basis : VectorBasis
        k orthonormal fields Ψ_i.
    U : (m, 3) float64
        A face field tangent to ``basis.mesh``.

    Returns
    -------
    (k, k) float64
        The coefficients of [U, V] are ``B @ a`` for ``V = Σ a_i Ψ_i``; units
        ``|U|`` / length.

    Raises
    ------
    ValueError
        When U is not a tangent (m, 3) face field.
    TypeError
        For the removed keyword ``convention=``.

    Examples
    --------
    ``[U, U] = 0`` and ``[U, V] = −[V, U]`` to round-off:

    >>> import numpy as np
    >>> import covder
    >>> basis = covder.VectorBasis(covder.shapes.icosphere(2), 8, n_scalar=20)
    >>> a, b = np.linspace(1.0, 2.0, 8), np.linspace(-1.0, 1.0, 8)
    >>> BU = covder.lie_bracket_matrix(basis, basis.field(a))
    >>> BV = covder.lie_bracket_matrix(basis, basis.field(b))
    >>> bool(np.linalg.norm(BU @ a) < 1e-12 * np.linalg.norm(BU))
    True
    >>> bool(np.allclose(BU @ b, -(BV @ a), atol=1e-12 * np.linalg.norm(BU)))
    True
    """
    return nabla_u_matrix(basis, U) - nabla_v_matrix(basis, U)
