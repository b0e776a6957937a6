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
  vorticity function is ``Σ ω_a φ_a``. ``Z_a`` follows the scalar basis's construction
  (:class:`CurlProjection`):

  ``"whitney"`` (a Hodge basis)
      ``Z_a = -♯(⋆1⁻¹ d1ᵀ φ_a)``: the co-exact 1-form of the face function φ_a
      (DEC, the same construction as the co-exact fields of
      :class:`~covder.VectorBasis`), turned into a face field by the Whitney sharp.
      Tested against it, the curl of a 1-form is its circulation ``d1`` around each
      face, as in Polthier and Preuss (2003). The fields Z_a are then exactly the
      basis's co-exact fields, so P_curl restricted to the vector basis is an exact
      orthogonal projector, on any mesh.
  ``"p1"`` (a P1 basis)
      ``Z_a = J∇φ_a`` with φ_a the piecewise-linear function behind the face function
      of a P1 :class:`~covder.ScalarBasis` (its ``vertex_functions``): exactly the
      co-exact fields of a P1 :class:`~covder.VectorBasis`, so P_curl restricted to
      that basis is again an exact orthogonal projector, on any triangulation.

  The paper's ``Z_a = J∇̃φ_a`` with the face gradient ``∇̃ = ∇_CR A`` is an ablation
  (:func:`covder.experiments.ablations.face_rotated_gradients`): the Polthier–Preuss
  rotation on edges tested against ``A φ_a``. It kills piecewise-linear gradient fields
  exactly, but ``∇̃`` of a face function carries O(h^0.5) face-to-face noise; on
  irregular scans (pymeshlab's cow) the squared cosines between span Z and the vector
  basis drop to 0.25-0.84, so the "projection" shrinks the flow.
* Poisson solve ("Δs = -ω", Δ the PSD Laplacian): ``K s = -ω`` with the stiffness
  ``K_ab = ∫⟨Z_a, Z_b⟩``, which makes ``P_curl X = Σ s_a Z_a`` the exact L²-orthogonal
  projection of face fields onto ``span{Z_a}`` (idempotent, self-adjoint); dividing by
  the basis eigenvalues, ``s_a = -ω_a / λ_a`` (the paper's wording), is an ablation
  (:func:`covder.experiments.ablations.spectral_poisson_matrix`). The constant (a = 0)
  is skipped in both.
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

    da/dt = (inviscid) - ν K a,   aᵀ K a = ∫ ``2|Def U|²`` = ½ ∫‖∇U + ∇Uᵀ‖²,

K = ½ × the Killing form of :func:`covder.design.energy_matrices` (which is
``∫‖∇V + ∇Vᵀ‖²``, the full Frobenius norm), assembled on the fields of the
divergence-free subspace Q with the model's own scalar basis (the reduced Jacobian of
the design module) and returned as ``Q K_Q Qᵀ`` (:meth:`FluidModel.viscous_matrix`).
For divergence-free U, ``∫2|Def U|² = ∫ω² - 2∫K_G|U|²`` (Bochner; K_G the Gauss
curvature), so on the unit sphere ``2 div Def(J∇Y_ℓ) = -(ℓ(ℓ+1) - 2) J∇Y_ℓ``: the
rotations (ℓ = 1, Killing fields) are not damped, ℓ = 2 decays at 4ν, ℓ = 3 at 10ν
(the energy at twice those rates). For contrast the Hodge Laplacian, ``aᵀ K a = ∫ω²``
(vorticity on Φ; for divergence-free U the Hodge energy is the enstrophy), i.e. the
vorticity equation ``∂ω/∂t = ... + νΔω``, gives the rate ν ℓ(ℓ+1), which wrongly damps
the rigid rotation at 2ν on the sphere; it is an ablation
(:func:`covder.experiments.ablations.hodge_viscous_form`, passed to
:func:`simulate` as ``viscous_form``).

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
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from covder.apps.fluids.projection import CURL_REMOVED, POISSON_REMOVED, CurlProjection
from covder.core.checks import removed_keywords
from covder.reduced.basis import HARMONIC, ScalarBasis, VectorBasis
from covder.reduced.energies import energy_matrices
from covder.reduced.operators import (
    GRADIENT_REMOVED,
    face_chunks,
    scalar_gradient_factors,
    scalar_gradients,
)

__all__ = ["FluidModel"]

log = logging.getLogger(__name__)

#: what replaces the removed viscous-operator keywords
VISCOUS_REMOVED = ("the viscous term is the deformation (Killing) operator 2 div Def; the "
                   "Hodge Laplacian, for contrast, is an ablation: "
                   "simulate(..., viscous_form=covder.experiments.ablations.hodge_viscous_form"
                   "(model))")


#: faces per chunk of the advection tensor (:func:`_advection_tensor`; measured
#: fastest of 64-1,024 at r = 143)
TENSOR_FACE_CHUNK = 256
#: row blocks of l in the (l, j) cut of a skew advection tensor, each formed from its
#: first row's column on ((n + 1) / 2n of the full product's flops; 16 measured as fast
#: as 12-32 at r = 143, with fewer and larger GEMMs than 8 × 8 square blocks)
TENSOR_BLOCKS = 16
#: functions or fields per block of :meth:`FluidModel.build`'s sums over faces (each
#: block a (BUILD_BLOCK, F) array, not the (N, F) weighted functions or (k, F) components)
BUILD_BLOCK = 16
#: columns of P1 vertex weights (V × this many doubles) gathered per product with the
#: stream factors in FluidModel.build (:func:`_curl_products`)
VERTEX_BLOCK = 128
#: the largest relative symmetric part of the P1 advection generator taken as skew
#: (round-off: 1.7e-15 measured on jittered and regular level-2 spheres)
SKEW_TOLERANCE = 1e-11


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
    for i in range(basis.size):
        psi = basis.field_block(i, i + 1)[0]  # (F, 3); not the whole (k, F, 3) in frames
        np.multiply(psi[:, 0, None], g[0], out=X)
        for c in (1, 2):
            np.multiply(psi[:, c, None], g[c], out=tmp)
            X += tmp
        np.matmul(wPhiT, X, out=out[i])
    return out


def _curl_products(basis: VectorBasis, sb: ScalarBasis, P: CurlProjection
                   ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``E_c = Φᵀ A_f Z^(c)`` (3, N, N) and ``M = Σ_c Ψ^(c)ᵀ A_f Z^(c)`` (k, N) in blocks
    of :data:`BUILD_BLOCK` functions or fields (no (N, F) or (k, F) array). With the P1
    curl the blocks' vertex weights (V, n) are gathered up to :data:`VERTEX_BLOCK`
    columns (M's summed over c) before the product with the (V, N) stream factors, so
    those are read a few times, not once per block."""
    a = basis.mesh.face_areas
    E = np.empty((3, sb.size, P.stream.size))
    M = np.zeros((basis.size, P.stream.size))
    if P.curl != "p1":
        # component by component: Z[:, :, c] is strided, and a product with it copies
        # the (N, F) component for every block; one contiguous copy a component instead
        # (M's sum over c keeps its order: c = 0, 1, 2 into each row)
        Z = P.rotated_gradients
        for c in range(3):
            Zc = np.ascontiguousarray(Z[:, :, c])  # (N, F)
            for n in range(0, sb.size, BUILD_BLOCK):
                rows = slice(n, min(sb.size, n + BUILD_BLOCK))
                E[c, rows] = (sb.functions[:, rows] * a[:, None]).T @ Zc.T
            for i in range(0, basis.size, BUILD_BLOCK):
                rows = slice(i, min(basis.size, i + BUILD_BLOCK))
                M[rows] += (basis.field_block(rows.start, rows.stop)[:, :, c] * a) @ Zc.T
        return E, M
    pending: list[list] = [[], [], []]  # per component: (rows, vertex weights) not yet multiplied

    def flush(c: int) -> None:
        if pending[c]:
            out = P.vertex_products(np.hstack([Y for _, Y in pending[c]]))
            i = 0
            for rows, Y in pending[c]:
                E[c, rows] = out[i:i + Y.shape[1]]
                i += Y.shape[1]
            pending[c].clear()

    for n in range(0, sb.size, BUILD_BLOCK):  # function blocks: no (N, F) copy
        rows = slice(n, min(sb.size, n + BUILD_BLOCK))
        wPhiT = (sb.functions[:, rows] * a[:, None]).T  # once for the three components
        for c in range(3):
            pending[c].append((rows, P.vertex_weights(wPhiT, c)))
            if sum(Y.shape[1] for _, Y in pending[c]) >= VERTEX_BLOCK:
                flush(c)
    for c in range(3):
        flush(c)
    pending_m: list = []
    # frame storage: the area-weighted curl operator in the face frames, one sparse
    # product a block from the stored coefficients (no ambient fields, no product a
    # component)
    K = (P.frame_vertex_operator(basis.face_frames, a) if basis.storage == "frames"
         else None)
    for i in range(0, basis.size, BUILD_BLOCK):  # field blocks: no (k, F) copy
        rows = slice(i, min(basis.size, i + BUILD_BLOCK))
        if K is not None:
            X = basis.frame_fields[rows].reshape(rows.stop - rows.start, -1)  # (n, 2F)
            pending_m.append((rows, K @ np.ascontiguousarray(X.T)))
        else:
            psi = basis.field_block(rows.start, rows.stop)
            pending_m.append((rows, sum(P.vertex_weights(psi[:, :, c] * a, c)
                                        for c in range(3))))
        if sum(Y.shape[1] for _, Y in pending_m) >= VERTEX_BLOCK or rows.stop == basis.size:
            out = P.vertex_products(np.hstack([Y for _, Y in pending_m]))
            j = 0
            for r, Y in pending_m:
                M[r] = out[j:j + Y.shape[1]]
                j += Y.shape[1]
            pending_m.clear()
    return E, M


def _scalar_of(basis: VectorBasis, scalar: ScalarBasis | int | None,
               viscous_scalar: ScalarBasis | None) -> ScalarBasis:
    """The scalar basis Φ of :meth:`FluidModel.build` (checked)."""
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
    return sb


@dataclass
class FluidModel:
    """The Euler equations (eq. 13) reduced to a :class:`~covder.VectorBasis`.

    Build with :meth:`FluidModel.build`, which follows the scalar basis's
    construction (the docs' Discretisations page). The state is the coefficient
    vector a (k,) of ``U = Σ a_i Ψ_i``; :meth:`rhs` is
    ``da/dt = -Σ_ij a_i a_j T[:, i, j]`` with T the coefficients of
    ``P_curl(∇̃_{Ψ_i} Ψ_j)`` (module docstring), evaluated in the factored form
    ``-Σ_c L_c D̂(U) C_c a``. Only :meth:`build`, :meth:`velocity`, :meth:`vorticity`
    and the diagnostics of :func:`simulate` touch mesh-sized arrays.

    Parameters
    ----------
    basis, scalar, components, curl_components, stream_fields, poisson, harmonic, threshold
        The attributes below (a dataclass; :meth:`build` computes them).
    left, projection_eigenvalues, subspace, build_seconds, viscous_scalar, stream
        Derived by :meth:`build` (``projection_eigenvalues``: the eigenvalues of the
        curl part of :attr:`projection`, descending; ``build_seconds``: its wall
        time; ``stream``: the stream basis, None for Φ).

    Attributes
    ----------
    basis : VectorBasis
        k fields.
    scalar : ScalarBasis
        N functions, used both for ∇̃ and for P_curl.
    directional : (k, N, N) float64
        ``D̂_i = Φᵀ A_f D̃_{Ψ_i} Φ``: the reduced directional derivative along Ψ_i.
        Computed on first use (``O(F N² k)``): the right-hand side of the solve_ivp
        methods needs it; the exponential methods use the advection tensor of the
        divergence-free subspace instead (``O(F r³)``, built directly from the mesh).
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

    Examples
    --------
    >>> import numpy as np
    >>> import covder
    >>> basis = covder.VectorBasis(covder.shapes.icosphere(1), 8, n_scalar=16)
    >>> model = covder.fluids.FluidModel.build(basis)
    >>> model.size, model.n_scalar, model.subspace.shape
    (8, 16, (8, 3))
    """

    basis: VectorBasis
    scalar: ScalarBasis
    components: NDArray[np.float64]
    curl_components: NDArray[np.float64]
    stream_fields: NDArray[np.float64]
    poisson: NDArray[np.float64]
    harmonic: NDArray[np.float64]
    threshold: float = 0.5
    left: NDArray[np.float64] = field(default=None, repr=False)
    projection_eigenvalues: NDArray[np.float64] = field(default=None, repr=False)
    subspace: NDArray[np.float64] = field(default=None, repr=False)
    build_seconds: float = 0.0
    viscous_scalar: ScalarBasis | None = field(default=None, repr=False)
    stream: ScalarBasis | None = field(default=None, repr=False)
    _viscous: NDArray[np.float64] | None = field(default=None, repr=False)
    _directional: NDArray[np.float64] | None = field(default=None, repr=False)
    _reduced: _Reduced | None = field(default=None, repr=False)

    # -- construction
    @classmethod
    @removed_keywords(curl=CURL_REMOVED, poisson=POISSON_REMOVED, gradient=GRADIENT_REMOVED)
    def build(
        cls,
        basis: VectorBasis,
        scalar: ScalarBasis | int | None = None,
        *,
        harmonic: bool = True,
        threshold: float = 0.5,
        viscous_scalar: ScalarBasis | None = None,
        stream: ScalarBasis | None = None,
        projection: CurlProjection | None = None,
    ) -> FluidModel:
        """Precompute the reduced model: the projection, the components and the subspace.

        ``O(F N k)``; the directional tensor (``O(F N² k)``) and the subspace's advection
        tensor (``O(F r³)``) are computed when a method first needs them. Everything
        follows the scalar basis Φ's construction: its gradient in D̂_i
        (:func:`covder.operators.scalar_gradients`; for a P1 basis D̂_i is exactly skew
        for every divergence-free field, so the advection generator on the subspace is
        skew by construction) and its rotated gradients in P_curl (:class:`CurlProjection`).

        Parameters
        ----------
        basis : VectorBasis
            k fields.
        scalar : ScalarBasis, int or None
            The scalar basis Φ (None: ``basis.scalar``; an int truncates it). A vector
            basis saved with another ``n_scalar`` can be reused: only the fields are
            taken from it.
        harmonic : bool
            Add the harmonic fields to the divergence-free projection (genus > 0).
        threshold : float in (0, 1)
            Squared-cosine cut that defines :attr:`subspace`.
        viscous_scalar : ScalarBasis, optional
            The scalar basis of the reduced Jacobian in the deformation (Killing)
            viscous form (:meth:`viscous_subspace_matrix`); default Φ. The form of a
            degree-ℓ field needs its components, of degree ℓ + 1, resolved: with Φ
            alone the top eigenvalue group of the subspace is under-damped, so pass a
            larger basis (on the same mesh) when the top modes matter.
        stream : ScalarBasis, optional
            The stream functions of P_curl (:class:`CurlProjection`; default: Φ on a
            closed mesh, a Dirichlet P1 basis of Φ's size on an open one).
        projection : CurlProjection, optional
            A prebuilt P_curl on Φ (the experiments' ablations; ``stream`` is then
            its own).

        Returns
        -------
        FluidModel

        Raises
        ------
        ValueError
            For a ``threshold`` outside (0, 1), a basis without a scalar basis and no
            ``scalar``, bases of different meshes, fewer than 2 scalar functions, or a
            ``projection`` on another scalar basis.
        TypeError
            For the removed keywords ``curl=``, ``poisson=`` and ``gradient=``.

        Examples
        --------
        On the sphere with 8 fields the divergence-free subspace is the three rotations:

        >>> import numpy as np
        >>> import covder
        >>> basis = covder.VectorBasis(covder.shapes.icosphere(1), 8, n_scalar=16)
        >>> model = covder.fluids.FluidModel.build(basis)
        >>> model.subspace.shape, np.round(model.projection_eigenvalues[:4], 2) + 0.0
        ((8, 3), array([1., 1., 1., 0.]))
        """
        if not 0.0 < threshold < 1.0:
            raise ValueError(f"threshold must be in (0, 1); got {threshold}")
        sb = _scalar_of(basis, scalar, viscous_scalar)
        t0 = time.perf_counter()
        mesh = basis.mesh
        basis = basis.with_scalar(sb)  # the same fields, with Φ as their scalar basis
        if projection is None:
            projection = CurlProjection(sb, stream=stream)
        elif projection.scalar is not sb:
            raise ValueError("projection must be built on the model's scalar basis")
        P = projection
        Cc = basis.component_coefficients()  # (3, N, k)
        E, M = _curl_products(basis, sb, P)
        H = np.eye(basis.size)[:, basis.kinds == HARMONIC] if harmonic else np.zeros(
            (basis.size, 0))
        model = cls(basis=basis, scalar=sb, components=Cc, curl_components=E,
                    stream_fields=M, poisson=P.poisson_matrix, harmonic=H,
                    threshold=threshold, viscous_scalar=viscous_scalar, stream=P.stream)
        model._init_derived()
        model.build_seconds = time.perf_counter() - t0
        log.info("FluidModel(k=%d, N_f=%d, F=%d, %s): built in %.2f s; divergence-free "
                 "subspace r = %d (%d harmonic)", basis.size, sb.size, mesh.n_faces,
                 sb.discretisation, model.build_seconds, model.subspace.shape[1], H.shape[1])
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
        """The gradients of the scalar functions in D̃_U (the scalar basis's own).

        :func:`covder.operators.scalar_gradients`, following the construction;
        recomputed, cheap: one sparse product.

        Returns
        -------
        (F, 3, N) float64
            1 / length.

        Examples
        --------
        >>> import numpy as np
        >>> import covder
        >>> basis = covder.VectorBasis(covder.shapes.icosphere(1), 8, n_scalar=16)
        >>> model = covder.fluids.FluidModel.build(basis)
        >>> model.scalar_gradients().shape
        (80, 3, 16)
        """
        return scalar_gradients(self.scalar)

    @property
    def directional(self) -> NDArray[np.float64]:
        """``D̂_i`` (class docstring), computed on first use and cached.

        Returns
        -------
        (k, N, N) float64

        Examples
        --------
        >>> import numpy as np
        >>> import covder
        >>> basis = covder.VectorBasis(covder.shapes.icosphere(1), 8, n_scalar=16)
        >>> model = covder.fluids.FluidModel.build(basis)
        >>> model.directional.shape
        (8, 16, 16)
        """
        if self._directional is None:
            t0 = time.perf_counter()
            self._directional = _directional_tensor(self.basis, self.scalar,
                                                    self.scalar_gradients())
            log.info("directional tensor (k=%d, N=%d): %.2f s", self.size, self.n_scalar,
                     time.perf_counter() - t0)
        return self._directional

    def reduced(self) -> _Reduced:
        """The model on its divergence-free subspace (cached).

        The exponential methods' generator from the advection tensor ``T[i, l, j]``,
        built directly from the mesh arrays.

        Returns
        -------
        _Reduced
            With ``Q`` (k, r) and ``T`` (r, r, r).

        Examples
        --------
        >>> import numpy as np
        >>> import covder
        >>> basis = covder.VectorBasis(covder.shapes.icosphere(1), 8, n_scalar=16)
        >>> model = covder.fluids.FluidModel.build(basis)
        >>> model.reduced().T.shape
        (3, 3, 3)
        """
        if self._reduced is None:
            self._reduced = _Reduced.of(self)
        return self._reduced

    # -- sizes
    @property
    def size(self) -> int:
        """k, the number of basis fields (length of a state vector).

        Returns
        -------
        int

        Examples
        --------
        >>> import numpy as np
        >>> import covder
        >>> basis = covder.VectorBasis(covder.shapes.icosphere(1), 8, n_scalar=16)
        >>> model = covder.fluids.FluidModel.build(basis)
        >>> model.size
        8
        """
        return self.basis.size

    @property
    def n_scalar(self) -> int:
        """N, the number of scalar functions.

        Returns
        -------
        int

        Examples
        --------
        >>> import numpy as np
        >>> import covder
        >>> basis = covder.VectorBasis(covder.shapes.icosphere(1), 8, n_scalar=16)
        >>> model = covder.fluids.FluidModel.build(basis)
        >>> model.n_scalar
        16
        """
        return self.scalar.size

    # -- linear pieces
    @property
    def projection(self) -> NDArray[np.float64]:
        """P_curl in the basis: ``-M S Mᵀ + H Hᵀ`` (``M K⁺ Mᵀ + H Hᵀ`` for the Galerkin solve).

        The coefficients of ``P_curl(Ψ w)`` projected back on Ψ. Symmetric; the curl
        part's eigenvalues lie in [0, 1] for the Galerkin solve. Not exactly idempotent
        (span J∇̃Φ is not inside span Ψ): see :attr:`projector`.

        Returns
        -------
        (k, k) float64

        Examples
        --------
        >>> import numpy as np
        >>> import covder
        >>> basis = covder.VectorBasis(covder.shapes.icosphere(1), 8, n_scalar=16)
        >>> model = covder.fluids.FluidModel.build(basis)
        >>> P = model.projection
        >>> P.shape, bool(np.allclose(P, P.T))
        ((8, 8), True)
        """
        M, H = self.stream_fields, self.harmonic
        return -M @ self.poisson @ M.T + H @ H.T

    @property
    def projector(self) -> NDArray[np.float64]:
        """``Q Qᵀ``: the exact orthogonal projector on :attr:`subspace`.

        Returns
        -------
        (k, k) float64

        Examples
        --------
        >>> import numpy as np
        >>> import covder
        >>> basis = covder.VectorBasis(covder.shapes.icosphere(1), 8, n_scalar=16)
        >>> model = covder.fluids.FluidModel.build(basis)
        >>> P = model.projector
        >>> bool(np.allclose(P @ P, P)), round(float(np.trace(P)), 6)
        (True, 3.0)
        """
        Q = self.subspace
        return Q @ Q.T

    def directional_matrix(self, a: NDArray[np.float64]) -> NDArray[np.float64]:
        """``D̂(U) = Σ_i a_i D̂_i`` for ``U = Ψ a``: ``D̃_U`` on scalar coefficients.

        Parameters
        ----------
        a : (k,) float64
            Coefficients of U.

        Returns
        -------
        (N, N) float64
            Units ``|U|`` / length.

        Examples
        --------
        >>> import numpy as np
        >>> import covder
        >>> basis = covder.VectorBasis(covder.shapes.icosphere(1), 8, n_scalar=16)
        >>> model = covder.fluids.FluidModel.build(basis)
        >>> model.directional_matrix(np.ones(8)).shape
        (16, 16)
        """
        return np.tensordot(a, self.directional, axes=1)

    def advection(self, a: NDArray[np.float64]) -> NDArray[np.float64]:
        """∇̃_U in the basis for ``U = Ψ a``: ``Σ_c C_cᵀ D̂(U) C_c``.

        The same matrix as :func:`covder.nabla_u_matrix` (convention "action").

        Parameters
        ----------
        a : (k,) float64
            Coefficients of U.

        Returns
        -------
        (k, k) float64
            Units ``|U|`` / length.

        Examples
        --------
        >>> import numpy as np
        >>> import covder
        >>> basis = covder.VectorBasis(covder.shapes.icosphere(1), 8, n_scalar=16)
        >>> model = covder.fluids.FluidModel.build(basis)
        >>> a = np.linspace(1.0, 2.0, 8)
        >>> bool(np.allclose(model.advection(a), covder.nabla_u_matrix(basis, basis.field(a))))
        True
        """
        Dm = self.directional_matrix(a)
        return sum(self.components[c].T @ Dm @ self.components[c] for c in range(3))

    def curl_advection(self, a: NDArray[np.float64]) -> NDArray[np.float64]:
        """``B(U)`` with ``B v`` the coefficients of ``P_curl(∇̃_U Ψv)``; ``rhs(a) = -B(Ψa) a``.

        Parameters
        ----------
        a : (k,) float64
            Coefficients of U.

        Returns
        -------
        (k, k) float64
            Units ``|U|`` / length.

        Examples
        --------
        >>> import numpy as np
        >>> import covder
        >>> basis = covder.VectorBasis(covder.shapes.icosphere(1), 8, n_scalar=16)
        >>> model = covder.fluids.FluidModel.build(basis)
        >>> a = model.subspace @ np.array([1.0, 2.0, 3.0])
        >>> bool(np.allclose(-model.curl_advection(a) @ a, model.rhs(a)))
        True
        """
        Dm = self.directional_matrix(a)
        return sum(self.left[c] @ Dm @ self.components[c] for c in range(3))

    # -- the equation
    def rhs(self, a: NDArray[np.float64]) -> NDArray[np.float64]:
        """``da/dt``: the coefficients of ``-P_curl(∇̃_U U)`` for ``U = Ψ a``.

        Cost ``O(k N²)``; equals the Ψ-coefficients of the mesh-level
        ``-P_curl(∇̃_U U)`` (:func:`~covder.fluids.steady_state_residual` measures its
        norm for any field) to round-off when ``harmonic`` is off or the surface has
        genus 0.

        Parameters
        ----------
        a : (k,) float64
            The state.

        Returns
        -------
        (k,) float64
            Units ``|U|²`` / length.

        Examples
        --------
        A rigid rotation of the sphere is a steady flow:

        >>> import numpy as np
        >>> import covder
        >>> basis = covder.VectorBasis(covder.shapes.icosphere(1), 8, n_scalar=16)
        >>> model = covder.fluids.FluidModel.build(basis)
        >>> a = basis.coefficients(covder.fluids.killing_field(basis.mesh))
        >>> bool(np.linalg.norm(model.rhs(a)) < 1e-12 * np.linalg.norm(a))
        True
        """
        Dm = self.directional_matrix(a)
        return -sum(self.left[c] @ (Dm @ (self.components[c] @ a)) for c in range(3))

    def tensor(self) -> NDArray[np.float64]:
        """The advection tensor T, ``T[:, i, j]`` the coefficients of ``P_curl(∇̃_{Ψ_i} Ψ_j)``.

        So that ``rhs(a) = -einsum('lij,i,j->l', T, a, a)``. Memory 8 k³ bytes.

        Returns
        -------
        (k, k, k) float64

        Examples
        --------
        >>> import numpy as np
        >>> import covder
        >>> basis = covder.VectorBasis(covder.shapes.icosphere(1), 8, n_scalar=16)
        >>> model = covder.fluids.FluidModel.build(basis)
        >>> T = model.tensor()
        >>> a = model.subspace @ np.array([1.0, 2.0, 3.0])
        >>> T.shape, bool(np.allclose(-np.einsum("lij,i,j->l", T, a, a), model.rhs(a)))
        ((8, 8, 8), True)
        """
        return _advection_tensor(self, np.eye(self.size)).transpose(1, 0, 2)

    # -- viscosity
    @removed_keywords(operator=VISCOUS_REMOVED)
    def viscous_subspace_matrix(self) -> NDArray[np.float64]:
        """The viscous form K_Q on the divergence-free subspace Q, symmetric PSD.

        ``bᵀ K_Q b = ∫ 2|Def U|² = ½∫‖∇U + ∇Uᵀ‖²`` for ``U = Ψ Q b`` (module docstring,
        "Viscosity"). Cached. Half the Killing form of
        :func:`covder.design.energy_matrices` of the r fields ``Ψ Q`` with the reduced
        Jacobian on :attr:`viscous_scalar` (default Φ; one mesh-sized pass,
        ``O(F N r)``).

        Returns
        -------
        (r, r) float64
            Units ``|U|²`` / length².

        Raises
        ------
        TypeError
            For the removed keyword ``operator=``.

        Examples
        --------
        The rotations are Killing fields: not damped (to the discretisation error).

        >>> import numpy as np
        >>> import covder
        >>> basis = covder.VectorBasis(covder.shapes.icosphere(1), 8, n_scalar=16)
        >>> model = covder.fluids.FluidModel.build(basis)
        >>> K = model.viscous_subspace_matrix()
        >>> K.shape, bool(np.abs(K).max() < 1e-3)
        ((3, 3), True)
        """
        if self._viscous is None:
            t0 = time.perf_counter()
            Q = self.subspace
            b = self.basis
            sb = self.scalar if self.viscous_scalar is None else self.viscous_scalar
            # the subspace's fields as a basis of their own: energy_matrices reads only
            # the fields and their scalar-basis components (r <= N_f - 1 + 2 genus, so
            # its N_D < 3 (N_f - 1) check passes even when k > 3 (N_f - 1))
            sub = b.combined(Q, scalar=sb)
            K = 0.5 * energy_matrices(sub).killing
            self._viscous = 0.5 * (K + K.T)
            log.info("viscous form on the %d-dimensional subspace: %.2f s", Q.shape[1],
                     time.perf_counter() - t0)
        return self._viscous

    @removed_keywords(operator=VISCOUS_REMOVED)
    def viscous_matrix(self) -> NDArray[np.float64]:
        """K of the viscous term ``da/dt = ... - ν K a``: ``Q K_Q Qᵀ``, symmetric PSD.

        ``aᵀ K a = ∫2|Def U|²`` for divergence-free ``U = Ψ a``
        (:meth:`viscous_subspace_matrix`), and K vanishes off the divergence-free
        subspace.

        Returns
        -------
        (k, k) float64

        Raises
        ------
        TypeError
            For the removed keyword ``operator=``.

        Examples
        --------
        >>> import numpy as np
        >>> import covder
        >>> basis = covder.VectorBasis(covder.shapes.icosphere(1), 8, n_scalar=16)
        >>> model = covder.fluids.FluidModel.build(basis)
        >>> model.viscous_matrix().shape
        (8, 8)
        """
        Q = self.subspace
        return Q @ self.viscous_subspace_matrix() @ Q.T

    # -- diagnostics
    def vorticity_coefficients(self, a: NDArray[np.float64]) -> NDArray[np.float64]:
        """Scalar coefficients of the vorticity of ``U = Ψ a``.

        Parameters
        ----------
        a : (k,) or (n, k) float64
            One state or n of them.

        Returns
        -------
        (N,) or (n, N) float64

        Examples
        --------
        >>> import numpy as np
        >>> import covder
        >>> basis = covder.VectorBasis(covder.shapes.icosphere(1), 8, n_scalar=16)
        >>> model = covder.fluids.FluidModel.build(basis)
        >>> model.vorticity_coefficients(np.ones(8)).shape
        (16,)
        >>> model.vorticity_coefficients(np.ones((2, 8))).shape
        (2, 16)
        """
        return np.asarray(a) @ -self.stream_fields

    def vorticity(self, a: NDArray[np.float64]) -> NDArray[np.float64]:
        """The vorticity function of ``U = Ψ a`` (mesh-sized).

        Parameters
        ----------
        a : (k,) float64
            The state.

        Returns
        -------
        (F,) float64
            1 / time.

        Examples
        --------
        The rotation ``e_z × x`` has vorticity 2z (here to 10 %, 80 faces):

        >>> import numpy as np
        >>> import covder
        >>> basis = covder.VectorBasis(covder.shapes.icosphere(1), 8, n_scalar=16)
        >>> model = covder.fluids.FluidModel.build(basis)
        >>> mesh = basis.mesh
        >>> a = basis.coefficients(covder.fluids.killing_field(mesh))
        >>> w = model.vorticity(a)
        >>> bool(np.linalg.norm(w - 2 * mesh.barycenters[:, 2]) < 0.1 * np.linalg.norm(w))
        True
        """
        return self.stream_basis.function(self.vorticity_coefficients(a))

    @property
    def stream_basis(self) -> ScalarBasis:
        """The stream functions of P_curl (:class:`CurlProjection`).

        Φ on a closed mesh, a Dirichlet P1 basis on an open one (the wall).

        Returns
        -------
        ScalarBasis

        Examples
        --------
        >>> import numpy as np
        >>> import covder
        >>> basis = covder.VectorBasis(covder.shapes.icosphere(1), 8, n_scalar=16)
        >>> model = covder.fluids.FluidModel.build(basis)
        >>> model.stream_basis is model.scalar
        True
        """
        return self.scalar if self.stream is None else self.stream

    def velocity(self, a: NDArray[np.float64]) -> NDArray[np.float64]:
        """The face field ``U = Ψ a`` (mesh-sized).

        Parameters
        ----------
        a : (k,) float64
            The state.

        Returns
        -------
        (F, 3) float64

        Examples
        --------
        >>> import numpy as np
        >>> import covder
        >>> basis = covder.VectorBasis(covder.shapes.icosphere(1), 8, n_scalar=16)
        >>> model = covder.fluids.FluidModel.build(basis)
        >>> model.velocity(np.ones(8)).shape
        (80, 3)
        """
        return self.basis.field(a)

    def vorticity_state(self, omega: NDArray[np.float64]) -> NDArray[np.float64]:
        """Basis coefficients of the flow ``J∇̃ s``, ``Δs = -ω``, of vorticity coefficients ω.

        Its constant part is dropped.

        Parameters
        ----------
        omega : (N,) float64
            Vorticity coefficients.

        Returns
        -------
        (k,) float64

        Examples
        --------
        The state of a flow's own vorticity is its curl projection:

        >>> import numpy as np
        >>> import covder
        >>> basis = covder.VectorBasis(covder.shapes.icosphere(1), 8, n_scalar=16)
        >>> model = covder.fluids.FluidModel.build(basis)
        >>> a = np.linspace(1.0, 2.0, 8)
        >>> b = model.vorticity_state(model.vorticity_coefficients(a))
        >>> bool(np.allclose(b, model.projection @ a))
        True
        """
        return self.stream_fields @ (self.poisson @ omega)


class _Reduced:
    """The model restricted to its divergence-free subspace Q (r dims): b = Qᵀ a, and
    the advection generator ``G(b)[l, j] = Σ_i b_i T[i, l, j]``: the coefficients of
    ``P_curl(∇̃_{ΨQ b} ΨQ_j)`` on ``ΨQ_l``.

    The skew generators of "exponential-skew" need only the skew parts
    ``½(T[i] - T[i]ᵀ)``, kept above the diagonal (r, r(r-1)/2): one product with half of
    T's entries a step. With a P1 scalar basis T is skew itself (one blocked pass gives
    both); otherwise the model's skew parts come from their own blocked pass
    (:func:`_skew_advection_tensor`, about half the flops of the full tensor) and the
    full T is formed on first use (:attr:`T`, or a generator that is not skew)."""

    def __init__(self, Q: NDArray[np.float64], T: NDArray[np.float64] | None = None, *,
                 skew: NDArray[np.float64] | None = None, model: FluidModel | None = None):
        if T is None and (skew is None or model is None):
            raise ValueError("_Reduced needs T, or the skew parts and the model")
        self.Q = Q
        self._T = T
        self._skew = skew
        self._model = model
        self._upper = np.triu_indices(Q.shape[1], 1)  # (l < j) of the packed skew parts

    @classmethod
    def of(cls, model: FluidModel) -> _Reduced:
        t0 = time.perf_counter()
        Q = model.subspace
        if model.scalar.construction == "p1":
            out = cls(Q, _advection_tensor(model, Q))
            what = "advection tensor"
        else:
            out = cls(Q, skew=_pack_skew(_skew_advection_tensor(model, Q)), model=model)
            what = "skew advection tensor"
        log.info("%s of the %d-dimensional subspace: %.2f s", what, Q.shape[1],
                 time.perf_counter() - t0)
        return out

    @property
    def T(self) -> NDArray[np.float64]:
        """The advection tensor (r, r, r) ``[i, l, j]`` (formed on first use when only its
        skew parts were made)."""
        if self._T is None:
            t0 = time.perf_counter()
            self._T = _advection_tensor(self._model, self.Q)
            log.info("advection tensor of the %d-dimensional subspace: %.2f s",
                     self.Q.shape[1], time.perf_counter() - t0)
        return self._T

    def generator(self, b: NDArray[np.float64], skew: bool) -> NDArray[np.float64]:
        """Qᵀ B(Q b) Q (r, r): the curl-projected advection on the subspace (its skew part
        ``½(G - Gᵀ)`` if ``skew``)."""
        if not skew:
            return np.tensordot(b, self.T, axes=1)
        r = self.Q.shape[1]
        up, lo = self._upper
        if self._skew is None:  # slice by slice: no second (r, r, r) array beside T
            self._skew = np.empty((r, up.size))
            for i, Ti in enumerate(self._T):
                self._skew[i] = 0.5 * (Ti[up, lo] - Ti[lo, up])
        g = np.asarray(b, dtype=np.float64) @ self._skew
        G = np.zeros((r, r))
        G[up, lo] = g
        G[lo, up] = -g
        return G


def _pack_skew(S: NDArray[np.float64]) -> NDArray[np.float64]:
    """(r, r(r-1)/2) the entries above the diagonal of each (l, j) slice of (r, r, r)."""
    up, lo = np.triu_indices(S.shape[1], 1)
    return np.ascontiguousarray(S[:, up, lo])


def _skew_advection_tensor(model: FluidModel, Q: NDArray[np.float64]
                           ) -> NDArray[np.float64]:
    """(r, r, r) the skew parts ``½(T[i] - T[i]ᵀ)`` of :func:`_advection_tensor`, from the
    skew parts of its face products, ``½(Z_a[f, l, j] - Z_a[f, j, l])``: skew in (l, j)
    by construction, so only the (l, j) blocks on and above the diagonal are formed, as
    for a P1 basis's T."""
    return _tensor_pass(model, Q, TENSOR_BLOCKS, skew_part=True)[0]


def _advection_tensor(model: FluidModel, Q: NDArray[np.float64]) -> NDArray[np.float64]:
    """(r, r, r) ``T[i, l, j] = Σ_c (Qᵀ L_c D̂(ΨQ_i) C_c Q)[l, j]`` without the (k, N, N)
    directional tensor: with ``A_c = diag(area) Φ (Qᵀ L_c)ᵀ`` (F, r), the gradients of
    the fields' components ``H_c = ∇Φ (C_c Q)`` and the fields ``P = ΨQ``, both tangent
    and so taken in the face frames (F, 2, r), ``T[i, l, j] = Σ_f Σ_a P[f, a, i]
    Z_a[f, l, j]`` with ``Z_a[f, l, j] = Σ_c A_c[f, l] H_c[f, a, j]``.

    Face chunk by face chunk (:data:`TENSOR_FACE_CHUNK`), Z is one batched product per
    face (inner dimension the 3 components c) and T a GEMM ``(r × 2b)(2b × r²)``: the
    inner dimension runs over the two frame coordinates a, the smallest index group
    that can be summed over first, so ``4 F r³`` flops in all (the ``6 F r³`` of summing
    over the three ambient components before). No (F, r) array is held.

    With a P1 scalar basis each ``T[i]`` is skew in (l, j) (the generator of a
    divergence-free field, :meth:`FluidModel.build`): the rows l are cut into
    :data:`TENSOR_BLOCKS` blocks and each block forms only the columns j from its own
    first row on (``(n + 1) / 2n`` of the flops), the diagonal blocks' skew parts kept. That
    is checked, not assumed: the same pass forms one full generator
    ``G(b) = Σ_i b_i T[i]`` for a fixed random b (``O(F r²)``), and if its symmetric
    part exceeds :data:`SKEW_TOLERANCE` of it the tensor is recomputed in full."""
    skew = model.scalar.construction == "p1"
    T, sym = _tensor_pass(model, Q, TENSOR_BLOCKS if skew else 0)
    if skew and sym > SKEW_TOLERANCE:
        log.info("advection tensor: generator not skew (symmetric part %.1e): full pass",
                 sym)
        T, _ = _tensor_pass(model, Q, 0)
    return T


def _frame_gradient(G: sp.csr_matrix, frames: NDArray[np.float64]) -> sp.csr_matrix:
    """(2F, n) the gradient factor G (3F, n) of :func:`scalar_gradient_factors` in the
    face frames: row ``2 f + a`` is ``Σ_d e_a(f)_d G[3 f + d]``, so ``(G_e @ X)[2 f + a]``
    is the frame coordinate a of the gradient of ``X`` in face f (one sparse product,
    no ambient gradient and no contraction with the frames per chunk)."""
    F = frames.shape[0]
    rows = np.repeat(np.arange(2 * F), 3)  # (f, a, d) -> row 2f + a, column 3f + d
    cols = (3 * np.arange(F)[:, None, None] + np.arange(3)[None, None, :]
            + np.zeros((1, 2, 1), dtype=np.int64)).ravel()
    D = sp.csr_matrix((frames.ravel(), (rows, cols)), shape=(2 * F, 3 * F))
    return (D @ G).tocsr()


def _tensor_pass(model: FluidModel, Q: NDArray[np.float64], blocks: int, *,
                 skew_part: bool = False) -> tuple[NDArray[np.float64], float]:
    """One face-chunked pass of :func:`_advection_tensor`: T (r, r, r), in full
    (``blocks`` 0) or skew from the rows ``l`` of ``blocks`` row blocks of (l, j), each
    with its columns ``j`` from the block's first row on (the block upper triangle),
    and then the relative symmetric part of a random generator (else 0); with
    ``skew_part`` (and ``blocks`` > 0) T's skew parts from the skew parts of Z (no
    check: skew by construction, the second value 0).

    Per face chunk of b faces: ``P`` (b, 2, r) the fields in the face frames, ``A``
    (b, 3, r) the weighted test functions ``A_c[f, l]`` and ``H`` (b, 2, 3, r) the frame
    gradients ``H_c[f, a, j]``, each one product (the three components side by side);
    then per row block one batched product ``Z = A H`` (inner dimension 3) and the GEMM
    ``Pᵀ Z`` (r × 2b)(2b × lp R), so with n row blocks ``(n + 1) / 2n`` of the
    ``4 F r³`` flops of the full tensor."""
    basis = model.basis
    mesh = basis.mesh
    sb = model.scalar
    area = mesh.face_areas
    r = Q.shape[1]
    # [c r + l]: the three components side by side, one product a chunk for all
    left = np.concatenate([(Q.T @ model.left[c]).T for c in range(3)], axis=1)  # (N, 3r)
    comp = np.concatenate([model.components[c] @ Q for c in range(3)], axis=1)  # (N, 3r)
    # a P1 basis: the components' P1 functions Xv L⁻ᵀ comp (ScalarBasis.cholesky), no
    # (V, N) vertex functions. The test functions A come from the face functions a
    # chunk at a time: their vertex-side form (V, 3r) would cost as much memory again
    # as Xc (2.2 GB at 1.3 M faces, r = 143) to save a (b × N)(N × 3r) product a chunk
    G, Xc = scalar_gradient_factors(sb, comp)  # (n, 3r)
    Ge = _frame_gradient(G, basis.face_frames)  # (2F, n)
    if blocks:
        cuts = np.linspace(0, r, blocks + 1).astype(int)
        rows = [(int(cuts[p]), int(cuts[p + 1])) for p in range(blocks)]
    else:  # the full tensor: row blocks still, all columns (Z stays (b, 2, lp, r))
        cuts = np.linspace(0, r, TENSOR_BLOCKS + 1).astype(int)
        rows = [(int(cuts[p]), int(cuts[p + 1])) for p in range(TENSOR_BLOCKS)]
    first = [l0 if blocks else 0 for l0, _ in rows]  # the first column j of each row block
    out = [np.zeros((r, (l1 - l0) * (r - j0))) for (l0, l1), j0 in zip(rows, first,
                                                                        strict=True)]
    probe = np.random.default_rng(0).normal(size=r)
    Gb = np.zeros((r, r))
    for sl in face_chunks(mesh.n_faces, TENSOR_FACE_CHUNK):
        b = sl.stop - sl.start
        P = np.tensordot(basis.face_frame_coefficients(sl), Q, axes=(0, 0)).reshape(2 * b, r)
        A = sb.functions[sl] @ left
        A *= area[sl, None]
        A = A.reshape(b, 3, r)  # A_c[f, l]
        H = (Ge[2 * sl.start:2 * sl.stop] @ Xc).reshape(b, 2, 3, r)  # H_c[f, a, j]
        for ((l0, l1), j0), o in zip(zip(rows, first, strict=True), out, strict=True):
            Z = np.matmul(A[:, None, :, l0:l1].transpose(0, 1, 3, 2), H[:, :, :, j0:])
            if skew_part:  # minus Z_a[f, j, l] = Σ_c A_c[f, j] H_c[f, a, l], halved
                Z -= np.matmul(H[:, :, :, l0:l1].transpose(0, 1, 3, 2), A[:, None, :, j0:])
                Z *= 0.5
            o += P.T @ Z.reshape(2 * b, -1)  # (b, 2, lp, R): rows (f, a) as P's
        if blocks and not skew_part:
            # the probe generator, in full: Σ_(f,c) A_c[f, l] Σ_a (P b)[f, a] H_c[f, a, j]
            Y = np.matmul((P @ probe).reshape(b, 1, 2), H.reshape(b, 2, 3 * r))
            Gb += A.reshape(3 * b, r).T @ Y.reshape(3 * b, r)
    T = np.empty((r, r, r))
    for ((l0, l1), j0), o in zip(zip(rows, first, strict=True), out, strict=True):
        o = o.reshape(r, l1 - l0, r - j0)
        if not blocks:
            T[:, l0:l1] = o
            continue
        D = o[:, :, :l1 - l0]
        T[:, l0:l1, l0:l1] = 0.5 * (D - D.transpose(0, 2, 1))
        T[:, l0:l1, l1:] = o[:, :, l1 - l0:]
        T[:, l1:, l0:l1] = -o[:, :, l1 - l0:].transpose(0, 2, 1)
    if not blocks or skew_part:
        return T, 0.0
    return T, float(np.linalg.norm(Gb + Gb.T) / max(np.linalg.norm(Gb - Gb.T), 1e-300))
