"""The solvers kept beside the spectrum slicer (:mod:`covder.reduced.eigensolver`,
*Solvers*): LAPACK on the dense pencil (small problems) and the textbook ARPACK call
with its completeness check (the baseline of ``make bench``)."""

from __future__ import annotations

import logging

import numpy as np
import scipy.linalg as sla
import scipy.sparse.linalg as spla
from numpy.typing import NDArray

from covder.reduced.eigensolver.job import CLUSTER_RTOL, EigenJob
from covder.reduced.eigensolver.pencil import count_eigenvalues_below, splu_symmetric

log = logging.getLogger(__name__)


def dense_eigenpairs(job: EigenJob) -> tuple[NDArray, NDArray]:
    """All eigenpairs up to the k-th (whole clusters) by LAPACK on the dense pencil."""
    k = int(job.k)
    w, X = sla.eigh(job.K.toarray(), np.diag(job.M.diagonal()))
    keep = w <= w[k - 1] + 10 * CLUSTER_RTOL * max(abs(w[k - 1]), 1e-300)
    return w[keep], X[:, keep]


def arpack_eigenpairs(job: EigenJob, tol: float) -> tuple[NDArray, NDArray]:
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
    lu = splu_symmetric(K - sigma * M)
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
