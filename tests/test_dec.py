"""covder.dec: exterior derivatives, Hodge stars, Laplacian pencils, Whitney sharp."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

import covder
from covder import shapes
from covder.core import dec

COT60 = 1.0 / np.sqrt(3.0)


def _equilateral_pair() -> covder.Mesh:
    """Two unit equilateral triangles sharing the edge (0, 1) (open mesh)."""
    h = np.sqrt(3.0) / 2
    v = np.array([[0, 0, 0], [1, 0, 0], [0.5, h, 0], [0.5, -h, 0]])
    return covder.Mesh(v, [[0, 1, 2], [1, 0, 3]], closed=False)


def _hand_cotan_laplacian(mesh: covder.Mesh) -> np.ndarray:
    """Dense cotan stiffness, face by face: 0.5 cot of each corner on its opposite edge."""
    x = mesh.vertices
    L = np.zeros((mesh.n_vertices, mesh.n_vertices))
    for face in mesh.faces:
        for k in range(3):
            i, j, q = face[k], face[(k + 1) % 3], face[(k + 2) % 3]
            u, w = x[j] - x[i], x[q] - x[i]
            c = 0.5 * np.dot(u, w) / np.linalg.norm(np.cross(u, w))
            L[j, j] += c
            L[q, q] += c
            L[j, q] -= c
            L[q, j] -= c
    return L


def _hand_face_gradients(mesh: covder.Mesh, phi: np.ndarray) -> np.ndarray:
    """Gradient of the piecewise-linear phi in each face: the in-plane g with
    g . (x_j - x_i) = phi_j - phi_i on two edges."""
    out = np.empty((mesh.n_faces, 3))
    for f, (i, j, k) in enumerate(mesh.faces):
        p = mesh.vertices[[i, j, k]]
        n = np.cross(p[1] - p[0], p[2] - p[0])
        A = np.array([p[1] - p[0], p[2] - p[0], n / np.linalg.norm(n)])
        out[f] = np.linalg.solve(A, [phi[j] - phi[i], phi[k] - phi[i], 0.0])
    return out


@pytest.fixture(scope="module")
def obtuse_ellipsoid():
    """Axes (1, 0.8, 0.6) at level 3: the first level with non-positive cotan weights
    (4 edges, see test_mesh)."""
    return shapes.ellipsoid(3, (1.0, 0.8, 0.6))


# --------------------------------------------------------------------------- d
@pytest.mark.parametrize("which", ["icosphere", "random", "torus"])
def test_d1_d0_is_exactly_zero(which, icosphere, random_sphere):
    m = {"icosphere": icosphere(2), "random": random_sphere, "torus": shapes.torus(0)}[which]
    P = (dec.d1(m) @ dec.d0(m)).tocsr()
    P.eliminate_zeros()
    assert P.nnz == 0


def test_d0_d1_by_hand_on_one_triangle():
    m = covder.Mesh(np.eye(3), [[0, 1, 2]], closed=False)
    # edges sorted: (0,1), (0,2), (1,2)
    np.testing.assert_array_equal(m.edges, [[0, 1], [0, 2], [1, 2]])
    np.testing.assert_array_equal(dec.d0(m).toarray(), [[-1, 1, 0], [-1, 0, 1], [0, -1, 1]])
    # boundary 0 -> 1 -> 2 -> 0: +e01, -e02, +e12
    np.testing.assert_array_equal(dec.d1(m).toarray(), [[1, -1, 1]])
    assert isinstance(dec.d0(m), sp.csr_matrix) and isinstance(dec.d1(m), sp.csr_matrix)


# --------------------------------------------------------------------------- stars
def test_cotan_stiffness_matches_hand_computation(random_sphere):
    m = random_sphere
    assert np.any(m.cotangents < 0)  # the perturbed mesh has obtuse corners
    K0 = (dec.d0(m).T @ dec.star1(m, "circumcentric") @ dec.d0(m)).toarray()
    L = _hand_cotan_laplacian(m)
    np.testing.assert_allclose(K0, L, rtol=0, atol=1e-13 * np.abs(L).max())  # measured 4e-16
    K, _ = dec.laplacian0_pencil(m, "circumcentric")
    np.testing.assert_allclose(K.toarray(), L, rtol=0, atol=1e-13 * np.abs(L).max())


def test_cotan_stiffness_on_icosphere_with_auto_dual(icosphere):
    m = icosphere(2)
    K, _ = dec.laplacian0_pencil(m)  # auto -> circumcentric on the acute icosphere
    L = _hand_cotan_laplacian(m)
    np.testing.assert_allclose(K.toarray(), L, rtol=0, atol=1e-13 * np.abs(L).max())


@pytest.mark.parametrize("dual", ["circumcentric", "barycentric"])
def test_star1_on_an_equilateral_pair(dual):
    m = _equilateral_pair()
    s = dec.star1(m, dual).diagonal()
    shared = np.flatnonzero((m.edges == [0, 1]).all(axis=1))[0]
    # interior edge: 0.5 * (cot 60 + cot 60); boundary edges: 0.5 * cot 60. On an
    # equilateral triangle the barycentric dual edge (inradius) gives the same ratio.
    expected = np.full(m.n_edges, 0.5 * COT60)
    expected[shared] = 0.5 * (COT60 + COT60)
    np.testing.assert_allclose(s, expected, rtol=1e-14)
    assert dec.resolve_dual(m) == "circumcentric"


def test_star0_and_star2_by_hand_on_an_equilateral_pair():
    m = _equilateral_pair()
    area = np.sqrt(3.0) / 4
    np.testing.assert_allclose(dec.star2(m).diagonal(), [1 / area, 1 / area], rtol=1e-14)
    # barycentric: a third of each incident face
    np.testing.assert_allclose(dec.star0(m, "barycentric").diagonal(),
                               [2 * area / 3, 2 * area / 3, area / 3, area / 3], rtol=1e-14)
    # Voronoi on acute faces is also a third of an equilateral triangle
    np.testing.assert_allclose(dec.star0(m, "circumcentric").diagonal(),
                               dec.star0(m, "barycentric").diagonal(), rtol=1e-14)


@pytest.mark.parametrize("dual", ["circumcentric", "barycentric"])
@pytest.mark.parametrize("which", ["icosphere", "random", "obtuse"])
def test_star0_areas_sum_to_the_total_area(dual, which, icosphere, random_sphere,
                                           obtuse_ellipsoid):
    m = {"icosphere": icosphere(3), "random": random_sphere, "obtuse": obtuse_ellipsoid}[which]
    a = dec.star0(m, dual).diagonal()
    assert np.all(a > 0)
    assert a.sum() == pytest.approx(m.total_area, rel=1e-13)


def test_barycentric_star1_is_positive_where_cotan_is_not(obtuse_ellipsoid, random_sphere):
    for m in (obtuse_ellipsoid, random_sphere):
        assert dec.star1(m, "circumcentric").diagonal().min() < 0  # measured -0.051, -0.026
        assert dec.star1(m, "barycentric").diagonal().min() > 0  # measured 0.317, 0.330
        assert dec.resolve_dual(m) == "barycentric"
        np.testing.assert_array_equal(dec.star1(m).diagonal(),
                                      dec.star1(m, "barycentric").diagonal())


def test_auto_dual_is_circumcentric_on_acute_meshes(icosphere):
    for level in (0, 3):
        assert dec.resolve_dual(icosphere(level)) == "circumcentric"
    assert dec.resolve_dual(shapes.ellipsoid(2, (1.0, 0.8, 0.6))) == "circumcentric"
    assert dec.resolve_dual(icosphere(1), "barycentric") == "barycentric"
    with pytest.raises(ValueError, match="dual must be one of"):
        dec.resolve_dual(icosphere(1), "voronoi")


@pytest.mark.parametrize("dual", ["circumcentric", "barycentric"])
def test_stars_are_invariant_under_rigid_motion(random_sphere, dual, rng):
    m = random_sphere
    Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    moved = covder.Mesh(m.vertices @ Q.T + [3.0, -1.0, 2.0], m.faces)
    for star in (dec.star0, dec.star1):
        np.testing.assert_allclose(star(moved, dual).diagonal(), star(m, dual).diagonal(),
                                   rtol=1e-10, atol=1e-13)


# --------------------------------------------------------------------------- Laplacians
@pytest.mark.parametrize("dual", ["circumcentric", "barycentric"])
def test_pencils_are_symmetric(random_sphere, dual):
    for pencil in (dec.laplacian0_pencil, dec.laplacian1_pencil, dec.laplacian2_pencil):
        K, M = pencil(random_sphere, dual)
        assert isinstance(K, sp.csr_matrix)
        asym = abs(K - K.T).max()
        assert asym <= 1e-13 * abs(K).max()  # measured 0 (K0, K2) and 5e-17 relative (K1)
        if pencil is not dec.laplacian1_pencil or dual == "barycentric":
            assert np.all(M.diagonal() > 0)


@pytest.mark.parametrize("dual", ["circumcentric", "barycentric"])
def test_laplacians_kill_constants(icosphere, random_sphere, dual):
    for m in (icosphere(2), random_sphere):
        K0, _ = dec.laplacian0_pencil(m, dual)
        K2, _ = dec.laplacian2_pencil(m, dual)
        assert np.abs(K0 @ np.ones(m.n_vertices)).max() <= 1e-14 * abs(K0).max()
        assert np.abs(K2 @ np.ones(m.n_faces)).max() <= 1e-14 * abs(K2).max()
        # and the 0-form Hodge Laplacian as one matrix
        L0 = dec.hodge_laplacian(m, 0, dual)
        assert np.abs(L0 @ np.ones(m.n_vertices)).max() <= 1e-13 * abs(L0).max()


@pytest.mark.parametrize("dual", ["circumcentric", "barycentric"])
def test_one_form_spectrum_is_the_union_of_the_scalar_spectra(icosphere, dual):
    # Hodge decomposition on a genus-0 surface: the 1-form eigenvalues are the nonzero
    # 0-form (exact) and 2-form (co-exact) eigenvalues, with no harmonic part.
    import scipy.linalg as sla

    m = icosphere(2)
    w = {}
    for deg, pencil in enumerate((dec.laplacian0_pencil, dec.laplacian1_pencil,
                                  dec.laplacian2_pencil)):
        K, M = pencil(m, dual)
        w[deg] = sla.eigh(K.toarray(), np.diag(M.diagonal()), eigvals_only=True)
    assert np.abs(w[0][0]) < 1e-12 and np.abs(w[2][0]) < 1e-12
    assert w[1][0] > 1.0  # no harmonic 1-forms
    union = np.sort(np.concatenate([w[0][1:], w[2][1:]]))
    np.testing.assert_allclose(w[1], union, rtol=1e-9)
    # the unit sphere's first nonzero eigenvalue l(l+1) = 2; measured at level 2:
    # 1.99999 (0-forms) and 2.0457 (2-forms) circumcentric, 2.0075 and 2.0382 barycentric
    assert w[0][1] == pytest.approx(2.0, rel=0.025)
    assert w[2][1] == pytest.approx(2.0, rel=0.025)


def test_hodge_laplacian_rejects_bad_degree(icosphere):
    with pytest.raises(ValueError, match="degree must be 0, 1 or 2; got 3"):
        dec.hodge_laplacian(icosphere(0), 3)


# --------------------------------------------------------------------------- sharp
def test_whitney_sharp_of_d0_phi_is_the_gradient(random_sphere, rng):
    m = random_sphere
    phi = rng.normal(size=m.n_vertices)
    g = (dec.whitney_sharp(m) @ (dec.d0(m) @ phi)).reshape(-1, 3)
    exact = _hand_face_gradients(m, phi)
    np.testing.assert_allclose(g, exact, rtol=0, atol=1e-13 * np.abs(exact).max())  # 4e-16


def test_barycentric_gradients_sum_to_zero_and_are_dual_to_edges(random_sphere):
    m = random_sphere
    g = dec.barycentric_gradients(m)
    np.testing.assert_allclose(g.sum(axis=1), 0.0, atol=1e-12)
    p = m.vertices[m.faces]
    for k in range(3):
        for j in range(3):
            # grad lambda_k . (x_j - x_i) = delta_jk - delta_ik, with i = k + 1 != k
            d = np.einsum("ij,ij->i", g[:, k], p[:, j] - p[:, (k + 1) % 3])
            np.testing.assert_allclose(d, float(j == k), atol=1e-12)


def test_whitney_sharp_is_tangent_and_sparse(random_sphere, rng):
    m = random_sphere
    W = dec.whitney_sharp(m)
    assert W.shape == (3 * m.n_faces, m.n_edges)
    assert W.getnnz(axis=1).max() <= 3
    X = (W @ rng.normal(size=m.n_edges)).reshape(-1, 3)
    normal = np.einsum("ij,ij->i", X, m.face_normals)
    assert np.abs(normal).max() <= 1e-14 * np.abs(X).max()  # measured 1.6e-16 relative


def test_whitney_sharp_by_hand_on_one_triangle():
    # right triangle x0 = 0, x1 = e_x, x2 = e_y: lambda_1 = x, lambda_2 = y
    m = covder.Mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]], closed=False)
    W = dec.whitney_sharp(m)
    # d0 of phi = x gives the gradient e_x
    np.testing.assert_allclose(W @ (dec.d0(m) @ m.vertices[:, 0]), [1, 0, 0], atol=1e-15)
    # a unit 1-form on edge (1, 2) alone (edge index 2): the Whitney field
    # lambda_1 grad lambda_2 - lambda_2 grad lambda_1 at the barycenter is (-1, 1, 0) / 3
    np.testing.assert_allclose(W @ np.array([0.0, 0.0, 1.0]), [-1 / 3, 1 / 3, 0], atol=1e-15)


# ------------------------------------------------------------- by hand on a flat kite
def _kite(apex_d):
    """Two faces on the chord A(0,0)-B(2,0): ABC with C = (1, 0.6), obtuse at C (118°),
    and BAD with D = (1, apex_d)."""
    v = np.array([[0.0, 0, 0], [2.0, 0, 0], [1.0, 0.6, 0], [1.0, apex_d, 0]])
    return covder.Mesh(v, np.array([[0, 1, 2], [1, 0, 3]]), closed=False)


def _cot(p, q, r):
    """cot of the angle at p in the triangle p, q, r."""
    u, w = q - p, r - p
    return float(u @ w / np.linalg.norm(np.cross(u, w)))


def _angle(p, q, r):
    u, w = q - p, r - p
    return float(np.degrees(np.arccos(u @ w / np.linalg.norm(u) / np.linalg.norm(w))))


def test_triangulation_quality_by_hand():
    for apex_d, non_delaunay in ((-3.0, 0), (-0.8, 1)):
        m = _kite(apex_d)
        A, B, C, D = m.vertices
        q = dec.triangulation_quality(m)
        angles = [_angle(A, B, C), _angle(B, C, A), _angle(C, A, B),
                  _angle(A, B, D), _angle(B, D, A), _angle(D, A, B)]
        obtuse = (max(angles[:3]) > 90) + (max(angles[3:]) > 90)
        # the shared edge AB: cot C + cot D (< 0 for apex_d = -0.8, where D is at 103°);
        # the boundary edges have one positive cotangent each
        assert (_cot(C, A, B) + _cot(D, A, B) < 0) == bool(non_delaunay)
        assert q["faces"] == 2
        assert q["obtuse_fraction"] == obtuse / 2
        assert q["non_delaunay_edges"] == q["nonpositive_cotan_edges"] == non_delaunay
        assert q["min_angle_deg"] == pytest.approx(min(angles), rel=1e-12)
        assert q["max_angle_deg"] == pytest.approx(max(angles), rel=1e-12)
        assert q["area_ratio"] == pytest.approx(abs(apex_d) / 0.6, rel=1e-12)
    assert dec.resolve_dual(_kite(-3.0), "auto") == "circumcentric"
    assert dec.resolve_dual(_kite(-0.8), "auto") == "barycentric"


def test_mixed_voronoi_areas_by_hand_on_the_kite():
    # star0: barycentric = a third of each incident face; circumcentric = the mixed areas
    # of Meyer et al.: Voronoi on the acute face, A/2 at an obtuse corner and A/4 at the
    # other two of an obtuse face
    m = _kite(-3.0)
    A, B, C, D = m.vertices
    a1, a2 = m.face_areas  # ABC (obtuse at C), BAD (acute)
    np.testing.assert_allclose(dec.star0(m, "barycentric").diagonal(),
                               [(a1 + a2) / 3, (a1 + a2) / 3, a1 / 3, a2 / 3], rtol=1e-12)

    def vor(p, q, r):  # Voronoi area at p of the acute triangle p, q, r
        return (np.sum((q - p) ** 2) * _cot(r, p, q) + np.sum((r - p) ** 2) * _cot(q, r, p)) / 8

    ref = [a1 / 4 + vor(A, B, D), a1 / 4 + vor(B, D, A), a1 / 2, vor(D, A, B)]
    np.testing.assert_allclose(dec.star0(m, "circumcentric").diagonal(), ref, rtol=1e-12)
    assert sum(ref) == pytest.approx(a1 + a2, rel=1e-12)


def test_hodge_laplacian_is_the_pencil_quotient(icosphere):
    m = icosphere(1)
    for degree, pencil in enumerate((dec.laplacian0_pencil, dec.laplacian1_pencil,
                                     dec.laplacian2_pencil)):
        K, M = pencil(m)
        L = dec.hodge_laplacian(m, degree)
        assert L.shape == K.shape
        np.testing.assert_allclose(L.toarray(), (K.toarray().T / M.diagonal()).T,
                                   rtol=1e-12, atol=1e-12 * abs(L).max())


def test_p1_gradient_and_face_averaging_of_linear_functions(random_sphere, rng):
    m = random_sphere
    a = rng.normal(size=3)
    phi = m.vertices @ a  # a linear function: its P1 gradient is P_face(a) on each face
    G = dec.p1_gradient(m)
    assert G.shape == (3 * m.n_faces, m.n_vertices) and G.nnz == 9 * m.n_faces
    np.testing.assert_allclose((G @ phi).reshape(-1, 3),
                               m.project_to_faces(np.tile(a, (m.n_faces, 1))), atol=1e-12)
    np.testing.assert_allclose(G.toarray(), (dec.whitney_sharp(m) @ dec.d0(m)).toarray(),
                               atol=1e-12)
    A = dec.face_averaging(m)
    assert A.shape == (m.n_faces, m.n_vertices) and A.nnz == 3 * m.n_faces
    np.testing.assert_allclose(A @ np.ones(m.n_vertices), 1.0, rtol=1e-15)
    np.testing.assert_allclose(A @ phi, m.barycenters @ a, atol=1e-13)  # exact for P1
    assert dec.whitney_sharp_coefficients(m).shape == (m.n_faces, 3, 3)
