"""covder.design and covder.oloid: design energies, their minimisers, the zero-mode
guard, symmetry, flow-line curvature and the Oloid.

Every tolerance is a measured value with a margin (noted beside it). The default
run uses the level-3 icosphere (1,280 faces) and bases of at most 60 fields.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sla

import covder
from covder import shapes
from covder.apps import design
from covder.core import flowlines
from covder.experiments import design as design_exp
from covder.reduced import energies
from covder.shapes import analytic as an
from covder.shapes import oloid

S2 = an.UNIT_SPHERE


def _l2(mesh, V):
    return float(np.sum(mesh.face_areas[:, None] * V * V))


def _span_residual(mesh, V, refs):
    """Relative L2 distance of V from the span of the fields ``refs`` (r, m, 3)."""
    a = mesh.face_areas[None, :, None]
    G = np.einsum("ifc,jfc->ij", refs * a, refs)
    c = np.linalg.solve(G, np.einsum("ifc,fc->i", refs * a, V))
    res = V - np.einsum("i,ifc->fc", c, refs)
    return np.sqrt(_l2(mesh, res) / _l2(mesh, V))


@pytest.fixture(scope="module")
def sphere_basis(sphere_vector_basis):
    """VectorBasis(icosphere(3), 60) with N_f = 100 (shared fixture)."""
    return sphere_vector_basis


@pytest.fixture(scope="module")
def sphere_energies(sphere_basis):
    return design.energy_matrices(sphere_basis)


@pytest.fixture(scope="module")
def spheroid_basis():
    mesh = shapes.ellipsoid(3, (1.0, 1.0, 0.7))
    return covder.VectorBasis(mesh, 50, scalar=covder.ScalarBasis(mesh, 100))


# =========================================================================== Dirichlet
def test_smoothest_fields_on_the_sphere_are_one_six_fold_then_five(sphere_basis,
                                                                  sphere_energies):
    fields, w = design.smoothest_fields(sphere_basis, 7, energies=sphere_energies)
    assert fields.shape == (7, sphere_basis.mesh.n_faces, 3)
    # measured at level 3, N_f = 100: 0.995565 (x3, gradients), 1.003662 (x3, Killing),
    # 4.9433 (analytic 1 six-fold, then 5); the error falls like h² (0.9989 / 1.0009 at
    # level 4, 0.99972 / 1.00023 at level 5)
    assert np.all(np.abs(w[:6] - 1.0) < 0.006)
    assert np.ptp(w[:3]) < 1e-8 and np.ptp(w[3:6]) < 1e-8  # measured 3e-15
    assert abs(w[6] - 5.0) < 0.08 and w[6] - w[5] > 3.5
    for V in fields:  # unit L2 and tangent
        assert abs(_l2(sphere_basis.mesh, V) - 1.0) < 1e-10
        sphere_basis.mesh.check_face_field(V)


def test_energy_forms_are_symmetric_psd_and_satisfy_the_2x2_identity(sphere_energies):
    E = sphere_energies
    for Q in (E.dirichlet, E.killing, E.antisymmetric):
        assert np.array_equal(Q, Q.T)
        assert sla.eigvalsh(Q)[0] > -1e-12 * np.abs(Q).max()  # measured -2e-15 relative
    # ‖M‖² = (‖M + Mᵀ‖² + ‖M − Mᵀ‖²) / 4 pointwise
    np.testing.assert_allclose(E.dirichlet, 0.25 * (E.killing + E.antisymmetric),
                               atol=1e-12 * np.abs(E.dirichlet).max())


def test_pointwise_energy_is_independent_of_the_face_frames(sphere_basis, sphere_energies,
                                                           monkeypatch, rng):
    frames = energies.face_frames

    def rotated(mesh):
        e1, e2 = frames(mesh).transpose(1, 0, 2)
        t = rng.uniform(0, 2 * np.pi, mesh.n_faces)[:, None]
        return np.stack([np.cos(t) * e1 + np.sin(t) * e2, -np.sin(t) * e1 + np.cos(t) * e2],
                        axis=1)

    monkeypatch.setattr(energies, "face_frames", rotated)
    E = design.energy_matrices(sphere_basis)
    scale = np.abs(sphere_energies.killing).max()
    for name in ("dirichlet", "killing", "antisymmetric"):
        # measured 4e-14 relative
        np.testing.assert_allclose(E.energy(name), sphere_energies.energy(name),
                                   atol=1e-11 * scale)


def test_frame_field_version_is_exact_at_full_resolution_only(sphere_basis, sphere_energies,
                                                             rng):
    mesh = sphere_basis.mesh
    full = sphere_basis.with_scalar(None).truncated(16)
    Df = design.energy_matrices(full).dirichlet
    spreads = []
    for _ in range(2):
        r = rng.normal(size=3)
        E1 = mesh.project_to_faces(np.tile(r / np.linalg.norm(r), (mesh.n_faces, 1)))
        E1 /= np.linalg.norm(E1, axis=1, keepdims=True)
        # measured 2.5e-16 relative: D_U is pointwise linear in U at full resolution
        np.testing.assert_allclose(design.frame_dirichlet_matrix(full, E1), Df,
                                   atol=1e-12 * np.abs(Df).max())
        w = sla.eigvalsh(design.frame_dirichlet_matrix(sphere_basis.truncated(16), E1))[:6]
        spreads.append(np.ptp(w))
    # with Π the frame field's singularities leak: the six values spread over ~0.026
    # (measured 0.0262 at level 3) against 0.0081 for the Parseval frame
    parseval = np.ptp(sla.eigvalsh(sphere_energies.dirichlet)[:6])
    assert min(spreads) > 2 * parseval


def test_parseval_frame_matches_the_library_covariant_derivative(sphere_basis,
                                                                 sphere_energies):
    mesh = sphere_basis.mesh
    V = sphere_basis.fields[0]
    total = 0.0
    for d in range(3):
        Ed = mesh.project_to_faces(np.tile(np.eye(3)[d], (mesh.n_faces, 1)))
        W = covder.covariant_derivative(mesh, Ed, V, sphere_basis.scalar)
        total += _l2(mesh, W)
    # Σ_d ∫|∇̃_{E_d} V|² = ‖P J‖² vs the tangent part ‖P J P‖²: measured 4.7e-6 relative
    assert abs(total / sphere_energies.dirichlet[0, 0] - 1.0) < 5e-5


def test_field_energies_is_the_rayleigh_quotient(sphere_basis, sphere_energies, rng):
    a = rng.normal(size=sphere_basis.size)
    V = sphere_basis.field(a)
    e = design.field_energies(sphere_basis.mesh, V, sphere_basis.scalar)
    for name in ("dirichlet", "killing", "antisymmetric"):
        q = a @ sphere_energies.energy(name) @ a / (a @ a)
        assert abs(e[name] - q) < 1e-10 * max(q, 1.0)  # measured 1e-15
    assert abs(e["represented"] - a @ sphere_energies.represented @ a / (a @ a)) < 1e-12


def test_operator_energy_is_the_rescaled_norm_of_nabla_v_matrix(sphere_basis):
    from covder.experiments.ablations import operator_energy_matrices

    b = sphere_basis.truncated(16)
    Eo = operator_energy_matrices(b)
    scale = 2 * b.mesh.total_area / b.size
    for i in (0, 5):
        C = covder.nabla_v_matrix(b, b.fields[i])
        assert abs(Eo.dirichlet[i, i] - scale * np.sum(C * C)) < 1e-10
        assert abs(Eo.killing[i, i] - scale * np.sum((C + C.T) ** 2)) < 1e-10
    # the k × k Hilbert–Schmidt norm loses the part of ∇̃_{Ψ_i} V outside the span:
    # its rescaled minimum is well below 1 (measured 0.794 for k = 60)
    w = design.smoothest_fields(sphere_basis, 1,
                                energies=operator_energy_matrices(sphere_basis))[1]
    assert 0.7 < w[0] < 0.9
    with pytest.raises(TypeError, match="ablations.operator_energy_matrices"):
        design.smoothest_fields(sphere_basis, 1, energy="operator")


# =========================================================================== Killing
def test_three_killing_fields_on_the_sphere(sphere_basis, sphere_energies):
    mesh = sphere_basis.mesh
    F, w = design.killing_fields(sphere_basis, 4, energies=sphere_energies)
    rnd = design_exp._random_unit_energy(sphere_energies.killing, 0)
    # measured 1.6e-4 (x3), then 3.982 (analytic 0 x3, then 4); random field 46.8
    assert np.all(w[:3] < 1e-3)
    assert np.all(w[:3] / rnd < 1e-4)  # measured 3.4e-6
    assert abs(w[3] - 4.0) < 0.05
    rot = np.stack([an.sample_face_field(mesh, S2, an.rotation_field(tuple(ax)))
                    for ax in np.eye(3)])
    for V in F[:3]:
        assert _span_residual(mesh, V, rot) < 2e-3  # measured 5.1e-4


def test_one_killing_field_on_the_spheroid(spheroid_basis):
    mesh = spheroid_basis.mesh
    F, w = design.killing_fields(spheroid_basis, 2)
    E = design.energy_matrices(spheroid_basis)
    rnd = design_exp._random_unit_energy(E.killing, 0)
    # measured at level 3, N_D = 50, N_f = 100: 0.00596 then 0.160 (two near-rotations
    # about the equatorial axes); 5.8e-4 and 0.156 at level 4 with N_D = 100, N_f = 200
    assert w[0] < 0.01 and w[1] / w[0] > 20
    assert w[0] / rnd < 1e-3  # measured 1.2e-4
    ez = an.sample_face_field(mesh, an.Ellipsoid((1, 1, 0.7)), an.rotation_field((0, 0, 1)))
    assert _span_residual(mesh, F[0], ez[None]) < 0.02  # measured 6.7e-3


# =========================================================================== as-gradient
def test_as_gradient_fields_on_the_sphere_are_gradients_of_linear_functions(
        sphere_basis, sphere_energies):
    mesh = sphere_basis.mesh
    F, val = design.as_gradient_fields(sphere_basis, 3, smoothness=1e-2,
                                       energies=sphere_energies)
    grads = np.stack([an.sample_face_field(mesh, S2, an.linear_gradient_field(tuple(ax)))
                      for ax in np.eye(3)])
    for V in F:
        a = sphere_basis.coefficients(V)
        assert a @ sphere_energies.antisymmetric @ a < 1e-4  # measured 4e-6
        assert _span_residual(mesh, V, grads) < 0.02  # measured 4.9e-3
    # objective = E_G + 0.01 E_D: measured 0.0099664 (= 0.01 × 0.99566 + 4e-6)
    assert np.allclose(val, 0.01 * 0.99566, atol=2e-5)


def test_as_gradient_rejects_bad_weights(sphere_basis, sphere_energies):
    with pytest.raises(ValueError, match="symmetry matrix"):
        design.as_gradient_fields(sphere_basis, 1, symmetry_weight=1.0,
                                  energies=sphere_energies)
    with pytest.raises(ValueError, match=">= 0"):
        design.as_gradient_fields(sphere_basis, 1, smoothness=-1.0, energies=sphere_energies)


# =========================================================================== zero modes
def test_size_guard_refuses_guaranteed_zero_modes(sphere_basis):
    design.check_sizes(56, 20)
    with pytest.raises(ValueError, match=r"N_D >= 3 \(N_f - 1\)"):
        design.check_sizes(57, 20)
    small = sphere_basis.with_scalar(sphere_basis.scalar.truncated(20))
    with pytest.raises(ValueError, match="spurious zero-energy"):
        design.energy_matrices(small)
    design.check_sizes(10_000, None)  # full resolution: no scalar basis, no guard


def test_spurious_modes_below_the_count_are_detected(sphere_basis):
    # N_D = 60 < 3 (N_f - 1) = 87, yet tangency leaves a kernel: measured one
    # zero-energy field with represented fraction 0.000 (genuine minimisers: 0.99998)
    b = sphere_basis.with_scalar(sphere_basis.scalar.truncated(30))
    with pytest.raises(ValueError, match="represented"):
        design.smoothest_fields(b, 1)
    with pytest.raises(ValueError, match="count must be"):
        design.smoothest_fields(sphere_basis, 0)


# =========================================================================== symmetry
def test_reflection_of_gradient_fields(icosphere):
    mesh = icosphere(3)
    R = design.Reflection(np.array([1.0, 0.0, 0.0]), 0.0)
    gx = an.sample_face_field(mesh, S2, an.linear_gradient_field((1, 0, 0)))
    gy = an.sample_face_field(mesh, S2, an.linear_gradient_field((0, 1, 0)))
    # S(∇x) = -∇x and S(∇y) = ∇y for the mirror x -> -x (the icosphere is symmetric)
    assert abs(_l2(mesh, gx - design.reflect_field(mesh, R, gx)) / _l2(mesh, gx) - 4) < 1e-12
    assert _l2(mesh, gy - design.reflect_field(mesh, R, gy)) < 1e-20


def test_symmetry_matrix_spectrum(sphere_basis):
    # 48 fields = the complete clusters l = 1..4 (6 + 10 + 14 + 18): an S-invariant span
    b = sphere_basis.truncated(48)
    S = design.symmetry_matrix(b, design.Reflection(np.array([0.0, 0, 1]), 0.0))
    w = sla.eigvalsh(S)
    # an exact mirror symmetry of the mesh: S² = I, so ∫|V - SV|² ∈ {0, 4}
    assert w[0] > -1e-12 and w[-1] < 4 + 1e-12
    assert np.all((np.abs(w) < 1e-10) | (np.abs(w - 4) < 1e-10))


def test_reflection_plane_recovers_a_shifted_ellipsoid():
    m = shapes.ellipsoid(3)
    moved = covder.Mesh(m.vertices + [0.3, -0.1, 0.2], m.faces)
    R = design.reflection_plane(moved, np.array([1.0, 0.15, 0.05]))  # 9° off
    # measured 7.0e-7 rad and 7e-8 after the default 200 iterations
    assert np.arccos(min(abs(R.normal[0]), 1.0)) < 1e-5
    assert abs(R.offset * np.sign(R.normal[0]) - 0.3) < 1e-6
    R = design.reflection_plane(moved)  # from the principal axes: an exact symmetry plane
    pi, dist = R.face_map(moved)
    assert np.all(pi[pi] == np.arange(moved.n_faces)) and dist.max() < 1e-9


# =========================================================================== flow lines
def test_turning_angle_on_two_flat_triangles(two_triangles):
    mesh = two_triangles((0.3, -2.0, 0.0))  # both faces in z = 0
    pts = np.array([[0.2, 0.3, 0], [0.5, 0.0, 0], [0.9, -0.4, 0]])
    ang, ln, fc = design.turning_angles(mesh, pts, np.array([0, 1]))
    assert ang.shape == (1,) and abs(ang[0]) < 1e-12  # a straight line crosses straight
    pts[2] = [0.5 + 0.3, -0.3 * np.tan(np.radians(30)), 0]
    # heading -45° then -30°: a 15° counter-clockwise turn about the +z normals
    ang, ln, _ = design.turning_angles(mesh, pts, np.array([0, 1]))
    assert abs(ang[0] - np.radians(15)) < 1e-12
    assert abs(ln[0] - 0.5 * (0.3 * np.sqrt(2) + 0.3 / np.cos(np.radians(30)))) < 1e-12


def test_geodesic_curvature_of_latitude_circles(icosphere):
    mesh = icosphere(3)
    Vz = an.sample_face_field(mesh, S2, an.rotation_field((0, 0, 1)))
    colat = np.degrees(np.arccos(mesh.barycenters[:, 2]
                                 / np.linalg.norm(mesh.barycenters, axis=1)))
    for deg, tol in ((90, 1e-12), (60, 0.1), (45, 0.1)):
        seeds = np.flatnonzero(np.abs(colat - deg) < 2)[:10]
        lines = flowlines.trace(mesh, Vz, seeds, None, 400, stop_on_return=True)
        k = design.geodesic_curvature(mesh, lines).window_curvature.mean()
        # κ_g = cot(colatitude): measured 1e-17 / 0.541 (-6 %) / 1.042 (+4 %) at level 3
        assert abs(k - 1 / np.tan(np.radians(deg))) < tol


# =========================================================================== Oloid
def test_ruling_relation_and_lengths():
    v = np.linspace(0, 1, 101)
    s, t = oloid.ruling_angles(v)
    assert np.all(np.abs(np.cos(t) * (1 - np.cos(s)) - np.cos(s)) < 1e-12)
    p1, p2 = oloid.ruling_points(v, (1, -1))
    assert np.allclose(np.linalg.norm(p2 - p1, axis=1), np.sqrt(3), atol=1e-12)
    assert s[0] == pytest.approx(np.pi / 3) and s[-1] == pytest.approx(np.pi)
    assert t[0] == pytest.approx(0.0) and t[-1] == pytest.approx(2 * np.pi / 3)


def test_oloid_mesh_is_valid_and_developable():
    m = oloid.oloid(3)
    assert m.closed and m.genus == 0 and m.n_faces > 1000
    dev = oloid.developability(m, margin=2.0)
    # measured at level 3: area -0.5 %, interior mean |defect| 5.9e-4 (max 0.011) over
    # 349 vertices against 4π / n_vertices = 0.0207 for a sphere of this resolution
    assert abs(dev["area_relative_error"]) < 0.01
    assert dev["interior_mean_abs_defect"] < 0.1 * 4 * np.pi / m.n_vertices
    assert abs(dev["total_defect"] - 4 * np.pi) < 1e-9  # Gauss–Bonnet, round-off
    assert abs(dev["crease_total_defect"] / (4 * np.pi) - 1) < 0.02  # measured 0.11 %


def test_ruled_mesh_is_exactly_developable_and_the_development_isometric():
    m = oloid.ruled_mesh(40, 30)
    d = oloid.developability(m)
    assert d["interior_max_abs_defect"] < 1e-6  # measured 1.6e-7
    uv, patch = oloid.develop(m.vertices)
    e = m.edges
    same = patch[e[:, 0]] == patch[e[:, 1]]
    err = np.abs(np.linalg.norm(uv[e[:, 0]] - uv[e[:, 1]], axis=1) / m.edge_lengths - 1)
    assert err[same].max() < 5e-4  # measured 1.1e-4 (grid of 4001 rulings)


def test_crease_distance_and_ruling_field():
    pts = np.array([[-1.5, 0, 0], [0, np.sqrt(0.75), 0], [1.5, 0, 0], [0, 0, np.sqrt(0.75)]])
    assert np.all(oloid.crease_distance(pts) < 1e-12)
    m = oloid.oloid(2)
    R = oloid.ruling_field(m)
    m.check_face_field(R)
    assert np.allclose(np.linalg.norm(R, axis=1), 1.0)


@pytest.fixture(scope="module")
def oloid_basis():
    """The level-3 Oloid (1,210 faces), N_D = 60, N_f = 100 (0.5 s)."""
    mesh = oloid.oloid(3)
    return covder.VectorBasis(mesh, 60, scalar=covder.ScalarBasis(mesh, 100))


def test_constant_norm_iteration_flattens_the_norm_deterministically(oloid_basis):
    mesh = oloid_basis.mesh
    E = design.energy_matrices(oloid_basis)
    plain = design.as_gradient_fields(oloid_basis, 1, smoothness=1e-2, energies=E)[0][0]
    r = design.constant_norm_fields(oloid_basis, smoothness=1e-2, norm_weight=1.0, energies=E)
    again = design.constant_norm_fields(oloid_basis, smoothness=1e-2, norm_weight=1.0,
                                        energies=E)
    np.testing.assert_array_equal(r.field, again.field)
    assert r.converged and r.iterations == again.iterations  # measured 203 iterations
    assert r.objective.size == r.iterations + 1
    # block coordinate descent: the objective never increases (measured: monotone)
    assert np.all(np.diff(r.objective) <= 1e-12 * r.objective[0])
    assert _l2(mesh, r.field) == pytest.approx(1.0)
    # norm spread std/mean |V|: measured 0.51 (plain) -> 0.16
    assert r.norm_deviation == pytest.approx(design.norm_deviation(mesh, r.field))
    assert r.norm_deviation < 0.5 * design.norm_deviation(mesh, plain)
    # a larger weight flattens the norm further (measured 0.16 -> 0.14 at mu = 3)
    assert design.constant_norm_fields(oloid_basis, norm_weight=3.0,
                                       energies=E).norm_deviation < r.norm_deviation
    with pytest.raises(ValueError, match="norm_weight"):
        design.constant_norm_fields(oloid_basis, norm_weight=0.0, energies=E)
    with pytest.raises(ValueError, match="start"):
        design.constant_norm_fields(oloid_basis, start=np.zeros(oloid_basis.size), energies=E)


def test_constant_norm_flow_lines_on_the_oloid_are_straighter(oloid_basis, tmp_path):
    from covder.plots import design as design_plots

    mesh = oloid_basis.mesh
    table, arrays = design_exp.oloid_experiment(mesh, oloid_basis, smoothness=(1e-2,),
                                            norm_weights=(1.0,), n_seeds=100)
    k = table.set_index("field").window_curvature
    # measured at level 3 (N_D 60, N_f 100, 100 seeds): plain 0.184, constant norm 0.118
    # (the rulings' floor is 0.185 at this coarse level; 0.081 at level 4)
    assert k["constant_norm_1"] < 0.8 * k["as_gradient_0.01"]
    row = table.set_index("field").loc["constant_norm_1"]
    assert row.converged and row.norm_weight == 1.0 and row.iterations > 1
    assert table.set_index("field").floor_ratio["ruling"] == 1.0
    out = tmp_path / "fig09.png"
    design_plots.fig09_oloid(table, arrays, out, field="as_gradient_0.01",
                             constant_norm="constant_norm_1", dpi=40)
    assert out.stat().st_size > 1000


def test_design_shapes_come_from_the_registry():
    m = covder.shapes.make("spheroid", 1)
    assert np.allclose(np.ptp(m.vertices, axis=0), [2, 2, 1.4], atol=1e-6)
    with pytest.raises(ValueError, match="unknown shape 'teapot'"):
        covder.shapes.make("teapot", 1)


# =========================================================================== slow
@pytest.mark.slow
def test_smoothest_energy_at_level_5_is_within_0_002_of_one():
    mesh = shapes.icosphere(5)
    basis = covder.VectorBasis(mesh, 16, scalar=covder.ScalarBasis(mesh, 100))
    w = design.smoothest_fields(basis, 6)[1]
    # measured 0.99972 (x3) and 1.00023 (x3) at 20,480 faces (the paper: 0.9515,
    # Knöppel et al.: 1.0017)
    assert np.all(np.abs(w - 1.0) < 0.002)
    assert np.all(np.abs(w - 1.0) < 5e-4)


def test_face_weights_scale_the_energies(sphere_basis, sphere_energies):
    mesh = sphere_basis.mesh
    E2 = design.energy_matrices(sphere_basis, weights=np.full(mesh.n_faces, 2.0))
    np.testing.assert_allclose(E2.dirichlet, 2 * sphere_energies.dirichlet, rtol=1e-12,
                               atol=1e-12)
    np.testing.assert_array_equal(E2.represented, sphere_energies.represented)
    with pytest.raises(ValueError, match="non-negative"):
        design.energy_matrices(sphere_basis, weights=np.full(mesh.n_faces, -1.0))


def test_sphere_experiment_table_and_figure(icosphere, tmp_path):
    from covder.plots import design as design_plots

    mesh = icosphere(2)
    sb = covder.ScalarBasis(mesh, 60)
    basis = covder.VectorBasis(mesh, 16, scalar=sb.truncated(40))
    row, sweep, arrays = design_exp.sphere_dirichlet_experiment(
        mesh, basis, 2, operator_fields=16, n_scalars=(40, 60), scalar=sb)
    for col in ("level", "faces", "paper", "paper_knoppel", "analytic", "ours",
                "potpourri3d", "lagrange", "ours_operator"):
        assert col in row
    assert row.paper.iloc[0] == 0.9515 and row.paper_knoppel.iloc[0] == 1.0017
    # level 2 (320 faces): measured ours 0.9812, both peers 0.9977 in our energy
    assert abs(row.ours.iloc[0] - 1) < 0.03
    assert abs(row.potpourri3d.iloc[0] - 1) < 0.01 and abs(row.lagrange.iloc[0] - 1) < 0.01
    assert list(sweep.n_scalar) == [40, 60]
    out = tmp_path / "fig12.png"
    design_plots.fig12_sphere(row, arrays, out, dpi=40)
    assert out.stat().st_size > 1000


def test_a_degenerate_eigenspace_comes_back_in_a_canonical_basis():
    """The icosphere's smoothest fields form exact triples (icosahedral symmetry, with
    N_f = 64 and k = 30 whole clusters): eigh may return any rotation of them, so
    without a canonical basis a 1e-13 change of the energy turned the first field by
    O(1) (1.27 measured at level 2); with it the field moves by round-off (1.6e-11
    measured). Cutting through the triple (count 1, 2) gives the leading fields of
    the whole triple's basis."""
    mesh = shapes.icosphere(2)
    basis = covder.VectorBasis(mesh, 30, n_scalar=64)
    E = energies.energy_matrices(basis)
    w = sla.eigvalsh(E.dirichlet)
    assert w[2] - w[0] < 1e-10 * w[0] and w[3] - w[2] > 1e-3  # a triple, then a gap
    rng = np.random.default_rng(3)
    N = rng.normal(size=E.dirichlet.shape)
    N = (N + N.T) * (1e-13 * np.linalg.norm(E.dirichlet) / np.linalg.norm(N + N.T))
    E2 = energies.EnergyMatrices(**{**vars(E), "dirichlet": E.dirichlet + N})
    F3, w3 = design.smoothest_fields(basis, 3, energies=E)
    F1, _ = design.smoothest_fields(basis, 1, energies=E2)
    assert np.abs(F1[0] - F3[0]).max() < 1e-8 * np.abs(F3[0]).max()
    F2, _ = design.smoothest_fields(basis, 2, energies=E)
    assert np.abs(F2 - F3[:2]).max() < 1e-10  # eigh on 10 and 11 pairs: round-off apart
    # still eigenvectors of the energy, orthonormal
    A = np.stack([basis.coefficients(f) for f in F3], axis=1)
    assert np.allclose(A.T @ A, np.eye(3), atol=1e-10)
    assert np.abs(E.dirichlet @ A - A * w3).max() < 1e-10 * w3.max()
