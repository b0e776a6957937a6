"""Experiments of the shape operator (beyond the paper): principal curvatures on the
sphere, ellipsoid and torus against the analytic ones and lagrange's, convergence slopes."""

from __future__ import annotations

import time

import numpy as np
from numpy.typing import NDArray

from covder.apps.curvature import shape_operator
from covder.core.mesh import Mesh
from covder.experiments.ablations import face_shape_operator
from covder.experiments.convergence import loglog_slope
from covder.experiments.peers import lagrange_principal_curvatures
from covder.reduced.basis import ScalarBasis
from covder.shapes.analytic import Ellipsoid, Torus, principal_curvatures_reference


# --------------------------------------------------------------------------- validation
def relative_rmse(weights: NDArray[np.float64], k1: NDArray[np.float64],
                  k2: NDArray[np.float64], r1: NDArray[np.float64],
                  r2: NDArray[np.float64]) -> float:
    """Weighted relative RMSE of principal curvatures against a reference.

    ``sqrt(Σ w ((k1 - r1)² + (k2 - r2)²) / Σ w (r1² + r2²))``, the weights being face or
    vertex areas.

    Parameters
    ----------
    weights : (n,) ndarray
        Areas of the sample points.
    k1, k2 : (n,) ndarray
        The measured principal curvatures.
    r1, r2 : (n,) ndarray
        The reference ones.

    Returns
    -------
    float
        The relative error (0 when equal).

    Examples
    --------
    >>> from covder.experiments.curvature import relative_rmse
    >>> w, one = np.ones(4), np.ones(4)
    >>> relative_rmse(w, 1.1 * one, 1.1 * one, one, one)
    0.1
    """
    num = np.sum(weights * ((k1 - r1) ** 2 + (k2 - r2) ** 2))
    return float(np.sqrt(num / np.sum(weights * (r1**2 + r2**2))))


def reference_surface(shape: str, axes=(1.0, 0.85, 0.7)) -> Ellipsoid | Torus:
    """The analytic surface of a ``covder.shapes.make`` name.

    'sphere' (the unit sphere), 'ellipsoid' (``axes``) or 'torus' (R = 1, r = 0.4).

    Parameters
    ----------
    shape : {"sphere", "ellipsoid", "torus"}
        The shape's name.
    axes : tuple of float, optional
        The ellipsoid's semi-axes.

    Returns
    -------
    Ellipsoid or Torus
        The analytic surface (:mod:`covder.shapes.analytic`).

    Raises
    ------
    ValueError
        If ``shape`` has no analytic curvature.

    Examples
    --------
    >>> from covder.experiments.curvature import reference_surface
    >>> type(reference_surface("torus")).__name__
    'Torus'
    """
    if shape == "sphere":
        return Ellipsoid()
    if shape == "ellipsoid":
        return Ellipsoid(tuple(float(a) for a in axes))
    if shape == "torus":
        return Torus()
    raise ValueError(f"no analytic curvature for shape {shape!r}; choose sphere, ellipsoid "
                     f"or torus")


def vertex_areas(mesh: Mesh) -> NDArray[np.float64]:
    """Barycentric vertex areas: a third of each incident face.

    Parameters
    ----------
    mesh : Mesh
        The surface (n vertices).

    Returns
    -------
    (n,) ndarray
        Summing to the total area.

    Examples
    --------
    >>> import covder
    >>> from covder.experiments.curvature import vertex_areas
    >>> mesh = covder.shapes.icosphere(1)
    >>> bool(np.isclose(vertex_areas(mesh).sum(), mesh.total_area))
    True
    """
    va = np.zeros(mesh.n_vertices)
    np.add.at(va, mesh.faces.ravel(), np.repeat(mesh.face_areas / 3.0, 3))
    return va


def curvature_experiment(
    mesh: Mesh,
    surface: Ellipsoid | Torus,
    scalar: ScalarBasis | None,
    *,
    n_scalar: int = 300,
    peers: bool = True,
) -> tuple[dict, dict[str, NDArray]]:
    """Principal curvatures of one mesh against the analytic ones, by every method.

    covder's default (:func:`~covder.shape_operator` with a P1 basis of ``n_scalar``
    functions, vertex normals and the P1 gradient), covder's face-based reduced variant
    (the paper's D̃ of the face normals in ``scalar``; skipped when None), covder at full
    resolution, and adobe-lagrange's vertex-based ``polyddg.compute_principal_curvatures``.

    Fairness: covder's values are per face, compared at each face's surface point (the
    barycenter mapped onto the surface); lagrange's are per vertex, compared at the
    vertices (which lie on the surface) with barycentric vertex areas as weights — each
    method at its own sample points — and additionally averaged to faces (mean of the
    three corners) against the face reference. Times: the operator only (covder: given
    the scalar basis, whose eigensolve is timed separately as ``seconds_basis``;
    lagrange: operator assembly and curvature computation from the mesh).

    Parameters
    ----------
    mesh : Mesh
        The surface.
    surface : Ellipsoid or Torus
        Its analytic surface (:func:`reference_surface`).
    scalar : ScalarBasis or None
        The basis of the face-based variant (None skips it).
    n_scalar : int, optional
        The size of the P1 basis of covder's default (capped at the vertex count).
    peers : bool, optional
        Whether to run lagrange (its package needed).

    Returns
    -------
    row : dict
        faces, h, rmse_rel and max_abs errors of every method, seconds, the asymmetry (RMS
        and max).
    arrays : dict of str to ndarray
        The per-face and per-vertex curvatures and references (for the figure).

    Examples
    --------
    >>> import covder
    >>> from covder.experiments.curvature import curvature_experiment, reference_surface
    >>> mesh = covder.shapes.icosphere(1)
    >>> row, arrays = curvature_experiment(mesh, reference_surface("sphere"), None,
    ...                                    n_scalar=20, peers=False)
    >>> row["faces"], row["rmse_rel_covder"] < 0.1, arrays["k1_covder"].shape
    (80, True, (80,))
    """

    r1, r2, _, _ = principal_curvatures_reference(surface, mesh.barycenters)
    a = mesh.face_areas
    row: dict = {"faces": mesh.n_faces, "vertices": mesh.n_vertices,
                 "h": mesh.mean_edge_length}
    arrays: dict[str, NDArray] = {"vertices": mesh.vertices, "faces": mesh.faces,
                                  "k1_ref": r1, "k2_ref": r2}
    t = time.perf_counter()
    p1 = ScalarBasis(mesh, min(int(n_scalar), mesh.n_vertices), construction="p1")
    row["seconds_basis"] = time.perf_counter() - t
    variants = [("covder", lambda: shape_operator(mesh, p1)),
                ("covder_full", lambda: shape_operator(mesh, None))]
    if scalar is not None:  # the paper's D̃ of the face normals, in any basis
        variants.append(("covder_face", lambda: face_shape_operator(mesh, scalar)))
    for name, run in variants:
        t = time.perf_counter()
        S = run()
        row[f"seconds_{name}"] = time.perf_counter() - t
        row[f"rmse_rel_{name}"] = relative_rmse(a, S.k1, S.k2, r1, r2)
        row[f"max_abs_{name}"] = float(max(np.abs(S.k1 - r1).max(), np.abs(S.k2 - r2).max()))
        row[f"asymmetry_rms_{name}"] = float(np.sqrt(np.sum(a * S.asymmetry**2) / a.sum()))
        row[f"asymmetry_max_{name}"] = float(S.asymmetry.max())
        arrays[f"k1_{name}"], arrays[f"k2_{name}"] = S.k1, S.k2
    row["n_scalar"] = p1.size
    row["n_scalar_face"] = -1 if scalar is None else scalar.size
    if peers:
        v1, v2, _, _ = principal_curvatures_reference(surface, mesh.vertices)
        lg = lagrange_principal_curvatures(mesh)
        row["seconds_lagrange"] = lg.seconds
        row["rmse_rel_lagrange"] = relative_rmse(vertex_areas(mesh), lg.kmax, lg.kmin, v1, v2)
        row["max_abs_lagrange"] = float(max(np.abs(lg.kmax - v1).max(),
                                            np.abs(lg.kmin - v2).max()))
        f1, f2 = lg.kmax[mesh.faces].mean(axis=1), lg.kmin[mesh.faces].mean(axis=1)
        row["rmse_rel_lagrange_faces"] = relative_rmse(a, f1, f2, r1, r2)
        arrays.update(k1_lagrange=lg.kmax, k2_lagrange=lg.kmin, k1_vertex_ref=v1,
                      k2_vertex_ref=v2)
    return row, arrays


def curvature_slopes(table, methods=("covder", "covder_face", "covder_full",
                                     "lagrange")):
    """Least-squares log-log slopes of ``rmse_rel_<method>`` against h per shape.

    With the level range they span (:func:`covder.experiments.convergence.loglog_slope`);
    methods missing from ``table`` or with fewer than two levels are skipped.

    Parameters
    ----------
    table : pandas.DataFrame
        Rows of :func:`curvature_experiment` with columns shape and level.
    methods : sequence of str, optional
        The methods whose ``rmse_rel_<method>`` columns are fitted.

    Returns
    -------
    pandas.DataFrame
        Columns shape, method, levels, slope, rmse_rel_finest.

    Examples
    --------
    >>> import pandas as pd
    >>> from covder.experiments.curvature import curvature_slopes
    >>> table = pd.DataFrame({"shape": ["sphere"] * 2, "level": [1, 2], "h": [0.2, 0.1],
    ...                       "rmse_rel_covder": [0.04, 0.01]})
    >>> curvature_slopes(table).round(3).to_dict("records")
    [{'shape': 'sphere', 'method': 'covder', 'levels': '1-2', 'slope': 2.0,
      'rmse_rel_finest': 0.01}]
    """
    import pandas as pd

    rows = []
    for shape, g in table.groupby("shape", sort=False):
        g = g.sort_values("level")
        for method in methods:
            col = f"rmse_rel_{method}"
            if col not in g or g[col].isna().any() or len(g) < 2:
                continue
            rows.append({"shape": shape, "method": method,
                         "levels": f"{g['level'].min()}-{g['level'].max()}",
                         "slope": loglog_slope(g["h"], g[col]),
                         "rmse_rel_finest": float(g[col].iloc[-1])})
    return pd.DataFrame(rows)
