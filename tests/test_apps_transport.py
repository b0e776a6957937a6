"""covder.transport's smoothness measure across a hinge of any angle and its keyword-only
API (issue 23: the module's own tests catch its mutants). Two triangles, or icosphere 1.
"""

from __future__ import annotations

import numpy as np
import pytest

import covder
from covder.apps import transport as tr


@pytest.mark.parametrize("beta_deg", [30.0, 60.0, 120.0, 150.0])
def test_face_variation_unfolds_a_hinge_of_any_angle(beta_deg):
    # face 0 in the plane z = 0 (y > 0), face 1 spanned by the hinge (the x axis) and
    # u = (0, cos β, sin β): unfolding face 1 about the hinge into face 0's plane sends u
    # to (0, -1, 0), so (a, -1, 0) in face 0 continues straight as a x̂ + u in face 1
    beta = np.radians(beta_deg)
    u = np.array([0.0, np.cos(beta), np.sin(beta)])
    v = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0.3, 0, 0] + 2.0 * u])
    mesh = covder.Mesh(v, np.array([[0, 1, 2], [1, 0, 3]]), closed=False)
    a = 0.5  # a component along the hinge: kept by the unfolding (Rodrigues' d dᵀ term)
    straight = np.array([[a, -1.0, 0.0], a * np.array([1.0, 0, 0]) + u])
    assert tr.face_variation(mesh, straight) == pytest.approx(0.0, abs=1e-14)
    # the along-hinge part reversed in face 1: a jump of 2a over the mean norm
    bent = np.array([[a, -1.0, 0.0], -a * np.array([1.0, 0, 0]) + u])
    mean = np.sqrt(1 + a * a)
    assert tr.face_variation(mesh, bent) == pytest.approx(2 * a / mean, rel=1e-12)
    # ambient: the straight field jumps by |(0, -1, 0) - u|, the fold itself
    assert tr.face_variation(mesh, straight, intrinsic=False) == pytest.approx(
        np.linalg.norm([0.0, -1.0, 0.0] - u) / mean, rel=1e-12)


def test_options_are_keyword_only():
    mesh = covder.shapes.icosphere(1)
    basis = covder.VectorBasis(mesh, 6, n_scalar=10)
    U = mesh.project_to_faces(np.cross(mesh.barycenters, [0.0, 0.0, 1.0]))
    C = covder.nabla_u_matrix(basis, U)
    with pytest.raises(TypeError):
        tr.face_variation(mesh, U, False)
    with pytest.raises(TypeError):
        tr.transport_operator(basis, U, 1.0, C)
    with pytest.raises(TypeError):
        tr.parallel_transport(basis, U, U, 1.0, "expm", C)
    with pytest.raises(TypeError):
        tr.transport_norm(basis, U, U, 1.0, "expm", None)
    # the keywords themselves work, and C given is C used
    np.testing.assert_array_equal(tr.transport_operator(basis, U, 1.0, C=C),
                                  tr.transport_operator(basis, U, 1.0))
    other = covder.ScalarBasis(covder.shapes.icosphere(0), 5)
    with pytest.raises(ValueError, match="scalar basis has 20 faces, mesh 80"):
        tr.transport_norm(basis, U, U, 1.0, scalar=other)
