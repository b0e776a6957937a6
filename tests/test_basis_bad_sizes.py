"""Basis sizes at the edge of what a mesh allows: the solver choice and clear errors."""

import numpy as np
import pytest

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


def test_a_p1_basis_too_large_for_a_coarse_mesh_says_so():
    # 13 vertices, 16 faces: the face averages of 9 or more P1 eigenfunctions are dependent
    # (was numpy's bare LinAlgError "Matrix is not positive definite")
    mesh = covder.shapes.hemisphere(1)
    with pytest.raises(ValueError, match="linearly dependent on this mesh"):
        covder.ScalarBasis(mesh, 11)
    assert covder.ScalarBasis(mesh, 8).size == 8
