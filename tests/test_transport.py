"""Parallel transport (eq. 12), its sphere reference, Lemma 4 and [U, U] = 0, the
smoothness measure of Figure 7, and the surface of revolution of Figure 2.

Unless noted: the unit icosphere of level 3 (1,280 faces) with the conftest basis of
60 fields and N_f = 100; U = (0, z, -y). Every tolerance sits above a measured value
quoted beside it.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sla

import covder
from covder import shapes
from covder.apps import transport as tr
from covder.core import measures
from covder.experiments import transport as transport_exp
from covder.experiments.parallels import geodesic_parallels_experiment
from covder.shapes import analytic as an
from covder.shapes import revolution as rv


def _mean_angle(mesh, X, Y, U, threshold=tr.DEFAULT_NORM_THRESHOLD):
    mask = np.linalg.norm(U, axis=1) > threshold
    a = mesh.face_areas * mask
    return float(np.sum(a * measures.angle_between(X, Y)) / a.sum())


@pytest.fixture(scope="module")
def rot(sphere_vector_basis):
    basis = sphere_vector_basis
    U, _ = an.sphere_transport_reference(basis.mesh, 1.0)
    return U, covder.nabla_u_matrix(basis, U)


# --------------------------------------------------------------------------- reference
def test_reference_derivative_is_the_covariant_derivative(icosphere):
    # eq. 11: d/dt Γ_{U,t}(U) at t = 0 is ∇_U U; this fixes the reference's sign
    # independently of any discretisation (the wrong sign gives -∇_U U).
    mesh = icosphere(2)
    h = 1e-5
    d = (an.sphere_transport_reference(mesh, h)[1]
         - an.sphere_transport_reference(mesh, -h)[1]) / (2 * h)
    rot_x = an.rotation_field((1.0, 0.0, 0.0))
    ref = an.covariant_derivative_reference(mesh, an.UNIT_SPHERE, rot_x, rot_x)
    assert np.linalg.norm(d - ref) <= 1e-8 * np.linalg.norm(ref)  # measured 1.3e-11
    wrong = (an.sphere_transport_reference(mesh, h, sign=-1)[1]
             - an.sphere_transport_reference(mesh, -h, sign=-1)[1]) / (2 * h)
    np.testing.assert_allclose(wrong, -d, atol=1e-9)


def test_reference_is_U_at_a_full_turn_on_the_geodesic_and_reversed_at_x_half(icosphere):
    mesh = icosphere(3)
    U, ex = an.sphere_transport_reference(mesh, 2 * np.pi)
    x = an.face_points(mesh, an.UNIT_SPHERE)[:, 0]
    ang = measures.angle_between(U, ex)
    # turned by -2πx: unchanged near the geodesic x = 0, reversed near x = ±1/2
    assert np.all(ang[np.abs(x) < 0.02] < 2 * np.pi * 0.02 + 1e-9)
    assert np.all(ang[np.abs(np.abs(x) - 0.5) < 0.02] > np.pi - 2 * np.pi * 0.02 - 1e-9)


def test_reference_needs_a_unit_sphere():
    with pytest.raises(ValueError, match="unit sphere"):
        an.sphere_transport_reference(covder.shapes.ellipsoid(1))


# --------------------------------------------------------------------------- transport
def test_holonomy_sign_and_the_transposition_mistake(sphere_vector_basis, rot):
    # Γ_{U,t}(U) is U turned by -t x. At t = π/2 the 60-field basis represents the
    # answer well (best approximation 0.0231 rad), so the sign is unambiguous.
    basis = sphere_vector_basis
    mesh = basis.mesh
    U, C = rot
    t = np.pi / 2
    _, exact = an.sphere_transport_reference(mesh, t)
    _, wrong = an.sphere_transport_reference(mesh, t, sign=-1.0)
    ours = tr.parallel_transport(basis, U, U, t, C=C)
    assert _mean_angle(mesh, ours, exact, U) <= 0.03  # measured 0.0225
    assert _mean_angle(mesh, ours, wrong, U) >= 1.4  # measured 1.572
    # exponentiating the paper-convention matrix R = C^T transports backwards
    R = C.T
    backwards = basis.field(sla.expm(t * R) @ basis.coefficients(U))
    assert _mean_angle(mesh, backwards, exact, U) >= 1.4  # measured 1.572
    # ... and then it matches the wrong-sign answer instead
    assert _mean_angle(mesh, backwards, wrong, U) <= 0.03  # measured 0.0225 (skew C)


def test_expm_and_expm_multiply_agree(sphere_vector_basis, rot):
    basis = sphere_vector_basis
    U, C = rot
    G = an.sample_face_field(basis.mesh, an.UNIT_SPHERE, an.linear_gradient_field((0, 0, 1)))
    for t in (1.0, 2 * np.pi, -3.0):
        a = tr.parallel_transport(basis, U, G, t, "expm", C=C)
        b = tr.parallel_transport(basis, U, G, t, "expm_multiply", C=C)
        assert np.linalg.norm(a - b) <= 1e-12 * np.linalg.norm(a)  # measured 1.3e-15


def test_transport_operator_is_a_group_and_starts_at_the_projection(sphere_vector_basis, rot):
    basis = sphere_vector_basis
    U, C = rot
    G1 = tr.transport_operator(basis, U, 0.7, C=C)
    G2 = tr.transport_operator(basis, U, 1.1, C=C)
    G3 = tr.transport_operator(basis, U, 1.8, C=C)
    assert np.linalg.norm(G1 @ G2 - G3) <= 1e-12 * np.linalg.norm(G3)  # measured 1.5e-15
    np.testing.assert_allclose(tr.transport_operator(basis, U, -0.7, C=C) @ G1,
                               np.eye(basis.size), atol=1e-12)
    # t = 0 returns the projection of V; U is assembled when C is not given
    V = an.sample_face_field(basis.mesh, an.UNIT_SPHERE, an.quadratic_field(3))
    np.testing.assert_allclose(tr.parallel_transport(basis, U, V, 0.0), basis.project(V),
                               atol=1e-14)
    np.testing.assert_allclose(tr.transport_operator(basis, U, 0.7), G1, atol=1e-13)


def test_transport_along_a_divergence_free_field_keeps_lengths(sphere_vector_basis, rot):
    basis = sphere_vector_basis
    m = basis.mesh
    U, C = rot
    G = an.sample_face_field(m, an.UNIT_SPHERE, an.linear_gradient_field((0, 0, 1)))
    a = basis.coefficients(G)
    ratio = np.linalg.norm(sla.expm(2 * np.pi * C) @ a) / np.linalg.norm(a)
    assert abs(ratio - 1) <= 5e-4  # measured 1.35e-4
    out = tr.parallel_transport(basis, U, U, 2 * np.pi, C=C)
    l2 = np.sqrt(np.sum(m.face_areas * np.sum(out**2, 1)) / np.sum(m.face_areas * np.sum(U**2, 1)))
    assert abs(l2 - 1) <= 2e-4  # measured 3.1e-5


def test_transport_norm_flows_the_norm_forwards(sphere_vector_basis, rot):
    # |Γ_{U,t} V|(p) = |V|(Φ^t p); Φ^t rotates by -t about x: z -> -y sin t + z cos t
    basis = sphere_vector_basis
    m = basis.mesh
    U, _ = rot
    G = an.sample_face_field(m, an.UNIT_SPHERE, an.linear_gradient_field((0, 0, 1)))
    x = an.face_points(m, an.UNIT_SPHERE)
    t = 1.0
    exact = np.sqrt(1 - (-x[:, 1] * np.sin(t) + x[:, 2] * np.cos(t)) ** 2)
    a = m.face_areas / m.total_area
    err = float(a @ np.abs(tr.transport_norm(basis, U, G, t) - exact))
    assert err <= 0.01  # measured 0.0045 (mean |f| = 0.785)
    err_back = float(a @ np.abs(tr.transport_norm(basis, U, G, -t) - exact))
    assert err_back >= 0.2  # measured 0.273: the direction matters
    mult = tr.transport_norm(basis, U, G, t, "expm_multiply")
    np.testing.assert_allclose(mult, tr.transport_norm(basis, U, G, t), atol=1e-12)
    full = tr.transport_norm(basis, U, G, t, scalar=None)
    assert float(a @ np.abs(full - exact)) <= 0.03  # measured 0.0145 (sparse F x F)


def test_transport_inputs_are_validated(sphere_vector_basis, rot):
    basis = sphere_vector_basis
    U, C = rot
    with pytest.raises(ValueError, match="shape"):
        tr.parallel_transport(basis, U, U[:-1], 1.0)
    with pytest.raises(ValueError, match="not tangent"):
        tr.parallel_transport(basis, U, U + basis.mesh.face_normals, 1.0)
    with pytest.raises(ValueError, match="method"):
        tr.parallel_transport(basis, U, U, 1.0, method="pade")
    with pytest.raises(ValueError, match="finite"):
        tr.parallel_transport(basis, U, U, np.inf)
    with pytest.raises(ValueError, match="real number"):
        tr.transport_operator(basis, U, "soon")
    with pytest.raises(ValueError, match="VectorBasis"):
        tr.parallel_transport(basis.mesh, U, U, 1.0)
    with pytest.raises(ValueError, match="nabla_u_matrix"):
        tr.transport_operator(basis, U, 1.0, C=C[:-1])
    with pytest.raises(ValueError, match="scalar"):
        tr.transport_norm(basis, U, U, 1.0, scalar=5)


def test_sphere_experiment_table(sphere_vector_basis):
    df, arrays = transport_exp.transport_sphere_experiment(sphere_vector_basis, (20, 40, 60, 500),
                                                n_lines=20)
    assert list(df["n_d"]) == [20, 40, 60]
    assert {"angle_error", "best_angle_error", "angle_error_transposed", "norm_ratio",
            "time_expm", "time_expm_multiply", "expm_multiply_rel"} <= set(df.columns)
    assert (df["expm_multiply_rel"] <= 1e-12).all()  # measured 1.3e-15
    assert (np.abs(df["norm_ratio"] - 1) <= 2e-4).all()  # measured 3.4e-5
    # a full turn needs more than 60 fields (level 5: 0.0177 rad at 300): here 1.07 rad
    assert df["angle_error"].iloc[-1] <= 1.2
    # the scalar-flown norm is much better than the norm of the flown vector
    assert (df["norm_error_scalar"] <= 0.1 * df["norm_error_vector"].iloc[1:].min()).all()
    assert arrays["ours"].shape == (1280, 3) and arrays["lines_ours"].shape[1] == 3


@pytest.mark.slow
def test_figure6_targets_at_level5():
    mesh = covder.shapes.icosphere(5)
    scalar = covder.ScalarBasis(mesh, 200)
    basis = covder.VectorBasis(mesh, 300, scalar=scalar.truncated(100))
    df, _ = transport_exp.transport_sphere_experiment(basis, (300,), scalar=scalar, n_lines=10)
    row = df.iloc[0]
    assert row["angle_error"] <= 0.02  # measured 0.01766 (N_f = 200; N_f = 100: 0.0210)
    assert row["angle_error"] <= 1.05 * row["best_angle_error"]  # best 0.01756
    assert abs(row["norm_ratio"] - 1) <= 0.01  # measured 1.3e-6
    assert row["expm_multiply_rel"] <= 1e-8  # measured 3.8e-15
    assert row["angle_error_transposed"] >= 1.4  # measured 1.572


# --------------------------------------------------------------------------- lemmas
def test_lemma_checks(sphere_vector_basis, rot):
    basis = sphere_vector_basis
    U, _ = rot
    row = transport_exp.lemma_checks(basis, U).iloc[0]
    assert row["skew_defect"] <= 3e-3  # measured 1.39e-3 (Lemma 4)
    assert row["bracket_residual"] <= 1e-5  # measured 8.0e-7 ([U, U] = 0)
    # the Killing field commutes with f(x) U + g(x) ∇x: a 10-dimensional near-null space
    # at 60 fields (ℓ = 1..5), which contains U's coefficients
    assert row["n_null"] == 10
    assert row["alignment_null"] >= 0.9999  # measured 1.0
    G = an.sample_face_field(basis.mesh, an.UNIT_SPHERE, an.linear_gradient_field((0, 0, 1)))
    assert transport_exp.lemma_checks(basis, G).iloc[0]["skew_defect"] >= 0.4  # measured 0.538
    # a generic field: its own coefficients are the singular vector of the smallest value
    Q = an.sample_face_field(basis.mesh, an.UNIT_SPHERE, an.quadratic_field(1))
    row = transport_exp.lemma_checks(basis, Q).iloc[0]
    assert row["sigma_min_rel"] <= 1e-4  # measured 2.8e-5
    assert row["alignment_min"] >= 0.999  # measured 0.99996
    assert row["bracket_residual"] <= 2e-3  # measured 6.0e-4


# --------------------------------------------------------------------------- smoothness
def test_face_variation_by_hand():
    # face 0 in the plane z = 0 (y > 0, normal +z), face 1 in the plane y = 0 (z > 0,
    # normal +y): folded by 90 degrees about their shared edge, the x axis. The hinge
    # map (rotation by +90 degrees about x) unfolds face 1 onto y < 0, sending its
    # vector (0, 0, 1) to (0, -1, 0).
    v = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0.3, 0, 2.0]])
    mesh = covder.Mesh(v, np.array([[0, 1, 2], [1, 0, 3]]), closed=False)
    np.testing.assert_allclose(mesh.face_normals, [[0, 0, 1], [0, 1, 0]], atol=1e-15)
    # along the hinge: parallel across it
    assert tr.face_variation(mesh, np.array([[1.0, 0, 0], [1.0, 0, 0]])) == 0.0
    # straight across the hinge: (0, -1, 0) in face 0 continues as (0, 0, 1) in face 1
    straight = np.array([[0.0, -1.0, 0], [0.0, 0, 1.0]])
    assert tr.face_variation(mesh, straight) == pytest.approx(0.0, abs=1e-15)
    # reversed in face 1: a jump of 2 over a mean norm of 1
    bent = np.array([[0.0, -1.0, 0], [0.0, 0, -1.0]])
    assert tr.face_variation(mesh, bent) == pytest.approx(2.0, abs=1e-15)
    # the ambient jump sees sqrt(2) for both
    assert tr.face_variation(mesh, straight, intrinsic=False) == pytest.approx(np.sqrt(2))
    assert tr.face_variation(mesh, bent, intrinsic=False) == pytest.approx(np.sqrt(2))


def test_smoothness_experiment_on_an_irregular_sphere():
    mesh = shapes.irregular_sphere(3)
    assert covder.dec.resolve_dual(mesh) == "barycentric"  # obtuse faces
    basis = covder.VectorBasis(mesh, 60)
    t = np.pi / 2
    U, exact = an.sphere_transport_reference(mesh, t)
    df, arrays = transport_exp.transport_smoothness_experiment(basis, U, t, reference=exact,
                                                               n_lines=50)
    assert df["n_d"].tolist() == [50, 60]  # the sizes below the basis, then the basis
    row = df.set_index("n_d").loc[60]
    assert row["angle_error"] <= 0.1  # measured 0.031 (738 faces)
    # as smooth as the exact answer up to the basis' own roughness on this mesh
    assert row["variation_result"] <= 1.5 * row["variation_reference"]  # 0.156 vs 0.135
    assert abs(row["norm_ratio"] - 1) <= 0.01  # measured 6.5e-5
    assert arrays["result"].shape == (mesh.n_faces, 3)
    # the norm flown by D̃_U is the more accurate one (Section 4.3): 0.0033 vs 0.024
    assert row["norm_error_flown_exact"] < 0.5 * row["norm_error_exact"]
    # the flow-line transport agrees with ours and with the exact answer here (no sink
    # stops a line within t): 0.040 rad between the two, its own variation 0.145
    assert row["flow_reference_stopped"] == 0.0
    assert row["angle_to_flow_reference"] < 0.08
    assert row["variation_flow_reference"] < 1.2 * row["variation_reference"]


def test_flow_line_transport_converges_to_the_sphere_holonomy():
    """The reference Figure 7 compares with: trace, then carry back by hinge maps."""
    t = np.pi / 2
    errors = []
    for level in (2, 3):
        mesh = covder.shapes.icosphere(level)
        U, exact = an.sphere_transport_reference(mesh, t)
        out, full = transport_exp.flow_line_transport(mesh, U, U, t)
        mask = (np.linalg.norm(U, axis=1) > 0.05) & full
        assert full.mean() > 0.95  # measured 0.963 / 0.981 (the rest stop at a sink)
        errors.append(measures.masked_mean(mesh, measures.angle_between(out, exact), mask))
    assert errors[0] < 0.1  # measured 0.080 (320 faces)
    assert errors[1] < 0.6 * errors[0]  # measured 0.035 (1,280 faces): order about 1.2


def test_principal_axis_fields_are_tangent_and_unit_rms(icosphere):
    mesh = covder.shapes.ellipsoid(2)
    for X in (transport_exp.projected_rotation_field(mesh), transport_exp.cogradient_field(mesh)):
        mesh.check_face_field(X)
        rms = np.sqrt(np.sum(mesh.face_areas * np.sum(X**2, 1)) / mesh.total_area)
        assert rms == pytest.approx(1.0)
    c, a = transport_exp.principal_axis(mesh)
    assert abs(abs(a[0]) - 1) < 1e-6  # the ellipsoid's long axis is x


# --------------------------------------------------------------------------- Figure 2
@pytest.fixture(scope="module")
def vase():
    p = rv.wavy_profile()
    return p, rv.surface_of_revolution(p, 48, 32)


def test_surface_of_revolution_is_a_valid_sphere(vase):
    p, mesh = vase
    assert mesh.closed and mesh.genus == 0 and mesh.euler_characteristic == 2
    assert mesh.n_faces == 1820  # measured
    assert mesh.signed_volume > 0
    # vertices lie on the surface: radius r(z)
    v = mesh.vertices
    np.testing.assert_allclose(np.hypot(v[:, 0], v[:, 1]), p.r(v[:, 2]), atol=1e-12)
    with pytest.raises(ValueError, match="vanish"):
        rv.surface_of_revolution(rv.Profile(lambda z: 1 + 0 * z, lambda z: 0 * z, 0, 1), 8, 4)


def test_wavy_profile_derivative_and_geodesic_heights():
    p = rv.wavy_profile()
    z = np.linspace(-1.4, 1.4, 9)
    h = 1e-6
    np.testing.assert_allclose((p.r(z + h) - p.r(z - h)) / (2 * h), p.dr(z), atol=1e-8)
    zg = p.geodesic_heights()
    np.testing.assert_allclose(zg, [-0.91615203, -0.52007069, 0.0, 0.52007069, 0.91615203],
                               atol=1e-7)
    assert np.all(np.abs(p.dr(zg)) < 1e-12)


def test_around_field_is_unit_and_tangent(vase):
    _, mesh = vase
    U = an.around_field(mesh)
    mesh.check_face_field(U)
    np.testing.assert_allclose(np.linalg.norm(U, axis=1), 1.0)


def test_geodesic_parallels_have_small_acceleration(vase):
    p, mesh = vase
    df, arrays = geodesic_parallels_experiment(mesh, None, p, n_lines=40)
    t = df.set_index("region")
    geo, rest = t.loc["geodesic"], t.loc["elsewhere"]
    # the faces crossed by a geodesic parallel reach h/2 off it, where the exact norm is
    # already 0.31 on average (1,820 faces); elsewhere it is 1.09
    assert geo["mean_ours"] <= 0.35 * rest["mean_ours"]  # measured 0.307 / 1.090
    assert abs(geo["mean_ours"] - geo["mean_exact"]) <= 0.05  # measured 0.002
    assert t.loc["all", "rel_rmse_vector"] <= 0.2  # measured 0.139 (full resolution)
    assert t.loc["all", "mean_cos_UW"] <= 0.15  # measured 0.094: ∇_U U ⟂ U
    # the reduced default (N_f = 100) on this coarse mesh
    df100, _ = geodesic_parallels_experiment(mesh, 100, p, n_lines=10)
    t100 = df100.set_index("region")
    assert t100.loc["geodesic", "mean_ours"] <= 0.35 * t100.loc["elsewhere", "mean_ours"]
    assert t100.loc["all", "rel_rmse_vector"] <= 0.25  # measured 0.191
    assert arrays["lines"].shape[1] == 3 and len(arrays["geodesic_z"]) == 5


# --------------------------------------------------------------------------- plots
def test_transport_figures_render(tmp_path, sphere_vector_basis, vase):
    from covder.plots import transport as tp

    df, arrays = transport_exp.transport_sphere_experiment(sphere_vector_basis, (20, 60),
                                                           n_lines=10)
    tp.fig06_transport(df, arrays, tmp_path / "f6.png", dpi=40)
    p, mesh = vase
    df2, a2 = geodesic_parallels_experiment(mesh, None, p, n_lines=10)
    tp.fig02_geodesic(df2, a2, tmp_path / "f2.png", dpi=40)
    m = sphere_vector_basis.mesh
    U, _ = an.sphere_transport_reference(m)
    df7, a7 = transport_exp.transport_smoothness_experiment(sphere_vector_basis, U, n_lines=10)
    tp.fig07_irregular(df7, a7, tmp_path / "f7.png", dpi=40, rotation=np.eye(3))
    for name in ("f6", "f2", "f7"):
        assert (tmp_path / f"{name}.png").stat().st_size > 1000
    with pytest.raises(ValueError, match="lack"):
        tp.fig06_transport(df, {"vertices": arrays["vertices"]}, tmp_path / "x.png")
