"""The applications, measured in this process (only times, or memory measured by the
experiment itself): fluids (``fluids.csv``, :func:`benchmark`), and beyond the paper
the shape operator (``curvature.csv``), the connection Laplacian (``connection.csv``)
and full-resolution transport (``transport.csv``)."""

from __future__ import annotations

import time
from collections.abc import Iterable, Sequence
from functools import partial

import numpy as np
import pandas as pd

from covder.apps.fluids import FluidModel, simulate
from covder.core.resources import measure
from covder.tools.bench.runner import progress, sphere_fields

__all__ = ["bench_fluids", "bench_curvature", "bench_connection", "bench_transport",
           "benchmark"]


def bench_fluids(level: int = 5, n_vector: int = 300, n_scalar: int = 49,
                 n_steps: int = 1000) -> pd.DataFrame:
    """Fluids (issue 5): the reduced Euler model on the unit sphere of ``level``:
    model build, one right-hand side, and runs of ``n_steps`` steps with RK45 and the
    energy-preserving exponential scheme (:func:`benchmark`). Runs in
    this process: only times are recorded (the basis build is not part of it)."""
    from covder.apps import fluids
    from covder.reduced.basis import ScalarBasis, VectorBasis

    mesh = sphere_fields(level)[0]
    scalar = ScalarBasis(mesh, max(n_scalar, n_vector // 2 + 13))
    basis = VectorBasis(mesh, n_vector, scalar=scalar)
    # the viscous (Killing) form needs degree ℓ+1 resolved: N_f = 2 n_scalar, as the
    # workflow's fluids.viscosity.n_scalar (100 for N_f = 49)
    viscous = scalar.truncated(min(scalar.size, 2 * n_scalar + 2))
    model = fluids.FluidModel.build(basis, scalar=scalar.truncated(n_scalar),
                                    viscous_scalar=viscous)
    df = benchmark(model, n_steps, viscosity=0.05)
    df.insert(0, "level", level)
    progress("fluids", level, float(df["seconds"].sum()))
    return df


def bench_curvature(levels: Iterable[int] = (3, 4, 5, 6), n_scalar: int = 200) -> pd.DataFrame:
    """Beyond the paper: ``shape_operator`` on the ellipsoid series, reduced (N_f =
    ``n_scalar``, the bases prebuilt: the P1 one of the default, the Hodge one shared
    with Figures 3-4 for the face-based variant) and full resolution, against
    lagrange's ``compute_principal_curvatures`` on the same mesh. In this process; the
    accuracy columns come from :func:`covder.experiments.curvature.relative_rmse` against the
    analytic curvatures (lagrange's at its vertices)."""
    from covder.apps.curvature import shape_operator
    from covder.experiments import peers
    from covder.experiments.curvature import reference_surface, relative_rmse, vertex_areas
    from covder.reduced.basis import ScalarBasis
    from covder.shapes import ellipsoid
    from covder.shapes.analytic import principal_curvatures_reference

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
             partial(shape_operator, mesh, sb),  # a Hodge basis: the face-based variant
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
            progress("curvature", L, m, f"{tool} {op}")
    return pd.DataFrame(rows)


def bench_connection(level: int = 5, n_vector: int = 300, n_scalar: int = 200,
                     count: int = 30) -> pd.DataFrame:
    """Beyond the paper: ``connection_laplacian`` (∇*∇ in the vector basis) and its
    ``count`` smallest eigenvalues on the unit sphere of ``level``, against
    potpourri3d's and lagrange's connection Laplacians (assembly + the same number of
    eigenvalues with their mass matrices). The basis build is reported on its own row
    (it is shared with Figure 6). Accuracy: largest relative error against
    ℓ(ℓ+1) − 1."""
    from covder.apps.connection import connection_spectrum
    from covder.experiments import peers
    from covder.reduced.basis import ScalarBasis, VectorBasis
    from covder.shapes.analytic import sphere_connection_spectrum

    mesh = sphere_fields(level)[0]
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
        progress("connection", level, m, tool)
    return pd.DataFrame(rows)


def bench_transport(levels: Iterable[int] = (4, 5, 6),
                    methods: Sequence[str] = ("vertex-skew", "face-skew")) -> pd.DataFrame:
    """Beyond the paper: full-resolution transport Γ̃_{U,2π}U on the unit sphere
    (:func:`covder.experiments.fullres.fullres_sphere_experiment`: assembly and one expm_multiply
    action, peak memory, and the angle error against the exact transport). The
    reduced-basis transport is a k × k ``expm`` (``fig06_transport.csv``: 0.03 s for
    N_D = 300) once the basis exists (``bases.csv``)."""
    from covder.experiments.fullres import fullres_sphere_experiment

    frames = []
    for L in levels:
        mesh = sphere_fields(L)[0]
        df, _ = fullres_sphere_experiment(mesh, methods, history=None, measure_memory=True)
        df.insert(0, "level", L)
        frames.append(df)
        progress("transport", L, float((df["time_assemble"] + df["time_transport"]).sum()))
    return pd.concat(frames, ignore_index=True)[
        ["level", "faces", "method", "dofs", "time_assemble", "time_transport", "peak_mb",
         "angle_error", "norm_ratio"]]


def benchmark(
    model: FluidModel,
    n_steps: int = 1000,
    methods: list[str] | tuple[str, ...] = ("RK45", "exponential-skew"),
    *,
    t_end: float = 1.0,
    repeat: int = 200,
    seed: int = 0,
    viscosity: float = 0.0,
):
    """Timings for ``make bench``: one :meth:`FluidModel.rhs` (best of ``repeat``), the
    model build (:attr:`FluidModel.build_seconds`), and a run of at least ``n_steps``
    steps per method from a seeded smooth divergence-free state (RK45/DOP853 with
    ``max_step = t_end / n_steps``; the exponential methods with exactly ``n_steps``).
    The loop does no mesh-sized work: only the two saved frames touch the mesh.
    With ``viscosity`` > 0 also the deformation form's build (task "viscous_form") and
    the same runs with that viscosity (task "simulate_viscous"; energy_drift is then
    the energy lost).

    Returns a DataFrame with columns task, method, n_faces, n_vector, n_scalar,
    n_steps, nfev, seconds, energy_drift.
    """
    rng = np.random.default_rng(seed)
    Q = model.subspace
    b = rng.normal(size=Q.shape[1]) * np.exp(-np.arange(Q.shape[1]) / 10.0)
    a0 = Q @ (b / np.linalg.norm(b))
    base = {"n_faces": model.basis.mesh.n_faces, "n_vector": model.size,
            "n_scalar": model.n_scalar}
    best = np.inf
    for _ in range(int(repeat)):
        t0 = time.perf_counter()
        model.rhs(a0)
        best = min(best, time.perf_counter() - t0)
    rows = [{"task": "build", "method": "", **base, "n_steps": 0, "nfev": 0,
             "seconds": model.build_seconds, "energy_drift": np.nan},
            {"task": "rhs", "method": "", **base, "n_steps": 0, "nfev": 1, "seconds": best,
             "energy_drift": np.nan}]
    tasks = [("simulate", 0.0)]
    if viscosity > 0:
        t0 = time.perf_counter()
        model.viscous_subspace_matrix()
        rows.append({"task": "viscous_form", "method": "", **base, "n_steps": 0, "nfev": 0,
                     "seconds": time.perf_counter() - t0, "energy_drift": np.nan})
        tasks.append(("simulate_viscous", float(viscosity)))
    for task, nu in tasks:
        for method in methods:
            kw = ({"n_steps": n_steps} if method.startswith("exponential")
                  else {"max_step": t_end / n_steps})
            sim = simulate(model, a0, t_end, 2, method, keep_vorticity=False, viscosity=nu,
                           **kw)
            drift = float(abs(sim.diagnostics["energy_ratio"].iloc[-1] - 1))
            rows.append({"task": task, "method": method, **base, "n_steps": sim.n_steps,
                         "nfev": sim.nfev, "seconds": sim.wall_seconds, "energy_drift": drift})
    return pd.DataFrame(rows)

