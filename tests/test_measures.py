"""covder.core.measures: angles, L² norms, masked means, wall flux and angle defects,
by hand on one or two triangles and against exact values on closed surfaces."""

from __future__ import annotations

import numpy as np
import pytest

import covder
from covder import shapes
from covder.core import measures


def test_angle_between_by_hand():
    X = np.array([[1.0, 0, 0], [1.0, 0, 0], [1.0, 0, 0], [0, 2.0, 0], [1.0, 1e-9, 0]])
    Y = np.array([[0, 3.0, 0], [-1.0, 0, 0], [2.0, 0, 0], [0, 1.0, 1.0], [1.0, 0, 0]])
    np.testing.assert_allclose(measures.angle_between(X, Y),
                               [np.pi / 2, np.pi, 0.0, np.pi / 4, 1e-9], rtol=1e-12, atol=0)
    # unsigned: the same either way round
    np.testing.assert_allclose(measures.angle_between(Y, X), measures.angle_between(X, Y))


def test_l2_norm_and_masked_mean_by_hand(two_triangles):
    m = two_triangles()  # face areas 1/2 and 1
    np.testing.assert_allclose(m.face_areas, [0.5, 1.0])
    X = np.array([[3.0, 4.0, 0.0], [0.0, 0.0, 2.0]])
    assert measures.l2_norm(m, X) == pytest.approx(np.sqrt(0.5 * 25 + 1.0 * 4))
    values = np.array([2.0, 5.0])
    assert measures.masked_mean(m, values, np.array([True, True])) == pytest.approx(4.0)
    assert measures.masked_mean(m, values, np.array([True, False])) == pytest.approx(2.0)
    assert measures.masked_mean(m, values, np.array([False, True])) == pytest.approx(5.0)
    with pytest.raises(ValueError, match="selects no face"):  # not a silent NaN
        measures.masked_mean(m, values, np.array([False, False]))


def test_l2_norm_of_a_unit_field_is_the_root_of_the_area(icosphere):
    s = icosphere(2)
    X = s.project_to_faces(np.tile([0.0, 0.0, 1.0], (s.n_faces, 1)))
    X /= np.linalg.norm(X, axis=1, keepdims=True)
    assert measures.l2_norm(s, X) == pytest.approx(np.sqrt(s.total_area), rel=1e-12)
    assert measures.l2_norm(s, 2 * X) == pytest.approx(2 * np.sqrt(s.total_area), rel=1e-12)


def test_wall_flux_by_hand(two_triangles):
    m = two_triangles()
    assert measures.wall_flux(shapes.icosphere(1), np.ones((80, 3))) == 0.0  # no boundary
    f, nu = m.boundary_edge_normals()
    # a field along each boundary edge's normal in its face: flux |U| everywhere
    U = np.zeros((m.n_faces, 3))
    U[f[0]] = 2.0 * nu[0]
    flux = measures.wall_flux(m, U)
    assert flux == pytest.approx(1.0)
    # tangent to the boundary edge: no flux through it; the other edges see U too
    t = np.cross(m.face_normals[f[0]], nu[0])
    U[f[0]] = t
    others = [i for i in range(len(f)) if f[i] == f[0]]
    expect = max(abs(float(nu[i] @ t)) for i in others)
    assert measures.wall_flux(m, U) == pytest.approx(expect, abs=1e-12)
    # relative to the largest |U|: the same for a field a thousand times weaker
    assert measures.wall_flux(m, 1e-3 * U) == pytest.approx(expect, abs=1e-12)


@pytest.mark.parametrize("make, chi", [(lambda: shapes.icosphere(2), 2),
                                       (lambda: shapes.torus(0), 0)])
def test_angle_defects_sum_to_two_pi_chi(make, chi):
    m = make()
    d = measures.angle_defects(m)
    assert d.shape == (m.n_vertices,)
    assert d.sum() == pytest.approx(2 * np.pi * chi, abs=1e-10)


def test_angle_defects_by_hand_on_the_octahedron():
    # equilateral faces: four corner angles of π/3 at each of the six vertices
    v = np.array([[1.0, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]])
    f = np.array([[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4],
                  [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]])
    d = measures.angle_defects(covder.Mesh(v, f))
    np.testing.assert_allclose(d, 2 * np.pi - 4 * np.pi / 3, rtol=1e-12)


def test_wall_flux_is_relative_to_the_largest_face_vector():
    d = shapes.disk(2)
    f, nu = d.boundary_edge_normals()
    U = np.tile([1.0, 0.0, 0.0], (d.n_faces, 1))
    U[::2] *= 0.5  # |U| is 1 on half the faces: the scale is the largest face's |U|
    expect = np.abs(np.einsum("ij,ij->i", U[f], nu)).max()
    assert expect > 0.9  # the rim's normal at (1, 0, 0)
    assert measures.wall_flux(d, U) == pytest.approx(expect, rel=1e-12)
