"""The shape operator from ∇̃N (covder.curvature) and the analytic curvature references.

Tolerances are the measured errors (in comments) plus a margin of about 25 %."""

import numpy as np
import pytest

import covder
from covder import shapes
from covder.apps.curvature import shape_operator, vertex_normals
from covder.core.mesh import Mesh, MeshError
from covder.core.operators import directional_derivative
from covder.experiments.curvature import (
    curvature_experiment,
    curvature_slopes,
    reference_surface,
    relative_rmse,
)
from covder.shapes.analytic import (
    Ellipsoid,
    Torus,
    ellipsoid_principal_curvatures,
    principal_curvatures_reference,
)


@pytest.fixture(scope="module")
def sphere3():
    mesh = shapes.icosphere(3)
    return mesh, covder.ScalarBasis(mesh, 100)


@pytest.fixture(scope="module")
def ellipsoid3():
    mesh = shapes.ellipsoid(3)
    return mesh, covder.ScalarBasis(mesh, 100)


def _rmse(mesh, S, shape):
    r1, r2, _, _ = principal_curvatures_reference(reference_surface(shape), mesh.barycenters)
    return relative_rmse(mesh.face_areas, S.k1, S.k2, r1, r2)


# --------------------------------------------------------------------------- references
def test_ellipsoid_reference_on_sphere_and_axes():
    x = np.random.default_rng(0).normal(size=(50, 3))
    k1, k2, d1, d2 = principal_curvatures_reference(Ellipsoid(), x)
    assert np.allclose(k1, 1) and np.allclose(k2, 1)
    # at the tip (a, 0, 0) of an ellipsoid the curvatures are a / b² and a / c²
    a, b, c = 1.0, 0.85, 0.7
    k1, k2, d1, d2 = ellipsoid_principal_curvatures(Ellipsoid((a, b, c)), np.array([[a, 0, 0]]))
    assert np.allclose([k1[0], k2[0]], [a / c**2, a / b**2])
    assert np.allclose(np.abs(d1[0]), [0, 0, 1])  # k1 bends along z
    assert np.allclose(np.cross(d1, d2), [[1, 0, 0]])  # d2 = n × d1


def test_torus_reference():
    tor = Torus()
    u, v = np.meshgrid(np.linspace(0, 6, 7), np.linspace(0, 6, 9))
    x = np.stack([(1 + 0.4 * np.cos(v)) * np.cos(u), (1 + 0.4 * np.cos(v)) * np.sin(u),
                  0.4 * np.sin(v)], -1).reshape(-1, 3)
    assert np.allclose(tor.to_surface(x + 0.05 * tor.normal(x)), x)  # closest point
    k1, k2, d1, d2 = tor.principal_curvatures(x)
    assert np.allclose(k1, 2.5)
    cv = np.cos(v).ravel()
    assert np.allclose(k2, cv / (1 + 0.4 * cv))
    assert np.allclose(np.einsum("ij,ij->i", d1, tor.normal(x)), 0)
    with pytest.raises(ValueError, match="Ellipsoid or a Torus"):
        principal_curvatures_reference("sphere", x)


# --------------------------------------------------------------------------- accuracy
def test_sphere_reduced(sphere3):
    mesh, sb = sphere3
    S = shape_operator(mesh, sb)
    # measured 6.30e-3 (level 3, N_f = 100); positive: outward normals
    assert _rmse(mesh, S, "sphere") < 8e-3
    assert np.all(S.k2 > 0.95) and np.all(S.k1 < 1.05)
    assert np.allclose(S.mean_curvature, 1, atol=0.03)
    assert S.n_scalar == 100


def test_ellipsoid_reduced(ellipsoid3):
    mesh, sb = ellipsoid3
    S = shape_operator(mesh, sb)
    assert _rmse(mesh, S, "ellipsoid") < 1.1e-2  # measured 8.85e-3
    # Gauss-Bonnet: ∫K = 4π, measured 0.9983 · 4π
    assert abs(np.sum(mesh.face_areas * S.gaussian_curvature) / (4 * np.pi) - 1) < 3e-3


def test_torus_reduced():
    mesh = shapes.torus(1)
    S = shape_operator(mesh, 100)  # the default: a P1 basis, vertex normals
    assert _rmse(mesh, S, "torus") < 1.8e-2  # measured 1.45e-2 (832 faces)
    # the inner equator has negative Gaussian curvature, the outer positive
    rho = np.hypot(*mesh.barycenters[:, :2].T)
    assert np.all(S.gaussian_curvature[rho < 0.7] < 0)
    assert np.all(S.gaussian_curvature[rho > 1.3] > 0)


def test_full_resolution_is_symmetric_and_slow(sphere3):
    mesh, _ = sphere3
    S = shape_operator(mesh, None)
    assert S.n_scalar is None
    # Σ_k s_k |e_k| / area ν_k ν_kᵀ: symmetric exactly (measured 1.6e-15)
    assert S.asymmetry.max() < 1e-12
    # O(1) errors along the icosahedral seams: measured RMSE 8.62e-2, max 0.234
    assert 0.07 < _rmse(mesh, S, "sphere") < 0.1
    # yet ∫K converges (weakly): measured 1.00002 · 4π
    assert abs(np.sum(mesh.face_areas * S.gaussian_curvature) / (4 * np.pi) - 1) < 1e-4


def test_vertex_normals_exact_on_sphere():
    mesh = shapes.icosphere(3)
    x = mesh.vertices / np.linalg.norm(mesh.vertices, axis=1, keepdims=True)
    assert np.abs(vertex_normals(mesh) - x).max() < 1e-12  # measured 5.6e-16 (Max 1999)


def test_p1_sphere():
    mesh = shapes.icosphere(3)
    S = shape_operator(mesh, covder.ScalarBasis(mesh, 100, construction="p1"))
    assert S.n_scalar == 100
    # measured 4.25e-4 (face-based in the Hodge basis: 6.30e-3); asymmetry 7.7e-9
    assert _rmse(mesh, S, "sphere") < 5.5e-4
    assert S.asymmetry.max() < 1e-6


def test_p1_torus_beats_face_based_and_lagrange():
    """Torus level 2 (3,328 faces), N_f = 200: the face normals' error across the rings
    (k2 = cos v / (R + r cos v)) is what the P1 construction removes. Measured relative
    RMSE: P1 3.15e-3, face-based (Hodge basis) 7.48e-3, lagrange 3.53e-3; k2 alone
    4.97e-3 against 2.15e-2."""
    mesh = shapes.torus(2)
    row, _ = curvature_experiment(mesh, reference_surface("torus"),
                                  covder.ScalarBasis(mesh, 200), n_scalar=200)
    assert row["rmse_rel_covder"] < row["rmse_rel_lagrange"] < row["rmse_rel_covder_face"]
    assert row["rmse_rel_covder"] < 3.6e-3
    r1, r2, _, _ = principal_curvatures_reference(reference_surface("torus"),
                                                  mesh.barycenters)
    a = mesh.face_areas

    def k2_error(S):
        return np.sqrt(np.sum(a * (S.k2 - r2) ** 2) / np.sum(a * r2**2))

    hodge = covder.ScalarBasis(mesh, 200)  # the acute torus: Hodge, the face-based variant
    assert hodge.construction == "hodge"
    face = shape_operator(mesh, hodge)
    p1 = shape_operator(mesh, covder.ScalarBasis(mesh, 200, construction="p1"))
    assert k2_error(face) > 3 * k2_error(p1)


def test_removed_options_name_their_replacement(sphere3):
    mesh, sb = sphere3
    with pytest.raises(TypeError, match="follows the scalar basis"):
        shape_operator(mesh, sb, normals="vertex")
    with pytest.raises(TypeError, match="follows the scalar basis"):
        shape_operator(mesh, sb, gradient="p1")
    with pytest.raises(TypeError, match="construction='p1'"):
        shape_operator(mesh, 100, construction="p1")


def test_face_based_ablation_equals_the_hodge_default(sphere3):
    from covder.experiments.ablations import face_shape_operator

    mesh, sb = sphere3  # a Hodge basis: shape_operator is the face-based variant
    assert sb.construction == "hodge"
    np.testing.assert_array_equal(face_shape_operator(mesh, sb).matrices,
                                  shape_operator(mesh, sb).matrices)


# --------------------------------------------------------------------------- invariants
def _random_tangent(mesh, seed):
    return mesh.project_to_faces(np.random.default_rng(seed).normal(size=(mesh.n_faces, 3)))


def test_full_resolution_is_paper_derivative(sphere3):
    """S(U) = P_f D̃_U N with the library's directional derivative (eq. 9)."""
    mesh, _ = sphere3
    S = shape_operator(mesh, None)
    U = _random_tangent(mesh, 1)
    ref = mesh.project_to_faces(directional_derivative(mesh, U) @ mesh.face_normals)
    assert np.allclose(S.apply(U), ref, atol=1e-12)


def test_reduced_is_paper_derivative_on_parseval_frame(ellipsoid3):
    """S(U) = P_f Σ_d U_d Π(D̃_{E_d} Π N) with E_d = P_f e_d (the Parseval frame)."""
    mesh, sb = ellipsoid3
    S = shape_operator(mesh, sb)
    PiN = sb.project(mesh.face_normals)
    U = _random_tangent(mesh, 6)
    ref = np.zeros_like(U)
    for d in range(3):
        E = mesh.project_to_faces(np.tile(np.eye(3)[d], (mesh.n_faces, 1)))
        ref += U[:, d:d + 1] * sb.project(directional_derivative(mesh, E) @ PiN)
    assert np.allclose(S.apply(U), mesh.project_to_faces(ref), atol=1e-10)


def test_linearity_and_tangency(ellipsoid3):
    mesh, sb = ellipsoid3
    S = shape_operator(mesh, sb)
    U, V = _random_tangent(mesh, 2), _random_tangent(mesh, 3)
    f = np.cos(3 * mesh.barycenters[:, 0])  # function-linear (tensorial) in U
    lhs = S.apply(f[:, None] * U + 2.5 * V)
    assert np.allclose(lhs, f[:, None] * S.apply(U) + 2.5 * S.apply(V), atol=1e-12)
    assert np.abs(np.einsum("ij,ij->i", lhs, mesh.face_normals)).max() < 1e-12


def test_frame_independence(ellipsoid3):
    mesh, sb = ellipsoid3
    S0 = shape_operator(mesh, sb)
    frame = _random_tangent(mesh, 4)
    S1 = shape_operator(mesh, sb, frame=frame)
    assert np.allclose(S0.k1, S1.k1, atol=1e-12) and np.allclose(S0.k2, S1.k2, atol=1e-12)
    assert np.allclose(S0.tensor, S1.tensor, atol=1e-12)
    # the asymmetry |S12 - S21| / ‖S‖ of the 2 × 2 matrix is frame-independent too
    assert np.allclose(S0.asymmetry, S1.asymmetry, atol=1e-12)
    # measured max 7.1e-3 at level 3 with N_f = 100 (seams); it is what symmetrising drops
    assert S0.asymmetry.max() < 1e-2


def test_principal_directions(ellipsoid3):
    mesh, sb = ellipsoid3
    S = shape_operator(mesh, sb)
    n = mesh.face_normals
    assert np.allclose(np.linalg.norm(S.d1, axis=1), 1)
    assert np.allclose(np.einsum("ij,ij->i", S.d1, n), 0, atol=1e-12)
    assert np.allclose(np.cross(n, S.d1), S.d2)
    T = S.tensor
    assert np.allclose(np.einsum("fij,fj->fi", T, S.d1), S.k1[:, None] * S.d1, atol=1e-10)
    # away from the umbilics d1 follows the analytic direction (up to sign)
    r1, r2, a1, _ = principal_curvatures_reference(reference_surface("ellipsoid"),
                                                   mesh.barycenters)
    far = (r1 - r2) > 0.3
    cos = np.abs(np.einsum("ij,ij->i", S.d1[far], a1[far]))
    assert np.median(cos) > 0.99


def test_rigid_motion_invariance(ellipsoid3):
    mesh, sb = ellipsoid3
    q, _ = np.linalg.qr(np.random.default_rng(5).normal(size=(3, 3)))
    q = q * np.sign(np.linalg.det(q))
    moved = Mesh(mesh.vertices @ q.T + 0.3, mesh.faces)
    S0 = shape_operator(mesh, None)
    S1 = shape_operator(moved, None)
    assert np.allclose(S0.k1, S1.k1, atol=1e-10) and np.allclose(S0.k2, S1.k2, atol=1e-10)


# --------------------------------------------------------------------------- bad input
def test_bad_input(sphere3):
    mesh, sb = sphere3
    open_mesh = Mesh(mesh.vertices, mesh.faces[1:], closed=False)
    with pytest.raises(MeshError, match="closed mesh"):
        shape_operator(open_mesh, None)
    with pytest.raises(ValueError, match="n_scalar"):
        shape_operator(mesh, 0)
    with pytest.raises(ValueError, match="n_scalar"):
        shape_operator(mesh, 2.5)
    with pytest.raises(ValueError, match="faces"):
        shape_operator(shapes.icosphere(2), sb)
    with pytest.raises(ValueError, match="not tangent"):
        shape_operator(mesh, None, frame=mesh.face_normals)
    with pytest.raises(ValueError, match="mesh"):
        shape_operator(mesh.vertices, None)
    with pytest.raises(ValueError, match="shape"):
        shape_operator(mesh, None).apply(np.zeros((3, 3)))
    with pytest.raises(ValueError, match="no analytic curvature"):
        reference_surface("cow")


# --------------------------------------------------------------------------- experiment
def test_experiment_and_slopes():
    import pandas as pd

    rows = []
    for level in (1, 2):
        mesh = shapes.icosphere(level)
        row, arrays = curvature_experiment(mesh, Ellipsoid(), covder.ScalarBasis(mesh, 40),
                                           n_scalar=40)
        rows.append({"shape": "sphere", "level": level, **row})
        assert row["n_scalar"] == 40 and row["n_scalar_face"] == 40
        assert arrays["k1_lagrange"].shape == (mesh.n_vertices,)
        # lagrange's curvatures are positive on the sphere too (same convention)
        assert np.all(arrays["k2_lagrange"] > 0)
    slopes = curvature_slopes(pd.DataFrame(rows))
    assert set(slopes["method"]) == {"covder", "covder_face", "covder_full", "lagrange"}
    assert np.isfinite(slopes["slope"]).all()


@pytest.mark.slow
def test_ellipsoid_convergence_beats_lagrange():
    """Levels 3-5 with N_f = 200: measured RMSE (P1) 6.93e-3 / 1.89e-3 / 7.20e-4 (slope
    1.63); face-based 1.52e-2 / 4.47e-3 / 1.59e-3; lagrange at its vertices 2.10e-2 /
    1.05e-2 / 5.26e-3."""
    hs, errs, face = [], [], []
    for level in (3, 4, 5):
        mesh = shapes.ellipsoid(level)
        row, _ = curvature_experiment(mesh, reference_surface("ellipsoid"),
                                      covder.ScalarBasis(mesh, 200), n_scalar=200)
        hs.append(row["h"])
        errs.append(row["rmse_rel_covder"])
        face.append(row["rmse_rel_covder_face"])
    slope = np.polyfit(np.log(hs), np.log(errs), 1)[0]
    assert slope > 1.45
    assert errs[-1] < 9e-4
    assert errs[-1] < face[-1] < row["rmse_rel_lagrange"]


@pytest.mark.parametrize("name,surface,bound", [("jittered_sphere", "sphere", 9e-4),
                                                ("flipped_ellipsoid", "ellipsoid", 5.5e-3)])
def test_p1_shape_operator_on_badly_shaped_meshes(name, surface, bound):
    """5,120 faces (24-30 % obtuse): measured relative RMSE P1 6.9e-4 / 4.4e-3,
    face-based 8.2e-3 / 5.9e-3, lagrange 0.16 / 0.48 (its vertex-based operator
    breaks on non-Delaunay triangulations; at 20,480 faces: P1 1.7e-4 / 9.1e-4)."""
    mesh = getattr(shapes, name)(4)
    row, _ = curvature_experiment(mesh, reference_surface(surface),
                                  covder.ScalarBasis(mesh, 200), n_scalar=300)
    assert row["rmse_rel_covder"] < bound
    assert row["rmse_rel_covder"] < row["rmse_rel_covder_face"] < row["rmse_rel_lagrange"]


def test_face_frames_are_right_handed_about_the_outward_normal(sphere3):
    # (e1, e2, n) with n the outward face normal: e2 = n × e1, so det[e1, e2, n] = +1
    # (a left-handed frame, e2 = e1 × n, passes every other test of this file: measured)
    mesh, sb = sphere3
    E = shape_operator(mesh, sb).frames
    n = mesh.face_normals
    assert np.all(np.einsum("fc,fc->f", n, mesh.barycenters) > 0)  # outward
    det = np.einsum("fc,fc->f", np.cross(E[:, 0], E[:, 1]), n)
    np.testing.assert_allclose(det, 1.0, atol=1e-12)
    np.testing.assert_allclose(np.einsum("fkc,flc->fkl", E, E),
                               np.broadcast_to(np.eye(2), (mesh.n_faces, 2, 2)), atol=1e-12)
    # the same with a frame the caller gives
    U = mesh.project_to_faces(np.tile([0.3, -0.2, 1.0], (mesh.n_faces, 1)))
    keep = np.linalg.norm(U, axis=1) > 0.1
    Ef = shape_operator(mesh, sb, frame=np.where(keep[:, None], U, E[:, 0])).frames
    np.testing.assert_allclose(np.einsum("fc,fc->f", np.cross(Ef[:, 0], Ef[:, 1]), n), 1.0,
                               atol=1e-12)
