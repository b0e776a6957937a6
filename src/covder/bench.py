"""Timing and memory benchmarks of covder, with adobe-lagrange and potpourri3d as peers.

Run ``python -m covder.bench`` (the full sweep, about ten minutes on two cores) or
``python -m covder.bench --quick`` (small meshes, a smoke run). Everything is written
to ``--out`` (default ``results/bench``), atomically:

``covariant_derivative.csv``
    Task 1 + 2: full-resolution ∇̃_U V in covder (assembly of the F×F sparse D̃_U,
    the apply ``P (D̃_U V)``, and the public ``covariant_derivative(..., n_scalar=None)``
    end to end) against lagrange's ``DifferentialOperators.covariant_derivative()``
    on icosphere levels 3..7.
``bases.csv``
    Task 3: ``VectorBasis(mesh, 300)``, ``ScalarBasis(mesh, 100)`` and the direct
    shift-invert solve of the 1-form pencil ("split vs direct").
``eigensolvers.csv``
    Issue 11: ``ScalarBasis(mesh, 200)`` and ``VectorBasis(mesh, 300)`` with the
    default spectrum-slicing solver against the ARPACK path and the textbook
    ``eigsh`` call on the same pencil, in one process per level, with speed-ups and
    eigenvalue differences.
``nabla_u.csv``
    Task 5: ``nabla_u_matrix(basis, U)`` for the 300-field bases of task 3 (measured in
    the same worker process, right after the basis is built).
``peers.csv``
    Task 4: potpourri3d's vector heat solver (connection Laplacian, transport) and
    lagrange's connection Laplacian.
``scaling.png``, ``README.md``
    Log-log time and peak memory against face count; the method and the tables.

Method
------
Time: ``time.perf_counter`` around one call; a call under one second is repeated
three times and the best is kept (``runs`` says how many ran), slower calls run once.

Memory: every (task, tool, level) runs in a fresh worker process (multiprocessing
``spawn``; the exception: per level, ScalarBasis, then VectorBasis given that scalar
basis, then nabla_u_matrix share one worker, so the costly bases are built once).
After the imports and the setup (mesh, input fields, prebuilt operators) the worker
collects garbage, returns free heap to the OS (``malloc_trim``), resets the
kernel's RSS high-water mark (``echo 5 > /proc/self/clear_refs``) and records the
resident set size as the baseline. ``peak_mb`` is the high-water mark after the call
(``VmHWM``, the value ``getrusage(RUSAGE_SELF).ru_maxrss`` reports) minus that
baseline, in MiB. It includes memory allocated by C/C++ code (lagrange, potpourri3d,
SuperLU), which tracemalloc would miss. Processes forked by the task (the parallel
eigen-solves inside ``VectorBasis``) are reported separately in ``children_peak_mb``:
the largest child's high-water mark (``RUSAGE_CHILDREN``) above the same baseline.
"""

from __future__ import annotations

import argparse
import contextlib
import ctypes
import gc
import logging
import multiprocessing as mp
import os
import platform
import resource
import sys
import time
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from functools import partial
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from .io import atomic_path

__all__ = [
    "Runner",
    "Measurement",
    "measure",
    "bench_covariant_derivative",
    "bench_bases",
    "bench_eigensolvers",
    "bench_nabla_u",
    "bench_peers",
    "plot_scaling",
    "write_csv",
    "main",
    "FULL",
    "QUICK",
]

#: a call faster than this is repeated and the best of ``REPEATS`` is kept
FAST_S = 1.0
REPEATS = 3
MEMORY_METHOD = (
    "peak RSS above the post-setup baseline in a fresh spawned process "
    "(/proc/self/clear_refs reset, VmHWM = ru_maxrss), MiB"
)


# =========================================================================== measuring
@dataclass
class Measurement:
    """One timed call: best wall time over ``runs`` calls, peak memory in MiB."""

    seconds: float
    runs: int
    peak_mb: float
    children_peak_mb: float
    result: Any = None


def _proc_status_kib(field: str) -> int | None:
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith(field + ":"):
                    return int(line.split()[1])
    except OSError:
        pass
    return None


def _malloc_trim() -> None:
    with contextlib.suppress(OSError, AttributeError):
        ctypes.CDLL("libc.so.6").malloc_trim(0)


def _reset_peak() -> bool:
    """Reset this process's RSS high-water mark to its current RSS (Linux >= 4.0)."""
    try:
        with open("/proc/self/clear_refs", "w") as fh:
            fh.write("5")
        return True
    except OSError:
        return False


def _self_peak_kib() -> int:
    hwm = _proc_status_kib("VmHWM")
    return hwm if hwm is not None else resource.getrusage(resource.RUSAGE_SELF).ru_maxrss


def measure(fn: Callable[[], Any], *, keep: bool = False, repeat: bool = True) -> Measurement:
    """Time ``fn()`` and record its peak memory above the current resident set.

    The first call's result is dropped before the next call, so repeats do not stack
    up memory. ``keep`` returns the last result in ``Measurement.result``; ``repeat``
    False forces a single run (for calls whose first run differs, e.g. cold caches).
    """
    gc.collect()
    _malloc_trim()
    if _reset_peak():
        base = _proc_status_kib("VmRSS") or 0
    else:  # no reset: the setup's own peak is the floor (a lower bound on the task's)
        base = _self_peak_kib()
    times: list[float] = []
    result = None
    n = 1
    while len(times) < n:
        result = None
        t0 = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - t0)
        if len(times) == 1 and repeat and times[0] < FAST_S:
            n = REPEATS
    peak = max(0, _self_peak_kib() - base) / 1024.0
    child = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    child_mb = max(0, child - base) / 1024.0 if child else 0.0
    return Measurement(min(times), len(times), peak, child_mb, result if keep else None)


class Runner:
    """Runs worker functions: ``"fresh"`` (a new spawned process per call, the
    default), ``"reuse"`` (one spawned worker for all calls; the peak reset keeps the
    memory numbers meaningful) or ``"inline"`` (this process; for tests)."""

    MODES = ("fresh", "reuse", "inline")

    def __init__(self, mode: str = "fresh") -> None:
        if mode not in self.MODES:
            raise ValueError(f"Runner mode must be one of {self.MODES}; got {mode!r}")
        self.mode = mode
        self._pool: ProcessPoolExecutor | None = None

    def _new_pool(self) -> ProcessPoolExecutor:
        return ProcessPoolExecutor(1, mp_context=mp.get_context("spawn"))

    def __call__(self, fn: Callable[..., dict], /, **kwargs) -> dict:
        if self.mode == "inline":
            return fn(**kwargs)
        if self.mode == "fresh":
            with self._new_pool() as pool:
                return pool.submit(fn, **kwargs).result()
        if self._pool is None:
            self._pool = self._new_pool()
        try:
            return self._pool.submit(fn, **kwargs).result()
        except BrokenProcessPool:
            self._pool = None
            raise

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown()
            self._pool = None

    def __enter__(self) -> Runner:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def _progress(task: str, level: int, m: Measurement | float | None, extra: str = "") -> None:
    if m is None:
        txt = "      failed"
    elif isinstance(m, Measurement):
        txt = f"{m.seconds:10.4f} s  peak {m.peak_mb:8.1f} MiB  ({m.runs} run{'s' * (m.runs > 1)})"
    else:
        txt = f"{m:10.4f} s"
    print(f"[bench] {task:34s} level {level}  {txt} {extra}", file=sys.stderr, flush=True)


def _safe(runner: Runner, label: str, level: int, fn: Callable[..., dict], /,
          **kwargs) -> dict | None:
    """Run a worker; on failure print the error and return None (the row gets NaN)."""
    try:
        return runner(fn, **kwargs)
    except Exception as exc:  # a peer may be missing, a worker may be killed
        print(f"[bench] {label} level {level} FAILED: {type(exc).__name__}: {exc}",
              file=sys.stderr, flush=True)
        return None


# =========================================================================== workers
# Module-level so that spawned processes can import them. Each returns plain data.
def _sphere(level: int):
    from . import analytic as an
    from .shapes import icosphere

    mesh = icosphere(level)
    U = an.sample_face_field(mesh, an.UNIT_SPHERE, an.rotation_field())
    V = an.sample_face_field(mesh, an.UNIT_SPHERE, an.linear_gradient_field())
    return mesh, U, V


def _w_covder_covariant(level: int) -> dict:
    from . import operators as op
    from .mesh import Mesh

    mesh, U, V = _sphere(level)
    asm = measure(lambda: op.directional_derivative(mesh, U), keep=True)
    D = asm.result
    asm.result = None
    # the apply step of covariant_derivative(n_scalar=None), with D prebuilt
    app = measure(lambda: mesh.project_to_faces(D @ V))
    nnz = int(D.nnz)
    D = None  # free it before the end-to-end call
    tot = measure(lambda: op.covariant_derivative(mesh, U, V, n_scalar=None))
    # from arrays, like a peer: Mesh construction (validation, topology, geometry)
    # alone, then Mesh + covariant_derivative(n_scalar=None)
    Vx = np.array(mesh.vertices, dtype=np.float64)
    Fx = np.array(mesh.faces, dtype=np.int64)
    build = measure(lambda: Mesh(Vx, Fx))
    full = measure(lambda: op.covariant_derivative(Mesh(Vx, Fx), U, V, n_scalar=None))
    return {"faces": mesh.n_faces, "assembly": asm, "apply": app, "total": tot, "nnz": nnz,
            "mesh": build, "from_arrays": full}


def _lagrange_ops(level: int):
    import lagrange  # before pymeshlab (conflicting TBB builds)

    from .shapes import icosphere

    mesh = icosphere(level)
    V = np.array(mesh.vertices, dtype=np.float64)
    F = np.array(mesh.faces, dtype=np.uint32)

    def build():
        lm = lagrange.SurfaceMesh()
        lm.add_vertices(V)
        lm.add_triangles(F)
        return lagrange.polyddg.DifferentialOperators(lm), lm

    setup = measure(build, keep=True)
    ops, lm = setup.result
    setup.result = None
    return mesh, ops, lm, setup


def _w_lagrange_covariant(level: int) -> dict:
    mesh, ops, _lm, setup = _lagrange_ops(level)
    m = measure(lambda: ops.covariant_derivative(), keep=True)
    shape, nnz = m.result.shape, int(m.result.nnz)
    m.result = None
    ops = _lm = None
    import lagrange

    # from arrays, the peer of covder's Mesh + covariant_derivative: SurfaceMesh,
    # DifferentialOperators, covariant_derivative() and one apply, to a (2V,) vector of
    # per-vertex tangent coordinates (its values do not change the cost)
    V = np.array(mesh.vertices, dtype=np.float64)
    F = np.array(mesh.faces, dtype=np.uint32)
    x = np.random.default_rng(0).normal(size=shape[1])

    def from_arrays():
        lm = lagrange.SurfaceMesh()
        lm.add_vertices(V)
        lm.add_triangles(F)
        return lagrange.polyddg.DifferentialOperators(lm).covariant_derivative() @ x

    full = measure(from_arrays)
    return {"faces": mesh.n_faces, "setup": setup, "op": m, "shape": shape, "nnz": nnz,
            "from_arrays": full}


def _w_lagrange_connection(level: int) -> dict:
    mesh, ops, _lm, setup = _lagrange_ops(level)
    m = measure(lambda: ops.connection_laplacian())
    return {"faces": mesh.n_faces, "setup": setup, "op": m}


def _w_potpourri(level: int) -> dict:
    import potpourri3d as pp

    from .shapes import icosphere

    mesh = icosphere(level)
    V = np.array(mesh.vertices, dtype=np.float64)
    F = np.array(mesh.faces, dtype=np.int64)
    solver = measure(lambda: pp.MeshVectorHeatSolver(V, F), keep=True)
    s = solver.result
    solver.result = None
    lap = measure(lambda: s.get_connection_laplacian())
    # the first transport factorises the vector heat and Poisson systems
    cold = measure(lambda: s.transport_tangent_vector(0, [1.0, 0.0]), repeat=False)
    warm = measure(lambda: s.transport_tangent_vector(0, [1.0, 0.0]))
    return {"faces": mesh.n_faces, "solver": solver, "laplacian": lap, "cold": cold,
            "warm": warm}


class _LogCapture(logging.Handler):
    def __init__(self) -> None:
        super().__init__(logging.INFO)
        self.records: list[logging.LogRecord] = []

    def emit(self, record: logging.LogRecord) -> None:
        self.records.append(record)


def _vector_basis_split(records: list[logging.LogRecord]) -> tuple[float, float]:
    """(eigen, sharp) seconds from VectorBasis's log line, NaN if it is not found."""
    for r in records:
        if str(r.msg).startswith("VectorBasis(") and isinstance(r.args, tuple):
            with contextlib.suppress(IndexError, TypeError, ValueError):
                return float(r.args[2]), float(r.args[3])
    return float("nan"), float("nan")


def _w_bases(level: int, n_vector: int, n_scalar: int, nabla_u: bool = False) -> dict:
    """``ScalarBasis(mesh, n_scalar)``, then ``VectorBasis(mesh, n_vector)`` given that
    scalar basis for its reduced operators, then (optionally) ``nabla_u_matrix``: one
    worker per level, a separate peak reset for each measurement."""
    from .basis import ScalarBasis, VectorBasis
    from .operators import nabla_u_matrix

    mesh, U, _V = _sphere(level)
    s = measure(lambda: ScalarBasis(mesh, n_scalar), keep=True)
    scalar = s.result
    s.result = None
    cap = _LogCapture()
    logger = logging.getLogger("covder.basis")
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

    from . import dec
    from .shapes import icosphere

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


# =========================================================================== tasks
def _loadavg() -> float:
    try:
        return round(os.getloadavg()[0], 2)
    except OSError:
        return float("nan")


NAN = float("nan")


def bench_covariant_derivative(levels: Iterable[int] = (3, 4, 5, 6, 7),
                               runner: Runner | None = None) -> pd.DataFrame:
    """Tasks 1 and 2: covder's full-resolution ∇̃_U V against lagrange's covariant
    derivative operator, per icosphere level (U rotation field, V gradient of z).

    ``covder_assembly_s`` is ``directional_derivative(mesh, U)`` (the F×F D̃_U),
    ``covder_apply_s`` the apply ``project_to_faces(D̃_U @ V)`` with D̃_U prebuilt,
    ``covder_total_s`` the public ``covariant_derivative(mesh, U, V, n_scalar=None)``
    end to end (assembly, apply and the validation of U and V). ``lagrange_s`` is
    ``DifferentialOperators.covariant_derivative()`` (the operators object itself is
    setup, timed in ``lagrange_setup_s``). ``ratio = lagrange_s / covder_assembly_s``
    (operator assembly against operator assembly), ``ratio_total = lagrange_s /
    covder_total_s``.

    From the vertex and face arrays, each tool building its own mesh:
    ``covder_mesh_s`` is ``Mesh(V, F)`` alone, ``covder_from_arrays_s`` is
    ``covariant_derivative(Mesh(V, F), U, V, n_scalar=None)``, ``lagrange_from_arrays_s``
    is ``SurfaceMesh`` + ``DifferentialOperators`` + ``covariant_derivative()`` + one
    apply; ``ratio_from_arrays = lagrange_from_arrays_s / covder_from_arrays_s``.
    """
    runner = runner or Runner()
    rows = []
    for L in levels:
        load = _loadavg()
        c = _safe(runner, "covariant_derivative covder", L, _w_covder_covariant, level=L)
        if c:
            _progress("covder directional_derivative", L, c["assembly"])
            _progress("covder apply P(D V)", L, c["apply"])
            _progress("covder covariant_derivative", L, c["total"])
            _progress("covder Mesh(V, F)", L, c["mesh"])
            _progress("covder Mesh + covariant_derivative", L, c["from_arrays"])
        g = _safe(runner, "covariant_derivative lagrange", L, _w_lagrange_covariant, level=L)
        if g:
            _progress("lagrange covariant_derivative", L, g["op"])
            _progress("lagrange from arrays", L, g["from_arrays"])
        faces = (c or g or {}).get("faces", 20 * 4**L)
        row = {
            "level": L, "faces": faces,
            "covder_assembly_s": c["assembly"].seconds if c else NAN,
            "covder_apply_s": c["apply"].seconds if c else NAN,
            "covder_total_s": c["total"].seconds if c else NAN,
            "lagrange_s": g["op"].seconds if g else NAN,
            "ratio": NAN,
            "covder_peak_mb": c["total"].peak_mb if c else NAN,
            "lagrange_peak_mb": g["op"].peak_mb if g else NAN,
            "ratio_total": NAN,
            "covder_assembly_peak_mb": c["assembly"].peak_mb if c else NAN,
            "covder_apply_peak_mb": c["apply"].peak_mb if c else NAN,
            "lagrange_setup_s": g["setup"].seconds if g else NAN,
            "covder_nnz": c["nnz"] if c else NAN,
            "lagrange_nnz": g["nnz"] if g else NAN,
            "lagrange_shape": "x".join(map(str, g["shape"])) if g else "",
            "covder_runs": c["assembly"].runs if c else NAN,
            "lagrange_runs": g["op"].runs if g else NAN,
            "loadavg": load,
            "covder_mesh_s": c["mesh"].seconds if c else NAN,
            "covder_from_arrays_s": c["from_arrays"].seconds if c else NAN,
            "lagrange_from_arrays_s": g["from_arrays"].seconds if g else NAN,
            "ratio_from_arrays": NAN,
            "covder_from_arrays_peak_mb": c["from_arrays"].peak_mb if c else NAN,
            "lagrange_from_arrays_peak_mb": g["from_arrays"].peak_mb if g else NAN,
        }
        if c and g:
            row["ratio"] = row["lagrange_s"] / row["covder_assembly_s"]
            row["ratio_total"] = row["lagrange_s"] / row["covder_total_s"]
            row["ratio_from_arrays"] = (row["lagrange_from_arrays_s"]
                                        / row["covder_from_arrays_s"])
        rows.append(row)
    return pd.DataFrame(rows)


def _basis_row(task: str, level: int, faces: int, size: int, m: Measurement, **extra) -> dict:
    return {"task": task, "level": level, "faces": faces, "size": size,
            "seconds": m.seconds, "runs": m.runs, "peak_mb": m.peak_mb,
            "children_peak_mb": m.children_peak_mb, **extra, "loadavg": _loadavg()}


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
        r = _safe(runner, "bases", L, _w_bases, level=L, n_vector=n_vector,
                  n_scalar=n_scalar, nabla_u=nabla_u)
        if not r:
            continue
        _progress(f"ScalarBasis({n_scalar})", L, r["scalar"])
        rows.append(_basis_row("scalar_basis", L, r["faces"], n_scalar, r["scalar"]))
        _progress(f"VectorBasis({n_vector})", L, r["basis"],
                  f"[eigen {r['eigen_s']:.2f} s, sharp {r['sharp_s']:.2f} s]")
        split[L] = (r["basis"].seconds, r["eigenvalues"])
        rows.append(_basis_row("vector_basis", L, r["faces"], n_vector, r["basis"],
                               eigen_s=r["eigen_s"], sharp_s=r["sharp_s"]))
        if nabla_u:
            _progress("nabla_u_matrix (first call)", L, r["nabla_first"])
            _progress("nabla_u_matrix", L, r["nabla_warm"])
            rows.append(_basis_row("nabla_u_matrix_first", L, r["faces"], n_vector,
                                   r["nabla_first"]))
            rows.append(_basis_row("nabla_u_matrix", L, r["faces"], n_vector,
                                   r["nabla_warm"]))
    for L in direct_levels:
        d = _safe(runner, "laplacian1_direct", L, _w_laplacian1_direct, level=L, size=n_vector)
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
        _progress(f"laplacian1 direct eigsh k={n_vector}", L, d["solve"],
                  f"[{d['edges']} edges, direct/split {extra['direct_over_split']:.2f}, "
                  f"{extra['eig_mismatches']} eigenvalues differ]")
        rows.append(_basis_row("laplacian1_direct", L, d["faces"], n_vector, d["solve"],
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


def _w_eigensolvers(level: int, k_scalar: int, k_vector: int, baselines: bool) -> dict:
    """One process per level: the textbook ``eigsh(K2, k, M=M2, sigma=-0.01)`` on the
    2-form pencil, then ``ScalarBasis(mesh, k_scalar)`` and ``VectorBasis(mesh,
    k_vector, n_scalar=None)`` with the ARPACK path (``solver="arpack"``) and with the
    default spectrum-slicing solver, each with its own peak-memory reset."""
    import scipy.sparse.linalg as spla

    from . import dec
    from .basis import ScalarBasis, VectorBasis
    from .shapes import icosphere

    mesh = icosphere(level)
    out: dict = {"faces": mesh.n_faces}

    def keep(m: Measurement) -> tuple[Measurement, np.ndarray]:
        w = np.asarray(m.result)
        m.result = None
        return m, w

    if baselines:
        K2, M2 = dec.laplacian2_pencil(mesh)
        out["textbook"] = keep(measure(
            lambda: np.sort(spla.eigsh(K2, k=k_scalar, M=M2, sigma=-0.01)[0]), keep=True,
            repeat=False))
        out["scalar_arpack"] = keep(measure(
            lambda: ScalarBasis(mesh, k_scalar, solver="arpack").eigenvalues, keep=True))
        out["vector_arpack"] = keep(measure(
            lambda: VectorBasis(mesh, k_vector, n_scalar=None, solver="arpack").eigenvalues,
            keep=True))
    out["scalar_lanczos"] = keep(measure(
        lambda: ScalarBasis(mesh, k_scalar).eigenvalues, keep=True))
    out["vector_lanczos"] = keep(measure(
        lambda: VectorBasis(mesh, k_vector, n_scalar=None).eigenvalues, keep=True))
    return out


def _rel_diff(w: np.ndarray, ref: np.ndarray) -> float:
    k = min(w.size, ref.size)
    return float(np.max(np.abs(w[:k] - ref[:k]) / np.maximum(np.abs(ref[:k]), 1.0)))


def bench_eigensolvers(levels: Iterable[int] = (4, 5, 6, 7),
                       baseline_levels: Iterable[int] = (4, 5, 6, 7), k_scalar: int = 200,
                       k_vector: int = 300, runner: Runner | None = None) -> pd.DataFrame:
    """Issue 11: the eigensolvers against the textbook call, in one process per level.

    Rows (``task``, ``solver``): ``scalar_basis`` / ``textbook`` (``eigsh(K2, k=200,
    M=M2, sigma=-0.01)`` on the 2-form pencil), ``scalar_basis`` / ``arpack`` and
    ``lanczos`` (``ScalarBasis(mesh, 200)``), ``vector_basis`` / ``arpack`` and
    ``lanczos`` (``VectorBasis(mesh, 300, n_scalar=None)``). ``speedup`` is the
    baseline's time over the row's (the textbook call for scalar rows, the ARPACK
    VectorBasis for vector rows); ``max_rel_eig_diff`` the largest eigenvalue
    difference to the same baseline, relative to max(|λ|, 1).
    """
    runner = runner or Runner()
    base_levels = set(baseline_levels)
    rows: list[dict] = []
    for L in levels:
        r = _safe(runner, "eigensolvers", L, _w_eigensolvers, level=L, k_scalar=k_scalar,
                  k_vector=k_vector, baselines=L in base_levels)
        if not r:
            continue
        for key, task, solver, size, base in (
                ("textbook", "scalar_basis", "textbook", k_scalar, None),
                ("scalar_arpack", "scalar_basis", "arpack", k_scalar, "textbook"),
                ("scalar_lanczos", "scalar_basis", "lanczos", k_scalar, "textbook"),
                ("vector_arpack", "vector_basis", "arpack", k_vector, None),
                ("vector_lanczos", "vector_basis", "lanczos", k_vector, "vector_arpack")):
            if key not in r:
                continue
            m, w = r[key]
            extra = {"solver": solver, "speedup": NAN, "max_rel_eig_diff": NAN}
            if base is not None and base in r:
                mb, wb = r[base]
                extra["speedup"] = mb.seconds / m.seconds
                extra["max_rel_eig_diff"] = _rel_diff(w, wb)
            _progress(f"{task} {solver} ({size})", L, m,
                      f"[speedup {extra['speedup']:.2f}, eig diff "
                      f"{extra['max_rel_eig_diff']:.1e}]")
            rows.append(_basis_row(task, L, r["faces"], size, m, **extra))
    cols = ["task", "solver", "level", "faces", "size", "seconds", "runs", "peak_mb",
            "speedup", "max_rel_eig_diff", "loadavg"]
    return pd.DataFrame(rows).reindex(columns=cols)


def nabla_rows(bases: pd.DataFrame) -> pd.DataFrame:
    """The task-5 rows of a :func:`bench_bases` table, as their own table."""
    sel = bases["task"].astype(str).str.startswith("nabla_u_matrix")
    return bases.loc[sel, ["task", "level", "faces", "size", "seconds", "runs", "peak_mb",
                           "loadavg"]].reset_index(drop=True)


def bench_peers(levels: Iterable[int] = (3, 4, 5, 6, 7),
                runner: Runner | None = None) -> pd.DataFrame:
    """Task 4: peer timings, one row per (tool, operation, level): potpourri3d
    ``MeshVectorHeatSolver(V, F)`` (``vector_heat_solver``), its
    ``get_connection_laplacian()``, ``transport_tangent_vector`` from vertex 0 (cold:
    the first call, which factorises; warm: best of 3 afterwards); lagrange
    ``DifferentialOperators(mesh)`` (``differential_operators``) and its
    ``connection_laplacian()``."""
    runner = runner or Runner()
    rows = []

    def add(tool: str, op: str, L: int, faces: int, m: Measurement) -> None:
        _progress(f"{tool} {op}", L, m)
        rows.append({"tool": tool, "operation": op, "level": L, "faces": faces,
                     "seconds": m.seconds, "runs": m.runs, "peak_mb": m.peak_mb,
                     "loadavg": _loadavg()})

    for L in levels:
        p = _safe(runner, "potpourri3d", L, _w_potpourri, level=L)
        if p:
            add("potpourri3d", "vector_heat_solver", L, p["faces"], p["solver"])
            add("potpourri3d", "connection_laplacian", L, p["faces"], p["laplacian"])
            add("potpourri3d", "transport_tangent_vector_cold", L, p["faces"], p["cold"])
            add("potpourri3d", "transport_tangent_vector", L, p["faces"], p["warm"])
        g = _safe(runner, "lagrange", L, _w_lagrange_connection, level=L)
        if g:
            add("lagrange", "differential_operators", L, g["faces"], g["setup"])
            add("lagrange", "connection_laplacian", L, g["faces"], g["op"])
    cols = ["tool", "operation", "level", "faces", "seconds", "runs", "peak_mb", "loadavg"]
    return pd.DataFrame(rows).reindex(columns=cols)


# =========================================================================== output
def write_csv(df: pd.DataFrame, path: str | os.PathLike) -> None:
    """Write a table atomically (temporary file in the same folder, then rename)."""
    with atomic_path(path) as tmp:
        df.to_csv(tmp, index=False, float_format="%.6g")


def _series(tables: dict[str, pd.DataFrame]) -> list[tuple[str, pd.DataFrame]]:
    """(label, frame with faces / seconds / peak_mb) for each line of the plot."""
    out: list[tuple[str, pd.DataFrame]] = []
    cd = tables.get("covariant_derivative")
    if cd is not None and len(cd):
        for label, t, m in (
            ("covder D̃_U assembly", "covder_assembly_s", "covder_assembly_peak_mb"),
            ("covder ∇̃_U V (end to end)", "covder_total_s", "covder_peak_mb"),
            ("lagrange covariant_derivative()", "lagrange_s", "lagrange_peak_mb"),
        ):
            out.append((label, cd.rename(columns={t: "seconds", m: "peak_mb"})))
    names = {
        "vector_basis": "covder VectorBasis",
        "scalar_basis": "covder ScalarBasis",
        "laplacian1_direct": "direct 1-form eigsh",
        "nabla_u_matrix": "covder nabla_u_matrix",
    }
    for key in ("bases", "nabla_u"):
        df = tables.get(key)
        if df is None or not len(df):
            continue
        for task, label in names.items():
            sub = df[df["task"] == task]
            if len(sub):
                size = int(sub["size"].iloc[0])
                out.append((f"{label} ({size})", sub))
    ev = tables.get("eigensolvers")
    if ev is not None and len(ev):
        for (task, solver), sub in ev.groupby(["task", "solver"], sort=False):
            name = "ScalarBasis" if task == "scalar_basis" else "VectorBasis"
            label = ("textbook eigsh (2-form pencil)" if solver == "textbook"
                     else f"{name} {solver}")
            out.append((f"{label} ({int(sub['size'].iloc[0])})", sub))
    pe = tables.get("peers")
    if pe is not None and len(pe):
        for (tool, op), sub in pe.groupby(["tool", "operation"], sort=False):
            if op in ("differential_operators", "transport_tangent_vector"):
                continue  # setup and warm repeats: in the CSV, not worth a line
            out.append((f"{tool} {op}", sub))
    return out


def plot_scaling(tables: dict[str, pd.DataFrame], path: str | os.PathLike) -> None:
    """Log-log wall time (left) and peak memory (right) against face count, one line
    per task; dashed grey: slope 1 (linear in the face count)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    series = _series(tables)
    fig, (ax_t, ax_m) = plt.subplots(1, 2, figsize=(14, 6.2))
    markers = "osD^v<>phX*P"
    palette = plt.get_cmap("tab20").colors
    colors = [palette[i] for i in (*range(0, 20, 2), *range(1, 20, 2))]
    all_faces = []
    for i, (label, df) in enumerate(series):
        df = df.sort_values("faces")
        f = df["faces"].to_numpy(float)
        t = df["seconds"].to_numpy(float)
        mem = df["peak_mb"].to_numpy(float)
        kw = {"marker": markers[i % len(markers)], "label": label, "ms": 5,
              "color": colors[i % len(colors)],
              "ls": "--" if label.startswith(("lagrange", "potpourri3d")) else "-"}
        ok = np.isfinite(t) & (t > 0)
        if ok.any():
            ax_t.plot(f[ok], t[ok], **kw)
            all_faces.extend(f[ok])
        ok = np.isfinite(mem) & (mem > 0.05)  # below ~50 KiB the RSS delta is noise
        if ok.any():
            ax_m.plot(f[ok], mem[ok], **kw)
    for ax, ylabel, title in ((ax_t, "wall time [s]", "time (best of 3 below 1 s)"),
                              (ax_m, "peak memory above baseline [MiB]", "peak memory")):
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("faces (icosphere)")
        ax.set_ylabel(ylabel)
        ax.set_title(title)
        ax.grid(True, which="both", alpha=0.3)
    if all_faces:
        lo, hi = min(all_faces), max(all_faces)
        ref = np.array([lo, hi])
        for ax in (ax_t, ax_m):
            if not ax.lines:
                continue
            ax.autoscale_view()
            ylo, yhi = ax.get_ylim()
            ax.plot(ref, np.sqrt(ylo * yhi) * ref / np.sqrt(lo * hi), color="0.6", ls=":",
                    lw=1, label="∝ faces")
    handles, labels = ax_t.get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=4, fontsize=8, frameon=False)
    fig.suptitle(f"covder benchmarks ({platform.machine()}, {os.cpu_count()} cores)")
    fig.tight_layout(rect=(0, 0.14, 1, 0.96))
    with atomic_path(path) as tmp:
        fig.savefig(tmp, dpi=110)
    plt.close(fig)


def _markdown(df: pd.DataFrame) -> str:
    try:
        return df.to_markdown(index=False, floatfmt=".4g")
    except ImportError:  # tabulate not installed
        return "```\n" + df.to_string(index=False) + "\n```"


def _versions() -> dict[str, str]:
    from importlib import metadata

    out = {"python": platform.python_version()}
    for pkg in ("covder", "numpy", "scipy", "pandas", "adobe-lagrange", "potpourri3d",
                "pymeshlab"):
        try:
            out[pkg] = metadata.version(pkg)
        except metadata.PackageNotFoundError:
            out[pkg] = "not installed"
    return out


def _source_digests() -> dict[str, str]:
    """Short SHA-256 of each covder source file (the library changes between runs)."""
    import hashlib

    here = Path(__file__).parent
    names = ("mesh", "shapes", "dec", "operators", "basis", "analytic", "io", "bench")
    return {f"{n}.py": hashlib.sha256((here / f"{n}.py").read_bytes()).hexdigest()[:10]
            for n in names if (here / f"{n}.py").exists()}


def _cpu_model() -> str:
    with contextlib.suppress(OSError):
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    return platform.processor() or "unknown"


def write_readme(tables: dict[str, pd.DataFrame], path: str | os.PathLike, *,
                 mode: str, elapsed: float, load: tuple[float, float]) -> None:
    v = _versions()
    lines = [
        "# covder benchmarks",
        "",
        f"Written by `python -m covder.bench` ({mode} run, {elapsed:.0f} s).",
        "",
        f"* Machine: {_cpu_model()}, {os.cpu_count()} cores; load average "
        f"{load[0]:.2f} at start, {load[1]:.2f} at end (other jobs inflate times).",
        "* Versions: " + ", ".join(f"{k} {val}" for k, val in v.items()),
        "* covder sources (sha256[:10]): "
        + ", ".join(f"{k} {h}" for k, h in _source_digests().items()),
        f"* BLAS threads: OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS', 'unset')}"
        f", OMP_NUM_THREADS={os.environ.get('OMP_NUM_THREADS', 'unset')}",
        "* Time: `time.perf_counter`; best of 3 when the first call takes under 1 s, "
        "else one run (`runs` columns).",
        f"* Memory: {MEMORY_METHOD}. Setup (imports, mesh, input fields, prebuilt "
        "operators) is excluded. `children_peak_mb`: largest forked child (VectorBasis "
        "runs its two scalar eigensolves in two processes on large meshes). Per level, "
        "ScalarBasis, VectorBasis (given that ScalarBasis) and nabla_u_matrix run one "
        "after the other in one worker, each with its own peak reset.",
        "* `laplacian1_direct`: one `scipy.sparse.linalg.eigsh` on the 1-form pencil "
        "(k = 300, sigma = -0.01/area, which='LM', the library's SuperLU factorisation, "
        "ncv, v0 and tol; no completeness check), pencil assembly included. "
        "`eig_mismatches`: eigenvalues differing from the split solve by > 1e-6 "
        "(members of the sphere's clusters that single-vector Lanczos missed).",
        "* Meshes: icosphere level L (20·4^L faces), U = rotation field about x, "
        "V = tangent gradient of z, both sampled at face points of the unit sphere.",
        "* `ratio` = lagrange_s / covder_assembly_s (operator assembly vs operator "
        "assembly); `ratio_total` = lagrange_s / covder_total_s (covder's public "
        "`covariant_derivative(..., n_scalar=None)` end to end). Note the operators differ: "
        "lagrange's is U-independent, maps per-vertex 2-D tangent vectors to per-face "
        "2×2 Jacobians ((4F)×(2V), de Goes et al. 2020); covder's D̃_U is F×F for a "
        "given U (eq. 9). lagrange runs multi-threaded (TBB), covder single-threaded.",
        "",
    ]
    titles = {"covariant_derivative": "Covariant derivative (tasks 1-2)",
              "bases": "Bases (task 3)",
              "eigensolvers": "Eigensolvers: spectrum-slicing Lanczos vs ARPACK and the "
                              "textbook eigsh, one process per level",
              "nabla_u": "nabla_u_matrix (task 5)",
              "peers": "Peers (task 4)",
              "fluids": "Fluids: model build, one rhs, 1000 steps (inviscid and ν = 0.05)",
              "transport": "Beyond the paper: full-resolution transport (one turn)",
              "curvature": "Beyond the paper: shape operator vs lagrange (ellipsoid)",
              "connection": "Beyond the paper: connection Laplacian vs peers (sphere)"}
    for key, title in titles.items():
        df = tables.get(key)
        if df is None or not len(df):
            continue
        lines += [f"## {title}: `{key}.csv`", "", _markdown(df), ""]
    lines += ["![scaling](scaling.png)", ""]
    with atomic_path(path) as tmp, open(tmp, "w") as fh:
        fh.write("\n".join(lines))


# =========================================================================== main
@dataclass(frozen=True)
class Plan:
    covariant_levels: Sequence[int]
    basis_levels: Sequence[int]
    direct_levels: Sequence[int]
    peer_levels: Sequence[int]
    n_vector: int
    n_scalar: int
    runner: str
    eigen_levels: Sequence[int] = (4, 5, 6, 7)
    # the ARPACK baselines grow about 4-5x per level (VectorBasis: two eigsh calls);
    # at level 7 they alone would take most of half an hour on two cores
    eigen_baseline_levels: Sequence[int] = (4, 5, 6)
    eigen_sizes: tuple[int, int] = (200, 300)


FULL = Plan((3, 4, 5, 6, 7), (4, 5, 6), (4, 5), (3, 4, 5, 6, 7), 300, 100, "fresh")
#: small levels and bases (VectorBasis(300) needs level >= 3, and takes ~30 s there)
QUICK = Plan((2, 3, 4), (2, 3), (2, 3), (2, 3, 4), 40, 20, "reuse", (3, 4), (3, 4), (60, 80))
TASKS = ("covariant_derivative", "bases", "eigensolvers", "nabla_u", "peers", "fluids",
         "curvature", "connection", "transport")


def bench_fluids(level: int = 5, n_vector: int = 300, n_scalar: int = 49,
                 n_steps: int = 1000) -> pd.DataFrame:
    """Fluids (issue 5): the reduced Euler model on the unit sphere of ``level``:
    model build, one right-hand side, and runs of ``n_steps`` steps with RK45 and the
    energy-preserving exponential scheme (:func:`covder.fluids.benchmark`). Runs in
    this process: only times are recorded (the basis build is not part of it)."""
    from . import fluids
    from .basis import ScalarBasis, VectorBasis

    mesh = _sphere(level)[0]
    scalar = ScalarBasis(mesh, max(n_scalar, n_vector // 2 + 13))
    basis = VectorBasis(mesh, n_vector, scalar=scalar)
    # the viscous (Killing) form needs degree ℓ+1 resolved: N_f = 2 n_scalar, as the
    # workflow's fluids.viscosity.n_scalar (100 for N_f = 49)
    viscous = scalar.truncated(min(scalar.size, 2 * n_scalar + 2))
    model = fluids.FluidModel.build(basis, scalar=scalar.truncated(n_scalar),
                                    viscous_scalar=viscous)
    df = fluids.benchmark(model, n_steps, viscosity=0.05)
    df.insert(0, "level", level)
    _progress("fluids", level, float(df["seconds"].sum()))
    return df


def bench_curvature(levels: Iterable[int] = (3, 4, 5, 6), n_scalar: int = 200) -> pd.DataFrame:
    """Beyond the paper: ``shape_operator`` on the ellipsoid series, reduced (N_f =
    ``n_scalar``, the bases prebuilt: the P1 one of the default, the Hodge one shared
    with Figures 3-4 for the face-based variant) and full resolution, against
    lagrange's ``compute_principal_curvatures`` on the same mesh. In this process; the
    accuracy columns come from :func:`covder.curvature.relative_rmse` against the
    analytic curvatures (lagrange's at its vertices)."""
    from . import peers
    from .analytic import principal_curvatures_reference
    from .basis import ScalarBasis
    from .curvature import reference_surface, relative_rmse, shape_operator, vertex_areas
    from .shapes import ellipsoid

    rows = []
    surface = reference_surface("ellipsoid")
    for L in levels:
        mesh = ellipsoid(L)
        sb = ScalarBasis(mesh, min(n_scalar, mesh.n_faces - 2))
        p1 = ScalarBasis(mesh, min(n_scalar, mesh.n_vertices), construction="p1")
        rf1, rf2 = principal_curvatures_reference(surface, mesh.barycenters)[:2]
        rv1, rv2 = principal_curvatures_reference(surface, mesh.vertices)[:2]
        cases = (
            ("covder", f"shape_operator P1 N_f={p1.size}", partial(shape_operator, mesh, p1),
             mesh.face_areas, rf1, rf2),
            ("covder", f"shape_operator face-based N_f={sb.size}",
             partial(shape_operator, mesh, sb, normals="face", gradient="face"),
             mesh.face_areas, rf1, rf2),
            ("covder", "shape_operator full", partial(shape_operator, mesh, None),
             mesh.face_areas, rf1, rf2),
            ("lagrange", "compute_principal_curvatures",
             partial(peers.lagrange_principal_curvatures, mesh), vertex_areas(mesh),
             rv1, rv2))
        for tool, op, fn, w, r1, r2 in cases:
            m = measure(fn, keep=True)
            k = m.result
            k1, k2 = (k.k1, k.k2) if tool == "covder" else (k.kmax, k.kmin)
            rows.append({"tool": tool, "op": op, "level": L, "faces": mesh.n_faces,
                         "seconds": m.seconds, "runs": m.runs, "peak_mb": m.peak_mb,
                         "rmse_rel": relative_rmse(w, k1, k2, r1, r2)})
            _progress("curvature", L, m, f"{tool} {op}")
    return pd.DataFrame(rows)


def bench_connection(level: int = 5, n_vector: int = 300, n_scalar: int = 200,
                     count: int = 30) -> pd.DataFrame:
    """Beyond the paper: ``connection_laplacian`` (∇*∇ in the vector basis) and its
    ``count`` smallest eigenvalues on the unit sphere of ``level``, against
    potpourri3d's and lagrange's connection Laplacians (assembly + the same number of
    eigenvalues with their mass matrices). The basis build is reported on its own row
    (it is shared with Figure 6). Accuracy: largest relative error against
    ℓ(ℓ+1) − 1."""
    from . import peers
    from .basis import ScalarBasis, VectorBasis
    from .connection import connection_spectrum, sphere_connection_spectrum

    mesh = _sphere(level)[0]
    exact = sphere_connection_spectrum(count)
    scalar = ScalarBasis(mesh, n_scalar)
    mb = measure(lambda: VectorBasis(mesh, n_vector, scalar=scalar),
                 keep=True, repeat=False)
    basis = mb.result
    rows = [{"tool": "covder", "op": f"VectorBasis({n_vector}) (shared)", "level": level,
             "faces": mesh.n_faces, "seconds": mb.seconds, "runs": mb.runs,
             "peak_mb": mb.peak_mb, "max_rel_error": np.nan}]
    for tool, op, fn in (
            ("covder", "connection_laplacian + eigenvalues",
             lambda: connection_spectrum(basis, count)[0]),
            ("potpourri3d", "connection Laplacian + eigenvalues",
             lambda: peers.potpourri3d_connection_spectrum(mesh, count).eigenvalues),
            ("lagrange", "connection_laplacian + eigenvalues",
             lambda: peers.lagrange_connection_spectrum(mesh, count).eigenvalues)):
        m = measure(fn, keep=True)
        w = np.sort(np.asarray(m.result, dtype=np.float64))[:count]
        rows.append({"tool": tool, "op": op, "level": level, "faces": mesh.n_faces,
                     "seconds": m.seconds, "runs": m.runs, "peak_mb": m.peak_mb,
                     "max_rel_error": float(np.max(np.abs(w - exact[:len(w)])
                                                   / exact[:len(w)]))})
        _progress("connection", level, m, tool)
    return pd.DataFrame(rows)


def bench_transport(levels: Iterable[int] = (4, 5, 6),
                    methods: Sequence[str] = ("vertex-skew", "face-skew")) -> pd.DataFrame:
    """Beyond the paper: full-resolution transport Γ̃_{U,2π}U on the unit sphere
    (:func:`covder.fullres.fullres_sphere_experiment`: assembly and one expm_multiply
    action, peak memory, and the angle error against the exact transport). The
    reduced-basis transport is a k × k ``expm`` (``fig06_transport.csv``: 0.03 s for
    N_D = 300) once the basis exists (``bases.csv``)."""
    from .fullres import fullres_sphere_experiment

    frames = []
    for L in levels:
        mesh = _sphere(L)[0]
        df, _ = fullres_sphere_experiment(mesh, methods, history=None, measure_memory=True)
        df.insert(0, "level", L)
        frames.append(df)
        _progress("transport", L, float((df["time_assemble"] + df["time_transport"]).sum()))
    return pd.concat(frames, ignore_index=True)[
        ["level", "faces", "method", "dofs", "time_assemble", "time_transport", "peak_mb",
         "angle_error", "norm_ratio"]]


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m covder.bench", description=__doc__.split(
        "\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true",
                    help="small levels (up to 4) and small bases, one reused worker")
    ap.add_argument("--out", default="results/bench", help="output folder (default %(default)s)")
    ap.add_argument("--tasks", nargs="+", choices=TASKS, default=list(TASKS),
                    help="which tables to (re)build (default: all)")
    ap.add_argument("--blas-threads", type=int, default=1, metavar="N",
                    help="OPENBLAS/OMP/MKL_NUM_THREADS for the workers (default 1: on a "
                         "shared 2-core machine threaded OpenBLAS makes small dense "
                         "LAPACK calls up to ~50x slower; 0 = inherit the environment)")
    ap.add_argument("--runner", choices=Runner.MODES, default=None,
                    help="worker processes: fresh per measurement (full default), one "
                         "reused (quick default) or inline")
    args = ap.parse_args(argv)

    plan = QUICK if args.quick else FULL
    if args.blas_threads > 0:  # spawned workers inherit the environment
        for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
            os.environ[var] = str(args.blas_threads)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    load0 = _loadavg()
    tables: dict[str, pd.DataFrame] = {}
    # keep tables of tasks not rerun, so the plot and README stay complete
    for key in TASKS:
        if key not in args.tasks and (out / f"{key}.csv").exists():
            tables[key] = pd.read_csv(out / f"{key}.csv")
    # the in-process tasks (fluids, curvature, connection, transport) need the limit
    # too: this process's BLAS started before the variables above were set (threaded
    # OpenBLAS made 1000 RK45 fluid steps 8.3 s instead of 1.6 s, measured)
    from threadpoolctl import threadpool_limits

    blas = threadpool_limits(args.blas_threads) if args.blas_threads > 0 else None
    with Runner(args.runner or plan.runner) as runner:
        if "covariant_derivative" in args.tasks:
            tables["covariant_derivative"] = df = bench_covariant_derivative(
                plan.covariant_levels, runner)
            write_csv(df, out / "covariant_derivative.csv")
        if "bases" in args.tasks:
            df = bench_bases(plan.basis_levels, plan.direct_levels, plan.n_vector,
                             plan.n_scalar, runner, nabla_u="nabla_u" in args.tasks)
            if "nabla_u" in args.tasks:
                tables["nabla_u"] = nabla_rows(df)
                write_csv(tables["nabla_u"], out / "nabla_u.csv")
                df = df[~df["task"].astype(str).str.startswith("nabla_u_matrix")]
            tables["bases"] = df = df.reset_index(drop=True)
            write_csv(df, out / "bases.csv")
        elif "nabla_u" in args.tasks:
            tables["nabla_u"] = bench_nabla_u(plan.basis_levels, plan.n_vector, runner,
                                              plan.n_scalar)
            write_csv(tables["nabla_u"], out / "nabla_u.csv")
        if "eigensolvers" in args.tasks:
            tables["eigensolvers"] = df = bench_eigensolvers(
                plan.eigen_levels, plan.eigen_baseline_levels, *plan.eigen_sizes,
                runner=runner)
            write_csv(df, out / "eigensolvers.csv")
        if "peers" in args.tasks:
            tables["peers"] = df = bench_peers(plan.peer_levels, runner)
            write_csv(df, out / "peers.csv")
        if "fluids" in args.tasks:
            level, nv = (3, 40) if args.quick else (5, 300)
            tables["fluids"] = df = bench_fluids(level, nv, min(49, nv), 1000)
            write_csv(df, out / "fluids.csv")
        if "curvature" in args.tasks:
            tables["curvature"] = df = bench_curvature((2, 3) if args.quick else (3, 4, 5, 6),
                                                       40 if args.quick else 200)
            write_csv(df, out / "curvature.csv")
        if "connection" in args.tasks:
            tables["connection"] = df = (bench_connection(3, 40, 60, 12) if args.quick
                                         else bench_connection(5, 300, 200, 30))
            write_csv(df, out / "connection.csv")
        if "transport" in args.tasks:
            tables["transport"] = df = bench_transport((2, 3) if args.quick else (4, 5, 6))
            write_csv(df, out / "transport.csv")
    if blas is not None:
        blas.restore_original_limits()
    plot_scaling(tables, out / "scaling.png")
    elapsed = time.perf_counter() - t0
    mode = "quick" if args.quick else "full"
    if set(args.tasks) != set(TASKS):
        mode += f"; reran {', '.join(args.tasks)}, other tables from earlier CSVs"
    write_readme(tables, out / "README.md", mode=mode, elapsed=elapsed,
                 load=(load0, _loadavg()))
    with pd.option_context("display.width", 200, "display.max_columns", 30):
        for key, df in tables.items():
            print(f"\n== {key}\n{df.to_string(index=False)}")
    print(f"\n[bench] done in {elapsed:.1f} s; results in {out}/", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
