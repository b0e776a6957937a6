"""Full-resolution ("hat basis") ∇̃_U, transport and advection (covder.fullres)."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

from covder.apps.fullres import (
    FullResolutionOperator,
    frame_blocks,
    full_resolution_advection,
    full_resolution_transport,
    p1_advection_matrices,
    skew_part,
)
from covder.experiments.ablations import FULLRES_METHODS as METHODS
from covder.experiments.ablations import full_resolution_variant as variant
from covder.experiments.fullres import convergence_slopes, fullres_sphere_experiment, singular_field
from covder.experiments.transport import cogradient_field, projected_rotation_field
from covder.reduced.operators import covariant_derivative
from covder.shapes import analytic as an
from covder.shapes import ellipsoid, icosphere
from covder.shapes.analytic import rotation_transport_reference, sphere_transport_reference

SETUPS = [("face", "skew", "corrected"), ("vertex", "skew", "corrected"),
          ("vertex", "skew", "consistent"), ("vertex", "skew", "lumped")]


@pytest.fixture(scope="module")
def sphere3():
    return icosphere(3)


@pytest.fixture(scope="module")
def egg():
    # an ellipsoid and a rotation field that is not divergence-free on it: the
    # unstabilised operators are far from skew there
    m = ellipsoid(2)
    return m, projected_rotation_field(m)


def _field(mesh, seed):
    return an.sample_face_field(mesh, an.UNIT_SPHERE, an.quadratic_field(seed))


# --------------------------------------------------------------------------- skewness
@pytest.mark.parametrize("disc,stab,mass", SETUPS)
def test_skew_in_area_inner_product_exactly(egg, disc, stab, mass):
    mesh, U = egg
    assert variant(mesh, U, disc, stab, mass).skew_defect() < 1e-14


@pytest.mark.parametrize("disc", ["face", "vertex"])
def test_unstabilised_is_not_skew(egg, disc):
    # measured 0.143 (face) and 0.078 (vertex) on this mesh and field
    mesh, U = egg
    assert variant(mesh, U, disc, "none", "corrected").skew_defect() > 0.05


def test_skew_of_c_is_c_of_skew_d(sphere3):
    # ½(C − M⁻¹CᵀM) with M = diag(area ⊗ 1₂) equals C built from the skew part of
    # D̃_U (module docstring); measured 1.8e-15
    U, _ = sphere_transport_reference(sphere3)
    C0 = variant(sphere3, U, "face", "none", "lumped").matrix
    Cs = variant(sphere3, U, "face", "skew", "lumped").matrix
    diff = skew_part(C0, np.repeat(sphere3.face_areas, 2)) - Cs
    assert abs(diff).max() < 1e-12 * abs(Cs).max()


def test_vertex_operator_is_skew_for_a_discrete_cogradient(egg):
    # U = J∇ψ with ψ piecewise linear has continuous normal flux and no divergence:
    # ∫ φ_i ⟨U, ∇φ_j⟩ is then antisymmetric without stabilisation (measured 1.4e-15)
    mesh, _ = egg
    N, _ = p1_advection_matrices(mesh, cogradient_field(mesh))
    assert abs(N + N.T).max() < 1e-12 * abs(N).max()
    N = variant(mesh, cogradient_field(mesh), "vertex", "none", "corrected").matrix
    assert abs(N + N.T).max() < 1e-12 * abs(N).max()


def test_face_operator_is_the_papers_at_full_resolution(sphere3):
    # stabilise="none": the frame matrix reproduces eq. 10 with n_scalar=None (4.5e-15)
    U, _ = sphere_transport_reference(sphere3)
    V = _field(sphere3, 1)
    op = variant(sphere3, U, "face", "none", "lumped")
    W = covariant_derivative(sphere3, U, V, n_scalar=None)
    assert np.abs(op.field(op.apply(op.coefficients(V))) - W).max() < 1e-12 * np.abs(W).max()


# --------------------------------------------------------------------------- transport
@pytest.mark.parametrize("disc,stab,mass", SETUPS)
def test_norm_is_conserved(egg, disc, stab, mass):
    mesh, U = egg
    op = variant(mesh, U, disc, stab, mass)
    a = op.coefficients(mesh.project_to_faces(np.random.default_rng(3).normal(size=(
        mesh.n_faces, 3))))
    c = op.transport_coefficients(a, 2 * np.pi)
    assert abs(op.norm(c) / op.norm(a) - 1) < 1e-9


def test_unstabilised_face_transport_grows():
    # measured ‖Γ̃U‖ / ‖U‖ = 1.0117 at level 2 (22.6 at level 5), skew 1 to round-off
    mesh = icosphere(2)
    U, _ = sphere_transport_reference(mesh)
    df, _ = fullres_sphere_experiment(mesh, ["face-none", "face-skew"], history=5,
                                      measure_memory=False)
    r = df.set_index("method")
    assert r.loc["face-none", "norm_ratio_max"] > 1.005
    assert abs(r.loc["face-skew", "norm_ratio_max"] - 1) < 1e-12


@pytest.mark.parametrize("disc,stab,mass", [*SETUPS, ("face", "none", "lumped"),
                                            ("vertex", "none", "corrected")])
def test_derivative_at_zero_is_nabla_u(sphere3, disc, stab, mass):
    U, _ = sphere_transport_reference(sphere3)
    op = variant(sphere3, U, disc, stab, mass)
    a = op.coefficients(_field(sphere3, 2))
    eps = 1e-4
    fd = (op.transport_coefficients(a, eps) - op.transport_coefficients(a, -eps)) / (2 * eps)
    ref = op.apply(a)
    # central difference: O(eps² ‖C‖³) ≈ 1e-8 ρ³ relative; measured < 1e-6
    assert np.linalg.norm(fd - ref) < 1e-5 * np.linalg.norm(ref)


def test_transport_is_linear(sphere3):
    U, _ = sphere_transport_reference(sphere3)
    V, W = _field(sphere3, 4), _field(sphere3, 5)
    t = 1.3
    lhs = full_resolution_transport(sphere3, U, 2.0 * V - 0.5 * W, t)
    rhs = (2.0 * full_resolution_transport(sphere3, U, V, t)
           - 0.5 * full_resolution_transport(sphere3, U, W, t))
    assert np.abs(lhs - rhs).max() < 1e-10 * np.abs(lhs).max()


def test_the_library_operator_is_the_vertex_skew_corrected_variant(sphere3):
    U, _ = sphere_transport_reference(sphere3)
    op, ref = FullResolutionOperator(sphere3, U), variant(sphere3, U, "vertex", "skew",
                                                          "corrected")
    assert abs(op.matrix - ref.matrix).max() == 0
    a = op.coefficients(_field(sphere3, 6))
    np.testing.assert_array_equal(op.apply(a), ref.apply(a))
    assert op.parts.on_vertices and op.parts.skew and op.mass is None
    N, M = p1_advection_matrices(sphere3, U)
    assert abs(frame_blocks(0.5 * (N - N.T), op.frames) - op.matrix).max() < 1e-16


@pytest.mark.parametrize("disc, mass", [("vertex", "corrected"), ("face", "corrected"),
                                        ("vertex", "consistent")])
def test_chebyshev_history_is_each_time_alone(disc, mass):
    # one recurrence for the 9 times against 9 separate expansions: round-off
    # (measured ≤ 1.3e-15 of max |a|), backwards in time too, t = 0 exactly, and an
    # isometry to round-off (measured ≤ 4.8e-15)
    mesh = icosphere(2)
    U, _ = sphere_transport_reference(mesh)
    op = variant(mesh, U, disc, "skew", mass)
    a = op.coefficients(np.cross(mesh.face_normals, U))
    for t in (2 * np.pi, -3.0):
        hist = op.transport_coefficients(a, t, num=9, method="chebyshev")
        alone = np.stack([op.transport_coefficients(a, s, method="chebyshev")
                          for s in np.linspace(0.0, t, 9)])
        assert np.abs(hist - alone).max() < 1e-14 * np.abs(a).max()
        assert np.array_equal(hist[0], a)
        assert op.norm(hist[-1]) == pytest.approx(op.norm(a), rel=5e-14)
    assert np.abs(hist[-1] - op.transport_coefficients(a, -3.0, method="expm_multiply")).max() \
        < 1e-11 * np.abs(a).max()


def test_chebyshev_matches_expm_multiply(sphere3):
    # measured 7e-14 relative at level 4
    U, _ = sphere_transport_reference(sphere3)
    op = variant(sphere3, U, "vertex", "skew", "consistent")
    a = op.coefficients(U)
    c1 = op.transport_coefficients(a, 2 * np.pi, method="chebyshev")
    c2 = op.transport_coefficients(a, 2 * np.pi, method="expm_multiply")
    assert np.linalg.norm(c1 - c2) < 1e-10 * np.linalg.norm(c2)
    hist = op.transport_coefficients(a, 2 * np.pi, num=5)
    assert hist.shape == (5, op.size)
    assert np.linalg.norm(hist[-1] - c2) < 1e-10 * np.linalg.norm(c2)
    assert np.array_equal(hist[0], a)


# --------------------------------------------------------------------------- accuracy
def test_agrees_with_analytic_sphere_transport(sphere3):
    # Figure 6 set-up at 1,280 faces, measured mean angle error: vertex-skew 0.0174,
    # consistent 0.0156, lumped 0.101, face-skew 0.270; norm ratio 0.9715 (vertex)
    df, arrays = fullres_sphere_experiment(
        sphere3, ["vertex-skew", "vertex-skew-consistent", "vertex-skew-lumped",
                  "face-skew"], history=0, measure_memory=False)
    r = df.set_index("method")
    assert r.loc["vertex-skew", "angle_error"] < 0.02
    assert r.loc["vertex-skew-consistent", "angle_error"] < 0.018
    assert r.loc["vertex-skew-lumped", "angle_error"] < 0.12
    assert r.loc["face-skew", "angle_error"] < 0.3
    assert 0.96 < r.loc["vertex-skew", "norm_ratio"] <= 1.0
    assert np.allclose(r["norm_ratio_operator"], 1.0, atol=1e-12)
    assert arrays["vertex-skew__result"].shape == (sphere3.n_faces, 3)


def test_convergence_slope():
    # measured mean angle error of vertex-skew 0.126 / 0.0174 / 0.00391 at levels 2-4
    # (slope 2.5 in h), face-skew 0.589 / 0.270 / 0.120 (slope 1.15)
    rows = [fullres_sphere_experiment(icosphere(level), ["vertex-skew", "face-skew"],
                                      history=0, measure_memory=False)[0]
            for level in (2, 3, 4)]
    import pandas as pd

    slopes = convergence_slopes(pd.concat(rows)).set_index("method")["slope"]
    assert slopes["vertex-skew"] > 2.2
    assert 1.0 < slopes["face-skew"] < 1.4


def test_advection_of_a_height_function(sphere3):
    # f = z advected along U = x × e_x for t = 1: exact f ∘ Φ^t, Φ^t the rotation by
    # -t about e_x. Measured RMS error 0.0053 (the paper's face operator: 0.0145)
    U, _ = sphere_transport_reference(sphere3)
    x = an.face_points(sphere3, an.UNIT_SPHERE)
    t = 1.0
    c, s = np.cos(-t), np.sin(-t)
    exact = (x @ np.array([[1, 0, 0], [0, c, -s], [0, s, c]]).T)[:, 2]
    g = full_resolution_advection(sphere3, U, x[:, 2], t)
    assert np.sqrt(np.sum(sphere3.face_areas * (g - exact) ** 2) / sphere3.total_area) < 0.008


def test_rotation_reference_reduces_to_figure_6(sphere3):
    U, V, exact = rotation_transport_reference(sphere3, an.rotation_field(), 2.0)
    U0, exact0 = sphere_transport_reference(sphere3, 2.0)
    assert np.abs(exact - exact0).max() < 1e-12
    assert np.abs(V - U0).max() < 1e-12 and np.abs(U - U0).max() < 1e-12


def test_rotation_reference_derivative_is_covariant_derivative(sphere3):
    # d/dt Γ_{U,t}(V) at 0 = ∇_U V (eq. 11), against the complex-step reference
    field = singular_field(3)
    eps = 1e-5
    _, _, ep = rotation_transport_reference(sphere3, field, eps)
    _, _, em = rotation_transport_reference(sphere3, field, -eps)
    ref = an.covariant_derivative_reference(sphere3, an.UNIT_SPHERE, an.rotation_field(),
                                            field)
    assert np.abs((ep - em) / (2 * eps) - ref).max() < 1e-6 * np.abs(ref).max()


# --------------------------------------------------------------------------- bad input
def test_bad_input(sphere3):
    U, _ = sphere_transport_reference(sphere3)
    with pytest.raises(ValueError, match="stabilise"):
        variant(sphere3, U, "face", "symmetric", "lumped")
    with pytest.raises(ValueError, match="discretisation"):
        variant(sphere3, U, "edge", "skew", "lumped")
    with pytest.raises(ValueError, match="mass"):
        variant(sphere3, U, "vertex", "skew", "heavy")
    with pytest.raises(TypeError, match="full_resolution_variant"):
        FullResolutionOperator(sphere3, U, mass="consistent")
    with pytest.raises(TypeError, match="full_resolution_variant"):
        full_resolution_transport(sphere3, U, U, 1.0, discretisation="face")
    with pytest.raises(ValueError, match="shape"):
        full_resolution_transport(sphere3, U[:-1], U, 1.0)
    with pytest.raises(ValueError, match="not tangent"):
        full_resolution_transport(sphere3, U + sphere3.face_normals, U, 1.0)
    with pytest.raises(ValueError, match="finite"):
        full_resolution_transport(sphere3, U, U, np.inf)
    with pytest.raises(ValueError, match="mesh"):
        FullResolutionOperator(np.zeros((3, 3)), U)
    op = variant(sphere3, U, "vertex", "none", "corrected")
    with pytest.raises(ValueError, match="chebyshev"):
        op.transport_coefficients(op.coefficients(U), 1.0, method="chebyshev")
    with pytest.raises(ValueError, match="coefficients"):
        op.transport_coefficients(np.zeros(3), 1.0)
    with pytest.raises(ValueError, match="num"):
        op.transport_coefficients(op.coefficients(U), 1.0, num=1)
    with pytest.raises(ValueError, match="weights"):
        skew_part(sp.eye(4), np.array([1.0, 1.0, 0.0, 1.0]))
    with pytest.raises(ValueError, match="unknown methods"):
        fullres_sphere_experiment(sphere3, ["vertex-magic"])
    with pytest.raises(ValueError, match="degree"):
        singular_field(0)
    with pytest.raises(ValueError, match="unit sphere"):
        rotation_transport_reference(ellipsoid(1), an.rotation_field())
    assert set(METHODS) >= {"face-none", "face-skew", "vertex-skew"}
