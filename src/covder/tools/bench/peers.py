"""Task 4: the peers' own operators (``peers.csv``): potpourri3d's vector heat solver
(connection Laplacian, transport) and lagrange's connection Laplacian."""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
import pandas as pd

from covder.core.resources import Measurement, measure
from covder.tools.bench.covariant import lagrange_operators
from covder.tools.bench.runner import Runner, loadavg, progress, safe_run

__all__ = ["bench_peers"]


def _w_lagrange_connection(level: int) -> dict:
    mesh, ops, _lm, setup = lagrange_operators(level)
    m = measure(lambda: ops.connection_laplacian())
    return {"faces": mesh.n_faces, "setup": setup, "op": m}


def _w_potpourri(level: int) -> dict:
    import potpourri3d as pp

    from covder.shapes import icosphere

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
        progress(f"{tool} {op}", L, m)
        rows.append({"tool": tool, "operation": op, "level": L, "faces": faces,
                     "seconds": m.seconds, "runs": m.runs, "peak_mb": m.peak_mb,
                     "loadavg": loadavg()})

    for L in levels:
        p = safe_run(runner, "potpourri3d", L, _w_potpourri, level=L)
        if p:
            add("potpourri3d", "vector_heat_solver", L, p["faces"], p["solver"])
            add("potpourri3d", "connection_laplacian", L, p["faces"], p["laplacian"])
            add("potpourri3d", "transport_tangent_vector_cold", L, p["faces"], p["cold"])
            add("potpourri3d", "transport_tangent_vector", L, p["faces"], p["warm"])
        g = safe_run(runner, "lagrange", L, _w_lagrange_connection, level=L)
        if g:
            add("lagrange", "differential_operators", L, g["faces"], g["setup"])
            add("lagrange", "connection_laplacian", L, g["faces"], g["op"])
    cols = ["tool", "operation", "level", "faces", "seconds", "runs", "peak_mb", "loadavg"]
    return pd.DataFrame(rows).reindex(columns=cols)

