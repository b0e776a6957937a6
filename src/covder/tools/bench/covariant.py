"""Tasks 1 and 2: full-resolution ∇̃_U V in covder against lagrange's
``DifferentialOperators.covariant_derivative()`` (``covariant_derivative.csv``).

The ``_w_*`` functions are the workers (module-level: spawned processes import them).
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import TYPE_CHECKING, Any

import numpy as np
import pandas as pd

from covder.core.resources import Measurement, measure
from covder.reduced import operators as rop
from covder.tools.bench.runner import NAN, Runner, loadavg, progress, safe_run, sphere_fields

if TYPE_CHECKING:
    from covder.core.mesh import Mesh

__all__ = ["bench_covariant_derivative", "lagrange_operators"]


def _w_covder_covariant(level: int) -> dict:
    from covder.core import operators as op
    from covder.core.mesh import Mesh

    mesh, U, V = sphere_fields(level)
    asm = measure(lambda: op.directional_derivative(mesh, U), keep=True)
    D = asm.result
    asm.result = None
    # the apply step of covariant_derivative(n_scalar=None), with D prebuilt
    app = measure(lambda: mesh.project_to_faces(D @ V))
    nnz = int(D.nnz)
    D = None  # free it before the end-to-end call
    tot = measure(lambda: rop.covariant_derivative(mesh, U, V, n_scalar=None))
    # from arrays, like a peer: Mesh construction (validation, topology, geometry)
    # alone, then Mesh + covariant_derivative(n_scalar=None)
    Vx = np.array(mesh.vertices, dtype=np.float64)
    Fx = np.array(mesh.faces, dtype=np.int64)
    build = measure(lambda: Mesh(Vx, Fx))
    full = measure(lambda: rop.covariant_derivative(Mesh(Vx, Fx), U, V, n_scalar=None))
    return {"faces": mesh.n_faces, "assembly": asm, "apply": app, "total": tot, "nnz": nnz,
            "mesh": build, "from_arrays": full}


def lagrange_operators(level: int) -> tuple[Mesh, Any, Any, Measurement]:
    """(mesh, lagrange ``DifferentialOperators``, its ``SurfaceMesh``, the setup's
    measurement) on the icosphere of ``level``; lagrange's arrays are built from
    covder's icosphere, and the setup timed is SurfaceMesh + DifferentialOperators."""
    from covder.experiments.peers import lagrange_module
    from covder.shapes import icosphere

    lagrange = lagrange_module()  # a clear error if pymeshlab's TBB came first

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
    mesh, ops, _lm, setup = lagrange_operators(level)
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
        load = loadavg()
        c = safe_run(runner, "covariant_derivative covder", L, _w_covder_covariant, level=L)
        if c:
            progress("covder directional_derivative", L, c["assembly"])
            progress("covder apply P(D V)", L, c["apply"])
            progress("covder covariant_derivative", L, c["total"])
            progress("covder Mesh(V, F)", L, c["mesh"])
            progress("covder Mesh + covariant_derivative", L, c["from_arrays"])
        g = safe_run(runner, "covariant_derivative lagrange", L, _w_lagrange_covariant, level=L)
        if g:
            progress("lagrange covariant_derivative", L, g["op"])
            progress("lagrange from arrays", L, g["from_arrays"])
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
