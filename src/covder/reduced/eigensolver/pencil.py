"""The shifted pencil ``K − cM`` of the spectrum slicer: its METIS ordering, its
LDLᵀ factorisation (SuperLU in symmetric mode, diagonal pivots only) and the inertia
count ν(c) = #{λ < c} that Sylvester's law of inertia reads off the pivots."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numpy.typing import NDArray

from covder.core.resources import return_free_heap
from covder.reduced.eigensolver.job import EigenJob

#: largest acceptable backward error of a solve with an LDLᵀ factor (else the shift moves)
FACTOR_BACKWARD_ERROR = 1e-12
#: relative step by which an unstable shift is moved (alternating sides, growing)
SHIFT_STEP = 1e-3


def splu_symmetric(A: sp.spmatrix) -> spla.SuperLU:
    """SuperLU of the symmetric ``A`` (COLAMD ordering) that keeps the diagonal pivots."""
    # symmetric mode with diagonal pivots only: for a symmetric matrix this is an
    # LDLᵀ factorisation in disguise, and the signs of U's diagonal give the inertia
    return spla.splu(sp.csc_matrix(A), permc_spec="COLAMD", diag_pivot_thresh=0.0,
                     options={"SymmetricMode": True})


def count_eigenvalues_below(K: sp.spmatrix, M: sp.spmatrix, c: float) -> int | None:
    """Number of eigenvalues of ``K x = λ M x`` below ``c``, by Sylvester's law of
    inertia: the negative pivots of an LDLᵀ factorisation of ``K − c M``.

    Parameters
    ----------
    K, M : (n, n) sparse
        Symmetric stiffness and diagonal positive mass.
    c : float
        The bound, not an eigenvalue (units those of K / M).

    Returns
    -------
    int or None
        The count; None if the factorisation pivoted off the diagonal, which would
        void it.

    Examples
    --------
    >>> from covder.core import dec
    >>> from covder.shapes import icosphere
    >>> mesh = icosphere(2)
    >>> K, M = dec.laplacian2_pencil(mesh, "circumcentric")
    >>> count_eigenvalues_below(K, M, 3.0)  # the constant and the three l = 1 modes
    4
    """
    lu = splu_symmetric(K - c * M)
    if not np.array_equal(lu.perm_r, lu.perm_c):
        return None
    return int(np.count_nonzero(lu.U.diagonal() < 0))


def _nd_ordering(K: sp.spmatrix) -> NDArray[np.int64]:
    """A fill-reducing nested-dissection ordering of K's graph (METIS)."""
    import pymetis

    G = sp.csr_matrix(K, copy=True)
    G.setdiag(0)
    G.eliminate_zeros()
    adjacency = pymetis.CSRAdjacency(G.indptr, G.indices)
    perm, _ = pymetis.nested_dissection(adjacency)
    return np.asarray(perm, dtype=np.int64)


class Pencil:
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
        #: entries of the last LDLᵀ factor (L + U): the slices' memory estimate
        self.factor_nnz = 0

    def factor(self, c: float) -> Factor:
        """The LDLᵀ factor of ``K − cM`` (near c if c is unstable: :class:`Factor`)."""
        return Factor(self, c)

    def count_below(self, c: float) -> tuple[float, int]:
        """(c', ν(c')): the number of eigenvalues below c' (Sylvester's law of
        inertia), c' the shift actually factorised — c, unless the factorisation near
        c was unstable and the shift had to move (:class:`Factor`). A slice boundary
        must be c', not c: the count belongs to it."""
        f = self.factor(c)
        return f.c, f.neg


class Factor:
    """LDLᵀ of ``K − cM`` (SuperLU, symmetric mode, no off-diagonal pivots) in the
    pencil's ordering: solves and the inertia ν(c) = #{λ < c}."""

    def __init__(self, pencil: Pencil, c: float) -> None:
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
        pencil.factor_nnz = int(lu.nnz)

    def release(self) -> None:
        """Free the factor (its memory); :meth:`refactor` makes it again. SuperLU
        allocates its factor in many pieces, which the C allocator keeps for reuse
        unless asked to return them (measured at 327,680 unknowns: 150 MiB kept)."""
        self.lu = None
        return_free_heap()

    def refactor(self) -> Factor:
        """This factor, factorised again at its (accepted) shift if released."""
        return self if self.lu is not None else Factor(self.p, self.c)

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

    def apply(self, Y: NDArray[np.float64], pool: ThreadPoolExecutor | None = None
              ) -> NDArray[np.float64]:
        """``T Y = D (K − cM)⁻¹ D Y`` with D = M^½, in the pencil's ordering: the
        columns in two fixed halves (in two threads if ``pool``), so the bits do not
        depend on whether the halves run side by side."""
        sq = self.p.sqp[:, None]
        B = np.asfortranarray(sq * Y)
        X = np.empty_like(B)
        h = (B.shape[1] + 1) // 2

        def solve(cols: slice) -> None:
            X[:, cols] = self.lu.solve(B[:, cols])

        halves = [slice(0, h), slice(h, B.shape[1])]
        if pool is None:
            for cols in halves:
                solve(cols)
        else:
            list(pool.map(solve, halves))
        X *= sq
        return X
