"""The cheaper paths of the spectra jobs give the results of the paths they replace."""

from __future__ import annotations

import numpy as np
import pytest

import covder
from covder import shapes
from covder.experiments import peers


@pytest.fixture(scope="module")
def sphere3():
    return shapes.icosphere(3)


def test_peer_spectrum_from_one_shift_is_certified_and_equal(sphere3, monkeypatch):
    """A peer's eigenvalues come from one shift-invert solve certified by one inertia
    count (the sliced solver is not called), equal to the sliced solver's to round-off
    (measured 2e-14 relative on the icosphere's connection Laplacians at level 5)."""
    sliced = peers.potpourri3d_laplace_spectrum(sphere3, 16).eigenvalues  # 1 + 3 + 5 + 7
    ref = covder.ScalarBasis(sphere3, 16, construction="p1").eigenvalues

    def refuse(*args, **kwargs):
        raise AssertionError("the sliced solver ran")

    monkeypatch.setattr(peers, "smallest_eigenpairs", refuse)
    for fn in (peers.potpourri3d_laplace_spectrum, peers.potpourri3d_connection_spectrum,
               peers.lagrange_connection_spectrum):
        w = fn(sphere3, 16).eigenvalues
        assert w.shape == (16,) and np.all(np.diff(w) >= 0)
    w = peers.potpourri3d_laplace_spectrum(sphere3, 16).eigenvalues
    np.testing.assert_allclose(w, sliced, rtol=1e-11, atol=1e-11)
    np.testing.assert_allclose(w, ref, rtol=1e-8, atol=1e-9)  # the same cotan pencil


def test_curvature_experiment_covder_column_is_the_shape_operator_of_the_p1_basis():
    """The experiment's covder column is shape_operator with the P1 ScalarBasis, on a
    mesh without symmetry."""
    from covder.experiments.curvature import curvature_experiment, reference_surface

    mesh = shapes.torus(1)
    basis = covder.ScalarBasis(mesh, 40, construction="p1")
    S = covder.shape_operator(mesh, basis)
    row, arrays = curvature_experiment(mesh, reference_surface("torus"), None, n_scalar=40,
                                       peers=False)
    assert row["n_scalar"] == 40
    np.testing.assert_allclose(arrays["k1_covder"], S.k1, rtol=0, atol=1e-11)
    np.testing.assert_allclose(arrays["k2_covder"], S.k2, rtol=0, atol=1e-11)
