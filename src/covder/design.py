"""Vector-field design (Sections 4.2 and 5.2; Figures 5, 9, 10, 11 and 12).

Every design energy is a quadratic form in the coefficients ``a`` of ``V = Σ a_i Ψ_i``
in a :class:`~covder.basis.VectorBasis` (orthonormal: ``∫|V|² = aᵀa``), so every design
problem is a symmetric eigenproblem ``Q a = λ a`` (the basis Gram matrix is the
identity to round-off) and the returned *energies* are Rayleigh quotients
``aᵀQa / aᵀa`` — energy per unit ``∫|V|²``, in units of 1 / length².

The pointwise Jacobian
----------------------
The paper's reduced covariant derivative (eq. 10 with the scalar basis Φ of Section
5.1) is ``∇̃_U V = P_f Π(D̃_U Π v_c)_c``: project each ambient component ``v_c`` of V on
Φ, differentiate it with ``D̃_U f = ⟨∇̃f, U⟩`` (``∇̃ = ∇ A``, :func:`covder.face_gradient`),
project again, then onto the face. Taking for U the three tangential coordinate
directions ``E_d = P_f e_d`` (the gradients of x, y, z; ``Σ_d E_d E_dᵀ = P_f``, a
Parseval frame of every tangent plane, smooth and defined everywhere) gives the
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

The paper's 0.9515
------------------
The paper minimises the Frobenius (Hilbert–Schmidt) norm of the k × k *matrix* of ∇V in
the basis, ``C[j, i] = ∫⟨∇̃_{Ψ_i} V, Ψ_j⟩`` (:func:`covder.nabla_v_matrix`). Since
``Σ_i Ψ_i Ψ_iᵀ ≈ (k / 2·area) P`` on average, ``‖C‖² ≈ (k / 2·area) ∫‖∇V‖²`` less
the part of each ``∇̃_{Ψ_i} V`` outside the span of the basis, which is lost.
:func:`operator_energy_matrices` builds these forms scaled by ``2·area / k``; on the unit
sphere its smallest value is 0.66–0.89 (it depends on k), below the analytic 1 —
the paper's "energy loss incurred by our projection on the basis". The pointwise
form has no such loss.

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
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np
import pandas as pd
import scipy.linalg as sla
from numpy.typing import NDArray
from scipy.spatial import cKDTree

from .basis import ScalarBasis, VectorBasis
from .mesh import Mesh
from .operators import face_gradient
from .progress import track

__all__ = [
    "EnergyMatrices",
    "energy_matrices",
    "operator_energy_matrices",
    "bochner_energy_matrices",
    "curvature_density",
    "frame_dirichlet_matrix",
    "field_energies",
    "check_sizes",
    "smoothest_fields",
    "killing_fields",
    "as_gradient_fields",
    "boundary_alignment_matrix",
    "ConstantNormField",
    "constant_norm_fields",
    "norm_deviation",
    "Reflection",
    "reflection_plane",
    "reflect_field",
    "symmetry_matrix",
    "turning_angles",
    "geodesic_curvature",
    "with_scalar",
    "load_design_basis",
    "design_mesh",
    "DESIGN_SHAPES",
    "sphere_dirichlet_experiment",
    "killing_experiment",
    "smoothest_experiment",
    "oloid_experiment",
    "symmetry_experiment",
    "MIN_REPRESENTED",
    "PAPER_ENERGY",
    "PAPER_KNOPPEL_ENERGY",
]

log = logging.getLogger(__name__)

#: default lower bound on the represented fraction ∫|ΠV|² / ∫|V|² of a returned field
MIN_REPRESENTED = 0.8
#: the paper's smallest Dirichlet energy on the unit sphere (Section 5.2)
PAPER_ENERGY = 0.9515
#: the paper's value for Knöppel et al. [2013] on the same sphere
PAPER_KNOPPEL_ENERGY = 1.0017


# =========================================================================== sizes
def check_sizes(n_fields: int, n_scalar: int | None) -> None:
    """Refuse a VectorBasis / ScalarBasis size pair with guaranteed spurious zero modes.

    Raises ValueError when ``n_fields ≥ 3 (n_scalar - 1)``: the ``n_fields``
    coefficients then map to at most ``3 (n_scalar - 1)`` non-constant component
    coefficients, so some field has a constant (or zero) projected Jacobian and zero
    energy. ``n_scalar=None`` (full resolution) is always accepted."""
    if n_scalar is None:
        return
    if n_fields >= 3 * (n_scalar - 1):
        raise ValueError(
            f"N_D = {n_fields} vector fields with N_f = {n_scalar} scalar functions: "
            f"N_D >= 3 (N_f - 1) = {3 * (n_scalar - 1)} gives spurious zero-energy fields "
            f"(their components project to constants); use N_f > {n_fields // 3 + 1} "
            f"(in practice N_f >= N_D keeps the smallest energies clean)")


def with_scalar(basis: VectorBasis, scalar: ScalarBasis | None) -> VectorBasis:
    """The same fields with another scalar basis for the reduced derivative (the
    fields do not depend on N_f, so a saved basis can be re-used with any N_f):
    :meth:`VectorBasis.with_scalar`."""
    return basis.with_scalar(scalar)


def load_design_basis(
    mesh_path, scalar_path, vector_path, n_fields: int, n_scalar: int | None = None,
) -> tuple[Mesh, ScalarBasis, VectorBasis]:
    """``(mesh, scalar, basis)`` for a design experiment from saved files: the mesh, the
    scalar basis (all of it is returned), and the saved vector basis truncated to
    ``n_fields`` and re-bound to the first ``n_scalar`` scalar functions (default: all;
    the N_f saved with the vector basis is not used — the fields do not depend on it)."""
    from .io import load_mesh

    mesh = load_mesh(mesh_path)
    scalar = ScalarBasis.load(mesh, scalar_path)
    vector = VectorBasis.load(mesh, vector_path)
    if n_fields > vector.size:
        raise ValueError(f"{vector_path}: {vector.size} fields, {n_fields} requested")
    sb = scalar if n_scalar is None else scalar.truncated(int(n_scalar))
    return mesh, scalar, with_scalar(vector, sb).truncated(int(n_fields))


# =========================================================================== Jacobians
def _face_frames(mesh: Mesh) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(m, 3) × 2: e1 along each face's first edge, e2 = n × e1."""
    p = mesh.vertices[mesh.faces]
    e1 = p[:, 1] - p[:, 0]
    e1 /= np.linalg.norm(e1, axis=1, keepdims=True)
    return e1, np.cross(mesh.face_normals, e1)


def _jacobian_coefficients(mesh: Mesh, sb: ScalarBasis, comp: NDArray[np.float64]
                           ) -> NDArray[np.float64]:
    """(N_f, 9 s): scalar coefficients of J_cd for s fields with component coefficients
    ``comp`` (3, N_f, s), column block ``3 c + d``."""
    Phi = sb.functions
    a = sb.mesh.face_areas
    Gphi = (face_gradient(mesh) @ Phi).reshape(mesh.n_faces, 3, sb.size)
    Dh = [Phi.T @ (a[:, None] * Gphi[:, d, :]) for d in range(3)]  # Π ∂_d on Φ
    return np.concatenate([Dh[d] @ comp[c] for c in range(3) for d in range(3)], axis=1)


def _tangent_jacobians(
    mesh: Mesh, sb: ScalarBasis | None, comp: NDArray[np.float64] | None,
    fields: NDArray[np.float64] | None, chunk: int,
) -> Iterator[tuple[slice, NDArray[np.float64]]]:
    """Yield ``(faces, M)`` over face chunks, M (2, 2, mb, s) with
    ``M[a, b] = ⟨e_b, J e_a⟩``. Reduced (``sb``, ``comp`` (3, N_f, s)) or full
    resolution (``fields`` (s, m, 3))."""
    e1, e2 = _face_frames(mesh)
    m = mesh.n_faces
    if sb is not None:
        B = _jacobian_coefficients(mesh, sb, comp)
        s = comp.shape[2]
    else:
        G = face_gradient(mesh)
        s = fields.shape[0]
        comps = [np.ascontiguousarray(fields[:, :, c].T) for c in range(3)]
    for f0 in range(0, m, chunk):
        f1 = min(m, f0 + chunk)
        sl = slice(f0, f1)
        if sb is not None:
            J = (sb.functions[sl] @ B).reshape(f1 - f0, 3, 3, s)  # [f, c, d, i]
        else:
            J = np.stack([(G[3 * f0:3 * f1] @ comps[c]).reshape(f1 - f0, 3, s)
                          for c in range(3)], axis=1)
        E = (e1[sl], e2[sl])
        M = np.empty((2, 2, f1 - f0, s))
        for A in range(2):
            Jea = np.einsum("fcdi,fd->fci", J, E[A])  # J e_a
            for Bi in range(2):
                M[A, Bi] = np.einsum("fci,fc->fi", Jea, E[Bi])
        yield sl, M


@dataclass(frozen=True)
class EnergyMatrices:
    """The pointwise design energies of a basis as k × k symmetric matrices.

    For ``V = Σ a_i Ψ_i``: ``∫‖∇V‖² = aᵀ dirichlet a``, ``∫‖∇V + ∇Vᵀ‖² = aᵀ killing a``,
    ``∫‖∇V - ∇Vᵀ‖² = aᵀ antisymmetric a`` (see the module docstring; units
    |V|² / length²), and ``∫|ΠV|² = aᵀ represented a`` (the mass the reduced Jacobian
    sees; the identity at full resolution)."""

    dirichlet: NDArray[np.float64]
    killing: NDArray[np.float64]
    antisymmetric: NDArray[np.float64]
    represented: NDArray[np.float64]
    n_scalar: int | None

    @property
    def size(self) -> int:
        return int(self.dirichlet.shape[0])

    def energy(self, name: str) -> NDArray[np.float64]:
        """The matrix called ``name`` ('dirichlet', 'killing' or 'antisymmetric')."""
        if name not in ("dirichlet", "killing", "antisymmetric"):
            raise ValueError(f"unknown energy {name!r}; choose dirichlet, killing or "
                             f"antisymmetric")
        return getattr(self, name)

    def truncated(self, size: int) -> EnergyMatrices:
        """The forms of the leading ``size`` fields (spans are nested)."""
        s = slice(0, int(size))
        return EnergyMatrices(self.dirichlet[s, s], self.killing[s, s],
                              self.antisymmetric[s, s], self.represented[s, s], self.n_scalar)


def energy_matrices(basis: VectorBasis, *, weights: NDArray[np.float64] | None = None,
                    chunk: int = 2048) -> EnergyMatrices:
    """Assemble the pointwise Dirichlet, Killing and as-gradient forms of ``basis``.

    Cost: one (m × N_f)(N_f × 9k) product and four (k × m)(m × k) Grams, in face
    chunks of ``chunk`` (memory ~ 13 · chunk · k doubles). Measured 2.4 s at 5,120
    faces (k = 300, N_f = 200) and 3.6 s at 20,480 faces (k = 300, N_f = 200), one
    thread.

    ``weights`` (m,), optional: non-negative per-face weights multiplying the area in
    the three energy integrals (not in ``represented``), e.g. 0 near the creases of a
    developable surface to let a field turn there freely.

    Raises ValueError (:func:`check_sizes`) when N_D ≥ 3 (N_f - 1)."""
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
    G11 = np.zeros((k, k))
    G22 = np.zeros((k, k))
    Gp = np.zeros((k, k))
    Gm = np.zeros((k, k))
    comp = basis.component_coefficients() if sb is not None else None
    for sl, M in _tangent_jacobians(mesh, sb, comp, basis.fields if sb is None else None,
                                    chunk):
        w = a[sl, None]
        G11 += M[0, 0].T @ (w * M[0, 0])
        G22 += M[1, 1].T @ (w * M[1, 1])
        P = M[0, 1] + M[1, 0]
        Gp += P.T @ (w * P)
        P = M[0, 1] - M[1, 0]
        Gm += P.T @ (w * P)
    sym = lambda X: 0.5 * (X + X.T)  # noqa: E731
    rep = (sum(comp[c].T @ comp[c] for c in range(3)) if sb is not None else np.eye(k))
    return EnergyMatrices(
        dirichlet=sym(G11 + G22 + 0.5 * (Gp + Gm)),
        killing=sym(4.0 * (G11 + G22) + 2.0 * Gp),
        antisymmetric=sym(2.0 * Gm),
        represented=sym(rep),
        n_scalar=basis.n_scalar,
    )


def frame_dirichlet_matrix(basis: VectorBasis, E1: NDArray[np.float64]) -> NDArray[np.float64]:
    """The Dirichlet form from an orthonormal *frame field* instead of the Parseval
    frame: ``Σ_{a=1,2} ∫⟨∇̃_{E_a} Ψ_i, ∇̃_{E_a} Ψ_j⟩`` with ``E_2 = n × E_1`` and the
    library's reduced ∇̃ (Π applied after ``D̃_{E_a}``). (k, k).

    ``E1`` (m, 3) must be a unit tangent face field. At full resolution this equals
    :func:`energy_matrices`' Dirichlet form exactly; with a scalar basis it depends on
    the frame (see the module docstring). Provided to measure that dependence."""
    mesh = basis.mesh
    E1 = mesh.check_face_field(E1, "E1")
    n = mesh.face_normals
    sb = basis.scalar
    a = mesh.face_areas
    Q = np.zeros((basis.size, basis.size))
    for E in (E1, np.cross(n, E1)):
        if sb is None:
            G = face_gradient(mesh)
            W = np.stack([np.einsum("fdk,fd->fk", (G @ basis.fields[:, :, c].T)
                                    .reshape(mesh.n_faces, 3, -1), E) for c in range(3)], 1)
            W = W - np.einsum("fck,fc->fk", W, n)[:, None, :] * n[:, :, None]
            Q += sum(W[:, c].T @ (a[:, None] * W[:, c]) for c in range(3))
            continue
        Phi = sb.functions
        Gphi = (face_gradient(mesh) @ Phi).reshape(mesh.n_faces, 3, sb.size)
        Dh = Phi.T @ (a[:, None] * np.einsum("fd,fdq->fq", E, Gphi))
        Cc = basis.component_coefficients()
        B = [Dh @ Cc[c] for c in range(3)]
        N = sum(n[:, c:c + 1] * (Phi @ B[c]) for c in range(3))
        Q += sum(B[c].T @ B[c] for c in range(3)) - N.T @ (a[:, None] * N)
    return 0.5 * (Q + Q.T)


def operator_energy_matrices(basis: VectorBasis, *, chunk: int = 8) -> EnergyMatrices:
    """The paper's energies: Frobenius norms of the k × k operator matrix of ∇V.

    With ``C(V)[j, i] = ∫⟨∇̃_{Ψ_i} V, Ψ_j⟩`` (:func:`covder.nabla_v_matrix`, action
    convention): ``dirichlet`` ≙ ``‖C‖_F²``, ``killing`` ≙ ``‖C + Cᵀ‖_F²``,
    ``antisymmetric`` ≙ ``‖C - Cᵀ‖_F²``, each multiplied by ``2·area / k`` so that a
    field resolved by the basis would score its pointwise energy if nothing of
    ``∇̃_{Ψ_i} V`` left the span (see the module docstring). Needs a scalar basis.

    Built from the tensor ``X[j, i, l] = ∫⟨∇̃_{Ψ_i} Ψ_l, Ψ_j⟩`` (``X[:, i, :]`` is
    :func:`covder.nabla_u_matrix` of Ψ_i): cost m·N_f²·k multiply-adds and k³ doubles
    of memory (k = 200: 64 MB). Measured 2.0 s at 1,280 faces (k = 200, N_f = 100)."""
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
    Gphi = (face_gradient(mesh) @ Phi).reshape(m, 3, nf)
    Cc = basis.component_coefficients()
    aPhi = a[:, None] * Phi
    X = np.empty((k, k, k))
    for i0 in range(0, k, chunk):
        i1 = min(k, i0 + chunk)
        H = np.einsum("fdq,ifd->fiq", Gphi, basis.fields[i0:i1])  # D̃_{Ψ_i} Φ_q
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


def curvature_density(mesh: Mesh) -> NDArray[np.float64]:
    """(m,) κ_f: the mean over the face's corners of the vertex curvature density
    K_v / A_v (barycentric vertex area A_v): K_v the angle defect ``2π − Σθ`` at an
    interior vertex, the boundary's turning angle ``π − Σθ`` (its geodesic curvature
    times length) at a boundary vertex; ``Σ_f area_f κ_f = Σ_v K_v = 2π χ`` exactly
    (Gauss–Bonnet, with the boundary term on an open mesh)."""
    from .dec import star0
    from .oloid import angle_defects

    defects = angle_defects(mesh)
    defects[mesh.boundary_vertex_mask] -= np.pi
    return (defects / star0(mesh, "barycentric").diagonal())[mesh.faces].mean(axis=1)


def bochner_energy_matrices(basis: VectorBasis) -> EnergyMatrices:
    """The pointwise design energies of a P1 basis from the Weitzenböck identity,
    without an ambient Jacobian or a scalar basis (beyond the paper; issue 12).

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
    co-exact combinations can make it indefinite; the solvers refuse negative
    minimisers (:func:`_negative_floor`). Harmonic fields of a closed surface (genus > 0)
    are not covered."""
    from .basis import COEXACT, HARMONIC

    if basis.construction != "p1":
        raise ValueError("bochner_energy_matrices needs a P1 VectorBasis "
                         f"(construction='p1'); got {basis.construction!r}")
    if basis.mesh.closed and np.any(basis.kinds == HARMONIC):
        raise ValueError("bochner_energy_matrices does not handle harmonic fields "
                         "(genus > 0)")
    if not basis.mesh.closed and basis.boundary != "tangential":
        raise ValueError("energy='bochner' on an open mesh needs boundary='tangential' "
                         "(its boundary term is the one of fields tangent to the "
                         "boundary); use energy='pointwise'")
    mesh = basis.mesh
    k = basis.size
    F = basis.fields.reshape(k, -1)
    w = np.repeat(mesh.face_areas * curvature_density(mesh), 3)
    QK = (F * w) @ F.T
    lam = basis.eigenvalues
    D = np.diag(lam) - QK
    G = np.diag(np.where(basis.kinds == COEXACT, 2.0 * lam, 0.0))
    sym = lambda X: 0.5 * (X + X.T)  # noqa: E731
    return EnergyMatrices(dirichlet=sym(D), killing=sym(4.0 * D - G), antisymmetric=G,
                          represented=np.eye(k), n_scalar=None)


def field_energies(
    mesh: Mesh, V: NDArray[np.float64], scalar: ScalarBasis | None, *, chunk: int = 4096
) -> dict[str, float]:
    """The pointwise energies of any face field V (m, 3), e.g. a peer's result, with
    the same reduced Jacobian as :func:`energy_matrices` (components projected on
    ``scalar``; None = full resolution), each divided by ``∫|V|²``:
    ``{"dirichlet", "killing", "antisymmetric", "represented"}`` (the last is
    ``∫|ΠV|² / ∫|V|²``). For V in the span of a basis this is its Rayleigh quotient
    in :func:`energy_matrices` exactly."""
    V = mesh.check_face_field(V, "V", rtol=1e-5)
    a = mesh.face_areas
    mass = float(np.sum(a[:, None] * V * V))
    if scalar is not None:
        comp = np.stack([scalar.coefficients(V[:, c])[:, None] for c in range(3)])
        rep = float(np.sum(comp**2))
        gen = _tangent_jacobians(mesh, scalar, comp, None, chunk)
    else:
        rep = mass
        gen = _tangent_jacobians(mesh, None, None, V[None], chunk)
    d = k = g = 0.0
    for sl, M in gen:
        w = a[sl]
        m11, m12, m21, m22 = M[0, 0, :, 0], M[0, 1, :, 0], M[1, 0, :, 0], M[1, 1, :, 0]
        d += float(np.sum(w * (m11**2 + m12**2 + m21**2 + m22**2)))
        k += float(np.sum(w * (4 * m11**2 + 4 * m22**2 + 2 * (m12 + m21) ** 2)))
        g += float(np.sum(w * 2 * (m12 - m21) ** 2))
    return {"dirichlet": d / mass, "killing": k / mass, "antisymmetric": g / mass,
            "represented": rep / mass}


# =========================================================================== solvers
def _negative_floor(basis: VectorBasis) -> float:
    """The most negative energy accepted as O(h²) consistency error of the Bochner form:
    5 % of λ_1 of the round sphere of the same area (4π / area); a spurious mesh-scale
    mode lies far below."""
    return -0.05 * 4.0 * np.pi / basis.mesh.total_area


def _lowest(Q: NDArray[np.float64], count: int, represented: NDArray[np.float64],
            min_represented: float, what: str, floor: float = -np.inf
            ) -> tuple[NDArray, NDArray]:
    k = Q.shape[0]
    if not 1 <= int(count) <= k:
        raise ValueError(f"count must be in 1..{k} (the basis size); got {count}")
    w, A = sla.eigh(Q, subset_by_index=[0, int(count) - 1])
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
            f"energy='bochner' with a P1 basis (no scalar basis)")
    # deterministic signs: the largest-magnitude coefficient positive
    idx = np.argmax(np.abs(A), axis=0)
    A = A * np.sign(A[idx, np.arange(A.shape[1])])
    return w, A


def _energies_of(basis: VectorBasis, energies: EnergyMatrices | None, energy: str
                 ) -> EnergyMatrices:
    if energies is not None:
        if energies.size != basis.size:
            raise ValueError(f"energies are for {energies.size} fields, basis has {basis.size}")
        return energies
    if energy == "pointwise":
        return energy_matrices(basis)
    if energy == "operator":
        return operator_energy_matrices(basis)
    if energy == "bochner":
        return bochner_energy_matrices(basis)
    raise ValueError(f"energy must be 'pointwise', 'operator' or 'bochner'; got {energy!r}")


def _fields(basis: VectorBasis, A: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.einsum("ki,kfc->ifc", A, basis.fields)


def boundary_alignment_matrix(basis: VectorBasis) -> NDArray[np.float64]:
    """(k, k) symmetric PSD ``B_ij = Σ_e |e| ⟨Ψ_i, ν_e⟩⟨Ψ_j, ν_e⟩`` over the boundary
    edges e of an open mesh (ν_e the in-plane unit normal of e in its face, Ψ the
    fields in that face): ``aᵀ B a = ∮ ⟨V, ν⟩² ds``, the squared normal component of
    ``V = Σ a_i Ψ_i`` along the boundary (units 1 / length for an L²-unit field). The
    ``alignment`` weight of the design solvers adds it to their energy, turning the
    fields along the boundary (the tangential basis's gradients satisfy V·ν = 0 only
    weakly)."""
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


def smoothest_fields(
    basis: VectorBasis, count: int = 1, *, energy: str = "pointwise",
    energies: EnergyMatrices | None = None, min_represented: float = MIN_REPRESENTED,
    alignment: float = 0.0,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The ``count`` smoothest fields: minimisers of ``∫‖∇V‖² / ∫|V|²`` over the span.

    Parameters
    ----------
    basis : VectorBasis (with a scalar basis for the reduced Jacobian, or full)
    count : int
    energy : "pointwise" (default; :func:`energy_matrices`) or "operator" (the paper's
        rescaled Hilbert–Schmidt norm; :func:`operator_energy_matrices`).
    energies : prebuilt EnergyMatrices (skips assembly)
    min_represented : float
        Refuse minimisers whose represented fraction ``∫|ΠV|² / ∫|V|²`` is lower.
    alignment : float >= 0
        On an open mesh, the weight (length) of ``∮⟨V, ν⟩² ds`` added to the energy
        (:func:`boundary_alignment_matrix`): fields turned along the boundary.

    Returns
    -------
    fields : (count, m, 3) float64, each with ``∫|V|² = 1``
    energies : (count,) float64, nondecreasing, units 1 / length². On the unit sphere
        the analytic values are 1 (six-fold: three Killing fields and three gradients
        of linear functions) and then 5; measured 0.99972 / 1.00023 (three each) at
        level 5 with N_f = 100.

    Raises ValueError on spurious modes (:func:`check_sizes`, ``min_represented``)."""
    E = _energies_of(basis, energies, energy)
    w, A = _lowest(_aligned(E.dirichlet, basis, alignment), count, E.represented,
                   min_represented, "smoothest_fields", _negative_floor(basis))
    return _fields(basis, A), w


def killing_fields(
    basis: VectorBasis, count: int = 1, *, energy: str = "pointwise",
    energies: EnergyMatrices | None = None, min_represented: float = MIN_REPRESENTED,
    alignment: float = 0.0,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """As-Killing-as-possible fields (Figure 5): minimisers of
    ``∫‖∇V + (∇V)ᵀ‖² / ∫|V|²`` (``energy="operator"``: the paper's ``‖C + Cᵀ‖_F²``,
    rescaled). Returns ``(fields (count, m, 3), energies (count,))`` as
    :func:`smoothest_fields`. An exact Killing field scores 0; on the unit sphere three
    do, and the next value is 4 (the gradients of linear functions). ``alignment`` as
    in :func:`smoothest_fields`."""
    E = _energies_of(basis, energies, energy)
    w, A = _lowest(_aligned(E.killing, basis, alignment), count, E.represented,
                   min_represented, "killing_fields", _negative_floor(basis))
    return _fields(basis, A), w


def as_gradient_fields(
    basis: VectorBasis, count: int = 1, *, smoothness: float = 1e-2,
    symmetry: NDArray[np.float64] | None = None, symmetry_weight: float = 0.0,
    energy: str = "pointwise", energies: EnergyMatrices | None = None,
    min_represented: float = MIN_REPRESENTED, alignment: float = 0.0,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """As-gradient-as-possible fields (Figures 9 and 10): minimisers of

        ( ∫‖∇V - (∇V)ᵀ‖²  +  smoothness · ∫‖∇V‖²  +  symmetry_weight · ∫|V - S V|² ) / ∫|V|².

    ``∫‖∇V - ∇Vᵀ‖² = 2 ∫ curl² V`` vanishes on *every* gradient field, so alone it
    selects nothing (in the paper the choice is left to the discretisation error);
    the small ``smoothness`` term picks the smoothest near-gradient fields
    (``smoothness → 0``: the gradient ∇f minimising ``∫‖∇∇f‖² / ∫|∇f|²``), which on a
    developable surface are nearly geodesic. ``symmetry`` is the k × k form of
    :func:`symmetry_matrix` (units: none, so ``symmetry_weight`` is in 1 / length²);
    ``alignment`` as in :func:`smoothest_fields`.

    Returns ``(fields (count, m, 3), values (count,))`` with the minimised objective's
    values (1 / length²)."""
    E = _energies_of(basis, energies, energy)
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
    """Relative spread of the norm of a face field V (m, 3): the area-weighted standard
    deviation of |V| over the faces divided by its area-weighted mean (0 for a
    constant-norm field; dimensionless)."""
    a = mesh.face_areas
    n = np.linalg.norm(V, axis=1)
    mean = float(np.sum(a * n) / mesh.total_area)
    return float(np.sqrt(np.sum(a * (n - mean) ** 2) / mesh.total_area)) / mean


@dataclass(frozen=True)
class ConstantNormField:
    """The result of :func:`constant_norm_fields`.

    ``field`` (m, 3) is ``V = Σ a_i Ψ_i`` scaled to ``∫|V|² = 1``; ``coefficients``
    (k,) its coefficients. ``objective`` (iterations + 1,) is the alternating
    objective ``G(a, U)`` after each half-step pair (non-increasing; 1 / length² at the
    target norm), ``antisymmetric`` and ``dirichlet`` are the Rayleigh quotients
    ``∫‖∇V - ∇Vᵀ‖² / ∫|V|²`` and ``∫‖∇V‖² / ∫|V|²`` of the result, ``norm_deviation``
    its :func:`norm_deviation`, ``iterations`` the linear solves done and
    ``converged`` whether the step criterion was met within ``max_iterations``."""

    field: NDArray[np.float64]
    coefficients: NDArray[np.float64]
    objective: NDArray[np.float64]
    antisymmetric: float
    dirichlet: float
    norm_deviation: float
    iterations: int
    converged: bool


def constant_norm_fields(
    basis: VectorBasis, *, smoothness: float = 1e-2, norm_weight: float = 1.0,
    start: NDArray[np.float64] | None = None, energy: str = "pointwise",
    energies: EnergyMatrices | None = None, tol: float = 1e-6, max_iterations: int = 2000,
    min_represented: float = MIN_REPRESENTED,
) -> ConstantNormField:
    """An as-gradient field of (nearly) constant norm: an approximate geodesic vector
    field in the sense of Pottmann et al. [2010] (Section 4.2: ∇V symmetric *and* |V|
    constant), by alternating minimisation in the reduced basis.

    With ``V(a) = Σ a_i Ψ_i`` (orthonormal basis, so ``∫|V|² = aᵀa``), the as-gradient
    form ``Q = antisymmetric + smoothness · dirichlet`` of :func:`as_gradient_fields`
    and the target norm ``c = area^(-1/2)`` (a unit-norm field then has ``∫|V|² = 1``),
    minimise over the coefficients a and a face field U of norm c on every face

        G(a, U) = aᵀ Q a + μ ∫ |V(a) - U|²,        μ = ``norm_weight`` (1 / length²),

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
    their flow lines straight in the development. In a truncated basis |V| cannot be
    exactly constant, so μ trades the residual curl against the norm spread.

    Parameters
    ----------
    basis : VectorBasis (reduced or full resolution, as :func:`as_gradient_fields`)
    smoothness : float ≥ 0, the Dirichlet tie-breaker weight s in Q (dimensionless)
    norm_weight : float > 0, μ (1 / length²)
    start : (k,) starting coefficients; default the plain as-gradient minimiser
        (:func:`as_gradient_fields` with the same ``smoothness``). Deterministic.
    energy, energies : as :func:`as_gradient_fields`
    tol, max_iterations : the convergence criterion above
    min_represented : refuse a result whose represented fraction ``∫|ΠV|² / ∫|V|²``
        is lower (a spurious mode, see the module docstring)

    Returns
    -------
    :class:`ConstantNormField` (field (m, 3) float64 with ``∫|V|² = 1``)."""
    E = _energies_of(basis, energies, energy)
    if not smoothness >= 0 or not norm_weight > 0:
        raise ValueError(f"smoothness must be >= 0 and norm_weight > 0; got {smoothness}, "
                         f"{norm_weight}")
    if not tol > 0 or int(max_iterations) < 1:
        raise ValueError(f"tol must be > 0 and max_iterations >= 1; got {tol}, "
                         f"{max_iterations}")
    k = basis.size
    mesh = basis.mesh
    Q = E.antisymmetric + smoothness * E.dirichlet
    if start is None:
        a = basis.coefficients(as_gradient_fields(basis, 1, smoothness=smoothness,
                                                  energies=E,
                                                  min_represented=min_represented)[0][0])
    else:
        a = np.asarray(start, dtype=np.float64)
        if a.shape != (k,) or not np.all(np.isfinite(a)) or not np.any(a):
            raise ValueError(f"start must be a finite non-zero ({k},) coefficient vector")
    a = a / np.linalg.norm(a)
    mu = float(norm_weight)
    c = 1.0 / np.sqrt(mesh.total_area)
    area = mesh.face_areas[:, None]
    factor = sla.cho_factor(Q + mu * np.eye(k))

    def nearest(a):
        V = basis.field(a)
        n = np.linalg.norm(V, axis=1, keepdims=True)
        return V, np.divide(c * V, n, out=np.zeros_like(V), where=n > 0)

    def objective(a, V, U):
        return float(a @ Q @ a + mu * np.sum(area * (V - U) ** 2))

    V, U = nearest(a)
    history = [objective(a, V, U)]
    converged = False
    it = 0
    while it < int(max_iterations):
        a_new = sla.cho_solve(factor, mu * basis.coefficients(U))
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
        dirichlet=float(a_unit @ E.dirichlet @ a_unit), norm_deviation=norm_deviation(mesh, V),
        iterations=it, converged=converged)


# =========================================================================== symmetry
@dataclass(frozen=True)
class Reflection:
    """The reflection in the plane ``{x : ⟨x, normal⟩ = offset}`` (unit normal)."""

    normal: NDArray[np.float64]
    offset: float

    @property
    def matrix(self) -> NDArray[np.float64]:
        """The linear part ``I - 2 n nᵀ`` (3 × 3), which also maps vectors."""
        n = self.normal
        return np.eye(3) - 2.0 * np.outer(n, n)

    def apply(self, points: NDArray[np.float64]) -> NDArray[np.float64]:
        """Reflect points (n, 3)."""
        n = self.normal
        d = points @ n - self.offset
        return points - 2.0 * d[:, None] * n

    def face_map(self, mesh: Mesh) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
        """``(π (m,), distance (m,))``: for each face the face whose barycenter is
        nearest its mirrored barycenter (cKDTree), and that distance."""
        dist, idx = cKDTree(mesh.barycenters).query(self.apply(mesh.barycenters))
        return idx.astype(np.int64), dist


def reflection_plane(mesh: Mesh, normal: NDArray[np.float64] | None = None,
                     iterations: int = 200) -> Reflection:
    """A reflection symmetry plane of ``mesh``, by iterated closest points.

    Starts from ``normal`` (or tries the three principal axes of the vertex cloud and
    keeps the best) through the area-weighted centroid. Each iteration mirrors every
    vertex x, matches the image to the tangent plane of its nearest vertex
    (point-to-plane, so the match is not snapped to the vertex grid) at q, and refits
    the plane to the pairs: normal = dominant direction of ``x - q``, offset = mean of
    ``⟨(x + q)/2, n⟩``. Convergence is linear: measured on a shifted ellipsoid
    (1,280 faces) started 9° off, 7e-3 / 7e-7 / 3e-12 rad from the true plane after
    50 / 200 / 400 iterations; from the principal axes it lands on the exact planes."""
    x = mesh.vertices
    c = (mesh.barycenters * mesh.face_areas[:, None]).sum(0) / mesh.total_area
    tree = cKDTree(x)
    vn = np.zeros_like(x)
    for k in range(3):
        np.add.at(vn, mesh.faces[:, k], mesh.face_normals * mesh.face_areas[:, None])
    vn /= np.linalg.norm(vn, axis=1, keepdims=True)

    def matched(R):
        p = R.apply(x)
        _, j = tree.query(p)
        return p - np.einsum("ij,ij->i", p - x[j], vn[j])[:, None] * vn[j]

    def refine(n):
        n = n / np.linalg.norm(n)
        R = Reflection(n, float(c @ n))
        for _ in range(int(iterations)):
            q = matched(R)  # the surface point x is paired with
            d = x - q
            big = np.linalg.norm(d, axis=1) > 1e-12
            if big.sum() < 3:
                break
            _, _, vt = np.linalg.svd(d[big], full_matrices=False)
            n_new = vt[0] * (np.sign(vt[0] @ R.normal) or 1.0)
            R = Reflection(n_new, float(np.mean(0.5 * (x + q) @ n_new)))
        err = float(np.mean(np.linalg.norm(matched(R) - R.apply(x), axis=1)))
        return R, err

    if normal is not None:
        return refine(np.asarray(normal, dtype=np.float64))[0]
    _, _, vt = np.linalg.svd(x - c, full_matrices=False)
    return min((refine(v) for v in vt), key=lambda r: r[1])[0]


def reflect_field(mesh: Mesh, reflection: Reflection, V: NDArray[np.float64],
                  face_map: NDArray[np.int64] | None = None) -> NDArray[np.float64]:
    """The push-forward ``(S V)_f = P_f R V_{π(f)}`` of a face field (or a stack
    (k, m, 3) of them) by the reflection: R is the reflection's linear part and π the
    face map :meth:`Reflection.face_map`."""
    pi = reflection.face_map(mesh)[0] if face_map is None else face_map
    RV = np.asarray(V)[..., pi, :] @ reflection.matrix.T
    n = mesh.face_normals
    return RV - np.einsum("...fc,fc->...f", RV, n)[..., None] * n


def symmetry_matrix(basis: VectorBasis, reflection: Reflection) -> NDArray[np.float64]:
    """The k × k form of ``∫|V - S V|²`` (exact face sums, no projection):
    ``Q[i, j] = ∫⟨Ψ_i - SΨ_i, Ψ_j - SΨ_j⟩``. Dimensionless per unit ``∫|V|²``: 0 for a
    symmetric field, 4 for an antisymmetric one (S V = -V)."""
    mesh = basis.mesh
    D = basis.fields - reflect_field(mesh, reflection, basis.fields)
    F = D.reshape(basis.size, -1)
    Q = (F * np.repeat(mesh.face_areas, 3)[None]) @ F.T
    return 0.5 * (Q + Q.T)


# =========================================================================== flow lines
def _rotate_into(d: NDArray[np.float64], n_from: NDArray[np.float64],
                 n_to: NDArray[np.float64]) -> NDArray[np.float64]:
    """Rotate vectors d (s, 3) by the minimal rotation taking unit n_from to n_to (for
    two faces sharing an edge: the unfolding about that edge)."""
    ax = np.cross(n_from, n_to)
    s = np.linalg.norm(ax, axis=1)
    c = np.einsum("ij,ij->i", n_from, n_to)
    k = ax / np.where(s > 0, s, 1.0)[:, None]
    kd = np.einsum("ij,ij->i", k, d)
    return (d * c[:, None] + np.cross(k, d) * s[:, None]
            + k * (kd * (1 - c))[:, None])


def turning_angles(mesh: Mesh, points: NDArray[np.float64], faces: NDArray[np.int64]
                   ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.int64]]:
    """Intrinsic turning of a polyline on the mesh (a traced flow line).

    ``points`` (n, 3), ``faces`` (n - 1,): segment j lies in face ``faces[j]``. The
    direction of each segment is carried into the previous segment's face by the
    minimal rotation between their normals (the unfolding across a shared edge) and
    the signed angle about that face's outward normal is the turning there (positive:
    counter-clockwise). A geodesic of the mesh has zero turning at every edge.

    Returns ``(angles (t,), lengths (t,), faces (t,))``: the turning angles, the arc
    length attributed to each (half of each adjacent segment) and the face before the
    turn. Zero-length segments (through vertices) are dropped first."""
    p = np.asarray(points, dtype=np.float64)
    f = np.asarray(faces, dtype=np.int64)
    d = p[1:] - p[:-1]
    L = np.linalg.norm(d, axis=1)
    keep = L > 1e-12 * mesh.mean_edge_length
    d, L, f = d[keep], L[keep], f[keep]
    if d.shape[0] < 2:
        return np.zeros(0), np.zeros(0), np.zeros(0, dtype=np.int64)
    n = mesh.face_normals
    d1 = _rotate_into(d[1:], n[f[1:]], n[f[:-1]])
    n0 = n[f[:-1]]
    ang = np.arctan2(np.einsum("ij,ij->i", n0, np.cross(d[:-1], d1)),
                     np.einsum("ij,ij->i", d[:-1], d1))
    return ang, 0.5 * (L[:-1] + L[1:]), f[:-1]


def geodesic_curvature(
    mesh: Mesh, lines, exclude: NDArray[np.bool_] | None = None, window: float = 0.25,
) -> pd.DataFrame:
    """Geodesic curvature of traced flow lines (a :class:`covder.flowlines.FlowLines`).

    A flow line of a piecewise-constant field turns a little at every edge it crosses
    (face-to-face variation of the field), so the raw ``Σ|θ| / length`` is dominated by
    that zig-zag. The *windowed* curvature ``|Θ(s + w) - Θ(s)| / w`` of the cumulative
    turning Θ(s) over arc-length windows of length ``window`` (sampled every w / 2)
    averages the zig-zag out and keeps the systematic bending; it is the number to
    compare (a circle of radius r scores 1 / r, a geodesic 0).

    Turns in faces flagged by ``exclude`` (m,) (e.g. near the Oloid's creases) split a
    line into separate runs. One row per run at least ``window`` long: ``line``,
    ``length``, ``turns``, ``mean_abs_curvature`` (Σ|θ| / length), ``net_curvature``
    (|Σθ| / length) and ``window_curvature`` (mean over the windows), 1 / length."""
    rows = []
    for i in range(len(lines)):
        ang, ln, fc = turning_angles(mesh, lines.lines[i], lines.faces[i])
        if ang.size == 0:
            continue
        keep = np.ones(ang.size, dtype=bool) if exclude is None else ~exclude[fc]
        # runs of consecutive kept turns
        edges = np.flatnonzero(np.diff(np.r_[0, keep.astype(np.int8), 0]))
        for r0, r1 in zip(edges[::2], edges[1::2], strict=True):
            th, L = ang[r0:r1], ln[r0:r1]
            length = float(L.sum())
            if length < window:
                continue
            s_pos = np.cumsum(L) - 0.5 * L  # arc position of each turn
            theta = np.cumsum(th)
            starts = np.arange(0.0, length - window + 1e-12, 0.5 * window)

            def cum(x, s_pos=s_pos, theta=theta):
                j = np.searchsorted(s_pos, x, side="right")
                return np.where(j > 0, theta[np.maximum(j - 1, 0)], 0.0)

            kw = np.abs(cum(starts + window) - cum(starts)) / window
            rows.append({"line": i, "length": length, "turns": int(th.size),
                         "mean_abs_curvature": float(np.abs(th).sum() / length),
                         "net_curvature": float(abs(th.sum()) / length),
                         "window_curvature": float(kw.mean())})
    return pd.DataFrame(rows, columns=["line", "length", "turns", "mean_abs_curvature",
                                       "net_curvature", "window_curvature"])


# =========================================================================== shapes
#: the shapes of the design experiments (see :func:`design_mesh`)
DESIGN_SHAPES = ("sphere", "ellipsoid", "spheroid", "torus", "oloid", "cow", "bunny",
                 "bone", "airplane")


def design_mesh(shape: str, level: int = 4) -> Mesh:
    """The meshes of the design figures: ``sphere`` (unit icosphere), ``ellipsoid``
    (tri-axial, axes (1, 0.85, 0.7)), ``spheroid`` (the ellipsoid of revolution with
    axes (1, 1, 0.7): exactly one Killing field, the rotation about z), ``torus``
    (:func:`covder.shapes.torus`: 3,328 faces at level 2), ``oloid``
    (:func:`covder.oloid.oloid`) — all at ``level`` — and the pymeshlab scans
    (``cow``, …; level ignored)."""
    from . import oloid, shapes

    if shape == "spheroid":
        return shapes.ellipsoid(level, (1.0, 1.0, 0.7))
    if shape == "oloid":
        return oloid.oloid(level)
    if shape in DESIGN_SHAPES:
        return shapes.make(shape, level)
    raise ValueError(f"unknown design shape {shape!r}; choose one of {', '.join(DESIGN_SHAPES)}")


# =========================================================================== experiments
def _random_unit_energy(E: NDArray[np.float64], seed: int) -> float:
    """Energy of a random unit-L² field of the basis (normal coefficients, seeded)."""
    a = np.random.default_rng(seed).normal(size=E.shape[0])
    a /= np.linalg.norm(a)
    return float(a @ E @ a)


def sphere_dirichlet_experiment(
    mesh: Mesh, basis: VectorBasis, level: int, *, count: int = 7,
    operator_fields: int = 100, n_scalars: tuple[int, ...] = (),
    scalar: ScalarBasis | None = None, peers: tuple[str, ...] = ("potpourri3d", "lagrange"),
) -> tuple[pd.DataFrame, pd.DataFrame, dict[str, NDArray]]:
    """Figure 12 on one unit-sphere level: our smoothest field beside the peers'.

    Returns ``(row, sweep, arrays)``. ``row`` (one row) holds the table columns
    ``level, faces, paper, paper_knoppel, analytic, ours, potpourri3d, lagrange`` and
    ``ours_second`` (the 7th value, analytic 5), ``ours_six_mean``, ``ours_operator``
    (the paper-style rescaled Hilbert–Schmidt minimum on the first
    ``operator_fields`` fields), ``potpourri3d_own`` / ``lagrange_own`` (each peer's
    own eigenvalue), the peers' represented fractions and timings. A peer's "ours"
    value is the phase average ``(E(V) + E(JV)) / 2`` of its unit field V and the
    quarter-turn JV (its own energy is phase invariant; ours differs between the
    Killing and gradient triplets by ~5e-4). ``sweep`` has one row per N_f of
    ``n_scalars`` (re-projections of ``scalar``, which must be at least that large):
    the six smallest energies. ``arrays``: vertices, faces and the fields drawn."""
    import time

    from . import peers as peer_mod
    from .operators import rotate_90

    t0 = time.perf_counter()
    E = energy_matrices(basis)
    F, w = smoothest_fields(basis, count, energies=E)
    t_ours = time.perf_counter() - t0
    row = {"level": int(level), "faces": mesh.n_faces, "paper": PAPER_ENERGY,
           "paper_knoppel": PAPER_KNOPPEL_ENERGY, "analytic": 1.0, "ours": float(w[0]),
           "ours_six_mean": float(np.mean(w[:6])),
           "ours_second": float(w[6]) if count > 6 else np.nan,
           "n_fields": basis.size, "n_scalar": basis.n_scalar, "seconds_ours": t_ours}
    k_op = min(int(operator_fields), basis.size)
    if k_op and basis.scalar is not None:
        t = time.perf_counter()
        Eo = operator_energy_matrices(basis.truncated(k_op))
        row["ours_operator"] = float(sla.eigvalsh(Eo.dirichlet, subset_by_index=[0, 0])[0])
        row["operator_fields"] = k_op
        row["seconds_operator"] = time.perf_counter() - t
    arrays: dict[str, NDArray] = {"vertices": mesh.vertices, "faces": mesh.faces,
                                  "ours": F[0], "ours_energy": np.array(w)}
    for name in track(peers, "Figure 12 peers", info=str):
        fn = {"potpourri3d": peer_mod.potpourri3d_smoothest,
              "lagrange": peer_mod.lagrange_smoothest}[name]
        p = fn(mesh)
        e1 = field_energies(mesh, p.face_field, basis.scalar)
        e2 = field_energies(mesh, rotate_90(mesh, p.face_field), basis.scalar)
        row[name] = 0.5 * (e1["dirichlet"] + e2["dirichlet"])
        row[f"{name}_own"] = p.eigenvalue
        row[f"{name}_represented"] = e1["represented"]
        row[f"seconds_{name}"] = p.seconds
        arrays[name] = p.face_field
    arrays.update(_flow_arrays(mesh, {n: arrays[n] for n in ("ours", *peers)}))
    sweep = []
    for nf in n_scalars:
        if scalar is None or nf > scalar.size:
            raise ValueError(f"the N_f sweep needs a scalar basis of at least {nf} functions")
        b = with_scalar(basis, scalar.truncated(int(nf)))
        try:
            ws = smoothest_fields(b, 6)[1]
        except ValueError as exc:  # spurious modes at this N_f: record, do not fail
            log.warning("N_f = %d: %s", nf, exc)
            ws = np.full(6, np.nan)
        sweep.append({"level": int(level), "faces": mesh.n_faces, "n_scalar": int(nf),
                      "n_fields": basis.size, **{f"energy_{i}": float(x)
                                                 for i, x in enumerate(ws)}})
    return pd.DataFrame([row]), pd.DataFrame(sweep), arrays


def killing_experiment(
    mesh: Mesh, basis: VectorBasis, shape: str, *, count: int = 4, seed: int = 0,
    operator_fields: int = 0, energy: str = "pointwise",
) -> tuple[pd.DataFrame, dict[str, NDArray]]:
    """Figure 5 on one shape: the ``count`` most Killing fields.

    ``energy``: "pointwise" (the reduced ambient Jacobian) or "bochner" (P1 bases:
    :func:`bochner_energy_matrices`). One row per rank: ``energy``
    (``∫‖∇V + ∇Vᵀ‖² / ∫|V|²``),
    ``random_energy`` (a random unit-L² field of the same basis, seeded),
    ``ratio = energy / random_energy`` and ``ratio_to_next`` (energy / next energy),
    and, when ``operator_fields`` > 0, ``operator_energy`` (the paper's ‖C + Cᵀ‖²,
    rescaled, on that many fields). ``arrays``: vertices, faces, fields (count, m, 3)."""
    E = _energies_of(basis, None, energy)
    F, w = killing_fields(basis, count + 1, energies=E)
    rnd = _random_unit_energy(E.killing, seed)
    op = np.full(count, np.nan)
    if operator_fields:
        Eo = operator_energy_matrices(basis.truncated(min(operator_fields, basis.size)))
        op = sla.eigvalsh(Eo.killing, subset_by_index=[0, count - 1])
    rows = [{"shape": shape, "faces": mesh.n_faces, "n_fields": basis.size,
             "n_scalar": basis.n_scalar, "construction": basis.construction,
             "energy_form": energy, "rank": r, "energy": float(w[r]),
             "random_energy": rnd, "ratio": float(w[r] / rnd),
             "ratio_to_next": float(w[r] / w[r + 1]), "operator_energy": float(op[r])}
            for r in range(count)]
    arrays = {"vertices": mesh.vertices, "faces": mesh.faces, "fields": F[:count],
              "energies": w[:count]}
    arrays.update(_flow_arrays(mesh, {str(r): F[r] for r in range(min(count, 2))}))
    return pd.DataFrame(rows), arrays


def smoothest_experiment(mesh: Mesh, basis: VectorBasis, shape: str, *, count: int = 2,
                         energy: str = "pointwise"
                         ) -> tuple[pd.DataFrame, dict[str, NDArray]]:
    """Figure 11 on one shape: the ``count`` smoothest fields, their Dirichlet energies
    (``energy`` as in :func:`killing_experiment`), represented fractions and
    face-to-face variations (:func:`covder.transport.face_variation` of V and |V|)."""
    from .transport import face_variation

    E = _energies_of(basis, None, energy)
    F, w = smoothest_fields(basis, count, energies=E)
    rows = [{"shape": shape, "faces": mesh.n_faces, "n_fields": basis.size,
             "n_scalar": basis.n_scalar, "construction": basis.construction,
             "energy_form": energy, "rank": r, "energy": float(w[r]),
             "variation": face_variation(mesh, F[r]),
             "variation_norm": _norm_variation(mesh, F[r]),
             "represented": field_energies(mesh, F[r], basis.scalar)["represented"]}
            for r in range(count)]
    arrays = {"vertices": mesh.vertices, "faces": mesh.faces, "fields": F, "energies": w}
    arrays.update(_flow_arrays(mesh, {str(r): F[r] for r in range(count)}))
    return pd.DataFrame(rows), arrays


def _norm_variation(mesh: Mesh, V: NDArray[np.float64]) -> float:
    """Face-to-face variation of |V| (a speckled norm shows up here), defined as
    :func:`covder.transport.face_variation` is for V: the mean jump of |V| across the
    interior edges over the area-weighted mean of |V|."""
    nv = np.linalg.norm(V, axis=1)
    ef = mesh.edge_faces
    inner = np.all(ef >= 0, axis=1)
    jump = float(np.abs(nv[ef[inner, 0]] - nv[ef[inner, 1]]).mean())
    return jump / float(np.sum(mesh.face_areas * nv) / mesh.total_area)


def _flow_arrays(mesh: Mesh, fields: dict[str, NDArray], n_seeds: int = 120, seed: int = 0,
                 max_steps: int = 300) -> dict[str, NDArray]:
    """Flow lines for drawing: ``lines_<name>`` (NaN-separated points) and
    ``line_faces_<name>`` for each field, traced both ways from area-uniform faces."""
    from .flowlines import seed_faces, trace_both_ways

    seeds = seed_faces(mesh, n_seeds, seed)
    out = {}
    for name, V in fields.items():
        pts, pf = trace_both_ways(mesh, V, seeds, None, max_steps)
        out[f"lines_{name}"] = pts
        out[f"line_faces_{name}"] = pf
    return out


def _traced(mesh: Mesh, V: NDArray, seeds: NDArray, max_steps: int):
    from .flowlines import trace

    return [trace(mesh, V, seeds, None, max_steps, direction=s) for s in (1.0, -1.0)]


def oloid_experiment(
    mesh: Mesh, basis: VectorBasis, *, smoothness: tuple[float, ...] = (1e-3, 1e-2, 1e-1),
    norm_weights: tuple[float, ...] = (1.0,), norm_smoothness: float = 1e-2,
    n_seeds: int = 300, seed: int = 0, crease_margin: float = 3.0, window: float = 0.25,
    max_steps: int = 400,
) -> tuple[pd.DataFrame, dict[str, NDArray]]:
    """Figure 9: as-gradient fields on the Oloid and the straightness of their flow lines.

    For each ``smoothness`` the paper's as-gradient field (:func:`as_gradient_fields`,
    rows ``as_gradient_<s>``); for each ``norm_weights`` μ the constant-norm variant
    (:func:`constant_norm_fields` with tie-breaker ``norm_smoothness``, rows
    ``constant_norm_<μ>``: Pottmann et al.'s geodesic-field condition); and as
    references the smoothest field, the most Killing field and the ruling field
    (:func:`covder.oloid.ruling_field`: the straight rulings, a geodesic field — its
    flow lines measure the discretisation floor). Flow lines are traced both ways from
    ``n_seeds`` area-uniform faces farther than ``crease_margin`` mean edge lengths from
    the creases; turns within that margin are excluded. One row per field: the three
    energies, :func:`norm_deviation`, the length-weighted means of the windowed and raw
    geodesic curvature (:func:`geodesic_curvature`), ``floor_ratio`` (windowed
    curvature over the ruling field's), and for the constant-norm rows ``norm_weight``,
    ``iterations``, ``converged`` and the final ``objective``. ``arrays``: the fields,
    the developed vertices, every field's flow lines in 3-D and developed
    (NaN-separated), and each constant-norm run's objective history."""
    from . import oloid
    from .flowlines import join_polylines, seed_faces

    E = energy_matrices(basis)
    h = mesh.mean_edge_length
    near = oloid.crease_distance(mesh.barycenters) < crease_margin * h
    seeds = seed_faces(mesh, n_seeds, seed)
    seeds = seeds[~near[seeds]]
    fields: dict[str, NDArray] = {}
    for s in smoothness:
        fields[f"as_gradient_{s:g}"] = as_gradient_fields(basis, 1, smoothness=s,
                                                          energies=E)[0][0]
    extra: dict[str, dict] = {f: {"smoothness": float(s)} for f, s in
                              zip(fields, smoothness, strict=True)}
    arrays: dict[str, NDArray] = {}
    for mu in norm_weights:
        res = constant_norm_fields(basis, smoothness=norm_smoothness, norm_weight=mu,
                                   energies=E)
        name = f"constant_norm_{mu:g}"
        fields[name] = res.field
        extra[name] = {"smoothness": float(norm_smoothness), "norm_weight": float(mu),
                       "iterations": res.iterations, "converged": res.converged,
                       "objective": float(res.objective[-1])}
        arrays[f"objective_{name}"] = res.objective
    fields["smoothest"] = smoothest_fields(basis, 1, energies=E)[0][0]
    fields["killing"] = killing_fields(basis, 1, energies=E)[0][0]
    fields["ruling"] = oloid.ruling_field(mesh)
    dev = oloid.development()
    uv, patch = oloid.develop(mesh.vertices, dev)
    arrays.update({"vertices": mesh.vertices, "faces": mesh.faces, "developed": uv,
                   "patch": patch})
    rows = []
    for name, V in fields.items():
        traced = _traced(mesh, V, seeds, max_steps)
        curv = pd.concat([geodesic_curvature(mesh, t, exclude=near, window=window)
                          for t in traced])
        wts = curv.length / curv.length.sum()
        en = field_energies(mesh, V, basis.scalar)
        rows.append({"field": name, "smoothness": np.nan, "norm_weight": np.nan,
                     **extra.get(name, {}),
                     "dirichlet": en["dirichlet"], "killing": en["killing"],
                     "antisymmetric": en["antisymmetric"],
                     "norm_deviation": norm_deviation(mesh, V), "lines": len(curv),
                     "length": float(curv.length.sum()),
                     "window_curvature": float(np.sum(wts * curv.window_curvature)),
                     "raw_curvature": float(np.sum(wts * curv.mean_abs_curvature)),
                     "median_window_curvature": float(curv.window_curvature.median())})
        parts = []
        for t in traced:
            for i in range(len(t)):
                if len(t.lines[i]) >= 2:
                    parts.append((t.lines[i], t.point_faces(i)))
        pts, pf = join_polylines(parts)
        ok = pf >= 0
        duv = np.full((pts.shape[0], 2), np.nan)
        dpatch = np.full(pts.shape[0], -1, dtype=np.int64)
        if ok.any():
            duv[ok], dpatch[ok] = oloid.develop(pts[ok], dev)
        arrays[f"field_{name}"] = V
        arrays[f"lines_{name}"] = pts
        arrays[f"line_faces_{name}"] = pf
        arrays[f"lines_developed_{name}"] = duv
        arrays[f"line_patches_{name}"] = dpatch
    table = pd.DataFrame(rows)
    floor = float(table.loc[table.field == "ruling", "window_curvature"].iloc[0])
    table["floor_ratio"] = table["window_curvature"] / floor
    return table, arrays


def symmetry_experiment(
    mesh: Mesh, basis: VectorBasis, *, weights: tuple[float, ...] = (0.0, 1.0, 10.0, 100.0),
    smoothness: float = 1e-2, normal: NDArray[np.float64] | None = None,
    energy: str = "pointwise",
) -> tuple[pd.DataFrame, dict[str, NDArray]]:
    """Figure 10: the trade-off between the as-gradient energy and the reflection
    symmetry ``∫|V - SV|²`` for each weight (:func:`as_gradient_fields` with
    :func:`symmetry_matrix`; the plane from :func:`reflection_plane`, started from
    ``normal`` if given). One row per weight: as-gradient, Dirichlet and asymmetry
    energies of the unit field. On an exactly symmetric mesh the energies commute
    with S and any positive weight jumps to the best symmetric field; an approximately
    symmetric scan gives a gradual trade-off (measured on the cow: asymmetry
    0.31 / 0.13 / 0.04 / 0.03 at weights 0 / 1 / 10 / 100). ``energy`` as in
    :func:`killing_experiment`; each row also has the face-to-face variation of V and
    of |V|."""
    from .transport import face_variation

    E = _energies_of(basis, None, energy)
    R = reflection_plane(mesh, normal)
    S = symmetry_matrix(basis, R)
    rows, fields = [], []
    for wgt in track(weights, "Figure 10 weights", info=lambda w: f"weight {w:g}"):
        F, val = as_gradient_fields(basis, 1, smoothness=smoothness, symmetry=S,
                                    symmetry_weight=float(wgt), energies=E)
        a = basis.coefficients(F[0])
        rows.append({"weight": float(wgt), "smoothness": smoothness, "objective": float(val[0]),
                     "antisymmetric": float(a @ E.antisymmetric @ a),
                     "dirichlet": float(a @ E.dirichlet @ a), "asymmetry": float(a @ S @ a),
                     "variation": face_variation(mesh, F[0]),
                     "variation_norm": _norm_variation(mesh, F[0]), "energy_form": energy})
        fields.append(F[0])
    arrays = {"vertices": mesh.vertices, "faces": mesh.faces, "fields": np.stack(fields),
              "weights": np.asarray(weights, dtype=np.float64), "plane_normal": R.normal,
              "plane_offset": np.array(R.offset)}
    arrays.update(_flow_arrays(mesh, {str(i): f for i, f in enumerate(fields)}))
    return pd.DataFrame(rows), arrays
