"""Issue 11: the spectrum-slicing eigensolver against the ARPACK path and the textbook
``eigsh`` call on the same pencil (``eigensolvers.csv``), one process per level."""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
import pandas as pd

from covder.core.resources import Measurement, measure
from covder.tools.bench.bases import basis_row
from covder.tools.bench.runner import NAN, Runner, progress, safe_run

__all__ = ["bench_eigensolvers"]


def _w_eigensolvers(level: int, k_scalar: int, k_vector: int, baselines: bool) -> dict:
    """One process per level: the textbook ``eigsh(K2, k, M=M2, sigma=-0.01)`` on the
    2-form pencil, then ``ScalarBasis(mesh, k_scalar)`` and ``VectorBasis(mesh,
    k_vector, n_scalar=None)`` with the ARPACK path (``solver="arpack"``) and with the
    default spectrum-slicing solver, each with its own peak-memory reset."""
    import scipy.sparse.linalg as spla

    from covder.core import dec
    from covder.reduced.basis import ScalarBasis, VectorBasis
    from covder.shapes import icosphere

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
    VectorBasis for vector rows); ``speedup_textbook`` the textbook call's time over
    the row's for every row (issue 26 states the VectorBasis target so: "12× of the
    textbook time"); ``max_rel_eig_diff`` the largest eigenvalue difference to the
    row's baseline, relative to max(|λ|, 1).
    """
    runner = runner or Runner()
    base_levels = set(baseline_levels)
    rows: list[dict] = []
    for L in levels:
        r = safe_run(runner, "eigensolvers", L, _w_eigensolvers, level=L, k_scalar=k_scalar,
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
            extra = {"solver": solver, "speedup": NAN, "speedup_textbook": NAN,
                     "max_rel_eig_diff": NAN}
            if base is not None and base in r:
                mb, wb = r[base]
                extra["speedup"] = mb.seconds / m.seconds
                extra["max_rel_eig_diff"] = _rel_diff(w, wb)
            if "textbook" in r:
                extra["speedup_textbook"] = r["textbook"][0].seconds / m.seconds
            progress(f"{task} {solver} ({size})", L, m,
                      f"[speedup {extra['speedup']:.2f}, eig diff "
                      f"{extra['max_rel_eig_diff']:.1e}]")
            rows.append(basis_row(task, L, r["faces"], size, m, **extra))
    cols = ["task", "solver", "level", "faces", "size", "seconds", "runs", "peak_mb",
            "speedup", "speedup_textbook", "max_rel_eig_diff", "loadavg"]
    return pd.DataFrame(rows).reindex(columns=cols)
