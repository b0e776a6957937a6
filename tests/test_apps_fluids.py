"""covder.fluids on a tiny model, module by module: what simulate counts and reports, the
diagnostics against their definitions and analytic values, the initial states' edge
cases (issue 23: each module's own tests catch its mutants).

The model is VectorBasis(icosphere(1), 8) with 16 scalar functions (groups ℓ ≤ 3; 80
faces): built in 0.7 s, every simulation below runs in milliseconds.
"""

from __future__ import annotations

import functools
import logging
from types import SimpleNamespace

import numpy as np
import pytest

import covder
from covder.apps import fluids
from covder.apps.fluids import integrate


@functools.cache
def _tiny_model() -> fluids.FluidModel:
    basis = covder.VectorBasis(covder.shapes.icosphere(1), 8, n_scalar=16)
    return fluids.FluidModel.build(basis)


@pytest.fixture(scope="module")
def tiny():
    return _tiny_model()


def _start(model, scale=3.0):
    """A degree-2 periodic state scaled to a non-unit norm (|a0|² = 9 · 10.26)."""
    a0, _ = fluids.periodic_initial_state(model, 2, 0.5)
    return scale * a0


# --------------------------------------------------------------------------- integrate
def test_exponential_steps_evaluations_and_progress_times(tiny, monkeypatch):
    monkeypatch.setattr(integrate, "PROGRESS_EVERY", 0.0)  # report every step
    seen = []
    a0 = _start(tiny)
    sim = fluids.simulate(tiny, a0, 1.0, 3, "exponential", n_steps=4, iterations=2,
                          progress=lambda t, e: seen.append((t, e)))
    # 2 frames x 2 steps of h = 1/4, each one exponential and 2 midpoint sweeps
    assert sim.n_steps == 4 and sim.info["step"] == 0.25 and sim.info["iterations"] == 2
    assert sim.nfev == 4 * (1 + 2)
    # one report after each step at its end time, then the final one at t_end
    np.testing.assert_allclose([t for t, _ in seen], [0.25, 0.5, 0.75, 1.0, 1.0], atol=1e-15)
    # the energy reported is |b|² (a rotation-dominated flow: conserved to 1e-4 here)
    np.testing.assert_allclose([e for _, e in seen], a0 @ a0, rtol=1e-3)
    sim0 = fluids.simulate(tiny, a0, 1.0, 3, "exponential", n_steps=4, iterations=0)
    assert sim0.nfev == 4


def test_steps_per_frame_from_the_time_step(tiny):
    a0 = _start(tiny)
    # at most time_step per step, at least 4 per frame
    assert fluids.simulate(tiny, a0, 1.0, 3, "exponential-skew", time_step=0.1).n_steps == 10
    assert fluids.simulate(tiny, a0, 1.0, 3, "exponential-skew", time_step=0.5).n_steps == 8
    assert fluids.simulate(tiny, a0, 0.2, 2, "exponential-skew").n_steps == 20  # 0.01 default
    for bad in (0.0, -0.1):
        with pytest.raises(ValueError, match="time_step must be positive"):
            fluids.simulate(tiny, a0, 1.0, 3, "exponential", time_step=bad)


@pytest.mark.parametrize("method, per_step", [("RK45", 6), ("DOP853", 12)])
def test_ivp_steps_are_estimated_from_the_evaluations(tiny, method, per_step):
    sim = fluids.simulate(tiny, _start(tiny), 1.0, 3, method, keep_vorticity=False)
    # Dormand-Prince with FSAL: per_step evaluations a step
    assert sim.n_steps == round(sim.nfev / per_step) and sim.n_steps >= 2
    assert sim.info == {"method": method, "rtol": 1e-6, "atol": 1e-9, "max_step": np.inf}


def test_diagnostics_follow_their_definitions(tiny):
    a0 = _start(tiny)
    sim = fluids.simulate(tiny, a0, 1.0, 3, "exponential-skew", n_steps=4)
    d = sim.diagnostics
    mesh = tiny.basis.mesh
    A = sim.coefficients
    # a state of the divergence-free subspace: |Qᵀa| / |a| = 1 for a state of norm 3|a0|
    np.testing.assert_allclose(d["divergence_free"], 1.0, atol=1e-13)
    np.testing.assert_allclose(d["energy"], np.sum(A**2, axis=1), rtol=1e-13)
    np.testing.assert_allclose(d["energy_ratio"], d["energy"] / d["energy"][0], rtol=1e-13)
    l1 = [mesh.face_areas @ np.linalg.norm(tiny.velocity(a), axis=1) for a in A]
    np.testing.assert_allclose(d["norm_ratio"], np.array(l1) / l1[0], rtol=1e-13)
    W = tiny.vorticity_coefficients(A)
    np.testing.assert_allclose(d["enstrophy"], np.sum(W**2, axis=1), rtol=1e-13)
    w = np.array([tiny.vorticity(a) for a in A])
    np.testing.assert_allclose(d["vorticity_min"], w.min(axis=1), atol=1e-12)
    np.testing.assert_allclose(d["vorticity_max"], w.max(axis=1), atol=1e-12)
    np.testing.assert_allclose(sim.vorticity, w, rtol=1e-6, atol=1e-6)  # float32
    np.testing.assert_allclose(d["time"], [0.0, 0.5, 1.0])
    # the fraction of a state outside the subspace: a gradient-like part lowers it
    Q = tiny.subspace
    out = np.linalg.svd(Q, full_matrices=True)[0][:, Q.shape[1]:]
    b0 = Q @ (Q.T @ a0)
    A2 = np.stack([b0, b0 + 2.0 * np.linalg.norm(b0) * out[:, 0]])
    diag, vort = integrate._diagnostics(tiny, np.array([0.0, 1.0]), A2, keep=False)
    assert vort is None
    np.testing.assert_allclose(diag["divergence_free"], [1.0, 1 / np.sqrt(5.0)], rtol=1e-12)


# --------------------------------------------------------------------------- diagnostics
def test_eigenvalue_groups_do_not_depend_on_the_unit_of_length(tiny):
    sb = tiny.scalar  # ℓ = 0, 1, 2 and ℓ = 3 split 4 + 3 by the coarse mesh (80 faces)
    # a sphere of radius 30 has eigenvalues / 900: below 1, where the tolerance's floor
    # 1e-12 must not take over
    big = SimpleNamespace(eigenvalues=sb.eigenvalues / 900.0, size=sb.size)
    for ell in range(3):
        assert fluids.eigenvalue_group(big, ell).tolist() == list(range(ell**2, (ell + 1)**2))
        np.testing.assert_array_equal(fluids.eigenvalue_group(sb, ell),
                                      fluids.eigenvalue_group(big, ell))
    assert fluids.eigenvalue_group(big, 3).tolist() == [9, 10, 11, 12]
    for basis in (sb, big):  # the last cluster may be cut by the truncation: refused
        with pytest.raises(ValueError, match="not complete"):
            fluids.eigenvalue_group(basis, 4)


def test_eigenvalue_group_bounds(tiny):
    sb = tiny.scalar
    with pytest.raises(ValueError, match="not complete"):
        fluids.eigenvalue_group(sb, -1)
    with pytest.raises(ValueError, match="not complete"):
        fluids.eigenvalue_group(sb, 5)
    # three functions: the constant and part of ℓ = 1; that group is the last, so it
    # cannot be known complete, but the constant alone is
    few = SimpleNamespace(eigenvalues=sb.eigenvalues[:3], size=3)
    with pytest.raises(ValueError, match="0 complete groups|1 complete groups"):
        fluids.eigenvalue_group(few, 1)
    assert fluids.eigenvalue_group(few, 0).tolist() == [0]
    one = SimpleNamespace(eigenvalues=sb.eigenvalues[:1], size=1)
    assert fluids.eigenvalue_group(one, 0).tolist() == [0]


def test_vorticity_histogram_distance_of_a_shift(tiny):
    mesh = tiny.basis.mesh
    a = mesh.face_areas
    first = mesh.barycenters[:, 2] ** 3 + 0.2  # skewed, so odd moments are not zero
    mu = a @ first / a.sum()
    spread = np.sqrt(a @ (first - mu) ** 2 / a.sum())
    # W1 of a distribution and its shift by c is |c|
    d, rel = fluids.vorticity_histogram_distance(mesh, first, first + 0.3)
    assert d == pytest.approx(0.3, rel=1e-12)
    assert rel == pytest.approx(0.3 / spread, rel=1e-12)
    d, rel = fluids.vorticity_histogram_distance(mesh, np.zeros(mesh.n_faces),
                                                 np.zeros(mesh.n_faces))
    assert d == 0.0 and np.isnan(rel)  # no spread: the relative distance is undefined


def test_steady_state_residual_of_a_rotation_is_small_and_of_a_mix_not(tiny):
    P = fluids.CurlProjection(tiny.scalar)
    mesh = tiny.basis.mesh
    U = fluids.killing_field(mesh, (0.0, 0.6, 0.8))
    assert fluids.steady_state_residual(P, U) < 0.05
    V = U + 0.5 * fluids.harmonic_stream_field(mesh, 2)  # ℓ = 1 + ℓ = 2: not steady
    assert fluids.steady_state_residual(P, V) > 0.1
    assert fluids.steady_state_residual(P, 3.0 * V) == pytest.approx(
        3.0 * fluids.steady_state_residual(P, V), rel=1e-12)  # quadratic over linear


def test_mean_norm_and_viscous_rates():
    mesh = covder.shapes.icosphere(1)
    U = np.zeros((mesh.n_faces, 3))
    U[:, 0] = 2.0
    U[::2, 0] = 0.0
    even = mesh.face_areas[::2].sum()
    assert fluids.mean_norm(mesh, U) == pytest.approx(2.0 * (1 - even / mesh.total_area))
    assert [fluids.viscous_rate_coefficient(ell) for ell in (1, 2, 3)] == [0.0, 4.0, 10.0]
    with pytest.raises(ValueError, match="degree"):
        fluids.viscous_rate_coefficient(0)


# --------------------------------------------------------------------------- states
def test_periodic_state_without_perturbation_is_the_rotation(tiny):
    axis = (0.0, 0.6, 0.8)
    a0, info = fluids.periodic_initial_state(tiny, 2, 0.0, axis=axis, omega=2.0)
    aK = tiny.basis.coefficients(fluids.killing_field(tiny.basis.mesh, axis, 2.0))
    np.testing.assert_array_equal(a0, aK)
    assert info["rotation_rate"] == pytest.approx(2.0 * (1 - 2 / 6))
    assert info["period"] == pytest.approx(2 * np.pi / info["rotation_rate"])
    np.testing.assert_allclose(info["axis"], axis)
    # the perturbation's L² norm is amplitude × the rotation's (Ψ orthonormal)
    a1, _ = fluids.periodic_initial_state(tiny, 3, 0.25, axis=axis, omega=2.0, seed=5)
    assert np.linalg.norm(a1 - aK) == pytest.approx(0.25 * np.linalg.norm(aK), rel=1e-12)
    with pytest.raises(ValueError, match="amplitude"):
        fluids.periodic_initial_state(tiny, 2, -0.1)


def test_periodic_state_of_degree_one_is_a_steady_rotation(tiny):
    # ℓ = 1 perturbs a rotation by rotations: the vorticity does not turn (rate 0), so
    # the period is infinite, not a division by zero
    a0, info = fluids.periodic_initial_state(tiny, 1, 0.5)
    assert info["rotation_rate"] == 0.0 and info["period"] == np.inf
    with pytest.raises(ValueError, match="degree"):
        fluids.periodic_initial_state(tiny, 0, 0.5)


def test_sphere_rotation_about_a_diagonal_axis_and_the_misfit(icosphere):
    from covder.shapes import analytic as an

    mesh = icosphere(2)
    x = an.face_points(mesh, an.UNIT_SPHERE)
    f = x[:, 0] + 0.5 * x[:, 1] * x[:, 2]
    for axis in ((1.0, 1.0, 0.0), (1.0, 0.0, 0.0), (0.0, 0.0, 1.0)):
        w = np.asarray(axis) / np.linalg.norm(axis)
        rot = fluids.SphereRotation(mesh, f, axis, degree=2)
        assert rot.fit_residual < 1e-12
        th = 0.9  # f(R_{-θ} x) by Rodrigues' formula
        y = (x * np.cos(-th) + np.cross(w, x) * np.sin(-th)
             + np.outer(x @ w, w) * (1 - np.cos(-th)))
        g = y[:, 0] + 0.5 * y[:, 1] * y[:, 2]
        np.testing.assert_allclose(rot.rotated(th), g, atol=1e-12)
    # a target the rotations cannot reach: the misfit is the relative L² distance to the
    # best rotation, not just the location of its minimum
    rng = np.random.default_rng(0)
    g = rot.rotated(0.5) + 0.3 * rng.normal(size=mesh.n_faces)
    theta, misfit = rot.best_angle(g)
    assert misfit == pytest.approx(rot.relative_misfit(g - rot.rotated(theta), g), rel=1e-9)
    assert 0.05 < misfit < 0.9


def test_tangent_frame_normal(icosphere):
    mesh = icosphere(2)
    f, e1, e2, n = fluids.tangent_frame(mesh, (0.0, 0.0, 1.0), (1.0, 0.0, 0.3))
    np.testing.assert_array_equal(n, mesh.face_normals[f])  # the default: the face normal
    np.testing.assert_allclose(np.cross(n, e1), e2)
    assert e1[0] > 0.9
    # a mean normal over a radius: unit, nearer the sphere's radial direction
    _, _, _, nm = fluids.tangent_frame(mesh, (0.0, 0.0, 1.0), (1, 0, 0), normal_radius=0.5)
    r = mesh.barycenters[f] / np.linalg.norm(mesh.barycenters[f])
    assert np.linalg.norm(nm) == pytest.approx(1.0) and nm @ r > 0.999
    assert not np.allclose(nm, n)
    with pytest.raises(ValueError, match="normal to the surface"):
        fluids.tangent_frame(mesh, (0.0, 0.0, 1.0), n)
    # only the direction of `direction` counts, however short it is
    tiny_dir = fluids.tangent_frame(mesh, (0.0, 0.0, 1.0), 1e-12 * np.array([1.0, 0.0, 0.3]))
    np.testing.assert_allclose(tiny_dir[1], e1, atol=1e-12)


def test_point_vortex_state_inputs(tiny):
    with pytest.raises(ValueError, match="matching"):
        fluids.point_vortex_state(tiny, [0, 1], [1.0])
    with pytest.raises(ValueError, match="smoothing"):
        fluids.point_vortex_state(tiny, [0], [1.0], smoothing=-1.0)
    mesh = tiny.basis.mesh
    with pytest.raises(ValueError, match="same faces"):
        fluids.place_vortices(mesh, (0, 0, 1), (1, 0, 0), [[0.0, 0.0], [0.01, 0.0]])
    with pytest.raises(ValueError, match=r"\(n, 2\)"):
        fluids.place_vortices(mesh, (0, 0, 1), (1, 0, 0), [[0.0, 0.0, 0.0]])
    # the heat kernel damps the high modes: smoothing lowers the enstrophy
    sharp = fluids.point_vortex_state(tiny, [0], [1.0])
    smooth = fluids.point_vortex_state(tiny, [0], [1.0], smoothing=0.1)
    ws, wm = tiny.vorticity_coefficients(sharp), tiny.vorticity_coefficients(smooth)
    assert abs(ws[0]) < 1e-12 and np.sum(wm**2) < np.sum(ws**2)
    lam = tiny.stream_basis.eigenvalues
    np.testing.assert_allclose(wm[1:], ws[1:] * np.exp(-0.1 * lam[1:]), atol=1e-12)


def test_viscous_form_log_names_the_subspace_size(tiny, caplog):
    with caplog.at_level(logging.INFO, logger="covder.apps.fluids"):
        K = tiny.viscous_subspace_matrix()
    r = tiny.subspace.shape[1]
    assert K.shape == (r, r)
    assert any(f"{r}-dimensional" in rec.getMessage() for rec in caplog.records)


# --------------------------------------------------------------------------- model, projection
def test_model_and_projection_inputs(tiny):
    basis, sb = tiny.basis, tiny.scalar
    with pytest.raises(ValueError, match="threshold"):
        fluids.FluidModel.build(basis, threshold=1.0)
    with pytest.raises(ValueError, match="at least 2 scalar"):
        fluids.FluidModel.build(basis, 1)
    other = covder.ScalarBasis(covder.shapes.icosphere(0), 6)
    with pytest.raises(ValueError, match="faces"):
        fluids.FluidModel.build(basis, other)
    with pytest.raises(ValueError, match="viscous_scalar"):
        fluids.FluidModel.build(basis, viscous_scalar=other)
    with pytest.raises(ValueError, match="model's scalar basis"):
        fluids.FluidModel.build(basis, 12, projection=fluids.CurlProjection(sb))
    with pytest.raises(ValueError, match="P1 bases"):
        fluids.CurlProjection(sb, stream=sb.truncated(8))
    with pytest.raises(ValueError, match="rotated_gradients must have shape"):
        fluids.CurlProjection(sb, rotated_gradients=np.zeros((sb.size, 3, 3)))
    # the integer form truncates the vector basis's own scalar basis
    m12 = fluids.FluidModel.build(basis, 12)
    assert m12.n_scalar == 12 and m12.scalar.size == 12


def test_removed_names_say_what_replaces_them():
    with pytest.raises(AttributeError, match="was removed: the Euler right-hand side"):
        fluids.euler_rhs  # noqa: B018
    with pytest.raises(AttributeError, match="has no attribute 'nothing'"):
        fluids.nothing  # noqa: B018


def test_cores_of_a_sign_without_extremum_stay_put(tiny):
    mesh = tiny.basis.mesh
    w = np.maximum(mesh.barycenters[:, 2], 0.0)  # one positive maximum, no negative one
    start = [int(np.argmax(w)), int(np.argmin(mesh.barycenters[:, 2]))]
    pos, peak, cores = fluids.track_cores(mesh, np.stack([w, w]), start, [1, -1], 0.5)
    assert cores.tolist() == [1, 1]  # only the positive core is seen
    np.testing.assert_allclose(pos[:, 1], mesh.barycenters[start[1]][None].repeat(2, 0))
    assert np.all(peak[:, 1] == 0.0)


def test_model_linear_pieces_and_the_reduced_generator(tiny):
    Q = tiny.subspace
    r = Q.shape[1]
    # the basis projection -M S Mᵀ (+ H Hᵀ) has the eigenvalues kept, in descending order,
    # and the subspace is its eigenvectors above the threshold
    P = tiny.projection
    w = tiny.projection_eigenvalues
    assert np.all(np.diff(w) <= 1e-12) and np.sum(w > tiny.threshold) == r
    np.testing.assert_allclose(P @ Q, Q * w[:r], atol=1e-12)
    np.testing.assert_allclose(tiny.projector, Q @ Q.T, atol=1e-15)
    np.testing.assert_allclose(Q.T @ Q, np.eye(r), atol=1e-13)
    assert tiny.size == 8 and tiny.n_scalar == 16
    # the directional tensor is the reduced U·∇ of the scalar basis, U = Ψ a
    from covder.reduced.operators import reduced_directional_matrix

    a = np.random.default_rng(4).normal(size=tiny.size)
    np.testing.assert_allclose(tiny.directional_matrix(a),
                               reduced_directional_matrix(tiny.scalar, tiny.velocity(a)),
                               atol=1e-12)
    # on the subspace db/dt = -G(b) b, G the reduced generator; its skew part is skew
    R = tiny.reduced()
    b = np.random.default_rng(5).normal(size=r)
    np.testing.assert_allclose(-R.generator(b, False) @ b, Q.T @ tiny.rhs(Q @ b), atol=1e-12)
    G, Gs = R.generator(b, False), R.generator(b, True)
    np.testing.assert_allclose(Gs, 0.5 * (G - G.T), atol=1e-15)
    np.testing.assert_allclose(Q.T @ tiny.curl_advection(Q @ b) @ Q, G, atol=1e-12)
    # the viscous form lifted back: Q K Qᵀ
    np.testing.assert_allclose(tiny.viscous_matrix(),
                               Q @ tiny.viscous_subspace_matrix() @ Q.T, atol=1e-13)


def test_vorticity_of_a_rotation_in_the_model(tiny):
    # U = Ω axis × x has vorticity 2Ω ⟨axis, x⟩ (and no divergent part)
    mesh = tiny.basis.mesh
    axis = np.array([0.0, 0.6, 0.8])
    a = tiny.basis.coefficients(fluids.killing_field(mesh, axis, 1.5))
    w = tiny.vorticity(a)
    from covder.shapes import analytic as an

    x = an.face_points(mesh, an.UNIT_SPHERE)
    exact = 3.0 * x @ axis
    err = np.sqrt(mesh.face_areas @ (w - exact) ** 2 / (mesh.face_areas @ exact**2))
    assert err < 0.08  # measured 0.043 on 80 faces
    np.testing.assert_allclose(tiny.vorticity_coefficients(a), a @ -tiny.stream_fields)
    # a rotation lies in the divergence-free subspace: measured 5.7e-16
    np.testing.assert_allclose(tiny.projector @ a, a, atol=1e-12 * np.linalg.norm(a))
    np.testing.assert_array_equal(tiny.velocity(a), tiny.basis.field(a))


def test_best_angle_just_below_zero_wraps_into_the_turn(icosphere):
    mesh = icosphere(2)
    rot = fluids.SphereRotation(mesh, mesh.barycenters[:, 0] + 0.3 * mesh.barycenters[:, 1] ** 2,
                                (0.0, 0.0, 1.0), degree=3)
    # the best angle is -1e-3: returned as 2π - 1e-3, in [0, 2π)
    theta, misfit = rot.best_angle(rot.rotated(-1e-3))
    assert 0.0 <= theta < 2 * np.pi
    assert theta == pytest.approx(2 * np.pi - 1e-3, abs=1e-6) and misfit < 1e-6


def test_harmonic_fields_in_the_torus_projection():
    # genus 1: the basis projection -M S Mᵀ + H Hᵀ keeps the two harmonic fields, so it
    # has as many eigenvalues near 1 as the subspace has columns (10 co-exact + 2)
    m = fluids.FluidModel.build(covder.VectorBasis(covder.shapes.torus(0), 24, n_scalar=40))
    r = m.subspace.shape[1]
    assert m.harmonic.shape == (24, 2) and r == 12
    w = np.linalg.eigvalsh(m.projection)
    assert np.sum(w > 0.5) == r and np.abs(w[-r:] - 1).max() < 0.03
    # a projector up to the curl part the reduced Poisson solve leaves in the harmonic
    # fields: measured 0.025 on 256 faces
    np.testing.assert_allclose(m.projection, m.projector, atol=0.03)
    np.testing.assert_allclose(m.projection @ m.harmonic, m.harmonic, atol=0.03)


def test_open_surface_model_streams_in_the_dirichlet_basis():
    # with walls the stream functions vanish on the boundary: a Dirichlet basis of its own
    vb = covder.VectorBasis(covder.shapes.hemisphere(2), 8, n_scalar=16)
    m = fluids.FluidModel.build(vb)
    assert m.scalar.boundary == "neumann" and m.stream_basis.boundary == "dirichlet"
    assert m.stream_basis is m.stream and m.stream_basis is not m.scalar
    a = np.random.default_rng(0).normal(size=m.size)
    np.testing.assert_allclose(m.vorticity(a),
                               m.stream.function(m.vorticity_coefficients(a)), atol=1e-14)
    closed = _tiny_model()
    assert closed.stream_basis is closed.scalar  # closed: the scalar basis itself


def test_the_last_progress_report_is_at_t_end_whatever_the_interval(tiny):
    # PROGRESS_EVERY (10 wall s) is longer than the run: only the forced final report
    seen = []
    fluids.simulate(tiny, _start(tiny), 0.5, 3, "exponential", n_steps=4,
                    progress=lambda t, e: seen.append(t))
    assert seen == [0.5]


@pytest.mark.parametrize("method", ["RK45", "DOP853"])
def test_the_step_estimate_counts_solve_ivps_accepted_steps(tiny, method):
    from scipy.integrate import solve_ivp

    # solve_ivp without t_eval returns every accepted step: the estimate from the
    # evaluations alone must give their number (no step rejected on this smooth flow)
    sol = solve_ivp(lambda t, a: tiny.rhs(a), (0.0, 5.0), _start(tiny), method=method,
                    rtol=1e-11, atol=1e-13)
    assert sol.success and len(sol.t) - 1 >= 4
    assert integrate._accepted_steps(method, sol.nfev) == len(sol.t) - 1


def test_a_rotation_about_the_y_axis_is_fitted(icosphere):
    # the frame's helper vector must not be parallel to the axis (x for this axis)
    mesh = icosphere(2)
    for axis in ((0.0, 1.0, 0.0), (1.0, 0.0, 0.0)):
        R = fluids.SphereRotation(mesh, mesh.barycenters[:, 2], axis, degree=3)
        assert np.isfinite(R.fit_residual) and R.fit_residual < 0.05
