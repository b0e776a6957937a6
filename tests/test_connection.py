"""The connection Laplacian ∇*∇ in a vector basis and heat-flow smoothing
(covder.connection), and the peers' connection spectra (covder.peers).

Tolerances are the measured errors (in comments) plus a margin."""

import numpy as np
import pytest

import covder
from covder import shapes
from covder.apps.connection import connection_laplacian, connection_spectrum, smooth_field
from covder.experiments.connection import (
    connection_spectrum_experiment,
    noisy_field,
    smoothing_experiment,
)
from covder.experiments.peers import lagrange_connection_spectrum, potpourri3d_connection_spectrum
from covder.reduced.energies import energy_matrices
from covder.shapes.analytic import (
    UNIT_SPHERE,
    rotation_field,
    sample_face_field,
    sphere_connection_spectrum,
)


@pytest.fixture(scope="module")
def sphere3():
    mesh = shapes.icosphere(3)
    basis = covder.VectorBasis(mesh, 40, 100)
    return basis, connection_laplacian(basis)


def _clusters(w, rtol=0.02):
    """(mean, size) of runs of eigenvalues within rtol of the run's first."""
    out, start = [], 0
    for i in range(1, len(w) + 1):
        if i == len(w) or w[i] > w[start] * (1 + rtol):
            out.append((float(np.mean(w[start:i])), i - start))
            start = i
    return out


def test_sphere_reference():
    w = sphere_connection_spectrum(31)
    assert list(w[:6]) == [1.0] * 6 and list(w[6:16]) == [5.0] * 10
    assert list(w[16:30]) == [11.0] * 14 and w[30] == 19.0


def test_is_the_dirichlet_form(sphere3):
    basis, L = sphere3
    assert L.shape == (40, 40)
    assert np.array_equal(L, energy_matrices(basis).dirichlet)  # reused, not re-derived
    assert np.allclose(L, L.T)
    assert np.linalg.eigvalsh(L).min() > 0


def test_sphere_spectrum_level3(sphere3):
    basis, L = sphere3
    w, X = connection_spectrum(basis, 30, L)
    # measured at level 3 (N_D 40, N_f 100): 0.9956-1.0037, 4.943-4.967, 10.705-10.766
    clusters = _clusters(w)
    assert [size for _, size in clusters] == [6, 10, 14]
    assert np.allclose(w[:6], 1, rtol=6e-3)
    assert np.allclose(w[6:16], 5, rtol=1.5e-2)
    assert np.allclose(w[16:30], 11, rtol=3.5e-2)
    assert np.allclose(X.T @ X, np.eye(30), atol=1e-10)
    # deterministic sign: each vector's largest entry positive
    assert np.all(X[np.argmax(np.abs(X), axis=0), np.arange(30)] > 0)


def test_killing_field_energy(sphere3):
    """A Killing field of the unit sphere has ∫‖∇V‖² / ∫|V|² = K = 1."""
    basis, L = sphere3
    V = sample_face_field(basis.mesh, UNIT_SPHERE, rotation_field((0.3, 0.5, 0.8)))
    a = basis.coefficients(V)
    assert abs(a @ L @ a / (a @ a) - 1) < 6e-3  # measured within the first cluster


def test_smoothing(sphere3):
    basis, L = sphere3
    mesh = basis.mesh
    clean = sample_face_field(mesh, UNIT_SPHERE, rotation_field((0.3, 0.5, 0.8)))
    noisy = noisy_field(mesh, clean, 1.0, seed=3)
    assert np.array_equal(noisy, noisy_field(mesh, clean, 1.0, seed=3))
    # t = 0 is the projection; the flow is a semigroup and shrinks the norm
    assert np.allclose(smooth_field(basis, noisy, 0.0, L=L), basis.project(noisy))
    V1 = smooth_field(basis, noisy, 0.03, L=L)
    V2 = smooth_field(basis, smooth_field(basis, noisy, 0.01, L=L), 0.02, L=L)
    assert np.allclose(V1, V2, atol=1e-10)
    a = mesh.face_areas[:, None]
    assert np.sum(a * V1**2) < np.sum(a * basis.project(noisy) ** 2)
    # implicit Euler agrees with the exact flow to O(t²)
    Vi = smooth_field(basis, noisy, 1e-4, method="implicit", L=L)
    Ve = smooth_field(basis, noisy, 1e-4, L=L)
    assert np.sqrt(np.sum(a * (Vi - Ve) ** 2) / np.sum(a * Ve**2)) < 1e-4
    # L is recomputed when not given
    assert np.allclose(smooth_field(basis, noisy, 0.03), V1)


def test_smoothing_experiment(sphere3):
    basis, L = sphere3
    clean = sample_face_field(basis.mesh, UNIT_SPHERE, rotation_field((0.3, 0.5, 0.8)))
    rows, arrays = smoothing_experiment(basis, clean, [0.0, 0.05], noise=1.0, seed=7, L=L)
    err = {(r["method"], r["t"] if r["t"] == r["t"] else None): r["rel_error"] for r in rows}
    # measured at level 3: noisy 1.40, t = 0 (projection only) 0.18, t = 0.05 0.12
    assert err[("noisy", None)] > 1.2
    assert err[("expm", 0.05)] < err[("expm", 0.0)] < 0.3
    assert err[("expm", 0.05)] < 0.16
    assert "smoothed_t0.05" in arrays


def test_bad_input(sphere3):
    basis, L = sphere3
    mesh = basis.mesh
    sb = covder.ScalarBasis(mesh, 10)
    with pytest.raises(ValueError, match="VectorBasis"):
        connection_laplacian(sb)
    with pytest.raises(ValueError, match="VectorBasis"):
        smooth_field(sb, np.zeros((mesh.n_faces, 3)), 0.1)
    V = mesh.project_to_faces(np.ones((mesh.n_faces, 3)))
    with pytest.raises(ValueError, match="non-negative"):
        smooth_field(basis, V, -1.0, L=L)
    with pytest.raises(ValueError, match="method"):
        smooth_field(basis, V, 0.1, method="rk4", L=L)
    with pytest.raises(ValueError, match="not tangent"):
        smooth_field(basis, mesh.face_normals, 0.1, L=L)
    with pytest.raises(ValueError, match="L must be"):
        smooth_field(basis, V, 0.1, L=np.eye(3))
    with pytest.raises(ValueError, match="count"):
        connection_spectrum(basis, 41, L)
    with pytest.raises(ValueError, match="spurious"):
        connection_laplacian(covder.VectorBasis(mesh, 30, 10))


def test_peer_spectra_and_experiment(sphere3):
    basis, _ = sphere3
    mesh = basis.mesh
    for fn in (potpourri3d_connection_spectrum, lagrange_connection_spectrum):
        spec = fn(mesh, 16)
        assert spec.eigenvalues.shape == (16,)
        # measured at level 3: potpourri3d 1.000004 / 4.977, lagrange 1.0011 / 4.979
        assert [size for _, size in _clusters(spec.eigenvalues[:16])] == [6, 10]
        assert np.allclose(spec.eigenvalues[:6], 1, rtol=2e-3)
    table, _ = connection_spectrum_experiment(basis, 30)
    assert list(table.columns[:3]) == ["index", "analytic", "covder"]
    assert {"potpourri3d", "lagrange", "seconds_covder"} <= set(table.columns)
    assert np.allclose(table["analytic"], sphere_connection_spectrum(30))


@pytest.mark.slow
def test_sphere_spectrum_level5_within_one_percent():
    """Level 5, N_D = 100, N_f = 200: measured 0.9997-1.0002 / 4.9964-4.9979 /
    10.981-10.985."""
    mesh = shapes.icosphere(5)
    basis = covder.VectorBasis(mesh, 100, 200)
    w, _ = connection_spectrum(basis, 30)
    assert [size for _, size in _clusters(w)] == [6, 10, 14]
    assert np.allclose(w, sphere_connection_spectrum(30), rtol=1e-2)
    assert np.allclose(w, sphere_connection_spectrum(30), rtol=2.5e-3)
