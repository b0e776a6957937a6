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
    """``(normals (n, 3), frames (n, 3, 2))`` at the vertices: the normal is the
    area-weighted mean of the incident face normals; ``b_1`` is the coordinate axis
    least aligned with it projected onto the tangent plane, ``b_2 = n × b_1``."""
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
    """``S ⊗ frames``: the (2n, 2n) matrix with 2 × 2 blocks ``S[i, j] B_iᵀ B_j`` for a
    scalar (n, n) sparse S and frames B (n, 3, 2) (the columns of ``B_i`` span the
    tangent plane at i). Units of S."""
    S = S.tocoo()
    T = np.einsum("kci,kcj->kij", B[S.row], B[S.col]) * S.data[:, None, None]
    rows = 2 * S.row[:, None, None] + np.arange(2)[None, :, None]
    cols = 2 * S.col[:, None, None] + np.arange(2)[None, None, :]
    rows, cols = np.broadcast_arrays(rows, cols)
    n = 2 * S.shape[0]
    return sp.csr_matrix((T.ravel(), (rows.ravel(), cols.ravel())), shape=(n, n))


def skew_part(C: sp.spmatrix, weights: NDArray[np.float64]) -> sp.csr_matrix:
    """The skew-adjoint part ``½ (C − W⁻¹ Cᵀ W)`` of C in the inner product
    ``W = diag(weights)`` (weights > 0): ``W C_s`` is exactly antisymmetric, so
    ``exp(t C_s)`` is a W-isometry. Same shape and units as C."""
    w = np.asarray(weights, dtype=np.float64)
    if w.shape != (C.shape[0],) or not np.all(w > 0):
        raise ValueError(f"weights must be {C.shape[0]} positive numbers; got shape {w.shape}")
    C = sp.csr_matrix(C)
    return (0.5 * (C - sp.diags(1.0 / w) @ C.T @ sp.diags(w))).tocsr()


# --------------------------------------------------------------------------- P1 matrices
def p1_advection_matrices(mesh: Mesh, U: NDArray[np.float64]
                          ) -> tuple[sp.csr_matrix, sp.csr_matrix]:
    """Scalar P1 matrices (n, n) sparse CSR: the weak directional derivative
    ``N[i, j] = ∫ φ_i ⟨U, ∇φ_j⟩`` (units |U| · length) and the consistent mass
    ``M[i, j] = ∫ φ_i φ_j`` (length²). ``½ (N + Nᵀ)[i, j] = ½ ∫ ⟨U, ∇(φ_i φ_j)⟩``
    vanishes when U has continuous normal flux and no divergence."""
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
    """``M_L⁻¹`` of a scalar mass (n, n): the diagonal of inverse row sums (a third of
    the incident faces' area for the P1 mass), each repeated ``block`` times (the frame
    components); (block n, block n) sparse CSR, 1 / length²."""
    return sp.diags(np.repeat(1.0 / np.asarray(M.sum(axis=1)).ravel(), block), format="csr")


def corrected_inverse_mass(M2: sp.spmatrix, inv_lumped: sp.spmatrix) -> sp.csr_matrix:
    """``Q = 2 M_L⁻¹ − M_L⁻¹ M M_L⁻¹``: one Richardson step from the lumped towards the
    consistent inverse of M (sparse, 2-ring, symmetric positive definite: the
    eigenvalues of ``M_L⁻¹ M`` lie in [1/4, 1]); measured as accurate as ``M⁻¹`` for the
    transport (0.00391 vs 0.00405 rad at 5,120 faces, 0.00111 vs 0.00115 at 20,480;
    lumped 0.026 / 0.0066)."""
    return (2.0 * inv_lumped - inv_lumped @ M2 @ inv_lumped).tocsr()


@dataclass(frozen=True)
class OperatorParts:
    """What a :class:`FullResolutionOperator` is made of (its ablations build their own).

    ``matrix``: on face frames (``on_vertices=False``) the generator C itself, with
    ``mass`` the diagonal area inner product; on vertex frames the weak form N, the
    generator being ``Q N`` with ``Q = inverse_mass`` (or ``M⁻¹`` by sparse LU solves
    when ``inverse_mass`` is None, ``mass`` then the consistent M). ``mass``: the
    inner product the skew transport conserves (None: ``Q⁻¹``). ``frames`` (m or n,
    3, 2); ``skew``: the matrix is skew in that inner product (stabilised)."""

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
    """∇̃_U at full resolution for one direction field U, ready to apply and to
    exponentiate (expm_multiply or Chebyshev; nothing dense of mesh size is formed):
    the P1 Galerkin operator on vertex fields, skew-stabilised (an exact isometry,
    Lemma 4), with the corrected inverse mass (module docstring). Second order.

    Parameters
    ----------
    mesh : Mesh
    U : (m, 3) float64 face field tangent to the faces.

    Attributes
    ----------
    ``matrix`` (the sparse weak form N, 2n × 2n; C itself for an ablation on face
    frames), ``mass`` (the sparse inner product conserved by the skew transport; None
    for the corrected mass, whose inner product is Q⁻¹), ``size`` (unknowns),
    ``frames`` ((n or m, 3, 2)), ``parts`` (:class:`OperatorParts`), ``time_assemble``
    (s). The experiments' variants: :meth:`from_parts`.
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
        """An operator of any sparse discretisation (:class:`OperatorParts`; the
        experiments' ablations, :func:`covder.experiments.ablations.full_resolution_variant`);
        ``t0`` the ``perf_counter`` at which its assembly began (for ``time_assemble``)."""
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
            self._lu = spla.splu(parts.mass.tocsc())
            n = self.matrix.shape[0]
            Nt = self.matrix.T.tocsr()
            self._gen = spla.LinearOperator(
                (n, n), dtype=np.float64,
                matvec=lambda x: self._lu.solve(self.matrix @ x),
                rmatvec=lambda x: Nt @ self._lu.solve(x, trans="T"))
        else:
            self._gen = (parts.inverse_mass @ self.matrix).tocsr()
        self.size = int(self.matrix.shape[0])
        self.time_assemble = time.perf_counter() - t0

    # ------------------------------------------------------------------ conversions
    def coefficients(self, V: NDArray[np.float64]) -> NDArray[np.float64]:
        """(size,) coordinates of a face field V (m, 3): its frame coordinates
        (``"face"``), or the area-weighted average of the incident faces' vectors
        in each vertex frame (``"vertex"``)."""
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
        """The (m, 3) face field of coordinates ``a`` (``"vertex"``: the mean of the
        three corner vectors, projected onto the face)."""
        a = np.asarray(a, dtype=np.float64)
        if a.shape != (self.size,):
            raise ValueError(f"coefficients must have shape ({self.size},); got {a.shape}")
        X = np.einsum("kci,ki->kc", self.frames, a.reshape(-1, 2))
        if not self.parts.on_vertices:
            return X
        return self.mesh.project_to_faces(X[self.mesh.faces].mean(axis=1))

    def norm(self, a: NDArray[np.float64]) -> float:
        """The operator's own L² norm ``sqrt(aᵀ M a)`` (length · |V|), the one the
        skew transport conserves exactly: M = diag(area) (``"face"``), the consistent
        or lumped mass, or ``Q⁻¹`` for the corrected mass (by conjugate gradients
        to 1e-12; Q is well conditioned)."""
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
        """Coordinates of ∇̃_U V for coordinates ``a`` of V: ``C a`` (``M⁻¹ N a``)."""
        return self._gen @ np.asarray(a, dtype=np.float64)

    def skew_defect(self) -> float:
        """``‖MC + (MC)ᵀ‖_F / ‖MC‖_F``: 0 (to round-off) for a skew operator."""
        MC = self.matrix if self.parts.on_vertices else self.mass @ self.matrix
        return float(sp.linalg.norm(MC + MC.T) / sp.linalg.norm(MC))

    def spectral_radius(self) -> float:
        """ρ(C) (1 / time), by ARPACK (largest magnitude, relative tolerance 1e-3);
        for the skew C it bounds the imaginary eigenvalues ±iρ. Cached."""
        if self._rho is None:
            ev = spla.eigs(self._gen, k=1, which="LM", tol=1e-3, v0=np.ones(self.size),
                           return_eigenvectors=False)
            self._rho = float(np.abs(ev).max())
        return self._rho

    def transport_coefficients(self, a: NDArray[np.float64], t: float, *,
                               num: int | None = None,
                               method: str = "auto") -> NDArray[np.float64]:
        """``exp(t C) a``; with ``num`` the (num, size) values at ``num`` equally
        spaced times from 0 to t.

        ``method``: ``"expm_multiply"`` (Al-Mohy & Higham 2011, scipy; any C),
        ``"chebyshev"`` (only for a skew operator: C is M-skew with spectrum in
        ``i[-ρ, ρ]``, and ``exp(tC) = J₀(τ) + 2 Σ_k J_k(τ) W_k`` with ``τ = tρ``,
        ``W_{k+1} = (2/ρ) C W_k + W_{k-1}`` (Jacobi–Anger; real arithmetic), about
        ``τ`` products: for the consistent mass every product is a sparse solve,
        and expm_multiply's 1-norm estimates of M⁻¹N cost ~6 τ of them, measured)
        or ``"auto"`` (Chebyshev for the skew consistent-mass vertex operator,
        expm_multiply otherwise).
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
            method = "chebyshev" if skew and self._lu is not None else "expm_multiply"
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
                   tol: float = 1e-13) -> NDArray[np.float64]:
        from scipy.special import jv

        # 2 % above the ARPACK estimate: the expansion converges for any ρ (e^{iτx}
        # is entire), a slightly low estimate only costs terms
        rho = 1.02 * self.spectral_radius()
        steps = 1 if num is None else int(num) - 1
        dt = t / steps
        tau = abs(dt) * rho
        kmax = int(tau + 10.0 * tau ** (1 / 3) + 40)
        coef = jv(np.arange(kmax + 1), tau) * np.sign(dt) ** np.arange(kmax + 1)
        out = [a]
        x = a
        scale = self.norm(a) + 1e-300
        for _ in range(steps):
            w_prev, w = x, self._gen @ x / rho
            y = coef[0] * w_prev + 2.0 * coef[1] * w
            for k in range(2, kmax + 1):
                w_prev, w = w, 2.0 / rho * (self._gen @ w) + w_prev
                y += 2.0 * coef[k] * w
                if k > tau and 2.0 * abs(coef[k]) * self.norm(w) < tol * scale:
                    break
            x = y
            out.append(x)
        return x if num is None else np.stack(out)

    def transport(self, V: NDArray[np.float64], t: float) -> NDArray[np.float64]:
        """``Γ̃_{U,t}(V) = exp(t ∇̃_U) V`` (eq. 12) as an (m, 3) face field."""
        return self.field(self.transport_coefficients(self.coefficients(V), t))

    def __repr__(self) -> str:
        where = "vertex" if self.parts.on_vertices else "face"
        return (f"FullResolutionOperator({where}, skew={self.parts.skew}, size={self.size})")


@removed_keywords(stabilise=DISCRETISATION_REMOVED, discretisation=DISCRETISATION_REMOVED,
                  mass=DISCRETISATION_REMOVED)
def full_resolution_transport(
    mesh: Mesh, U: NDArray[np.float64], V: NDArray[np.float64], t: float
) -> NDArray[np.float64]:
    """Parallel transport ``Γ̃_{U,t}(V) = exp(t ∇̃_U) V`` (eq. 12) of the face field V
    (m, 3) along U (m, 3) for time t, with the sparse full-resolution ∇̃_U of
    :class:`FullResolutionOperator` and expm_multiply: V at ``Φ^t_U(p)`` carried back to
    p. Returns (m, 3) float64."""
    return FullResolutionOperator(mesh, U).transport(V, t)


@removed_keywords(stabilise=DISCRETISATION_REMOVED, discretisation=DISCRETISATION_REMOVED,
                  mass=DISCRETISATION_REMOVED)
def full_resolution_advection(
    mesh: Mesh, U: NDArray[np.float64], f: NDArray[np.float64], t: float
) -> NDArray[np.float64]:
    """Advection of a face function along U: ``f ∘ Φ^t_U ≈ exp(t D_U) f``, the scalar
    analogue of :func:`full_resolution_transport` (solves ∂_t g = ⟨U, ∇g⟩, g(0) = f):
    the skew P1 Galerkin ``Q N`` (:func:`p1_advection_matrices`, corrected inverse mass)
    on the area-weighted vertex average of f, returned as the mean of the three corners.
    (m,) float64 in the units of f."""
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
