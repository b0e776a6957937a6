"""Smallest eigenpairs of the sparse symmetric pencils behind the reduced bases.

``K x = λ M x`` with K symmetric positive semidefinite (a DEC or cotan stiffness) and
M diagonal positive (a lumped mass). Every solver returns the same thing: all
eigenpairs up to the k-th (whole clusters), M-orthonormal, ordered, with degenerate
clusters canonicalised and signs fixed (see *Determinism* below).

Solvers
-------
``"lanczos"`` (the default, ``"auto"``)
    Spectrum slicing with a shifted block Lanczos method (Grimes, Lewis & Simon 1994;
    Campos & Roman 2012). The interval [σ₀, c) that holds the wanted eigenvalues is
    cut into slices; each slice is solved around its midpoint shift with the
    shift-inverted operator, whose factorisation ``K − cM = LDLᵀ`` also gives, by
    Sylvester's law of inertia, the exact number of eigenvalues below every slice
    boundary. A slice is finished when that many converged Ritz values lie in it,
    so completeness is part of the stopping rule, not a check afterwards. The
    Lanczos basis is kept semi-orthogonal by partial reorthogonalisation (Simon
    1984): a recurrence estimates the loss of orthogonality and the basis is
    reorthogonalised only when it reaches √ε. Factorisations use SuperLU in
    symmetric mode on a METIS nested-dissection ordering (pymetis), which has a
    third of the fill of SuperLU's own COLAMD ordering on these matrices. Slices are
    independent: on two or more cores they run side by side (see *Threads*).
``"arpack"``
    The textbook call, ``scipy.sparse.linalg.eigsh`` in shift-invert mode below the
    spectrum, followed by the inertia count and the recovery of copies of repeated
    eigenvalues that single-vector Lanczos misses. Kept as the baseline of
    ``make bench``.
``"dense"``
    LAPACK on the dense pencil; used automatically for small problems.

Threads
-------
Slices run side by side in ``COVDER_THREADS`` threads (default: the available
cores), each with single-threaded BLAS; SuperLU and BLAS release the GIL.

Determinism
-----------
Eigenpairs are ordered by eigenvalue. Within a cluster of (numerically) equal
eigenvalues — the icosphere's clusters are exact multiplicities forced by its
symmetry — the solver's arbitrary rotation is replaced by a canonical basis: the
cluster's projector applied to a fixed family of smooth probe functions of
position, orthonormalised in order. Each vector then gets the sign that makes its
inner product with a fixed smooth probe positive. Random start blocks are seeded
and BLAS runs single-threaded inside the solver, so reruns are bit-identical.
"""

from __future__ import annotations

import logging
import os
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numpy.typing import NDArray
from threadpoolctl import threadpool_limits

__all__ = [
    "SOLVERS",
    "smallest_eigenpairs",
    "smallest_eigenpairs_many",
    "count_eigenvalues_below",
    "EigenJob",
    "CLUSTER_RTOL",
]

log = logging.getLogger(__name__)

SOLVERS = ("auto", "lanczos", "arpack", "dense")
#: relative gap below which eigenvalues are treated as one cluster
CLUSTER_RTOL = 1e-6
#: problems with at most this many unknowns are solved densely
DENSE_MAX = 600
#: at most this many threads solve slices side by side
MAX_THREADS = 8
#: eigenvalues per spectrum slice (fewer, larger slices cost more orthogonalisation;
#: more, smaller ones more factorisations and many more Krylov vectors per
#: eigenvalue)
SLICE_SIZE = 250
#: the lowest slice is this many times as wide as the others (see _boundaries)
LOWEST_WEIGHT = 2.0
#: where in the lowest slice its shift lies: nothing below it needs resolving, so the
#: shift sits nearer the top (fewer Lanczos vectors than at the midpoint)
LOWEST_SHIFT = 0.6
#: at least this many slices over all the pencils solved together, so that two cores
#: share the work; a constant, not the core count, so the result does not depend on it
MIN_SLICES = 2
#: largest acceptable backward error of a solve with an LDLᵀ factor (else the shift moves)
FACTOR_BACKWARD_ERROR = 1e-12
#: default relative residual of a Ritz pair of the shifted operator: the block Lanczos
#: method converges fast at the end, so 1e-12 costs few vectors more than 1e-10 and
#: makes the eigenvectors of different runs (other k, other slices) agree to ~1e-13
TOL_LANCZOS = 1e-12
#: ARPACK's tolerance (the baseline, as it always ran)
TOL_ARPACK = 1e-10
#: relative step by which an unstable shift is moved (alternating sides, growing)
SHIFT_STEP = 1e-3
_EPS = np.finfo(np.float64).eps


@dataclass(frozen=True)
class EigenJob:
    """One pencil to solve: the k smallest eigenpairs of ``K x = λ M x``.

    ``scale`` is a typical eigenvalue magnitude (1 / area for the surface
    Laplacians): it sets the shift below the spectrum, σ₀ = −0.01 scale, and the
    first guess of the cut through Weyl's law N(λ) ≈ λ / (4π scale). ``points``
    (n, 3) are the positions of the unknowns (vertices or barycenters), on which the
    smooth probe functions for canonicalisation and signs are evaluated.
    """

    K: sp.spmatrix
    M: sp.spmatrix
    k: int
    scale: float
    points: NDArray[np.float64] | None = None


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


def _canonical_transform(w: NDArray[np.float64], C: NDArray[np.float64]
                         ) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """The (m, m) block-diagonal transform T, with sign flips, that makes ``X T``
    canonical, and the columns whose sign the probe leaves undecided.

    X (n, m) is M-orthonormal with eigenvalues w (ordered); ``C = Xᵀ M P`` (m, 1 + c)
    holds the inner products with the probes P, column 0 the sign probe. Within a
    cluster (i, j) the canonical basis is the cluster's M-projector applied to probes
    1 … c, orthonormalised: Q (Qᵀ M P) L⁻ᵀ = Q A L⁻ᵀ with L Lᵀ = Aᵀ A, so everything
    happens on the c × c coefficients and X itself is multiplied only once.
    """
    m = w.size
    T = np.eye(m)
    for i, j in _clusters(w):
        c = j - i
        if c > 1:
            A = C[i:j, 1:c + 1]
            try:
                for _ in range(2):  # twice: AᵀA is as ill-conditioned as the probes are
                    L = np.linalg.cholesky(A.T @ A)
                    A = sla.solve_triangular(L, A.T, lower=True).T
                T[i:j, i:j] = A
            except np.linalg.LinAlgError:
                pass  # probes degenerate on this cluster: keep the solver's basis
    s = C[:, 0] @ T
    weak = np.abs(s) < 1e-8 * np.sqrt(max(float(C[:, 0] @ C[:, 0]), 1e-300))
    T *= np.where(s < 0, -1.0, 1.0)
    return T, weak


def _fix_weak_signs(X: NDArray[np.float64], weak: NDArray[np.bool_]) -> None:
    """Columns the sign probe cannot decide: largest entry positive (in place)."""
    for col in np.flatnonzero(weak[:X.shape[1]]):
        if X[np.argmax(np.abs(X[:, col])), col] < 0:
            X[:, col] *= -1.0


def _probe_points(job: EigenJob) -> NDArray[np.float64]:
    if job.points is not None:
        return np.asarray(job.points, dtype=np.float64)
    n = job.K.shape[0]
    points = np.zeros((n, 3))
    points[:, 0] = np.arange(n) / n
    return points


def _probes_for(w: NDArray[np.float64], points: NDArray[np.float64]) -> NDArray[np.float64]:
    # probe j does not depend on how many are drawn: draw as many as the largest
    # cluster needs
    return _scalar_probes(points, 1 + max(j - i for i, j in _clusters(w)))


# --------------------------------------------------------------------------- public
def smallest_eigenpairs(
    K: sp.spmatrix,
    M: sp.spmatrix,
    k: int,
    *,
    scale: float,
    points: NDArray[np.float64] | None = None,
    tol: float | None = None,
    solver: str = "auto",
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The ``k`` smallest eigenpairs of the symmetric pencil ``K x = λ M x`` (K PSD, M
    SPD diagonal): eigenvalues (k,) nondecreasing and eigenvectors (n, k),
    ``Xᵀ M X = I``, clusters canonicalised and signs fixed (module docstring).

    ``scale`` is a typical eigenvalue magnitude (e.g. 1 / area); ``points`` (n, 3)
    the positions of the unknowns for the probes. ``tol`` bounds the relative
    residual of each eigenpair of the shift-inverted operator (None: TOL_LANCZOS for
    the default solver, TOL_ARPACK for ARPACK). ``solver`` is one of :data:`SOLVERS`.
    """
    return smallest_eigenpairs_many([EigenJob(K, M, k, scale, points)], tol=tol,
                                    solver=solver)[0]


def smallest_eigenpairs_many(
    jobs: list[EigenJob], *, tol: float | None = None, solver: str = "auto"
) -> list[tuple[NDArray[np.float64], NDArray[np.float64]]]:
    """:func:`smallest_eigenpairs` for several pencils at once, sharing one pool of
    worker processes (the vertex and face problems of a VectorBasis)."""
    if solver not in SOLVERS:
        raise ValueError(f"solver must be one of {SOLVERS}; got {solver!r}")
    for job in jobs:
        _check_job(job)
    # ARPACK's and SuperLU's many small BLAS-2 calls run several times slower with
    # threaded OpenBLAS on two cores; single-threaded BLAS also makes reruns
    # bit-identical whatever the machine's core count
    with threadpool_limits(1, user_api="blas"):
        return _solve_jobs(jobs, tol, solver)


def count_eigenvalues_below(K: sp.spmatrix, M: sp.spmatrix, c: float) -> int | None:
    """Number of eigenvalues of ``K x = λ M x`` below ``c`` by Sylvester's law of
    inertia (negative pivots of an LDLᵀ factorisation of ``K - c M``); None if the
    factorisation pivoted off the diagonal, which would void the count."""
    lu = _splu_symmetric(K - c * M)
    if not np.array_equal(lu.perm_r, lu.perm_c):
        return None
    return int(np.count_nonzero(lu.U.diagonal() < 0))


# --------------------------------------------------------------------------- driver
def _check_job(job: EigenJob) -> None:
    n = job.K.shape[0]
    if job.K.shape != (n, n) or job.M.shape != (n, n):
        raise ValueError(f"K and M must be square of the same size; got {job.K.shape}, "
                         f"{job.M.shape}")
    if not (1 <= int(job.k) <= n):
        raise ValueError(f"k must be in 1..{n}; got {job.k}")
    Md = job.M.diagonal()
    if (abs(job.M - sp.diags(Md))).sum() != 0:
        raise ValueError("M must be diagonal")
    if not np.all(Md > 0):
        raise ValueError(f"M must be positive; {int(np.sum(Md <= 0))} diagonal entries "
                         f"are not")


def _finish(job: EigenJob, w: NDArray, X: NDArray) -> tuple[NDArray, NDArray]:
    order = np.argsort(w, kind="stable")
    w, X = w[order], X[:, order]
    # canonicalise on everything found (clusters straddling the cut are complete)
    Md = job.M.diagonal()
    P = _probes_for(w, _probe_points(job))
    T, weak = _canonical_transform(w, X.T @ (Md[:, None] * P))
    k = int(job.k)
    X = X @ T[:, :k]
    _fix_weak_signs(X, weak)
    return w[:k], X


def _solve_jobs(jobs: list[EigenJob], tol: float, solver: str) -> list[tuple[NDArray, NDArray]]:
    results: list = [None] * len(jobs)
    sliced = []
    for i, job in enumerate(jobs):
        n, k = job.K.shape[0], int(job.k)
        use = solver
        if solver == "auto":
            use = "dense" if (n <= DENSE_MAX or k >= n - 1) else "lanczos"
        if use == "dense" or k >= n - 1:
            results[i] = _finish(job, *_dense(job))
        elif use == "arpack":
            results[i] = _finish(job, *_arpack(job, TOL_ARPACK if tol is None else tol))
        else:
            sliced.append(i)
    if sliced:
        tol = TOL_LANCZOS if tol is None else tol
        for i, r in zip(sliced, _sliced([jobs[i] for i in sliced], tol), strict=True):
            results[i] = r
    return results


def _dense(job: EigenJob) -> tuple[NDArray, NDArray]:
    k = int(job.k)
    w, X = sla.eigh(job.K.toarray(), np.diag(job.M.diagonal()))
    keep = w <= w[k - 1] + 10 * CLUSTER_RTOL * max(abs(w[k - 1]), 1e-300)
    return w[keep], X[:, keep]


# --------------------------------------------------------------------------- ARPACK
def _splu_symmetric(A: sp.spmatrix):
    # symmetric mode with diagonal pivots only: for a symmetric matrix this is an
    # LDLᵀ factorisation in disguise, and the signs of U's diagonal give the inertia
    return spla.splu(sp.csc_matrix(A), permc_spec="COLAMD", diag_pivot_thresh=0.0,
                     options={"SymmetricMode": True})


def _arpack(job: EigenJob, tol: float) -> tuple[NDArray, NDArray]:
    """Shift-invert Lanczos (ARPACK) for the k smallest eigenpairs, then a
    completeness check.

    Single-vector Krylov methods see only one direction of an exactly repeated
    eigenvalue (further copies appear through round-off, or not at all), and
    symmetric meshes such as the icosphere have exact multiplicities up to 5. So
    after the main solve, Sylvester's law of inertia counts the eigenvalues up to
    the cut (one extra factorisation). If some are missing, the operator is deflated
    against everything found, ``T_d = (I - Y Yᵀ) M^½ (K - σM)⁻¹ M^½ (I - Y Yᵀ)``, and
    its largest eigenvalues supply the missed pairs; repeat until the count agrees.
    """
    K, M, k = job.K, job.M, int(job.k)
    sigma = -0.01 * job.scale
    n = K.shape[0]
    lu = _splu_symmetric(K - sigma * M)
    opinv = spla.LinearOperator(K.shape, matvec=lu.solve, dtype=np.float64)
    rng = np.random.default_rng(7)
    # ncv = 1.5 k: ARPACK's restarts cost ~ n ncv², and 2k + 1 was slower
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
    order = np.argsort(w, kind="stable")
    w, X = w[order], X[:, order]
    cut = w[k - 1]
    keep = w <= cut + 10 * CLUSTER_RTOL * max(abs(cut), 1e-300)
    return w[keep], X[:, keep]


# --------------------------------------------------------------------------- slicing
def _nd_ordering(K: sp.spmatrix) -> NDArray[np.int64]:
    """A fill-reducing nested-dissection ordering of K's graph (METIS)."""
    import pymetis

    G = sp.csr_matrix(K, copy=True)
    G.setdiag(0)
    G.eliminate_zeros()
    adjacency = pymetis.CSRAdjacency(G.indptr, G.indices)
    perm, _ = pymetis.nested_dissection(adjacency)
    return np.asarray(perm, dtype=np.int64)


class _Pencil:
    """K, M and a fill-reducing ordering, shared by every factorisation."""

    def __init__(self, job: EigenJob, perm: NDArray[np.int64] | None = None) -> None:
        # a copy in canonical form: the ordering must not depend on the order of the
        # caller's column indices, and the caller's matrix is left untouched
        self.K = sp.csr_matrix(job.K, copy=True)
        self.K.sum_duplicates()
        self.K.sort_indices()
        self.Md = np.asarray(job.M.diagonal(), dtype=np.float64)
        self.sq = np.sqrt(self.Md)
        self.n = self.K.shape[0]
        self.k = int(job.k)
        self.scale = float(job.scale)
        self.perm = _nd_ordering(self.K) if perm is None else perm
        self.iperm = np.empty_like(self.perm)
        self.iperm[self.perm] = np.arange(self.n)
        self.Kp = self.K[self.perm][:, self.perm].tocsc()
        self.Mp = self.Md[self.perm]
        self.sqp = self.sq[self.perm]
        # constants in the kernel (a closed surface's Laplacians, Neumann conditions):
        # the lowest slice takes the constant as known instead of resolving it to the
        # solver's tolerance, which the Lanczos process reaches last for the vector
        # farthest from its shift
        rowsum = np.abs(self.K @ np.ones(self.n)).max()
        self.constant_kernel = bool(rowsum <= 1e-12 * abs(self.K).sum(axis=1).max())

    def factor(self, c: float) -> _Factor:
        return _Factor(self, c)

    def count_below(self, c: float) -> tuple[float, int]:
        """(c', ν(c')): the number of eigenvalues below c' (Sylvester's law of
        inertia), c' the shift actually factorised — c, unless the factorisation near
        c was unstable and the shift had to move (:class:`_Factor`). A slice boundary
        must be c', not c: the count belongs to it."""
        f = self.factor(c)
        return f.c, f.neg


class _Factor:
    """LDLᵀ of ``K − cM`` (SuperLU, symmetric mode, no off-diagonal pivots) in the
    pencil's ordering: solves and the inertia ν(c) = #{λ < c}."""

    def __init__(self, pencil: _Pencil, c: float) -> None:
        self.p = pencil
        span = max(abs(c), pencil.scale)
        for attempt in range(6):
            A = pencil.Kp - sp.diags(c * pencil.Mp, format="csc")
            lu = spla.splu(A, permc_spec="NATURAL", diag_pivot_thresh=0.0,
                           options={"SymmetricMode": True})
            if self._stable(A, lu, attempt):
                break
            c = c + SHIFT_STEP * span * (attempt + 1) * (-1) ** attempt
        else:
            raise RuntimeError(f"could not factorise K - cM near c = {c:.6g}")
        self.c = c
        self.lu = lu

    @property
    def neg(self) -> int:
        """ν(c), the number of negative pivots (forming U's diagonal copies U, so only
        the factorisations that count pay for it)."""
        return int(np.count_nonzero(self.lu.U.diagonal() < 0))

    @staticmethod
    def _stable(A: sp.csc_matrix, lu, attempt: int) -> bool:
        """Whether the factorisation can be used: diagonal pivots only, and the
        backward error of one solve at most FACTOR_BACKWARD_ERROR. Without pivoting,
        LDLᵀ of an indefinite matrix loses accuracy when a pivot is tiny (the shift
        near an eigenvalue of a leading block; measured on a raw scan: 3e-11 against
        1e-13 at nearby shifts), and the shift is then moved a little."""
        if not np.array_equal(lu.perm_r, np.arange(A.shape[0])):
            return False
        b = np.random.default_rng(attempt).standard_normal(A.shape[0])
        x = lu.solve(b)
        norm_a = abs(A).sum(axis=1).max()
        eta = np.abs(A @ x - b).max() / (norm_a * np.abs(x).max() + np.abs(b).max())
        return bool(eta <= FACTOR_BACKWARD_ERROR)

    def apply(self, Y: NDArray[np.float64]) -> NDArray[np.float64]:
        """``T Y = D (K − cM)⁻¹ D Y`` with D = M^½, in the pencil's ordering."""
        sq = self.p.sqp[:, None]
        X = self.lu.solve(np.asfortranarray(sq * Y))
        X *= sq
        return X


def _threads() -> int:
    """Threads for the slices: ``COVDER_THREADS`` if set (the workflow sets it to the
    rule's ``threads``), else the cores this process may run on."""
    cpus = os.sched_getaffinity(0) if hasattr(os, "sched_getaffinity") else range(
        os.cpu_count() or 1)
    env = os.environ.get("COVDER_THREADS", "").strip()
    if env:
        try:
            return max(1, min(int(env), MAX_THREADS))
        except ValueError:
            raise ValueError(f"COVDER_THREADS must be a positive integer; got {env!r}"
                             ) from None
    return max(1, min(len(cpus), MAX_THREADS))


def _sliced(jobs: list[EigenJob], tol: float) -> list[tuple[NDArray, NDArray]]:
    t0 = time.perf_counter()
    nthreads = _threads()
    with ThreadPoolExecutor(nthreads) as pool:
        pencils = list(pool.map(_Pencil, jobs))
        plans = _plan_slices(pencils, pool)
        t1 = time.perf_counter()
        tasks = [(j, s, b[s], b[s + 1], c[s]) for j, (b, c) in enumerate(plans)
                 for s in range(len(c))]
        # largest slices first, so that the threads finish together; each slice is
        # solved in one thread with single-threaded BLAS, so the result does not
        # depend on the number of threads
        order = sorted(range(len(tasks)), key=lambda i: (-tasks[i][4], i))
        futures = {i: pool.submit(_slice_task, pencils[tasks[i][0]], *tasks[i][2:4],
                                  tasks[i][4], tasks[i][1], tol) for i in order}
        done = [futures[i].result() for i in range(len(tasks))]
        t2 = time.perf_counter()
        out = []
        for jid, (job, p) in enumerate(zip(jobs, pencils, strict=True)):
            parts = [done[i] for i, t in enumerate(tasks) if t[0] == jid]
            out.append(_rayleigh_ritz(job, p, [r[1] for r in parts], pool))
            log.info("eigensolve: %d eigenpairs of a %d-unknown pencil in %d slice(s)",
                     sum(r[0].size for r in parts), p.n, len(parts))
    log.info("eigensolve: plan %.2f s, slices %.2f s, Rayleigh-Ritz %.2f s (%d threads)",
             t1 - t0, t2 - t1, time.perf_counter() - t2, nthreads)
    return out


def _plan_slices(pencils: list[_Pencil], pool: ThreadPoolExecutor
                 ) -> list[tuple[list[float], list[int]]]:
    """Per pencil, slice boundaries σ₀ < b₁ < … < b_S = cut and the exact number of
    eigenvalues in each slice (Sylvester's inertia at every boundary); the cut has
    at least k eigenvalues below it. The first guess of the cut and of the
    boundaries comes from Weyl's law, N(λ) ≈ λ / (4π scale), and is factorised for
    all pencils at once; a pencil whose count misses the window is bracketed
    further."""
    guesses = []
    windows = []
    for p in pencils:
        lo = -0.01 * p.scale
        want_lo = p.k + max(4, int(0.03 * p.k))
        want_hi = p.k + max(12, int(0.15 * p.k))
        windows.append((lo, want_lo, want_hi))
    counts = _slice_counts([0.5 * (w[1] + w[2]) for w in windows])
    for p, (lo, want_lo, want_hi), S in zip(pencils, windows, counts, strict=True):
        hi = 4.0 * np.pi * p.scale * want_lo * 1.05
        guesses.append((lo, want_lo, want_hi, _boundaries(lo, hi, S)))
    first = pool.map(lambda pc: pc[0].count_below(pc[1]),
                     [(p, c) for p, g in zip(pencils, guesses, strict=True) for c in g[3]])
    first = list(first)
    plans = []
    at = 0
    for p, (lo, want_lo, want_hi, cuts), S in zip(pencils, guesses, counts, strict=True):
        counted = first[at:at + len(cuts)]
        at += len(cuts)
        cuts = [c for c, _ in counted]
        nus = [n for _, n in counted]
        hi, nu = cuts[-1], nus[-1]
        if want_lo <= nu <= want_hi and np.all(np.diff([lo] + cuts) > 0):
            plans.append(([lo] + cuts, list(np.diff([0] + nus))))
            continue
        hi, nu = _bracket(p, lo, hi, nu, want_lo, want_hi)
        guess = _boundaries(lo, hi, S)[:-1]
        inner = list(pool.map(p.count_below, guess))
        bounds = [lo] + [c for c, _ in inner] + [hi]
        if not np.all(np.diff(bounds) > 0):  # a moved shift overtook its neighbour
            bounds, inner = [lo, hi], []
        plans.append((bounds, list(np.diff([0] + [n for _, n in inner] + [nu]))))
    return plans


def _boundaries(lo: float, hi: float, S: int) -> list[float]:
    """S slice tops over [lo, hi], the lowest slice LOWEST_WEIGHT times as wide as the
    others: it has unwanted eigenvalues on one side only, and converges with fewer
    Lanczos vectors per eigenpair than an interior slice (README, eigensolver)."""
    total = LOWEST_WEIGHT + S - 1
    return [lo + (hi - lo) * (LOWEST_WEIGHT + s - 1) / total for s in range(1, S + 1)]


def _slice_counts(sizes: list[float]) -> list[int]:
    """Slices per pencil for pencils of about ``sizes`` wanted eigenvalues: about
    SLICE_SIZE each, and MIN_SLICES over all (the largest pencils split first)."""
    counts = [max(1, int(round(n / SLICE_SIZE))) for n in sizes]
    while sum(counts) < MIN_SLICES:
        i = max(range(len(sizes)), key=lambda j: (sizes[j] / counts[j], -j))
        counts[i] += 1
    return counts


def _bracket(p: _Pencil, lo: float, hi: float, nu: int, want_lo: int, want_hi: int
             ) -> tuple[float, int]:
    """A cut with want_lo ≤ ν(cut) ≤ want_hi, or failing that the lowest cut seen
    with ν ≥ want_lo (a cluster can make ν jump over the window)."""
    best: tuple[float, int] | None = None
    below = lo  # the highest cut seen with too few eigenvalues below it
    for _ in range(16):
        if nu >= want_lo and (best is None or nu < best[1]):
            best = (hi, nu)
        if want_lo <= nu <= want_hi or (nu >= want_lo and nu >= p.n - 2):
            break
        if nu < want_lo:
            below = max(below, hi)
            hi = hi * 4.0 if nu == 0 else lo + (hi - lo) * (want_lo + want_hi) / (2 * nu)
            if best is not None:
                hi = min(hi, 0.5 * (below + best[0]))
        else:
            hi = max(lo + (hi - lo) * (want_lo + want_hi) / (2 * nu), 0.5 * (below + hi))
        hi, nu = p.count_below(hi)
    if best is None:
        raise RuntimeError(f"could not bracket the {p.k} smallest eigenvalues")
    if best[1] < p.k:
        raise RuntimeError(f"only {best[1]} eigenvalues below the cut {best[0]:.6g}; "
                           f"need {p.k}")
    return best


def _slice_task(p: _Pencil, a: float, b: float, count: int, seed: int, tol: float):
    """All ``count`` eigenpairs with a ≤ λ < b, in the pencil's ordering; missed
    copies of repeated eigenvalues are recovered by restarting the Lanczos
    process deflated against the pairs already found."""
    f = p.factor(a + (LOWEST_SHIFT if seed == 0 else 0.5) * (b - a))
    lam = np.empty(0)
    Y = np.empty((p.n, 0))  # D-scaled (Euclidean-orthonormal) eigenvectors
    if seed == 0 and p.constant_kernel:
        one = np.ones(p.n)
        lam = np.array([float(one @ (p.Kp @ one)) / p.Mp.sum()])
        Y = (p.sqp / np.linalg.norm(p.sqp))[:, None]
    for attempt in range(8):
        need = count - lam.size
        if need <= 0:
            break
        l_new, Y_new = _block_lanczos(f, a, b, need, seed=1000 * seed + attempt, tol=tol,
                                      locked=Y)
        if l_new.size == 0:
            break
        lam = np.concatenate([lam, l_new])
        Y = np.hstack([Y, Y_new])
        if l_new.size < need:
            if attempt == 0 and seed == 0:  # the lowest slice: is the pencil PSD?
                neg = p.factor(a).neg
                if neg:
                    raise ValueError(
                        f"the pencil is not positive semidefinite: {neg} eigenvalue(s) "
                        f"below {a:.3g} (a Hodge star with non-positive entries? use a "
                        f"positive dual, e.g. dual='barycentric')")
            log.info("eigensolve: slice [%.4g, %.4g): %d of %d found, restarting",
                     a, b, lam.size, count)
    if lam.size != count:
        raise RuntimeError(f"eigensolve: {lam.size} eigenvalues found in [{a:.6g}, {b:.6g}) "
                           f"where the inertia counts {count}")
    return lam, Y


def _fmul(A: NDArray[np.float64], C: NDArray[np.float64]) -> NDArray[np.float64]:
    """A C for tall A (n, p), as a Fortran-ordered array: the Lanczos blocks are
    column-major, and mixing layouts in ``W -= A C`` costs more than the product."""
    return (C.T @ A.T).T


def _cholqr(W: NDArray[np.float64]) -> tuple[NDArray, NDArray] | None:
    """Q, R with W = Q R by two rounds of Cholesky QR (BLAS-3); None if W is
    numerically rank deficient."""
    R = np.eye(W.shape[1])
    Q = W
    for _ in range(2):
        G = Q.T @ Q
        try:
            L = np.linalg.cholesky(G)
        except np.linalg.LinAlgError:
            return None
        Linv = sla.solve_triangular(L, np.eye(L.shape[0]), lower=True)
        Q = _fmul(Q, Linv.T)
        R = L.T @ R
    d = np.abs(np.diag(R))
    if d.min() <= 1e-10 * d.max():
        return None
    return Q, R


def _block_lanczos(
    f: _Factor, a: float, b: float, count: int, *, seed: int, tol: float,
    locked: NDArray[np.float64], bs: int = 8,
) -> tuple[NDArray, NDArray]:
    """Shifted block Lanczos with partial reorthogonalisation on
    T = D (K − cM)⁻¹ D; returns the converged Ritz pairs with a ≤ λ < b once there
    are ``count`` of them (or when the space is exhausted).

    T's eigenvalues are θ = 1 / (λ − c). The projected matrix is block tridiagonal,
    H = [[A₁, B₁ᵀ], [B₁, A₂, B₂ᵀ], …]; a Ritz pair (θ, Q s) has residual
    ‖B_j s_j‖ (s_j the last block of s), and is accepted when that is at most
    ``tol |θ|``.
    """
    n = f.p.n
    c = f.c
    rng = np.random.default_rng(seed)
    nl = locked.shape[1]
    # the basis grows on demand (a slice needs about 3 to 4 vectors per eigenpair);
    # far beyond that something is wrong (an indefinite pencil): give up, the caller
    # checks the inertia
    limit = min(n - nl, 12 * count + 32 * bs)
    limit -= limit % bs
    cap = min(limit, max(3 * count + 8 * bs, 24 * bs))
    cap -= cap % bs
    if cap < bs:
        return np.empty(0), np.empty((n, 0))
    Q = np.empty((n, cap), order="F")  # columns contiguous: the reorthogonalisation
    # GEMMs stream Q[:, :m] and are memory bound
    Z = rng.standard_normal((n, bs))
    if nl:
        Z -= _fmul(locked, locked.T @ Z)
        Z -= _fmul(locked, locked.T @ Z)
    Q[:, :bs] = _cholqr(Z)[0]
    A_blocks: list[NDArray] = []
    B_blocks: list[NDArray] = []
    # ω-recurrence state: Ω_{i,j} ≈ Q_iᵀ Q_j for the last two j (stacks over i)
    om_prev = np.zeros((0, bs, bs))
    om_cur = np.zeros((1, bs, bs))
    om_cur[0] = np.eye(bs)
    norm_t = 0.0
    force = False
    exhausted = False
    reorths = 0
    th = np.empty(0)
    S = np.empty((0, 0))
    res = np.empty(0)
    j = 0
    next_check = max(2 * count, 4 * bs)
    sqrt_eps = np.sqrt(_EPS)
    while True:
        lo, hi = j * bs, (j + 1) * bs
        W = f.apply(Q[:, lo:hi])
        if j > 0:
            W -= _fmul(Q[:, lo - bs:lo], B_blocks[-1].T)
        Aj = Q[:, lo:hi].T @ W
        W -= _fmul(Q[:, lo:hi], Aj)
        d = Q[:, lo:hi].T @ W  # local reorthogonalisation against the current block
        W -= _fmul(Q[:, lo:hi], d)
        Aj = 0.5 * (Aj + d + (Aj + d).T)
        A_blocks.append(Aj)
        norm_t = max(norm_t, np.abs(np.linalg.eigvalsh(Aj)).max())
        if nl:
            W -= _fmul(locked, locked.T @ W)
        # estimate Ω_{i,j+1} = Q_iᵀ Q_{j+1} (i ≤ j − 1) before normalising W
        qr = _cholqr(W)
        if qr is None:
            Bj = None
        else:
            Qn, Bj = qr
        need = force
        if Bj is not None and j >= 1 and not need:
            om_next = _omega_step(om_prev, om_cur, A_blocks, B_blocks, Bj, norm_t, n)
            need = np.abs(om_next).max() > sqrt_eps
        if need or Bj is None:
            # full reorthogonalisation of the new block: the components it removes are
            # about √ε, so one pass suffices unless W lost most of its norm to them
            norm0 = np.linalg.norm(W, axis=0)
            for _ in range(2):
                W -= _fmul(Q[:, :hi], Q[:, :hi].T @ W)
                if nl:
                    W -= _fmul(locked, locked.T @ W)
                if np.all(np.linalg.norm(W, axis=0) > 0.5 * norm0):
                    break
                norm0 = np.linalg.norm(W, axis=0)
            reorths += 1
            qr = _cholqr(W)
            if qr is None:
                # invariant subspace: continue with a fresh random block
                Zr = rng.standard_normal((n, bs))
                for _ in range(2):
                    Zr -= _fmul(Q[:, :hi], Q[:, :hi].T @ Zr)
                    if nl:
                        Zr -= _fmul(locked, locked.T @ Zr)
                qz = _cholqr(Zr)
                exhausted = qz is None  # the basis spans (numerically) everything left
                Qn = np.zeros((n, bs)) if exhausted else qz[0]
                Bj = np.zeros((bs, bs))
            else:
                Qn, Bj = qr
            om_next = np.full((j, bs, bs), _EPS)
            force = not force  # reorthogonalise two consecutive blocks
        elif j == 0:
            om_next = np.zeros((0, bs, bs))
        B_blocks.append(Bj)
        m = hi
        if m + bs > cap and cap < limit:
            cap = min(limit, 2 * cap)
            grown = np.empty((n, cap), order="F")
            grown[:, :m] = Q[:, :m]
            Q = grown
        if m >= next_check or m + bs > cap or exhausted:
            th, S = _eig_block_tridiagonal(A_blocks, B_blocks[:-1], bs)
            res = np.linalg.norm(Bj @ S[-bs:, :], axis=0)
            with np.errstate(divide="ignore"):
                lam = c + 1.0 / th
            inside = (lam >= a) & (lam < b)
            conv = res <= tol * np.abs(th)
            nconv = int(np.count_nonzero(inside & conv))
            if nconv >= count or m + bs > cap or exhausted:
                break
            # unconverged wanted pairs left: check again after a few more blocks
            next_check = m + bs * max(1, (count - nconv) // (2 * bs) + 1)
        # shift the recurrence state: Ω_{·,j} → prev, Ω_{·,j+1} → cur
        om_prev = om_cur
        om_cur = np.concatenate([om_next, np.full((1, bs, bs), _EPS), np.eye(bs)[None]])
        Q[:, hi:hi + bs] = Qn
        j += 1
    sel = np.flatnonzero(inside & conv)
    # wanted pairs closest to the shift first (largest |θ|)
    sel = sel[np.argsort(-np.abs(th[sel]), kind="stable")][:count]
    Yr = Q[:, :m] @ S[:, sel]
    log.debug("slice [%.4g, %.4g): %d Ritz pairs from %d vectors, %d reorthogonalisations",
              a, b, sel.size, m, reorths)
    return c + 1.0 / th[sel], Yr


def _omega_step(om_prev, om_cur, A, B, Bj, norm_t, n):
    """One step of the block ω-recurrence (partial reorthogonalisation):
    Ω_{i,j+1} B_j = B_{i−1} Ω_{i−1,j} + A_i Ω_{i,j} + B_iᵀ Ω_{i+1,j}
                    − Ω_{i,j−1} B_{j−1}ᵀ − Ω_{i,j} A_j,   i = 1 … j−1,
    plus a round-off term, with Ω_{i,j} ≈ Q_iᵀ Q_j (blocks indexed from 0 here)."""
    j = len(A) - 1  # current block index (0-based); om_cur holds Ω_{i,j}, i = 0..j
    Aj = A[j]
    Bprev = B[j - 1]
    ii = np.arange(j)  # i = 0 .. j-1
    Ai = np.stack([A[i] for i in ii])
    Bi = np.stack([B[i] for i in ii])  # B_i couples blocks i and i+1
    term = np.einsum("iab,ibc->iac", Ai, om_cur[:j])
    term += np.einsum("iba,ibc->iac", Bi, om_cur[1:j + 1])  # B_iᵀ Ω_{i+1,j}
    if j >= 2:
        term[1:] += np.einsum("iab,ibc->iac", Bi[:-1], om_cur[:j - 1])  # B_{i−1} Ω_{i−1,j}
    term -= om_cur[:j] @ Aj
    if om_prev.shape[0]:
        term[: om_prev.shape[0]] -= om_prev @ Bprev.T
    # right-multiply by B_j⁻¹
    out = np.linalg.solve(Bj.T[None], term.transpose(0, 2, 1)).transpose(0, 2, 1)
    smin = np.abs(np.diag(Bj)).min()
    noise = _EPS * norm_t * np.sqrt(n) / max(smin, 1e-300)
    return out + np.sign(out) * noise


def _eig_block_tridiagonal(A: list[NDArray], B: list[NDArray], bs: int):
    """Eigenpairs of the block tridiagonal H (diagonal blocks A, subdiagonal B)."""
    m = len(A) * bs
    H = np.zeros((m, m))
    for i, Ai in enumerate(A):
        H[i * bs:(i + 1) * bs, i * bs:(i + 1) * bs] = Ai
    for i, Bi in enumerate(B):
        H[(i + 1) * bs:(i + 2) * bs, i * bs:(i + 1) * bs] = Bi
        H[i * bs:(i + 1) * bs, (i + 1) * bs:(i + 2) * bs] = Bi.T
    return np.linalg.eigh(H)


def _rayleigh_ritz(job: EigenJob, p: _Pencil, parts: list[NDArray],
                   pool: ThreadPoolExecutor) -> tuple[NDArray, NDArray]:
    """A final Rayleigh–Ritz step on everything found, fused with the
    canonicalisation: exact M-orthonormality and the best eigenvalue estimates the
    subspace holds (slices are solved independently, so vectors from two slices are
    orthogonal only to the accuracy of the solve).

    The slices' vectors are D-scaled, Y = D X (D = M^½, pencil ordering), so the
    M-Gram is YᵀY and the stiffness is Yᵀ (D⁻¹ K D⁻¹) Y. With the Ritz coefficients V
    and the canonical transform T (:func:`_canonical_transform`, computed on the
    coefficients), the eigenvectors are D⁻¹ Y V T: the n × m block is multiplied once.
    """
    Y = np.hstack(parts) if len(parts) > 1 else np.ascontiguousarray(parts[0])
    inv = 1.0 / p.sqp
    Ks = sp.csr_matrix(sp.diags(inv) @ p.Kp @ sp.diags(inv))

    def grams(r: slice) -> tuple[NDArray, NDArray]:
        Yr = Y[r]
        return Yr.T @ Yr, Yr.T @ (Ks[r] @ Y)

    # sums over two fixed halves of the rows: the bits do not depend on the threads
    (G0, K0), (G1, K1) = pool.map(grams, _halves(p.n))
    G, Kg = G0 + G1, K0 + K1
    G = 0.5 * (G + G.T)
    Kg = 0.5 * (Kg + Kg.T)
    lam, V = sla.eigh(Kg, G)
    P = p.sqp[:, None] * _probes_for(lam, _probe_points(job))[p.perm]
    C0, C1 = pool.map(lambda r: Y[r].T @ P[r], _halves(p.n))
    T, weak = _canonical_transform(lam, V.T @ (C0 + C1))  # C = Xᵀ M P, X = D⁻¹ Y V
    k = int(job.k)
    W = V @ T[:, :k]
    out = np.empty((p.n, k))
    list(pool.map(lambda r: np.matmul(Y[r], W, out=out[r]), _halves(p.n)))
    X = out[p.iperm]
    X *= (1.0 / p.sq)[:, None]
    _fix_weak_signs(X, weak)
    return lam[:k], X


def _halves(n: int) -> list[slice]:
    # two fixed parts whatever the number of threads: the bits must not depend on it
    return [slice(0, n // 2), slice(n // 2, n)]
