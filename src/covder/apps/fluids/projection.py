"""The divergence-free projection P_curl of face fields onto rotated gradients of a
ScalarBasis (Section 5.3), Galerkin or spectral Poisson solves."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from covder.core import dec
from covder.core.operators import face_gradient
from covder.reduced.basis import ScalarBasis, VectorBasis

POISSON = ("galerkin", "spectral")

CURLS = ("auto", "whitney", "p1", "face_gradient")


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
        ``K_ab = ∫⟨Z_a, Z_b⟩`` (PSD; zero rows and columns for the constants, one per
        component).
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
        # the constants (one per component of a Neumann basis, the leading functions)
        # have no rotated gradient
        self._skip = stream.n_constants
        Phi = scalar.functions
        self._gradients: NDArray[np.float64] | None = None
        # curl "p1": Z = (J∇ hat functions) @ vertex functions, kept factored so that the
        # (N, N) products below cost O(V N²) instead of O(F N²)
        self._jgrad: list[sp.csr_matrix] | None = None
        if curl == "face_gradient":
            Z = np.cross(mesh.face_normals[:, :, None], self.gradients, axis=1)  # J = n ×
            Z = Z.transpose(2, 0, 1)
        elif curl == "p1":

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
            # the constants: their gradients are round-off
            self._vertex_functions[:, :self._skip] = 0.0
            Z = np.stack([J @ self._vertex_functions for J in parts], axis=2)  # (F, N, 3)
            Z = Z.transpose(1, 0, 2)
        else:
            # -♯(⋆1⁻¹ d1ᵀ φ): the co-exact 1-form of φ, Whitney sharp (≈ J∇φ)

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
        """(N, N) S with ``s = S ω`` solving ``Δs = -ω`` (the constants skipped)."""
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


def curl_projection(basis: VectorBasis | ScalarBasis, poisson: str,
                     curl: str) -> CurlProjection:
    sb = basis if isinstance(basis, ScalarBasis) else basis.scalar
    if sb is None:
        raise ValueError("the fluid solver needs a reduced scalar basis (VectorBasis n_scalar)")
    return CurlProjection(sb, poisson, curl)


