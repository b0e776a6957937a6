"""Issue 26: the eigenbases at a million faces (``scale.csv``): ``ScalarBasis(200)``
and ``VectorBasis(300)`` on the level-8 icosphere (1,310,720 faces), each in its own
fresh process, with the time, the peak memory, the bytes the basis returns (and holds),
the VectorBasis's storage and the eigensolver's own split of the time."""

from __future__ import annotations

import logging
import math
import re
import sys
import time
from collections.abc import Iterable
from types import SimpleNamespace

import numpy as np
import pandas as pd

from covder.core.resources import measure
from covder.reduced.eigensolver.memory import (
    available_bytes,
    scalar_basis_bytes,
    vector_basis_bytes,
)
from covder.tools.bench.bases import basis_row
from covder.tools.bench.runner import NAN, Runner, progress, safe_run

__all__ = ["bench_scale", "held_bytes", "returned_bytes", "available_bytes",
           "icosphere_sizes"]

_GIB = 1024.0**3


def held_bytes(basis: object) -> int:
    """Bytes of the numpy arrays a basis object holds as attributes (the mesh and
    the scalar basis it refers to excluded)."""
    return int(sum(v.nbytes for k, v in vars(basis).items()
                   if isinstance(v, np.ndarray) and k not in ("mesh", "_scalar")))


def icosphere_sizes(level: int) -> SimpleNamespace:
    """The counts of the icosphere of ``level`` (faces, edges, vertices) without
    building it: what the memory model reads from a mesh."""
    faces = 20 * 4**level
    return SimpleNamespace(n_faces=faces, n_edges=3 * faces // 2, n_vertices=faces // 2 + 2)


class _Split(logging.Handler):
    """The eigensolver's log line 'plan %.2f s, slices %.2f s, Rayleigh-Ritz %.2f s'."""

    def __init__(self) -> None:
        super().__init__(logging.INFO)
        self.parts: list[tuple[float, float, float]] = []
        self.spilled = False

    def emit(self, record: logging.LogRecord) -> None:
        self.spilled |= "spilled to disk" in record.getMessage()
        m = re.search(r"plan ([\d.]+) s, slices ([\d.]+) s, Rayleigh-Ritz ([\d.]+) s",
                      record.getMessage())
        if m:
            self.parts.append(tuple(float(x) for x in m.groups()))


def returned_bytes(basis: object) -> int:
    """Bytes of a basis's own result: a ScalarBasis's functions, a VectorBasis's
    fields as it stores them (ambient, or the frame coefficients: reading ``fields``
    would form the ambient array)."""
    if hasattr(basis, "functions"):
        return int(basis.functions.nbytes)
    held = basis.frame_fields if basis.storage == "frames" else basis.fields
    return int(held.nbytes)


def _w_scale(level: int, kind: str, size: int, ambient_budget: float | None = None) -> dict:
    """One basis at ``level`` in this (fresh) process: the mesh is set-up, the basis
    is measured (its own peak reset)."""
    from covder.reduced.basis import ScalarBasis, VectorBasis
    from covder.shapes import icosphere

    mesh = icosphere(level)
    split = _Split()
    logger = logging.getLogger("covder.reduced.eigensolver.slicing")
    logger.addHandler(split)
    logger.setLevel(logging.INFO)
    cpu0 = time.process_time()
    try:
        if kind == "scalar":
            m = measure(lambda: ScalarBasis(mesh, size), keep=True, repeat=False)
        else:
            m = measure(lambda: VectorBasis(mesh, size, n_scalar=None,
                                            ambient_budget=ambient_budget),
                        keep=True, repeat=False)
    finally:
        logger.removeHandler(split)
    cpu = time.process_time() - cpu0
    basis = m.result
    m.result = None
    returned = returned_bytes(basis)
    estimate = (scalar_basis_bytes(mesh, size, basis.construction) if kind == "scalar"
                else vector_basis_bytes(mesh, size, basis.construction,
                                        0.0 if basis.storage == "frames" else math.inf))
    plan, slices, rr = np.sum(split.parts, axis=0) if split.parts else (NAN,) * 3
    return {"faces": mesh.n_faces, "m": m, "cpu_s": cpu, "returned": returned,
            "held": held_bytes(basis), "estimate": estimate,
            "storage": getattr(basis, "storage", ""),
            "plan_s": plan, "slices_s": slices, "rayleigh_ritz_s": rr,
            "spilled": split.spilled}


def bench_scale(levels: Iterable[int] = (8,), k_scalar: int = 200, k_vector: int = 300,
                runner: Runner | None = None, ambient_budget: float | None = None
                ) -> pd.DataFrame:
    """Issue 26: ``ScalarBasis(mesh, k_scalar)`` and ``VectorBasis(mesh, k_vector,
    n_scalar=None)`` per level, each in its own worker. Columns: ``seconds``,
    ``peak_mb`` (above the mesh's set-up), ``returned_mb`` (``functions`` /
    the fields as stored: :func:`returned_bytes`), ``held_mb`` (every array the basis
    holds), the VectorBasis's ``storage`` (``ambient_budget`` as the basis takes it;
    0 forces frames), ``peak_over_returned``,
    the eigensolver's ``plan_s`` / ``slices_s`` / ``rayleigh_ritz_s`` and whether it
    kept its Lanczos basis and Ritz vectors on disk (``spilled``), the worker's CPU
    time (``cpu_s``: the load-independent figure on a shared machine) and the memory
    model's estimate (``estimate_mb``, :mod:`covder.reduced.eigensolver.memory`) with
    its ratio to the measured peak (``estimate_over_peak``). A basis whose estimated
    peak exceeds the memory available is skipped (a line on stderr), not run into the
    out-of-memory killer."""
    runner = runner or Runner()
    rows: list[dict] = []
    for L in levels:
        for kind, size in (("scalar", k_scalar), ("vector", k_vector)):
            task = f"{kind}_basis"
            # icospheres: every cotan weight positive, so "hodge"
            need = (scalar_basis_bytes(icosphere_sizes(L), size, "hodge") if kind == "scalar"
                    else vector_basis_bytes(icosphere_sizes(L), size, "hodge", ambient_budget))
            if need > available_bytes():
                print(f"[bench] {task} level {L} skipped: needs about {need / _GIB:.1f} "
                      f"GiB, {available_bytes() / _GIB:.1f} GiB available", file=sys.stderr)
                continue
            r = safe_run(runner, task, L, _w_scale, level=L, kind=kind, size=size,
                         **({} if kind == "scalar" else {"ambient_budget": ambient_budget}))
            if not r:
                continue
            m = r["m"]
            extra = {"cpu_s": r["cpu_s"], "returned_mb": r["returned"] / 2**20,
                     "held_mb": r["held"] / 2**20, "storage": r["storage"],
                     "estimate_mb": r["estimate"] / 2**20,
                     "estimate_over_peak": r["estimate"] / 2**20 / m.peak_mb,
                     "peak_over_returned": m.peak_mb * 2**20 / r["returned"],
                     "plan_s": r["plan_s"], "slices_s": r["slices_s"],
                     "rayleigh_ritz_s": r["rayleigh_ritz_s"], "spilled": r["spilled"]}
            progress(f"{task} ({size})", L, m,
                     f"[returns {extra['returned_mb']:.0f} MiB, peak/returned "
                     f"{extra['peak_over_returned']:.2f}]")
            rows.append(basis_row(task, L, r["faces"], size, m, **extra))
    cols = ["task", "level", "faces", "size", "seconds", "cpu_s", "peak_mb", "returned_mb",
            "held_mb", "storage", "peak_over_returned", "estimate_mb", "estimate_over_peak",
            "plan_s", "slices_s", "rayleigh_ritz_s", "spilled", "loadavg"]
    return pd.DataFrame(rows).reindex(columns=cols)
