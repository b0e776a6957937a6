"""The divergence-free projection P_curl of face fields onto rotated gradients of a
ScalarBasis (Section 5.3): the basis's own rotated gradients, a Galerkin Poisson solve."""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
from numpy.typing import NDArray

from covder.core import dec
from covder.core.checks import removed_keywords
from covder.reduced.basis import ScalarBasis

#: what replaces the removed keywords of the projection and the fluid model
CURL_REMOVED = ("the rotated gradients follow the scalar basis's construction ('p1': J∇φ "
                "of its P1 functions, 'hodge': the Whitney sharp of the co-exact 1-form); "
                "the paper's J∇̃φ is an ablation, rotated_gradients="
                "covder.experiments.ablations.face_rotated_gradients(scalar)")
POISSON_REMOVED = ("the Poisson solve is the Galerkin one (an exact L² projection); the "
                   "paper's spectral solve is an ablation, poisson_matrix="
                   "covder.experiments.ablations.spectral_poisson_matrix(scalar)")


# --------------------------------------------------------------------------- mesh level
class CurlProjection:
    """The divergence-free projection P_curl on face fields of a mesh (Section 5.3).

    Built once from a :class:`~covder.ScalarBasis` Φ (N functions): the discrete
    rotated gradients ``Z_a ≈ J∇φ_a`` (F × 3 each; ``Z_0 = 0``) and their stiffness.
    ``P_curl X = Σ s_a Z_a`` with ``s = S ω``, ``ω_a = -∫⟨X, Z_a⟩`` (module docstring).
    The ``Z_a`` follow the scalar basis's construction (the docs' Discretisations
    table).

    Parameters
    ----------
    scalar : ScalarBasis
        Its construction picks the discrete ``Z_a`` (:attr:`curl`): ``J∇φ_a`` of the P1
        functions behind a P1 basis (``"p1"``), the Whitney sharp of the co-exact 1-form
        ``-⋆1⁻¹ d1ᵀ φ_a`` for a Hodge one (``"whitney"``): in both, exactly the co-exact
        fields of the vector basis of the same construction.
    stream : ScalarBasis, optional
        The stream functions whose rotated gradients are the Z_a (P1); by default
        ``scalar`` on a closed mesh. On an open mesh the default is a Dirichlet P1 basis
        of the same size (``scalar`` itself if it is one): ψ = 0 on the boundary makes
        every ``J∇ψ`` tangent to it, so P_curl projects onto the divergence-free fields
        with a no-penetration wall (U·n = 0); the flows circulating around the other
        boundary loops are the vector basis's harmonic fields (``harmonic=True`` in
        :class:`FluidModel`). Vorticity coefficients are then taken against the stream
        functions (``ω_a = ∫ curl(X) ψ_a``, no boundary term since ψ_a = 0 there).
    rotated_gradients : (N, F, 3) float64, optional
        Other ``Z_a`` (the ablations of :mod:`covder.experiments.ablations`; :attr:`curl`
        is then ``"given"``).
    poisson_matrix : (N, N) float64, optional
        Another ``S`` (default: the Galerkin solve ``S = -K⁺`` of the stiffness, which
        makes P_curl the exact L²-orthogonal projection onto ``span{Z_a}``).

    Attributes
    ----------
    rotated_gradients : (N, F, 3) float64
        ``Z_a``, tangent to the faces.
    stiffness : (N, N) float64
        ``K_ab = ∫⟨Z_a, Z_b⟩`` (PSD; zero rows and columns for the constants, one per
        component).

    Raises
    ------
    ValueError
        For a separate stream basis that is not P1, bases of another mesh, or
        ``rotated_gradients`` of the wrong shape.
    TypeError
        For the removed keywords ``curl=`` and ``poisson=``.

    Examples
    --------
    >>> import numpy as np
    >>> import covder
    >>> mesh = covder.shapes.icosphere(2)
    >>> P = covder.fluids.CurlProjection(covder.ScalarBasis(mesh, 10))
    >>> U = mesh.project_to_faces(np.cross(mesh.barycenters, [0.0, 0.0, 1.0]))
    >>> P.curl, P.rotated_gradients.shape, P.stiffness.shape
    ('whitney', (10, 320, 3), (10, 10))
    >>> X = P.project(U + mesh.project_to_faces(np.tile([0.0, 0.0, 1.0], (320, 1))))
    >>> bool(np.allclose(P.project(X), X))
    True
    """

    @removed_keywords(curl=CURL_REMOVED, poisson=POISSON_REMOVED)
    def __init__(self, scalar: ScalarBasis, *, stream: ScalarBasis | None = None,
                 rotated_gradients: NDArray[np.float64] | None = None,
                 poisson_matrix: NDArray[np.float64] | None = None) -> None:
        curl = ("given" if rotated_gradients is not None
                else "p1" if scalar.construction == "p1" else "whitney")
        self.scalar = scalar
        self.mesh = scalar.mesh
        #: the discrete rotated gradients: "p1", "whitney" or "given"
        self.curl = curl
        mesh = self.mesh
        if stream is None:
            stream = scalar
            if not mesh.closed and scalar.boundary != "dirichlet":
                n_inner = int(np.sum(~mesh.boundary_vertex_mask))
                stream = ScalarBasis(mesh, min(scalar.size, n_inner), boundary="dirichlet")
        if stream is not scalar and (stream.construction != "p1" or curl != "p1"):
            raise ValueError("a separate stream basis needs P1 bases (and their rotated "
                             "gradients)")
        if stream.mesh.n_faces != mesh.n_faces:
            raise ValueError(f"the stream basis has {stream.mesh.n_faces} faces, the mesh "
                             f"{mesh.n_faces}")
        #: the stream functions of the Z_a (module docstring); ``scalar`` when closed
        self.stream = stream
        # the constants (one per component of a Neumann basis, the leading functions)
        # have no rotated gradient
        self._skip = stream.n_constants
        Phi = scalar.functions
        # curl "p1": Z = (J∇ hat functions) @ vertex functions, kept factored so that the
        # (N, N) products below cost O(V N²) instead of O(F N²)
        self._jgrad: list[sp.csr_matrix] | None = None
        if rotated_gradients is not None:
            Z = np.asarray(rotated_gradients, dtype=np.float64)
            if Z.shape != (stream.size, mesh.n_faces, 3):
                raise ValueError(f"rotated_gradients must have shape ({stream.size}, "
                                 f"{mesh.n_faces}, 3); got {Z.shape}")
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
            # the vertex functions Xv L⁻ᵀ stay factored (ScalarBasis.vertex_function):
            # no (V, N) array at scale. The constants' gradients are round-off, so
            # their columns are zeroed in the products (_zero_constants)
            self._stream_factors = (stream.vertex_eigenvectors, stream.cholesky)
            Z = None  # formed on first access (rotated_gradients): (N, F, 3) is mesh-sized
        else:
            # -♯(⋆1⁻¹ d1ᵀ φ): the co-exact 1-form of φ, Whitney sharp (≈ J∇φ)

            beta = (dec.d1(mesh).T @ Phi) / dec.star1(mesh, scalar.dual).diagonal()[:, None]
            Z = -(dec.whitney_sharp(mesh) @ beta).T.reshape(-1, mesh.n_faces, 3)
        self._rotated = None if Z is None else np.ascontiguousarray(Z)  # (N, F, 3)
        if self._jgrad is not None:
            a = mesh.face_areas
            K = sum(J.T @ sp.diags(a) @ J for J in self._jgrad)  # (V, V) sparse
            Xv, L = self._stream_factors
            A = np.empty((stream.size, stream.size))  # Xvᵀ K Xv, in column blocks
            for n in range(0, stream.size, 32):  # (no (V, N) K Xv)
                A[:, n:n + 32] = Xv.T @ (K @ Xv[:, n:n + 32])
            A = sla.solve_triangular(L, A, lower=True)  # L⁻¹ A L⁻ᵀ
            self.stiffness = self._zero_constants(sla.solve_triangular(L, A.T, lower=True))
            self.stiffness[:self._skip] = 0.0
        else:
            Zw = self._flat(self.rotated_gradients)
            a3 = np.repeat(mesh.face_areas, 3)
            self.stiffness = (Zw * a3) @ Zw.T
        self._solver = self._poisson_matrix() if poisson_matrix is None else np.asarray(
            poisson_matrix, dtype=np.float64)

    @property
    def rotated_gradients(self) -> NDArray[np.float64]:
        """The rotated gradients ``Z_a`` of the stream functions (class docstring).

        For the P1 curl formed from its factors on first access and cached:
        :meth:`component_products`, :meth:`vorticity_coefficients` and
        :meth:`rotated_gradient` use the factors, so the model never forms it.

        Returns
        -------
        (N, F, 3) float64
            ``Z[a, f]`` on face f (1 / length).

        Examples
        --------
        >>> import covder
        >>> P = covder.fluids.CurlProjection(covder.ScalarBasis(covder.shapes.icosphere(2), 10))
        >>> P.rotated_gradients.shape
        (10, 320, 3)
        """
        if self._rotated is None:
            vf = self.stream.vertex_functions
            Z = np.stack([self._zero_constants(J @ vf) for J in self._jgrad], axis=2)
            self._rotated = np.ascontiguousarray(Z.transpose(1, 0, 2))  # (N, F, 3)
        return self._rotated

    def component_products(self, W: NDArray[np.float64], c: int) -> NDArray[np.float64]:
        """``Σ_f W[i, f] (Z_b)_c(f)`` for face weights W and component c (the area is not included).

        For the P1 curl the sum runs through the factored ``Z = (J∇λ) V``:
        O(F n + V n N) instead of O(F n N).

        Parameters
        ----------
        W : (n, F) float64
            Face weights.
        c : int
            The ambient component, 0..2.

        Returns
        -------
        (n, N) float64

        Examples
        --------
        >>> import numpy as np
        >>> import covder
        >>> mesh = covder.shapes.icosphere(2)
        >>> P = covder.fluids.CurlProjection(covder.ScalarBasis(mesh, 10))
        >>> U = mesh.project_to_faces(np.cross(mesh.barycenters, [0.0, 0.0, 1.0]))
        >>> W = np.eye(320)[:2]
        >>> bool(np.allclose(P.component_products(W, 0), P.rotated_gradients[:, :2, 0].T))
        True
        """
        if self._jgrad is not None:
            return self.vertex_products(self.vertex_weights(W, c))
        return W @ self.rotated_gradients[:, :, c].T

    def vertex_weights(self, W: NDArray[np.float64], c: int) -> NDArray[np.float64]:
        """P1 curl: ``Y = (J∇λ)_cᵀ Wᵀ`` (V, n), the first factor of
        :meth:`component_products` (``component_products(W, c) = vertex_products(Y)``).

        Linear in W: callers with many face weights sum or stack these (V, n) blocks and
        call :meth:`vertex_products` once, reading the (V, N) stream factors once.

        Parameters
        ----------
        W : (n, F) float64
            Face weights.
        c : int
            The ambient component, 0..2.

        Returns
        -------
        (V, n) float64
            The vertex weights Y.

        Raises
        ------
        ValueError
            Unless :attr:`curl` is ``"p1"``.

        Examples
        --------
        >>> import numpy as np
        >>> import covder
        >>> mesh = covder.shapes.jittered_sphere(2, seed=1)  # irregular: a P1 basis
        >>> P = covder.fluids.CurlProjection(covder.ScalarBasis(mesh, 10))
        >>> W = np.eye(320)[:2]
        >>> bool(np.allclose(P.vertex_products(P.vertex_weights(W, 1)),
        ...                  P.component_products(W, 1)))
        True
        """
        if self._jgrad is None:
            raise ValueError(f"vertex_weights needs the P1 curl; this one is {self.curl!r}")
        return self._jgrad[c].T @ W.T

    def frame_vertex_operator(self, frames: NDArray[np.float64],
                              weights: NDArray[np.float64] | None = None) -> sp.csr_matrix:
        """P1 curl: the sparse K with ``K @ X.T = Σ_c vertex_weights(w Ψ^(c), c)`` for fields
        in face frames.

        ``X = P.reshape(n, 2F)`` holds the fields' frame coefficients ``P[i, f, a] =
        ⟨Ψ_i(f), e_a(f)⟩`` and ``Ψ^(c)[i, f] = Σ_a P[i, f, a] e_a(f)_c`` are their
        ambient components: ``K[v, 2f + a] = w_f Σ_c e_a(f)_c (J∇λ_v)_c(f)``, so the
        vertex weights of frame-stored fields need neither their ambient components
        nor one product a component (the frames and weights folded in once).

        Parameters
        ----------
        frames : (F, 2, 3) float64
            The face frames ``e_a(f)`` of the coefficients
            (:attr:`covder.VectorBasis.face_frames`).
        weights : (F,) float64, optional
            Face weights w (the face areas for the products of the fluid model);
            default 1.

        Returns
        -------
        (V, 2F) scipy.sparse.csr_matrix
            At most three vertices a column (those of the face).

        Raises
        ------
        ValueError
            Unless :attr:`curl` is ``"p1"``, or for frames of another shape.

        Examples
        --------
        >>> import numpy as np
        >>> import covder
        >>> mesh = covder.shapes.jittered_sphere(2, seed=1)  # irregular: a P1 basis
        >>> P = covder.fluids.CurlProjection(covder.ScalarBasis(mesh, 10))
        >>> basis = covder.VectorBasis(mesh, 4, n_scalar=None, ambient_budget=0)
        >>> a = mesh.face_areas
        >>> K = P.frame_vertex_operator(basis.face_frames, a)
        >>> Y = K @ basis.frame_fields.reshape(4, -1).T
        >>> ref = sum(P.vertex_weights(basis.component(c) * a, c) for c in range(3))
        >>> bool(np.allclose(Y, ref))
        True
        """
        if self._jgrad is None:
            raise ValueError(f"frame_vertex_operator needs the P1 curl; this one is "
                             f"{self.curl!r}")
        F = self.mesh.n_faces
        E = np.asarray(frames, dtype=np.float64)
        if E.shape != (F, 2, 3):
            raise ValueError(f"frames must have shape ({F}, 2, 3); got {E.shape}")
        w = np.ones(F) if weights is None else np.asarray(weights, dtype=np.float64)
        K = [sum(sp.diags(w * E[:, a, c]) @ self._jgrad[c] for c in range(3))
             for a in range(2)]  # (F, V) each: frame coordinate a of w J∇λ
        interleave = np.arange(2 * F).reshape(2, F).T.ravel()  # row 2f + a <- a F + f
        return sp.vstack(K).tocsr()[interleave].T.tocsr()

    def vertex_products(self, Y: NDArray[np.float64]) -> NDArray[np.float64]:
        """P1 curl: ``(Xv L⁻ᵀ)ᵀ Y`` transposed, the second factor of :meth:`component_products`.

        Parameters
        ----------
        Y : (V, n) float64
            Vertex weights (:meth:`vertex_weights`; stacked blocks of them).

        Returns
        -------
        (n, N) float64
            The products with the N stream functions, the constants' columns zero.

        Raises
        ------
        ValueError
            Unless :attr:`curl` is ``"p1"``.

        Examples
        --------
        >>> import numpy as np
        >>> import covder
        >>> mesh = covder.shapes.jittered_sphere(2, seed=1)  # irregular: a P1 basis
        >>> P = covder.fluids.CurlProjection(covder.ScalarBasis(mesh, 10))
        >>> P.vertex_products(np.zeros((mesh.n_vertices, 2))).shape
        (2, 10)
        """
        if self._jgrad is None:
            raise ValueError(f"vertex_products needs the P1 curl; this one is {self.curl!r}")
        Xv, L = self._stream_factors  # (Wᵀ J_c Xv L⁻ᵀ) = (L⁻¹ Xvᵀ J_cᵀ Wᵀ)ᵀ
        Y = sla.solve_triangular(L, Xv.T @ Y, lower=True)
        return self._zero_constants(np.ascontiguousarray(Y.T))

    def _zero_constants(self, X: NDArray) -> NDArray:
        """X (.., N) with the constants' columns zeroed (in place)."""
        X[..., :self._skip] = 0.0
        return X

    @staticmethod
    def _flat(X: NDArray) -> NDArray:
        return X.reshape(X.shape[0], -1)

    def _poisson_matrix(self) -> NDArray[np.float64]:
        """(N, N) Galerkin S with ``s = S ω`` solving ``K s = -ω`` (the constants skipped)."""
        N = self.stream.size
        k = self._skip
        S = np.zeros((N, N))
        if N > k:
            S[k:, k:] = -np.linalg.inv(self.stiffness[k:, k:])
        return S

    @property
    def poisson_matrix(self) -> NDArray[np.float64]:
        """S: the stream-function coefficients ``s = S ω`` of ``Δs = -ω``.

        Returns
        -------
        (N, N) float64
            Zero on the constants; units length².

        Examples
        --------
        >>> import numpy as np
        >>> import covder
        >>> mesh = covder.shapes.icosphere(2)
        >>> P = covder.fluids.CurlProjection(covder.ScalarBasis(mesh, 10))
        >>> U = mesh.project_to_faces(np.cross(mesh.barycenters, [0.0, 0.0, 1.0]))
        >>> S = P.poisson_matrix
        >>> S.shape, bool(np.allclose(S[0], 0.0))
        ((10, 10), True)
        """
        return self._solver

    def vorticity_coefficients(self, X: NDArray[np.float64]) -> NDArray[np.float64]:
        """Scalar-basis coefficients of ``curl X``: ``ω_a = -∫⟨X, J∇̃φ_a⟩`` (weak).

        Only X's tangent part counts. ``ω_0 = 0``.

        Parameters
        ----------
        X : (F, 3) float64
            A face field.

        Returns
        -------
        (N,) float64
            Units ``|X|`` · length (coefficients of a 1 / length function, L²-normalised).

        Examples
        --------
        The rotation U = x × e_z turns clockwise seen from +z: vorticity −2z, in the
        ℓ = 1 functions only:

        >>> import numpy as np
        >>> import covder
        >>> mesh = covder.shapes.icosphere(2)
        >>> P = covder.fluids.CurlProjection(covder.ScalarBasis(mesh, 10))
        >>> U = mesh.project_to_faces(np.cross(mesh.barycenters, [0.0, 0.0, 1.0]))
        >>> w = P.vorticity_coefficients(U)
        >>> w.shape, bool(np.allclose(w[4:], 0.0, atol=1e-12)), bool(abs(w[0]) < 1e-12)
        ((10,), True, True)
        """
        a = self.mesh.face_areas
        if self._jgrad is not None:
            aX = a[:, None] * X
            return -sum(self.component_products(aX[None, :, c], c)[0] for c in range(3))
        return -np.einsum("afc,fc->a", self.rotated_gradients, a[:, None] * X)

    def vorticity(self, X: NDArray[np.float64]) -> NDArray[np.float64]:
        """The vorticity function ``Σ ω_a φ_a`` of a face field (φ_a the stream functions).

        Parameters
        ----------
        X : (F, 3) float64
            A face field.

        Returns
        -------
        (F,) float64
            1 / time for a velocity field.

        Examples
        --------
        >>> import numpy as np
        >>> import covder
        >>> mesh = covder.shapes.icosphere(2)
        >>> P = covder.fluids.CurlProjection(covder.ScalarBasis(mesh, 10))
        >>> U = mesh.project_to_faces(np.cross(mesh.barycenters, [0.0, 0.0, 1.0]))
        >>> w = P.vorticity(U)
        >>> z = mesh.barycenters[:, 2]
        >>> bool(np.linalg.norm(w + 2 * z) < 0.05 * np.linalg.norm(2 * z))
        True
        """
        return self.stream.function(self.vorticity_coefficients(X))

    def stream_coefficients(self, omega: NDArray[np.float64]) -> NDArray[np.float64]:
        """Coefficients of s with ``Δs = -ω`` from vorticity coefficients ω.

        Parameters
        ----------
        omega : (N,) float64
            Vorticity coefficients.

        Returns
        -------
        (N,) float64
            ``poisson_matrix @ omega``.

        Examples
        --------
        >>> import numpy as np
        >>> import covder
        >>> mesh = covder.shapes.icosphere(2)
        >>> P = covder.fluids.CurlProjection(covder.ScalarBasis(mesh, 10))
        >>> U = mesh.project_to_faces(np.cross(mesh.barycenters, [0.0, 0.0, 1.0]))
        >>> s = P.stream_coefficients(P.vorticity_coefficients(U))
        >>> bool(np.allclose(P.rotated_gradient(s), P.project(U)))
        True
        """
        return self._solver @ omega

    def rotated_gradient(self, s: NDArray[np.float64]) -> NDArray[np.float64]:
        """``J ∇̃ s`` of a scalar-basis function with coefficients s.

        Parameters
        ----------
        s : (N,) float64
            Coefficients.

        Returns
        -------
        (F, 3) float64
            Tangent, divergence-free.

        Examples
        --------
        >>> import numpy as np
        >>> import covder
        >>> mesh = covder.shapes.icosphere(2)
        >>> P = covder.fluids.CurlProjection(covder.ScalarBasis(mesh, 10))
        >>> U = mesh.project_to_faces(np.cross(mesh.barycenters, [0.0, 0.0, 1.0]))
        >>> P.rotated_gradient(np.eye(10)[1]).shape
        (320, 3)
        """
        if self._jgrad is not None:
            s = np.array(s, dtype=np.float64)
            s[:self._skip] = 0.0
            vs = self.stream.vertex_function(s)
            return np.stack([J @ vs for J in self._jgrad], axis=1)
        return np.einsum("a,afc->fc", s, self.rotated_gradients)

    def project(self, X: NDArray[np.float64]) -> NDArray[np.float64]:
        """``P_curl X = J ∇̃ s``, ``Δs = -curl X``.

        Parameters
        ----------
        X : (F, 3) float64
            A face field.

        Returns
        -------
        (F, 3) float64
            Its divergence-free part in ``span{Z_a}``.

        Examples
        --------
        A rotation is divergence-free and kept; a gradient is removed:

        >>> import numpy as np
        >>> import covder
        >>> mesh = covder.shapes.icosphere(2)
        >>> P = covder.fluids.CurlProjection(covder.ScalarBasis(mesh, 10))
        >>> U = mesh.project_to_faces(np.cross(mesh.barycenters, [0.0, 0.0, 1.0]))
        >>> bool(np.linalg.norm(P.project(U) - U) < 0.01 * np.linalg.norm(U))
        True
        >>> grad_z = mesh.project_to_faces(np.tile([0.0, 0.0, 1.0], (320, 1)))
        >>> bool(np.linalg.norm(P.project(grad_z)) < 1e-12)
        True
        """
        return self.rotated_gradient(self.stream_coefficients(self.vorticity_coefficients(X)))
