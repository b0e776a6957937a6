"""Incompressible, inviscid flow on closed surfaces (Section 5.3, eq. 13).

The Euler equations ``∂U/∂t = -P_curl(∇̃_U U)`` with the paper's discrete covariant
derivative ∇̃ (eq. 10, with the reduced scalar basis) and a divergence-free
projection ``P_curl`` built as the paper describes: the vorticity ω of
``W = ∇̃_U U`` projected on the scalar basis Φ; the Poisson equation ``Δs = -ω``;
the change is ``J∇s``, the gradient of s turned by +π/2 in each face.

Sign conventions (tested in ``tests/test_fluids.py``)
-----------------------------------------------------
* ``J X = n × X`` turns a face vector by +π/2 about the outward normal
  (:func:`covder.operators.rotate_90`).
* Vorticity ``curl X = div(-J X)`` (in the plane ``∂_x X_y - ∂_y X_x``), so
  ``curl(J∇φ) = div ∇φ = Δφ``; for a Laplacian eigenfunction (PSD eigenvalue λ ≥ 0 of
  :class:`~covder.ScalarBasis`) ``curl(J∇φ) = -λφ``, and the counter-clockwise
  rotation ``Ω e_z × x`` of the unit sphere has vorticity ``+2Ω z``.
* The curl is taken weakly against the scalar basis,
  ``ω_a = ∫ curl(X) φ_a = -∫⟨X, Z_a⟩`` with ``Z_a`` the discrete ``J∇φ_a``; the
  vorticity function is ``Σ ω_a φ_a``. Two discrete ``Z_a`` are offered (``curl=``):

  ``"whitney"``
      ``Z_a = -♯(⋆1⁻¹ d1ᵀ φ_a)``: the co-exact 1-form of the face function φ_a
      (DEC, the same construction as the co-exact fields of
      :class:`~covder.VectorBasis`), turned into a face field by the Whitney sharp.
      Tested against it, the curl of a 1-form is its circulation ``d1`` around each
      face, as in Polthier and Preuss (2003). The fields Z_a are then exactly the
      basis's co-exact fields, so P_curl restricted to the vector basis is an exact
      orthogonal projector, on any mesh.
  ``"p1"``
      ``Z_a = J∇φ_a`` with φ_a the piecewise-linear function behind the face function
      of a P1 :class:`~covder.ScalarBasis` (its ``vertex_functions``): exactly the
      co-exact fields of a P1 :class:`~covder.VectorBasis`, so P_curl restricted to
      that basis is again an exact orthogonal projector, on any triangulation.
      ``"auto"`` (the default) picks ``"p1"`` for a P1 scalar basis, ``"whitney"``
      otherwise.
  ``"face_gradient"``
      ``Z_a = J∇̃φ_a`` with the paper's gradient of face functions
      ``∇̃ = ∇_CR A`` (:func:`covder.face_gradient`): the Polthier–Preuss rotation on
      edges (circulation around each edge's diamond) tested against ``A φ_a``. It
      kills piecewise-linear gradient fields exactly, but ``∇̃`` of a face function
      carries O(h^0.5) face-to-face noise; on irregular scans (pymeshlab's cow) the
      squared cosines between span Z and the vector basis drop to 0.25-0.84, so the
      "projection" shrinks the flow.
* Poisson solve ("Δs = -ω", Δ the PSD Laplacian): ``poisson="galerkin"`` (default)
  solves ``K s = -ω`` with the stiffness ``K_ab = ∫⟨Z_a, Z_b⟩``, which makes
  ``P_curl X = Σ s_a Z_a`` the exact L²-orthogonal projection of face fields onto
  ``span{Z_a}`` (idempotent, self-adjoint); ``poisson="spectral"`` divides by the
  basis eigenvalues, ``s_a = -ω_a / λ_a`` (the paper's wording). The constant
  (a = 0) is skipped in both.
* Kinetic energy is ``∫‖U‖²`` (no factor ½); for ``U = Σ a_i Ψ_i`` it is ``|a|²``.
* On surfaces of genus g > 0 the 2g harmonic fields are divergence-free too; the
  paper's ``J∇s`` misses them, :class:`FluidModel` adds them (``harmonic=True``).

The reduced model
-----------------
For a :class:`~covder.VectorBasis` Ψ (k fields) and scalar basis Φ (N functions)
everything the equation needs is fixed and small: with ``D̂_i = Φᵀ A_f D̃_{Ψ_i} Φ``
(N × N, ``A_f`` the face areas; eq. 9 in the reduced basis), the component
coefficients ``C_c = Φᵀ A_f Ψ^(c)`` (N × k), ``E_c = Φᵀ A_f Z^(c)`` (N × N),
``M = ⟨Ψ_l, Z_a⟩`` (k × N) and the Poisson matrix S (``s = S ω``),

    T[:, i, j] = M S Σ_c E_cᵀ D̂_i C_c[:, j]    (coefficients of P_curl(∇̃_{Ψ_i} Ψ_j))

and ``da/dt = -Σ_ij a_i a_j T[:, i, j]``. :class:`FluidModel` keeps the factors
(D̂ is k × N × N, 24 MB for k = 300, N = 100) rather than T (k³), so one right-hand
side costs ``O(k N²)`` — about 0.7 ms for k = 300, N = 100 — and touches no
mesh-sized array; :meth:`FluidModel.tensor` materialises T when wanted. Building D̂
is the one mesh-sized pass, ``O(F N² k)`` (10-14 s for k = 300, N = 100 on 20,480
faces, 2 shared cores).

Time integration (:func:`simulate`): ``solve_ivp`` RK45 (the paper's ode45) and
DOP853, and exponential integrators that advect the state by ``exp(-h B(U))`` with
``B(U) = P_curl ∇̃_U`` in the basis (the paper's suggestion in Section 6); the
``"exponential-skew"`` variant uses B's skew part, so each step is orthogonal and
the kinetic energy is conserved to round-off. This is the integrator of Section 6:
the paper's parallel transport ``Γ_{U,t} = exp(t ∇̃_U)`` (eq. 12) with ``t = -h``
carries U back along its own flow lines (semi-Lagrangian advection, as the paper
notes), here compressed to the divergence-free subspace (``Qᵀ P_curl ∇̃_U Q``) and
with U frozen at the step's midpoint; Lemma 4 (``∇_U`` is anti-symmetric iff U is
divergence-free) is why dropping B's symmetric part only removes discretisation error.

Viscosity (beyond the paper; Section 4.2 and 6: "the killing operator can be used for
simulating viscous flow")
------------------------------------------------------------------------------------
Surface Navier–Stokes adds ``ν P_curl(2 div Def U)``, ``Def U = K_U = ½(∇U + ∇Uᵀ)``
(the paper's Killing operator). Tested against a divergence-free v,
``∫⟨2 div Def U, v⟩ = -∫ 2⟨Def U, Def v⟩``, so in the L²-orthonormal basis

    da/dt = (inviscid) - ν K a,   aᵀ K a = ∫ 2|Def U|² = ½ ∫‖∇U + ∇Uᵀ‖²,

K = ½ × the Killing form of :func:`covder.design.energy_matrices` (which is
``∫‖∇V + ∇Vᵀ‖²``, the full Frobenius norm), assembled on the fields of the
divergence-free subspace Q with the model's own scalar basis (the reduced Jacobian of
the design module) and returned as ``Q K_Q Qᵀ`` (:meth:`FluidModel.viscous_matrix`).
For divergence-free U, ``∫2|Def U|² = ∫ω² - 2∫K_G|U|²`` (Bochner; K_G the Gauss
curvature), so on the unit sphere ``2 div Def(J∇Y_ℓ) = -(ℓ(ℓ+1) - 2) J∇Y_ℓ``: the
rotations (ℓ = 1, Killing fields) are not damped, ℓ = 2 decays at 4ν, ℓ = 3 at 10ν
(the energy at twice those rates). For contrast ``viscous_operator="hodge"`` uses the
Hodge Laplacian, ``aᵀ K a = ∫ω²`` (vorticity on Φ; for divergence-free U the Hodge
energy is the enstrophy), i.e. the vorticity equation ``∂ω/∂t = ... + νΔω``: rate
ν ℓ(ℓ+1), which wrongly damps the rigid rotation at 2ν on the sphere.

The linear term is treated exactly by the exponential integrators: it joins the
generator, ``b₁ = exp(-h (B((b₀+b₁)/2) + ν K_Q)) b₀`` (the same midpoint iteration).
Then a state that is an eigenvector of both (a steady mode) decays exactly at its
rate, the step stays second order, and with the skew generator each step is a
contraction (``d|b|²/dt = -2ν bᵀK_Q b ≤ 0`` for the frozen linear system), so the
energy decreases monotonically for ν > 0 and is conserved to round-off for ν = 0.
RK45 / DOP853 add ``-ν K a`` to the right-hand side. ``viscosity=0`` runs exactly the
inviscid code (nothing is built or added).
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
from numpy.typing import NDArray

from .basis import ScalarBasis, VectorBasis
from .mesh import Mesh
from .operators import covariant_derivative, face_gradient

__all__ = [
    "CurlProjection",
    "FluidModel",
    "Simulation",
    "euler_rhs",
    "simulate",
    "steady_states",
    "steady_state_residual",
    "killing_field",
    "harmonic_stream_field",
    "eigenvalue_group",
    "mean_norm",
    "periodic_initial_state",
    "periodic_flow",
    "SphereRotation",
    "vorticity_histogram_distance",
    "tangent_frame",
    "place_vortices",
    "point_vortex_state",
    "track_vortices",
    "vorticity_maxima",
    "track_cores",
    "merge_events",
    "vortex_layout",
    "vortex_flow",
    "benchmark",
    "method_tag",
    "viscous_decay_rates",
    "viscous_periodic_flow",
    "viscous_rate_coefficient",
    "viscosity_experiment",
    "POISSON",
    "CURLS",
    "METHODS",
    "VORTEX_KINDS",
    "VISCOUS_OPERATORS",
]

log = logging.getLogger(__name__)

POISSON = ("galerkin", "spectral")
CURLS = ("auto", "whitney", "p1", "face_gradient")
#: viscous terms of :func:`simulate` (module docstring, "Viscosity")
VISCOUS_OPERATORS = ("deformation", "hodge")


# --------------------------------------------------------------------------- mesh level
class CurlProjection:
    """The divergence-free projection P_curl on face fields of a mesh (Section 5.3).

    Built once from a :class:`~covder.ScalarBasis` Φ (N functions): the discrete
    rotated gradients ``Z_a ≈ J∇φ_a`` (F × 3 each; ``Z_0 = 0``) and their stiffness.
    ``P_curl X = Σ s_a Z_a`` with ``s = S ω``, ``ω_a = -∫⟨X, Z_a⟩`` (module docstring).

    Parameters
    ----------
    scalar : ScalarBasis
    poisson : "galerkin" or "spectral"
        How ``Δs = -ω`` is solved.
    curl : "auto", "whitney", "p1" or "face_gradient"
        Which discrete ``Z_a``: the Whitney sharp of the co-exact 1-form
        ``-⋆1⁻¹ d1ᵀ φ_a``, ``J∇φ_a`` of the P1 functions behind a P1 scalar basis, or
        ``J∇̃φ_a`` with the paper's face gradient; "auto": "p1" for a P1 scalar
        basis, else "whitney".
    stream : ScalarBasis, optional
        The stream functions whose rotated gradients are the Z_a (P1, curl "p1"); by
        default ``scalar`` on a closed mesh. On an open mesh the default is a
        Dirichlet P1 basis of the same size (``scalar`` itself if it is one): ψ = 0
        on the boundary makes every ``J∇ψ`` tangent to it, so P_curl projects onto
        the divergence-free fields with a no-penetration wall (U·n = 0); the flows
        circulating around the other boundary loops are the vector basis's harmonic
        fields (``harmonic=True`` in :class:`FluidModel`). Vorticity coefficients are
        then taken against the stream functions (``ω_a = ∫ curl(X) ψ_a``, no boundary
        term since ψ_a = 0 there).

    Attributes
    ----------
    gradients : (F, 3, N) float64
        ``∇̃ φ_a`` (:func:`covder.face_gradient`), tangent to the faces; the
        directional derivative ``D̃_U φ_a = ⟨∇̃φ_a, U⟩`` (eq. 9) uses them.
    rotated_gradients : (N, F, 3) float64
        ``Z_a``, tangent to the faces.
    stiffness : (N, N) float64
        ``K_ab = ∫⟨Z_a, Z_b⟩`` (PSD, row and column 0 zero).
    """

    def __init__(self, scalar: ScalarBasis, poisson: str = "galerkin",
                 curl: str = "auto", *, stream: ScalarBasis | None = None) -> None:
        if poisson not in POISSON:
            raise ValueError(f"poisson must be one of {POISSON}; got {poisson!r}")
        if curl not in CURLS:
            raise ValueError(f"curl must be one of {CURLS}; got {curl!r}")
        if curl == "auto":
            curl = "p1" if scalar.construction == "p1" else "whitney"
        if curl == "p1" and scalar.construction != "p1":
            raise ValueError("curl='p1' needs a P1 scalar basis (construction='p1'); got "
                             f"construction={scalar.construction!r}")
        self.scalar = scalar
        self.mesh = scalar.mesh
        self.poisson = poisson
        self.curl = curl
        mesh = self.mesh
        if stream is None:
            stream = scalar
            if not mesh.closed and scalar.boundary != "dirichlet":
                n_inner = int(np.sum(~mesh.boundary_vertex_mask))
                stream = ScalarBasis(mesh, min(scalar.size, n_inner), boundary="dirichlet")
        if stream is not scalar and (stream.construction != "p1" or curl != "p1"):
            raise ValueError("a separate stream basis needs P1 bases and curl='p1'")
        if stream.mesh.n_faces != mesh.n_faces:
            raise ValueError(f"the stream basis has {stream.mesh.n_faces} faces, the mesh "
                             f"{mesh.n_faces}")
        #: the stream functions of the Z_a (module docstring); ``scalar`` when closed
        self.stream = stream
        # the constant (function 0 of a Neumann basis) has no rotated gradient
        self._skip = 1 if stream.boundary == "neumann" else 0
        Phi = scalar.functions
        self._gradients: NDArray[np.float64] | None = None
        # curl "p1": Z = (J∇ hat functions) @ vertex functions, kept factored so that the
        # (N, N) products below cost O(V N²) instead of O(F N²)
        self._jgrad: list[sp.csr_matrix] | None = None
        if curl == "face_gradient":
            Z = np.cross(mesh.face_normals[:, :, None], self.gradients, axis=1)  # J = n ×
            Z = Z.transpose(2, 0, 1)
        elif curl == "p1":
            from . import dec

            G = dec.p1_gradient(mesh).tocoo()
            n = mesh.face_normals[G.row // 3]
            c = G.row % 3
            # (n × e_c') components: row 3f + c of J∇λ_k = n_{c+1} g_{c+2} - n_{c+2} g_{c+1}
            parts = []
            for k in range(3):
                i1, i2 = (k + 1) % 3, (k + 2) % 3
                w = np.where(c == i2, n[:, i1], 0.0) - np.where(c == i1, n[:, i2], 0.0)
                parts.append(sp.csr_matrix((w * G.data, (G.row // 3, G.col)),
                                           shape=(mesh.n_faces, mesh.n_vertices)))
            self._jgrad = parts
            self._vertex_functions = np.array(stream.vertex_functions, dtype=np.float64)
            if self._skip:
                self._vertex_functions[:, 0] = 0.0  # the constant: its gradient is round-off
            Z = np.stack([J @ self._vertex_functions for J in parts], axis=2)  # (F, N, 3)
            Z = Z.transpose(1, 0, 2)
        else:
            # -♯(⋆1⁻¹ d1ᵀ φ): the co-exact 1-form of φ, Whitney sharp (≈ J∇φ)
            from . import dec

            beta = (dec.d1(mesh).T @ Phi) / dec.star1(mesh, scalar.dual).diagonal()[:, None]
            Z = -(dec.whitney_sharp(mesh) @ beta).T.reshape(-1, mesh.n_faces, 3)
        self.rotated_gradients = np.ascontiguousarray(Z)  # (N, F, 3)
        if self._jgrad is not None:
            a = mesh.face_areas
            K = sum(J.T @ sp.diags(a) @ J for J in self._jgrad)  # (V, V) sparse
            self.stiffness = self._vertex_functions.T @ (K @ self._vertex_functions)
        else:
            Zw = self._flat(self.rotated_gradients)
            a3 = np.repeat(mesh.face_areas, 3)
            self.stiffness = (Zw * a3) @ Zw.T
        self._solver = self._poisson_matrix()

    @property
    def gradients(self) -> NDArray[np.float64]:
        """(F, 3, N) ``∇̃ φ_a`` (computed on first use)."""
        if self._gradients is None:
            self._gradients = (face_gradient(self.mesh) @ self.scalar.functions).reshape(
                self.mesh.n_faces, 3, -1)
        return self._gradients

    def component_products(self, W: NDArray[np.float64], c: int) -> NDArray[np.float64]:
        """(n, N) ``Σ_f W[i, f] (Z_b)_c(f)`` for (n, F) face weights W and component c
        (the area is not included). For the P1 curl the sum runs through the factored
        ``Z = (J∇λ) V``: O(F n + V n N) instead of O(F n N)."""
        if self._jgrad is not None:
            return (self._jgrad[c].T @ W.T).T @ self._vertex_functions
        return W @ self.rotated_gradients[:, :, c].T

    @staticmethod
    def _flat(X: NDArray) -> NDArray:
        return X.reshape(X.shape[0], -1)

    def _poisson_matrix(self) -> NDArray[np.float64]:
        """(N, N) S with ``s = S ω`` solving ``Δs = -ω`` (constant skipped)."""
        N = self.stream.size
        k = self._skip
        S = np.zeros((N, N))
        if N == k:
            return S
        if self.poisson == "galerkin":
            S[k:, k:] = -np.linalg.inv(self.stiffness[k:, k:])
        else:
            S[k:, k:] = -np.diag(1.0 / self.stream.eigenvalues[k:])
        return S

    @property
    def poisson_matrix(self) -> NDArray[np.float64]:
        """(N, N): stream-function coefficients ``s = S ω`` of ``Δs = -ω``."""
        return self._solver

    def vorticity_coefficients(self, X: NDArray[np.float64]) -> NDArray[np.float64]:
        """Scalar-basis coefficients (N,) of ``curl X`` for an (F, 3) field:
        ``ω_a = -∫⟨X, J∇̃φ_a⟩`` (weak; only X's tangent part counts). ``ω_0 = 0``."""
        a = self.mesh.face_areas
        return -np.einsum("afc,fc->a", self.rotated_gradients, a[:, None] * X)

    def vorticity(self, X: NDArray[np.float64]) -> NDArray[np.float64]:
        """The vorticity function (F,) ``Σ ω_a φ_a`` of an (F, 3) face field (φ_a the
        stream functions)."""
        return self.stream.function(self.vorticity_coefficients(X))

    def stream_coefficients(self, omega: NDArray[np.float64]) -> NDArray[np.float64]:
        """Coefficients of s with ``Δs = -ω`` from vorticity coefficients ω (N,)."""
        return self._solver @ omega

    def rotated_gradient(self, s: NDArray[np.float64]) -> NDArray[np.float64]:
        """``J ∇̃ s`` (F, 3) of a scalar-basis function with coefficients s (N,)."""
        return np.einsum("a,afc->fc", s, self.rotated_gradients)

    def project(self, X: NDArray[np.float64]) -> NDArray[np.float64]:
        """``P_curl X = J ∇̃ s``, ``Δs = -curl X``: (F, 3) -> (F, 3)."""
        return self.rotated_gradient(self.stream_coefficients(self.vorticity_coefficients(X)))


def _curl_projection(basis: VectorBasis | ScalarBasis, poisson: str,
                     curl: str) -> CurlProjection:
    sb = basis if isinstance(basis, ScalarBasis) else basis.scalar
    if sb is None:
        raise ValueError("the fluid solver needs a reduced scalar basis (VectorBasis n_scalar)")
    return CurlProjection(sb, poisson, curl)


def euler_rhs(
    basis: VectorBasis | ScalarBasis,
    U: NDArray[np.float64],
    *,
    projection: CurlProjection | None = None,
    poisson: str = "galerkin",
    curl: str = "auto",
    gradient: str = "auto",
) -> NDArray[np.float64]:
    """The Euler right-hand side ``-P_curl(∇̃_U U)`` (eq. 13) on the mesh: (F, 3).

    ``∇̃_U U`` is :func:`covder.covariant_derivative` with the basis's scalar basis
    (``basis.scalar``; a :class:`~covder.ScalarBasis` may be passed directly), and
    P_curl is :class:`CurlProjection` (built here from ``poisson`` and ``curl``
    unless ``projection`` is given). The result lies in ``span{Z_a}`` (the rotated
    gradients); it is not projected on the vector basis. Mesh-sized work: inside a
    time loop use :class:`FluidModel`, whose :meth:`~FluidModel.rhs` equals the
    basis coefficients of this (to round-off; ``harmonic=False`` on genus > 0).

    Parameters
    ----------
    basis : VectorBasis (with a scalar basis) or ScalarBasis
    U : (F, 3) float64, tangent to the faces (checked)
    projection : CurlProjection, optional
    poisson : "galerkin" or "spectral"
    curl : "auto", "whitney", "p1" or "face_gradient" (see :class:`CurlProjection`)
    gradient : "auto", "face" or "p1": the gradient in D̃_U, as :meth:`FluidModel.build`
    """
    P = projection if projection is not None else _curl_projection(basis, poisson, curl)
    mesh = P.mesh
    U = mesh.check_face_field(U, "U")
    W = covariant_derivative(mesh, U, U, P.scalar, gradient=gradient)
    return -P.project(W)


# --------------------------------------------------------------------------- reduced
def _directional_tensor(
    basis: VectorBasis, scalar: ScalarBasis, gradients: NDArray[np.float64]
) -> NDArray[np.float64]:
    """(k, N, N): ``D̂_i = Φᵀ A_f D̃_{Ψ_i} Φ`` for every basis field.

    ``D̃_U φ = ⟨∇̃φ, U⟩`` per face (eq. 9), so with the gradients ``∇̃Φ`` (F, 3, N) each
    field costs three scaled copies of an (F, N) array and one (N × F)(F × N) GEMM:
    ``O(F N² k)`` in all, with an (F, N) working set (measured faster than batching
    the fields into one large product).
    """
    F, N = scalar.functions.shape
    wPhiT = np.ascontiguousarray((scalar.functions * basis.mesh.face_areas[:, None]).T)
    g = [np.ascontiguousarray(gradients[:, c, :]) for c in range(3)]
    out = np.empty((basis.size, N, N))
    X = np.empty((F, N))
    tmp = np.empty((F, N))
    for i, psi in enumerate(basis.fields):
        np.multiply(psi[:, 0, None], g[0], out=X)
        for c in (1, 2):
            np.multiply(psi[:, c, None], g[c], out=tmp)
            X += tmp
        np.matmul(wPhiT, X, out=out[i])
    return out


@dataclass
class FluidModel:
    """The Euler equations (eq. 13) reduced to a :class:`~covder.VectorBasis`.

    Build with :meth:`FluidModel.build`. The state is the coefficient vector a (k,) of
    ``U = Σ a_i Ψ_i``; :meth:`rhs` is ``da/dt = -Σ_ij a_i a_j T[:, i, j]`` with T the
    coefficients of ``P_curl(∇̃_{Ψ_i} Ψ_j)`` (module docstring), evaluated in the
    factored form ``-Σ_c L_c D̂(U) C_c a``. Only :meth:`build`, :meth:`velocity`,
    :meth:`vorticity` and the diagnostics of :func:`simulate` touch mesh-sized arrays.

    Attributes
    ----------
    basis : VectorBasis (k fields)
    scalar : ScalarBasis (N functions), used both for ∇̃ and for P_curl
    directional : (k, N, N) float64
        ``D̂_i = Φᵀ A_f D̃_{Ψ_i} Φ``: the reduced directional derivative along Ψ_i.
        Computed on first use (``O(F N² k)``): the right-hand side of the solve_ivp
        methods needs it; the exponential methods use the advection tensor of the
        divergence-free subspace instead (``O(F r³)``, built directly from the mesh).
    gradient : str
        The resolved gradient of the scalar functions in D̃_U, "face" or "p1".
    components : (3, N, k) float64
        ``C_c = Φᵀ A_f Ψ^(c)``: scalar coefficients of the fields' ambient components.
    curl_components : (3, N, N) float64
        ``E_c = Φᵀ A_f (J∇̃Φ)^(c)``: the vorticity coefficients of a field whose
        ambient components have scalar coefficients x_c are ``-Σ_c E_cᵀ x_c``.
    stream_fields : (k, N) float64
        ``M[l, a] = ∫⟨Ψ_l, J∇̃φ_a⟩``: basis coefficients of the rotated gradients; the
        vorticity coefficients of ``U = Ψ a`` are ``-Mᵀ a``.
    poisson : (N, N) float64
        s = S ω solves ``Δs = -ω`` (:attr:`CurlProjection.poisson_matrix`).
    harmonic : (k, h) float64
        Orthonormal coefficient columns of the basis's harmonic fields (h = 2 genus;
        empty on a sphere). They are divergence-free and curl-free, so P_curl (built
        from J∇̃s) misses them; with ``harmonic=True`` the projection adds them.
    left : (3, k, N) float64
        ``L_c = -M S E_cᵀ + H Hᵀ C_cᵀ``, so ``P_curl W`` has coefficients
        ``Σ_c L_c x_c`` for W with component coefficients x_c.
    subspace : (k, r) float64
        Orthonormal basis Q of the divergence-free coefficient subspace: the
        eigenvectors of the curl part of :attr:`projection` with eigenvalue above
        ``threshold`` (squared cosines of the principal angles between span Ψ and
        span J∇̃Φ), plus the harmonic columns.
    viscous_scalar : ScalarBasis or None
        Scalar basis of the deformation viscous form (None: Φ); see :meth:`build`.
    """

    basis: VectorBasis
    scalar: ScalarBasis
    components: NDArray[np.float64]
    curl_components: NDArray[np.float64]
    stream_fields: NDArray[np.float64]
    poisson: NDArray[np.float64]
    harmonic: NDArray[np.float64]
    poisson_method: str = "galerkin"
    threshold: float = 0.5
    left: NDArray[np.float64] = field(default=None, repr=False)
    projection_eigenvalues: NDArray[np.float64] = field(default=None, repr=False)
    subspace: NDArray[np.float64] = field(default=None, repr=False)
    build_seconds: float = 0.0
    viscous_scalar: ScalarBasis | None = field(default=None, repr=False)
    gradient: str = "face"
    stream: ScalarBasis | None = field(default=None, repr=False)
    _viscous: dict = field(default_factory=dict, repr=False)
    _directional: NDArray[np.float64] | None = field(default=None, repr=False)
    _reduced: _Reduced | None = field(default=None, repr=False)

    # -- construction
    @classmethod
    def build(
        cls,
        basis: VectorBasis,
        scalar: ScalarBasis | int | None = None,
        *,
        poisson: str = "galerkin",
        curl: str = "auto",
        harmonic: bool = True,
        threshold: float = 0.5,
        viscous_scalar: ScalarBasis | None = None,
        gradient: str = "auto",
        stream: ScalarBasis | None = None,
    ) -> FluidModel:
        """Precompute the reduced model: the projection, the components and the
        subspace, ``O(F N k)``; the directional tensor (``O(F N² k)``) and the subspace's
        advection tensor (``O(F r³)``) are computed when a method first needs them.

        Parameters
        ----------
        basis : VectorBasis
        scalar : ScalarBasis, int or None
            The scalar basis Φ (None: ``basis.scalar``; an int truncates it). A vector
            basis saved with another ``n_scalar`` can be reused: only the fields are
            taken from it.
        poisson : "galerkin" or "spectral"
        harmonic : bool
            Add the harmonic fields to the divergence-free projection (genus > 0).
        threshold : float in (0, 1)
            Squared-cosine cut that defines :attr:`subspace`.
        viscous_scalar : ScalarBasis, optional
            The scalar basis of the reduced Jacobian in the deformation (Killing)
            viscous form (:meth:`viscous_subspace_matrix`); default Φ. The form of a
            degree-ℓ field needs its components, of degree ℓ + 1, resolved: with Φ
            alone the top eigenvalue group of the subspace is under-damped (sphere
            level 3, N_f = 36, ℓ = 5: 7.7-7.9 instead of 28; with 64 functions
            26.0-26.2, the lower groups unchanged to 3e-4), so pass a larger basis
            (on the same mesh) when the top modes matter.
        gradient : "auto", "face" or "p1"
            Gradient of the scalar functions in the directional tensor D̂_i
            (:func:`covder.operators.scalar_gradients`): "auto" is the exact P1 gradient
            for a P1 scalar basis — then D̂_i is exactly skew for every divergence-free
            field, so the advection generator on the subspace is skew by construction —
            and the paper's face gradient ∇̃ = ∇_CR A otherwise.
        stream : ScalarBasis, optional
            The stream functions of P_curl (:class:`CurlProjection`; default: Φ on a
            closed mesh, a Dirichlet P1 basis of Φ's size on an open one).
        """
        if not 0.0 < threshold < 1.0:
            raise ValueError(f"threshold must be in (0, 1); got {threshold}")
        if scalar is None or isinstance(scalar, (int, np.integer)):
            sb = basis.scalar
            if sb is None:
                raise ValueError("the basis has no scalar basis: pass scalar=ScalarBasis(...)")
            if scalar is not None:
                sb = sb.truncated(int(scalar))
        else:
            sb = scalar
        if sb.mesh.n_faces != basis.mesh.n_faces:
            raise ValueError(f"the scalar basis has {sb.mesh.n_faces} faces, the vector "
                             f"basis {basis.mesh.n_faces}")
        if sb.size < 2:
            raise ValueError("the fluid model needs at least 2 scalar functions")
        if viscous_scalar is not None and viscous_scalar.mesh.n_faces != basis.mesh.n_faces:
            raise ValueError(f"viscous_scalar has {viscous_scalar.mesh.n_faces} faces, the "
                             f"vector basis {basis.mesh.n_faces}")
        t0 = time.perf_counter()
        mesh = basis.mesh
        basis = basis.with_scalar(sb)  # the same fields, with Φ as their scalar basis
        P = CurlProjection(sb, poisson, curl, stream=stream)
        a = mesh.face_areas
        wPhiT = (sb.functions * a[:, None]).T  # (N, F)
        Cc = np.stack([wPhiT @ basis.fields[:, :, c].T for c in range(3)])  # (3, N, k)
        E = np.stack([P.component_products(wPhiT, c) for c in range(3)])  # (3, N, N)
        M = sum(P.component_products(basis.fields[:, :, c] * a, c) for c in range(3))  # (k, N)
        H = np.zeros((basis.size, 0))
        if harmonic:
            from .basis import HARMONIC

            H = np.eye(basis.size)[:, basis.kinds == HARMONIC]
        from .operators import resolve_gradient

        # "p1" (auto for a P1 scalar basis): the exact gradients of the P1 functions, so
        # every D̂_i of a divergence-free field is exactly skew (Lemma 4 discretely)
        model = cls(basis=basis, scalar=sb, components=Cc, curl_components=E,
                    stream_fields=M, poisson=P.poisson_matrix, harmonic=H,
                    poisson_method=poisson, threshold=threshold,
                    viscous_scalar=viscous_scalar, gradient=resolve_gradient(sb, gradient),
                    stream=P.stream)
        model._init_derived()
        model.build_seconds = time.perf_counter() - t0
        log.info("FluidModel(k=%d, N_f=%d, F=%d, %s): built in %.2f s; divergence-free "
                 "subspace r = %d (%d harmonic)", basis.size, sb.size, mesh.n_faces, poisson,
                 model.build_seconds, model.subspace.shape[1], H.shape[1])
        return model

    def _init_derived(self) -> None:
        M, S, H = self.stream_fields, self.poisson, self.harmonic
        MS = -M @ S
        self.left = np.stack([MS @ self.curl_components[c].T
                              + H @ (self.components[c] @ H).T for c in range(3)])
        w, V = np.linalg.eigh(MS @ M.T)
        order = np.argsort(w)[::-1]
        w, V = w[order], V[:, order]
        self.projection_eigenvalues = w
        Q = V[:, w > self.threshold]
        if H.shape[1]:
            Hp = H - Q @ (Q.T @ H)
            Hq, _ = np.linalg.qr(Hp)
            Q = np.hstack([Q, Hq])
        self.subspace = np.ascontiguousarray(Q)

    def scalar_gradients(self) -> NDArray[np.float64]:
        """(F, 3, N): the gradients of the scalar functions in D̃_U (:attr:`gradient`;
        recomputed, cheap: one sparse product)."""
        from .operators import scalar_gradients

        return scalar_gradients(self.scalar, self.gradient)

    @property
    def directional(self) -> NDArray[np.float64]:
        """(k, N, N) ``D̂_i`` (class docstring), computed on first use and cached."""
        if self._directional is None:
            t0 = time.perf_counter()
            self._directional = _directional_tensor(self.basis, self.scalar,
                                                    self.scalar_gradients())
            log.info("directional tensor (k=%d, N=%d): %.2f s", self.size, self.n_scalar,
                     time.perf_counter() - t0)
        return self._directional

    def reduced(self) -> _Reduced:
        """The model on its divergence-free subspace (cached): the exponential
        methods' generator from the advection tensor ``T[i, l, j]``, built directly
        from the mesh arrays (:func:`_advection_tensor`)."""
        if self._reduced is None:
            self._reduced = _Reduced.of(self)
        return self._reduced

    # -- sizes
    @property
    def size(self) -> int:
        """k, the number of basis fields (length of a state vector)."""
        return self.basis.size

    @property
    def n_scalar(self) -> int:
        """N, the number of scalar functions."""
        return self.scalar.size

    # -- linear pieces
    @property
    def projection(self) -> NDArray[np.float64]:
        """P_curl in the basis, (k, k): ``-M S Mᵀ + H Hᵀ`` (``M K⁺ Mᵀ + H Hᵀ`` for the
        Galerkin solve), the coefficients of ``P_curl(Ψ w)`` projected back on Ψ.
        Symmetric; the curl part's eigenvalues lie in [0, 1] for the Galerkin solve.
        Not exactly idempotent (span J∇̃Φ is not inside span Ψ): see :attr:`projector`."""
        M, H = self.stream_fields, self.harmonic
        return -M @ self.poisson @ M.T + H @ H.T

    @property
    def projector(self) -> NDArray[np.float64]:
        """``Q Qᵀ`` (k, k): the exact orthogonal projector on :attr:`subspace`."""
        Q = self.subspace
        return Q @ Q.T

    def directional_matrix(self, a: NDArray[np.float64]) -> NDArray[np.float64]:
        """``D̂(U) = Σ_i a_i D̂_i`` (N, N) for ``U = Ψ a``: ``D̃_U`` on scalar coefficients."""
        return np.tensordot(a, self.directional, axes=1)

    def advection(self, a: NDArray[np.float64]) -> NDArray[np.float64]:
        """∇̃_U in the basis for ``U = Ψ a`` (k, k), ``Σ_c C_cᵀ D̂(U) C_c``: the same
        matrix as :func:`covder.nabla_u_matrix` (convention "action")."""
        Dm = self.directional_matrix(a)
        return sum(self.components[c].T @ Dm @ self.components[c] for c in range(3))

    def curl_advection(self, a: NDArray[np.float64]) -> NDArray[np.float64]:
        """``B(U)`` (k, k) with ``B v`` the coefficients of ``P_curl(∇̃_U Ψv)``;
        ``rhs(a) = -B(Ψa) a``."""
        Dm = self.directional_matrix(a)
        return sum(self.left[c] @ Dm @ self.components[c] for c in range(3))

    # -- the equation
    def rhs(self, a: NDArray[np.float64]) -> NDArray[np.float64]:
        """``da/dt`` = coefficients of ``-P_curl(∇̃_U U)`` for ``U = Ψ a``: (k,) -> (k,).
        Cost ``O(k N²)``; equals the Ψ-coefficients of :func:`euler_rhs` (to
        round-off) when ``harmonic`` is off or the surface has genus 0."""
        Dm = self.directional_matrix(a)
        return -sum(self.left[c] @ (Dm @ (self.components[c] @ a)) for c in range(3))

    def tensor(self) -> NDArray[np.float64]:
        """T (k, k, k) with ``T[:, i, j]`` the coefficients of ``P_curl(∇̃_{Ψ_i} Ψ_j)``,
        so that ``rhs(a) = -einsum('lij,i,j->l', T, a, a)``. Memory 8 k³ bytes."""
        return _advection_tensor(self, np.eye(self.size)).transpose(1, 0, 2)

    # -- viscosity
    def viscous_subspace_matrix(self, operator: str = "deformation") -> NDArray[np.float64]:
        """The viscous form on the divergence-free subspace Q, (r, r) symmetric PSD:
        ``bᵀ K_Q b = ∫ 2|Def U|² = ½∫‖∇U + ∇Uᵀ‖²`` for ``U = Ψ Q b`` ("deformation")
        or ``∫ω²`` ("hodge"); units |U|² / length² (module docstring, "Viscosity").
        Cached. "deformation" is half the Killing form of
        :func:`covder.design.energy_matrices` of the r fields ``Ψ Q`` with the reduced
        Jacobian on :attr:`viscous_scalar` (default Φ; one mesh-sized pass,
        ``O(F N r)``); "hodge" is ``Qᵀ M Mᵀ Q`` from the vorticity coefficients
        ``-Mᵀ a``."""
        if operator not in VISCOUS_OPERATORS:
            raise ValueError(f"viscous_operator must be one of {VISCOUS_OPERATORS}; "
                             f"got {operator!r}")
        if operator not in self._viscous:
            t0 = time.perf_counter()
            Q = self.subspace
            if operator == "hodge":
                W = self.stream_fields.T @ Q  # (N, r): vorticity coefficients (sign irrelevant)
                K = W.T @ W
            else:
                from .design import energy_matrices

                b = self.basis
                sb = self.scalar if self.viscous_scalar is None else self.viscous_scalar
                # the subspace's fields as a basis of their own: energy_matrices reads only
                # the fields and their scalar-basis components (r <= N_f - 1 + 2 genus, so
                # its N_D < 3 (N_f - 1) check passes even when k > 3 (N_f - 1))
                sub = VectorBasis.from_fields(b.mesh, np.einsum("kr,kfc->rfc", Q, b.fields),
                                              scalar=sb)
                K = 0.5 * energy_matrices(sub).killing
            self._viscous[operator] = 0.5 * (K + K.T)
            log.info("viscous form %s on the %d-dimensional subspace: %.2f s", operator,
                     Q.shape[1], time.perf_counter() - t0)
        return self._viscous[operator]

    def viscous_matrix(self, operator: str = "deformation") -> NDArray[np.float64]:
        """K (k, k), symmetric PSD, of the viscous term ``da/dt = ... - ν K a``:
        ``Q K_Q Qᵀ`` (:meth:`viscous_subspace_matrix`), so ``aᵀ K a = ∫2|Def U|²``
        ("deformation") or ``∫ω²`` ("hodge") for divergence-free ``U = Ψ a``, and K
        vanishes off the divergence-free subspace."""
        Q = self.subspace
        return Q @ self.viscous_subspace_matrix(operator) @ Q.T

    # -- diagnostics
    def vorticity_coefficients(self, a: NDArray[np.float64]) -> NDArray[np.float64]:
        """Scalar coefficients of the vorticity of ``U = Ψ a``: (k,) -> (N,), or
        (n, k) -> (n, N)."""
        return np.asarray(a) @ -self.stream_fields

    def vorticity(self, a: NDArray[np.float64]) -> NDArray[np.float64]:
        """The vorticity function (F,) of ``U = Ψ a`` (mesh-sized)."""
        return self.stream_basis.function(self.vorticity_coefficients(a))

    @property
    def stream_basis(self) -> ScalarBasis:
        """The stream functions of P_curl (:class:`CurlProjection`): Φ on a closed
        mesh, a Dirichlet P1 basis on an open one (the wall)."""
        return self.scalar if self.stream is None else self.stream

    def velocity(self, a: NDArray[np.float64]) -> NDArray[np.float64]:
        """The face field ``U = Ψ a`` (F, 3) (mesh-sized)."""
        return self.basis.field(a)

    def stream_state(self, s: NDArray[np.float64]) -> NDArray[np.float64]:
        """Basis coefficients (k,) of ``J∇̃ s`` for a stream function s with scalar
        coefficients (N,)."""
        return self.stream_fields @ s

    def vorticity_state(self, omega: NDArray[np.float64]) -> NDArray[np.float64]:
        """Basis coefficients (k,) of the flow ``J∇̃ s``, ``Δs = -ω``, whose vorticity
        has scalar coefficients ω (N,) (its constant part is dropped)."""
        return self.stream_fields @ (self.poisson @ omega)


# --------------------------------------------------------------------------- time stepping
METHODS = ("RK45", "DOP853", "exponential", "exponential-skew")


@dataclass
class _Reduced:
    """The model restricted to its divergence-free subspace Q (r dims): b = Qᵀ a, and
    the advection generator ``G(b)[l, j] = Σ_i b_i T[i, l, j]``: the coefficients of
    ``P_curl(∇̃_{ΨQ b} ΨQ_j)`` on ``ΨQ_l``."""

    Q: NDArray[np.float64]
    T: NDArray[np.float64]  # (r, r, r), [i, l, j]

    @classmethod
    def of(cls, model: FluidModel) -> _Reduced:
        t0 = time.perf_counter()
        Q = model.subspace
        T = _advection_tensor(model, Q)
        log.info("advection tensor of the %d-dimensional subspace: %.2f s", Q.shape[1],
                 time.perf_counter() - t0)
        return cls(Q=Q, T=T)

    def generator(self, b: NDArray[np.float64], skew: bool) -> NDArray[np.float64]:
        """Qᵀ B(Q b) Q (r, r): the curl-projected advection on the subspace."""
        G = np.tensordot(b, self.T, axes=1)
        return 0.5 * (G - G.T) if skew else G


def _advection_tensor(model: FluidModel, Q: NDArray[np.float64]) -> NDArray[np.float64]:
    """(r, r, r) ``T[i, l, j] = Σ_c (Qᵀ L_c D̂(ΨQ_i) C_c Q)[l, j]`` without the (k, N, N)
    directional tensor: with ``A_c = diag(area) Φ (Qᵀ L_c)ᵀ`` (F, r), the gradients of
    the fields' components ``H_c = ∇Φ (C_c Q)`` (F, 3, r) and the fields ``P = ΨQ``
    (F, 3, r), ``T[i, l, j] = Σ_c Σ_f A_c[f, l] ⟨P_i(f), H_c[f, :, j]⟩``: ``O(F r³ + F N r)``
    instead of ``O(F N² k)``, so large N_f costs little (the same sums, reordered)."""
    from .operators import scalar_gradients

    mesh = model.basis.mesh
    Phi = model.scalar.functions
    r = Q.shape[1]
    P = [np.ascontiguousarray(np.tensordot(model.basis.fields[:, :, d], Q, axes=(0, 0)))
         for d in range(3)]  # (F, r) each: component d of the subspace's fields
    w = mesh.face_areas[:, None]
    T = np.zeros((r, r, r))
    W = np.empty((mesh.n_faces, r))
    tmp = np.empty((mesh.n_faces, r))
    for c in range(3):
        A = (Phi @ (Q.T @ model.left[c]).T) * w  # (F, r)
        g = scalar_gradients(model.scalar, model.gradient, model.components[c] @ Q)
        H = [np.ascontiguousarray(g[:, d, :]) for d in range(3)]  # (F, r) each
        for i in range(r):
            np.multiply(P[0][:, i, None], H[0], out=W)
            for d in (1, 2):
                np.multiply(P[d][:, i, None], H[d], out=tmp)
                W += tmp
            T[i] += A.T @ W
    return T


@dataclass
class Simulation:
    """Frames and diagnostics of :func:`simulate`.

    Attributes
    ----------
    times : (n,) float64
        Frame times, ``linspace(0, t_end, n_frames)``.
    coefficients : (n, k) float64
        The state ``a(t)`` of ``U = Ψ a`` at each frame.
    diagnostics : pandas.DataFrame
        One row per frame: ``time``, ``energy`` (∫‖U‖² = |a|²), ``energy_ratio``
        (energy / energy at t = 0), ``norm_ratio`` (the paper's ∫‖U(t)‖ / ∫‖U(0)‖),
        ``enstrophy`` (∫ω²), ``total_vorticity`` (∫ω, zero by construction),
        ``vorticity_min`` / ``vorticity_max``, ``divergence_free`` (|Q Qᵀ a| / |a|).
    vorticity : (n, F) float32 or None
        The vorticity function of each frame (``keep_vorticity``).
    method, n_steps, nfev, wall_seconds, info
        What ran: the integrator, its steps (for RK45 / DOP853 estimated from the
        evaluations, 6 / 12 per step, rejected steps included), right-hand-side (or
        generator) evaluations, wall time and the solver's settings.
    """

    times: NDArray[np.float64]
    coefficients: NDArray[np.float64]
    diagnostics: object
    vorticity: NDArray[np.float32] | None
    method: str
    n_steps: int
    nfev: int
    wall_seconds: float
    info: dict = field(default_factory=dict)

    def arrays(self, prefix: str = "") -> dict[str, NDArray]:
        """The arrays to save (``covder.io.save_npz(path, **sim.arrays())``)."""
        out = {"times": self.times, "coefficients": self.coefficients,
               "n_steps": np.array(self.n_steps), "nfev": np.array(self.nfev),
               "wall_seconds": np.array(self.wall_seconds), "method": np.array(self.method)}
        for col in self.diagnostics.columns:
            out[col] = self.diagnostics[col].to_numpy()
        if self.vorticity is not None:
            out["vorticity"] = self.vorticity
        return {prefix + k: v for k, v in out.items()}


class _Progress:
    """Calls ``progress(t, energy)`` and logs at most every ``every`` wall seconds; draws
    a bar of simulated time when :mod:`covder.progress` bars are on (interactive runs)."""

    def __init__(self, progress: Callable[[float, float], None] | None, t_end: float,
                 e0: float, every: float) -> None:
        from .progress import Bar

        self.progress, self.t_end, self.e0, self.every = progress, t_end, e0, every
        self.last = time.perf_counter()
        self.bar = Bar("simulate", t_end)

    def __call__(self, t: float, a: NDArray[np.float64], force: bool = False) -> None:
        self.bar.draw(t, f"t = {t:.4g}")
        if force and t >= self.t_end:
            self.bar.close()
        now = time.perf_counter()
        if not force and now - self.last < self.every:
            return
        self.last = now
        e = float(a @ a)
        log.info("t = %.4g / %.4g, energy %.8g (ratio %.6f)", t, self.t_end, e,
                 e / self.e0 if self.e0 else np.nan)
        if self.progress is not None:
            self.progress(float(t), e)


def simulate(
    model: FluidModel,
    a0: NDArray[np.float64],
    t_end: float,
    n_frames: int = 101,
    method: str = "RK45",
    *,
    rtol: float = 1e-6,
    atol: float = 1e-9,
    n_steps: int | None = None,
    time_step: float | None = None,
    max_step: float = np.inf,
    iterations: int = 2,
    project: bool = True,
    keep_vorticity: bool = True,
    progress: Callable[[float, float], None] | None = None,
    progress_every: float = 10.0,
    viscosity: float = 0.0,
    viscous_operator: str = "deformation",
) -> Simulation:
    """Integrate ``da/dt = model.rhs(a) - ν K a`` from ``a0`` to ``t_end``.

    ``viscosity`` ν ≥ 0 (length² / time) and ``viscous_operator`` ("deformation":
    ``2 div Def U``, the Killing operator; "hodge": the Hodge Laplacian) choose the
    viscous term K = :meth:`FluidModel.viscous_matrix` (module docstring,
    "Viscosity"); ν = 0 (default) is the inviscid Euler equation (eq. 13), computed by
    exactly the same code as without the argument.

    Methods
    -------
    ``"RK45"``, ``"DOP853"``
        :func:`scipy.integrate.solve_ivp` (Dormand–Prince 5(4), the paper's ode45; and
        8(5,3)) on the full k-dimensional model, adaptive steps with ``rtol``/``atol``
        (and at most ``max_step``).
    ``"exponential"``
        The exponential integrator the paper proposes: the velocity is advected by
        ``exp(-h B(U))`` where ``B(U) = P_curl ∇̃_U`` in the basis
        (:meth:`FluidModel.curl_advection`) restricted to the divergence-free
        subspace Q, with ``U`` taken at the step's midpoint (``iterations``
        fixed-point sweeps of ``b₁ = exp(-h B((b₀ + b₁)/2)) b₀``): second order and
        time-symmetric. ``n_steps`` fixed steps, or steps of at most ``time_step``
        (default: 0.01 time units), at least 4 per frame.
    ``"exponential-skew"``
        The same with B replaced by its skew-symmetric part, so every step is an
        orthogonal map: kinetic energy is conserved to round-off.

    With ν > 0 the exponential methods exponentiate ``B + ν K_Q`` (the viscous term
    exactly; with the skew B every step is a contraction, so the energy decreases
    monotonically), and RK45 / DOP853 add ``-ν K a`` to the right-hand side.

    ``project`` replaces a0 by its orthogonal projection on the divergence-free
    subspace first (the removed fraction is logged); the exponential methods always
    work in that subspace. Progress: ``progress(t, energy)`` and a log line every
    ``progress_every`` wall seconds. Only the frames touch mesh-sized arrays (the
    norm ratio and the vorticity field); a step does ``O(k N²)`` work.

    Returns
    -------
    Simulation
    """
    import pandas as pd
    from scipy.integrate import solve_ivp

    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}; got {method!r}")
    a0 = np.asarray(a0, dtype=np.float64)
    if a0.shape != (model.size,):
        raise ValueError(f"a0 must have shape ({model.size},); got {a0.shape}")
    if not np.all(np.isfinite(a0)):
        raise ValueError("a0 has non-finite entries")
    if not (np.isfinite(t_end) and t_end > 0):
        raise ValueError(f"t_end must be positive and finite; got {t_end}")
    try:
        viscosity = float(viscosity)
    except (TypeError, ValueError):
        raise ValueError(f"viscosity must be a number; got {viscosity!r}") from None
    if not (np.isfinite(viscosity) and viscosity >= 0):
        raise ValueError(f"viscosity must be finite and non-negative; got {viscosity}")
    if viscous_operator not in VISCOUS_OPERATORS:
        raise ValueError(f"viscous_operator must be one of {VISCOUS_OPERATORS}; "
                         f"got {viscous_operator!r}")
    # the viscous form on the subspace, or None: ν = 0 runs exactly the inviscid code
    Kq = model.viscous_subspace_matrix(viscous_operator) if viscosity > 0 else None
    n_frames = int(n_frames)
    if n_frames < 2:
        raise ValueError(f"n_frames must be at least 2; got {n_frames}")
    Q = model.subspace
    if project or method.startswith("exponential"):
        b0 = Q.T @ a0
        pa = Q @ b0
        lost = float(np.linalg.norm(a0 - pa) / max(np.linalg.norm(a0), 1e-300))
        log.info("initial state projected on the divergence-free subspace: "
                 "removed %.3g of its norm", lost)
        a0 = pa
    e0 = float(a0 @ a0)
    times = np.linspace(0.0, float(t_end), n_frames)
    report = _Progress(progress, float(t_end), e0, progress_every)
    t_start = time.perf_counter()
    info: dict = {"method": method}
    if Kq is not None:
        info.update(viscosity=viscosity, viscous_operator=viscous_operator)
    if method in ("RK45", "DOP853"):
        nfev = 0

        def f(t, a):
            nonlocal nfev
            nfev += 1
            report(t, a)
            if Kq is None:
                return model.rhs(a)
            return model.rhs(a) - viscosity * (Q @ (Kq @ (Q.T @ a)))

        sol = solve_ivp(f, (0.0, float(t_end)), a0, method=method, t_eval=times,
                        rtol=rtol, atol=atol, max_step=max_step)
        if sol.status != 0:
            raise RuntimeError(f"solve_ivp ({method}) failed: {sol.message}")
        A = sol.y.T
        n_acc = _accepted_steps(method, sol.nfev)
        info.update(rtol=rtol, atol=atol, max_step=max_step)
    else:
        R = model.reduced()
        skew = method == "exponential-skew"
        per_frame = _steps_per_frame(t_end, n_frames, n_steps, time_step)
        h = float(t_end) / ((n_frames - 1) * per_frame)
        b = Q.T @ a0
        B = np.empty((n_frames, b.size))
        B[0] = b
        nfev = 0
        if Kq is None:
            generator = R.generator
        else:
            nuK = viscosity * Kq

            def generator(b, skew):
                return R.generator(b, skew) + nuK

        for fr in range(1, n_frames):
            for s in range(per_frame):
                b1 = sla.expm(-h * generator(b, skew)) @ b
                nfev += 1
                for _ in range(iterations):
                    b1 = sla.expm(-h * generator(0.5 * (b + b1), skew)) @ b
                    nfev += 1
                b = b1
                report(times[fr - 1] + (s + 1) * h, b)
            B[fr] = b
        A = B @ Q.T
        n_acc = (n_frames - 1) * per_frame
        info.update(step=h, iterations=iterations)
    wall = time.perf_counter() - t_start
    report(float(t_end), A[-1], force=True)
    diag, vort = _diagnostics(model, times, A, keep_vorticity)
    log.info("%s: %d steps, %d evaluations, %.2f s; energy ratio %.6f .. %.6f", method,
             n_acc, nfev, wall, diag["energy_ratio"].min(), diag["energy_ratio"].max())
    return Simulation(times=times, coefficients=A, diagnostics=pd.DataFrame(diag),
                      vorticity=vort, method=method, n_steps=n_acc, nfev=nfev,
                      wall_seconds=wall, info=info)


def method_tag(method: str) -> str:
    """The method's name as an identifier (for array keys): "exponential-skew" ->
    "exponential_skew"."""
    return method.replace("-", "_")


def _steps_per_frame(t_end: float, n_frames: int, n_steps: int | None,
                     time_step: float | None) -> int:
    frames = n_frames - 1
    if n_steps is None:
        dt = 0.01 if time_step is None else float(time_step)
        if not dt > 0:
            raise ValueError(f"time_step must be positive; got {time_step}")
        n_steps = max(int(np.ceil(t_end / dt - 1e-9)), 4 * frames)
    return max(1, int(np.ceil(int(n_steps) / frames)))


def _accepted_steps(method: str, nfev: int) -> int:
    # Dormand-Prince with FSAL: 6 evaluations per step (RK45), 12 (DOP853); solve_ivp
    # does not report the step count itself
    return int(round(nfev / (6 if method == "RK45" else 12)))


def _diagnostics(model: FluidModel, times: NDArray, A: NDArray, keep: bool):
    mesh = model.basis.mesh
    area = mesh.face_areas
    W = model.vorticity_coefficients(A)  # (n, N)
    energy = np.einsum("ij,ij->i", A, A)
    l1 = np.array([float(area @ np.linalg.norm(model.velocity(a), axis=1)) for a in A])
    vort = model.stream_basis.functions @ W.T  # (F, n)
    Q = model.subspace
    div_free = np.linalg.norm(A @ Q, axis=1) / np.maximum(np.linalg.norm(A, axis=1), 1e-300)
    diag = {
        "time": times,
        "energy": energy,
        "energy_ratio": energy / energy[0],
        "norm_ratio": l1 / l1[0],
        "enstrophy": np.einsum("ij,ij->i", W, W),
        "total_vorticity": area @ vort,
        "vorticity_min": vort.min(axis=0),
        "vorticity_max": vort.max(axis=0),
        "divergence_free": div_free,
    }
    return diag, (np.ascontiguousarray(vort.T, dtype=np.float32) if keep else None)


# --------------------------------------------------------------------------- experiments
def _unit(v: NDArray) -> NDArray[np.float64]:
    v = np.asarray(v, dtype=np.float64)
    n = np.linalg.norm(v)
    if not (np.isfinite(n) and n > 0):
        raise ValueError(f"expected a nonzero finite vector; got {v}")
    return v / n


def mean_norm(mesh: Mesh, X: NDArray[np.float64]) -> float:
    """Area-weighted mean of the pointwise norm of a face field, ``∫‖X‖ / area``."""
    return float(mesh.face_areas @ np.linalg.norm(X, axis=1) / mesh.total_area)


def killing_field(
    mesh: Mesh, axis: NDArray | tuple = (0.0, 0.0, 1.0), omega: float = 1.0
) -> NDArray[np.float64]:
    """The rotation ``Ω axis × x`` of the unit sphere (counter-clockwise about ``axis``
    seen from outside, angular speed Ω): ``P_face(P_sphere a)`` at each face's point on
    the sphere (:func:`covder.analytic.sample_face_field`). Its vorticity is
    ``2Ω ⟨axis, x⟩``. (F, 3)."""
    from . import analytic as an

    w = omega * _unit(axis)
    return an.sample_face_field(mesh, an.UNIT_SPHERE,
                                lambda x: np.cross(np.broadcast_to(w, x.shape), x))


def steady_state_residual(
    projection: CurlProjection, U: NDArray[np.float64]
) -> float:
    """``mean‖P_curl(∇̃_U U)‖ / mean‖U‖`` (area-weighted means) on the mesh."""
    r = euler_rhs(projection.scalar, U, projection=projection)
    return mean_norm(projection.mesh, r) / mean_norm(projection.mesh, U)


def _clusters(eigenvalues: NDArray[np.float64], rtol: float = 0.05) -> list[tuple[int, int]]:
    """[start, stop) ranges of nearly equal eigenvalues (the sphere's ℓ groups)."""
    out, i = [], 0
    for j in range(1, len(eigenvalues) + 1):
        if j == len(eigenvalues) or eigenvalues[j] - eigenvalues[j - 1] > rtol * max(
            eigenvalues[j], 1e-12
        ):
            out.append((i, j))
            i = j
    return out


def eigenvalue_group(scalar: ScalarBasis, group: int) -> NDArray[np.int64]:
    """Indices of the scalar basis functions in eigenvalue group ``group`` (0: the
    constant; on the unit sphere group ℓ holds the 2ℓ + 1 functions of degree ℓ,
    eigenvalue ≈ ℓ(ℓ + 1)). Groups are runs of eigenvalues within 5 %."""
    groups = _clusters(scalar.eigenvalues)
    if not 0 <= group < len(groups) or (group == len(groups) - 1 and group > 0):
        raise ValueError(f"eigenvalue group {group} is not complete in a basis of "
                         f"{scalar.size} functions ({len(groups) - 1} complete groups)")
    i, j = groups[group]
    return np.arange(i, j)


#: a fixed generic rotation, so the analytic test fields are not aligned with the mesh
_GENERIC = np.linalg.qr(np.random.default_rng(20150531).normal(size=(3, 3)))[0]


def harmonic_stream_field(
    mesh: Mesh, degree: int, rotation: NDArray | None = None
) -> NDArray[np.float64]:
    """``J ∇Y`` on the unit sphere for the spherical harmonic ``Y = Re((y₁ + i y₂)^ℓ)``,
    ``y = R x`` (a sectoral harmonic of degree ℓ turned by the rotation R, a fixed
    generic one by default): an exact steady Euler flow (``ΔY = -ℓ(ℓ+1) Y``). The
    ambient field ``x × ∇p`` of the harmonic polynomial p is sampled as
    ``P_face(P_sphere ·)``. Unit mean norm, (F, 3)."""
    from . import analytic as an

    ell = int(degree)
    if ell < 1:
        raise ValueError(f"degree must be at least 1; got {degree}")
    R = _GENERIC if rotation is None else np.asarray(rotation, dtype=np.float64)

    def a(x: NDArray) -> NDArray:
        y = x @ R.T
        z = (y[..., 0] + 1j * y[..., 1]) ** (ell - 1) * ell
        grad_y = np.stack([z.real, -z.imag, np.zeros_like(z.real)], axis=-1)
        return np.cross(x, grad_y @ R)

    U = an.sample_face_field(mesh, an.UNIT_SPHERE, a)
    return U / mean_norm(mesh, U)


def steady_states(
    scalar: ScalarBasis,
    n_scalars: list[int] | tuple[int, ...] = (25, 49, 64, 100),
    degrees: list[int] | tuple[int, ...] = (2, 3),
    *,
    axis: NDArray | tuple = (0.3, 0.5, 0.8),
    poisson: list[str] | tuple[str, ...] = ("galerkin",),
    curls: list[str] | tuple[str, ...] = ("whitney",),
    discrete: bool = True,
    level: int | None = None,
):
    """Steady-state residuals on the unit sphere (Section 5.3):
    ``mean‖P_curl(∇̃_U U)‖ / mean‖U‖`` on the mesh, with N_f = each of ``n_scalars``,
    for the Killing field ``axis × x`` (field "killing"), for ``J ∇Y`` with Y a
    spherical harmonic of each degree (:func:`harmonic_stream_field`, field
    "J grad Y"), and (``discrete``) for ``J ∇̃ φ`` with φ the first eigenfunction of
    each degree's group of the scalar basis (field "J grad phi"; the paper's choice,
    but ``∇̃`` of a face function is noisy — O(h^0.5) — so this field is rough).

    ``scalar`` is the largest scalar basis: it is truncated for each N_f, and the
    discrete φ come from it. Returns a DataFrame with columns level, n_faces, h,
    n_scalar, poisson, field, degree, residual.
    """
    import pandas as pd

    mesh = scalar.mesh
    fields = {("killing", 1): killing_field(mesh, axis)}
    full = CurlProjection(scalar) if discrete else None
    for ell in degrees:
        fields[("J grad Y", ell)] = harmonic_stream_field(mesh, ell)
        if discrete:
            Z = full.rotated_gradients[int(eigenvalue_group(scalar, ell)[0])]
            fields[("J grad phi", ell)] = Z / mean_norm(mesh, Z)
    rows = []
    for n in n_scalars:
        if n > scalar.size:
            raise ValueError(f"n_scalar {n} exceeds the scalar basis ({scalar.size})")
        for curl in curls:
            for method in poisson:
                P = CurlProjection(scalar.truncated(int(n)), method, curl)
                for (name, ell), U in fields.items():
                    rows.append({"level": level, "n_faces": mesh.n_faces,
                                 "h": mesh.mean_edge_length, "n_scalar": int(n),
                                 "curl": P.curl, "poisson": method, "field": name,
                                 "degree": ell, "residual": steady_state_residual(P, U)})
    return pd.DataFrame(rows)


# --------------------------------------------------------------------------- Figure 13
def periodic_initial_state(
    model: FluidModel,
    degree: int = 2,
    amplitude: float = 0.5,
    *,
    axis: NDArray | tuple = (0.0, 0.0, 1.0),
    omega: float = 1.0,
    seed: int = 0,
) -> tuple[NDArray[np.float64], dict]:
    """The initial state of the periodic sphere flow (Figure 13):
    ``U(0) = U₀ + Σ_i α_i J∇̃φ_i``, U₀ the rotation ``Ω axis × x`` (Killing) and φ_i
    the scalar basis functions of eigenvalue group ``degree`` (group ℓ has 2ℓ + 1
    functions; the paper's "third group" is ℓ = 2 counting the constant as the first).
    α is a seeded random direction scaled so that ``‖Σ α_i J∇̃φ_i‖ = amplitude ‖U₀‖``
    (L² norms of the basis projections).

    In the continuum (see the module's derivation in :func:`periodic_flow`) ``U₀`` is
    steady and the stream function of the second part is carried by the rotation
    ``(1 - 2/λ) U₀``, λ = ℓ(ℓ + 1): the vorticity turns rigidly about ``axis`` at the
    angular speed ``(1 - 2/λ) Ω``.

    Returns ``(a0, info)`` with info: indices, eigenvalues, degree, lambda,
    rotation_rate, period (2π / rotation_rate), axis, omega, amplitude.
    """
    if not amplitude >= 0:
        raise ValueError(f"amplitude must be non-negative; got {amplitude}")
    idx = eigenvalue_group(model.scalar, int(degree))
    aK = model.basis.coefficients(killing_field(model.basis.mesh, axis, omega))
    rng = np.random.default_rng(seed)
    alpha = rng.normal(size=idx.size)
    aW = model.stream_fields[:, idx] @ alpha
    if amplitude > 0:
        aW *= amplitude * np.linalg.norm(aK) / np.linalg.norm(aW)
    else:
        aW[:] = 0.0
    lam = degree * (degree + 1.0)
    rate = (1.0 - 2.0 / lam) * omega
    info = {"indices": idx, "eigenvalues": model.scalar.eigenvalues[idx], "degree": degree,
            "lambda": lam, "rotation_rate": rate, "period": 2 * np.pi / abs(rate),
            "axis": _unit(axis), "omega": omega, "amplitude": amplitude}
    return aK + aW, info


class SphereRotation:
    """Rigid rotations of a smooth function on the unit sphere about one axis.

    The face function f (values at the faces' points on the sphere) is fitted, in
    the area-weighted least-squares sense, by polynomials of degree ≤ ``degree``
    written in coordinates adapted to the axis (``z`` along it, ``w = x + i y``
    around it): ``f ≈ Σ_{m, j} z^j (p_mj Re w^m + q_mj Im w^m)``. Rotating the
    fit by θ (counter-clockwise about the axis) is then exact:
    ``f(R_{-θ} x) = Σ_m cos(mθ) P_m + sin(mθ) Q_m``. :attr:`fit_residual` is the relative
    L² misfit of the fit.
    """

    def __init__(self, mesh: Mesh, f: NDArray[np.float64], axis: NDArray | tuple,
                 degree: int = 6) -> None:
        from . import analytic as an

        w = _unit(axis)
        e1 = np.cross(w, [1.0, 0.0, 0.0] if abs(w[0]) < 0.9 else [0.0, 1.0, 0.0])
        e1 /= np.linalg.norm(e1)
        e2 = np.cross(w, e1)
        x = an.face_points(mesh, an.UNIT_SPHERE)
        z = x @ w
        wc = x @ e1 + 1j * (x @ e2)
        self.area = mesh.face_areas
        cols, keys = [], []
        for m in range(degree + 1):
            wm = wc**m
            for j in range(degree - m + 1):
                cols.append(z**j * wm.real)
                keys.append((m, j, 0))
                if m > 0:
                    cols.append(z**j * wm.imag)
                    keys.append((m, j, 1))
        B = np.stack(cols, axis=1)
        sw = np.sqrt(self.area)[:, None]
        coef, *_ = np.linalg.lstsq(B * sw, f * sw[:, 0], rcond=None)
        fit = B @ coef
        self.fit_residual = self._rel(f - fit, f)
        self.P = np.zeros((degree + 1, mesh.n_faces))
        self.Q = np.zeros((degree + 1, mesh.n_faces))
        for (m, j, part), c, col in zip(keys, coef, cols, strict=True):
            wm = wc**m
            other = z**j * (wm.imag if part == 0 else wm.real)
            self.P[m] += c * col
            self.Q[m] += c * (other if part == 0 else -other)
        self.m = np.arange(degree + 1)

    def _rel(self, d: NDArray, f: NDArray) -> float:
        return float(np.sqrt(self.area @ d**2 / max(self.area @ f**2, 1e-300)))

    def rotated(self, theta: float) -> NDArray[np.float64]:
        """The fitted f turned by θ about the axis: ``f(R_{-θ} x)`` (F,)."""
        return np.cos(self.m * theta) @ self.P + np.sin(self.m * theta) @ self.Q

    def best_angle(self, g: NDArray[np.float64], n_grid: int = 720) -> tuple[float, float]:
        """``(θ, misfit)``: the angle in [0, 2π) minimising ``‖g - f∘R_{-θ}‖`` (area
        L²) and that misfit relative to ‖g‖: a grid of ``n_grid`` angles refined by a
        bounded scalar search."""
        from scipy.optimize import minimize_scalar

        a = self.area
        basis = np.concatenate([self.P, self.Q])  # (2(d+1), F)
        G = (basis * a) @ basis.T
        b = (basis * a) @ g
        gg = float(a @ g**2)

        def cost(t: float) -> float:
            c = np.concatenate([np.cos(self.m * t), np.sin(self.m * t)])
            return gg - 2 * c @ b + c @ G @ c

        grid = np.linspace(0, 2 * np.pi, n_grid, endpoint=False)
        vals = np.array([cost(t) for t in grid])
        i = int(np.argmin(vals))
        step = grid[1] - grid[0]
        res = minimize_scalar(cost, bounds=(grid[i] - step, grid[i] + step), method="bounded",
                              options={"xatol": 1e-10})
        theta = float(res.x) % (2 * np.pi)
        return theta, float(np.sqrt(max(cost(theta), 0.0) / max(gg, 1e-300)))


def vorticity_histogram_distance(
    mesh: Mesh, first: NDArray[np.float64], last: NDArray[np.float64]
) -> tuple[float, float]:
    """``(W₁, W₁ / spread)``: the area-weighted Wasserstein-1 distance between the
    value distributions of two face functions, and that distance relative to the
    first one's area-weighted standard deviation."""
    from scipy.stats import wasserstein_distance

    a = mesh.face_areas
    d = float(wasserstein_distance(first, last, u_weights=a, v_weights=a))
    mu = a @ first / a.sum()
    spread = float(np.sqrt(a @ (first - mu) ** 2 / a.sum()))
    return d, d / spread if spread > 0 else np.nan


def periodic_flow(
    model: FluidModel,
    methods: list[str] | tuple[str, ...] = ("RK45", "exponential-skew"),
    *,
    degree: int = 2,
    amplitude: float = 0.5,
    periods: float = 1.0,
    n_frames: int = 61,
    axis: NDArray | tuple = (0.0, 0.0, 1.0),
    omega: float = 1.0,
    seed: int = 0,
    rtol: float = 1e-6,
    atol: float = 1e-9,
    n_steps: int | None = None,
    time_step: float | None = None,
    fit_degree: int | None = None,
    progress: Callable[[float, float], None] | None = None,
):
    """The periodic solution on the unit sphere (Figure 13), integrated by each of
    ``methods`` over ``periods`` periods of the vorticity's rotation.

    Why it is periodic: write ``U = J∇ψ``, ``ω = Δψ``, ``ψ = ψ₀ + ψ₁`` with
    ``U₀ = J∇ψ₀`` the rotation Ω about the axis (``ω₀ = 2Ω z``, z along the axis) and
    ``Δψ₁ = -λψ₁``. In ``∂ω/∂t + ⟨U, ∇ω⟩ = 0`` the terms ``⟨U₀, ∇ω₀⟩`` and
    ``⟨J∇ψ₁, ∇ψ₁⟩`` vanish, and ``⟨J∇ψ₁, ∇ω₀⟩ = 2⟨U₀, ∇ψ₁⟩``; so
    ``∂ψ₁/∂t = -(1 - 2/λ) ⟨U₀, ∇ψ₁⟩``: ψ₁, and with it ω, turns rigidly about the
    axis at the rate ``(1 - 2/λ) Ω`` while the energy stays fixed.

    Measures per frame and method: the energy ratios, enstrophy; the best-fit
    rotation angle θ(t) of ω(0) onto ω(t) (:class:`SphereRotation`, fit degree
    ``degree + 2`` unless given) against the prediction ``(1 - 2/λ) Ω t``, with the
    relative misfit ``‖ω(t) - ω(0)∘R_{-θ}‖ / ‖ω(t)‖`` (and, for contrast, without
    rotation). Per method: the Wasserstein distance of the last frame's vorticity
    histogram from the first.

    Returns
    -------
    frames : DataFrame, one row per frame and method (method, time, energy_ratio,
        norm_ratio, enstrophy_ratio, angle, predicted_angle, angle_error, misfit,
        misfit_unrotated)
    summary : DataFrame, one row per method (energy ratio extremes, the paper's
        ratio, histogram distance, worst misfit, angle error, steps, evaluations,
        wall time, ...)
    arrays : dict of arrays for the figure (vertices, faces, times, axis, methods,
        and per method ``vorticity_{tag}`` (n_frames, F) float32 and
        ``coefficients_{tag}``, tag = :func:`method_tag`)
    """
    import pandas as pd

    if not periods > 0:
        raise ValueError(f"periods must be positive; got {periods}")
    mesh = model.basis.mesh
    a0, info = periodic_initial_state(model, degree, amplitude, axis=axis, omega=omega,
                                      seed=seed)
    t_end = float(periods) * info["period"]
    rot = None
    frames, summary = [], []
    arrays: dict[str, NDArray] = {"vertices": mesh.vertices, "faces": mesh.faces,
                                  "axis": info["axis"], "indices": info["indices"],
                                  "methods": np.array(list(methods))}
    for method in methods:
        sim = simulate(model, a0, t_end, n_frames, method, rtol=rtol, atol=atol,
                       n_steps=n_steps, time_step=time_step, progress=progress)
        vort = sim.vorticity.astype(np.float64)
        if rot is None:
            rot = SphereRotation(mesh, vort[0], info["axis"],
                                 fit_degree if fit_degree is not None else degree + 2)
            arrays["times"] = sim.times
        d = sim.diagnostics
        rows = []
        for n, t in enumerate(sim.times):
            pred = (info["rotation_rate"] * t) % (2 * np.pi)
            theta, misfit = rot.best_angle(vort[n])
            err = (theta - pred + np.pi) % (2 * np.pi) - np.pi
            rows.append({"method": method, "time": t,
                         "energy_ratio": d["energy_ratio"][n],
                         "norm_ratio": d["norm_ratio"][n],
                         "enstrophy_ratio": d["enstrophy"][n] / d["enstrophy"][0],
                         "angle": theta, "predicted_angle": pred, "angle_error": err,
                         "misfit": misfit,
                         "misfit_unrotated": rot._rel(vort[n] - vort[0], vort[n])})
        fr = pd.DataFrame(rows)
        w1, w1_rel = vorticity_histogram_distance(mesh, vort[0], vort[-1])
        summary.append({
            "method": method, "n_faces": mesh.n_faces, "h": mesh.mean_edge_length,
            "n_vector": model.size, "n_scalar": model.n_scalar, "degree": degree,
            "amplitude": amplitude, "t_end": t_end, "period": info["period"],
            "energy_ratio_min": fr["energy_ratio"].min(),
            "energy_ratio_max": fr["energy_ratio"].max(),
            "energy_ratio_end": fr["energy_ratio"].iloc[-1],
            "norm_ratio_min": fr["norm_ratio"].min(),
            "norm_ratio_max": fr["norm_ratio"].max(),
            "enstrophy_ratio_end": fr["enstrophy_ratio"].iloc[-1],
            "wasserstein": w1, "wasserstein_relative": w1_rel,
            "misfit_max": fr["misfit"].max(), "misfit_fit": rot.fit_residual,
            "misfit_unrotated_max": fr["misfit_unrotated"].max(),
            "angle_error_max": fr["angle_error"].abs().max(),
            "n_steps": sim.n_steps, "nfev": sim.nfev, "wall_seconds": sim.wall_seconds,
        })
        frames.append(fr)
        tag = method_tag(method)
        arrays[f"vorticity_{tag}"] = sim.vorticity
        arrays[f"coefficients_{tag}"] = sim.coefficients
    return pd.concat(frames, ignore_index=True), pd.DataFrame(summary), arrays


# --------------------------------------------------------------------------- viscosity
def viscous_rate_coefficient(degree: int, operator: str = "deformation") -> float:
    """Analytic decay rate over ν of the velocity of a divergence-free mode of degree ℓ
    on the unit sphere (``U = J∇Y_ℓ``; the rotations are ℓ = 1): ``ℓ(ℓ+1) - 2`` for
    ``2 div Def`` ("deformation": ``-∇*∇ + K_G``, Bochner eigenvalue ``ℓ(ℓ+1) - 1``,
    Gauss curvature 1) and ``ℓ(ℓ+1)`` for the Hodge Laplacian ("hodge"). The kinetic
    energy decays at twice the rate."""
    ell = int(degree)
    if ell < 1:
        raise ValueError(f"degree must be at least 1; got {degree}")
    if operator not in VISCOUS_OPERATORS:
        raise ValueError(f"operator must be one of {VISCOUS_OPERATORS}; got {operator!r}")
    lam = ell * (ell + 1.0)
    return lam - 2.0 if operator == "deformation" else lam


def _log_rate(times: NDArray, energy: NDArray) -> float:
    """Decay rate r of ``energy ≈ E₀ exp(-2 r t)``: least-squares slope of log(E / E₀)
    through the origin, halved (a velocity-amplitude rate)."""
    t = np.asarray(times, dtype=np.float64)
    y = np.log(np.asarray(energy, dtype=np.float64) / energy[0])
    return float(-(t @ y) / (2.0 * (t @ t)))


def viscous_decay_rates(
    model: FluidModel,
    degrees: list[int] | tuple[int, ...] = (1, 2, 3),
    viscosity: float = 0.05,
    t_end: float = 1.0,
    *,
    methods: list[str] | tuple[str, ...] = ("exponential-skew",),
    operators: list[str] | tuple[str, ...] = VISCOUS_OPERATORS,
    axis: NDArray | tuple = (0.3, 0.5, 0.8),
    n_frames: int = 11,
    rtol: float = 1e-9,
    atol: float = 1e-12,
    time_step: float | None = None,
):
    """Decay of single steady modes under viscosity on the unit sphere: for each
    degree ℓ the rotation about ``axis`` (ℓ = 1, :func:`killing_field`) or ``J∇Y_ℓ``
    (:func:`harmonic_stream_field`), both steady Euler flows, simulated with viscosity
    ν for each method and viscous operator. The measured rate is the log-energy slope
    (:func:`_log_rate`, velocity rate); the analytic one ν ×
    :func:`viscous_rate_coefficient`. ``rayleigh_rate`` is ν ``b₀ᵀK_Q b₀ / |b₀|²`` of the
    initial state (the operator's value, without time stepping).

    Returns a DataFrame, one row per (operator, method, degree): surface, n_faces, h,
    n_vector, n_scalar, operator, method, degree, viscosity, t_end, analytic_rate,
    measured_rate, rayleigh_rate, relative_error (measured vs analytic; NaN where the
    analytic rate is 0), rate_coefficient (measured / ν), analytic_coefficient,
    energy_ratio_end, monotone (energy never increased beyond round-off, 1e-12 of
    its start), projected (fraction of
    the sampled field's norm in the divergence-free subspace), n_steps.
    """
    import pandas as pd

    if not (np.isfinite(viscosity) and viscosity > 0):
        raise ValueError(f"viscosity must be positive and finite; got {viscosity}")
    mesh = model.basis.mesh
    Q = model.subspace
    rows = []
    for ell in degrees:
        U = killing_field(mesh, axis) if int(ell) == 1 else harmonic_stream_field(mesh, ell)
        a0 = model.basis.coefficients(U)
        b0 = Q.T @ a0
        projected = float(np.linalg.norm(b0) / np.linalg.norm(a0))
        for op in operators:
            Kq = model.viscous_subspace_matrix(op)
            rayleigh = float(b0 @ Kq @ b0 / (b0 @ b0))
            coef = viscous_rate_coefficient(ell, op)
            for method in methods:
                sim = simulate(model, a0, t_end, n_frames, method, rtol=rtol, atol=atol,
                               time_step=time_step, keep_vorticity=False,
                               viscosity=viscosity, viscous_operator=op)
                e = sim.diagnostics["energy"].to_numpy()
                rate = _log_rate(sim.times, e)
                analytic = viscosity * coef
                rows.append({
                    "surface": "sphere", "n_faces": mesh.n_faces, "h": mesh.mean_edge_length,
                    "n_vector": model.size, "n_scalar": model.n_scalar,
                    "viscous_n_scalar": (model.n_scalar if model.viscous_scalar is None
                                         else model.viscous_scalar.size),
                    "operator": op, "method": method, "degree": int(ell),
                    "viscosity": viscosity, "t_end": float(t_end),
                    "analytic_rate": analytic, "measured_rate": rate,
                    "rayleigh_rate": viscosity * rayleigh,
                    "relative_error": (abs(rate - analytic) / analytic if analytic > 0
                                       else np.nan),
                    "rate_coefficient": rate / viscosity, "analytic_coefficient": coef,
                    "energy_ratio_end": float(e[-1] / e[0]),
                    "monotone": bool(np.all(np.diff(e) <= 1e-12 * e[0])), "projected": projected,
                    "n_steps": sim.n_steps})
    return pd.DataFrame(rows)


def viscous_periodic_flow(
    model: FluidModel,
    viscosities: list[float] | tuple[float, ...] = (0.0, 0.01, 0.05),
    *,
    methods: list[str] | tuple[str, ...] = ("exponential-skew",),
    operators: list[str] | tuple[str, ...] = VISCOUS_OPERATORS,
    degree: int = 2,
    amplitude: float = 0.5,
    periods: float = 1.0,
    n_frames: int = 41,
    n_snapshots: int = 4,
    axis: NDArray | tuple = (0.0, 0.0, 1.0),
    omega: float = 1.0,
    seed: int = 0,
    rtol: float = 1e-6,
    atol: float = 1e-9,
    time_step: float | None = None,
):
    """The periodic sphere flow of Figure 13 (:func:`periodic_initial_state`: the
    rotation U₀ plus a degree-ℓ perturbation) with viscosity, for each ν in
    ``viscosities`` (0 = the inviscid run, once per method), viscous operator and method.

    Continuum solution: the vorticity equation gains ``ν(Δω + 2ω)`` ("deformation",
    ``2 div Def``) or ``νΔω`` ("hodge"); the perturbation stays in its eigenspace
    while it rotates (:func:`periodic_flow`), so its energy decays as
    ``exp(-2ν c_ℓ t)`` and the rotation's as ``exp(-2ν c_1 t)``, c =
    :func:`viscous_rate_coefficient`: with the deformation operator the rigid rotation
    keeps its energy and the flow relaxes to it; the Hodge Laplacian damps it too.
    The two parts are measured by splitting the state: the rotation part is the
    component along the initial rotation's coefficients, the perturbation the rest.

    Returns
    -------
    frames : DataFrame, one row per frame and run: surface, n_faces, n_vector, n_scalar,
        operator ("none" for ν = 0), method, viscosity, time, energy, energy_ratio,
        energy_ratio_analytic (the continuum curve from the discrete initial split),
        rotation_energy_ratio, perturbation_energy_ratio, enstrophy, enstrophy_ratio;
        and per run (repeated): rotation_rate / perturbation_rate (measured,
        :func:`_log_rate`) with their ``*_analytic``, monotone (energy never rose by
        more than 1e-12 of its start).
    arrays : dict: vertices, faces, times, snapshot_index (frame indices), runs (names
        ``{operator}_{method_tag}_nu{ν:g}``) and per run ``vorticity_{run}``
        (n_snapshots, F) float32.
    """
    import pandas as pd

    if not periods > 0:
        raise ValueError(f"periods must be positive; got {periods}")
    mesh = model.basis.mesh
    a0, info = periodic_initial_state(model, degree, amplitude, axis=axis, omega=omega,
                                      seed=seed)
    aK = model.basis.coefficients(killing_field(mesh, axis, omega))
    kdir = model.subspace @ (model.subspace.T @ aK)
    kdir /= np.linalg.norm(kdir)
    t_end = float(periods) * info["period"]
    snaps = sorted({int(round(i)) for i in np.linspace(0, n_frames - 1, n_snapshots)})
    runs: list[tuple[str, float]] = []
    for nu in viscosities:
        nu = float(nu)
        if not (np.isfinite(nu) and nu >= 0):
            raise ValueError(f"viscosities must be finite and non-negative; got {nu}")
        runs += [("none", 0.0)] if nu == 0 else [(op, nu) for op in operators]
    frames = []
    arrays: dict[str, NDArray] = {"vertices": mesh.vertices, "faces": mesh.faces,
                                  "snapshot_index": np.array(snaps)}
    names = []
    for op, nu in runs:
        for method in methods:
            sim = simulate(model, a0, t_end, n_frames, method, rtol=rtol, atol=atol,
                           time_step=time_step, viscosity=nu,
                           viscous_operator="deformation" if op == "none" else op)
            A = sim.coefficients
            d = sim.diagnostics
            e = d["energy"].to_numpy()
            ek = (A @ kdir) ** 2
            ep = e - ek
            pert = ep[0] > 1e-12 * e[0]  # amplitude 0: no perturbation to measure
            if op == "none":
                ck = cp = 0.0
            else:
                ck = nu * viscous_rate_coefficient(1, op)
                cp = nu * viscous_rate_coefficient(degree, op)
            analytic = (ek[0] * np.exp(-2 * ck * sim.times) + ep[0] * np.exp(-2 * cp * sim.times))
            fr = pd.DataFrame({
                "surface": "sphere", "n_faces": mesh.n_faces, "n_vector": model.size,
                "n_scalar": model.n_scalar, "operator": op, "method": method,
                "viscosity": nu, "time": sim.times, "energy": e, "energy_ratio": e / e[0],
                "energy_ratio_analytic": analytic / e[0],
                "rotation_energy_ratio": ek / ek[0],
                "perturbation_energy_ratio": ep / ep[0] if pert else np.nan,
                "enstrophy": d["enstrophy"].to_numpy(),
                "enstrophy_ratio": (d["enstrophy"] / d["enstrophy"][0]).to_numpy(),
                "rotation_rate": _log_rate(sim.times, ek), "rotation_rate_analytic": ck,
                "perturbation_rate": _log_rate(sim.times, ep) if pert else np.nan,
                "perturbation_rate_analytic": cp,
                "monotone": bool(np.all(np.diff(e) <= 1e-12 * e[0]))})
            frames.append(fr)
            name = f"{op}_{method_tag(method)}_nu{nu:g}"
            names.append(name)
            arrays[f"vorticity_{name}"] = sim.vorticity[snaps]
            arrays.setdefault("times", sim.times)
    arrays["runs"] = np.array(names)
    return pd.concat(frames, ignore_index=True), arrays


def viscosity_experiment(
    model: FluidModel,
    viscosities: list[float] | tuple[float, ...] = (0.0, 0.01, 0.05),
    *,
    methods: list[str] | tuple[str, ...] = ("exponential-skew",),
    operators: list[str] | tuple[str, ...] = VISCOUS_OPERATORS,
    degrees: list[int] | tuple[int, ...] = (1, 2, 3),
    rate_viscosity: float = 0.05,
    rate_t_end: float = 1.0,
    rate_frames: int = 11,
    **periodic,
):
    """The workflow's viscosity run: :func:`viscous_periodic_flow` (``viscosities``,
    ``methods``, ``operators`` and the keyword arguments ``periodic``) and
    :func:`viscous_decay_rates` (``degrees`` at ``rate_viscosity`` up to
    ``rate_t_end``, same methods and operators). Returns ``(frames, rates, arrays)``."""
    frames, arrays = viscous_periodic_flow(model, viscosities, methods=methods,
                                           operators=operators, **periodic)
    step = {k: periodic[k] for k in ("rtol", "atol", "time_step") if k in periodic}
    rates = viscous_decay_rates(model, degrees, rate_viscosity, rate_t_end, methods=methods,
                                operators=operators, n_frames=rate_frames, **step)
    return frames, rates, arrays


# --------------------------------------------------------------------------- Figures 14-16
def tangent_frame(
    mesh: Mesh, center: NDArray | tuple, direction: NDArray | tuple, normal_radius: float = 0.0
) -> tuple[int, NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """``(face, e1, e2, n)``: the face whose barycenter is nearest to ``center``, and an
    orthonormal frame there: ``e1`` the projection of ``direction`` on the tangent
    plane, ``e2 = n × e1``. ``n`` is the face normal (``normal_radius`` 0) or the
    area-weighted mean normal of the faces whose barycenters lie within
    ``normal_radius`` of that face's (a scan's single face normal can be tilted by
    tens of degrees against the surface it samples)."""
    c = np.asarray(center, dtype=np.float64)
    f = int(np.argmin(np.linalg.norm(mesh.barycenters - c, axis=1)))
    n = mesh.face_normals[f]
    if normal_radius > 0:
        near = np.linalg.norm(mesh.barycenters - mesh.barycenters[f], axis=1) <= normal_radius
        n = mesh.face_areas[near] @ mesh.face_normals[near]
        n = n / np.linalg.norm(n)
    d = np.asarray(direction, dtype=np.float64)
    e1 = d - (d @ n) * n
    if np.linalg.norm(e1) < 1e-9 * max(np.linalg.norm(d), 1e-300):
        raise ValueError(f"direction {d.tolist()} is normal to the surface at face {f}")
    e1 /= np.linalg.norm(e1)
    return f, e1, np.cross(n, e1), n


def place_vortices(
    mesh: Mesh,
    center: NDArray | tuple,
    direction: NDArray | tuple,
    offsets: NDArray | list,
    normal_radius: float = 0.0,
) -> NDArray[np.int64]:
    """Faces for point vortices at ``center + o₁ e1 + o₂ e2`` for each 2-D offset
    (o₁, o₂) in the tangent frame of :func:`tangent_frame` (nearest barycenter;
    fine for offsets small against the curvature radius). (n,) int64."""
    f0, e1, e2, _ = tangent_frame(mesh, center, direction, normal_radius)
    o = np.atleast_2d(np.asarray(offsets, dtype=np.float64))
    if o.shape[1] != 2:
        raise ValueError(f"offsets must be (n, 2); got {o.shape}")
    p = mesh.barycenters[f0] + o[:, :1] * e1 + o[:, 1:] * e2
    faces = np.array([int(np.argmin(np.linalg.norm(mesh.barycenters - q, axis=1))) for q in p])
    if np.unique(faces).size != faces.size:
        raise ValueError(f"vortex offsets {o.tolist()} land on the same faces {faces.tolist()}"
                         "; spread them further apart")
    return faces


def point_vortex_state(
    model: FluidModel,
    faces: NDArray | list,
    circulations: NDArray | list,
    smoothing: float = 0.0,
) -> NDArray[np.float64]:
    """The state (k,) whose vorticity is point vortices projected on the scalar basis
    (Figures 14-16): ``ω = Σ_j Γ_j δ_{f_j}`` minus its mean, i.e. scalar coefficients
    ``ω_a = Σ_j Γ_j φ_a(f_j)`` (a ≥ 1), optionally damped by the heat kernel
    ``exp(-λ_a · smoothing)`` (smoothing is a time, length²) against Gibbs ringing.
    The paper puts vorticity 1 at two vertices and a constant elsewhere; a δ of
    circulation Γ is the same up to the vertex area, and does not depend on the mesh."""
    f = np.asarray(faces, dtype=np.int64)
    g = np.asarray(circulations, dtype=np.float64)
    if f.shape != g.shape or f.ndim != 1:
        raise ValueError(f"faces and circulations must be matching 1-D arrays; got "
                         f"{f.shape} and {g.shape}")
    if not smoothing >= 0:
        raise ValueError(f"smoothing must be non-negative; got {smoothing}")
    sb = model.stream_basis  # Φ on a closed mesh; the Dirichlet stream basis with walls
    omega = sb.functions[f].T @ g
    omega *= np.exp(-sb.eigenvalues * smoothing)
    if sb.boundary == "neumann":
        omega[0] = 0.0  # the mean (no flow); a Dirichlet basis has no constant
    return model.vorticity_state(omega)


def track_vortices(
    mesh: Mesh,
    vorticity: NDArray,
    start_faces: NDArray | list,
    signs: NDArray | list,
    radius: float,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Follow vortex cores through frames of a vorticity function.

    In each frame, vortex j is the extremum (maximum if ``signs[j] > 0``, minimum
    otherwise) of ω among the faces within ``radius`` of its previous position (the
    barycenter of ``start_faces[j]`` at frame 0); its position is the centroid of
    the faces within ``radius`` of that extremum, weighted by area times the part of
    ``sign · ω`` above half the peak (a sub-face estimate of the core). Faces within
    ``radius / 2`` of a core already found in the frame are not searched again, so
    two cores do not collapse onto one when their vortices merge.

    Returns ``positions`` (n_frames, n_vortices, 3) and ``peaks`` (n_frames,
    n_vortices) (signed extreme vorticity).
    """
    from scipy.spatial import cKDTree

    V = np.asarray(vorticity, dtype=np.float64)
    bary = mesh.barycenters
    tree = cKDTree(bary)
    s = np.sign(np.asarray(signs, dtype=np.float64))
    prev = bary[np.asarray(start_faces, dtype=np.int64)]
    n, nv = V.shape[0], prev.shape[0]
    pos = np.empty((n, nv, 3))
    peak = np.empty((n, nv))
    for t in range(n):
        claimed: list[NDArray] = []
        for j in range(nv):
            near = np.asarray(tree.query_ball_point(prev[j], radius), dtype=np.int64)
            if near.size == 0:
                near = np.array([tree.query(prev[j])[1]])
            if claimed:  # cores already found this frame keep their faces (no collapse)
                d = np.min(np.linalg.norm(bary[near, None] - np.array(claimed)[None], axis=2),
                           axis=1)
                if np.any(d > radius / 2):
                    near = near[d > radius / 2]
            w = s[j] * V[t, near]
            top = near[int(np.argmax(w))]
            core = np.asarray(tree.query_ball_point(bary[top], radius), dtype=np.int64)
            wc = s[j] * V[t, core]
            wc = np.clip(wc - 0.5 * wc.max(), 0, None) * mesh.face_areas[core]
            p = (wc @ bary[core]) / wc.sum() if wc.sum() > 0 else bary[top]
            pos[t, j] = p
            peak[t, j] = V[t, top]
            prev[j] = p
            claimed.append(p)
    return pos, peak


def vorticity_maxima(
    mesh: Mesh,
    vorticity: NDArray,
    radius: float,
    threshold: float = 0.5,
    sign: float = 1.0,
) -> NDArray[np.int64]:
    """Faces of the distinct maxima of ``sign · ω`` (F,): a face is kept if no face
    whose barycenter lies within ``radius`` of its own has a larger value, its value
    is at least ``threshold`` times the largest on the mesh, and no stronger kept
    maximum lies within ``radius`` (plateaus count once). Two cores closer than
    ``radius`` count as one. (n,) int64, the strongest first."""
    from scipy.spatial import cKDTree

    w = float(np.sign(sign)) * np.asarray(vorticity, dtype=np.float64)
    top = w.max()
    if not top > 0:
        return np.zeros(0, dtype=np.int64)
    bary = mesh.barycenters
    cand = np.flatnonzero(w >= threshold * top)
    cand = cand[np.argsort(-w[cand], kind="stable")]
    tree = cKDTree(bary)
    keep: list[int] = []
    for f in cand:
        ball = np.asarray(tree.query_ball_point(bary[f], radius), dtype=np.int64)
        if w[ball].max() > w[f]:
            continue
        if keep and np.min(np.linalg.norm(bary[keep] - bary[f], axis=1)) <= radius:
            continue
        keep.append(int(f))
    return np.asarray(keep, dtype=np.int64)


def track_cores(
    mesh: Mesh,
    vorticity: NDArray,
    start_faces: NDArray | list,
    signs: NDArray | list,
    radius: float,
    threshold: float = 0.5,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.int64]]:
    """Follow vortex cores as the distinct maxima of the vorticity (merges included).

    In each frame the maxima of ``sign · ω`` are :func:`vorticity_maxima` (``radius``,
    ``threshold``) for each sign; the vortices of that sign are matched one-to-one
    to the maxima nearest their previous positions (the barycenters of
    ``start_faces`` before frame 0; least total distance), and when there are fewer
    maxima than vortices the unmatched ones join the maximum nearest to them: merged
    vortices share one position. A core's position is the centroid of the faces within
    ``radius`` of its maximum, weighted by area times the part of ``sign · ω`` above
    half the peak.

    Returns ``positions`` (n_frames, n_vortices, 3), ``peaks`` (n_frames, n_vortices)
    (signed vorticity at the maximum) and ``cores`` (n_frames,) int64, the number of
    distinct maxima the vortices occupy (n_vortices while all are apart).
    """
    from scipy.optimize import linear_sum_assignment
    from scipy.spatial import cKDTree

    V = np.asarray(vorticity, dtype=np.float64)
    bary = mesh.barycenters
    tree = cKDTree(bary)
    s = np.sign(np.asarray(signs, dtype=np.float64))
    prev = bary[np.asarray(start_faces, dtype=np.int64)].copy()
    n, nv = V.shape[0], prev.shape[0]
    pos, peak = np.empty((n, nv, 3)), np.empty((n, nv))
    cores = np.zeros(n, dtype=np.int64)
    for t in range(n):
        for sg in np.unique(s):
            idx = np.flatnonzero(s == sg)
            mx = vorticity_maxima(mesh, V[t], radius, threshold, sg)
            if mx.size == 0:  # no extremum of this sign: the cores stay where they were
                pos[t, idx], peak[t, idx] = prev[idx], V[t, tree.query(prev[idx])[1]]
                continue
            dist = np.linalg.norm(prev[idx, None] - bary[mx][None], axis=2)
            rows, cols = linear_sum_assignment(dist)
            pick = np.empty(idx.size, dtype=np.int64)
            pick[rows] = cols
            rest = np.setdiff1d(np.arange(idx.size), rows)
            pick[rest] = np.argmin(dist[rest], axis=1)
            cores[t] += np.unique(pick).size
            for j, c in zip(idx, mx[pick], strict=True):
                core = np.asarray(tree.query_ball_point(bary[c], radius), dtype=np.int64)
                wc = sg * V[t, core]
                wc = np.clip(wc - 0.5 * wc.max(), 0, None) * mesh.face_areas[core]
                pos[t, j] = (wc @ bary[core]) / wc.sum() if wc.sum() > 0 else bary[c]
                peak[t, j] = V[t, c]
        prev = pos[t].copy()
    return pos, peak, cores


def merge_events(cores: NDArray, n_vortices: int) -> tuple[int, int]:
    """``(merges, separations)``: how often the core count ``cores`` (n_frames,) of
    :func:`track_cores` drops below ``n_vortices`` and how often it comes back. The
    point vortices are apart before frame 0, so fewer cores at frame 0 is a merge."""
    apart = np.r_[True, np.asarray(cores) >= n_vortices]
    change = np.diff(apart.astype(np.int64))
    return int(np.sum(change < 0)), int(np.sum(change > 0))


#: the vortex configurations of Figures 14-16 (see :func:`vortex_layout`)
VORTEX_KINDS = ("co-rotating pair", "counter-rotating pair", "colliding pairs", "triangle")


def vortex_layout(kind: str, separation: float, gap: float | None = None
                  ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``(offsets (n, 2), signs (n,))`` of a vortex configuration in a tangent frame
    (e1, e2), d = ``separation``:

    * "co-rotating pair": +1 at (∓d/2, 0); the pair turns counter-clockwise.
    * "counter-rotating pair": +1 at (0, d/2), -1 at (0, -d/2); travels along +e1.
    * "colliding pairs": that pair at (-gap, ·) travelling +e1 and its mirror image
      at (+gap, ·) travelling -e1 (gap defaults to 2d); after the head-on collision
      the vortices swap partners and leave along ±e2.
    * "triangle": three +1 vortices on an equilateral triangle of side d centred at
      the origin; they turn together counter-clockwise.
    """
    d = float(separation)
    if not d > 0:
        raise ValueError(f"separation must be positive; got {separation}")
    if kind == "co-rotating pair":
        return np.array([[-d / 2, 0.0], [d / 2, 0.0]]), np.array([1.0, 1.0])
    if kind == "counter-rotating pair":
        return np.array([[0.0, d / 2], [0.0, -d / 2]]), np.array([1.0, -1.0])
    if kind == "colliding pairs":
        g = 2 * d if gap is None else float(gap)
        return (np.array([[-g, d / 2], [-g, -d / 2], [g, -d / 2], [g, d / 2]]),
                np.array([1.0, -1.0, 1.0, -1.0]))
    if kind == "triangle":
        ang = np.radians([90.0, 210.0, 330.0])
        r = d / np.sqrt(3.0)
        return np.stack([r * np.cos(ang), r * np.sin(ang)], axis=1), np.ones(3)
    raise ValueError(f"kind must be one of {VORTEX_KINDS}; got {kind!r}")


def vortex_flow(
    model: FluidModel,
    kind: str,
    center: NDArray | tuple,
    direction: NDArray | tuple,
    separation: float,
    t_end: float,
    *,
    circulation: float = 1.0,
    gap: float | None = None,
    n_frames: int = 61,
    method: str = "exponential-skew",
    smoothing: float = 0.0,
    radius: float | None = None,
    normal_radius: float = 0.0,
    rtol: float = 1e-6,
    atol: float = 1e-9,
    n_steps: int | None = None,
    time_step: float | None = None,
    progress: Callable[[float, float], None] | None = None,
):
    """Point-vortex configurations on a surface (Figures 14-16): place
    :func:`vortex_layout` ``kind`` around ``center`` (frame of :func:`tangent_frame`,
    ``e1`` along ``direction``, normal averaged over ``normal_radius``), start from
    :func:`point_vortex_state` with circulations ``± circulation``, simulate, and
    track the cores: the pairs with :func:`track_vortices` (search radius ``radius``,
    default ``separation / 2``), the triangle with :func:`track_cores` (maxima apart
    by more than ``radius``, default ``separation / 4``, so that merged cores show).

    Per frame (columns of ``frames``): time, energy_ratio, enstrophy_ratio, and for
    each vortex j its position ``x_j, y_j, z_j``, tangent-plane coordinates
    ``u_j, v_j`` (along e1, e2 from the center) and peak vorticity ``peak_j``; plus the
    configuration's measure:

    * pairs: ``separation`` (core distance) and, for the co-rotating pair, the
      unwrapped ``angle`` of the core-to-core vector in the (e1, e2) plane;
      for the counter-rotating pair the midpoint's ``path_length``;
    * "colliding pairs": ``v_upper`` / ``v_lower``, the e2 coordinate of the
      midpoints of the re-formed pairs (vortices 0 & 3 and 1 & 2);
    * "triangle": ``angle`` (mean unwrapped angle of the cores about their
      centroid), the sides ``side_0 .. side_2`` (core distances 0-1, 1-2, 2-0; 0 for
      merged cores), ``side_ratio`` (shortest over longest side) and ``cores``
      (distinct maxima the vortices occupy); the summary counts the ``merges`` and
      re-``separations`` (:func:`merge_events`), the first ``merge_time`` and the
      ``merged_fraction`` of the frames, gives the initial ``side_ratio_start``, and
      ``angle_end`` / ``rotation_rate`` up to the first merge (NaN if merged at once).

    Returns ``frames`` (DataFrame), ``summary`` (one-row DataFrame) and ``arrays``
    (vertices, faces, times, vorticity frames, positions, start faces, signs).
    """
    import pandas as pd

    mesh = model.basis.mesh
    offsets, signs = vortex_layout(kind, separation, gap)
    faces = place_vortices(mesh, center, direction, offsets, normal_radius)
    f0, e1, e2, nrm = tangent_frame(mesh, center, direction, normal_radius)
    c0 = mesh.barycenters[f0]
    a0 = point_vortex_state(model, faces, circulation * signs, smoothing)
    sim = simulate(model, a0, t_end, n_frames, method, rtol=rtol, atol=atol,
                   n_steps=n_steps, time_step=time_step, progress=progress)
    if kind == "triangle":
        r = separation / 4 if radius is None else float(radius)
        pos, peak, cores = track_cores(mesh, sim.vorticity, faces, signs, r)
    else:
        r = separation / 2 if radius is None else float(radius)
        pos, peak = track_vortices(mesh, sim.vorticity, faces, signs, r)
    d = sim.diagnostics
    out: dict[str, NDArray] = {"time": sim.times, "energy_ratio": d["energy_ratio"].to_numpy(),
                               "enstrophy_ratio": (d["enstrophy"] / d["enstrophy"][0]).to_numpy()}
    rel = pos - c0
    u, v = rel @ e1, rel @ e2
    for j in range(len(signs)):
        for ax, name in enumerate("xyz"):
            out[f"{name}_{j}"] = pos[:, j, ax]
        out[f"u_{j}"], out[f"v_{j}"], out[f"peak_{j}"] = u[:, j], v[:, j], peak[:, j]
    summary: dict[str, float] = {}
    if kind in ("co-rotating pair", "counter-rotating pair"):
        sep = np.linalg.norm(pos[:, 1] - pos[:, 0], axis=1)
        out["separation"] = sep
        s0 = max(sep[0], 1e-300)
        summary.update(separation_min=sep.min() / s0, separation_max=sep.max() / s0)
    if kind == "co-rotating pair":
        ang = np.unwrap(np.arctan2(v[:, 1] - v[:, 0], u[:, 1] - u[:, 0]))
        out["angle"] = ang - ang[0]
        rate = float(np.polyfit(sim.times, ang, 1)[0])
        # two point vortices Γ at distance d in the plane turn at Γ / (π d²)
        summary.update(angle_end=float(ang[-1] - ang[0]), rotation_rate=rate,
                       planar_rate=circulation / (np.pi * s0**2))
    if kind == "counter-rotating pair":
        mid = 0.5 * (pos[:, 0] + pos[:, 1])
        path = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(mid, axis=0), axis=1))]
        out["path_length"] = path
        summary.update(path_length=float(path[-1]),
                       displacement=float(np.linalg.norm(mid[-1] - mid[0])),
                       speed=float(path[-1] / sim.times[-1]),
                       planar_speed=circulation / (2 * np.pi * separation),
                       peak_ratio_end=float(np.mean(np.abs(peak[-1]) / np.abs(peak[0]))))
    if kind == "colliding pairs":
        out["v_upper"] = 0.5 * (v[:, 0] + v[:, 3])
        out["v_lower"] = 0.5 * (v[:, 1] + v[:, 2])
        out["u_gap"] = 0.5 * (u[:, 2] + u[:, 3]) - 0.5 * (u[:, 0] + u[:, 1])
        summary.update(v_upper_end=float(out["v_upper"][-1]),
                       v_lower_end=float(out["v_lower"][-1]),
                       u_gap_min=float(out["u_gap"].min()))
    if kind == "triangle":
        cen = pos.mean(axis=1, keepdims=True)
        q = pos - cen
        ang = np.unwrap(np.arctan2(q @ e2, q @ e1), axis=0)
        mean_ang = (ang - ang[0]).mean(axis=1)
        sides = np.stack([np.linalg.norm(pos[:, i] - pos[:, (i + 1) % 3], axis=1)
                          for i in range(3)], axis=1)
        out["angle"] = mean_ang
        for i in range(3):
            out[f"side_{i}"] = sides[:, i]
        out["side_ratio"] = sides.min(axis=1) / np.maximum(sides.max(axis=1), 1e-300)
        out["cores"] = cores
        merges, splits = merge_events(cores, 3)
        merged = cores < 3
        # the angle is that of three cores only while they are apart
        n_apart = int(np.argmax(merged)) if merged.any() else len(cores)
        summary.update(angle_end=float(mean_ang[n_apart - 1]) if n_apart else float("nan"),
                       rotation_rate=float(np.polyfit(sim.times[:n_apart], mean_ang[:n_apart],
                                                      1)[0]) if n_apart > 1 else float("nan"),
                       side_ratio_start=float(out["side_ratio"][0]),
                       side_ratio_min=float(out["side_ratio"].min()),
                       side_ratio_end=float(out["side_ratio"][-1]),
                       cores_min=int(cores.min()), merges=merges, separations=splits,
                       merge_time=float(sim.times[np.argmax(merged)]) if merged.any()
                       else float("nan"),
                       merged_fraction=float(merged.mean()))
    summary = {"kind": kind, "n_faces": mesh.n_faces, "n_vector": model.size,
               "n_scalar": model.n_scalar, "method": method, "t_end": float(t_end),
               "separation": separation, "circulation": circulation, "smoothing": smoothing,
               "energy_ratio_min": float(out["energy_ratio"].min()),
               "energy_ratio_max": float(out["energy_ratio"].max()),
               "enstrophy_ratio_end": float(out["enstrophy_ratio"][-1]),
               "peak_ratio_min": float(np.min(np.abs(peak) / np.abs(peak[0]))),
               "n_steps": sim.n_steps, "wall_seconds": sim.wall_seconds, **summary}
    arrays = {"vertices": mesh.vertices, "faces": mesh.faces, "times": sim.times,
              "vorticity": sim.vorticity, "positions": pos, "start_faces": faces,
              "signs": signs, "frame": np.stack([c0, e1, e2, nrm]),
              "coefficients": sim.coefficients}
    return pd.DataFrame(out), pd.DataFrame([summary]), arrays


# --------------------------------------------------------------------------- timing
def benchmark(
    model: FluidModel,
    n_steps: int = 1000,
    methods: list[str] | tuple[str, ...] = ("RK45", "exponential-skew"),
    *,
    t_end: float = 1.0,
    repeat: int = 200,
    seed: int = 0,
    viscosity: float = 0.0,
):
    """Timings for ``make bench``: one :meth:`FluidModel.rhs` (best of ``repeat``), the
    model build (:attr:`FluidModel.build_seconds`), and a run of at least ``n_steps``
    steps per method from a seeded smooth divergence-free state (RK45/DOP853 with
    ``max_step = t_end / n_steps``; the exponential methods with exactly ``n_steps``).
    The loop does no mesh-sized work: only the two saved frames touch the mesh.
    With ``viscosity`` > 0 also the deformation form's build (task "viscous_form") and
    the same runs with that viscosity (task "simulate_viscous"; energy_drift is then
    the energy lost).

    Returns a DataFrame with columns task, method, n_faces, n_vector, n_scalar,
    n_steps, nfev, seconds, energy_drift.
    """
    import pandas as pd

    rng = np.random.default_rng(seed)
    Q = model.subspace
    b = rng.normal(size=Q.shape[1]) * np.exp(-np.arange(Q.shape[1]) / 10.0)
    a0 = Q @ (b / np.linalg.norm(b))
    base = {"n_faces": model.basis.mesh.n_faces, "n_vector": model.size,
            "n_scalar": model.n_scalar}
    best = np.inf
    for _ in range(int(repeat)):
        t0 = time.perf_counter()
        model.rhs(a0)
        best = min(best, time.perf_counter() - t0)
    rows = [{"task": "build", "method": "", **base, "n_steps": 0, "nfev": 0,
             "seconds": model.build_seconds, "energy_drift": np.nan},
            {"task": "rhs", "method": "", **base, "n_steps": 0, "nfev": 1, "seconds": best,
             "energy_drift": np.nan}]
    tasks = [("simulate", 0.0)]
    if viscosity > 0:
        t0 = time.perf_counter()
        model.viscous_subspace_matrix("deformation")
        rows.append({"task": "viscous_form", "method": "", **base, "n_steps": 0, "nfev": 0,
                     "seconds": time.perf_counter() - t0, "energy_drift": np.nan})
        tasks.append(("simulate_viscous", float(viscosity)))
    for task, nu in tasks:
        for method in methods:
            kw = ({"n_steps": n_steps} if method.startswith("exponential")
                  else {"max_step": t_end / n_steps})
            sim = simulate(model, a0, t_end, 2, method, keep_vorticity=False, viscosity=nu,
                           **kw)
            drift = float(abs(sim.diagnostics["energy_ratio"].iloc[-1] - 1))
            rows.append({"task": task, "method": method, **base, "n_steps": sim.n_steps,
                         "nfev": sim.nfev, "seconds": sim.wall_seconds, "energy_drift": drift})
    return pd.DataFrame(rows)
