"""The design energies as quadratic forms in a VectorBasis (Sections 4.2 and 5.2), shared
by vector-field design and the connection Laplacian.

Every design energy is a quadratic form in the coefficients ``a`` of ``V = Σ a_i Ψ_i``
in a :class:`~covder.basis.VectorBasis` (orthonormal: ``∫|V|² = aᵀa``), so every design
problem is a symmetric eigenproblem ``Q a = λ a`` (the basis Gram matrix is the
identity to round-off) and the returned *energies* are Rayleigh quotients
``aᵀQa / aᵀa`` — energy per unit ``∫|V|²``, in units of 1 / length².

The pointwise Jacobian
----------------------
The paper's reduced covariant derivative (eq. 10 with the scalar basis Φ of Section
5.1) is ``∇̃_U V = P_f Π(D̃_U Π v_c)_c``: project each ambient component ``v_c`` of V on
Φ, differentiate it with ``D̃_U f = ⟨∇̃f, U⟩``, project again, then onto the face. The
gradient ∇̃ is the basis's own (:func:`covder.operators.scalar_gradients`): the paper's
``∇ A`` (:func:`covder.face_gradient`) for a Hodge basis, the exact gradient of the P1
functions for a P1 one — the gradient of ∇̃_U, so these energies are those of the
library's covariant derivative in either construction. Taking for U the three
tangential coordinate directions ``E_d = P_f e_d`` (the gradients of x, y, z;
``Σ_d E_d E_dᵀ = P_f``, a Parseval frame of every tangent plane, smooth and defined
everywhere) gives the
*ambient Jacobian*

    J_cd = Π(⟨∇̃ Π v_c, e_d⟩),      column d of J = ∇̃_{E_d} V before P_f,

one smooth face function per (c, d). In face f with any orthonormal frame
``(e_1, e_2)`` of its plane the discrete ∇V is the 2 × 2 matrix

    M_ab = ⟨e_b, J e_a⟩ = ⟨∇̃_{e_a} V, e_b⟩          (a, b ∈ {1, 2}),

and the pointwise energies are area-weighted face sums of its invariants:

* Dirichlet ``E_D = ∫‖∇V‖² = Σ_f area_f ‖M‖_F²`` (Section 5.2, Figures 11–12);
* Killing ``E_K = ∫‖∇V + (∇V)ᵀ‖² = Σ_f area_f ‖M + Mᵀ‖_F²`` (Figure 5);
* as-gradient ``E_G = ∫‖∇V - (∇V)ᵀ‖² = Σ_f area_f ‖M - Mᵀ‖_F² = 2 ∫ curl² V`` (Figure 9).

They are invariant to the choice of face frames exactly (pointwise), and
``‖M‖² = (‖M + Mᵀ‖² + ‖M - Mᵀ‖²) / 4``. With the Parseval frame the Dirichlet form is
also, to 2e-5 relative on the sphere (measured, levels 3–5),
``Σ_d ∫|∇̃_{E_d} V|²`` of the library's :func:`covder.covariant_derivative`.
A per-face *orthonormal frame field* (E_1, E_2 = J E_1) instead of the Parseval frame —
:func:`frame_dirichlet_matrix` — depends on the frame through the reduced projection:
every frame field on the sphere is singular somewhere, Π smears the jump, and the
six smallest energies spread over 0.982–1.0017 (level 4, N_f = 100; the Parseval
form gives 0.9989 / 1.0009).

Without a scalar basis (``basis.n_scalar is None``) J is the face gradient of the raw
piecewise-constant components (no Π): that converges like h (sphere smallest energy
1.0074 / 1.0036 / 1.0016 at levels 3 / 4 / 5) against h² with the reduced Jacobian
(0.9956 / 0.9989 / 0.99972, N_f = 100).

Two energy forms
----------------
``"pointwise"`` is the Jacobian form above (:func:`energy_matrices`), for any basis;
``"bochner"`` the Weitzenböck form of a P1 basis (:func:`bochner_energy_matrices`: no
scalar basis, so nothing to converge in N_f; right for raw scans and for open surfaces,
where the components' Neumann projection converges slowly at the boundary). The design
solvers and the connection Laplacian follow the basis (:func:`design_energies`,
:func:`energy_form`: Bochner for a tangential P1 basis of an open mesh, pointwise
otherwise); the other form is passed as ``energies=``. The paper's own energy, the
Hilbert–Schmidt norm of the k × k matrix of ∇V (its 0.9515 on the sphere), is an
ablation: :func:`covder.experiments.ablations.operator_energy_matrices`.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
from numpy.typing import NDArray

from covder.core.dec import star0
from covder.core.measures import angle_defects
from covder.core.mesh import Mesh
from covder.core.operators import face_frames, face_gradient
from covder.reduced.basis import COEXACT, HARMONIC, ScalarBasis, VectorBasis
from covder.reduced.operators import (
    face_chunks,
    reduced_directional_matrix,
    scalar_gradient_factors,
    scalar_gradients,
)

#: faces per chunk of the sums over faces of the reduced Jacobian (its working set is
#: a (chunk, 3, N_f) gradient block, not the (F, 3, N_f) gradients)
FACE_CHUNK = 2048
#: a face chunk of a P1 basis takes the vertex route of the reduced Jacobian when its
#: corners number at most this many per face (about 0.5 on a locally ordered mesh)
VERTEX_SHARE = 0.75

#: what replaces the removed ``energy=`` keyword (its message)
ENERGY_REMOVED = ("the energy form follows the basis (design_energies: the Bochner form for a "
                  "tangential P1 basis of an open mesh, the pointwise Jacobian otherwise); "
                  "for the other form pass energies=bochner_energy_matrices(basis) or "
                  "energies=energy_matrices(basis); the paper's Hilbert-Schmidt energy is "
                  "covder.experiments.ablations.operator_energy_matrices")


def energy_form(basis: VectorBasis) -> str:
    """The energy form ``basis`` follows.

    ``"bochner"`` for a tangential P1 basis of an open mesh (its Neumann-projected
    components converge slowly at the boundary), ``"pointwise"`` otherwise (module
    docstring): read from the basis's construction and boundary, never asked.

    Parameters
    ----------
    basis : VectorBasis
        The basis.

    Returns
    -------
    str
        ``"bochner"`` or ``"pointwise"``.

    Examples
    --------
    >>> import covder
    >>> from covder.design import energy_form
    >>> energy_form(covder.VectorBasis(covder.shapes.icosphere(2), 8, n_scalar=20))
    'pointwise'
    >>> energy_form(covder.VectorBasis(covder.shapes.hemisphere(2), 8, n_scalar=20))
    'bochner'
    """
    open_tangential = (not basis.mesh.closed and basis.construction == "p1"
                       and basis.boundary == "tangential")
    return "bochner" if open_tangential else "pointwise"


def design_energies(basis: VectorBasis) -> EnergyMatrices:
    """The :class:`EnergyMatrices` of ``basis`` in its own form (:func:`energy_form`).

    :func:`bochner_energy_matrices` or :func:`energy_matrices`: the design solvers'
    and the connection Laplacian's default, following the basis's construction.

    Parameters
    ----------
    basis : VectorBasis
        The basis.

    Returns
    -------
    EnergyMatrices

    Raises
    ------
    ValueError
        As :func:`energy_matrices` or :func:`bochner_energy_matrices`.

    Examples
    --------
    >>> import numpy as np
    >>> import covder
    >>> basis = covder.VectorBasis(covder.shapes.icosphere(2), 8, n_scalar=20)
    >>> E = covder.design.design_energies(basis)
    >>> E.size, E.n_scalar
    (8, 20)
    """
    if energy_form(basis) == "bochner":
        return bochner_energy_matrices(basis)
    return energy_matrices(basis)


# =========================================================================== Jacobians
def _derivative_matrices(sb: ScalarBasis) -> NDArray[np.float64]:
    """(3, N_f, N_f): ``Dh[d] = Φᵀ A ∂_d Φ``, Π ∂_d on Φ with the basis's own gradient."""
    mesh = sb.mesh
    n = sb.size
    if sb.construction == "p1":
        # ⟨∇φ, e_d⟩ = ⟨∇φ, P_f e_d⟩ (∇φ is tangent): D̂ of the tangent direction field,
        # assembled over the vertices (reduced_directional_matrix)
        return np.stack([reduced_directional_matrix(sb, mesh.project_to_faces(
            np.broadcast_to(e, (mesh.n_faces, 3)))) for e in np.eye(3)])
    G, X = scalar_gradient_factors(sb)
    Phi = sb.functions
    a = mesh.face_areas
    Dh = np.zeros((3, n, n))  # summed over face chunks: no (F, 3, N) gradients
    for sl in face_chunks(mesh.n_faces, FACE_CHUNK):
        g = (G[3 * sl.start:3 * sl.stop] @ X).reshape(-1, 3, n)
        g *= a[sl, None, None]
        Dh += (Phi[sl].T @ g.reshape(-1, 3 * n)).reshape(n, 3, n).transpose(1, 0, 2)
    return Dh


def _jacobian_coefficients(mesh: Mesh, sb: ScalarBasis, comp: NDArray[np.float64]
                           ) -> NDArray[np.float64]:
    """(N_f, 9 s): scalar coefficients of J_cd for s fields with component coefficients
    ``comp`` (3, N_f, s), column block ``3 c + d``: ``Φᵀ A ∂_d (Φ comp_c)``."""
    Phi = sb.functions
    a = sb.mesh.face_areas
    n = sb.size
    s = comp.shape[2]
    if 4 * s < n:
        # few fields (field_energies: s = 1): differentiate the s projected components
        # themselves, ~12 F N s flops, instead of assembling Π ∂_d on all of Φ, ~3 F N²
        C = comp.transpose(1, 0, 2).reshape(n, 3 * s)
        G, Y = scalar_gradient_factors(sb, C)  # [vertex or face, (c, i)]
        B = np.zeros((n, 9 * s))
        for sl in face_chunks(sb.mesh.n_faces, FACE_CHUNK):
            g = (G[3 * sl.start:3 * sl.stop] @ Y).reshape(-1, 3, 3, s)  # [f, d, c, i]
            g *= a[sl, None, None, None]
            B += Phi[sl].T @ g.transpose(0, 2, 1, 3).reshape(-1, 9 * s)
        return B
    Dh = _derivative_matrices(sb)
    return np.concatenate([Dh[d] @ comp[c] for c in range(3) for d in range(3)], axis=1)


def _ambient_jacobians(
    mesh: Mesh, sb: ScalarBasis | None, comp: NDArray[np.float64] | None,
    components: list[NDArray[np.float64]] | None, chunk: int,
) -> Iterator[tuple[slice, NDArray[np.float64]]]:
    """Yield ``(faces, J)`` over face chunks, J (mb, 9, s) with ``J[f, 3 c + d, i]`` the
    ambient Jacobian ``J_cd`` of field i. Reduced (``sb``, ``comp`` (3, N_f, s)) or
    full resolution (``components``: the fields' three ambient components, (m, s) each)."""
    m = mesh.n_faces
    if sb is None:
        G = face_gradient(mesh)
        s = components[0].shape[1]
        comps = [np.ascontiguousarray(x) for x in components]
        for sl in face_chunks(m, chunk):
            J = np.stack([(G[3 * sl.start:3 * sl.stop] @ comps[c]).reshape(-1, 3, s)
                          for c in range(3)], axis=1)
            yield sl, J.reshape(-1, 9, s)
        return
    B = _jacobian_coefficients(mesh, sb, comp)
    s = comp.shape[2]
    p1 = sb.construction == "p1"
    if p1:
        # Φ = A_avg Xv L⁻ᵀ: a face row of Φ B is the mean of its corners' rows of
        # Xv (L⁻ᵀ B), and a chunk of faces has about half as many corners (V ≈ F / 2)
        Xv = np.ascontiguousarray(sb.vertex_eigenvectors)
        Bv = sla.solve_triangular(sb.cholesky.T, B, lower=False) / 3.0
    for sl in face_chunks(m, chunk):
        corners = mesh.faces[sl]
        if p1:
            verts, inv = np.unique(corners, return_inverse=True)
        if p1 and verts.size <= VERTEX_SHARE * corners.shape[0]:
            mb = corners.shape[0]
            mean = sp.csr_matrix((np.ones(3 * mb), inv.ravel(), np.arange(0, 3 * mb + 1, 3)),
                                 shape=(mb, verts.size))  # one pass (a gather is three)
            J = mean @ (Xv[verts] @ Bv)
        else:  # a Hodge basis, or faces whose corners are scattered (their ordering)
            J = sb.functions[sl] @ B
        yield sl, J.reshape(-1, 9, s)


def _frame_weights(e1: NDArray[np.float64], e2: NDArray[np.float64]) -> NDArray[np.float64]:
    """(mb, 4, 9): rows ``M_11, M_22, M_12 + M_21, M_12 - M_21`` of ``M_ab = ⟨e_b, J e_a⟩``
    as weights on ``J[f, 3 c + d]``."""
    o = lambda x, y: (x[:, :, None] * y[:, None, :]).reshape(-1, 9)  # noqa: E731  [c, d]
    a, b = o(e2, e1), o(e1, e2)
    return np.stack([o(e1, e1), o(e2, e2), a + b, a - b], axis=1)


def _tangent_jacobians(
    mesh: Mesh, sb: ScalarBasis | None, comp: NDArray[np.float64] | None,
    components: list[NDArray[np.float64]] | None, chunk: int,
) -> Iterator[tuple[slice, NDArray[np.float64]]]:
    """Yield ``(faces, M)`` over face chunks, M (2, 2, mb, s) with
    ``M[a, b] = ⟨e_b, J e_a⟩``. Reduced (``sb``, ``comp`` (3, N_f, s)) or full
    resolution (``components``: the fields' three ambient components, (m, s) each)."""
    e1, e2 = (np.ascontiguousarray(e) for e in face_frames(mesh).transpose(1, 0, 2))
    for sl, J in _ambient_jacobians(mesh, sb, comp, components, chunk):
        R = np.matmul(_frame_weights(e1[sl], e2[sl]), J)  # [f, q, i]
        M = np.empty((2, 2) + R[:, 0].shape)
        M[0, 0], M[1, 1] = R[:, 0], R[:, 1]
        M[0, 1] = 0.5 * (R[:, 2] + R[:, 3])
        M[1, 0] = 0.5 * (R[:, 2] - R[:, 3])
        yield sl, M


@dataclass(frozen=True)
class EnergyMatrices:
    """The pointwise design energies of a basis as k × k symmetric matrices.

    For ``V = Σ a_i Ψ_i``: ``∫‖∇V‖² = aᵀ dirichlet a``, ``∫‖∇V + ∇Vᵀ‖² = aᵀ killing a``,
    ``∫‖∇V - ∇Vᵀ‖² = aᵀ antisymmetric a`` (see the module docstring; units
    ``|V|²`` / length²), and ``∫|ΠV|² = aᵀ represented a`` (the mass the reduced Jacobian
    sees; the identity at full resolution).

    Parameters
    ----------
    dirichlet, killing, antisymmetric : (k, k) float64
        The three energy forms.
    represented : (k, k) float64
        The represented mass.
    n_scalar : int or None
        N_f of the scalar basis they were assembled with (None: full resolution or
        the Bochner form).

    Examples
    --------
    >>> import numpy as np
    >>> import covder
    >>> basis = covder.VectorBasis(covder.shapes.icosphere(2), 8, n_scalar=20)
    >>> E = covder.design.energy_matrices(basis)
    >>> E.dirichlet.shape, bool(np.allclose(E.killing, E.killing.T))
    ((8, 8), True)
    """

    dirichlet: NDArray[np.float64]
    killing: NDArray[np.float64]
    antisymmetric: NDArray[np.float64]
    represented: NDArray[np.float64]
    n_scalar: int | None

    @property
    def size(self) -> int:
        """k, the number of fields the forms are for.

        Returns
        -------
        int

        Examples
        --------
        >>> import numpy as np
        >>> import covder
        >>> basis = covder.VectorBasis(covder.shapes.icosphere(2), 8, n_scalar=20)
        >>> covder.design.energy_matrices(basis).size
        8
        """
        return int(self.dirichlet.shape[0])

    def energy(self, name: str) -> NDArray[np.float64]:
        """The matrix called ``name``.

        Parameters
        ----------
        name : {"dirichlet", "killing", "antisymmetric"}
            The energy.

        Returns
        -------
        (k, k) float64

        Raises
        ------
        ValueError
            For another name.

        Examples
        --------
        >>> import numpy as np
        >>> import covder
        >>> basis = covder.VectorBasis(covder.shapes.icosphere(2), 8, n_scalar=20)
        >>> E = covder.design.energy_matrices(basis)
        >>> E.energy("killing") is E.killing
        True
        """
        if name not in ("dirichlet", "killing", "antisymmetric"):
            raise ValueError(f"unknown energy {name!r}; choose dirichlet, killing or "
                             f"antisymmetric")
        return getattr(self, name)

    def truncated(self, size: int) -> EnergyMatrices:
        """The forms of the leading ``size`` fields (spans are nested).

        Parameters
        ----------
        size : int
            How many leading fields.

        Returns
        -------
        EnergyMatrices

        Examples
        --------
        >>> import numpy as np
        >>> import covder
        >>> basis = covder.VectorBasis(covder.shapes.icosphere(2), 8, n_scalar=20)
        >>> E = covder.design.energy_matrices(basis)
        >>> E3 = E.truncated(3)
        >>> E3.size, bool(np.array_equal(E3.dirichlet, E.dirichlet[:3, :3]))
        (3, True)
        """
        s = slice(0, int(size))
        return EnergyMatrices(self.dirichlet[s, s], self.killing[s, s],
                              self.antisymmetric[s, s], self.represented[s, s], self.n_scalar)


def energy_matrices(basis: VectorBasis, *, weights: NDArray[np.float64] | None = None,
                    chunk: int = 2048) -> EnergyMatrices:
    """Assemble the pointwise Dirichlet, Killing and as-gradient forms of ``basis``.

    The Jacobian uses the basis's own gradient (it follows the construction,
    :func:`covder.operators.scalar_gradients`). Cost: ``Π ∂_d`` on Φ (three N_f × N_f
    matrices, for a P1 basis assembled over the vertices), one (m × N_f)(N_f × 9k)
    product — for a P1 basis over each face chunk's corners instead, about m / 2
    rows, as Φ is the face average of vertex functions — and three symmetric
    rank-k updates of 4m rows in all, in face chunks of ``chunk`` (memory
    ~ 17 · chunk · k doubles).

    Parameters
    ----------
    basis : VectorBasis
        k fields, with a scalar basis (reduced Jacobian) or without (full
        resolution).
    weights : (m,) float64, optional
        Non-negative per-face weights multiplying the area in the three energy
        integrals (not in ``represented``), e.g. 0 near the creases of a developable
        surface to let a field turn there freely.
    chunk : int
        Faces per chunk.

    Returns
    -------
    EnergyMatrices
        Units 1 / length² per unit ``∫|V|²``.

    Raises
    ------
    ValueError
        When N_D ≥ 3 (N_f - 1) (:func:`check_sizes`), or for negative or misshapen
        ``weights``.

    Examples
    --------
    On the unit sphere the smallest Dirichlet energies are 1 (six-fold):

    >>> import numpy as np
    >>> import covder
    >>> basis = covder.VectorBasis(covder.shapes.icosphere(2), 8, n_scalar=20)
    >>> E = covder.design.energy_matrices(basis)
    >>> np.round(np.linalg.eigvalsh(E.dirichlet)[:6], 1)
    array([1., 1., 1., 1., 1., 1.])
    """
    mesh = basis.mesh
    k = basis.size
    check_sizes(k, basis.n_scalar)
    sb = basis.scalar
    a = mesh.face_areas
    if weights is not None:
        weights = mesh.check_face_function(weights, "weights")
        if np.any(weights < 0):
            raise ValueError("weights must be non-negative")
        a = a * weights
    G1 = np.zeros((k, k))  # G11 + G22
    Gp = np.zeros((k, k))
    Gm = np.zeros((k, k))
    comp = basis.component_coefficients() if sb is not None else None
    comps = None if sb is not None else [basis.component(c).T for c in range(3)]
    e1, e2 = (np.ascontiguousarray(e) for e in face_frames(mesh).transpose(1, 0, 2))
    root = np.sqrt(a)
    for sl, J in _ambient_jacobians(mesh, sb, comp, comps, chunk):
        # M_11, M_22, M_12 ± M_21 times √(area), face by face in one pass over J; each
        # Gram is then XᵀX of one array (a symmetric rank-k update: half a product)
        W = _frame_weights(e1[sl], e2[sl])
        W *= root[sl, None, None]
        R = np.ascontiguousarray(np.matmul(W, J).transpose(1, 0, 2))  # [q, f, i]
        X = R[:2].reshape(-1, k)
        G1 += X.T @ X
        Gp += R[2].T @ R[2]
        Gm += R[3].T @ R[3]
    sym = lambda X: 0.5 * (X + X.T)  # noqa: E731
    rep = (sum(comp[c].T @ comp[c] for c in range(3)) if sb is not None else np.eye(k))
    return EnergyMatrices(
        dirichlet=sym(G1 + 0.5 * (Gp + Gm)),
        killing=sym(4.0 * G1 + 2.0 * Gp),
        antisymmetric=sym(2.0 * Gm),
        represented=sym(rep),
        n_scalar=basis.n_scalar,
    )


def frame_dirichlet_matrix(basis: VectorBasis, E1: NDArray[np.float64]) -> NDArray[np.float64]:
    """The Dirichlet form from an orthonormal *frame field* instead of the Parseval frame.

    ``Σ_{a=1,2} ∫⟨∇̃_{E_a} Ψ_i, ∇̃_{E_a} Ψ_j⟩`` with ``E_2 = n × E_1`` and the
    library's reduced ∇̃ (Π applied after ``D̃_{E_a}``; the basis's own gradient). At
    full resolution this equals :func:`energy_matrices`' Dirichlet form exactly;
    with a scalar basis it depends on the frame (see the module docstring). Provided
    to measure that dependence.

    Parameters
    ----------
    basis : VectorBasis
        k fields.
    E1 : (m, 3) float64
        A unit tangent face field.

    Returns
    -------
    (k, k) float64
        Symmetric; 1 / length².

    Raises
    ------
    ValueError
        When E1 is not a tangent face field.

    Examples
    --------
    >>> import numpy as np
    >>> import covder
    >>> basis = covder.VectorBasis(covder.shapes.icosphere(2), 8, n_scalar=20)
    >>> mesh = basis.mesh
    >>> E1 = mesh.project_to_faces(np.cross(mesh.barycenters, [0.3, 0.4, 1.0]))
    >>> E1 /= np.linalg.norm(E1, axis=1, keepdims=True)
    >>> Q = covder.design.frame_dirichlet_matrix(basis, E1)
    >>> Q.shape, bool(np.allclose(Q, Q.T))
    ((8, 8), True)
    """
    mesh = basis.mesh
    E1 = mesh.check_face_field(E1, "E1")
    n = mesh.face_normals
    sb = basis.scalar
    a = mesh.face_areas
    Q = np.zeros((basis.size, basis.size))
    for E in (E1, np.cross(n, E1)):
        if sb is None:
            G = face_gradient(mesh)
            W = np.stack([np.einsum("fdk,fd->fk", (G @ basis.component(c).T)
                                    .reshape(mesh.n_faces, 3, -1), E) for c in range(3)], 1)
            W = W - np.einsum("fck,fc->fk", W, n)[:, None, :] * n[:, :, None]
            Q += sum(W[:, c].T @ (a[:, None] * W[:, c]) for c in range(3))
            continue
        Phi = sb.functions
        Dh = Phi.T @ (a[:, None] * np.einsum("fd,fdq->fq", E, scalar_gradients(sb)))
        Cc = basis.component_coefficients()
        B = [Dh @ Cc[c] for c in range(3)]
        N = sum(n[:, c:c + 1] * (Phi @ B[c]) for c in range(3))
        Q += sum(B[c].T @ B[c] for c in range(3)) - N.T @ (a[:, None] * N)
    return 0.5 * (Q + Q.T)


def curvature_density(mesh: Mesh) -> NDArray[np.float64]:
    """The per-face Gaussian curvature density κ_f, Gauss–Bonnet exact.

    The mean over the face's corners of the vertex curvature density K_v / A_v
    (barycentric vertex area A_v): K_v the angle defect ``2π − Σθ`` at an interior
    vertex, the boundary's turning angle ``π − Σθ`` (its geodesic curvature times
    length) at a boundary vertex; ``Σ_f area_f κ_f = Σ_v K_v = 2π χ`` exactly
    (Gauss–Bonnet, with the boundary term on an open mesh).

    Parameters
    ----------
    mesh : Mesh
        The surface (open or closed).

    Returns
    -------
    (m,) float64
        1 / length².

    Examples
    --------
    >>> import numpy as np
    >>> import covder
    >>> mesh = covder.shapes.icosphere(2)
    >>> kappa = covder.design.curvature_density(mesh)
    >>> kappa.shape, round(float(np.sum(mesh.face_areas * kappa) / (2 * np.pi)), 12)
    ((320,), 2.0)
    """

    defects = angle_defects(mesh)
    defects[mesh.boundary_vertex_mask] -= np.pi
    return (defects / star0(mesh, "barycentric").diagonal())[mesh.faces].mean(axis=1)


def bochner_energy_matrices(basis: VectorBasis) -> EnergyMatrices:
    """The pointwise design energies of a P1 basis from the Weitzenböck identity.

    Without an ambient Jacobian or a scalar basis (beyond the paper; issue 12).
    For ``V = ∇α + J∇β`` on a closed surface, ``∫‖∇V‖² = ∫(div V)² + (curl V)² −
    ∫K|V|²``; on an open one, for V tangent to the boundary (``boundary="tangential"``),
    the boundary adds ``−∮ κ_g |V|²`` (on the unit disk the rotation's ∫‖∇V‖² = 2π is
    ``∫curl² = 4π`` less ``∮|V|² = 2π``), which :func:`curvature_density` folds into
    the vertex term through the boundary turning angles. The boundary-harmonic fields
    ``J∇h`` of an open surface are div- and curl-free (eigenvalue 0). The P1 fields
    ``∇φ_i/√λ_i`` and ``J∇φ_i/√λ_i`` have weak divergence / curl ``√λ_i φ_i`` for
    the cotan pencil they solve, so with ``V = Σ a_i Ψ_i``

    * Dirichlet ``aᵀ diag(λ) a − Σ_f area_f κ_f |V_f|²`` (:func:`curvature_density`),
    * as-gradient ``∫‖∇V − ∇Vᵀ‖² = 2∫curl² V = 2 Σ_{co-exact} λ_i a_i²``,
    * Killing ``4 E_D − E_G`` (``‖M+Mᵀ‖² + ‖M−Mᵀ‖² = 4‖M‖²``),

    and ``represented`` is the identity (nothing is projected). The form sees the mesh
    only through λ and the angle defects, so it has no scalar-basis size to converge
    in. On a coarse thin part with concentrated curvature (a raw scan's tail) mesh-scale
    co-exact combinations can make it indefinite; the design solvers refuse negative
    minimisers. Harmonic fields of a closed surface (genus > 0) are not covered.

    Parameters
    ----------
    basis : VectorBasis
        A P1 basis (``construction="p1"``), tangential on an open mesh.

    Returns
    -------
    EnergyMatrices
        ``n_scalar`` None; units 1 / length² per unit ``∫|V|²``.

    Raises
    ------
    ValueError
        For a Hodge basis, harmonic fields of a closed surface, or an open mesh's
        basis that is not tangential.

    Examples
    --------
    >>> import numpy as np
    >>> import covder
    >>> mesh = covder.shapes.icosphere(2)
    >>> basis = covder.VectorBasis(mesh, 8, n_scalar=20, construction="p1")
    >>> E = covder.design.bochner_energy_matrices(basis)
    >>> np.round(np.linalg.eigvalsh(E.dirichlet)[:6], 1), E.n_scalar
    (array([1., 1., 1., 1., 1., 1.]), None)
    """

    if basis.construction != "p1":
        raise ValueError("bochner_energy_matrices needs a P1 VectorBasis "
                         f"(construction='p1'); got {basis.construction!r}")
    if basis.mesh.closed and np.any(basis.kinds == HARMONIC):
        raise ValueError("bochner_energy_matrices does not handle harmonic fields "
                         "(genus > 0)")
    if not basis.mesh.closed and basis.boundary != "tangential":
        raise ValueError("the Bochner energy on an open mesh needs boundary='tangential' "
                         "(its boundary term is the one of fields tangent to the "
                         "boundary); use the pointwise energy_matrices(basis)")
    mesh = basis.mesh
    k = basis.size
    QK = basis.gram(weights=curvature_density(mesh))
    lam = basis.eigenvalues
    D = np.diag(lam) - QK
    G = np.diag(np.where(basis.kinds == COEXACT, 2.0 * lam, 0.0))
    sym = lambda X: 0.5 * (X + X.T)  # noqa: E731
    return EnergyMatrices(dirichlet=sym(D), killing=sym(4.0 * D - G), antisymmetric=G,
                          represented=np.eye(k), n_scalar=None)


def field_energies(
    mesh: Mesh, V: NDArray[np.float64], scalar: ScalarBasis | None, *, chunk: int = 4096
) -> dict[str, float]:
    """The pointwise energies of any face field (e.g. a peer's result), per unit ``∫|V|²``.

    With the same reduced Jacobian as :func:`energy_matrices` (components projected
    on ``scalar``; the scalar basis's own gradient). For V in the span of a basis
    this is its Rayleigh quotient in :func:`energy_matrices` exactly.

    Parameters
    ----------
    mesh : Mesh
        The surface.
    V : (m, 3) float64
        A tangent face field (tangency checked to 1e-5).
    scalar : ScalarBasis or None
        The projection Π; None for full resolution.
    chunk : int
        Faces per chunk.

    Returns
    -------
    dict
        ``{"dirichlet", "killing", "antisymmetric", "represented"}``, each divided
        by ``∫|V|²`` (1 / length²; the last is ``∫|ΠV|² / ∫|V|²``, dimensionless).

    Raises
    ------
    ValueError
        When V is not a tangent face field.

    Examples
    --------
    A rotation of the sphere is a Killing field (Dirichlet energy 1, curl² = 2):

    >>> import numpy as np
    >>> import covder
    >>> mesh = covder.shapes.icosphere(2)
    >>> U = mesh.project_to_faces(np.cross(mesh.barycenters, [0.0, 0.0, 1.0]))
    >>> e = covder.design.field_energies(mesh, U, covder.ScalarBasis(mesh, 20))
    >>> {name: round(value, 1) for name, value in e.items()}
    {'dirichlet': 1.0, 'killing': 0.0, 'antisymmetric': 4.1, 'represented': 1.0}
    """
    V = mesh.check_face_field(V, "V", rtol=1e-5)
    a = mesh.face_areas
    mass = float(np.sum(a[:, None] * V * V))
    if scalar is not None:
        comp = np.stack([scalar.coefficients(V[:, c])[:, None] for c in range(3)])
        rep = float(np.sum(comp**2))
        gen = _tangent_jacobians(mesh, scalar, comp, None, chunk)
    else:
        rep = mass
        gen = _tangent_jacobians(mesh, None, None, [V[:, c:c + 1] for c in range(3)], chunk)
    d = k = g = 0.0
    for sl, M in gen:
        w = a[sl]
        m11, m12, m21, m22 = M[0, 0, :, 0], M[0, 1, :, 0], M[1, 0, :, 0], M[1, 1, :, 0]
        d += float(np.sum(w * (m11**2 + m12**2 + m21**2 + m22**2)))
        k += float(np.sum(w * (4 * m11**2 + 4 * m22**2 + 2 * (m12 + m21) ** 2)))
        g += float(np.sum(w * 2 * (m12 - m21) ** 2))
    return {"dirichlet": d / mass, "killing": k / mass, "antisymmetric": g / mass,
            "represented": rep / mass}


# =========================================================================== sizes
def check_sizes(n_fields: int, n_scalar: int | None) -> None:
    """Refuse a VectorBasis / ScalarBasis size pair with guaranteed spurious zero modes.

    When ``n_fields ≥ 3 (n_scalar - 1)`` the ``n_fields`` coefficients map to at
    most ``3 (n_scalar - 1)`` non-constant component coefficients, so some field has
    a constant (or zero) projected Jacobian and zero energy. ``n_scalar=None`` (full
    resolution) is always accepted.

    Parameters
    ----------
    n_fields : int
        N_D.
    n_scalar : int or None
        N_f.

    Returns
    -------
    None

    Raises
    ------
    ValueError
        When ``n_fields ≥ 3 (n_scalar - 1)``, naming a size that works.

    Examples
    --------
    >>> from covder.design import check_sizes
    >>> check_sizes(8, 20)
    >>> check_sizes(60, 20)
    Traceback (most recent call last):
        ...
    ValueError: N_D = 60 vector fields with N_f = 20 scalar functions: ...
    """
    if n_scalar is None:
        return
    if n_fields >= 3 * (n_scalar - 1):
        raise ValueError(
            f"N_D = {n_fields} vector fields with N_f = {n_scalar} scalar functions: "
            f"N_D >= 3 (N_f - 1) = {3 * (n_scalar - 1)} gives spurious zero-energy fields "
            f"(their components project to constants); use N_f > {n_fields // 3 + 1} "
            f"(in practice N_f >= N_D keeps the smallest energies clean)")
