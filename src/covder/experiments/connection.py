"""Experiments of the connection Laplacian (beyond the paper): its spectrum on the sphere
against ℓ(ℓ + 1) − 1 and the peers', and heat-flow smoothing of a noisy field."""

from __future__ import annotations

import time

import numpy as np
from numpy.typing import NDArray

from covder.apps.connection import (
    SMOOTHING_METHODS,
    connection_laplacian,
    connection_spectrum,
    smooth_field,
)
from covder.reduced.basis import VectorBasis
from covder.shapes.analytic import sphere_connection_spectrum


def noisy_field(mesh, clean: NDArray[np.float64], noise: float, seed: int
                ) -> NDArray[np.float64]:
    """``clean`` plus seeded i.i.d. Gaussian tangent noise per face.

    The standard deviation is ``noise`` times the RMS of ``clean``, per tangent direction.

    Parameters
    ----------
    mesh : Mesh
        The surface (F faces).
    clean : (F, 3) ndarray
        The tangent face field to perturb.
    noise : float
        The noise level relative to the RMS of ``clean``.
    seed : int
        The seed of the generator (the same seed gives the same field).

    Returns
    -------
    (F, 3) ndarray
        A tangent face field.

    Examples
    --------
    >>> import covder
    >>> from covder.experiments.connection import noisy_field
    >>> mesh = covder.shapes.icosphere(1)
    >>> clean = covder.VectorBasis(mesh, 4, n_scalar=10).fields[0]
    >>> V = noisy_field(mesh, clean, 0.5, seed=0)
    >>> V.shape, bool(np.allclose(V, noisy_field(mesh, clean, 0.5, seed=0)))
    ((80, 3), True)
    """
    rng = np.random.default_rng(int(seed))
    rms = np.sqrt(np.sum(mesh.face_areas[:, None] * clean**2) / mesh.total_area)
    return clean + mesh.project_to_faces(rng.normal(scale=noise * rms, size=clean.shape))


def _rel_error(mesh, X, Y) -> float:
    a = mesh.face_areas[:, None]
    return float(np.sqrt(np.sum(a * (X - Y) ** 2) / np.sum(a * Y**2)))


def smoothing_experiment(
    basis: VectorBasis, clean: NDArray[np.float64], times, *, noise: float = 1.0,
    seed: int = 0, L: NDArray[np.float64] | None = None,
) -> tuple[list[dict], dict[str, NDArray]]:
    """Heat-flow smoothing of a noisy field, each time with both smoothing methods.

    Smooths ``noisy_field(clean, noise, seed)`` for each time in ``times``. The error is
    measured against ``clean`` scaled by the best factor, since the flow also shrinks the
    clean field (by e^{-t λ}).

    Parameters
    ----------
    basis : VectorBasis
        The basis of the connection Laplacian.
    clean : (F, 3) ndarray
        The field before the noise.
    times : sequence of float
        The diffusion times t.
    noise : float, optional
        The noise level (:func:`noisy_field`).
    seed : int, optional
        The noise's seed.
    L : (k, k) ndarray, optional
        The connection Laplacian of ``basis`` if already assembled.

    Returns
    -------
    rows : list of dict
        t, method, rel_error, rel_error_raw, scale, seconds (a first row for the noisy field).
    arrays : dict of str to ndarray
        clean, noisy and the smoothed field of each t (expm): ``smoothed_t{t:g}``.

    Examples
    --------
    >>> import covder
    >>> from covder.experiments.connection import smoothing_experiment
    >>> basis = covder.VectorBasis(covder.shapes.icosphere(1), 10, n_scalar=10)
    >>> rows, arrays = smoothing_experiment(basis, basis.fields[0], [0.01])
    >>> [r["method"] for r in rows], sorted(arrays)
    (['noisy', 'expm', 'implicit'], ['clean', 'noisy', 'smoothed_t0.01'])
    >>> rows[1]["rel_error"] < rows[0]["rel_error"]
    True
    """
    mesh = basis.mesh
    L = connection_laplacian(basis) if L is None else L
    noisy = noisy_field(mesh, clean, noise, seed)
    a = mesh.face_areas[:, None]
    rows = [{"t": np.nan, "method": "noisy", "rel_error": _rel_error(mesh, noisy, clean),
             "rel_error_raw": _rel_error(mesh, noisy, clean), "scale": 1.0, "seconds": 0.0}]
    arrays: dict[str, NDArray] = {"clean": clean, "noisy": noisy}
    for t in times:
        for method in SMOOTHING_METHODS:
            t0 = time.perf_counter()
            S = smooth_field(basis, noisy, t, method=method, L=L)
            secs = time.perf_counter() - t0
            s = float(np.sum(a * S * clean) / np.sum(a * clean * clean))
            rows.append({"t": float(t), "method": method,
                         "rel_error": _rel_error(mesh, S / s, clean),
                         "rel_error_raw": _rel_error(mesh, S, clean), "scale": s,
                         "seconds": secs})
            if method == "expm":
                arrays[f"smoothed_t{t:g}"] = S
    return rows, arrays


def connection_spectrum_experiment(
    basis: VectorBasis, count: int, *, peers: bool = True
):
    """The ``count`` smallest eigenvalues of covder's ∇*∇ beside the peers' and the analytic.

    covder's connection Laplacian in ``basis``, potpourri3d's and adobe-lagrange's vertex
    connection Laplacians on the same mesh (generalised with their lumped mass matrices;
    :mod:`covder.experiments.peers`) and, when the mesh is a unit sphere, the analytic
    ℓ(ℓ + 1) - 1.

    Parameters
    ----------
    basis : VectorBasis
        The basis covder's Laplacian is assembled in.
    count : int
        How many eigenvalues.
    peers : bool, optional
        Whether to run potpourri3d and lagrange (their packages needed).

    Returns
    -------
    table : pandas.DataFrame
        Columns index, analytic (NaN unless a unit sphere), covder, potpourri3d, lagrange
        (with ``peers``), and the wall times seconds_covder (assembly of L from the basis
        and its eigensolve; the basis itself is built by the basis rule),
        seconds_potpourri3d, seconds_lagrange (assembly and eigensolve from the mesh),
        repeated on every row; n_fields, n_scalar, faces.
    L : (k, k) ndarray
        The assembled connection Laplacian.

    Examples
    --------
    >>> import covder
    >>> from covder.experiments.connection import connection_spectrum_experiment
    >>> basis = covder.VectorBasis(covder.shapes.icosphere(1), 10, n_scalar=10)
    >>> table, L = connection_spectrum_experiment(basis, 3, peers=False)
    >>> list(table["analytic"]), L.shape
    ([1.0, 1.0, 1.0], (10, 10))
    """
    import pandas as pd

    from covder.experiments.peers import (
        lagrange_connection_spectrum,
        potpourri3d_connection_spectrum,
    )

    mesh = basis.mesh
    t0 = time.perf_counter()
    L = connection_laplacian(basis)
    w, _ = connection_spectrum(basis, count, L)
    secs = time.perf_counter() - t0
    r = np.linalg.norm(mesh.vertices, axis=1)
    sphere = bool(np.allclose(r, 1.0, atol=1e-9))
    table = pd.DataFrame({
        "index": np.arange(count),
        "analytic": sphere_connection_spectrum(count) if sphere else np.full(count, np.nan),
        "covder": w,
    })
    table["seconds_covder"] = secs
    if peers:
        for fn in (potpourri3d_connection_spectrum, lagrange_connection_spectrum):
            spec = fn(mesh, count)
            table[spec.name] = spec.eigenvalues
            table[f"seconds_{spec.name}"] = spec.seconds
    table["n_fields"] = basis.size
    table["n_scalar"] = -1 if basis.n_scalar is None else basis.n_scalar
    table["faces"] = mesh.n_faces
    return table, L
