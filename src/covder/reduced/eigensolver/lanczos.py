"""Shifted block Lanczos with partial reorthogonalisation (Grimes, Lewis & Simon 1994;
Simon 1984) on the shift-inverted operator of one slice: Cholesky QR of the blocks,
the block ω-recurrence that estimates the loss of orthogonality, and the eigensolve of
the projected block tridiagonal matrix."""

from __future__ import annotations

import logging

import numpy as np
import scipy.linalg as sla
from numpy.typing import NDArray

from covder.reduced.eigensolver.pencil import Factor

log = logging.getLogger(__name__)

_EPS = np.finfo(np.float64).eps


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


def block_lanczos(
    f: Factor, a: float, b: float, count: int, *, seed: int, tol: float,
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
