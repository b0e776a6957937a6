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
    independent: on two or more cores they run side by side, and a slice running
    alone runs its solves and reorthogonalisation in two halves side by side (see
    *Threads*). The Lanczos basis is kept in column chunks and never copied; at a
    million unknowns it is kept on disk (*Memory*).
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
cores), each with single-threaded BLAS; SuperLU and BLAS release the GIL. A slice
with threads to spare (one pencil, one slice) splits its block solves by columns and
its Gram–Schmidt passes, Ritz vectors and Rayleigh–Ritz products by rows into two
fixed halves, so the bits are the same with one thread or two.

Memory
------
A slice holds its Lanczos basis (about 2.2 to 4.3 vectors per eigenpair), its LDLᵀ
factor and its Ritz vectors. Slices run side by side only while their estimated
working sets fit in ``slicing.WORKSPACE_BYTES`` or in the size of the result,
whichever is larger. A pencil whose single-slice basis would exceed that budget
plus the result's size once more (a million unknowns) spills: its full basis
chunks go to an unlinked temporary file and are read back (``preadv``, not a
memory map, so they leave the resident set) whenever the basis is streamed, its
factor is released before the Ritz vectors are formed, and its Ritz vectors go to
disk once the final Rayleigh–Ritz matrices are known, before the result is
allocated; the arithmetic, and so the bits, are those of the in-memory run. The
final Rayleigh–Ritz step goes row block by row block, so beyond the slices'
vectors it allocates only the result.

Determinism
-----------
Eigenpairs are ordered by eigenvalue. Within a cluster of (numerically) equal
eigenvalues — the icosphere's clusters are exact multiplicities forced by its
symmetry — the solver's arbitrary rotation is replaced by a canonical basis: the
cluster's projector applied to a fixed family of smooth probe functions of
position, orthonormalised in order. Each vector then gets the sign that makes its
inner product with a fixed smooth probe positive. Random start blocks are seeded
and BLAS runs single-threaded inside the solver, so reruns are bit-identical.

Modules
-------
:mod:`~covder.reduced.eigensolver.job` (the problem, :class:`EigenJob`),
:mod:`~covder.reduced.eigensolver.pencil` (the shifted pencil, its LDLᵀ factor and
inertia), :mod:`~covder.reduced.eigensolver.lanczos` (block Lanczos),
:mod:`~covder.reduced.eigensolver.slicing` (the slices and their threads),
:mod:`~covder.reduced.eigensolver.canonical` (*Determinism*, the final Rayleigh–Ritz
step), :mod:`~covder.reduced.eigensolver.arpack` (the ARPACK and dense solvers) and
:mod:`~covder.reduced.eigensolver.memory` (the peak-memory model by which the bases
refuse, before any work, a size the machine cannot hold).
The tunables (SLICE_SIZE, SHIFT_STEP, …) live in the submodule that reads them.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray
from threadpoolctl import threadpool_limits

from covder.reduced.eigensolver.arpack import arpack_eigenpairs, dense_eigenpairs
from covder.reduced.eigensolver.canonical import canonical_rotation, cluster_ranges, finish
from covder.reduced.eigensolver.job import CLUSTER_RTOL, EigenJob
from covder.reduced.eigensolver.pencil import count_eigenvalues_below
from covder.reduced.eigensolver.slicing import sliced_eigenpairs

__all__ = [
    "SOLVERS",
    "smallest_eigenpairs",
    "smallest_eigenpairs_many",
    "count_eigenvalues_below",
    "EigenJob",
    "CLUSTER_RTOL",
    "cluster_ranges",
    "canonical_rotation",
    "DENSE_FRACTION",
    "DENSE_MAX",
    "TOL_LANCZOS",
    "TOL_ARPACK",
]

SOLVERS = ("auto", "lanczos", "arpack", "dense")
#: problems with at most this many unknowns are solved densely
DENSE_MAX = 600
#: and so are problems asking for at least 1 / DENSE_FRACTION of their spectrum: the
#: lowest slice (twice as wide, with a margin for clusters) can then reach the top of
#: the spectrum, where a Krylov space of the whole pencil cannot be deflated (300 of
#: a 642-vertex sphere's P1 pencil: 641 of 642 found in the one slice)
DENSE_FRACTION = 4
#: default relative residual of a Ritz pair of the shifted operator: the block Lanczos
#: method converges fast at the end, so 1e-12 costs few vectors more than 1e-10 and
#: makes the eigenvectors of different runs (other k, other slices) agree to ~1e-13
TOL_LANCZOS = 1e-12
#: ARPACK's tolerance (the baseline, as it always ran)
TOL_ARPACK = 1e-10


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
    """The ``k`` smallest eigenpairs of the symmetric pencil ``K x = λ M x``.

    K is positive semidefinite (a DEC or cotan stiffness), M diagonal positive (a
    lumped mass); the eigenpairs are M-orthonormal, ordered, with degenerate clusters
    canonicalised and signs fixed (module docstring, *Determinism*).

    Parameters
    ----------
    K, M : (n, n) sparse
        Stiffness and diagonal mass.
    k : int
        How many eigenpairs, 1 ≤ k ≤ n.
    scale : float
        A typical eigenvalue magnitude (1 / area for the surface Laplacians, units
        1 / length²): it sets the shift below the spectrum.
    points : (n, 3) float64, optional
        Positions of the unknowns, for the canonicalising probes.
    tol : float, optional
        Relative residual of each eigenpair of the shift-inverted operator (None:
        :data:`TOL_LANCZOS` for the default solver, :data:`TOL_ARPACK` for ARPACK).
    solver : str
        One of :data:`SOLVERS`.

    Returns
    -------
    eigenvalues : (k,) float64
        Nondecreasing, units those of K / M.
    eigenvectors : (n, k) float64
        ``Xᵀ M X = I``.

    Raises
    ------
    ValueError
        On an unknown solver, K and M of different shapes, k out of range, or M not
        diagonal positive.

    Examples
    --------
    >>> import numpy as np
    >>> from covder.core import dec
    >>> from covder.shapes import icosphere
    >>> mesh = icosphere(2)
    >>> K, M = dec.laplacian2_pencil(mesh, "circumcentric")
    >>> w, X = smallest_eigenpairs(K, M, 9, scale=1 / mesh.total_area,
    ...                            points=mesh.barycenters)
    >>> X.shape, bool(abs(w[0]) < 1e-9), w[1:].round(2)
    ((320, 9), True, array([2.05, 2.05, 2.05, 6.09, 6.09, 6.09, 6.09, 6.09]))
    >>> np.allclose(X.T @ M @ X, np.eye(9))
    True
    """
    return smallest_eigenpairs_many([EigenJob(K, M, k, scale, points)], tol=tol,
                                    solver=solver)[0]


def smallest_eigenpairs_many(
    jobs: list[EigenJob], *, tol: float | None = None, solver: str = "auto"
) -> list[tuple[NDArray[np.float64], NDArray[np.float64]]]:
    """:func:`smallest_eigenpairs` for several pencils at once (the vertex and face
    problems of a VectorBasis), sharing the solver's threads.

    Parameters
    ----------
    jobs : list of EigenJob
        The pencils and how many eigenpairs of each.
    tol, solver
        As for :func:`smallest_eigenpairs`.

    Returns
    -------
    list of (eigenvalues, eigenvectors)
        One pair per job, in order: (k,) and (n, k) float64.

    Raises
    ------
    ValueError
        As :func:`smallest_eigenpairs`, for any job.

    Examples
    --------
    >>> from covder.core import dec
    >>> from covder.shapes import icosphere
    >>> mesh = icosphere(2)
    >>> K0, M0 = dec.laplacian0_pencil(mesh, "circumcentric")
    >>> K2, M2 = dec.laplacian2_pencil(mesh, "circumcentric")
    >>> out = smallest_eigenpairs_many([
    ...     EigenJob(K0, M0, 4, 1 / mesh.total_area, mesh.vertices),
    ...     EigenJob(K2, M2, 4, 1 / mesh.total_area, mesh.barycenters)])
    >>> [X.shape for _, X in out]
    [(162, 4), (320, 4)]
    """
    if solver not in SOLVERS:
        raise ValueError(f"solver must be one of {SOLVERS}; got {solver!r}")
    for job in jobs:
        _check_job(job)
    # ARPACK's and SuperLU's many small BLAS-2 calls run several times slower with
    # threaded OpenBLAS on two cores; single-threaded BLAS also makes reruns
    # bit-identical whatever the machine's core count
    with threadpool_limits(1, user_api="blas"):
        return _solve_jobs(jobs, tol, solver)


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


def _solve_jobs(jobs: list[EigenJob], tol: float, solver: str) -> list[tuple[NDArray, NDArray]]:
    results: list = [None] * len(jobs)
    sliced = []
    for i, job in enumerate(jobs):
        n, k = job.K.shape[0], int(job.k)
        use = solver
        if solver == "auto":
            use = "dense" if (n <= DENSE_MAX or k * DENSE_FRACTION >= n) else "lanczos"
        if use == "dense" or k >= n - 1:
            results[i] = finish(job, *dense_eigenpairs(job))
        elif use == "arpack":
            results[i] = finish(job, *arpack_eigenpairs(job, TOL_ARPACK if tol is None else tol))
        else:
            sliced.append(i)
    if sliced:
        tol = TOL_LANCZOS if tol is None else tol
        for i, r in zip(sliced, sliced_eigenpairs([jobs[i] for i in sliced], tol), strict=True):
            results[i] = r
    return results
