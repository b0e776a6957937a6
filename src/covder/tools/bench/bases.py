"""Task 3 and 5: ``ScalarBasis``, ``VectorBasis`` and the direct 1-form solve
(``bases.csv``), and ``nabla_u_matrix`` on those bases (``nabla_u.csv``).

The ``_w_*`` functions are the workers (module-level: spawned processes import them).
"""

from __future__ import annotations

import contextlib
import logging
from collections.abc import Iterable

import numpy as np
import pandas as pd

from covder.core.resources import Measurement, measure
from covder.tools.bench.runner import NAN, Runner, loadavg, progress, safe_run, sphere_fields

__all__ = ["bench_bases", "bench_nabla_u", "nabla_rows", "basis_row"]


class _LogCapture(logging.Handler):
    def __init__(self) -> None:
        super().__init__(logging.INFO)
        self.records: list[logging.LogRecord] = []

    def emit(self, record: logging.LogRecord) -> None:
        self.records.append(record)


def _vector_basis_split(records: list[logging.LogRecord]) -> tuple[float, float]:
    """(eigen, sharp) seconds from VectorBasis's log lines, each the best over the
    runs (as the row's time is), NaN if none is found."""
    parts = []
    for r in records:
        if str(r.msg).startswith("VectorBasis(") and isinstance(r.args, tuple):
            with contextlib.suppress(IndexError, TypeError, ValueError):
                parts.append((float(r.args[2]), float(r.args[3])))
    if not parts:
        return float("nan"), float("nan")
    return min(p[0] for p in parts), min(p[1] for p in parts)


def _w_bases(level: int, n_vector: int, n_scalar: int, nabla_u: bool = False) -> dict:
    """``ScalarBasis(mesh, n_scalar)``, then ``VectorBasis(mesh, n_vector)`` given that
    scalar basis for its reduced operators, then (optionally) ``nabla_u_matrix``: one
    worker per level, a separate peak reset for each measurement."""
    from covder.reduced.basis import ScalarBasis, VectorBasis
    from covder.reduced.operators import nabla_u_matrix

    mesh, U, _V = sphere_fields(level)
    s = measure(lambda: ScalarBasis(mesh, n_scalar), keep=True)
    scalar = s.result
    s.result = None
    cap = _LogCapture()
    logger = logging.getLogger("covder.reduced.basis")
    old_level = logger.level
    logger.addHandler(cap)
    logger.setLevel(logging.INFO)
    try:
        b = measure(lambda: VectorBasis(mesh, n_vector, scalar=scalar), keep=True)
    finally:
        logger.removeHandler(cap)
        logger.setLevel(old_level)
    basis = b.result
    b.result = None
    eigen_s, sharp_s = _vector_basis_split(cap.records)
    out = {"faces": mesh.n_faces, "scalar": s, "basis": b, "eigen_s": eigen_s,
           "sharp_s": sharp_s, "eigenvalues": np.asarray(basis.eigenvalues)}
    if nabla_u:
        # the first call also computes (and caches) the fields' scalar coefficients
        out["nabla_first"] = measure(lambda: nabla_u_matrix(basis, U), repeat=False)
        out["nabla_warm"] = measure(lambda: nabla_u_matrix(basis, U))
    return out


def _w_laplacian1_direct(level: int, size: int) -> dict:
    """The 1-form spectrum by one shift-invert Lanczos (``scipy.sparse.linalg.eigsh``)
    on the edge pencil ``(K1, M1) = dec.laplacian1_pencil``: k = size, sigma = -0.01 /
    area, which='LM', with the factorisation (SuperLU, symmetric mode), ncv, v0 and
    tol of the library's main Lanczos solve, but no completeness check. Timed with
    the pencil assembly."""
    import scipy.linalg as sla
    import scipy.sparse as sp
    import scipy.sparse.linalg as spla

    from covder.core import dec
    from covder.shapes import icosphere

    mesh = icosphere(level)

    def solve():
        K1, M1 = dec.laplacian1_pencil(mesh)
        n = K1.shape[0]
        if size >= n - 1:
            return sla.eigh(K1.toarray(), M1.toarray(), eigvals_only=True)[:size]
        sigma = -0.01 / mesh.total_area
        lu = spla.splu(sp.csc_matrix(K1 - sigma * M1), permc_spec="COLAMD",
                       diag_pivot_thresh=0.0, options={"SymmetricMode": True})
        opinv = spla.LinearOperator(K1.shape, matvec=lu.solve, dtype=np.float64)
        v0 = np.random.default_rng(7).standard_normal(n)
        w, _X = spla.eigsh(K1, k=size, M=M1, sigma=sigma, which="LM", OPinv=opinv, v0=v0,
                           ncv=min(n, max(2 * size + 1, size + 32)), tol=1e-10)
        return np.sort(w)

    m = measure(solve, keep=True)
    w = np.asarray(m.result)
    m.result = None
    return {"faces": mesh.n_faces, "edges": mesh.n_edges, "solve": m, "eigenvalues": w}



def basis_row(task: str, level: int, faces: int, size: int, m: Measurement, **extra) -> dict:
    """One row of the bases / eigensolvers tables: the measurement of ``task`` at
    ``level`` (``size`` fields), ``extra`` columns, and the load average now."""
    return {"task": task, "level": level, "faces": faces, "size": size,
            "seconds": m.seconds, "runs": m.runs, "peak_mb": m.peak_mb,
            "children_peak_mb": m.children_peak_mb, **extra, "loadavg": loadavg()}


def bench_bases(levels: Iterable[int] = (4, 5, 6), direct_levels: Iterable[int] = (4, 5),
                n_vector: int = 300, n_scalar: int = 100, runner: Runner | None = None,
                nabla_u: bool = False) -> pd.DataFrame:
    """Task 3: ``ScalarBasis(mesh, n_scalar)``, ``VectorBasis(mesh, n_vector)`` (given
    that scalar basis) and the direct 1-form solve (k = n_vector) per level, as one
    long table (``task``: ``scalar_basis``, ``vector_basis``, ``laplacian1_direct``).
    VectorBasis rows also give the library's own eigen / sharp split (``eigen_s``,
    ``sharp_s``, from its log); direct rows give ``direct_over_split`` (direct time /
    VectorBasis time at that level), the largest relative eigenvalue difference to
    the split solve and the number of eigenvalues that differ by more than 1e-6
    (``eig_mismatches``: eigenvalues Lanczos missed in the sphere's clusters).

    ``nabla_u`` True also measures ``nabla_u_matrix`` on each VectorBasis in the same
    worker (task 5: rows ``nabla_u_matrix_first``, the first call, which also computes
    the fields' scalar coefficients, and ``nabla_u_matrix``, warm).
    """
    runner = runner or Runner()
    rows: list[dict] = []
    split: dict[int, tuple[float, np.ndarray]] = {}
    for L in levels:
        r = safe_run(runner, "bases", L, _w_bases, level=L, n_vector=n_vector,
                  n_scalar=n_scalar, nabla_u=nabla_u)
        if not r:
            continue
        progress(f"ScalarBasis({n_scalar})", L, r["scalar"])
        rows.append(basis_row("scalar_basis", L, r["faces"], n_scalar, r["scalar"]))
        progress(f"VectorBasis({n_vector})", L, r["basis"],
                  f"[eigen {r['eigen_s']:.2f} s, sharp {r['sharp_s']:.2f} s]")
        split[L] = (r["basis"].seconds, r["eigenvalues"])
        rows.append(basis_row("vector_basis", L, r["faces"], n_vector, r["basis"],
                               eigen_s=r["eigen_s"], sharp_s=r["sharp_s"]))
        if nabla_u:
            progress("nabla_u_matrix (first call)", L, r["nabla_first"])
            progress("nabla_u_matrix", L, r["nabla_warm"])
            rows.append(basis_row("nabla_u_matrix_first", L, r["faces"], n_vector,
                                   r["nabla_first"]))
            rows.append(basis_row("nabla_u_matrix", L, r["faces"], n_vector,
                                   r["nabla_warm"]))
    for L in direct_levels:
        d = safe_run(runner, "laplacian1_direct", L, _w_laplacian1_direct, level=L, size=n_vector)
        if not d:
            continue
        extra = {"direct_over_split": NAN, "max_rel_eig_diff": NAN, "eig_mismatches": NAN}
        if L in split:
            t_split, w_split = split[L]
            extra["direct_over_split"] = d["solve"].seconds / t_split
            k = min(w_split.size, d["eigenvalues"].size)
            w = d["eigenvalues"][:k]
            rel = np.abs(w - w_split[:k]) / np.abs(w_split[:k])
            extra["max_rel_eig_diff"] = float(rel.max())
            extra["eig_mismatches"] = int(np.sum(rel > 1e-6))
        progress(f"laplacian1 direct eigsh k={n_vector}", L, d["solve"],
                  f"[{d['edges']} edges, direct/split {extra['direct_over_split']:.2f}, "
                  f"{extra['eig_mismatches']} eigenvalues differ]")
        rows.append(basis_row("laplacian1_direct", L, d["faces"], n_vector, d["solve"],
                               edges=d["edges"], **extra))
    cols = ["task", "level", "faces", "size", "seconds", "runs", "peak_mb", "children_peak_mb",
            "eigen_s", "sharp_s", "edges", "direct_over_split", "max_rel_eig_diff",
            "eig_mismatches", "loadavg"]
    return pd.DataFrame(rows).reindex(columns=cols)


def bench_nabla_u(levels: Iterable[int] = (4, 5, 6), n_vector: int = 300,
                  runner: Runner | None = None, n_scalar: int = 100) -> pd.DataFrame:
    """Task 5 on its own: ``nabla_u_matrix(basis, U)`` (U the rotation field) for a
    ``VectorBasis(mesh, n_vector)`` with a ``ScalarBasis(mesh, n_scalar)`` (both built
    in the worker first; see :func:`bench_bases`)."""
    return nabla_rows(bench_bases(levels, (), n_vector, n_scalar, runner, nabla_u=True))


def nabla_rows(bases: pd.DataFrame) -> pd.DataFrame:
    """The task-5 rows of a :func:`bench_bases` table, as their own table."""
    sel = bases["task"].astype(str).str.startswith("nabla_u_matrix")
    return bases.loc[sel, ["task", "level", "faces", "size", "seconds", "runs", "peak_mb",
                           "loadavg"]].reset_index(drop=True)
