"""Right on any mesh (issue 12): the unit sphere and the ellipsoid triangulated badly,
measured against their analytic answers with the paper's bases, with the automatic
choice (P1 bases on non-Delaunay meshes) and with the peers.

:func:`rough_mesh_experiment` runs one mesh and returns table rows (one per method)
plus the arrays its figure draws. The quantities, all at about 20k faces:

``transport_error``
    Mean angle (rad) between ``Γ_{U,t}(U) = exp(t ∇̃_U) U`` (U the rotation about x,
    N_D = 300, N_f = 200) and the exact transport, at ``t = π/2`` (a smooth answer);
    ``transport_error_2pi`` the same after a full turn
    (Figure 6's case, whose answer is nonsmooth along the singular curves); and
    ``best_error`` the best approximation of the exact answer in the basis at π/2.
``norm_ratio``
    ``‖Γ_{U,π/2}U‖ / ‖U‖`` (1: U is a Killing field, the flow preserves area).
``derivative_error``
    Relative RMSE of ∇̃_U V against the analytic ∇_U V for the generic quadratic pair
    of Figure 3, N_f = 100 (the ScalarBasis behind D̃_U), spheres and ellipsoids.
``dirichlet_e1``
    The smallest Dirichlet energy ``∫‖∇V‖² / ∫|V|²`` returned by
    ``smoothest_fields(VectorBasis(mesh, 200), 7)`` (analytic 1 on the unit sphere);
    the peers' smoothest fields in the same energy.
``connection_error``
    Largest relative deviation of the connection Laplacian's first 16 eigenvalues
    from 1 (×6) and 5 (×10) on the sphere (VectorBasis(300), N_f = 200; the peers'
    own operators). On ellipsoids ``connection_l1`` / ``connection_l2`` are the
    means of the two groups, compared with the acute ellipsoid's.
``steady_residual``
    ``mean‖P_curl(∇̃_U U)‖ / mean‖U‖`` of the Killing field ``axis × x`` with N_f = 100
    (Section 5.3's sanity check; 0 in the continuum); ``steady_residual_low`` with
    N_f = 49, the fluid model's default.
"""

from __future__ import annotations

import time

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from covder import shapes
from covder.apps.connection import connection_laplacian
from covder.apps.design import smoothest_fields
from covder.apps.fluids import CurlProjection, killing_field, steady_state_residual
from covder.apps.transport import DEFAULT_NORM_THRESHOLD
from covder.core.dec import triangulation_quality
from covder.core.measures import angle_between
from covder.core.mesh import Mesh
from covder.core.operators import rotate_90
from covder.experiments.convergence import SPHERE_PAIRS, rmse
from covder.reduced.basis import ScalarBasis, VectorBasis, resolve_construction
from covder.reduced.energies import field_energies
from covder.reduced.operators import covariant_derivative, nabla_u_matrix
from covder.shapes import analytic as an
from covder.shapes.analytic import sphere_transport_reference

__all__ = [
    "ROUGH_MESHES",
    "rough_mesh",
    "rough_mesh_experiment",
    "METHODS",
    "ELLIPSOID_AXES",
]

ELLIPSOID_AXES = shapes.ELLIPSOID_AXES

#: the meshes compared (names of :data:`covder.shapes.SHAPES`); every one has its vertices
#: exactly on the smooth surface, so the analytic references apply
ROUGH_MESHES = ("icosphere", "jittered_sphere", "flipped_sphere", "uv_sphere", "graded_sphere",
                "ellipsoid", "jittered_ellipsoid", "flipped_ellipsoid", "uv_ellipsoid")

#: covder's bases compared: the paper's Hodge construction (``dual="auto"``, which
#: falls back to the barycentric dual on these meshes: covder before issue 12) and the
#: default ``construction="auto"``
METHODS = ("hodge", "auto")


def rough_mesh(name: str, level: int = 5, seed: int = 0) -> tuple[str, Mesh]:
    """The surface kind and the mesh of a :data:`ROUGH_MESHES` entry.

    Built by :func:`covder.shapes.make`.

    Parameters
    ----------
    name : str
        A name of :data:`ROUGH_MESHES`.
    level : int, optional
        The mesh's level.
    seed : int, optional
        The seed of the jittered and flipped meshes.

    Returns
    -------
    surface : str
        "sphere" or "ellipsoid".
    mesh : Mesh

    Raises
    ------
    ValueError
        If ``name`` is not in :data:`ROUGH_MESHES`.

    Examples
    --------
    >>> from covder.experiments.rough import rough_mesh
    >>> surface, mesh = rough_mesh("jittered_sphere", 1)
    >>> surface, mesh.n_faces
    ('sphere', 80)
    """
    if name not in ROUGH_MESHES:
        raise ValueError(f"unknown rough mesh {name!r}; choose one of {', '.join(ROUGH_MESHES)}")
    return shapes.SURFACE_OF[name], shapes.make(name, level, seed=seed)


def _surface(kind: str) -> an.Ellipsoid:
    return an.UNIT_SPHERE if kind == "sphere" else an.Ellipsoid(ELLIPSOID_AXES)


def _transport(basis: VectorBasis, times: tuple[float, ...]) -> tuple[list[dict], NDArray]:
    """Figure 6's measures (:func:`covder.experiments.transport.transport_sphere_experiment`: angle
    error over the faces with ``|U| > DEFAULT_NORM_THRESHOLD``, best approximation in
    the basis, L² norm ratio) of ``Γ_{U,t}(U)`` for each t, from one ∇̃_U matrix;
    also the per-face angle error at the first t."""
    import scipy.linalg as sla


    mesh = basis.mesh
    U, _ = sphere_transport_reference(mesh, times[0])
    mask = np.linalg.norm(U, axis=1) > DEFAULT_NORM_THRESHOLD
    a = mesh.face_areas

    def mean(values):
        return float(np.sum(a[mask] * values[mask]) / np.sum(a[mask]))

    C = nabla_u_matrix(basis, U)
    coeff = basis.coefficients(U)
    out, first = [], None
    for t in times:
        exact = sphere_transport_reference(mesh, t)[1]
        ours = mesh.project_to_faces(basis.field(sla.expm(t * C) @ coeff))
        ang = angle_between(ours, exact)
        first = ang if first is None else first
        norm = np.sqrt(np.sum(a[:, None] * ours**2) / np.sum(a[:, None] * U**2))
        out.append({"error": mean(ang), "best": mean(angle_between(basis.project(exact), exact)),
                    "norm_ratio": float(norm)})
    return out, first


def _connection(eigenvalues: NDArray[np.float64], kind: str) -> dict[str, float]:
    """The first 16 eigenvalues: their largest relative error on the sphere (1 ×6,
    5 ×10; no analytic values on the ellipsoid) and the means of the two groups."""
    w = np.sort(np.asarray(eigenvalues, dtype=np.float64))[:16]
    exact = np.array([1.0] * 6 + [5.0] * 10)
    err = float(np.max(np.abs(w - exact) / exact)) if kind == "sphere" else np.nan
    return {"connection_error": err, "connection_l1": float(w[:6].mean()),
            "connection_l2": float(w[6:16].mean())}


def _covder_row(mesh: Mesh, kind: str, method: str, sizes: dict) -> tuple[dict, dict]:

    construction = "hodge" if method == "hodge" else "auto"
    t0 = time.perf_counter()
    sb = ScalarBasis(mesh, sizes["n_scalar"], construction=construction)
    vb = VectorBasis(mesh, sizes["n_vector"], scalar=sb, construction=construction)
    row = {"construction": vb.construction, "dual": vb.dual,
           "basis_seconds": time.perf_counter() - t0}
    arrays: dict[str, NDArray] = {}
    surface = _surface(kind)
    aU, aV = SPHERE_PAIRS["generic"]
    if kind == "ellipsoid":
        aU, aV = an.quadratic_field(1), an.quadratic_field(2)
    U = an.sample_face_field(mesh, surface, aU)
    V = an.sample_face_field(mesh, surface, aV)
    ref = an.covariant_derivative_reference(mesh, surface, aU, aV)
    W = covariant_derivative(mesh, U, V, n_scalar=sb.truncated(sizes["n_derivative"]))
    row["derivative_error"] = rmse(mesh, W - ref) / rmse(mesh, ref)
    small = vb.truncated(sizes["n_design"]).with_scalar(sb.truncated(sizes["n_design_scalar"]))
    try:
        row["dirichlet_e1"] = float(smoothest_fields(small, 7)[1][0])
        row["design_error"] = ""
    except ValueError as exc:  # a spurious mode: recorded, not raised
        row["dirichlet_e1"] = np.nan
        row["design_error"] = str(exc).split(":")[0] + ": spurious low-energy mode"
    L = connection_laplacian(vb)
    row.update(_connection(np.linalg.eigvalsh(L)[:16], kind))
    if kind == "sphere":
        (quarter, full), arrays["angle_error"] = _transport(vb, (np.pi / 2, 2 * np.pi))
        row.update({"transport_error": quarter["error"], "best_error": quarter["best"],
                    "norm_ratio": quarter["norm_ratio"], "transport_error_2pi": full["error"]})
        killing = killing_field(mesh, (0.3, 0.5, 0.8))
        for key, n in (("steady_residual", sizes["n_steady"]),
                       ("steady_residual_low", sizes["n_steady_low"])):
            row[key] = steady_state_residual(CurlProjection(sb.truncated(n)), killing)
    row["seconds"] = time.perf_counter() - t0
    return row, arrays


def _peer_rows(mesh: Mesh, kind: str, scalar: ScalarBasis) -> list[dict]:
    from covder.experiments import peers

    rows = []
    for name, spectrum, smoothest in (
            ("lagrange", peers.lagrange_connection_spectrum, peers.lagrange_smoothest),
            ("potpourri3d", peers.potpourri3d_connection_spectrum,
             peers.potpourri3d_smoothest)):
        row = {"method": name}
        try:
            spec = spectrum(mesh, 16)
            row.update(_connection(spec.eigenvalues, kind))
            p = smoothest(mesh)
            e1 = field_energies(mesh, p.face_field, scalar)
            e2 = field_energies(mesh, rotate_90(mesh, p.face_field), scalar)
            # phase average of V and JV (see covder.experiments.design.sphere_dirichlet_experiment)
            row["dirichlet_e1"] = 0.5 * (e1["dirichlet"] + e2["dirichlet"])
            row["dirichlet_e1_own"] = p.eigenvalue
            row["seconds"] = spec.seconds + p.seconds
        except Exception as exc:  # a peer that cannot run here: a row that says so
            row["design_error"] = f"{type(exc).__name__}: {exc}"
        rows.append(row)
    return rows


def rough_mesh_experiment(
    name: str, level: int = 5, *, seed: int = 0, methods: tuple[str, ...] = METHODS,
    peers: bool = True, n_vector: int = 300, n_scalar: int = 200, n_derivative: int = 100,
    n_design: int = 200, n_design_scalar: int = 100, n_steady: int = 100,
    n_steady_low: int = 49,
) -> tuple[pd.DataFrame, dict[str, NDArray]]:
    """One mesh of :data:`ROUGH_MESHES`: its quality and every measured quantity per method.

    See the module docstring for the quantities.

    Parameters
    ----------
    name : str
        A name of :data:`ROUGH_MESHES`.
    level : int, optional
        The mesh's level.
    seed : int, optional
        The seed of the jittered and flipped meshes.
    methods : tuple of str, optional
        covder's constructions compared (:data:`METHODS`).
    peers : bool, optional
        Whether to add lagrange and potpourri3d where they compute the same quantity.
    n_vector, n_scalar : int, optional
        The transport's and connection spectrum's basis sizes (n_vector ≥ 16).
    n_derivative : int, optional
        N_f of the covariant derivative.
    n_design, n_design_scalar : int, optional
        The design basis's sizes.
    n_steady, n_steady_low : int, optional
        N_f of the steady-state residuals.

    Returns
    -------
    rows : pandas.DataFrame
        One per method, with the mesh's quality (:func:`covder.dec.triangulation_quality`)
        and the measured quantities.
    arrays : dict of str to ndarray
        vertices, faces, area and the π/2 transport's angle error per face for each covder
        method (spheres).

    Raises
    ------
    ValueError
        If ``name`` is not in :data:`ROUGH_MESHES`.

    Examples
    --------
    >>> from covder.experiments.rough import rough_mesh_experiment
    >>> rows, arrays = rough_mesh_experiment(
    ...     "jittered_sphere", 1, peers=False, n_vector=16, n_scalar=20, n_derivative=10,
    ...     n_design=10, n_design_scalar=20, n_steady=16, n_steady_low=9)
    >>> rows["method"].tolist(), sorted(arrays)
    (['covder hodge', 'covder auto'],
     ['angle_error_auto', 'angle_error_hodge', 'area', 'faces', 'vertices'])
    """

    surface, mesh = rough_mesh(name, level, seed)
    q = triangulation_quality(mesh)
    base = {"mesh": name, "surface": surface, "level": int(level), "seed": int(seed),
            "faces": q["faces"], "obtuse_pct": 100.0 * q["obtuse_fraction"],
            "non_delaunay_edges": q["non_delaunay_edges"],
            "min_angle_deg": q["min_angle_deg"], "max_angle_deg": q["max_angle_deg"]}
    sizes = {"n_vector": n_vector, "n_scalar": n_scalar, "n_derivative": n_derivative,
             "n_design": n_design, "n_design_scalar": n_design_scalar, "n_steady": n_steady,
             "n_steady_low": n_steady_low}
    rows, arrays = [], {"vertices": mesh.vertices, "faces": mesh.faces,
                        "area": mesh.face_areas}
    scalar_for_peers = None
    done: dict[str, tuple[dict, dict]] = {}
    for method in methods:
        construction = "hodge" if method == "hodge" else resolve_construction(mesh)
        if construction == "hodge" and "hodge" in done:
            # "auto" is the paper's construction here (the controls): the same bases
            row, arr = done["hodge"]
        else:
            row, arr = _covder_row(mesh, surface, method, sizes)
            done[construction] = row, arr
        rows.append({**base, "method": f"covder {method}", **row})
        for key, value in arr.items():
            arrays[f"{key}_{method}"] = value
        if method == "auto":
            scalar_for_peers = ScalarBasis(mesh, n_design_scalar)
    if peers:
        sb = scalar_for_peers or ScalarBasis(mesh, n_design_scalar)
        rows += [{**base, **r} for r in _peer_rows(mesh, surface, sb)]
    return pd.DataFrame(rows), arrays
