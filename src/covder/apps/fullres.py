"""Full-resolution ("hat basis") covariant derivative, parallel transport and advection.

The paper exponentiates ∇̃_U in a reduced basis of N_D eigenfields (eq. 12, Section
5.1) and suggests, for fields that need more than ~300 of them, the operator "in the
hat basis, which will lead to a sparse representation for which methods such as
Al-Mohy and Higham [2011] are still applicable" (end of Section 4.3). This module
does that: ∇̃_U is a sparse matrix on every degree of freedom of the mesh and
``Γ̃_{U,t} V = exp(t ∇̃_U) V`` is evaluated by :func:`scipy.sparse.linalg.expm_multiply`
without ever forming exp(t ∇̃_U) or any dense mesh-sized matrix.

Two discretisations
-------------------
``"face"``
    The paper's operator itself (eqs. 9-10) on piecewise-constant face fields:
    ``∇̃_U V = P_f (D̃_U v_x, D̃_U v_y, D̃_U v_z)`` with ``D̃_U = ⟨U, ∇ A ·⟩``. It is
    written in an orthonormal frame ``(b_f1, b_f2)`` of each face, 2 unknowns a face,
    not in 3 ambient components: the projection P_f at the output makes the tangent
    fields an invariant subspace of the ambient 3F × 3F matrix, so the 2F × 2F matrix
    ``C[2f+i, 2g+j] = D̃_U[f, g] ⟨b_fi, b_gj⟩`` has exactly the same dynamics on
    tangent fields, a third fewer unknowns, no spurious normal (zero-eigenvalue)
    component, and a diagonal area inner product ``M = diag(area ⊗ 1₂)``.
``"vertex"``
    A Galerkin discretisation with piecewise-linear hat functions φ_i: a field is
    ``V = Σ_i φ_i B_i a_i`` (B_i an orthonormal frame of the vertex tangent plane,
    normal = area-weighted face normals) and the weak form of eq. 10 is
    ``N[i, j] = ∫ φ_i ⟨U, ∇φ_j⟩ B_iᵀ B_j`` (2 × 2 blocks; the extrinsic derivative of
    the ambient components, then the projection onto the tangent plane at i), with
    mass ``M[i, j] = ∫ φ_i φ_j B_iᵀ B_j``. The generator is ``C = Q N`` with Q the
    exact inverse ``M⁻¹`` (``mass="consistent"``, sparse LU solves), the lumped
    ``M_L⁻¹`` (``"lumped"``), or — the default, ``"corrected"`` — one Richardson
    step ``Q = 2 M_L⁻¹ − M_L⁻¹ M M_L⁻¹``: a sparse matrix as accurate as M⁻¹ here,
    so ``expm_multiply`` gets a plain sparse matrix. Face fields enter by
    area-weighted averaging onto the vertices and leave by averaging the three
    corners (both O(h²) on smooth fields).

Stabilisation
-------------
Neither matrix is skew in its area inner product M, so exp(t C) can grow: at 20,480
faces the unstabilised face matrix has eigenvalues with real parts up to ≈ 2.5
(measured) and ``‖Γ̃U‖ / ‖U‖`` blows up. For a divergence-free U, ∇_U is
skew-adjoint (Lemma 4) and the exact flow an isometry; ``stabilise="skew"`` keeps
that property exactly by replacing C with its M-skew part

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
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numpy.typing import NDArray

from covder.core.checks import check_mesh, check_time
from covder.core.dec import barycentric_gradients
from covder.core.mesh import Mesh
from covder.core.operators import directional_derivative

__all__ = [
    "DISCRETISATIONS",
    "STABILISATIONS",
    "MASSES",
    "METHODS",
    "face_frames",
    "vertex_frames",
    "skew_part",
    "full_resolution_nabla_u",
    "vertex_nabla_u",
    "FullResolutionOperator",
    "full_resolution_transport",
    "full_resolution_advection",
]

DISCRETISATIONS = ("face", "vertex")
STABILISATIONS = ("none", "skew")
MASSES = ("corrected", "consistent", "lumped")

#: named (discretisation, stabilise, mass) settings of the experiment table
METHODS: dict[str, tuple[str, str, str]] = {
    "face-none": ("face", "none", "lumped"),
    "face-skew": ("face", "skew", "lumped"),
    "vertex-none": ("vertex", "none", "corrected"),
    "vertex-skew": ("vertex", "skew", "corrected"),
    "vertex-skew-consistent": ("vertex", "skew", "consistent"),
    "vertex-skew-lumped": ("vertex", "skew", "lumped"),
}


# --------------------------------------------------------------------------- checks
def _choice(value: str, allowed: Sequence[str], name: str) -> str:
    if value not in allowed:
        raise ValueError(f"{name} must be one of {', '.join(allowed)}; got {value!r}")
    return value


# --------------------------------------------------------------------------- frames
def face_frames(mesh: Mesh) -> NDArray[np.float64]:
    """(m, 3, 2) orthonormal frames of the face planes: ``b_1`` along the face's first
    edge (corner 0 -> 1), ``b_2 = n × b_1`` (counter-clockwise about the outward
    normal). Dimensionless."""
    p = mesh.vertices[mesh.faces]
    e1 = p[:, 1] - p[:, 0]
    e1 /= np.linalg.norm(e1, axis=1, keepdims=True)
    return np.stack([e1, np.cross(mesh.face_normals, e1)], axis=2)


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


def _frame_blocks(S: sp.spmatrix, B: NDArray[np.float64]) -> sp.csr_matrix:
    """``S ⊗ frames``: the (2n, 2n) matrix with 2 × 2 blocks ``S[i, j] B_iᵀ B_j``."""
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


# --------------------------------------------------------------------------- operators
def full_resolution_nabla_u(
    mesh: Mesh, U: NDArray[np.float64], stabilise: str = "skew"
) -> sp.csr_matrix:
    """The paper's covariant derivative ∇̃_U (eqs. 9-10) at full resolution, in the
    face frames of :func:`face_frames`: (2F, 2F) sparse CSR, 16 entries per block row
    (the face and its three edge neighbours), ``C[2f+i, 2g+j] = D̃_U[f, g] ⟨b_fi,
    b_gj⟩`` so that ``C @ a`` are the frame coordinates of ``P_f (D̃_U ⊗ I₃) V`` for
    ``V_f = Σ_i a[2f+i] b_fi`` (it equals ``covariant_derivative(mesh, U, V,
    n_scalar=None)`` with ``stabilise="none"``). ``stabilise="skew"``: the
    area-skew part :func:`skew_part` with weights ``area ⊗ 1₂`` (Lemma 4).
    Units |U| / length.
    """
    check_mesh(mesh)
    U = mesh.check_face_field(U, "U")
    _choice(stabilise, STABILISATIONS, "stabilise")
    D = directional_derivative(mesh, U)
    if stabilise == "skew":
        # skew-symmetrising D̃_U is the same as skew-symmetrising C (module docstring)
        D = skew_part(D, mesh.face_areas)
        D.eliminate_zeros()
    return _frame_blocks(D, face_frames(mesh))


def _p1_matrices(mesh: Mesh, U: NDArray[np.float64]) -> tuple[sp.csr_matrix, sp.csr_matrix]:
    """Scalar P1 matrices: ``N[i, j] = ∫ φ_i ⟨U, ∇φ_j⟩`` and the consistent mass
    ``M[i, j] = ∫ φ_i φ_j`` (both (n, n))."""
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


def vertex_nabla_u(
    mesh: Mesh, U: NDArray[np.float64], stabilise: str = "skew", mass: str = "corrected"
) -> tuple[sp.csr_matrix, sp.csr_matrix, sp.csr_matrix | None]:
    """The P1 Galerkin covariant derivative on vertex fields (module docstring):
    ``(N, M, Q)``, (2n, 2n) sparse CSR in the vertex frames of :func:`vertex_frames`;
    the coefficients of ∇̃_U V are ``Q N a``.

    * ``N[2i+a, 2j+b] = ∫ φ_i ⟨U, ∇φ_j⟩ ⟨b_ia, b_jb⟩``: the weak form of eq. 10 (the
      derivative of the ambient components, projected on the plane at i); units
      |U| · length. ``stabilise="skew"`` replaces N by ``½ (N − Nᵀ)`` (= ``M C_s``
      of :func:`skew_part`; no change for U with continuous normal flux and zero
      divergence).
    * ``M``: the consistent mass ``∫ φ_i φ_j ⟨b_ia, b_jb⟩`` (length²).
    * ``Q``, the inverse mass used (1 / length²): ``mass="consistent"`` returns
      ``Q = None`` (M⁻¹ itself, applied by sparse LU solves); ``"lumped"``
      ``Q = M_L⁻¹`` with ``M_L = diag(area_i / 3)``; ``"corrected"`` (default)
      ``Q = 2 M_L⁻¹ − M_L⁻¹ M M_L⁻¹``, one Richardson step from the lumped towards
      the consistent inverse: sparse (2-ring), symmetric positive definite (the
      eigenvalues of ``M_L⁻¹ M`` lie in [1/4, 1]), and as accurate as the
      consistent mass (measured: 0.00391 vs 0.00405 rad at 5,120 faces, 0.00111 vs
      0.00115 at 20,480; lumped 0.026 / 0.0066). With N skew, ``Q N`` is skew in
      the inner product ``Q⁻¹``, so its exponential is an isometry of that norm.
    """
    check_mesh(mesh)
    U = mesh.check_face_field(U, "U")
    _choice(stabilise, STABILISATIONS, "stabilise")
    _choice(mass, MASSES, "mass")
    N, M = _p1_matrices(mesh, U)
    if stabilise == "skew":
        N = (0.5 * (N - N.T)).tocsr()
    B = vertex_frames(mesh)[1]
    M2 = _frame_blocks(M, B)
    inv_lumped = sp.diags(np.repeat(1.0 / np.asarray(M.sum(axis=1)).ravel(), 2), format="csr")
    if mass == "lumped":
        Q = inv_lumped
    elif mass == "corrected":
        Q = (2.0 * inv_lumped - inv_lumped @ M2 @ inv_lumped).tocsr()
    else:
        Q = None
    return _frame_blocks(N, B), M2, Q


# --------------------------------------------------------------------------- the object
@dataclass
class _Setup:
    discretisation: str
    stabilise: str
    mass: str


class FullResolutionOperator:
    """∇̃_U at full resolution for one direction field U, ready to apply and to
    exponentiate (expm_multiply only; nothing dense of mesh size is formed).

    Parameters
    ----------
    mesh : Mesh
    U : (m, 3) float64 face field tangent to the faces.
    discretisation : "face" (the paper's eqs. 9-10, 2F unknowns) or "vertex" (P1
        Galerkin, 2n unknowns; default, second order).
    stabilise : "skew" (default; exact isometry, Lemma 4) or "none".
    mass : "corrected" (default), "consistent" or "lumped" (:func:`vertex_nabla_u`);
        only for ``"vertex"`` (the face discretisation's mass is the diagonal area
        matrix).

    Attributes
    ----------
    ``matrix`` (the sparse C for ``"face"``, N for ``"vertex"``), ``mass`` (the
    sparse (size, size) inner product conserved by the skew transport; None for
    ``"corrected"``, whose inner product is Q⁻¹), ``size`` (unknowns), ``frames``
    ((m or n, 3, 2)), ``time_assemble`` (s).
    """

    def __init__(self, mesh: Mesh, U: NDArray[np.float64], discretisation: str = "vertex",
                 stabilise: str = "skew", mass: str = "corrected") -> None:
        check_mesh(mesh)
        U = mesh.check_face_field(U, "U")
        _choice(discretisation, DISCRETISATIONS, "discretisation")
        _choice(stabilise, STABILISATIONS, "stabilise")
        _choice(mass, MASSES, "mass")
        t0 = time.perf_counter()
        self._rho: float | None = None
        self._lu = None
        self._Q = None
        self.mesh = mesh
        self.setup = _Setup(discretisation, stabilise, mass)
        if discretisation == "face":
            self.matrix = full_resolution_nabla_u(mesh, U, stabilise)
            self.frames = face_frames(mesh)
            self._w = np.repeat(mesh.face_areas, 2)
            self.mass = sp.diags(self._w, format="csr")
            self._gen: sp.spmatrix | spla.LinearOperator = self.matrix
        else:
            self.matrix, M, Q = vertex_nabla_u(mesh, U, stabilise, mass)
            self.frames = vertex_frames(mesh)[1]
            if Q is None:  # consistent: C = M⁻¹ N by sparse LU solves
                self.mass = M
                self._lu = spla.splu(M.tocsc())
                n = self.matrix.shape[0]
                Nt = self.matrix.T.tocsr()
                self._gen = spla.LinearOperator(
                    (n, n), dtype=np.float64,
                    matvec=lambda x: self._lu.solve(self.matrix @ x),
                    rmatvec=lambda x: Nt @ self._lu.solve(x, trans="T"))
            else:
                self._Q = Q
                self._gen = (Q @ self.matrix).tocsr()
                if mass == "lumped":
                    self.mass = sp.diags(1.0 / Q.diagonal(), format="csr")
                else:
                    self.mass = None  # the conserved norm is Q⁻¹: see norm()
        self.size = int(self.matrix.shape[0])
        self.time_assemble = time.perf_counter() - t0

    # ------------------------------------------------------------------ conversions
    def coefficients(self, V: NDArray[np.float64]) -> NDArray[np.float64]:
        """(size,) coordinates of a face field V (m, 3): its frame coordinates
        (``"face"``), or the area-weighted average of the incident faces' vectors
        in each vertex frame (``"vertex"``)."""
        mesh = self.mesh
        V = mesh.check_face_field(V, "V")
        if self.setup.discretisation == "face":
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
        if self.setup.discretisation == "face":
            return X
        return self.mesh.project_to_faces(X[self.mesh.faces].mean(axis=1))

    def norm(self, a: NDArray[np.float64]) -> float:
        """The operator's own L² norm ``sqrt(aᵀ M a)`` (length · |V|), the one the
        skew transport conserves exactly: M = diag(area) (``"face"``), the consistent
        or lumped mass, or ``Q⁻¹`` for ``mass="corrected"`` (by conjugate gradients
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
        """``‖MC + (MC)ᵀ‖_F / ‖MC‖_F``: 0 (to round-off) after ``stabilise="skew"``."""
        MC = self.matrix if self.setup.discretisation == "vertex" else self.mass @ self.matrix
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
        ``"chebyshev"`` (only for ``stabilise="skew"``: C is M-skew with spectrum in
        ``i[-ρ, ρ]``, and ``exp(tC) = J₀(τ) + 2 Σ_k J_k(τ) W_k`` with ``τ = tρ``,
        ``W_{k+1} = (2/ρ) C W_k + W_{k-1}`` (Jacobi–Anger; real arithmetic), about
        ``τ`` products: for the consistent mass every product is a sparse solve,
        and expm_multiply's 1-norm estimates of M⁻¹N cost ~6 τ of them, measured)
        or ``"auto"`` (Chebyshev for the skew consistent-mass vertex operator,
        expm_multiply otherwise).
        """
        t = check_time(t)
        _choice(method, ("auto", "expm_multiply", "chebyshev"), "method")
        a = np.asarray(a, dtype=np.float64)
        if a.shape != (self.size,):
            raise ValueError(f"coefficients must have shape ({self.size},); got {a.shape}")
        if num is not None and int(num) < 2:
            raise ValueError(f"num must be at least 2; got {num}")
        skew = self.setup.stabilise == "skew"
        if method == "auto":
            method = "chebyshev" if skew and self._lu is not None else "expm_multiply"
        if method == "chebyshev":
            if not skew:
                raise ValueError("method='chebyshev' needs stabilise='skew' (an M-skew C)")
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
        s = self.setup
        return (f"FullResolutionOperator({s.discretisation}, stabilise={s.stabilise}, "
                f"mass={s.mass}, size={self.size})")


def full_resolution_transport(
    mesh: Mesh, U: NDArray[np.float64], V: NDArray[np.float64], t: float,
    stabilise: str = "skew", *, discretisation: str = "vertex", mass: str = "corrected",
) -> NDArray[np.float64]:
    """Parallel transport ``Γ̃_{U,t}(V) = exp(t ∇̃_U) V`` (eq. 12) of the face field V
    (m, 3) along U (m, 3) for time t, with the sparse full-resolution ∇̃_U and
    expm_multiply: V at ``Φ^t_U(p)`` carried back to p. Returns (m, 3) float64.
    See :class:`FullResolutionOperator` for the options."""
    op = FullResolutionOperator(mesh, U, discretisation, stabilise, mass)
    return op.transport(V, t)


def full_resolution_advection(
    mesh: Mesh, U: NDArray[np.float64], f: NDArray[np.float64], t: float,
    stabilise: str = "skew", *, discretisation: str = "vertex", mass: str = "corrected",
) -> NDArray[np.float64]:
    """Advection of a face function along U: ``f ∘ Φ^t_U ≈ exp(t D̃_U) f``, the scalar
    analogue of :func:`full_resolution_transport` (solves ∂_t g = ⟨U, ∇g⟩,
    g(0) = f). ``"face"``: D̃_U of eq. 9 (its area-skew part with
    ``stabilise="skew"``); ``"vertex"``: the P1 Galerkin ``Q N`` of
    :func:`vertex_nabla_u` (scalar version) on the area-weighted vertex average of
    f, returned as the mean of the three corners. (m,) float64 in the units of f.
    """
    check_mesh(mesh)
    U = mesh.check_face_field(U, "U")
    f = mesh.check_face_function(f, "f")
    t = check_time(t)
    _choice(discretisation, DISCRETISATIONS, "discretisation")
    _choice(stabilise, STABILISATIONS, "stabilise")
    _choice(mass, MASSES, "mass")
    if discretisation == "face":
        D = directional_derivative(mesh, U)
        if stabilise == "skew":
            D = skew_part(D, mesh.face_areas)
        return spla.expm_multiply(t * D, f)
    N, M = _p1_matrices(mesh, U)
    if stabilise == "skew":
        N = (0.5 * (N - N.T)).tocsr()
    wsum = np.zeros(mesh.n_vertices)
    acc = np.zeros(mesh.n_vertices)
    for k in range(3):
        np.add.at(acc, mesh.faces[:, k], f * mesh.face_areas)
        np.add.at(wsum, mesh.faces[:, k], mesh.face_areas)
    g = acc / wsum
    inv_lumped = sp.diags(1.0 / np.asarray(M.sum(axis=1)).ravel())
    if mass == "consistent":
        lu = spla.splu(M.tocsc())
        Nt = N.T.tocsr()
        op = spla.LinearOperator(N.shape, dtype=np.float64,
                                 matvec=lambda x: lu.solve(N @ x),
                                 rmatvec=lambda x: Nt @ lu.solve(x, trans="T"))
        out = spla.expm_multiply(t * op, g, traceA=0.0)
    else:
        Q = inv_lumped if mass == "lumped" else 2.0 * inv_lumped - inv_lumped @ M @ inv_lumped
        out = spla.expm_multiply(t * (Q @ N).tocsr(), g)
    return out[mesh.faces].mean(axis=1)


