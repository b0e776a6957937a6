"""Full-resolution ("hat basis") covariant derivative, parallel transport and advection.

The paper exponentiates ∇̃_U in a reduced basis of N_D eigenfields (eq. 12, Section
5.1) and suggests, for fields that need more than ~300 of them, the operator "in the
hat basis, which will lead to a sparse representation for which methods such as
Al-Mohy and Higham [2011] are still applicable" (end of Section 4.3). This module
does that: ∇̃_U is a sparse matrix on every degree of freedom of the mesh and
``Γ̃_{U,t} V = exp(t ∇̃_U) V`` is evaluated by :func:`scipy.sparse.linalg.expm_multiply`
without ever forming exp(t ∇̃_U) or any dense mesh-sized matrix.

The discretisation
------------------
:class:`FullResolutionOperator` is the P1 Galerkin operator (``"vertex"`` below) with the
skew stabilisation and the corrected mass: second order, an exact isometry. The paper's
face operator, the unstabilised operators and the other masses are ablations of the
experiments (:func:`covder.experiments.ablations.full_resolution_variant`), built from
the public parts here (:class:`OperatorParts`, :func:`p1_advection_matrices`,
:func:`frame_blocks`, :func:`skew_part`).

``"face"`` (ablation)
    The paper's operator itself (eqs. 9-10) on piecewise-constant face fields:
    ``∇̃_U V = P_f (D̃_U v_x, D̃_U v_y, D̃_U v_z)`` with ``D̃_U = ⟨U, ∇ A ·⟩``. It is
    written in an orthonormal frame ``(b_f1, b_f2)`` of each face, 2 unknowns a face,
    not in 3 ambient components: the projection P_f at the output makes the tangent
    fields an invariant subspace of the ambient 3F × 3F matrix, so the 2F × 2F matrix
    ``C[2f+i, 2g+j] = D̃_U[f, g] ⟨b_fi, b_gj⟩`` has exactly the same dynamics on
    tangent fields, a third fewer unknowns, no spurious normal (zero-eigenvalue)
    component, and a diagonal area inner product ``M = diag(area ⊗ 1₂)``.
``"vertex"`` (the library's)
    A Galerkin discretisation with piecewise-linear hat functions φ_i: a field is
    ``V = Σ_i φ_i B_i a_i`` (B_i an orthonormal frame of the vertex tangent plane,
    normal = area-weighted face normals) and the weak form of eq. 10 is
    ``N[i, j] = ∫ φ_i ⟨U, ∇φ_j⟩ B_iᵀ B_j`` (2 × 2 blocks; the extrinsic derivative of
    the ambient components, then the projection onto the tangent plane at i), with
    mass ``M[i, j] = ∫ φ_i φ_j B_iᵀ B_j``. The generator is ``C = Q N`` with Q the
    exact inverse ``M⁻¹`` ("consistent" mass, sparse LU solves), the lumped ``M_L⁻¹``
    ("lumped"), or — the library's, "corrected" — one Richardson step
    ``Q = 2 M_L⁻¹ − M_L⁻¹ M M_L⁻¹``: a sparse matrix as accurate as M⁻¹ here, so
    ``expm_multiply`` gets a plain sparse matrix. Face fields enter by
    area-weighted averaging onto the vertices and leave by averaging the three
    corners (both O(h²) on smooth fields).

Stabilisation
-------------
Neither matrix is skew in its area inner product M, so exp(t C) can grow: at 20,480
faces the unstabilised face matrix has eigenvalues with real parts up to ≈ 2.5
(measured) and ``‖Γ̃U‖ / ‖U‖`` blows up. For a divergence-free U, ∇_U is
skew-adjoint (Lemma 4) and the exact flow an isometry; the skew stabilisation keeps
that property exactly by replacing C with its M-skew part (always, in the library)

    ``C_s = ½ (C − M⁻¹ Cᵀ M)``,   i.e. ``M C_s = ½ (M C − (M C)ᵀ)``.

Then ``(exp(t C_s))ᵀ M exp(t C_s) = M``: the discrete transport is an M-isometry
for all t. It is consistent: the removed symmetric part ``½ (M C + (M C)ᵀ)``
approximates ``-½ ∫ div U ⟨V, W⟩``, zero for a divergence-free U. Two facts make it
cheap and canonical:

* For ``"face"`` skew-symmetrising C is the same as building C from the skew part
  ``D̃_s = ½ (D̃_U − W⁻¹ D̃_Uᵀ W)`` (W = diag(area)) of the scalar derivative, because
  the frame blocks ``⟨b_fi, b_gj⟩`` transpose into each other; D̃_s has a zero
  diagonal, so the skew form also drops the area-weighted averaging's self term.
* For ``"vertex"`` ``½ (N + Nᵀ)[i, j] = ½ ∫ ⟨U, ∇(φ_i φ_j)⟩``, which vanishes exactly
  when U has continuous normal flux and no divergence (e.g. ``J ∇ψ`` for a
  piecewise-linear ψ): the skew part is then the operator itself.

Accuracy (unit sphere, U = (0, z, -y), ``Γ̃_{U,2π} U``, measured): the face operator,
skew or not, converges only like h¹ (mean angle error 0.27 / 0.12 / 0.059 rad at
1,280 / 5,120 / 20,480 faces): its O(h) truncation error is rough from face to face
and the central, non-dissipative scheme accumulates it as grid-scale noise (the
pointwise norm is off by 30 % at 5,120 faces although the L² norm is exact). The
P1 Galerkin operator is second order (0.0156 / 0.0041 / 0.0011 rad at 1,280 /
5,120 / 20,480 faces with the consistent or corrected mass; lumped mass, whose
dispersion error is larger, 0.10 / 0.026 / 0.0066), slope 1.9 over 1,280-81,920
faces; the reduced basis of Figure 6 (N_D = 300, N_f = 200) gives 0.0177 at 20,480
faces. For fields with many zeros (:func:`fullres_sphere_experiment`'s companion
:func:`fullres_singularity_experiment`: a degree-16 gradient, ~7 vertices per
wavelength at 20,480 faces) the consistent mass is markedly better than the
corrected one (relative L² error 0.076 vs 0.197; the basis cannot hold the field at
all: 1.00).

Units: U in length / time, C in 1 / time, t in time (t = 2π is one turn of the unit
rotation field). Face fields are (m, 3) float64 tangent to their faces.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numpy.typing import NDArray

from covder.core.checks import check_choice, check_mesh, check_time, removed_keywords
from covder.core.dec import barycentric_gradients
from covder.core.mesh import Mesh

__all__ = [
    "FullResolutionOperator",
    "OperatorParts",
    "full_resolution_transport",
    "full_resolution_advection",
    "vertex_frames",
    "skew_part",
    "frame_blocks",
    "p1_advection_matrices",
    "lumped_inverse_mass",
    "corrected_inverse_mass",
    "TRANSPORT_METHODS",
]

#: ``method`` of :meth:`FullResolutionOperator.transport_coefficients`
TRANSPORT_METHODS = ("auto", "expm_multiply", "chebyshev")


# --------------------------------------------------------------------------- frames
def vertex_frames(mesh: Mesh) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Normals and orthonormal tangent frames at the vertices.

    The normal is the area-weighted mean of the incident face normals; ``b_1`` is the
    coordinate axis least aligned with it projected onto the tangent plane,
    ``b_2 = n × b_1``.

    Parameters
    ----------
    mesh : Mesh
        The surface (n vertices).

    Returns
    -------
    normals : (n, 3) float64
        Unit vertex normals.
    frames : (n, 3, 2) float64
        Columns ``b_1``, ``b_2`` of each vertex's frame (dimensionless).

    Examples
    --------
    >>> import numpy as np
    >>> import covder
    >>> from covder.fullres import vertex_frames
    >>> normals, frames = vertex_frames(covder.shapes.icosphere(2))
    >>> normals.shape, frames.shape
    ((162, 3), (162, 3, 2))
    >>> bool(np.allclose(np.einsum("vc,vci->vi", normals, frames), 0.0))
    True
    """
    nrm = np.zeros((mesh.n_vertices, 3))
    w = mesh.face_normals * mesh.face_areas[:, None]
    for k in range(3):
        np.add.at(nrm, mesh.faces[:, k], w)
    nrm /= np.linalg.norm(nrm, axis=1, keepdims=True)
    axis = np.eye(3)[np.argmin(np.abs(nrm), axis=1)]
    e1 = axis - np.sum(axis * nrm, axis=1, keepdims=True) * nrm
    e1 /= np.linalg.norm(e1, axis=1, keepdims=True)
    return nrm, np.stack([e1, np.cross(nrm, e1)], axis=2)


def frame_blocks(S: sp.spmatrix, B: NDArray[np.float64]) -> sp.csr_matrix:
    """``S ⊗ frames``: a scalar sparse matrix lifted to tangent vectors in vertex frames.

    The (2n, 2n) matrix with 2 × 2 blocks ``S[i, j] B_iᵀ B_j`` (the columns of
    ``B_i`` span the tangent plane at i).

    Parameters
    ----------
    S : (n, n) sparse matrix
        A scalar matrix (e.g. the P1 mass or weak derivative).
    B : (n, 3, 2) float64
        Frames, as :func:`vertex_frames` returns them.

    Returns
    -------
    (2n, 2n) scipy.sparse.csr_matrix
        Units of S.

    Examples
    --------
    The identity lifts to the identity (the frames are orthonormal):

    >>> import numpy as np
    >>> import scipy.sparse as sp
    >>> import covder
    >>> from covder.fullres import frame_blocks, vertex_frames
    >>> B = vertex_frames(covder.shapes.icosphere(1))[1]
    >>> I2 = frame_blocks(sp.identity(42), B)
    >>> I2.shape, bool(np.allclose(I2.toarray(), np.eye(84)))
    ((84, 84), True)
    """
    S = S.tocoo()
    T = np.einsum("kci,kcj->kij", B[S.row], B[S.col]) * S.data[:, None, None]
    rows = 2 * S.row[:, None, None] + np.arange(2)[None, :, None]
    cols = 2 * S.col[:, None, None] + np.arange(2)[None, None, :]
    rows, cols = np.broadcast_arrays(rows, cols)
    n = 2 * S.shape[0]
    return sp.csr_matrix((T.ravel(), (rows.ravel(), cols.ravel())), shape=(n, n))


def skew_part(C: sp.spmatrix, weights: NDArray[np.float64]) -> sp.csr_matrix:
    """The skew-adjoint part ``½ (C − W⁻¹ Cᵀ W)`` of C in the inner product ``W = diag(weights)``.

    ``W C_s`` is exactly antisymmetric, so ``exp(t C_s)`` is a W-isometry (the
    stabilisation of the module docstring).

    Parameters
    ----------
    C : (n, n) sparse matrix
        A generator.
    weights : (n,) float64
        Positive weights of the inner product.

    Returns
    -------
    (n, n) scipy.sparse.csr_matrix
        Same shape and units as C.

    Raises
    ------
    ValueError
        When ``weights`` is not n positive numbers.

    Examples
    --------
    >>> import numpy as np
    >>> import scipy.sparse as sp
    >>> from covder.fullres import skew_part
    >>> C = sp.csr_matrix(np.array([[1.0, 2.0], [0.0, 3.0]]))
    >>> w = np.array([1.0, 2.0])
    >>> Cs = skew_part(C, w)
    >>> WC = np.diag(w) @ Cs.toarray()
    >>> bool(np.allclose(WC, -WC.T))
    True
    """
    w = np.asarray(weights, dtype=np.float64)
    if w.shape != (C.shape[0],) or not np.all(w > 0):
        raise ValueError(f"weights must be {C.shape[0]} positive numbers; got shape {w.shape}")
    C = sp.csr_matrix(C)
    return (0.5 * (C - sp.diags(1.0 / w) @ C.T @ sp.diags(w))).tocsr()


# --------------------------------------------------------------------------- P1 matrices
def p1_advection_matrices(mesh: Mesh, U: NDArray[np.float64]
                          ) -> tuple[sp.csr_matrix, sp.csr_matrix]:
    """The scalar P1 matrices of the weak directional derivative and the mass.

    ``N[i, j] = ∫ φ_i ⟨U, ∇φ_j⟩`` (units ``|U|`` · length) and the consistent mass
    ``M[i, j] = ∫ φ_i φ_j`` (length²). ``½ (N + Nᵀ)[i, j] = ½ ∫ ⟨U, ∇(φ_i φ_j)⟩``
    vanishes when U has continuous normal flux and no divergence.

    Parameters
    ----------
    mesh : Mesh
        The surface (n vertices).
    U : (m, 3) float64
        A tangent face field.

    Returns
    -------
    N : (n, n) scipy.sparse.csr_matrix
        The weak derivative.
    M : (n, n) scipy.sparse.csr_matrix
        The consistent mass.

    Examples
    --------
    The mass sums to the area; constants have zero derivative:

    >>> import numpy as np
    >>> import covder
    >>> from covder.fullres import p1_advection_matrices
    >>> mesh = covder.shapes.icosphere(2)
    >>> U = mesh.project_to_faces(np.cross(mesh.barycenters, [0.0, 0.0, 1.0]))
    >>> N, M = p1_advection_matrices(mesh, U)
    >>> N.shape, bool(np.isclose(M.sum(), mesh.total_area))
    ((162, 162), True)
    >>> bool(np.allclose(N @ np.ones(162), 0.0))
    True
    """
    F = mesh.faces
    A = mesh.face_areas
    ug = np.einsum("fc,fkc->fk", U, barycentric_gradients(mesh))  # ⟨U, ∇λ_k⟩ per face
    rows = np.repeat(F, 3, axis=1).ravel()
    cols = np.tile(F, (1, 3)).ravel()
    n = mesh.n_vertices
    # ∫_T φ_k = area / 3 and ∇φ_l is constant on T
    N = sp.csr_matrix(((A[:, None, None] / 3.0 * ug[:, None, :]).repeat(3, axis=1).ravel(),
                       (rows, cols)), shape=(n, n))
    Mv = (A[:, None, None] / 12.0 * (1.0 + np.eye(3))[None]).ravel()
    M = sp.csr_matrix((Mv, (rows, cols)), shape=(n, n))
    return N, M


def lumped_inverse_mass(M: sp.spmatrix, block: int = 2) -> sp.csr_matrix:
    """``M_L⁻¹`` of a scalar mass: the diagonal of inverse row sums, repeated per frame component.

    The row sum is a third of the incident faces' area for the P1 mass; each entry is
    repeated ``block`` times (the frame components).

    Parameters
    ----------
    M : (n, n) sparse matrix
        A scalar mass matrix.
    block : int
        Components per vertex (2 for tangent vectors in frames, 1 for functions).

    Returns
    -------
    (block n, block n) scipy.sparse.csr_matrix
        Diagonal, 1 / length².

    Examples
    --------
    >>> import numpy as np
    >>> import covder
    >>> from covder.fullres import lumped_inverse_mass, p1_advection_matrices
    >>> mesh = covder.shapes.icosphere(2)
    >>> M = p1_advection_matrices(mesh, np.zeros((320, 3)))[1]
    >>> L = lumped_inverse_mass(M)
    >>> L.shape, bool(np.isclose(np.sum(1.0 / L.diagonal()), 2 * mesh.total_area))
    ((324, 324), True)
    """
    return sp.diags(np.repeat(1.0 / np.asarray(M.sum(axis=1)).ravel(), block), format="csr")


def corrected_inverse_mass(M2: sp.spmatrix, inv_lumped: sp.spmatrix) -> sp.csr_matrix:
    """``Q = 2 M_L⁻¹ − M_L⁻¹ M M_L⁻¹``: one Richardson step from the lumped to the exact inverse.

    Sparse (2-ring), symmetric positive definite: the eigenvalues of ``M_L⁻¹ M`` lie
    in [1/4, 1]. As accurate as ``M⁻¹`` for the transport (module docstring), and a
    plain sparse matrix for ``expm_multiply``.

    Parameters
    ----------
    M2 : sparse matrix
        The mass (in frames: ``frame_blocks(M, B)``).
    inv_lumped : sparse matrix
        Its lumped inverse, :func:`lumped_inverse_mass`, of the same shape.

    Returns
    -------
    scipy.sparse.csr_matrix
        Same shape as M2; 1 / length².

    Examples
    --------
    Q is closer to the consistent inverse than the lumped one is:

    >>> import numpy as np
    >>> import covder
    >>> from covder.fullres import corrected_inverse_mass, lumped_inverse_mass
    >>> from covder.fullres import p1_advection_matrices
    >>> M = p1_advection_matrices(covder.shapes.icosphere(1), np.zeros((80, 3)))[1]
    >>> L = lumped_inverse_mass(M, block=1)
    >>> Q = corrected_inverse_mass(M, L)
    >>> exact = np.linalg.inv(M.toarray())
    >>> err = lambda A: np.linalg.norm(A.toarray() - exact)
    >>> bool(err(Q) < err(L))
    True
    """
    return (2.0 * inv_lumped - inv_lumped @ M2 @ inv_lumped).tocsr()


@dataclass(frozen=True)
class OperatorParts:
    """What a :class:`FullResolutionOperator` is made of (its ablations build their own).

    Parameters
    ----------
    matrix : scipy.sparse.csr_matrix
        On face frames (``on_vertices=False``) the generator C itself, with ``mass``
        the diagonal area inner product; on vertex frames the weak form N, the
        generator being ``Q N`` with ``Q = inverse_mass`` (or ``M⁻¹`` by sparse LU
        solves when ``inverse_mass`` is None, ``mass`` then the consistent M).
    frames : (m or n, 3, 2) float64
        The face or vertex frames of the unknowns.
    on_vertices : bool
        Vertex (P1) or face unknowns.
    skew : bool
        The matrix is skew in the inner product (stabilised).
    mass : scipy.sparse.csr_matrix or None
        The inner product the skew transport conserves (None: ``Q⁻¹``).
    inverse_mass : scipy.sparse.csr_matrix or None
        Q, when the generator is ``Q N`` with a sparse Q.

    Examples
    --------
    >>> import numpy as np
    >>> import covder
    >>> mesh = covder.shapes.icosphere(2)
    >>> U = mesh.project_to_faces(np.cross(mesh.barycenters, [0.0, 0.0, 1.0]))
    >>> parts = covder.FullResolutionOperator(mesh, U).parts
    >>> parts.on_vertices, parts.skew, parts.matrix.shape, parts.mass is None
    (True, True, (324, 324), True)
    """

    matrix: sp.csr_matrix
    frames: NDArray[np.float64]
    on_vertices: bool
    skew: bool
    mass: sp.csr_matrix | None
    inverse_mass: sp.csr_matrix | None = None


def _p1_parts(mesh: Mesh, U: NDArray[np.float64]) -> OperatorParts:
    """The library's operator: P1 Galerkin, skew, corrected mass (module docstring)."""
    N, M = p1_advection_matrices(mesh, U)
    N = (0.5 * (N - N.T)).tocsr()
    B = vertex_frames(mesh)[1]
    Q = corrected_inverse_mass(frame_blocks(M, B), lumped_inverse_mass(M))
    return OperatorParts(frame_blocks(N, B), B, on_vertices=True, skew=True, mass=None,
                         inverse_mass=Q)


# --------------------------------------------------------------------------- the object
DISCRETISATION_REMOVED = ("the library's full-resolution operator is the P1 Galerkin one, "
                          "skew-stabilised with the corrected mass; the paper's face operator, "
                          "the unstabilised one and the other masses are ablations: "
                          "covder.experiments.ablations.full_resolution_variant")


class FullResolutionOperator:
    """∇̃_U at full resolution for one direction field U, ready to apply and to exponentiate.

    By expm_multiply or Chebyshev; nothing dense of mesh size is formed: the P1
    Galerkin operator on vertex fields, skew-stabilised (an exact isometry, Lemma 4),
    with the corrected inverse mass (module docstring). Second order. It takes no
    basis, so no construction to follow (the docs' Discretisations page, "none").

    Parameters
    ----------
    mesh : Mesh
        The surface.
    U : (m, 3) float64
        Face field tangent to the faces.

    Attributes
    ----------
    matrix : scipy.sparse.csr_matrix
        The sparse weak form N, 2n × 2n (C itself for an ablation on face frames).
    mass : scipy.sparse.csr_matrix or None
        The sparse inner product conserved by the skew transport; None for the
        corrected mass, whose inner product is Q⁻¹.
    size : int
        Unknowns (2 per vertex).
    frames : (n or m, 3, 2) float64
        The frames of the unknowns.
    parts : OperatorParts
        What it is made of; the experiments' variants: :meth:`from_parts`.
    time_assemble : float
        Seconds spent assembling.

    Raises
    ------
    ValueError
        For something other than a Mesh, or a U that is not a tangent face field.
    TypeError
        For the removed keywords ``stabilise=``, ``discretisation=`` and ``mass=``.

    Examples
    --------
    >>> import numpy as np
    >>> import covder
    >>> mesh = covder.shapes.icosphere(2)
    >>> U = mesh.project_to_faces(np.cross(mesh.barycenters, [0.0, 0.0, 1.0]))
    >>> op = covder.FullResolutionOperator(mesh, U)
    >>> op
    FullResolutionOperator(vertex, skew=True, size=324)
    >>> op.skew_defect() < 1e-14
    True
    """

    @removed_keywords(stabilise=DISCRETISATION_REMOVED, discretisation=DISCRETISATION_REMOVED,
                      mass=DISCRETISATION_REMOVED)
    def __init__(self, mesh: Mesh, U: NDArray[np.float64]) -> None:
        check_mesh(mesh)
        U = mesh.check_face_field(U, "U")
        t0 = time.perf_counter()
        self._setup(mesh, _p1_parts(mesh, U), t0)

    @classmethod
    def from_parts(cls, mesh: Mesh, parts: OperatorParts,
                   t0: float | None = None) -> FullResolutionOperator:
        """An operator of any sparse discretisation (:class:`OperatorParts`).

        The experiments' ablations use it
        (:func:`covder.experiments.ablations.full_resolution_variant`).

        Parameters
        ----------
        mesh : Mesh
            The surface.
        parts : OperatorParts
            The matrices.
        t0 : float, optional
            The ``perf_counter`` at which its assembly began (for ``time_assemble``).

        Returns
        -------
        FullResolutionOperator

        Examples
        --------
        >>> import numpy as np
        >>> import covder
        >>> mesh = covder.shapes.icosphere(2)
        >>> U = mesh.project_to_faces(np.cross(mesh.barycenters, [0.0, 0.0, 1.0]))
        >>> op = covder.FullResolutionOperator(mesh, U)
        >>> same = covder.FullResolutionOperator.from_parts(mesh, op.parts)
        >>> x = np.ones(324)
        >>> same.size == op.size, bool(np.allclose(same.apply(x), op.apply(x)))
        (True, True)
        """
        op = cls.__new__(cls)
        op._setup(check_mesh(mesh), parts, time.perf_counter() if t0 is None else t0)
        return op

    def _setup(self, mesh: Mesh, parts: OperatorParts, t0: float) -> None:
        self._rho: float | None = None
        self._lu = None
        self._Q = parts.inverse_mass
        self.mesh = mesh
        self.parts = parts
        self.matrix = parts.matrix
        self.frames = parts.frames
        self.mass = parts.mass
        if not parts.on_vertices:
            self._gen: sp.spmatrix | spla.LinearOperator = self.matrix
        elif parts.inverse_mass is None:  # consistent: C = M⁻¹ N by sparse LU solves
            # M is SPD: a symmetric ordering without pivoting (measured at 20,484
            # unknowns: 3.8 M factor entries and 3x faster solves than COLAMD's 5.5 M)
            self._lu = spla.splu(parts.mass.tocsc(), permc_spec="MMD_AT_PLUS_A",
                                 diag_pivot_thresh=0.0, options={"SymmetricMode": True})
            n = self.matrix.shape[0]
            Nt = self.matrix.T.tocsr()
            self._gen = spla.LinearOperator(
                (n, n), dtype=np.float64,
                matvec=lambda x: self._lu.solve(self.matrix @ x),
                rmatvec=lambda x: Nt @ self._lu.solve(x, trans="T"))
        else:
            self._gen = (parts.inverse_mass @ self.matrix).tocsr()
        # the Chebyshev recurrence's product: Q (N x) for the corrected Q, whose product
        # Q N has about 1.5 times the entries of Q and N together (measured at 20,484
        # unknowns: 776 k against 275 k + 244 k)
        self._step = self._gen.__matmul__
        if parts.on_vertices and parts.inverse_mass is not None:
            Q, N = sp.csr_matrix(parts.inverse_mass), sp.csr_matrix(self.matrix)
            if Q.nnz + N.nnz < self._gen.nnz:
                self._step = lambda x: Q @ (N @ x)
        self.size = int(self.matrix.shape[0])
        self.time_assemble = time.perf_counter() - t0

    # ------------------------------------------------------------------ conversions
    def coefficients(self, V: NDArray[np.float64]) -> NDArray[np.float64]:
        """Coordinates of a face field in the operator's unknowns.

        Its frame coordinates (face unknowns), or the area-weighted average of the
        incident faces' vectors in each vertex frame (vertex unknowns).

        Parameters
        ----------
        V : (m, 3) float64
            A tangent face field.

        Returns
        -------
        (size,) float64

        Raises
        ------
        ValueError
            When V is not a tangent face field.

        Examples
        --------
        >>> import numpy as np
        >>> import covder
        >>> mesh = covder.shapes.icosphere(2)
        >>> U = mesh.project_to_faces(np.cross(mesh.barycenters, [0.0, 0.0, 1.0]))
        >>> op = covder.FullResolutionOperator(mesh, U)
        >>> a = op.coefficients(U)
        >>> a.shape, bool(np.linalg.norm(op.field(a) - U) < 0.05 * np.linalg.norm(U))
        ((324,), True)
        """
        mesh = self.mesh
        V = mesh.check_face_field(V, "V")
        if not self.parts.on_vertices:
            return np.einsum("fci,fc->fi", self.frames, V).ravel()
        acc = np.zeros((mesh.n_vertices, 3))
        wsum = np.zeros(mesh.n_vertices)
        for k in range(3):
            np.add.at(acc, mesh.faces[:, k], V * mesh.face_areas[:, None])
            np.add.at(wsum, mesh.faces[:, k], mesh.face_areas)
        return np.einsum("vci,vc->vi", self.frames, acc / wsum[:, None]).ravel()

    def field(self, a: NDArray[np.float64]) -> NDArray[np.float64]:
        """The (m, 3) face field of coordinates ``a``.

        Vertex unknowns: the mean of the three corner vectors, projected onto the face.

        Parameters
        ----------
        a : (size,) float64
            Coordinates.

        Returns
        -------
        (m, 3) float64
            Tangent to the faces.

        Raises
        ------
        ValueError
            When ``a`` does not have shape (size,).

        Examples
        --------
        >>> import numpy as np
        >>> import covder
        >>> mesh = covder.shapes.icosphere(2)
        >>> U = mesh.project_to_faces(np.cross(mesh.barycenters, [0.0, 0.0, 1.0]))
        >>> op = covder.FullResolutionOperator(mesh, U)
        >>> op.field(np.zeros(op.size)).shape
        (320, 3)
        """
        a = np.asarray(a, dtype=np.float64)
        if a.shape != (self.size,):
            raise ValueError(f"coefficients must have shape ({self.size},); got {a.shape}")
        X = np.einsum("kci,ki->kc", self.frames, a.reshape(-1, 2))
        if not self.parts.on_vertices:
            return X
        return self.mesh.project_to_faces(X[self.mesh.faces].mean(axis=1))

    def norm(self, a: NDArray[np.float64]) -> float:
        """The operator's own L² norm ``sqrt(aᵀ M a)``, which the skew transport conserves exactly.

        M = diag(area) (face unknowns), the consistent or lumped mass, or ``Q⁻¹`` for the
        corrected mass (by conjugate gradients to 1e-12; Q is well conditioned).

        Parameters
        ----------
        a : (size,) float64
            Coordinates.

        Returns
        -------
        float
            Units length · ``|V|``.

        Raises
        ------
        RuntimeError
            When conjugate gradients on Q do not converge (Q is SPD with condition
            number ≤ 4: not expected).

        Examples
        --------
        >>> import numpy as np
        >>> import covder
        >>> mesh = covder.shapes.icosphere(2)
        >>> U = mesh.project_to_faces(np.cross(mesh.barycenters, [0.0, 0.0, 1.0]))
        >>> op = covder.FullResolutionOperator(mesh, U)
        >>> a = op.coefficients(U)
        >>> b = op.transport_coefficients(a, 1.0)
        >>> bool(np.isclose(op.norm(b), op.norm(a), rtol=1e-10))
        True
        """
        a = np.asarray(a, dtype=np.float64)
        if self.mass is not None:
            return float(np.sqrt(a @ (self.mass @ a)))
        d = self._Q.diagonal()
        y, info = spla.cg(self._Q, a, rtol=1e-12, atol=0.0, M=sp.diags(1.0 / d))
        if info != 0:  # pragma: no cover - Q is SPD with condition number <= 4
            raise RuntimeError(f"conjugate gradients on Q did not converge ({info})")
        return float(np.sqrt(max(a @ y, 0.0)))

    # ------------------------------------------------------------------ action
    def apply(self, a: NDArray[np.float64]) -> NDArray[np.float64]:
        """Coordinates of ∇̃_U V for coordinates ``a`` of V: ``C a`` (``M⁻¹ N a``).

        Parameters
        ----------
        a : (size,) float64
            Coordinates of V.

        Returns
        -------
        (size,) float64
            Units ``|U|`` ``|V|`` / length.

        Examples
        --------
        For the rotation about z, ∇_U U = −(x, y, 0) tangentially:

        >>> import numpy as np
        >>> import covder
        >>> mesh = covder.shapes.icosphere(2)
        >>> U = mesh.project_to_faces(np.cross(mesh.barycenters, [0.0, 0.0, 1.0]))
        >>> op = covder.FullResolutionOperator(mesh, U)
        >>> W = op.field(op.apply(op.coefficients(U)))
        >>> exact = -mesh.project_to_faces(mesh.barycenters * [1.0, 1.0, 0.0])
        >>> bool(np.linalg.norm(W - exact) < 0.1 * np.linalg.norm(exact))
        True
        """
        return self._gen @ np.asarray(a, dtype=np.float64)

    def skew_defect(self) -> float:
        """``‖MC + (MC)ᵀ‖_F / ‖MC‖_F``: 0 (to round-off) for a skew operator.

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
        >>> op = covder.FullResolutionOperator(mesh, U)
        >>> op.skew_defect()
        0.0
        """
        MC = self.matrix if self.parts.on_vertices else self.mass @ self.matrix
        return float(sp.linalg.norm(MC + MC.T) / sp.linalg.norm(MC))

    def spectral_radius(self) -> float:
        """ρ(C) by ARPACK (largest magnitude, relative tolerance 1e-3); cached.

        For the skew C it bounds the imaginary eigenvalues ±iρ.

        Returns
        -------
        float
            1 / time.

        Examples
        --------
        >>> import numpy as np
        >>> import covder
        >>> mesh = covder.shapes.icosphere(2)
        >>> U = mesh.project_to_faces(np.cross(mesh.barycenters, [0.0, 0.0, 1.0]))
        >>> op = covder.FullResolutionOperator(mesh, U)
        >>> bool(1.0 < op.spectral_radius() < 10.0)
        True
        """
        if self._rho is None:
            ev = spla.eigs(self._gen, k=1, which="LM", tol=1e-3, v0=np.ones(self.size),
                           return_eigenvectors=False)
            self._rho = float(np.abs(ev).max())
        return self._rho

    def transport_coefficients(self, a: NDArray[np.float64], t: float, *,
                               num: int | None = None,
                               method: str = "auto") -> NDArray[np.float64]:
        """``exp(t C) a``, or its values at ``num`` equally spaced times from 0 to t.

        Parameters
        ----------
        a : (size,) float64
            Coordinates of V.
        t : float
            Flow time.
        num : int, optional
            At least 2: the values at ``num`` times ``linspace(0, t, num)``.
        method : {"auto", "expm_multiply", "chebyshev"}
            ``"expm_multiply"`` (Al-Mohy & Higham 2011, scipy; any C),
            ``"chebyshev"`` (only for a skew operator: C is M-skew with spectrum in
            ``i[-ρ, ρ]``, and ``exp(tC) = J₀(τ) + 2 Σ_k J_k(τ) W_k`` with ``τ = tρ``,
            ``W_{k+1} = (2/ρ) C W_k + W_{k-1}`` (Jacobi–Anger; real arithmetic),
            about ``τ + 10 τ^(1/3) + 40`` products for all the ``num`` times together:
            for the consistent mass every product is a sparse solve, and
            expm_multiply's 1-norm estimates of C cost several τ of them)
            or ``"auto"`` (Chebyshev for every skew operator, expm_multiply otherwise).

        Returns
        -------
        (size,) or (num, size) float64

        Raises
        ------
        ValueError
            For a non-finite ``t``, an unknown ``method``, ``a`` of the wrong shape,
            ``num < 2``, or ``"chebyshev"`` on an operator that is not skew.

        Examples
        --------
        >>> import numpy as np
        >>> import covder
        >>> mesh = covder.shapes.icosphere(2)
        >>> U = mesh.project_to_faces(np.cross(mesh.barycenters, [0.0, 0.0, 1.0]))
        >>> op = covder.FullResolutionOperator(mesh, U)
        >>> a = op.coefficients(U)
        >>> op.transport_coefficients(a, 1.0).shape, op.transport_coefficients(a, 1.0, num=3).shape
        ((324,), (3, 324))
        >>> c = op.transport_coefficients(a, 1.0, method="chebyshev")
        >>> bool(np.allclose(c, op.transport_coefficients(a, 1.0)))
        True
        """
        t = check_time(t)
        check_choice(method, TRANSPORT_METHODS, "method")
        a = np.asarray(a, dtype=np.float64)
        if a.shape != (self.size,):
            raise ValueError(f"coefficients must have shape ({self.size},); got {a.shape}")
        if num is not None and int(num) < 2:
            raise ValueError(f"num must be at least 2; got {num}")
        skew = self.parts.skew
        if method == "auto":
            method = "chebyshev" if skew else "expm_multiply"
        if method == "chebyshev":
            if not skew:
                raise ValueError("method='chebyshev' needs a skew operator (an M-skew C)")
            return self._chebyshev(a, t, num)
        # C_s is M-skew, so trace(C_s) = 0; for the others the shift only affects cost
        trace = 0.0 if isinstance(self._gen, spla.LinearOperator) else None
        if num is None:
            return spla.expm_multiply(t * self._gen, a, traceA=trace)
        return spla.expm_multiply(self._gen, a, start=0.0, stop=t, num=int(num),
                                  endpoint=True, traceA=trace)

    def _chebyshev(self, a: NDArray, t: float, num: int | None,
                   tol: float = 1e-15, block: int = 64) -> NDArray[np.float64]:
        from scipy.special import jv

        # 2 % above the ARPACK estimate: the expansion converges for any ρ (e^{iτx}
        # is entire), a slightly low estimate only costs terms
        rho = 1.02 * self.spectral_radius()
        times = np.array([t]) if num is None else np.linspace(0.0, t, int(num))
        taus = np.abs(times) * rho
        tau = float(taus.max())
        kmax = int(tau + 10.0 * tau ** (1 / 3) + 40)
        # One recurrence for every time: exp(t_j C) a = Σ_k c_jk W_k with the same
        # W_k = i^k T_k(C / iρ) a and c_jk = (2 - δ_k0) J_k(t_j ρ) sign(t)^k, so the
        # products are those of the largest time alone (stepping from time to time
        # would pay the ~10 τ^(1/3) + 40 tail terms once per step); the W_k are
        # combined with the coefficients a block at a time (one GEMM per block).
        ks = np.arange(kmax + 1)
        coef = jv(ks[None, :], taus[:, None]) * np.sign(t) ** ks
        coef[:, 1:] *= 2.0
        # the stop test's norm: the mass's diagonal (a norm equivalent to the
        # operator's, without a solve per term for the corrected mass)
        d = self.mass.diagonal() if self.mass is not None else 1.0 / self._Q.diagonal()

        def wnorm(x: NDArray) -> float:
            return float(np.sqrt(d @ (x * x)))

        scale = wnorm(a) + 1e-300
        out = np.zeros((times.size, a.size))
        buf = np.empty((min(block, kmax + 1), a.size))
        buf[0] = a
        w_prev, w = a, self._step(a) / rho
        n, k0, k = 1, 0, 1
        while True:
            buf[n] = w
            n += 1
            done = k == kmax or (k > tau and abs(coef[-1, k]) * wnorm(w) < tol * scale)
            if n == buf.shape[0] or done:
                # the early times' J_k(τ_j) have died out (|W_k| ≤ |a| for the M-skew
                # C): only the times from the first still above 1e-3 tol take the block
                c = coef[:, k0:k0 + n]
                j0 = int(np.argmax(np.abs(c).max(axis=1) > 1e-3 * tol))
                out[j0:] += c[j0:] @ buf[:n]
                k0, n = k0 + n, 0
            if done:
                break
            w_next = self._step(w)
            w_next *= 2.0 / rho
            w_next += w_prev
            w_prev, w = w, w_next
            k += 1
        if num is not None:
            out[0] = a  # t = 0 exactly (J_0(0) = 1, J_k(0) = 0)
        return out[0] if num is None else out

    def transport(self, V: NDArray[np.float64], t: float) -> NDArray[np.float64]:
        """``Γ̃_{U,t}(V) = exp(t ∇̃_U) V`` (eq. 12) as an (m, 3) face field.

        Parameters
        ----------
        V : (m, 3) float64
            A tangent face field.
        t : float
            Flow time.

        Returns
        -------
        (m, 3) float64
            Tangent to the faces, units of V.

        Examples
        --------
        >>> import numpy as np
        >>> import covder
        >>> mesh = covder.shapes.icosphere(2)
        >>> U = mesh.project_to_faces(np.cross(mesh.barycenters, [0.0, 0.0, 1.0]))
        >>> op = covder.FullResolutionOperator(mesh, U)
        >>> op.transport(U, 0.5).shape
        (320, 3)
        """
        return self.field(self.transport_coefficients(self.coefficients(V), t))

    def __repr__(self) -> str:
        where = "vertex" if self.parts.on_vertices else "face"
        return (f"FullResolutionOperator({where}, skew={self.parts.skew}, size={self.size})")


@removed_keywords(stabilise=DISCRETISATION_REMOVED, discretisation=DISCRETISATION_REMOVED,
                  mass=DISCRETISATION_REMOVED)
def full_resolution_transport(
    mesh: Mesh, U: NDArray[np.float64], V: NDArray[np.float64], t: float
) -> NDArray[np.float64]:
    """Parallel transport ``Γ̃_{U,t}(V) = exp(t ∇̃_U) V`` (eq. 12) at full resolution.

    The face field V is carried along U for time t with the sparse full-resolution
    ∇̃_U of :class:`FullResolutionOperator` and expm_multiply: V at ``Φ^t_U(p)``
    carried back to p. No basis is involved.

    Parameters
    ----------
    mesh : Mesh
        The surface.
    U, V : (m, 3) float64
        Tangent face fields: the flow and the transported field.
    t : float
        Flow time.

    Returns
    -------
    (m, 3) float64
        Tangent to the faces, units of V.

    Raises
    ------
    ValueError
        For fields that are not tangent or a non-finite ``t``.
    TypeError
        For the removed keywords ``stabilise=``, ``discretisation=`` and ``mass=``.

    Examples
    --------
    >>> import numpy as np
    >>> import covder
    >>> mesh = covder.shapes.icosphere(2)
    >>> U = mesh.project_to_faces(np.cross(mesh.barycenters, [0.0, 0.0, 1.0]))
    >>> covder.full_resolution_transport(mesh, U, U, 0.5).shape
    (320, 3)
    """
    return FullResolutionOperator(mesh, U).transport(V, t)


@removed_keywords(stabilise=DISCRETISATION_REMOVED, discretisation=DISCRETISATION_REMOVED,
                  mass=DISCRETISATION_REMOVED)
def full_resolution_advection(
    mesh: Mesh, U: NDArray[np.float64], f: NDArray[np.float64], t: float
) -> NDArray[np.float64]:
    """Advection of a face function along U: ``f ∘ Φ^t_U ≈ exp(t D_U) f``.

    The scalar analogue of :func:`full_resolution_transport` (solves
    ∂_t g = ⟨U, ∇g⟩, g(0) = f): the skew P1 Galerkin ``Q N``
    (:func:`p1_advection_matrices`, corrected inverse mass) on the area-weighted
    vertex average of f, returned as the mean of the three corners.

    Parameters
    ----------
    mesh : Mesh
        The surface.
    U : (m, 3) float64
        A tangent face field.
    f : (m,) float64
        A face function.
    t : float
        Flow time.

    Returns
    -------
    (m,) float64
        In the units of f.

    Raises
    ------
    ValueError
        For a U that is not tangent, an f of the wrong shape or a non-finite ``t``.
    TypeError
        For the removed keywords ``stabilise=``, ``discretisation=`` and ``mass=``.

    Examples
    --------
    The height z is invariant under the rotation about the z axis:

    >>> import numpy as np
    >>> import covder
    >>> mesh = covder.shapes.icosphere(2)
    >>> U = mesh.project_to_faces(np.cross(mesh.barycenters, [0.0, 0.0, 1.0]))
    >>> z = mesh.barycenters[:, 2]
    >>> g = covder.full_resolution_advection(mesh, U, z, 1.0)
    >>> g.shape, bool(np.abs(g - z).max() < 0.05)
    ((320,), True)
    """
    check_mesh(mesh)
    U = mesh.check_face_field(U, "U")
    f = mesh.check_face_function(f, "f")
    t = check_time(t)
    N, M = p1_advection_matrices(mesh, U)
    N = (0.5 * (N - N.T)).tocsr()
    wsum = np.zeros(mesh.n_vertices)
    acc = np.zeros(mesh.n_vertices)
    for k in range(3):
        np.add.at(acc, mesh.faces[:, k], f * mesh.face_areas)
        np.add.at(wsum, mesh.faces[:, k], mesh.face_areas)
    Q = corrected_inverse_mass(M, lumped_inverse_mass(M, block=1))
    out = spla.expm_multiply(t * (Q @ N).tocsr(), acc / wsum)
    return out[mesh.faces].mean(axis=1)
