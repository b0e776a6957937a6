"""The paper's operators on face functions and face vector fields (Sections 3.4–3.5).

Face functions are ``(m,)`` arrays, face vector fields ``(m, 3)`` arrays tangent to
their faces; a field flattened to ``(3m,)`` is row-major (component c of face f at
``3 f + c``). Every operator here is sparse; none builds a dense F×F matrix.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from .basis import DEFAULT_N_SCALAR
from .dec import barycentric_gradients
from .mesh import Mesh, _cross

if TYPE_CHECKING:
    from .basis import ScalarBasis, VectorBasis

__all__ = [
    "averaging_matrix",
    "crouzeix_raviart_gradient",
    "face_gradient",
    "directional_derivative",
    "covariant_derivative",
    "covariant_derivative_matrix",
    "tangent_projection_matrix",
    "rotate_90",
    "scalar_gradients",
    "reduced_directional_matrix",
    "GRADIENTS",
    "DEFAULT_N_SCALAR",
]

#: gradients of the scalar basis behind the reduced D̃_U (see :func:`scalar_gradients`)
GRADIENTS = ("auto", "face", "p1")



def averaging_matrix(mesh: Mesh) -> sp.csr_matrix:
    """Area-weighted averaging A of face values onto edges (eq. 9): (E, F) sparse,
    ``A[e, f] = area_f / Σ_{g ∋ e} area_g`` for the faces f of edge e. Rows sum to one;
    dimensionless."""
    fe = mesh.face_edges.ravel()
    fid = np.repeat(np.arange(mesh.n_faces), 3)
    w = np.repeat(mesh.face_areas, 3)
    total = np.bincount(fe, weights=w, minlength=mesh.n_edges)
    return sp.csr_matrix((w / total[fe], (fe, fid)), shape=(mesh.n_edges, mesh.n_faces))


def crouzeix_raviart_gradient(mesh: Mesh) -> sp.csr_matrix:
    """Gradient of non-conforming (Crouzeix–Raviart) edge-midpoint functions (Polthier
    2005, §2.3): (3F, E) sparse, row ``3 f + c`` gives component c of the constant
    gradient in face f. The midpoint hat of the edge opposite corner k is
    ``1 - 2 λ_k``, so its gradient is ``-2 ∇λ_k``. Units: 1 / length."""
    g = barycentric_gradients(mesh)
    m = mesh.n_faces
    rows = (3 * np.arange(m)[:, None, None] + np.arange(3)[None, None, :]).repeat(3, axis=1)
    cols = np.broadcast_to(mesh.face_edges[:, :, None], (m, 3, 3))
    vals = -2.0 * g  # (m, k, c)
    return sp.csr_matrix(
        (vals.ravel(), (rows.ravel(), cols.ravel())), shape=(3 * m, mesh.n_edges)
    )


def _averaging_stencil(mesh: Mesh) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
    """For face f and its edge k: the faces of that edge (m, 3, 2) and their weights
    in A (m, 3, 2); a missing face (boundary) has index 0 and weight 0."""
    ef = mesh.edge_faces[mesh.face_edges]  # (m, 3, 2)
    valid = ef >= 0
    idx = np.where(valid, ef, 0)
    w = np.where(valid, mesh.face_areas[idx], 0.0)
    return idx, w / w.sum(axis=2, keepdims=True)


def face_gradient(mesh: Mesh) -> sp.csr_matrix:
    """The paper's gradient of face functions ∇̃f = ∇ A f (Section 3.4): (3F, F)
    sparse, the CR gradient of the edge-averaged values. Tangent to each face.
    Units: 1 / length."""
    idx, w = _averaging_stencil(mesh)
    g = -2.0 * barycentric_gradients(mesh)  # (m, k, c): gradient of edge k's CR hat
    m = mesh.n_faces
    vals = g[:, :, None, :] * w[:, :, :, None]  # (m, k, j, c)
    rows = np.broadcast_to(3 * np.arange(m)[:, None, None, None] + np.arange(3), vals.shape)
    cols = np.broadcast_to(idx[:, :, :, None], vals.shape)
    return sp.csr_matrix((vals.ravel(), (rows.ravel(), cols.ravel())), shape=(3 * m, m))


def directional_derivative(mesh: Mesh, U: NDArray[np.float64]) -> sp.csr_matrix:
    """The directional derivative of face functions D̃_U f = ⟨∇ A f, U⟩ (eq. 9):
    (F, F) sparse CSR with exactly four stored entries a row (the face and its three
    edge neighbours; on a boundary edge the face itself). Units: |U| / length.

    Assembled directly from the stencil (no sparse-sparse product): row f holds
    ``c_fk A[e_k, g]`` for the faces g of its edges e_k, with ``c_fk = ⟨-2∇λ_k, U_f⟩
    = -⟨e_k, U_f × n_f⟩ / area_f`` (e_k the edge opposite corner k, counter-clockwise).
    """
    return _directional_derivative(mesh, mesh.check_face_field(U, "U"))


def _directional_derivative(mesh: Mesh, U: NDArray[np.float64]) -> sp.csr_matrix:
    # The same arithmetic as the textbook form (corner positions mesh.vertices[faces],
    # np.cross, edge_faces[face_edges] for the neighbours), on contiguous row gathers
    # (np.take) and the mesh's cached face neighbours: identical values, a fraction of
    # the memory traffic.
    m = mesh.n_faces
    f = np.arange(m)
    v, faces = mesh.vertices, mesh.faces
    p0, p1, p2 = (np.take(v, faces[:, k], axis=0) for k in range(3))
    area = mesh.face_areas
    w = _cross(U, mesh.face_normals) / -area[:, None]
    c = np.empty((m, 3))
    c[:, 0] = np.einsum("ij,ij->i", p2 - p1, w)
    c[:, 1] = np.einsum("ij,ij->i", p0 - p2, w)
    c[:, 2] = -c[:, 0] - c[:, 1]  # the hat gradients sum to zero
    other = mesh.face_neighbors  # (m, 3): the other face of each edge, -1 on a boundary
    boundary = other < 0
    has_boundary = bool(boundary.any())
    if has_boundary:
        other = np.where(boundary, f[:, None], other)
    own = area[:, None] / (area[:, None] + np.take(area, other))  # A[e_k, f]
    if has_boundary:
        own[boundary] = 1.0
    data = np.empty((m, 4))
    data[:, 0] = np.einsum("ij,ij->i", c, own)
    data[:, 1:] = c * (1.0 - own)
    # the index dtype scipy would pick anyway (int32 while it fits), built directly
    itype = np.int32 if 4 * m < np.iinfo(np.int32).max else np.int64
    idx = np.empty((m, 4), dtype=itype)
    idx[:, 0] = f
    idx[:, 1:] = other
    indptr = np.arange(0, 4 * m + 1, 4, dtype=itype)
    D = sp.csr_matrix((data.ravel(), idx.ravel(), indptr), shape=(m, m))
    D.sum_duplicates()  # sorts each row; boundary rows repeat the diagonal
    return D


def tangent_projection_matrix(mesh: Mesh) -> sp.csr_matrix:
    """(3F, 3F) block-diagonal projection P_f = I - n nᵀ onto each face plane."""
    n = mesh.face_normals
    m = mesh.n_faces
    P = np.eye(3)[None] - n[:, :, None] * n[:, None, :]
    rows = (3 * np.arange(m)[:, None, None] + np.arange(3)[None, :, None]).repeat(3, axis=2)
    cols = (3 * np.arange(m)[:, None, None] + np.arange(3)[None, None, :]).repeat(3, axis=1)
    return sp.csr_matrix((P.ravel(), (rows.ravel(), cols.ravel())), shape=(3 * m, 3 * m))


def rotate_90(mesh: Mesh, X: NDArray[np.float64]) -> NDArray[np.float64]:
    """J X: each face vector turned by +π/2 about the outward face normal (n × X)."""
    return np.cross(mesh.face_normals, X)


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
    D = _directional_derivative(mesh, U)
    if n_scalar is None:
        W = D @ V
    else:
        from .basis import ScalarBasis

        sb = n_scalar if isinstance(n_scalar, ScalarBasis) else ScalarBasis(mesh, int(n_scalar))
        if resolve_gradient(sb, gradient) == "face":
            W = sb.project(D @ sb.project(V))
        else:  # Π D_U Π v with the exact gradients of the P1 functions behind Φ
            W = sb.function(reduced_directional_matrix(sb, U, "p1") @ sb.coefficients(V))
    return mesh.project_to_faces(W)


def covariant_derivative_matrix(
    mesh: Mesh, U: NDArray[np.float64]
) -> sp.csr_matrix:
    """Full-resolution ∇̃_U as a sparse (3F, 3F) matrix on flattened face fields:
    ``P (D̃_U ⊗ I_3)``. Not skew-symmetric in general (see the notes on the
    full-resolution transport)."""
    D = directional_derivative(mesh, U)
    return (tangent_projection_matrix(mesh) @ sp.kron(D, sp.eye(3), format="csr")).tocsr()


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
        from .dec import p1_gradient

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
