"""Reduced eigenbases (Section 5.1): scalar face functions and tangent face fields.

* :class:`ScalarBasis` — the first N_f eigenfunctions of the 2-form Hodge Laplacian,
  as face functions, orthonormal in the area-weighted inner product
  ``⟨f, g⟩ = Σ_f area_f f_f g_f``. Function 0 is the constant.
* :class:`VectorBasis` — the first N_D eigen 1-forms of the 1-form Hodge Laplacian,
  turned into face vector fields by the Whitney sharp at barycenters (Fisher et
  al. 2007, eq. 4) and re-orthonormalised so that ``∫⟨Ψ_i, Ψ_j⟩ = δ_ij`` exactly.

How the 1-form spectrum is computed
-----------------------------------
On a closed surface the 1-form Hodge Laplacian splits (Hodge decomposition) into
exact forms ``d0 φ / √λ`` (``Δ0 φ = λ φ``), co-exact forms ``⋆1⁻¹ d1ᵀ f / √λ``
(``Δ2 f = λ f``) with the same eigenvalues, and 2g harmonic forms (λ = 0). We solve
the two smaller scalar problems (vertices, faces) instead of the 1-form problem on
edges, merge the spectra by eigenvalue and take the first N_D. This is exact in
exact arithmetic — the same eigenpairs as the 1-form solve — and measured 4–5×
faster (benchmarks in ``make bench``).

Determinism
-----------
Eigenpairs are ordered by eigenvalue (ties: exact before co-exact before harmonic).
Within a cluster of (numerically) equal eigenvalues — the sphere's clusters are exact
multiplicities forced by the icosahedral symmetry — the solver's arbitrary rotation
is replaced by a canonical basis: the cluster's projector applied to a fixed family
of smooth probe functions of position, orthonormalised in order. Finally each vector
gets the sign that makes its inner product with a fixed smooth probe positive
(falling back to the sign of its largest-magnitude entry). Because the probes are
smooth functions of position, the same rule picks matching functions across
refinement levels.
"""

from __future__ import annotations

import logging
import os
import time

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numpy.typing import NDArray
from threadpoolctl import threadpool_limits

from . import dec
from .mesh import Mesh

#: default N_f of the reduced directional derivative (see covder.operators)
DEFAULT_N_SCALAR = 100

__all__ = ["ScalarBasis", "VectorBasis", "smallest_eigenpairs", "KIND_NAMES"]

log = logging.getLogger(__name__)

EXACT, COEXACT, HARMONIC = 0, 1, 2
KIND_NAMES = {EXACT: "exact", COEXACT: "co-exact", HARMONIC: "harmonic"}
#: relative gap below which eigenvalues are treated as one cluster
CLUSTER_RTOL = 1e-6


# --------------------------------------------------------------------------- probes
def _scalar_probes(points: NDArray[np.float64], count: int) -> NDArray[np.float64]:
    """(n, count) smooth, generic functions of position (fixed seed)."""
    rng = np.random.default_rng(20150101)
    scale = np.linalg.norm(points - points.mean(0), axis=1).max()
    x = (points - points.mean(0)) / scale
    out = np.empty((points.shape[0], count))
    for j in range(count):
        w = rng.normal(size=(3, 3)) * 1.5
        ph = rng.uniform(0, 2 * np.pi, size=3)
        out[:, j] = np.prod(np.cos(x @ w + ph), axis=1) + 0.3 * np.sin(x @ w[:, 0] + ph[0])
    return out


# --------------------------------------------------------------------------- solver
def smallest_eigenpairs(
    K: sp.spmatrix,
    M: sp.spmatrix,
    k: int,
    *,
    scale: float,
    points: NDArray[np.float64] | None = None,
    tol: float = 1e-10,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The ``k`` smallest eigenpairs of the symmetric pencil ``K x = λ M x`` (K PSD, M
    SPD diagonal), M-orthonormal, ordered, canonicalised in clusters and
    sign-fixed (see the module docstring).

    ``scale`` is a typical eigenvalue magnitude (e.g. 1 / area) that fixes the
    shift ``σ = -0.01 scale`` of shift-invert mode. ``points`` (n, 3) are the
    positions of the unknowns (vertices or barycenters), on which the smooth probe
    functions used for canonicalisation and signs are evaluated.
    """
    # ARPACK's many small BLAS-2 calls run several times slower with threaded
    # OpenBLAS than single-threaded (measured here: VectorBasis(300) at 20,480 faces
    # 55 s with 2 BLAS threads, 21 s with 1, on a loaded 2-core machine)
    with threadpool_limits(1, user_api="blas"):
        return _smallest_eigenpairs(K, M, k, scale, points, tol)


def _smallest_eigenpairs(K, M, k, scale, points, tol):
    n = K.shape[0]
    k = int(k)
    Md = M.diagonal()
    if k >= n - 1 or n <= 400:
        # small problems: dense solve
        w, X = sla.eigh(K.toarray(), np.diag(Md))
        keep = w <= w[k - 1] + 10 * CLUSTER_RTOL * max(abs(w[k - 1]), 1e-300)
        w, X = w[keep], X[:, keep]
    else:
        w, X = _shift_invert_complete(K, M, k, -0.01 * scale, tol)
    order = np.argsort(w, kind="stable")
    w, X = w[order], X[:, order]
    if points is None:
        points = np.zeros((n, 3))
        points[:, 0] = np.arange(n) / n
    # canonicalise on everything found (clusters straddling the cut are complete)
    X = _canonicalise(w, X, Md, points)
    return w[:k], X[:, :k]


def _splu_symmetric(A: sp.spmatrix):
    # symmetric mode with diagonal pivots only: for a symmetric matrix this is an
    # LDLᵀ factorisation in disguise (much faster than partial pivoting, and the
    # signs of U's diagonal give the inertia)
    return spla.splu(sp.csc_matrix(A), permc_spec="COLAMD", diag_pivot_thresh=0.0,
                     options={"SymmetricMode": True})


def count_eigenvalues_below(K: sp.spmatrix, M: sp.spmatrix, c: float) -> int | None:
    """Number of eigenvalues of ``K x = λ M x`` below ``c`` by Sylvester's law of
    inertia (negative pivots of ``K - c M``); None if the factorisation pivoted off
    the diagonal, which would void the count."""
    lu = _splu_symmetric(K - c * M)
    if not np.array_equal(lu.perm_r, lu.perm_c):
        return None
    return int(np.count_nonzero(lu.U.diagonal() < 0))


def _shift_invert_complete(
    K: sp.spmatrix, M: sp.spmatrix, k: int, sigma: float, tol: float
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Shift-invert Lanczos for the k smallest eigenpairs, then a completeness check.

    Single-vector Krylov methods see only one direction of an exactly repeated
    eigenvalue (further copies appear through round-off, or not at all), and
    symmetric meshes such as the icosphere have exact multiplicities up to 5. So
    after the main solve, Sylvester's law of inertia counts the eigenvalues up to
    the cut (one extra factorisation). If some are missing, the operator is deflated
    against everything found, ``T_d = (I - Y Yᵀ) M^½ (K - σM)⁻¹ M^½ (I - Y Yᵀ)``, and
    its largest eigenvalues supply the missed pairs; repeat until the count agrees.
    Every eigenvalue ≤ the k-th is then present, with its whole cluster.
    """
    n = K.shape[0]
    lu = _splu_symmetric(K - sigma * M)
    opinv = spla.LinearOperator(K.shape, matvec=lu.solve, dtype=np.float64)
    rng = np.random.default_rng(7)
    # ncv = 1.5 k: ARPACK's restarts cost ~ n ncv², and 2k + 1 was 13 % slower for
    # ScalarBasis(200) at 81,920 faces (44.3 s vs 38.6 s CPU, measured)
    ncv = min(n, k + max(32, k // 2))
    w, X = spla.eigsh(K, k=k, M=M, sigma=sigma, which="LM", OPinv=opinv,
                      v0=rng.standard_normal(n), ncv=ncv, tol=tol)
    sq = np.sqrt(M.diagonal())
    for _ in range(32):
        cut = np.sort(w)[k - 1]
        above = cut + 10 * CLUSTER_RTOL * abs(cut)
        found = int(np.count_nonzero(w <= above))
        true = count_eigenvalues_below(K, M, above)
        if true is not None and true <= found:
            break
        missing = 8 if true is None else true - found
        Y = X * sq[:, None]  # orthonormal in the Euclidean inner product

        def deflated(y, Y=Y):
            y = y - Y @ (Y.T @ y)
            y = sq * lu.solve(sq * y)
            return y - Y @ (Y.T @ y)

        T = spla.LinearOperator((n, n), matvec=deflated, dtype=np.float64)
        nk = min(missing + 4, n - Y.shape[1] - 2)
        if nk < 1:
            break
        theta, Z = spla.eigsh(T, k=nk, which="LA", v0=rng.standard_normal(n), tol=tol,
                              ncv=min(n, 2 * nk + 16))
        lam = sigma + 1.0 / theta
        new = (theta > 0) & (lam <= above)
        log.info("eigensolve: %s eigenvalue(s) below %.6g missed by Lanczos, %d recovered",
                 missing, cut, int(new.sum()))
        if not new.any():
            if true is None:
                break
            raise RuntimeError(f"could not recover {missing} eigenvalue(s) below {cut:.6g}")
        Znew = Z[:, new]
        Znew -= Y @ (Y.T @ Znew)
        Znew, _ = np.linalg.qr(Znew)
        w = np.concatenate([w, lam[new]])
        X = np.hstack([X, Znew / sq[:, None]])
    else:
        raise RuntimeError("eigen completion did not converge in 32 rounds")
    # keep the first k and every eigenvalue tied with the k-th (whole clusters)
    order = np.argsort(w, kind="stable")
    w, X = w[order], X[:, order]
    cut = w[k - 1]
    keep = w <= cut + 10 * CLUSTER_RTOL * max(abs(cut), 1e-300)
    return w[keep], X[:, keep]


def _clusters(w: NDArray[np.float64]) -> list[tuple[int, int]]:
    """Index ranges [i, j) of eigenvalues equal within CLUSTER_RTOL of the spectrum's
    scale."""
    scale = max(np.abs(w).max(), 1e-300)
    out, i = [], 0
    for j in range(1, len(w) + 1):
        if j == len(w) or w[j] - w[j - 1] > CLUSTER_RTOL * max(abs(w[j]), 1e-3 * scale):
            out.append((i, j))
            i = j
    return out


def _canonicalise(
    w: NDArray[np.float64], X: NDArray[np.float64], Md: NDArray[np.float64],
    points: NDArray[np.float64],
) -> NDArray[np.float64]:
    X = X.copy()
    sign_probe = _scalar_probes(points, 1)[:, 0]
    for i, j in _clusters(w):
        if j - i > 1:
            Q = X[:, i:j]
            c = j - i
            P = _scalar_probes(points, c + 1)[:, 1:]
            # canonical basis of the cluster: its M-projector applied to the probes
            Y = Q @ (Q.T @ (Md[:, None] * P))
            G = Y.T @ (Md[:, None] * Y)
            try:
                L = np.linalg.cholesky(G)
                X[:, i:j] = sla.solve_triangular(L, Y.T, lower=True).T
            except np.linalg.LinAlgError:
                pass  # probes degenerate on this cluster: keep the solver's basis
        # sign rule
        for col in range(i, j):
            s = float(np.dot(Md * X[:, col], sign_probe))
            if abs(s) < 1e-8 * np.sqrt(np.dot(Md, sign_probe**2)):
                s = X[np.argmax(np.abs(X[:, col])), col]
            if s < 0:
                X[:, col] *= -1
    return X


# --------------------------------------------------------------------------- scalar
class ScalarBasis:
    """First ``size`` eigenfunctions of the 2-form Hodge Laplacian as face functions.

    Attributes
    ----------
    functions : (m, size) float64
        Column i is eigenfunction i; ``functionsᵀ diag(area) functions = I``.
    eigenvalues : (size,) float64
        Nondecreasing, eigenvalue 0 (the constant) first. Units 1 / length².
    """

    def __init__(
        self, mesh: Mesh, size: int, dual: str = "auto", *,
        _data: tuple[NDArray, NDArray] | None = None,
    ) -> None:
        if not isinstance(size, (int, np.integer)) or size < 1:
            raise ValueError(f"ScalarBasis size must be a positive integer; got {size!r}")
        if size > mesh.n_faces:
            raise ValueError(f"ScalarBasis size {size} exceeds the {mesh.n_faces} faces")
        self.mesh = mesh
        self.size = int(size)
        self.dual = dec.resolve_dual(mesh, dual)
        if _data is None:
            t = time.perf_counter()
            K, M = dec.laplacian2_pencil(mesh, self.dual)
            w, X = smallest_eigenpairs(K, M, self.size, scale=1.0 / mesh.total_area,
                                       points=mesh.barycenters)
            log.info("ScalarBasis(%d) on %d faces: %.2f s", size, mesh.n_faces,
                     time.perf_counter() - t)
        else:
            w, X = _data
        self.eigenvalues = np.asarray(w, dtype=np.float64)
        self.functions = np.asarray(X, dtype=np.float64)

    def coefficients(self, f: NDArray[np.float64]) -> NDArray[np.float64]:
        """Coefficients ``Φᵀ diag(area) f`` of face function(s) f: (m,) -> (size,),
        (m, c) -> (size, c)."""
        a = self.mesh.face_areas
        f = np.asarray(f, dtype=np.float64)
        return self.functions.T @ (a[:, None] * f if f.ndim == 2 else a * f)

    def function(self, c: NDArray[np.float64]) -> NDArray[np.float64]:
        """Face function(s) from coefficients: (size,) -> (m,), (size, c) -> (m, c)."""
        return self.functions @ c

    def project(self, f: NDArray[np.float64]) -> NDArray[np.float64]:
        """Area-orthogonal projection Π f onto the span; works column-wise on (m, c)."""
        return self.function(self.coefficients(f))

    def truncated(self, size: int) -> ScalarBasis:
        """The leading ``size`` functions (no recomputation)."""
        if size > self.size:
            raise ValueError(f"cannot truncate a {self.size}-function basis to {size}")
        return ScalarBasis(self.mesh, size, self.dual,
                           _data=(self.eigenvalues[:size], self.functions[:, :size]))

    def save(self, path: str | os.PathLike) -> None:
        from .io import save_npz

        save_npz(path, eigenvalues=self.eigenvalues, functions=self.functions,
                 dual=np.array(self.dual), n_faces=np.array(self.mesh.n_faces))

    @classmethod
    def load(cls, mesh: Mesh, path: str | os.PathLike) -> ScalarBasis:
        from .io import load_npz

        z = load_npz(path)
        if int(z["n_faces"]) != mesh.n_faces:
            raise ValueError(f"{path}: basis for {z['n_faces']} faces, mesh has {mesh.n_faces}")
        return cls(mesh, z["functions"].shape[1], str(z["dual"]),
                   _data=(z["eigenvalues"], z["functions"]))

    def __repr__(self) -> str:
        return f"ScalarBasis(size={self.size}, n_faces={self.mesh.n_faces}, dual={self.dual!r})"


# --------------------------------------------------------------------------- vector
class VectorBasis:
    """First ``size`` eigen 1-forms of the 1-form Hodge Laplacian as face fields.

    Parameters
    ----------
    mesh : Mesh (closed)
    size : int
        N_D, the number of fields.
    n_scalar : int or None
        Size N_f of the :class:`ScalarBasis` that the operator matrices (∇_U, ∇V,
        [U, ·]) use for the reduced directional derivative; None = full resolution.
    dual : "auto", "circumcentric" or "barycentric" (see :mod:`covder.dec`).
    scalar : ScalarBasis, optional
        A prebuilt scalar basis for the reduced operators (its size overrides
        ``n_scalar``). When it holds at least ``size // 2 + 13`` functions its 2-form
        eigenpairs are reused for the co-exact fields, halving the eigen work.

    Attributes
    ----------
    fields : (size, m, 3) float64
        Tangent face fields with ``Σ_f area_f ⟨Ψ_i, Ψ_j⟩ = δ_ij`` (to round-off).
    eigenvalues : (size,) float64
        The 1-form eigenvalues, nondecreasing (units 1 / length²).
    kinds : (size,) int
        0 exact (``d0 φ``), 1 co-exact (``⋆ d ⋆ f``), 2 harmonic.
    one_forms : (size, E) float64
        The 1-forms whose Whitney sharps are ``fields`` (L²-orthonormalised images).
    cholesky : (size, size) float64
        Lower-triangular L with ``eigenforms = one_formsᵀ Lᵀ``: the ⋆1-orthonormal
        eigen 1-forms are recovered as ``(L @ one_forms)`` row-wise.

    The Whitney images of ⋆1-orthonormal forms are not L²-orthonormal (the Gram
    diagonal is off by ~14 % / 3.5 % / 0.9 % at sphere levels 3 / 4 / 5), so they are
    re-orthonormalised by the Cholesky factor L of their Gram matrix (computed on
    the forms through the sparse ``Wᵀ A W``), which keeps every leading subset's
    span: field i is a combination of eigenfields 0..i.
    """

    def __init__(
        self,
        mesh: Mesh,
        size: int,
        n_scalar: int | None = DEFAULT_N_SCALAR,
        dual: str = "auto",
        *,
        scalar: ScalarBasis | None = None,
        _data: dict | None = None,
    ) -> None:
        if not isinstance(size, (int, np.integer)) or size < 1:
            raise ValueError(f"VectorBasis size must be a positive integer; got {size!r}")
        if not mesh.closed:
            raise ValueError("VectorBasis needs a closed mesh")
        self.mesh = mesh
        self.size = int(size)
        self.dual = dec.resolve_dual(mesh, dual)
        self.n_scalar = scalar.size if scalar is not None else n_scalar
        if self.n_scalar is not None and not (1 <= int(self.n_scalar) <= mesh.n_faces):
            raise ValueError(f"n_scalar must be in 1..{mesh.n_faces} or None; got {n_scalar}")
        self._scalar = scalar
        if _data is None:
            _data = self._compute()
        self.eigenvalues = _data["eigenvalues"]
        self.kinds = _data["kinds"].astype(np.int64)
        self.one_forms = _data["one_forms"]
        self.cholesky = _data["cholesky"]
        self.fields = _data["fields"] if "fields" in _data else _sharp_fields(mesh, self.one_forms)
        self._component_coeffs: NDArray | None = None

    # -- construction
    def _compute(self) -> dict:
        mesh = self.mesh
        t0 = time.perf_counter()
        nd = self.size
        g = mesh.genus
        scale = 1.0 / mesh.total_area
        extra = 12
        # a closed surface has V - 1 exact and F - 1 co-exact eigenforms (plus 2g)
        max0, max2 = mesh.n_vertices - 1, mesh.n_faces - 1
        if nd > max0 + max2 + 2 * g:
            raise ValueError(f"VectorBasis size {nd} exceeds the {max0 + max2 + 2 * g} "
                             f"non-zero-dimensional 1-form eigenspaces of this mesh")
        n0 = min(nd // 2 + extra, max0)
        n2 = min(nd // 2 + extra, max2)
        K0, M0 = dec.laplacian0_pencil(mesh, self.dual)
        K2, M2 = dec.laplacian2_pencil(mesh, self.dual)
        p0, p2 = mesh.vertices, mesh.barycenters
        sb = self._scalar
        while True:
            if sb is not None and sb.dual == self.dual and sb.size >= n2 + 1:
                # the co-exact forms come from the 2-form eigenfunctions the scalar
                # basis already holds: only the vertex problem is left to solve
                w0, X0 = smallest_eigenpairs(K0, M0, n0 + 1, scale=scale, points=p0)
                w2, X2 = sb.eigenvalues[: n2 + 1], sb.functions[:, : n2 + 1]
            else:
                (w0, X0), (w2, X2) = _solve_pair(
                    (K0, M0, n0 + 1, scale, p0), (K2, M2, n2 + 1, scale, p2)
                )
            w0, X0, w2, X2 = w0[1:], X0[:, 1:], w2[1:], X2[:, 1:]  # drop the constants
            lam = np.concatenate([np.zeros(2 * g), w0, w2])
            kinds = np.concatenate([np.full(2 * g, HARMONIC), np.full(w0.size, EXACT),
                                    np.full(w2.size, COEXACT)])
            order = np.lexsort((kinds, lam))[:nd]
            # each list must extend past the cut (or be complete), else an eigenvalue
            # below the cut could be missing from it
            cut = lam[order[-1]]
            grow0 = n0 < max0 and cut >= w0[-1]
            grow2 = n2 < max2 and cut >= w2[-1]
            if not (grow0 or grow2) and order.size == nd:
                break
            n0 = min(2 * n0, max0) if grow0 else n0
            n2 = min(2 * n2, max2) if grow2 else n2
        S1 = dec.star1(mesh, self.dual).diagonal()
        D0, D1 = dec.d0(mesh), dec.d1(mesh)
        forms = np.zeros((mesh.n_edges, nd))
        ex = order[kinds[order] == EXACT] - 2 * g
        co = order[kinds[order] == COEXACT] - 2 * g - w0.size
        cols_ex = np.flatnonzero(kinds[order] == EXACT)
        cols_co = np.flatnonzero(kinds[order] == COEXACT)
        forms[:, cols_ex] = (D0 @ X0[:, ex]) / np.sqrt(w0[ex])
        forms[:, cols_co] = ((D1.T @ X2[:, co]) / S1[:, None]) / np.sqrt(w2[co])
        cols_h = np.flatnonzero(kinds[order] == HARMONIC)
        if cols_h.size:
            forms[:, cols_h] = _harmonic_forms(mesh, self.dual, 2 * g)[:, : cols_h.size]
        t1 = time.perf_counter()
        W = dec.whitney_sharp(mesh)
        M3 = sp.diags(np.repeat(mesh.face_areas, 3))
        G = forms.T @ ((W.T @ (M3 @ W)) @ forms)  # Gram of the Whitney images
        L = np.linalg.cholesky(G)
        forms = sla.solve_triangular(L, forms.T, lower=True)  # (k, E), rows orthonormal
        fields = _sharp_fields(mesh, forms, W)
        log.info("VectorBasis(%d) on %d faces: eigen %.2f s, sharp %.2f s", nd, mesh.n_faces,
                 t1 - t0, time.perf_counter() - t1)
        return {"eigenvalues": lam[order], "kinds": kinds[order], "one_forms": forms,
                "cholesky": L, "fields": fields}

    # -- representation
    @property
    def scalar(self) -> ScalarBasis | None:
        """The ScalarBasis used for the reduced directional derivative (None = full)."""
        if self._scalar is None and self.n_scalar is not None:
            self._scalar = ScalarBasis(self.mesh, self.n_scalar, self.dual)
        return self._scalar

    def coefficients(self, V: NDArray[np.float64]) -> NDArray[np.float64]:
        """Coefficients ``a_i = ∫⟨V, Ψ_i⟩`` of an (m, 3) field (its L² projection)."""
        V = self.mesh.check_face_field(V, "V")
        return np.einsum("kfc,fc->k", self.fields, self.mesh.face_areas[:, None] * V)

    def field(self, a: NDArray[np.float64]) -> NDArray[np.float64]:
        """The field ``Σ a_i Ψ_i`` (m, 3) of a coefficient vector (size,)."""
        a = np.asarray(a, dtype=np.float64)
        if a.shape != (self.size,):
            raise ValueError(f"coefficients must have shape ({self.size},); got {a.shape}")
        return np.einsum("k,kfc->fc", a, self.fields)

    def project(self, V: NDArray[np.float64]) -> NDArray[np.float64]:
        """L² projection of a face field onto the span of the basis."""
        return self.field(self.coefficients(V))

    def gram(self) -> NDArray[np.float64]:
        """``∫⟨Ψ_i, Ψ_j⟩`` — the identity to round-off."""
        F = self.fields.reshape(self.size, -1)
        return (F * np.repeat(self.mesh.face_areas, 3)[None]) @ F.T

    def component_coefficients(self) -> NDArray[np.float64]:
        """(3, N_f, size): scalar-basis coefficients of each ambient component of each
        field, ``C[c, :, i] = Φᵀ diag(area) Ψ_i^(c)`` (cached; needs a scalar basis)."""
        if self._component_coeffs is None:
            sb = self.scalar
            if sb is None:
                raise ValueError("component coefficients need a scalar basis (n_scalar)")
            a = self.mesh.face_areas
            self._component_coeffs = np.stack(
                [sb.functions.T @ (a[:, None] * self.fields[:, :, c].T) for c in range(3)]
            )
        return self._component_coeffs

    def truncated(self, size: int) -> VectorBasis:
        """The leading ``size`` fields (no recomputation; spans are nested)."""
        if size > self.size:
            raise ValueError(f"cannot truncate a {self.size}-field basis to {size}")
        return VectorBasis(self.mesh, size, self.n_scalar, self.dual, scalar=self._scalar,
                           _data={"eigenvalues": self.eigenvalues[:size],
                                  "kinds": self.kinds[:size],
                                  "one_forms": self.one_forms[:size],
                                  "cholesky": self.cholesky[:size, :size],
                                  "fields": self.fields[:size],
                                  "n_scalar": -1 if self.n_scalar is None else self.n_scalar})

    # -- persistence
    def save(self, path: str | os.PathLike) -> None:
        from .io import save_npz

        # the fields are the (cheap) sharps of the forms: store the forms only
        save_npz(path, compress=False, eigenvalues=self.eigenvalues, kinds=self.kinds,
                 one_forms=self.one_forms, cholesky=self.cholesky, dual=np.array(self.dual),
                 n_scalar=np.array(-1 if self.n_scalar is None else self.n_scalar),
                 n_faces=np.array(self.mesh.n_faces))

    @classmethod
    def load(
        cls, mesh: Mesh, path: str | os.PathLike, scalar: ScalarBasis | None = None
    ) -> VectorBasis:
        """Load a saved basis for ``mesh``; ``scalar`` (optional) supplies the saved
        ScalarBasis so it is not recomputed."""
        from .io import load_npz

        z = load_npz(path)
        if int(z["n_faces"]) != mesh.n_faces:
            raise ValueError(f"{path}: basis for {z['n_faces']} faces, mesh has {mesh.n_faces}")
        ns = int(z["n_scalar"])
        if scalar is not None and ns > 0:
            if scalar.size < ns:
                raise ValueError(f"scalar basis has {scalar.size} functions; need {ns}")
            scalar = scalar.truncated(ns)
        return cls(mesh, z["one_forms"].shape[0], None if ns <= 0 else ns, str(z["dual"]),
                   scalar=scalar, _data=z)

    def __repr__(self) -> str:
        return (f"VectorBasis(size={self.size}, n_faces={self.mesh.n_faces}, "
                f"n_scalar={self.n_scalar}, dual={self.dual!r})")


#: below this many unknowns the two scalar eigenproblems run in this process
PARALLEL_MIN_SIZE = 20_000


def _eigen_job(args: tuple) -> tuple[NDArray, NDArray]:
    K, M, k, scale, points, cpu = args
    if cpu is not None:
        os.sched_setaffinity(0, {cpu})  # the two forked solves share no core
    return smallest_eigenpairs(K, M, k, scale=scale, points=points)


def _solve_pair(job0: tuple, job2: tuple) -> list[tuple[NDArray, NDArray]]:
    """Solve the vertex and face eigenproblems, in two forked processes (each pinned
    to one core) when two cores are available and the problems are large: the
    solves are dominated by sparse triangular solves and Lanczos vector updates,
    which gain more from running side by side than from threaded BLAS (measured at
    81,920 faces: 15.7 s + 21.8 s in series). ``COVDER_SERIAL=1`` disables it."""
    big = job0[0].shape[0] + job2[0].shape[0] >= PARALLEL_MIN_SIZE
    cpus = sorted(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else []
    if not big or len(cpus) < 2 or os.environ.get("COVDER_SERIAL"):
        return [_eigen_job((*job0, None)), _eigen_job((*job2, None))]
    import multiprocessing as mp
    from concurrent.futures import ProcessPoolExecutor

    # fork, not spawn: spawn re-runs an unguarded __main__ script (Snakemake scripts)
    with ProcessPoolExecutor(2, mp_context=mp.get_context("fork")) as ex:
        f2 = ex.submit(_eigen_job, (*job2, cpus[0]))
        f0 = ex.submit(_eigen_job, (*job0, cpus[1]))
        return [f0.result(), f2.result()]


def _sharp_fields(
    mesh: Mesh, forms: NDArray[np.float64], W: sp.csr_matrix | None = None
) -> NDArray[np.float64]:
    """(k, m, 3) Whitney sharps of the (k, E) 1-forms."""
    W = dec.whitney_sharp(mesh) if W is None else W
    return np.ascontiguousarray((W @ forms.T).T).reshape(forms.shape[0], mesh.n_faces, 3)


def _harmonic_forms(mesh: Mesh, dual: str, count: int) -> NDArray[np.float64]:
    """(E, count) ⋆1-orthonormal harmonic 1-forms: the kernel of the 1-form pencil."""
    K1, M1 = dec.laplacian1_pencil(mesh, dual)
    w, X = smallest_eigenpairs(K1, M1, count, scale=1.0 / mesh.total_area,
                               points=mesh.edge_midpoints)
    return X
