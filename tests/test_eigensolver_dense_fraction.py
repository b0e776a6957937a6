"""The automatic solver choice on a pencil asked for a large part of its spectrum."""

import numpy as np

import covder
from covder.reduced.eigensolver import DENSE_FRACTION, DENSE_MAX


def test_a_quarter_of_the_spectrum_is_solved_densely():
    # the curvature series (beyond the paper) asks a P1 basis of 300 on the 642-vertex sphere: one
    # Lanczos slice then spans the whole spectrum and found 641 of 642 (RuntimeError)
    mesh = covder.shapes.icosphere(3)
    assert mesh.n_vertices > DENSE_MAX and 300 * DENSE_FRACTION >= mesh.n_vertices
    auto = covder.ScalarBasis(mesh, 300, construction="p1")
    dense = covder.ScalarBasis(mesh, 300, construction="p1", solver="dense")
    assert auto.size == 300
    np.testing.assert_array_equal(auto.eigenvalues, dense.eigenvalues)
