"""Spectrum slicing (:mod:`covder.reduced.eigensolver`, *Solvers*): the interval that
holds the wanted eigenvalues is cut into slices whose eigenvalue counts are exact
(Sylvester's inertia at every boundary), and each slice is solved by block Lanczos
around its own shift, side by side in ``COVDER_THREADS`` threads (*Threads*)."""

from __future__ import annotations

import logging
import os
import threading
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np
from numpy.typing import NDArray

from covder.reduced.eigensolver.canonical import rayleigh_ritz
from covder.reduced.eigensolver.job import EigenJob
from covder.reduced.eigensolver.lanczos import CHUNK, block_lanczos
from covder.reduced.eigensolver.pencil import Pencil

log = logging.getLogger(__name__)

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
#: at least this many slices over all the pencils solved together (a constant, not the
#: core count, so the result does not depend on it). One: a slice's solves,
#: reorthogonalisation and Ritz vectors run in two halves side by side, so one wide
#: lowest slice keeps two cores busy with fewer Lanczos vectors and factorisations
#: than two slices (the sphere's lowest 225: 488 vectors against 344 + 352)
MIN_SLICES = 1
#: default working memory (Lanczos bases, factors, Ritz vectors; ``COVDER_WORKSPACE``
#: overrides it, :func:`workspace_bytes`) that slices running side by
#: side may hold: slices run at once only while their estimates fit in this or in the
#: size of the eigenvectors returned, whichever is larger (a million unknowns: one at
#: a time, spilled to disk: spills_to_disk). The result does not depend on it: each
#: slice is computed the same way, in memory or spilled.
WORKSPACE_BYTES = 2 * 1024**3
#: Lanczos vectors per eigenpair of a slice, for the memory estimate (measured: 2.4 in
#: the lowest slice, up to 4.3 in an interior one)
VECTORS_PER_PAIR = 4.5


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


def sliced_eigenpairs(jobs: list[EigenJob], tol: float) -> list[tuple[NDArray, NDArray]]:
    """The eigenpairs of every job (M-orthonormal, canonical, signs fixed) by spectrum
    slicing with relative Ritz residual ``tol``, all slices in one thread pool."""
    t0 = time.perf_counter()
    nthreads = _threads()
    with ThreadPoolExecutor(nthreads) as pool:
        pencils = list(pool.map(Pencil, jobs))
        plans = _plan_slices(pencils, pool)
        t1 = time.perf_counter()
        spills = [spills_to_disk(p, pencils) for p in pencils]
        tasks = [(j, s, b[s], b[s + 1], c[s]) for j, (b, c) in enumerate(plans)
                 for s in range(len(c))]
        gate = threading.BoundedSemaphore(_concurrency(pencils, tasks, nthreads))

        # every slice runs its halves in two threads when there are two cores: slices
        # of unequal size (a VectorBasis's vertex and face pencils) then share the
        # cores until the smaller one ends, and the larger one has both after it
        def run(task: tuple) -> tuple[NDArray, NDArray]:
            spill = spills[task[0]]
            with gate:
                if nthreads < 2:
                    return _slice_task(pencils[task[0]], *task[2:5], task[1], tol, None,
                                       spill)
                with ThreadPoolExecutor(2) as halves:
                    return _slice_task(pencils[task[0]], *task[2:5], task[1], tol, halves,
                                       spill)

        # largest slices first, so that the threads finish together; each slice is
        # solved in one thread with single-threaded BLAS, so the result does not
        # depend on the number of threads
        order = sorted(range(len(tasks)), key=lambda i: (-tasks[i][4], i))
        futures = {i: pool.submit(run, tasks[i]) for i in order}
        done = [futures[i].result() for i in range(len(tasks))]
        del futures
        t2 = time.perf_counter()
        out = []
        for jid, (job, p) in enumerate(zip(jobs, pencils, strict=True)):
            parts = [done[i][1] for i, t in enumerate(tasks) if t[0] == jid]
            count = sum(done[i][0].size for i, t in enumerate(tasks) if t[0] == jid)
            for i, t in enumerate(tasks):  # the parts are held by `parts` alone
                if t[0] == jid:
                    done[i] = None
            out.append(rayleigh_ritz(job, p, parts, pool, spill=spills[jid]))
            del parts
            log.info("eigensolve: %d eigenpairs of a %d-unknown pencil in %d slice(s)%s",
                     count, p.n, len(plans[jid][1]),
                     ", spilled to disk" if spills[jid] else "")
    log.info("eigensolve: plan %.2f s, slices %.2f s, Rayleigh-Ritz %.2f s (%d threads)",
             t1 - t0, t2 - t1, time.perf_counter() - t2, nthreads)
    return out


def _concurrency(pencils: list[Pencil], tasks: list[tuple], nthreads: int) -> int:
    """How many slices may run side by side: as many as the threads, while the
    estimated working sets of that many of the largest fit the budget
    (:func:`workspace_bytes` or the eigenvectors returned, whichever is larger)."""
    if any(spills_to_disk(p, pencils) for p in pencils):
        return 1
    need = max(_slice_bytes(pencils[t[0]], t[4]) for t in tasks)
    return max(1, min(nthreads, int(_budget(pencils) // need)))


def _budget(pencils: list[Pencil]) -> int:
    """Working memory the slices may hold at once: :func:`workspace_bytes` or the size
    of the eigenvectors returned, whichever is larger."""
    return max(workspace_bytes(), sum(8 * p.n * p.k for p in pencils))


_UNITS = {"": 1, "b": 1, "k": 1024, "kb": 1024, "kib": 1024, "m": 1024**2, "mb": 1024**2,
          "mib": 1024**2, "g": 1024**3, "gb": 1024**3, "gib": 1024**3}


def workspace_bytes() -> int:
    """The eigensolver's workspace budget in bytes: ``COVDER_WORKSPACE`` if set, else
    :data:`WORKSPACE_BYTES`.

    The budget decides how many spectrum slices run side by side and whether a slice's
    Lanczos basis is kept on disk (:func:`spills_to_disk`); each slice is computed the
    same way either way, so it never changes the eigenpairs, only the time and the
    peak memory. Raise it on a machine with memory to spare (at a million unknowns
    and k = 200-400, ``6G`` keeps the Lanczos bases in memory); the default keeps a
    basis's peak near the size of what it returns.

    Returns
    -------
    int
        Bytes (``COVDER_WORKSPACE`` is a number of bytes, or with a unit: ``512M``,
        ``8G``, ``8GiB``; binary units).

    Raises
    ------
    ValueError
        When ``COVDER_WORKSPACE`` is not a non-negative size.

    Examples
    --------
    >>> import os
    >>> os.environ["COVDER_WORKSPACE"] = "8G"
    >>> workspace_bytes() == 8 * 1024**3
    True
    >>> del os.environ["COVDER_WORKSPACE"]
    >>> workspace_bytes() == WORKSPACE_BYTES
    True
    """
    env = os.environ.get("COVDER_WORKSPACE", "").strip()
    if not env:
        return WORKSPACE_BYTES
    num = env.rstrip("bBiIkKmMgG")
    unit = env[len(num):].strip().lower()
    try:
        value = float(num)
        if unit not in _UNITS or not np.isfinite(value) or value < 0:
            raise ValueError
    except ValueError:
        raise ValueError(f"COVDER_WORKSPACE must be a size in bytes such as 2G, 512M or "
                         f"2147483648; got {env!r}") from None
    return int(value * _UNITS[unit])


def spills_to_disk(p: Pencil, pencils: list[Pencil]) -> bool:
    """Whether the pencil's slices keep their Lanczos bases and, for the final
    Rayleigh–Ritz step, their Ritz vectors on disk: when one slice's basis for all
    k pairs would exceed the budget plus the size of the result once more (a
    million unknowns, k = 200). Slicing instead would cost a factorisation and its
    inertia count per slice, tens of seconds each there, and interior slices need
    more vectors per eigenpair; streaming the basis from the page cache costs a
    copy per pass."""
    basis = 8.0 * p.n * VECTORS_PER_PAIR * p.k
    return bool(basis > _budget(pencils) + 16 * p.n * p.k)


def _slice_bytes(p: Pencil, count: int) -> int:
    """Estimated peak bytes of one slice: its Lanczos basis, its Ritz vectors and its
    factor (SuperLU: 8-byte values and about 4 bytes of indices an entry)."""
    vectors = VECTORS_PER_PAIR * count + CHUNK
    return int(8 * p.n * (vectors + count) + 12 * p.factor_nnz)


def _plan_slices(pencils: list[Pencil], pool: ThreadPoolExecutor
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
    Lanczos vectors per eigenpair than an interior slice (the docs' Performance page)."""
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


def _bracket(p: Pencil, lo: float, hi: float, nu: int, want_lo: int, want_hi: int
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


def _slice_task(p: Pencil, a: float, b: float, count: int, seed: int, tol: float,
                pool: ThreadPoolExecutor | None = None, spill: bool = False):
    """All ``count`` eigenpairs with a ≤ λ < b, in the pencil's ordering; missed
    copies of repeated eigenvalues are recovered by restarting the Lanczos
    process deflated against the pairs already found. ``pool``: two threads for the
    halves of the Lanczos steps (the same bits without); ``spill``: the Lanczos
    basis on disk and the factor released before the Ritz vectors (:func:`block_lanczos`)."""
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
        f = f.refactor()
        l_new, Y = block_lanczos(f, a, b, need, seed=1000 * seed + attempt, tol=tol,
                                 locked=Y, pool=pool, spill=spill)
        if l_new.size == 0:
            break
        lam = np.concatenate([lam, l_new])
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
