"""covder.fluids: the Euler equations on surfaces (Section 5.3) — sign conventions, the
divergence-free projection, steady states, the reduced model against the mesh-level
right-hand side, time integration, the experiments; covder.fluid_plots: figures and
GIFs.

Everything here runs on icosphere level 3 (1,280 faces) with at most 60 vector
fields, or on small tori. Every tolerance is a measured value with a margin; the
measurement is in the comment next to it.
"""

from __future__ import annotations

import functools
import logging
import os

import numpy as np
import pandas as pd
import pytest

import covder
from covder.apps import fluids
from covder.core.dec import barycentric_gradients
from covder.experiments import fluids as fluids_exp
from covder.shapes import analytic as an

#: the rotated gradients compared: the Hodge bases' (whitney), the P1 bases' (p1) and the
#: paper's J∇̃φ on a Hodge basis (face_gradient, an ablation)
CURL_VARIANTS = ("whitney", "p1", "face_gradient")


@functools.cache
def _model(curl: str = "whitney", n_scalar: int = 36, harmonic: bool = True):
    # the conftest basis: VectorBasis(icosphere(3), 60) with ScalarBasis(icosphere(3), 100)
    from conftest import _icosphere, _scalar_basis

    if curl == "p1":  # the P1 curl belongs to P1 bases
        sb = covder.ScalarBasis(_icosphere(3), 100, construction="p1")
        vb = covder.VectorBasis(_icosphere(3), 60, scalar=sb, construction="p1")
    else:
        vb = covder.VectorBasis(_icosphere(3), 60, scalar=_scalar_basis(3, 100))
    sb = vb.scalar.truncated(n_scalar)
    return fluids.FluidModel.build(vb, sb, harmonic=harmonic,
                                   projection=fluids_exp.curl_projection_variant(sb, curl))


def _mesh_rhs(P, U):
    """The Euler right-hand side -P_curl(∇̃_U U) on the mesh (eq. 13)."""
    return -P.project(covder.covariant_derivative(P.mesh, U, U, P.scalar))


@pytest.fixture(scope="module")
def model():
    """FluidModel on VectorBasis(icosphere(3), 60), N_f = 36 (groups ℓ ≤ 5), whitney."""
    return _model()


@pytest.fixture(scope="module")
def p1_scalar_basis(icosphere):
    """The P1 scalar basis of icosphere(3) (the "p1" curl needs one)."""
    return covder.ScalarBasis(icosphere(3), 100, construction="p1")


@pytest.fixture(scope="module")
def projection(sphere_scalar_basis, p1_scalar_basis):
    return {c: fluids_exp.curl_projection_variant(
        (p1_scalar_basis if c == "p1" else sphere_scalar_basis(3, 100)).truncated(36), c)
        for c in CURL_VARIANTS}


def _l2(mesh, X):
    return float(np.sqrt(np.sum(mesh.face_areas[:, None] * np.asarray(X) ** 2)))


def _pl_gradient(mesh, phi):
    """Gradient of the piecewise-linear vertex function phi: (F, 3)."""
    return np.einsum("fk,fkc->fc", phi[mesh.faces], barycentric_gradients(mesh))


def test_p1_curl_factored_products_equal_the_dense_sums(icosphere, projection):
    # the P1 curl keeps Z = (J∇λ) V factored; its stiffness and component products must
    # be the face sums of the dense Z (to round-off), and Z must be n × ∇φ
    P = projection["p1"]
    m, Z = icosphere(3), P.rotated_gradients
    a = m.face_areas
    g = _pl_gradient(m, P.scalar.vertex_functions[:, 5])
    assert np.allclose(Z[5], np.cross(m.face_normals, g), atol=1e-13)
    assert np.all(Z[0] == 0.0)
    dense = np.einsum("afc,bfc,f->ab", Z, Z, a)
    assert np.max(np.abs(P.stiffness - dense)) < 1e-12 * np.max(np.abs(dense))
    W = np.random.default_rng(3).standard_normal((7, m.n_faces))
    for c in range(3):
        ref = W @ Z[:, :, c].T
        assert np.max(np.abs(P.component_products(W, c) - ref)) < 1e-12 * np.max(np.abs(ref))


# --------------------------------------------------------------------------- conventions
@pytest.mark.parametrize("curl", CURL_VARIANTS)
def test_vorticity_of_a_rotation_is_twice_its_angular_speed(icosphere, projection, curl):
    # counter-clockwise rotation Ω e_z × x of the unit sphere: ω = 2 Ω z
    m = icosphere(3)
    omega = 1.5
    w = projection[curl].vorticity(fluids.killing_field(m, (0, 0, 1), omega))
    z = an.face_points(m, an.UNIT_SPHERE)[:, 2]
    slope, offset = np.polyfit(z, w, 1)
    assert slope / omega == pytest.approx(2.0, rel=5e-3)  # measured 2.0047 / 2.0037
    assert abs(offset) < 1e-12
    # J = n × : the rotation is J∇ of -Ω z, i.e. J turns ∇z to the clockwise tangent
    g = an.sample_face_field(m, an.UNIT_SPHERE, an.linear_gradient_field((0, 0, 1)))
    np.testing.assert_allclose(covder.operators.rotate_90(m, g),
                               -fluids.killing_field(m, (0, 0, 1), 1.0), atol=2e-4)
    # (measured 5.4e-5: J uses the face normal, the sampled rotation the sphere's)


@pytest.mark.parametrize("curl", CURL_VARIANTS)
def test_curl_of_rotated_gradient_is_the_laplacian(icosphere, projection, curl):
    # U = J∇ψ has vorticity Δψ = -λψ; for a degree-2 harmonic λ = 6. ψ is recovered
    # from U by the Poisson solve, so this also checks Δs = -ω's sign.
    m = icosphere(3)
    P = projection[curl]
    U = fluids.harmonic_stream_field(m, 2)
    omega = P.vorticity_coefficients(U)
    psi = P.stream_coefficients(omega)
    rel = np.linalg.norm(omega + 6.0 * psi) / np.linalg.norm(omega)
    assert rel < 0.02  # measured 0.0079 (whitney), 0.0061 (face_gradient)
    # and J∇ψ is U again
    assert _l2(m, P.rotated_gradient(psi) - U) / _l2(m, U) < 0.15  # measured 0.044 / 0.098


def test_poisson_solvers_agree_on_eigenfunctions(sphere_scalar_basis):
    P = {p: fluids_exp.curl_projection_variant(sphere_scalar_basis(3, 100).truncated(36),
                                               poisson=p)
         for p in fluids_exp.POISSON}
    # the Whitney sharp's L² Gram differs from ⋆1 by ~14 % at level 3: K ≈ diag(λ)
    lam = P["spectral"].scalar.eigenvalues[1:]
    k = np.diag(P["galerkin"].stiffness)[1:]
    assert np.all(np.abs(k / lam - 1) < 0.2)  # measured up to 0.14
    assert np.all(P["galerkin"].poisson_matrix[0] == 0)  # the constant is skipped


# --------------------------------------------------------------------------- projection
@pytest.mark.parametrize("curl", CURL_VARIANTS)
def test_projection_is_idempotent_and_self_adjoint(icosphere, projection, rng, curl):
    m = icosphere(3)
    P = projection[curl]
    X = m.project_to_faces(rng.normal(size=(m.n_faces, 3)))
    Y = m.project_to_faces(rng.normal(size=(m.n_faces, 3)))
    PX = P.project(X)
    assert _l2(m, P.project(PX) - PX) / _l2(m, PX) < 1e-12  # measured ~1e-15
    a = m.face_areas[:, None]
    lhs, rhs = np.sum(a * PX * Y), np.sum(a * X * P.project(Y))
    assert lhs == pytest.approx(rhs, rel=1e-10)


def test_projection_kills_gradients(icosphere, projection):
    m = icosphere(3)
    x = m.vertices
    g = _pl_gradient(m, x @ np.array([0.3, 0.5, 0.8]) + x[:, 0] * x[:, 1])
    # piecewise-linear gradients are orthogonal to rotated CR gradients (Polthier):
    assert _l2(m, projection["face_gradient"].project(g)) / _l2(m, g) < 1e-12  # 3e-16
    assert _l2(m, projection["whitney"].project(g)) / _l2(m, g) < 5e-3  # measured 1.4e-3


def test_basis_projection_is_exact_with_whitney(model):
    P = model.projection
    assert np.abs(P - P.T).max() < 1e-12
    w = model.projection_eigenvalues
    r = model.subspace.shape[1]
    # eigenvalues 1 on the basis's co-exact fields (measured 1 ± 1e-15); the rest are
    # the few Z_a of the ℓ = 5 group that the 60 fields miss (measured 9.3e-6) and 0
    np.testing.assert_allclose(w[:r], 1.0, atol=1e-10)
    assert np.abs(w[r:]).max() < 1e-4
    assert np.abs(P @ P - P).max() < 1e-4
    Q = model.subspace
    np.testing.assert_allclose(Q.T @ Q, np.eye(r), atol=1e-12)
    np.testing.assert_allclose(P @ Q, Q, atol=1e-10)
    Pq = model.projector
    np.testing.assert_allclose(Pq @ Pq, Pq, atol=1e-12)


def test_basis_projection_with_face_gradient_is_only_nearly_idempotent():
    m = _model("face_gradient")
    w = m.projection_eigenvalues[: m.subspace.shape[1]]
    assert 0.97 < w.min() and w.max() < 1.0  # measured 0.986 .. 0.996 at level 3


# --------------------------------------------------------------------------- steady states
def test_killing_field_is_steady(sphere_scalar_basis):
    sb = sphere_scalar_basis(3, 100)
    U = fluids.killing_field(sb.mesh, (0.3, 0.5, 0.8))
    res = {curl: fluids.steady_state_residual(
        fluids_exp.curl_projection_variant(sb.truncated(49), curl), U)
        for curl in ("whitney", "face_gradient")}
    # measured 1.03e-3 (whitney) and 6.6e-5 (face_gradient) at level 3, N_f = 49; both
    # fall like h² (levels 3-5: 1.03e-3, 2.5e-4, 6.3e-5 for whitney)
    assert res["whitney"] < 2e-3
    assert res["face_gradient"] < 2e-4
    # not steady: a generic tangent field
    X = an.sample_face_field(sb.mesh, an.UNIT_SPHERE, an.quadratic_field(3))
    assert fluids.steady_state_residual(fluids.CurlProjection(sb.truncated(49)), X) > 0.1


def test_steady_states_table(sphere_scalar_basis):
    df = fluids_exp.steady_states(sphere_scalar_basis(3, 100), n_scalars=(25, 36), degrees=(2,),
                              level=3)
    assert set(df["field"]) == {"killing", "J grad Y", "J grad phi"}
    assert len(df) == 2 * 3
    assert {"level", "n_faces", "h", "n_scalar", "curl", "poisson", "residual"} <= set(df)
    assert (df["residual"] < 0.05).all()  # measured ≤ 4.6e-3
    with pytest.raises(ValueError, match="exceeds"):
        fluids_exp.steady_states(sphere_scalar_basis(3, 100), n_scalars=(101,))


def test_eigenvalue_groups(sphere_scalar_basis):
    sb = sphere_scalar_basis(3, 100)
    for ell in range(5):
        idx = fluids.eigenvalue_group(sb, ell)
        assert idx.tolist() == list(range(ell**2, (ell + 1) ** 2))
        np.testing.assert_allclose(sb.eigenvalues[idx], ell * (ell + 1), rtol=0.03, atol=1e-12)
    with pytest.raises(ValueError, match="not complete"):
        fluids.eigenvalue_group(sb.truncated(30), 5)


# --------------------------------------------------------------------------- reduced model
@pytest.mark.parametrize("curl", CURL_VARIANTS)
def test_reduced_rhs_equals_mesh_euler_rhs(rng, curl):
    model = _model(curl)
    vb = model.basis
    a = rng.normal(size=model.size)
    r = model.rhs(a)
    P = fluids_exp.curl_projection_variant(model.scalar, curl)
    mesh_rhs = vb.coefficients(_mesh_rhs(P, vb.field(a)))
    scale = np.abs(r).max()
    assert np.abs(r - mesh_rhs).max() / scale < 1e-12  # measured ~3e-15
    T = model.tensor()
    assert T.shape == (model.size,) * 3
    assert np.abs(r + np.einsum("lij,i,j->l", T, a, a)).max() / scale < 1e-12
    assert np.abs(r + model.curl_advection(a) @ a).max() / scale < 1e-12


def test_advection_is_nabla_u_matrix(model, rng):
    a = rng.normal(size=model.size)
    C = covder.nabla_u_matrix(model.basis, model.velocity(a))
    np.testing.assert_allclose(model.advection(a), C, atol=1e-13 * np.abs(C).max())


def test_vorticity_state_round_trip():
    # N_f = 25 (ℓ ≤ 4): every Z_a lies in the 60 fields, so ω -> flow -> ω is exact
    model = _model(n_scalar=25)
    omega = np.zeros(model.n_scalar)
    omega[1:9] = np.linspace(1.0, 2.0, 8)
    a = model.vorticity_state(omega)
    np.testing.assert_allclose(model.vorticity_coefficients(a), omega, atol=1e-10)


def test_harmonic_fields_on_a_torus():
    t = covder.shapes.torus(0)  # 256 faces, genus 1
    vb = covder.VectorBasis(t, 24, n_scalar=40)
    with_h = fluids.FluidModel.build(vb)
    without = fluids.FluidModel.build(vb, harmonic=False)
    assert with_h.harmonic.shape == (24, 2) and without.harmonic.shape == (24, 0)
    assert with_h.subspace.shape[1] == without.subspace.shape[1] + 2
    a = np.random.default_rng(1).normal(size=24)
    mesh_rhs = vb.coefficients(_mesh_rhs(fluids.CurlProjection(vb.scalar), vb.field(a)))
    np.testing.assert_allclose(without.rhs(a), mesh_rhs, atol=1e-12 * np.abs(mesh_rhs).max())
    # the harmonic part is -Hᵀ ∇̃_U U
    h = np.flatnonzero(vb.kinds == 2)
    np.testing.assert_allclose((with_h.rhs(a) - without.rhs(a))[h],
                               -(with_h.advection(a) @ a)[h], atol=1e-12)


# --------------------------------------------------------------------------- simulate
def test_simulate_api(model, caplog, monkeypatch):
    from covder.apps.fluids import integrate

    a0, _ = fluids.periodic_initial_state(model)
    seen = []
    monkeypatch.setattr(integrate, "PROGRESS_EVERY", 0.0)  # report at every evaluation
    with caplog.at_level(logging.INFO, logger="covder.apps.fluids"):
        sim = fluids.simulate(model, a0, 1.0, 6, "RK45", progress=lambda t, e: seen.append(t))
    k, F = model.size, model.basis.mesh.n_faces
    assert sim.times.shape == (6,) and sim.times[-1] == 1.0
    assert sim.coefficients.shape == (6, k)
    assert sim.vorticity.shape == (6, F) and sim.vorticity.dtype == np.float32
    assert isinstance(sim.diagnostics, pd.DataFrame) and len(sim.diagnostics) == 6
    assert {"time", "energy", "energy_ratio", "norm_ratio", "enstrophy", "total_vorticity",
            "vorticity_min", "vorticity_max", "divergence_free"} <= set(sim.diagnostics)
    np.testing.assert_allclose(sim.diagnostics["energy"], np.sum(sim.coefficients**2, 1))
    # ∫ω = 0 on a closed surface (the constant has no rotated gradient)
    assert np.abs(sim.diagnostics["total_vorticity"]).max() < 1e-10
    assert seen and seen[-1] == 1.0
    assert any("energy" in r.getMessage() for r in caplog.records)
    arrays = sim.arrays("run_")
    assert arrays["run_coefficients"].shape == (6, k)
    for method in ("exponential", "exponential-skew", "DOP853"):
        s = fluids.simulate(model, a0, 0.5, 3, method, keep_vorticity=False)
        assert s.coefficients.shape == (3, k) and s.vorticity is None


@pytest.mark.parametrize("kwargs, message", [
    ({"method": "euler"}, "method"), ({"t_end": 0.0}, "t_end"), ({"n_frames": 1}, "n_frames"),
])
def test_simulate_rejects_bad_input(model, kwargs, message):
    args = {"a0": np.ones(model.size), "t_end": 1.0, "n_frames": 3, "method": "RK45"} | kwargs
    with pytest.raises(ValueError, match=message):
        fluids.simulate(model, **args)
    with pytest.raises(ValueError, match="shape"):
        fluids.simulate(model, np.ones(3), 1.0)


def test_energy_is_conserved(model):
    a0, info = fluids.periodic_initial_state(model, 2, 0.5)
    dop = fluids.simulate(model, a0, 2.0, 11, "DOP853", rtol=1e-10, atol=1e-12)
    e = dop.diagnostics["energy_ratio"]
    # the model's own drift (∇̃_U is not exactly skew): measured 0.999994 at level 3
    assert (abs(e - 1) < 2e-5).all()
    skew = fluids.simulate(model, a0, 2.0, 11, "exponential-skew")
    assert (abs(skew.diagnostics["energy_ratio"] - 1) < 1e-12).all()  # measured 1e-15
    # the two integrate nearly the same flow
    diff = np.linalg.norm(dop.coefficients[-1] - skew.coefficients[-1])
    assert diff / np.linalg.norm(a0) < 5e-3


def test_periodic_flow_rotates_the_vorticity(model):
    frames, summary, arrays = fluids_exp.periodic_flow(model, ("RK45",), n_frames=7,
                                                       periods=0.5).rotation()
    row = summary.iloc[0]
    assert row["period"] == pytest.approx(3 * np.pi)  # ℓ = 2: rate (1 - 2/6) Ω
    # measured at level 3: misfit 0.016 (fit alone 0.014), angle error 0.017 rad, W1/spread 5e-3
    assert row["misfit_max"] < 0.03
    assert row["angle_error_max"] < 0.04
    assert row["misfit_unrotated_max"] > 0.5  # it did move
    assert row["wasserstein_relative"] < 0.02
    assert len(frames) == 7 and arrays["vorticity_RK45"].shape == (7, model.basis.mesh.n_faces)


def test_sphere_rotation_is_exact_on_polynomials(icosphere):
    m = icosphere(3)
    x = an.face_points(m, an.UNIT_SPHERE)
    f = x[:, 0] * x[:, 1] + 0.5 * x[:, 2] ** 2 + x[:, 0]
    rot = fluids.SphereRotation(m, f, (0, 0, 1), degree=3)
    assert rot.fit_residual < 1e-12
    th = 0.7
    c, s = np.cos(-th), np.sin(-th)
    y = x @ np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]]).T  # R_{-θ} x
    g = y[:, 0] * y[:, 1] + 0.5 * y[:, 2] ** 2 + y[:, 0]
    np.testing.assert_allclose(rot.rotated(th), g, atol=1e-12)
    theta, misfit = rot.best_angle(g)
    assert theta == pytest.approx(th, abs=1e-6) and misfit < 1e-6  # measured 9e-9, 1.8e-8


# --------------------------------------------------------------------------- vortices
def test_vortex_layouts():
    for kind in fluids.VORTEX_KINDS:
        o, s = fluids_exp.vortex_layout(kind, 0.2)
        assert o.shape == (s.size, 2)
    o, s = fluids_exp.vortex_layout("triangle", 0.3)
    d = np.linalg.norm(o - np.roll(o, 1, axis=0), axis=1)
    np.testing.assert_allclose(d, 0.3)
    with pytest.raises(ValueError, match="kind"):
        fluids_exp.vortex_layout("quartet", 0.2)


def test_point_vortices_and_tracking(model):
    mesh = model.basis.mesh
    faces = fluids.place_vortices(mesh, (1, 0, 0), (0, 0, 1), [[0, 0.4], [0, -0.4]])
    a0 = fluids.point_vortex_state(model, faces, [1.0, -1.0], smoothing=0.01)
    w = model.vorticity(a0)
    assert w[faces[0]] > 0 > w[faces[1]]
    assert abs(mesh.face_areas @ w) < 1e-10
    pos, peak, cores = fluids.track_cores(mesh, np.stack([w, w]), faces, [1, -1], 0.3)
    assert cores.tolist() == [2, 2]
    assert pos.shape == (2, 2, 3) and peak[0, 0] > 0 > peak[0, 1]
    assert np.linalg.norm(pos[0, 0] - mesh.barycenters[faces[0]]) < 0.15


def _bumps(mesh, centres, width=0.15, heights=None):
    """Sum of Gaussian bumps exp(-|x - c|² / (2 width²)) on the face barycenters."""
    h = np.ones(len(centres)) if heights is None else np.asarray(heights)
    d2 = ((mesh.barycenters[:, None] - np.asarray(centres)[None]) ** 2).sum(axis=2)
    return np.exp(-d2 / (2 * width**2)) @ h


def test_vorticity_maxima_and_merge_tracking(icosphere):
    mesh = icosphere(4)  # 5,120 faces, mean edge about 0.06
    ang = np.radians([90.0, 210.0, 330.0])
    tri = [np.array([np.sqrt(1 - 0.3**2), 0.3 * np.cos(a), 0.3 * np.sin(a)]) for a in ang]
    w = _bumps(mesh, tri, heights=[1.0, 0.9, 0.8])
    mx = fluids.vorticity_maxima(mesh, w, 0.1)
    assert mx.size == 3  # three known maxima, the strongest first
    np.testing.assert_array_less(np.linalg.norm(mesh.barycenters[mx] - np.array(tri), axis=1),
                                 0.06)
    assert fluids.vorticity_maxima(mesh, w, 0.1, threshold=0.85).size == 2
    assert fluids.vorticity_maxima(mesh, -w, 0.1).size == 0  # no positive values
    assert fluids.vorticity_maxima(mesh, w, 0.1, sign=-1).size == 0
    # a broad plateau is one maximum, not a ring of them around the top
    assert fluids.vorticity_maxima(mesh, _bumps(mesh, [tri[0]], width=0.4), 0.05).size == 1
    # vortices 1 and 2 approach each other, coincide (one maximum) and separate again
    mid = 0.5 * (tri[1] + tri[2])
    frames = []
    for s in (1.0, 0.5, 0.0, 0.0, 0.5, 1.0):
        pts = [tri[0], mid + s * (tri[1] - mid), mid + s * (tri[2] - mid)]
        frames.append(_bumps(mesh, pts, width=0.1))
    start = [int(np.argmin(np.linalg.norm(mesh.barycenters - p, axis=1))) for p in tri]
    pos, peak, cores = fluids.track_cores(mesh, np.stack(frames), start, [1, 1, 1], 0.1)
    np.testing.assert_array_equal(cores, [3, 3, 2, 2, 3, 3])
    assert fluids.merge_events(cores, 3) == (1, 1)
    np.testing.assert_allclose(pos[2, 1], pos[2, 2])  # merged vortices share their core
    # the identities survive: vortex 1 returns to its side, not to vortex 2's
    assert np.linalg.norm(pos[-1, 1] - tri[1]) < 0.03 and np.linalg.norm(pos[-1, 2] - tri[2]) < 0.03
    assert np.linalg.norm(pos[-1, 0] - tri[0]) < 0.03 and np.all(peak > 0)
    assert fluids.merge_events(np.array([3, 2, 3, 2, 2, 3]), 3) == (2, 2)
    assert fluids.merge_events(np.array([2, 3, 3]), 3) == (1, 1)  # merged at the start


def test_counter_rotating_pair_travels_intact(model):
    # level 3, N_f = 36 (blobs about 0.6 wide): a pair 1.0 apart for 2 time units
    frames, summary, arrays = fluids_exp.vortex_flow(model, "counter-rotating pair", (1, 0, 0),
                                                 (0, 0, 1), 1.0, 2.0, n_frames=9)
    row = summary.iloc[0]
    assert abs(row["energy_ratio_min"] - 1) < 1e-12  # exponential-skew
    assert row["path_length"] > 0.1  # measured 0.17
    assert 0.9 < row["separation_min"] and row["separation_max"] < 1.1  # measured 0.997-1.001
    assert row["peak_ratio_min"] > 0.8  # measured 0.93
    # it travels along +e1 = +z from (1, 0, 0)
    assert frames["z_0"].iloc[-1] > frames["z_0"].iloc[0] + 0.05
    assert {"u_0", "v_1", "peak_0", "path_length"} <= set(frames)
    assert arrays["positions"].shape == (9, 2, 3)


# --------------------------------------------------------------------------- plots
def _assert_drawn(path, fmt, n_frames=1, size=None, min_ink=0.05, min_colours=20):
    """The frames of the image at ``path`` as RGB arrays, after checking its format, its
    frame count and size, and that every frame has something drawn on it: at least
    ``min_ink`` of its pixels differ from its most common colour, in at least
    ``min_colours`` colours (a colour map, not a blank or single-colour canvas)."""
    from PIL import Image, ImageSequence

    with Image.open(path) as im:
        assert im.format == fmt
        assert getattr(im, "n_frames", 1) == n_frames
        if size is not None:
            assert im.size == size
        out = [np.asarray(f.convert("RGB")) for f in ImageSequence.Iterator(im)]
    for rgb in out:
        flat = rgb.reshape(-1, 3)
        colours, counts = np.unique(flat, axis=0, return_counts=True)
        ink = np.any(flat != colours[np.argmax(counts)], axis=1).mean()
        assert ink >= min_ink, f"{path.name}: only {ink:.1%} of the pixels are drawn"
        assert len(colours) >= min_colours, f"{path.name}: only {len(colours)} colours"
    return out


def test_figures_and_animation(model, tmp_path):
    from covder.plots import fluids as fluid_plots

    frames, summary, arrays = fluids_exp.periodic_flow(model, ("RK45", "exponential-skew"),
                                                       n_frames=4, periods=0.1).rotation()
    out = tmp_path / "fig13.png"
    fluid_plots.fig13_periodic(frames, summary, arrays, out, dpi=40)
    _assert_drawn(out, "PNG")
    gif = tmp_path / "flow.gif"
    fluid_plots.animate_vorticity(arrays["vertices"], arrays["faces"], arrays["times"],
                                  arrays["vorticity_RK45"], gif, max_frames=3, size=2.0, dpi=30)
    assert gif.read_bytes()[:6] in (b"GIF89a", b"GIF87a")
    frames_rgb = _assert_drawn(gif, "GIF", n_frames=3, size=(60, 60))
    # the vorticity moves: consecutive frames differ
    assert all(np.any(a != b) for a, b in zip(frames_rgb, frames_rgb[1:], strict=False))
    assert sorted(os.listdir(tmp_path)) == ["fig13.png", "flow.gif"]  # no temporaries left
    fr, sm, ar = fluids_exp.vortex_flow(model, "counter-rotating pair", (1, 0, 0), (0, 0, 1), 1.0,
                                    0.2, n_frames=3)
    panels = [("sphere", fr, sm, ar)]
    for kind in ("co-rotating pair", "triangle"):  # the angle panels (the triangle's cores)
        panels.append((kind, *fluids_exp.vortex_flow(model, kind, (1, 0, 0), (0, 0, 1), 1.0, 0.2,
                                                 n_frames=3)))
    assert "cores" in panels[-1][1]
    fluid_plots.fig_vortices(panels, tmp_path / "pair.png", dpi=40)
    steady = fluids_exp.steady_states(model.scalar, n_scalars=(25, 36), degrees=(2,), level=3)
    steady2 = steady.assign(level=4, h=steady["h"] / 2, residual=steady["residual"] / 4)
    fluid_plots.fig_steady_states(pd.concat([steady, steady2]), tmp_path / "steady.png",
                                  dpi=40)
    _assert_drawn(tmp_path / "pair.png", "PNG")
    _assert_drawn(tmp_path / "steady.png", "PNG")
    assert fluid_plots.view_towards((0, 0, 1))[0] == pytest.approx(89.0)


@functools.cache
def _torus_model():
    t = covder.shapes.torus(0)  # 256 faces, genus 1
    return fluids.FluidModel.build(covder.VectorBasis(t, 24, n_scalar=40))


def test_divergence_free_subspace_is_orthonormal_on_a_torus():
    # the harmonic columns are re-orthogonalised against the curl subspace before they
    # join it: ‖QᵀQ − I‖ measured 8.9e-16; without that step 0.0197
    m = _torus_model()
    Q = m.subspace
    assert Q.shape == (24, 12) and m.harmonic.shape[1] == 2
    assert np.abs(Q.T @ Q - np.eye(Q.shape[1])).max() < 1e-12


def test_energy_is_conserved_on_a_genus_one_surface():
    # exponential-skew is orthogonal step by step on the divergence-free subspace, also
    # with the harmonic fields in it: measured drift 3.1e-15 over t = 2 (4e-5 when the
    # harmonic columns are not orthogonal to the rest)
    m = _torus_model()
    a0 = m.subspace @ np.random.default_rng(3).normal(size=m.subspace.shape[1])
    a0 /= np.linalg.norm(a0)
    sim = fluids.simulate(m, a0, 2.0, 11, "exponential-skew", keep_vorticity=False)
    assert np.abs(sim.diagnostics["energy_ratio"] - 1).max() < 1e-12
    # and the flow moved: the harmonic part is transported, not frozen
    assert np.linalg.norm(sim.coefficients[-1] - a0) > 1e-3
