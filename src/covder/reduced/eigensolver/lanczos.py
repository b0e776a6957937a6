"""Shifted block Lanczos with partial reorthogonalisation (Grimes, Lewis & Simon 1994;
Simon 1984) on the shift-inverted operator of one slice: the Lanczos vectors in
column chunks (:class:`KrylovBasis`), Cholesky QR of the blocks, the block
ω-recurrence that estimates the loss of orthogonality (:class:`_Omega`), and the
eigensolve of the projected block tridiagonal matrix."""

from __future__ import annotations

import logging
import os
import tempfile
from collections.abc import Callable, Iterable
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import scipy.linalg as sla
from numpy.typing import NDArray

from covder.reduced.eigensolver.pencil import Factor

log = logging.getLogger(__name__)

_EPS = np.finfo(np.float64).eps
_SQRT_EPS = np.sqrt(_EPS)
#: Lanczos vectors per storage chunk (a multiple of the block size)
CHUNK = 64
#: rows per block when the basis is combined into Ritz vectors
ROW_BLOCK = 8192


def _each(pool: ThreadPoolExecutor | None, fn: Callable, args: Iterable) -> list:
    """``[fn(a) for a in args]``, in the pool's threads if there is one (the work is
    split the same way either way, so the bits do not depend on it)."""
    return [fn(a) for a in args] if pool is None else list(pool.map(fn, args))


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


class KrylovBasis:
    """The Lanczos vectors of one slice, (n, m) in column chunks of CHUNK.

    The basis grows by chunks and is never copied: a contiguous basis grown by
    doubling holds the old and the new array at once, which at a million unknowns
    is gigabytes. The reorthogonalisation streams the chunks (memory bound), in two
    fixed halves of the rows, side by side if there is a ``pool``.

    ``spill``: every block is written to an unlinked temporary file as it is
    appended (in the chunks' column-major layout) and the chunks are read back
    (``preadv``, not a memory map, so they leave the resident set) whenever the
    basis is streamed; only the last two blocks (the three-term recurrence's) and
    one read buffer stay in memory. The arithmetic is the same either way (the same
    chunks, the same products, the same order), so the bits are too.
    """

    def __init__(self, n: int, bs: int, pool: ThreadPoolExecutor | None = None,
                 spill: bool = False) -> None:
        self.n, self.bs, self.m, self.pool = n, bs, 0, pool
        self.chunks: list[NDArray[np.float64]] = []
        self.halves = [slice(0, n // 2), slice(n // 2, n)]
        self._file = tempfile.TemporaryFile(prefix="covder-lanczos-") if spill else None
        self._buf: NDArray[np.float64] | None = None
        self._last: list[NDArray[np.float64]] = []  # spilled: the last two blocks

    @property
    def n_chunks(self) -> int:
        return -(-self.m // CHUNK)

    def block(self, j: int) -> NDArray[np.float64]:
        """Block j, (n, bs), a view (spilled: j one of the last two blocks)."""
        if self._file is not None:
            return self._last[j - self.m // self.bs]
        c, o = divmod(j * self.bs, CHUNK)
        return self.chunks[c][:, o:o + self.bs]

    def append(self, Qn: NDArray[np.float64]) -> None:
        if self._file is not None:
            Qn = np.asfortranarray(Qn)
            self._file.seek(8 * self.n * self.m)  # column m of the column-major basis
            self._file.write(memoryview(Qn.T).cast("B"))  # Qn.T is C-contiguous
            self._last = self._last[-1:] + [Qn]
            self.m += self.bs
            return
        if self.m % CHUNK == 0:
            self.chunks.append(np.empty((self.n, CHUNK), order="F"))
        self.chunks[-1][:, self.m % CHUNK:self.m % CHUNK + self.bs] = Qn
        self.m += self.bs

    def close(self) -> None:
        """Drop the file and the buffers (the basis is no longer needed)."""
        if self._file is not None:
            self._file.close()
            self._file = None
        self.chunks, self._buf, self._last = [], None, []

    def _width(self, c: int) -> int:
        return min(CHUNK, self.m - CHUNK * c)

    def _read(self, c: int, rows: slice | None = None) -> NDArray[np.float64]:
        """Spilled chunk c (or its ``rows``), (n, w) or (rows, w), F-ordered."""
        fd, w = self._file.fileno(), self._width(c)
        if rows is None:
            if self._buf is None:
                self._buf = np.empty((self.n, CHUNK), order="F")
            self._file.flush()
            _pread(fd, self._buf[:, :w].T, 8 * self.n * CHUNK * c)
            return self._buf[:, :w]
        out = np.empty((w, rows.stop - rows.start))
        for col in range(w):
            _pread(fd, out[col], 8 * (self.n * (CHUNK * c + col) + rows.start))
        return out.T

    def _parts(self):
        """The chunks in order (the last one cut at m), read back if spilled; a
        spilled chunk's array is reused by the next one."""
        for c in range(self.n_chunks):
            yield self._read(c) if self._file is not None else self.chunks[c][:, :self._width(c)]

    def project_out(self, W: NDArray[np.float64]) -> None:
        """W ← (I − Q Qᵀ) W in place, one block modified Gram–Schmidt pass: chunk by
        chunk, C = Pᵀ W summed over the two row halves, then each half updated, so
        each chunk is read once (from disk, when spilled) and the later chunks'
        coefficients see the earlier ones removed."""
        for P in self._parts():
            C0, C1 = _each(self.pool, lambda r, P=P: P[r].T @ W[r], self.halves)
            C = C0 + C1

            def update(r: slice, P=P, C=C) -> None:
                W[r] -= _fmul(P[r], C)

            _each(self.pool, update, self.halves)

    def combine(self, S: NDArray[np.float64], lead: NDArray[np.float64] | None = None
                ) -> NDArray[np.float64]:
        """[lead, Q S], (n, l + c) row-major, formed row block by row block (the two
        halves of the blocks side by side if there is a pool); ``lead`` (n, l) are
        columns placed first (the locked vectors), so no second copy is made."""
        if self._file is not None:
            self._file.flush()
            self._buf, self._last = None, []  # the output takes their place
        nl = 0 if lead is None else lead.shape[1]
        out = np.empty((self.n, nl + S.shape[1]))
        if nl:
            out[:, :nl] = lead
        blocks = [slice(r, min(r + ROW_BLOCK, self.n)) for r in range(0, self.n, ROW_BLOCK)]
        half = (len(blocks) + 1) // 2

        def rows(bl: list[slice]) -> None:
            for r in bl:
                cols = [self._read(c, r) if self._file is not None
                        else self.chunks[c][r, :self._width(c)] for c in range(self.n_chunks)]
                np.matmul(np.hstack(cols), S, out=out[r, nl:])

        _each(self.pool, rows, [blocks[:half], blocks[half:]])
        return out


def _pread(fd: int, dst: NDArray[np.float64], offset: int) -> None:
    """Fill the contiguous array ``dst`` from the file at ``offset`` (all of it)."""
    view = memoryview(dst).cast("B")
    done = 0
    while done < view.nbytes:
        got = os.preadv(fd, [view[done:]], offset + done)
        if got <= 0:
            raise OSError(f"short read from the Lanczos spill file at {offset + done}")
        done += got


def _deflate(W: NDArray[np.float64], locked: NDArray[np.float64]) -> None:
    if locked.shape[1]:
        W -= _fmul(locked, locked.T @ W)


def _start_block(rng: np.random.Generator, n: int, bs: int,
                 locked: NDArray[np.float64]) -> NDArray[np.float64]:
    Z = rng.standard_normal((n, bs))
    if locked.shape[1]:
        _deflate(Z, locked)
        _deflate(Z, locked)
    return _cholqr(Z)[0]


def _three_term(f: Factor, Q: KrylovBasis, j: int, B_prev: NDArray | None,
                locked: NDArray[np.float64]) -> tuple[NDArray, NDArray]:
    """W = T Q_j − Q_{j−1} B_{j−1}ᵀ − Q_j A_j (with a local reorthogonalisation
    against Q_j) and the symmetric A_j."""
    Qj = Q.block(j)
    W = f.apply(Qj, Q.pool)
    if B_prev is not None:
        W -= _fmul(Q.block(j - 1), B_prev.T)
    Aj = Qj.T @ W
    W -= _fmul(Qj, Aj)
    d = Qj.T @ W  # local reorthogonalisation against the current block
    W -= _fmul(Qj, d)
    _deflate(W, locked)
    return W, 0.5 * (Aj + d + (Aj + d).T)


def _reorthogonalize(W: NDArray[np.float64], Q: KrylovBasis,
                     locked: NDArray[np.float64]) -> None:
    """Full reorthogonalisation of the new block (in place, block modified
    Gram–Schmidt): the components it removes are about √ε, so one pass suffices
    unless W lost most of its norm."""
    norm0 = np.linalg.norm(W, axis=0)
    for _ in range(2):
        Q.project_out(W)
        _deflate(W, locked)
        norm1 = np.linalg.norm(W, axis=0)
        if np.all(norm1 > 0.5 * norm0):
            break
        norm0 = norm1


def _fresh_block(rng: np.random.Generator, Q: KrylovBasis, locked: NDArray[np.float64]
                 ) -> tuple[NDArray, bool]:
    """A random block orthogonal to the basis (after an invariant subspace), and
    whether the basis already spans (numerically) everything left."""
    Z = rng.standard_normal((Q.n, Q.bs))
    for _ in range(2):
        Q.project_out(Z)
        _deflate(Z, locked)
    qz = _cholqr(Z)
    return (np.zeros((Q.n, Q.bs)), True) if qz is None else (qz[0], False)


class _Omega:
    """The block ω-recurrence state: Ω_{i,j} ≈ Q_iᵀ Q_j for the last two j."""

    def __init__(self, bs: int, n: int) -> None:
        self.bs, self.n = bs, n
        self.prev = np.zeros((0, bs, bs))
        self.cur = np.eye(bs)[None].copy()
        self.next = np.zeros((0, bs, bs))

    def exceeded(self, A: list, B: list, Bj: NDArray, norm_t: float) -> bool:
        """Advance the estimate to Ω_{·,j+1}; whether it exceeds √ε."""
        self.next = _omega_step(self.prev, self.cur, A, B, Bj, norm_t, self.n)
        return bool(np.abs(self.next).max() > _SQRT_EPS)

    def reset(self, j: int) -> None:
        """After a full reorthogonalisation of block j + 1: orthogonal to round-off."""
        self.next = np.full((j, self.bs, self.bs), _EPS)

    def shift(self) -> None:
        """Ω_{·,j} → prev, Ω_{·,j+1} → cur."""
        self.prev = self.cur
        self.cur = np.concatenate([self.next, np.full((1, self.bs, self.bs), _EPS),
                                   np.eye(self.bs)[None]])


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


class _Ritz:
    """The Ritz pairs of the projected matrix and which of them are wanted: inside
    [a, b) and converged, ‖B_j s_j‖ ≤ tol |θ| (s_j the last block of s)."""

    def __init__(self, A: list, B: list, Bj: NDArray, c: float, a: float, b: float,
                 tol: float) -> None:
        bs = Bj.shape[0]
        self.th, self.S = _eig_block_tridiagonal(A, B, bs)
        res = np.linalg.norm(Bj @ self.S[-bs:, :], axis=0)
        with np.errstate(divide="ignore"):
            lam = c + 1.0 / self.th
        self.good = (lam >= a) & (lam < b) & (res <= tol * np.abs(self.th))
        self.count = int(np.count_nonzero(self.good))

    def select(self, count: int) -> NDArray[np.intp]:
        """The wanted pairs, closest to the shift first (largest |θ|)."""
        sel = np.flatnonzero(self.good)
        return sel[np.argsort(-np.abs(self.th[sel]), kind="stable")][:count]


def _limit(n: int, nl: int, count: int, bs: int) -> int:
    """The largest basis: a slice needs about 3 to 4 vectors per eigenpair; far
    beyond that something is wrong (an indefinite pencil): give up, the caller
    checks the inertia."""
    limit = min(n - nl, 12 * count + 32 * bs)
    return limit - limit % bs


def block_lanczos(
    f: Factor, a: float, b: float, count: int, *, seed: int, tol: float,
    locked: NDArray[np.float64], bs: int = 8, pool: ThreadPoolExecutor | None = None,
    spill: bool = False,
) -> tuple[NDArray, NDArray]:
    """Shifted block Lanczos with partial reorthogonalisation on
    T = D (K − cM)⁻¹ D; returns the converged Ritz pairs with a ≤ λ < b once there
    are ``count`` of them (or when the space is exhausted): eigenvalues (c,) and
    D-scaled vectors (n, c), row-major.

    T's eigenvalues are θ = 1 / (λ − c). The projected matrix is block tridiagonal,
    H = [[A₁, B₁ᵀ], [B₁, A₂, B₂ᵀ], …]; a Ritz pair (θ, Q s) has residual
    ‖B_j s_j‖ (s_j the last block of s), and is accepted when that is at most
    ``tol |θ|``. ``pool`` (two threads) runs the halves of the solves, of the
    reorthogonalisation and of the Ritz vectors side by side: the same bits.
    ``spill``: the basis is kept on disk (:class:`KrylovBasis`) and the factor is
    released (:meth:`Factor.release`) before the Ritz vectors are formed, the
    memory-bound regime of a million unknowns; the same bits again.
    """
    n = f.p.n
    limit = _limit(n, locked.shape[1], count, bs)
    if limit < bs:
        return np.empty(0), np.array(locked)
    rng = np.random.default_rng(seed)
    Q = KrylovBasis(n, bs, pool, spill)
    Q.append(_start_block(rng, n, bs, locked))
    A: list[NDArray] = []
    B: list[NDArray] = []
    omega = _Omega(bs, n)
    norm_t, force, reorths, j = 0.0, False, 0, 0
    next_check = max(2 * count, 4 * bs)
    while True:
        W, Aj = _three_term(f, Q, j, B[-1] if j else None, locked)
        A.append(Aj)
        norm_t = max(norm_t, np.abs(np.linalg.eigvalsh(Aj)).max())
        qr = _cholqr(W)
        need = force or qr is None
        if not need and j >= 1:
            need = omega.exceeded(A, B, qr[1], norm_t)
        exhausted = False
        if need:
            _reorthogonalize(W, Q, locked)
            reorths += 1
            qr = _cholqr(W)
            if qr is None:  # invariant subspace: continue with a fresh random block
                Qn, exhausted = _fresh_block(rng, Q, locked)
                qr = (Qn, np.zeros((bs, bs)))
            omega.reset(j)
            force = not force  # reorthogonalise two consecutive blocks
        elif j == 0:
            omega.next = np.zeros((0, bs, bs))
        Qn, Bj = qr
        B.append(Bj)
        m = Q.m
        full = m + bs > limit
        if m >= next_check or full or exhausted:
            ritz = _Ritz(A, B[:-1], Bj, f.c, a, b, tol)
            if ritz.count >= count or full or exhausted:
                break
            # unconverged wanted pairs left: check again after a few more blocks
            next_check = m + bs * max(1, (count - ritz.count) // (2 * bs) + 1)
        omega.shift()
        Q.append(Qn)
        j += 1
    sel = ritz.select(count)
    log.debug("slice [%.4g, %.4g): %d Ritz pairs from %d vectors, %d reorthogonalisations",
              a, b, sel.size, m, reorths)
    if spill:  # nothing but the basis is needed now: make room for the Ritz vectors
        del W, Qn, qr
        f.release()
    try:
        return f.c + 1.0 / ritz.th[sel], Q.combine(ritz.S[:, sel], locked)
    finally:
        Q.close()
