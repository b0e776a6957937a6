"""Determinism of the eigenpairs (:mod:`covder.reduced.eigensolver`, *Determinism*):
clusters of equal eigenvalues, their canonical basis from smooth probe functions,
fixed signs, and the final Rayleigh–Ritz step of the spectrum slicer fused with it."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
from numpy.typing import NDArray

from covder.reduced.eigensolver.job import CLUSTER_RTOL, EigenJob
from covder.reduced.eigensolver.pencil import Pencil


def _scalar_probes(points: NDArray[np.float64], count: int,
                   frame: tuple[NDArray, float] | None = None) -> NDArray[np.float64]:
    """(n, count) smooth, generic functions of position (fixed seed); ``frame``
    (center, radius) of the whole point set when ``points`` are some of its rows."""
    rng = np.random.default_rng(20150101)
    center, scale = _probe_frame(points) if frame is None else frame
    x = (points - center) / scale
    out = np.empty((points.shape[0], count))
    for j in range(count):
        w = rng.normal(size=(3, 3)) * 1.5
        ph = rng.uniform(0, 2 * np.pi, size=3)
        out[:, j] = np.prod(np.cos(x @ w + ph), axis=1) + 0.3 * np.sin(x @ w[:, 0] + ph[0])
    return out


def _probe_frame(points: NDArray[np.float64]) -> tuple[NDArray, float]:
    center = points.mean(0)
    return center, float(np.linalg.norm(points - center, axis=1).max())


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


def cluster_ranges(w: NDArray[np.float64]) -> list[tuple[int, int]]:
    """Index ranges ``[i, j)`` of ordered eigenvalues equal within ``CLUSTER_RTOL``.

    Two neighbours belong to one cluster when their gap is at most ``CLUSTER_RTOL``
    of the larger one's magnitude (but of at least a thousandth of the spectrum's
    scale, so that eigenvalues near zero cluster on the spectrum's scale).

    Parameters
    ----------
    w : (m,) float64
        Eigenvalues in ascending order.

    Returns
    -------
    list of (int, int)
        Consecutive ranges covering ``0 .. m``.

    Examples
    --------
    >>> import numpy as np
    >>> cluster_ranges(np.array([1.0, 2.0, 2.0 + 1e-12, 2.0 + 2e-12, 3.0]))
    [(0, 1), (1, 4), (4, 5)]
    """
    return _clusters(np.asarray(w, dtype=np.float64))


def canonical_rotation(w: NDArray[np.float64], C: NDArray[np.float64]) -> NDArray[np.float64]:
    """The (m, m) block-diagonal rotation that makes a cluster's eigenvectors canonical.

    X (n, m) is orthonormal (in its inner product) with eigenvalues w (ordered);
    ``C = Xᵀ M P`` (m, c) holds the inner products with c probes P. Within a cluster
    (i, j) the canonical basis is the cluster's projector applied to the first
    ``j - i`` probes, orthonormalised: Q (Qᵀ M P) L⁻ᵀ = Q A L⁻ᵀ with L Lᵀ = Aᵀ A, so
    everything happens on the coefficients and X itself is multiplied only once. The
    basis depends on the cluster's span, not on the rotation a solver returned, so a
    round-off change of the matrix changes it by round-off. Columns outside clusters,
    and clusters on which the probes are degenerate, keep the identity; no signs are
    fixed here.

    Parameters
    ----------
    w : (m,) float64
        Eigenvalues in ascending order (:func:`cluster_ranges` groups them).
    C : (m, c) float64
        Inner products of the eigenvectors with c probes, c at least the largest
        cluster's size.

    Returns
    -------
    (m, m) float64
        Orthogonal, block diagonal; ``X @ T`` is the canonical basis.

    Examples
    --------
    Two solvers' rotations of a double eigenvalue give the same canonical pair:

    >>> import numpy as np
    >>> w = np.array([1.0, 1.0, 2.0])
    >>> C = np.random.default_rng(0).normal(size=(3, 2))
    >>> c, s = np.cos(0.3), np.sin(0.3)
    >>> R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    >>> T1, T2 = canonical_rotation(w, C), canonical_rotation(w, R.T @ C)
    >>> bool(np.allclose(T1, R @ T2))
    True
    """
    m = w.size
    T = np.eye(m)
    for i, j in _clusters(w):
        c = j - i
        if c > 1:
            A = C[i:j, :c]
            try:
                for _ in range(2):  # twice: AᵀA is as ill-conditioned as the probes are
                    L = np.linalg.cholesky(A.T @ A)
                    A = sla.solve_triangular(L, A.T, lower=True).T
                T[i:j, i:j] = A
            except np.linalg.LinAlgError:
                pass  # probes degenerate on this cluster: keep the solver's basis
    return T


def _canonical_transform(w: NDArray[np.float64], C: NDArray[np.float64]
                         ) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """The (m, m) block-diagonal transform T, with sign flips, that makes ``X T``
    canonical, and the columns whose sign the probe leaves undecided.

    X (n, m) is M-orthonormal with eigenvalues w (ordered); ``C = Xᵀ M P`` (m, 1 + c)
    holds the inner products with the probes P, column 0 the sign probe; within a
    cluster the canonical basis is that of :func:`canonical_rotation` on probes 1 … c.
    """
    T = canonical_rotation(w, C[:, 1:])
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


def finish(job: EigenJob, w: NDArray, X: NDArray) -> tuple[NDArray, NDArray]:
    """The first ``job.k`` of the eigenpairs (w, X), ordered, canonicalised, signs fixed."""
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


#: rows per block of the Rayleigh–Ritz products (no n × m temporary)
RR_ROWS = 8192


def rayleigh_ritz(job: EigenJob, p: Pencil, parts: list[NDArray],
                  pool: ThreadPoolExecutor, *, spill: bool = False
                  ) -> tuple[NDArray, NDArray]:
    """A final Rayleigh–Ritz step on everything found, fused with the
    canonicalisation: exact M-orthonormality and the best eigenvalue estimates the
    subspace holds (slices are solved independently, so vectors from two slices are
    orthogonal only to the accuracy of the solve).

    The slices' vectors are D-scaled, Y = D X (D = M^½, pencil ordering), so the
    M-Gram is YᵀY and the stiffness is Yᵀ (D⁻¹ K D⁻¹) Y. With the Ritz coefficients V
    and the canonical transform T (:func:`_canonical_transform`, computed on the
    coefficients), the eigenvectors are D⁻¹ Y V T: the n × m block is multiplied once.
    Every product goes row block by row block (RR_ROWS), over two fixed halves of the
    blocks in two threads, so nothing of the size of Y is allocated but the result.
    ``spill``: once the small matrices are known, Y is written to an unlinked
    temporary file and ``parts`` emptied before the result is allocated, which is
    then filled from the file (Y and the result are never in memory together; the
    same products, so the same bits).
    """
    inv = 1.0 / p.sqp
    Ks = sp.csr_matrix(sp.diags(inv) @ p.Kp @ sp.diags(inv))
    halves = _row_blocks(p.n)
    m = sum(Y.shape[1] for Y in parts)

    def grams(blocks: list[slice]) -> tuple[NDArray, NDArray]:
        G, Kg = np.zeros((m, m)), np.zeros((m, m))
        for r in blocks:
            Yr = np.hstack([Y[r] for Y in parts])
            G += Yr.T @ Yr
            Kg += Yr.T @ np.hstack([Ks[r] @ Y for Y in parts])
        return G, Kg

    # sums over two fixed halves of the rows: the bits do not depend on the threads
    (G0, K0), (G1, K1) = pool.map(grams, halves)
    lam, V = sla.eigh(0.5 * (K0 + K1 + (K0 + K1).T), 0.5 * (G0 + G1 + (G0 + G1).T))
    points = _probe_points(job)
    frame = _probe_frame(points)
    nprobe = 1 + max(j - i for i, j in _clusters(lam))

    def probes(blocks: list[slice]) -> NDArray:
        # row block by row block: the probes at a million unknowns are gigabytes
        C = np.zeros((m, nprobe))
        for r in blocks:
            P = p.sqp[r, None] * _scalar_probes(points[p.perm[r]], nprobe, frame)
            C += np.hstack([Y[r] for Y in parts]).T @ P
        return C

    C0, C1 = pool.map(probes, halves)
    T, weak = _canonical_transform(lam, V.T @ (C0 + C1))  # C = Xᵀ M P, X = D⁻¹ Y V
    k = int(job.k)
    W = V @ T[:, :k]
    if spill:
        rows_of = _spilled_rows(parts)
        parts.clear()  # the caller's list: the blocks are freed before X exists
    else:
        def rows_of(r: slice, held: tuple = tuple(parts)) -> NDArray:
            return np.hstack([Y[r] for Y in held])
    X = np.empty((p.n, k))

    def combine(blocks: list[slice]) -> None:
        # rows r of Y (the pencil's ordering) are rows perm[r] of X (the caller's)
        for r in blocks:
            X[p.perm[r]] = (rows_of(r) @ W) * inv[r, None]

    list(pool.map(combine, halves))
    _fix_weak_signs(X, weak)
    return lam[:k], X


def _spilled_rows(parts: list[NDArray]):
    """Write the row-major blocks ``parts`` to an unlinked temporary file; return
    rows(r) → the (rows, m) matrix ``hstack([Y[r] for Y in parts])`` read back."""
    import os
    import tempfile

    fh = tempfile.TemporaryFile(prefix="covder-ritz-")
    offsets, widths = [], []
    for Y in parts:
        offsets.append(fh.tell())
        widths.append(Y.shape[1])
        fh.write(memoryview(np.ascontiguousarray(Y)).cast("B"))
    fh.flush()

    def rows(r: slice) -> NDArray:
        out = np.empty((r.stop - r.start, sum(widths)))
        at = 0
        for off, w in zip(offsets, widths, strict=True):
            block = np.empty((r.stop - r.start, w))
            view = memoryview(block).cast("B")
            got = os.preadv(fh.fileno(), [view], off + 8 * w * r.start)
            if got != view.nbytes:
                raise OSError("short read from the Rayleigh-Ritz spill file")
            out[:, at:at + w] = block
            at += w
        return out

    rows.file = fh  # kept open as long as rows is referenced
    return rows


def _row_blocks(n: int) -> list[list[slice]]:
    """Row blocks of RR_ROWS in two fixed halves, whatever the number of threads:
    the bits must not depend on it."""
    blocks = [slice(a, min(a + RR_ROWS, n)) for a in range(0, n, RR_ROWS)]
    half = (len(blocks) + 1) // 2
    return [blocks[:half], blocks[half:]]
