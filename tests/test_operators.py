"""covder.operators: averaging, CR gradient, directional and covariant derivatives, and
the operator matrices in a vector basis (Sections 3.4-3.5 and 4 of the paper)."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.linalg import expm

import covder
from covder.shapes import analytic as an

S2 = an.UNIT_SPHERE
ROT_X = an.rotation_field((1.0, 0.0, 0.0))  # U = (0, z, -y)
GRAD_Z = an.linear_gradient_field((0.0, 0.0, 1.0))  # V = grad z
GRAD_Y = an.linear_gradient_field((0.0, 1.0, 0.0))


def _rmse(mesh, X, Y=None):
    """Area-weighted RMS of X - Y over the faces."""
    d = X if Y is None else X - Y
    a = mesh.face_areas
    return float(np.sqrt(np.sum(a * np.einsum("ij,ij->i", d, d)) / a.sum()))


def _slope(h, err):
    """Least-squares slope of log(err) against log(h)."""
    return float(np.polyfit(np.log(h), np.log(err), 1)[0])


def _tangent_field(mesh, rng):
    return mesh.project_to_faces(rng.normal(size=(mesh.n_faces, 3)))


# --------------------------------------------------------------------------- averaging
def test_averaging_matrix_by_hand_on_two_triangles(two_triangles):
    m = two_triangles()  # areas 1/2 and 1, sharing edge (0, 1)
    np.testing.assert_allclose(m.face_areas, [0.5, 1.0], rtol=1e-15)
    A = covder.averaging_matrix(m)
    assert isinstance(A, sp.csr_matrix) and A.shape == (5, 2)
    expected = np.zeros((5, 2))
    for e, (a, b) in enumerate(m.edges):
        if (a, b) == (0, 1):
            expected[e] = [0.5 / 1.5, 1.0 / 1.5]
        elif 2 in (a, b):
            expected[e] = [1.0, 0.0]  # boundary edge of face 0
        else:
            expected[e] = [0.0, 1.0]  # boundary edge of face 1
    np.testing.assert_allclose(A.toarray(), expected, rtol=1e-15)


def test_averaging_matrix_rows_sum_to_one(random_sphere, icosphere):
    for m in (random_sphere, icosphere(2)):
        A = covder.averaging_matrix(m)
        np.testing.assert_allclose(np.asarray(A.sum(axis=1)).ravel(), 1.0, rtol=1e-15)
        assert A.min() >= 0
        assert np.all(A.getnnz(axis=1) == 2)  # closed: two faces per edge


# --------------------------------------------------------------------------- gradients
def test_crouzeix_raviart_gradient_is_exact_on_linear_functions(random_sphere, rng):
    m = random_sphere
    g = rng.normal(size=3)
    G = covder.crouzeix_raviart_gradient(m)
    assert G.shape == (3 * m.n_faces, m.n_edges)
    grad = (G @ (m.edge_midpoints @ g)).reshape(-1, 3)
    n = m.face_normals
    expected = g - np.outer(n @ g, np.ones(3)) * n  # P_face g
    np.testing.assert_allclose(grad, expected, rtol=0, atol=1e-13)  # measured 3.4e-15


def test_crouzeix_raviart_gradient_by_hand_on_one_triangle():
    # right triangle (0, e_x, e_y); the midpoint hat of the edge opposite corner k is
    # 1 - 2 lambda_k: for k = 1 (lambda_1 = x) its gradient is (-2, 0, 0)
    m = covder.Mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]], closed=False)
    e = m.face_edges[0, 1]
    hat = np.zeros(3)
    hat[e] = 1.0
    np.testing.assert_allclose(covder.crouzeix_raviart_gradient(m) @ hat, [-2, 0, 0],
                               atol=1e-15)


def test_face_gradient_of_a_constant_is_zero(random_sphere, two_triangles):
    for m in (random_sphere, two_triangles()):
        G = covder.face_gradient(m)
        assert G.shape == (3 * m.n_faces, m.n_faces)
        assert np.abs(G @ np.full(m.n_faces, 3.0)).max() <= 1e-13 * abs(G).max()


def test_face_gradient_is_tangent(random_sphere, rng):
    m = random_sphere
    g = (covder.face_gradient(m) @ rng.normal(size=m.n_faces)).reshape(-1, 3)
    assert np.abs(np.einsum("ij,ij->i", g, m.face_normals)).max() <= 1e-13 * np.abs(g).max()


# --------------------------------------------------------------------------- D_U
def test_directional_derivative_by_hand_on_two_triangles(two_triangles):
    # U = e_y on both faces. A f on the shared edge is (f0 + 2 f1) / 3 and f_i on the other
    # edges of face i; the CR gradient is -2 (A f|shared - f_i) grad lambda_apex with
    # grad lambda_apex = e_y (face 0) and -e_y / 2 (face 1, apex (0.3, -2, 0)).
    m = two_triangles()
    U = np.array([[0.0, 1.0, 0.0], [0.0, 1.0, 0.0]])
    D = covder.directional_derivative(m, U).toarray()
    np.testing.assert_allclose(D, [[4 / 3, -4 / 3], [1 / 3, -1 / 3]], rtol=1e-14)


def test_directional_derivative_is_local_and_kills_constants(random_sphere, rng):
    m = random_sphere
    D = covder.directional_derivative(m, _tangent_field(m, rng))
    assert isinstance(D, sp.csr_matrix) and D.shape == (m.n_faces, m.n_faces)
    assert D.getnnz(axis=1).max() <= 4  # a face and its three neighbours
    assert np.abs(D @ np.ones(m.n_faces)).max() <= 1e-13 * abs(D).max()


def test_directional_derivative_is_linear_in_u(random_sphere, rng):
    m = random_sphere
    U, W = _tangent_field(m, rng), _tangent_field(m, rng)
    f = rng.uniform(0.5, 2.0, m.n_faces)
    lhs = covder.directional_derivative(m, 2.0 * U - 3.0 * W)
    rhs = 2.0 * covder.directional_derivative(m, U) - 3.0 * covder.directional_derivative(m, W)
    assert abs(lhs - rhs).max() <= 1e-14 * abs(rhs).max()  # measured 2.9e-16 relative
    # and linear over functions (locality, eq. 5): D_{fU} = diag(f) D_U
    lhs = covder.directional_derivative(m, f[:, None] * U)
    rhs = sp.diags(f) @ covder.directional_derivative(m, U)
    assert abs(lhs - rhs).max() <= 1e-14 * abs(rhs).max()


def test_directional_derivative_of_a_linear_function_converges_slowly(icosphere):
    # D_U z along U = grad z is |grad z|^2 = 1 - z^2. At full resolution the averaged
    # value on an edge sits at the mean of two barycenters, not at the edge midpoint,
    # so the error decays only like ~h^0.6.
    h, err = [], []
    for L in (2, 3, 4):
        m = icosphere(L)
        z = an.face_points(m, S2)[:, 2]
        U = an.sample_face_field(m, S2, GRAD_Z)
        Df = covder.directional_derivative(m, U) @ z
        h.append(m.mean_edge_length)
        err.append(np.sqrt(np.sum(m.face_areas * (Df - (1 - z**2)) ** 2) / m.total_area))
    np.testing.assert_array_less(err, [0.070, 0.046, 0.031])  # measured 0.0678, 0.0439, 0.0294
    assert 0.5 <= _slope(h, err) <= 0.7  # measured 0.61


# --------------------------------------------------------------------------- nabla_U V
@pytest.fixture(scope="module")
def l2_fields(icosphere, sphere_scalar_basis):
    m = icosphere(2)
    return m, sphere_scalar_basis(2, 25)


@pytest.mark.parametrize("reduced", [False, True], ids=["full", "reduced"])
def test_covariant_derivative_is_linear_in_v(l2_fields, rng, reduced):
    m, sb = l2_fields
    ns = sb if reduced else None
    U, V, W = (_tangent_field(m, rng) for _ in range(3))
    lhs = covder.covariant_derivative(m, U, 2.0 * V - 0.5 * W, n_scalar=ns)
    rhs = 2.0 * covder.covariant_derivative(m, U, V, n_scalar=ns) - 0.5 * \
        covder.covariant_derivative(m, U, W, n_scalar=ns)
    # measured 1.8e-16 (full) and 1.1e-15 (reduced) relative
    np.testing.assert_allclose(lhs, rhs, rtol=0, atol=1e-13 * np.abs(rhs).max())


@pytest.mark.parametrize("reduced", [False, True], ids=["full", "reduced"])
def test_covariant_derivative_is_additive_in_u(l2_fields, rng, reduced):
    m, sb = l2_fields
    ns = sb if reduced else None
    U, W, V = (_tangent_field(m, rng) for _ in range(3))
    lhs = covder.covariant_derivative(m, U + W, V, n_scalar=ns)
    rhs = covder.covariant_derivative(m, U, V, n_scalar=ns) + \
        covder.covariant_derivative(m, W, V, n_scalar=ns)
    np.testing.assert_allclose(lhs, rhs, rtol=0, atol=1e-13 * np.abs(rhs).max())


def test_full_resolution_covariant_derivative_is_function_linear_in_u(l2_fields, rng):
    # eq. (5) holds exactly at full resolution: nabla_{fU} V = f nabla_U V
    m, _ = l2_fields
    U, V = _tangent_field(m, rng), _tangent_field(m, rng)
    f = rng.uniform(-1.0, 1.0, m.n_faces)
    lhs = covder.covariant_derivative(m, f[:, None] * U, V, n_scalar=None)
    rhs = f[:, None] * covder.covariant_derivative(m, U, V, n_scalar=None)
    np.testing.assert_allclose(lhs, rhs, rtol=0, atol=1e-13 * np.abs(rhs).max())


@pytest.mark.parametrize("reduced", [False, True], ids=["full", "reduced"])
def test_covariant_derivative_is_tangent(l2_fields, rng, reduced):
    m, sb = l2_fields
    W = covder.covariant_derivative(m, _tangent_field(m, rng), _tangent_field(m, rng),
                                    n_scalar=sb if reduced else None)
    assert W.shape == (m.n_faces, 3)
    normal = np.einsum("ij,ij->i", W, m.face_normals)
    assert np.abs(normal).max() <= 1e-14 * np.abs(W).max()


def test_removed_entry_points_name_their_replacement():
    with pytest.raises(AttributeError, match="FullResolutionOperator"):
        covder.covariant_derivative_matrix  # noqa: B018
    with pytest.raises(AttributeError, match="FullResolutionOperator"):
        covder.full_resolution_nabla_u  # noqa: B018


def test_covariant_derivative_accepts_an_int_or_a_basis(l2_fields, rng):
    m, sb = l2_fields
    U, V = _tangent_field(m, rng), _tangent_field(m, rng)
    np.testing.assert_allclose(covder.covariant_derivative(m, U, V, n_scalar=25),
                               covder.covariant_derivative(m, U, V, n_scalar=sb),
                               rtol=0, atol=1e-12)


@pytest.mark.parametrize("arg", ["U", "V"])
def test_covariant_derivative_validates_its_fields(l2_fields, rng, arg):
    m, sb = l2_fields
    good = _tangent_field(m, rng)

    def call(bad):
        U, V = (bad, good) if arg == "U" else (good, bad)
        return covder.covariant_derivative(m, U, V, n_scalar=sb)

    with pytest.raises(ValueError, match=rf"{arg} must be a face field of shape \(320, 3\)"):
        call(good[:, :2])
    with pytest.raises(ValueError, match=rf"{arg} must be a face field .*got \(3, 320\)"):
        call(good.T)
    nan = good.copy()
    nan[9, 1] = np.nan
    with pytest.raises(ValueError, match=rf"{arg} has non-finite values at faces 9$"):
        call(nan)
    with pytest.raises(ValueError, match=rf"{arg} is not tangent to the faces"):
        call(good + m.face_normals)


def test_directional_derivative_validates_u(l2_fields):
    m, _ = l2_fields
    with pytest.raises(ValueError, match="U is not tangent"):
        covder.directional_derivative(m, m.face_normals)


# --------------------------------------------------------------------------- convergence
def test_reference_is_the_sphere_hessian(icosphere):
    # on the unit sphere nabla_U grad z = Hess z (U) = -z U: a check of the reference
    m = icosphere(2)
    x = an.face_points(m, S2)
    U = an.sample_face_field(m, S2, ROT_X)
    R = an.covariant_derivative_reference(m, S2, ROT_X, GRAD_Z)
    np.testing.assert_allclose(R, m.project_to_faces(-x[:, 2:3] * U), atol=1e-14)


def _sphere_errors(mesh, sb, pairs):
    """RMSE of nabla~_U V against the reference for each (a_U, a_V) pair, and the RMS of
    the reference."""
    out = []
    for aU, aV in pairs:
        U = an.sample_face_field(mesh, S2, aU)
        V = an.sample_face_field(mesh, S2, aV)
        W = covder.covariant_derivative(mesh, U, V, n_scalar=sb)
        R = an.covariant_derivative_reference(mesh, S2, aU, aV)
        out.append((_rmse(mesh, W, R), _rmse(mesh, R)))
    return out


def test_sphere_convergence_rotation_and_gradient(icosphere, sphere_scalar_basis):
    levels = (2, 3, 4)
    assert covder.DEFAULT_N_SCALAR == 100
    h, err = [], []
    for L in levels:
        m = icosphere(L)
        sb = sphere_scalar_basis(L, covder.DEFAULT_N_SCALAR)
        (e, _), = _sphere_errors(m, sb, [(ROT_X, GRAD_Z)])
        h.append(m.mean_edge_length)
        err.append(e)
    # measured RMSE 2.046e-2, 6.366e-3, 2.342e-3 (N_f = 100)
    np.testing.assert_array_less(err, [2.2e-2, 6.8e-3, 2.5e-3])
    # measured slope 1.57 over levels 2-4 (pre-asymptotic: N_f = 100 is close to the full
    # 320 faces at level 2; the asymptotic order, levels 5-6, is 1.05)
    assert _slope(h, err) >= 1.4


def test_full_resolution_converges_only_like_sqrt_h(icosphere):
    h, err = [], []
    for L in (2, 3, 4):
        m = icosphere(L)
        (e, _), = _sphere_errors(m, None, [(ROT_X, GRAD_Z)])
        h.append(m.mean_edge_length)
        err.append(e)
    # measured RMSE 8.28e-2, 4.94e-2, 3.10e-2: slope 0.71 (the docstring's "h^0.5" regime)
    np.testing.assert_array_less(err, [8.6e-2, 5.2e-2, 3.3e-2])
    assert 0.6 <= _slope(h, err) <= 0.8


@pytest.mark.slow
def test_sphere_convergence_to_level_6(icosphere):
    levels = (3, 4, 5, 6)
    pairs = [(ROT_X, GRAD_Z), (an.quadratic_field(1), an.quadratic_field(2))]
    h, err, rel = [], [], []
    for L in levels:
        m = icosphere(L)
        sb = covder.ScalarBasis(m, covder.DEFAULT_N_SCALAR)
        (e1, _), (e2, r2) = _sphere_errors(m, sb, pairs)
        h.append(m.mean_edge_length)
        err.append(e1)
        rel.append(e2 / r2)
    # measured RMSE 6.366e-3, 2.342e-3, 1.041e-3, 5.033e-4; slope 1.22
    assert _slope(h, err) >= 1.1
    assert err[-1] <= 6e-4  # level 6, 81,920 faces
    # generic pair: relative RMSE measured 1.662e-2, 7.042e-3, 3.348e-3, 1.652e-3; slope 1.11
    assert _slope(h, rel) >= 1.0
    assert rel[-1] <= 2e-3


# --------------------------------------------------------------------------- in a basis
@pytest.fixture(scope="module")
def sphere_fields(sphere_vector_basis):
    m = sphere_vector_basis.mesh
    return {
        "U": an.sample_face_field(m, S2, ROT_X),
        "V": an.sample_face_field(m, S2, GRAD_Z),
        "grad_y": an.sample_face_field(m, S2, GRAD_Y),
    }


def test_nabla_u_matrix_acts_on_coefficients(sphere_vector_basis, sphere_fields, rng):
    basis = sphere_vector_basis
    U = sphere_fields["U"]
    C = covder.nabla_u_matrix(basis, U)
    assert C.shape == (60, 60)
    a = rng.normal(size=basis.size)
    W = covder.covariant_derivative(basis.mesh, U, basis.field(a), n_scalar=basis.scalar)
    c = basis.coefficients(W)
    np.testing.assert_allclose(C @ a, c, rtol=0, atol=1e-10 * np.linalg.norm(c))  # 2e-15
    with pytest.raises(TypeError, match=r"convention=\.\.\.\) was removed.*C\.T"):
        covder.nabla_u_matrix(basis, U, convention="paper")


def test_nabla_u_matrix_at_full_resolution(icosphere, rng):
    m = icosphere(2)
    basis = covder.VectorBasis(m, 12, n_scalar=None)
    U = an.sample_face_field(m, S2, ROT_X)
    a = rng.normal(size=basis.size)
    c = basis.coefficients(covder.covariant_derivative(m, U, basis.field(a), n_scalar=None))
    np.testing.assert_allclose(covder.nabla_u_matrix(basis, U) @ a, c, rtol=0,
                               atol=1e-10 * np.linalg.norm(c))


def test_nabla_v_matrix_acts_on_coefficients(sphere_vector_basis, sphere_fields, rng):
    basis = sphere_vector_basis
    V = sphere_fields["V"]
    N = covder.nabla_v_matrix(basis, V)
    a = rng.normal(size=basis.size)
    W = covder.covariant_derivative(basis.mesh, basis.field(a), V, n_scalar=basis.scalar)
    c = basis.coefficients(W)
    np.testing.assert_allclose(N @ a, c, rtol=0, atol=1e-10 * np.linalg.norm(c))  # 2e-15
    with pytest.raises(ValueError, match="V is not tangent"):
        covder.nabla_v_matrix(basis, V + basis.mesh.face_normals)


def test_lie_bracket_of_a_field_in_the_span_with_itself_vanishes(sphere_vector_basis, rng):
    basis = sphere_vector_basis
    a = rng.normal(size=basis.size)
    U = basis.field(a)
    L = covder.lie_bracket_matrix(basis, U)
    scale = np.linalg.norm(covder.nabla_u_matrix(basis, U) @ a)  # measured 21.6
    assert np.linalg.norm(L @ a) <= 1e-12 * scale  # measured 3.1e-14 (1.4e-15 relative)
    np.testing.assert_allclose(L, covder.nabla_u_matrix(basis, U) - covder.nabla_v_matrix(
        basis, U), rtol=0, atol=1e-14 * np.abs(L).max())


def test_lie_bracket_is_antisymmetric_in_the_span(sphere_vector_basis, rng):
    basis = sphere_vector_basis
    a, b = rng.normal(size=basis.size), rng.normal(size=basis.size)
    uv = covder.lie_bracket_matrix(basis, basis.field(a)) @ b
    vu = covder.lie_bracket_matrix(basis, basis.field(b)) @ a
    np.testing.assert_allclose(uv, -vu, rtol=0, atol=1e-12 * np.linalg.norm(uv))  # 5.7e-14


def test_lie_bracket_of_a_field_outside_the_span(sphere_vector_basis, sphere_fields):
    basis = sphere_vector_basis
    U, V = sphere_fields["U"], sphere_fields["V"]
    assert _rmse(basis.mesh, U - basis.project(U)) > 1e-4 * _rmse(basis.mesh, U)  # 5e-4
    L = covder.lie_bracket_matrix(basis, U)
    # [U, U] = 0 up to the projection of U on the basis: measured 8.6e-6 relative
    aU = basis.coefficients(U)
    assert np.linalg.norm(L @ aU) <= 2e-5 * np.linalg.norm(covder.nabla_u_matrix(basis, U) @ aU)
    # U is the Killing rotation about x, so [U, grad z] = grad(D_U z) = grad(-y)
    expected = -basis.coefficients(sphere_fields["grad_y"])
    got = L @ basis.coefficients(V)
    rel = np.linalg.norm(got - expected) / np.linalg.norm(expected)
    assert rel <= 2.5e-3  # measured 1.98e-3 (level 3, 60 fields)


def test_transport_direction_matches_the_covariant_derivative(sphere_vector_basis,
                                                              sphere_fields):
    # d/dt exp(t C) a at t = 0 is C a; with C = nabla_u_matrix (action convention) it
    # must be the coefficients of nabla~_U V, and the paper's R = C^T must not.
    basis = sphere_vector_basis
    m = basis.mesh
    U, V = sphere_fields["U"], sphere_fields["V"]
    a = basis.coefficients(V)
    target = basis.coefficients(covder.covariant_derivative(m, U, V, n_scalar=basis.scalar))
    reference = basis.coefficients(an.covariant_derivative_reference(m, S2, ROT_X, GRAD_Z))
    t = 1e-3
    C0 = covder.nabla_u_matrix(basis, U)
    for C, expect_match in ((C0, True), (C0.T, False)):  # the paper's R_ij = C^T
        ddt = (expm(t * C) @ a - expm(-t * C) @ a) / (2 * t)
        assert np.linalg.norm(ddt - C @ a) <= 1e-6 * np.linalg.norm(C @ a)  # measured 2.3e-7
        rel = np.linalg.norm(ddt - target) / np.linalg.norm(target)
        rel_ref = np.linalg.norm(ddt - reference) / np.linalg.norm(reference)
        if expect_match:
            # not exactly 0: V = grad z is not in the span (C a differentiates its projection)
            assert rel <= 1e-3  # measured 7.5e-4
            assert rel_ref <= 4e-3  # measured 3.0e-3
        else:
            # C is nearly skew, so C^T a is close to -C a: relative error ~2
            assert rel >= 1.9  # measured 2.0000
            assert rel_ref >= 1.9  # measured 1.998


def test_nabla_u_of_a_divergence_free_field_is_nearly_skew(sphere_vector_basis, sphere_fields):
    # Lemma 4: U divergence-free <=> nabla_U antisymmetric
    basis = sphere_vector_basis
    C = covder.nabla_u_matrix(basis, sphere_fields["U"])
    skew_defect = np.linalg.norm(C + C.T) / np.linalg.norm(C)
    assert skew_defect <= 2e-3  # measured 1.39e-3 (level 2: 5.96e-3, level 4: 3.39e-4)
    # ... while for the gradient field grad z (divergence -2z) it is far from skew
    G = covder.nabla_u_matrix(basis, sphere_fields["V"])
    assert np.linalg.norm(G + G.T) / np.linalg.norm(G) >= 0.5  # measured 0.538
    # so exp(2 pi C) nearly preserves the norm of the coefficients
    a = basis.coefficients(sphere_fields["V"])
    ratio = np.linalg.norm(expm(2 * np.pi * C) @ a) / np.linalg.norm(a)
    assert abs(ratio - 1) <= 2e-4  # measured 1.35e-4


# --------------------------------------------------------------------------- the rotation J
def test_rotate_90_turns_counter_clockwise_about_the_outward_normal(two_triangles, icosphere):
    # by hand: face 0 = (0, 1, 2) of the z = 0 plane is counter-clockwise seen from +z,
    # so its normal is +z and J e_x = n × e_x = e_y, J e_y = -e_x
    m = two_triangles()
    assert np.allclose(m.face_normals[0], [0.0, 0.0, 1.0])
    X = np.zeros((m.n_faces, 3))
    X[0] = [1.0, 0.0, 0.0]
    np.testing.assert_allclose(covder.operators.rotate_90(m, X)[0], [0.0, 1.0, 0.0],
                               atol=1e-15)
    X[0] = [0.0, 1.0, 0.0]
    np.testing.assert_allclose(covder.operators.rotate_90(m, X)[0], [-1.0, 0.0, 0.0],
                               atol=1e-15)
    # on the sphere, whose face normals point outwards: (X, JX, n) is right-handed and
    # J∘J = -1 on tangent fields
    s = icosphere(2)
    X = _tangent_field(s, np.random.default_rng(7))
    JX = covder.operators.rotate_90(s, X)
    n = s.face_normals
    assert np.all(np.einsum("fc,fc->f", n, s.barycenters) > 0)  # outward
    det = np.einsum("fc,fc->f", np.cross(X, JX), n)
    np.testing.assert_allclose(det, np.einsum("fc,fc->f", X, X), rtol=1e-12)
    np.testing.assert_allclose(covder.operators.rotate_90(s, JX), -X, atol=1e-15)
    # on the unit sphere J ∇z = p × e_z = (y, -x, 0): the clockwise rotation seen from +z
    grad_z = s.project_to_faces(np.tile([0.0, 0.0, 1.0], (s.n_faces, 1)))
    b = s.barycenters
    ref = s.project_to_faces(np.stack([b[:, 1], -b[:, 0], np.zeros(s.n_faces)], axis=1))
    Jg = covder.operators.rotate_90(s, grad_z)
    cos = np.einsum("fc,fc->f", Jg, ref) / (np.linalg.norm(Jg, axis=1)
                                              * np.linalg.norm(ref, axis=1) + 1e-300)
    keep = np.abs(b[:, 2]) < 0.9  # away from the poles, where both vanish
    assert cos[keep].min() > 0.99


def test_face_frames_follow_the_first_edge_and_turn_counter_clockwise(random_sphere, rng):
    from covder.core.operators import face_frames

    m = random_sphere
    fr = face_frames(m)
    assert fr.shape == (m.n_faces, 2, 3)
    p = m.vertices[m.faces]
    e1 = (p[:, 1] - p[:, 0]) / np.linalg.norm(p[:, 1] - p[:, 0], axis=1, keepdims=True)
    np.testing.assert_allclose(fr[:, 0], e1, atol=1e-14)
    # orthonormal, right-handed about the outward normal: e1 x e2 = n
    gram = np.einsum("fia,fja->fij", fr, fr)
    np.testing.assert_allclose(gram, np.broadcast_to(np.eye(2), gram.shape), atol=1e-14)
    np.testing.assert_allclose(np.cross(fr[:, 0], fr[:, 1]), m.face_normals, atol=1e-14)
    # along a given field: its direction, whatever its length
    t = np.cross(m.face_normals, rng.standard_normal((m.n_faces, 3)))
    np.testing.assert_allclose(face_frames(m, 5.0 * t)[:, 0],
                               t / np.linalg.norm(t, axis=1, keepdims=True), atol=1e-13)
    with pytest.raises(ValueError, match="zero vectors"):
        face_frames(m, 0.0 * t)


# --------------------------------------------------------------------------- seed-2 survivors
def test_face_gradient_is_the_cr_gradient_of_the_average_on_open_meshes():
    # on a boundary edge the average is the one face's value (the docstring identity
    # ∇̃ = G_CR A, on meshes with a boundary)
    for mesh in (covder.shapes.disk(2), covder.shapes.annulus(8)):
        G = covder.face_gradient(mesh)
        GA = covder.crouzeix_raviart_gradient(mesh) @ covder.averaging_matrix(mesh)
        assert abs(G - GA).max() < 1e-12
