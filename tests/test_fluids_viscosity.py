"""covder.fluids viscosity (beyond the paper; Sections 4.2 and 6): the viscous term
``ν P_curl(2 div Def U)`` built from the Killing operator, ``da/dt = ... - ν K a`` with
``aᵀ K a = ∫2|Def U|² = ½∫‖∇U + ∇Uᵀ‖²``, in every integrator.

Analytic reference on the unit sphere: ``2 div Def(J∇Y_ℓ) = -(ℓ(ℓ+1) - 2) J∇Y_ℓ``, so the
rotations (ℓ = 1) are not damped, ℓ = 2 decays at 4ν and ℓ = 3 at 10ν (velocity; the
energy at twice that); the Hodge-Laplacian alternative gives ℓ(ℓ+1) (2ν for a rotation).

Everything runs on icosphere level 3 (1,280 faces) with 60 vector fields and N_f = 36
(the viscous Jacobian on 64 scalar functions). Every tolerance is a measured value with
a margin; the measurement is in the comment next to it. The discretisation error is
O(h²) (measured in the slow test): at level 3 the ℓ = 2 rate is 0.66 % low, ℓ = 3 2.2 %.
"""

from __future__ import annotations

import functools

import numpy as np
import pandas as pd
import pytest

import covder
from covder.apps import fluids
from covder.experiments import fluids as fluids_exp
from covder.experiments.ablations import hodge_viscous_form
from covder.tools import bench


@functools.cache
def _model(level: int = 3, viscous_n_scalar: int = 64) -> fluids.FluidModel:
    from conftest import _icosphere, _scalar_basis

    sb = _scalar_basis(level, 100)
    vb = covder.VectorBasis(_icosphere(level), 60, scalar=sb)
    return fluids.FluidModel.build(vb, 36, viscous_scalar=sb.truncated(viscous_n_scalar))


@pytest.fixture(scope="module")
def model() -> fluids.FluidModel:
    """FluidModel on VectorBasis(icosphere(3), 60), N_f = 36, viscous N_f = 64."""
    return _model()


def _mode(model: fluids.FluidModel, degree: int) -> np.ndarray:
    """Basis coefficients of the rotation (ℓ = 1) or of J∇Y_ℓ (a steady Euler flow)."""
    mesh = model.basis.mesh
    U = (fluids.killing_field(mesh, (0.3, 0.5, 0.8)) if degree == 1
         else fluids.harmonic_stream_field(mesh, degree))
    return model.basis.coefficients(U)


# --------------------------------------------------------------------------- the operator
def test_viscous_matrix_is_symmetric_psd_with_rotations_in_its_kernel(model):
    K = model.viscous_matrix()
    assert K.shape == (model.size, model.size)
    np.testing.assert_allclose(K, K.T, atol=1e-13)  # measured 3e-15
    w = np.linalg.eigvalsh(K)
    assert w[0] > -1e-12 * w[-1]  # measured -1.1e-14 against 26.1
    # the three rotations (Killing fields) are the kernel up to discretisation error,
    # and the next group (ℓ = 2, analytic 4) is far above it
    wq = np.linalg.eigvalsh(model.viscous_subspace_matrix())
    assert wq[:3].max() < 1e-4  # measured 4.0e-5 (with the model's N_f = 36: 2e-6)
    assert wq[3] == pytest.approx(4.0, rel=0.01)  # measured 3.9736
    for axis in np.eye(3):
        a = model.basis.coefficients(fluids.killing_field(model.basis.mesh, axis))
        assert a @ K @ a / (a @ a) < 1e-4  # measured 4.0e-5 for each axis
    # the Hodge form is PSD too, and damps the rotations at 2 (ℓ(ℓ+1))
    wh = np.linalg.eigvalsh(hodge_viscous_form(model))
    assert wh[0] == pytest.approx(2.0, rel=0.01)  # measured 2.0078


def test_deformation_is_hodge_minus_twice_the_curvature_on_the_sphere(model):
    # Bochner: for divergence-free U, ∫2|Def U|² = ∫ω² - 2∫K_G|U|², K_G = 1 on the unit
    # sphere. This checks the factor ½ of the Killing form on every complete group
    # ℓ <= 4 (24 modes), not only the three degrees of the decay test.
    wd = np.linalg.eigvalsh(model.viscous_subspace_matrix())[:24]
    wh = np.linalg.eigvalsh(hodge_viscous_form(model))[:24]
    assert np.max(np.abs(wd - (wh - 2.0)) / wh) < 0.03  # measured 0.020 (ℓ = 4)


def test_top_group_needs_a_larger_viscous_scalar_basis():
    # with the model's own N_f = 36 the ℓ = 5 fields' components (degree 6) are not
    # resolved and their deformation energy is far too small (measured 7.7-7.9 vs 28);
    # 64 functions fix it (26.0-26.2) and leave the lower groups unchanged (3e-4)
    from conftest import _icosphere, _scalar_basis

    sb = _scalar_basis(3, 100)
    vb = covder.VectorBasis(_icosphere(3), 100, scalar=sb)
    coarse = fluids.FluidModel.build(vb, 36)
    fine = fluids.FluidModel.build(vb, 36, viscous_scalar=sb.truncated(64))
    wc = np.linalg.eigvalsh(coarse.viscous_subspace_matrix())
    wf = np.linalg.eigvalsh(fine.viscous_subspace_matrix())
    assert wc.size == wf.size == 35  # groups ℓ = 1..5
    low = (wc > 5) & (wc < 9)  # between ℓ = 2 (4) and ℓ = 3 (10): the ℓ = 5 group
    assert low.sum() == 11 and not ((wf > 5) & (wf < 9)).any()
    assert wf[24:].min() > 25
    np.testing.assert_allclose(wc[~low], wf[:24], rtol=1e-3, atol=1e-4)


# --------------------------------------------------------------------------- decay rates
# measured relative errors at level 3 (exponential-skew / RK45): ℓ = 2 0.0066 / 0.0066,
# ℓ = 3 0.0216 / 0.0226; ℓ = 1 rate / ν 4.0e-5 / 6.5e-5 (analytic 0)
@pytest.mark.parametrize("method", ["exponential-skew", "exponential", "RK45", "DOP853"])
def test_decay_rates_of_single_modes(model, method):
    table = fluids_exp.viscous_decay_rates(model, (1, 2, 3), 0.05, 1.0, methods=(method,),
                                       operators=("deformation",))
    rate = dict(zip(table["degree"], table["rate_coefficient"], strict=True))
    assert abs(rate[1]) < 2e-4  # the rotation is not dissipated
    assert rate[2] == pytest.approx(4.0, rel=0.01)
    assert rate[3] == pytest.approx(10.0, rel=0.03)
    # the error is the operator's (its Rayleigh quotient), not the time stepping's
    np.testing.assert_allclose(table["measured_rate"], table["rayleigh_rate"],
                               rtol=2e-3, atol=2e-6)  # measured 1e-3 (ℓ = 3, RK45)
    assert table["monotone"].all()
    assert (table["projected"] > 0.999).all()


def test_hodge_viscosity_damps_rotations(model):
    table = fluids_exp.viscous_decay_rates(model, (1, 2, 3), 0.05, 1.0,
                                       methods=("exponential-skew",), operators=("hodge",))
    rate = table.set_index("degree")["rate_coefficient"]
    # ℓ(ℓ+1): measured 2.0078, 5.9856, 11.833
    np.testing.assert_allclose(rate.loc[[1, 2, 3]], [2.0, 6.0, 12.0], rtol=0.02)
    assert set(table["analytic_coefficient"]) == {2.0, 6.0, 12.0}


def test_rate_coefficients():
    assert [fluids.viscous_rate_coefficient(ell) for ell in (1, 2, 3)] == [0.0, 4.0, 10.0]
    assert [fluids_exp.rate_coefficient(ell, "hodge") for ell in (1, 2, 3)] == [2, 6, 12]
    with pytest.raises(ValueError, match="degree"):
        fluids.viscous_rate_coefficient(0)
    with pytest.raises(ValueError, match="operator"):
        fluids_exp.rate_coefficient(2, "laplace")
    with pytest.raises(TypeError, match="hodge_viscous_form"):
        fluids.viscous_rate_coefficient(2, operator="hodge")


def test_exponential_integrator_treats_the_viscous_term_exactly(model):
    # ν = 1 and four steps of h = 0.25 (ν λ h = 1: far outside where a one-step
    # explicit treatment is accurate): the ℓ = 2 mode still decays at the operator's
    # rate, measured relative difference 4.5e-6
    a0 = _mode(model, 2)
    b0 = model.subspace.T @ a0
    rayleigh = b0 @ model.viscous_subspace_matrix() @ b0 / (b0 @ b0)
    sim = fluids.simulate(model, a0, 1.0, 5, "exponential-skew", viscosity=1.0, n_steps=4,
                          keep_vorticity=False)
    assert sim.n_steps == 4
    e = sim.diagnostics["energy"].to_numpy()
    assert fluids_exp._log_rate(sim.times, e) == pytest.approx(rayleigh, rel=5e-5)


# --------------------------------------------------------------------------- energy
@pytest.mark.parametrize("method", fluids.METHODS)
def test_energy_decays_monotonically(model, method):
    # the Figure 13 state (rotation + ℓ = 2 part): each frame's energy is below the
    # last; measured steps -0.021 .. -0.033 (the model's inviscid drift is 1.7e-5)
    a0, _ = fluids.periodic_initial_state(model, 2, 0.5)
    sim = fluids.simulate(model, a0, 3.0, 31, method, viscosity=0.02, keep_vorticity=False)
    e = sim.diagnostics["energy"].to_numpy()
    assert (np.diff(e) < 0).all()
    assert sim.info["viscosity"] == 0.02 and sim.info["viscous_form"] == "deformation"


def test_skew_exponential_energy_is_monotone_per_step(model):
    # with the skew generator every step is a contraction: check it on every step
    # (one step per frame) of a strongly damped run of a random divergence-free state
    rng = np.random.default_rng(3)
    a0 = model.subspace @ rng.normal(size=model.subspace.shape[1])
    sim = fluids.simulate(model, a0, 2.0, 41, "exponential-skew", viscosity=0.5, n_steps=40,
                          keep_vorticity=False)
    assert sim.n_steps == 40
    assert (np.diff(sim.diagnostics["energy"].to_numpy()) < 0).all()


@pytest.mark.parametrize("method", fluids.METHODS)
def test_zero_viscosity_is_the_inviscid_code(method):
    fresh = _model.__wrapped__()  # a model whose viscous forms were never built
    a0, _ = fluids.periodic_initial_state(fresh, 2, 0.5)
    plain = fluids.simulate(fresh, a0, 1.0, 6, method, keep_vorticity=False)
    zero = fluids.simulate(fresh, a0, 1.0, 6, method, viscosity=0.0, keep_vorticity=False)
    np.testing.assert_array_equal(plain.coefficients, zero.coefficients)
    assert fresh._viscous is None  # nothing built for ν = 0
    assert "viscosity" not in zero.info
    if method == "exponential-skew":  # energy conserved to round-off (measured 1.9e-15)
        assert (abs(zero.diagnostics["energy_ratio"] - 1) < 1e-12).all()


@pytest.mark.parametrize("kwargs, message", [
    ({"viscosity": -0.1}, "viscosity"), ({"viscosity": np.nan}, "viscosity"),
    ({"viscosity": np.inf}, "viscosity"), ({"viscosity": "much"}, "viscosity"),
    ({"viscosity": None}, "viscosity"),
    ({"viscosity": 0.1, "viscous_form": np.eye(2)}, "viscous_form"),
])
def test_simulate_rejects_bad_viscosity(model, kwargs, message):
    with pytest.raises(ValueError, match=message):
        fluids.simulate(model, np.ones(model.size), 1.0, 3, "RK45", **kwargs)


def test_bad_viscous_inputs(model):
    with pytest.raises(TypeError, match="hodge_viscous_form"):
        model.viscous_matrix(operator="hodge")
    with pytest.raises(TypeError, match="hodge_viscous_form"):
        fluids.simulate(model, np.ones(model.size), 1.0, 3, viscosity=0.1,
                        viscous_operator="hodge")
    with pytest.raises(ValueError, match="viscosity"):
        fluids_exp.viscous_decay_rates(model, (2,), viscosity=0.0)
    with pytest.raises(ValueError, match="viscosities"):
        fluids_exp.periodic_flow(model, viscosities=(0.0, -1.0))
    from conftest import _scalar_basis

    with pytest.raises(ValueError, match="viscous_scalar"):
        fluids.FluidModel.build(model.basis, 36, viscous_scalar=_scalar_basis(2, 20))


# --------------------------------------------------------------------------- experiment
def test_viscous_periodic_flow(model, tmp_path):
    frames, arrays = fluids_exp.periodic_flow(model, ("exponential-skew",),
                                              viscosities=(0.0, 0.05), n_frames=11,
                                              periods=0.5).decay(n_snapshots=2)
    assert isinstance(frames, pd.DataFrame)
    runs = frames.groupby(["operator", "viscosity"]).tail(1).set_index("operator")
    assert set(runs.index) == {"none", "deformation", "hodge"}
    # measured at t = 4.7: the deformation operator keeps the rotation (0.99998) and
    # damps the ℓ = 2 part at 0.1987 (analytic 0.2); Hodge damps the rotation at 0.1004
    # (analytic 0.1); the energy follows the continuum curve to 4.8e-4 / 1.1e-3
    d, h, n = runs.loc["deformation"], runs.loc["hodge"], runs.loc["none"]
    assert d["rotation_energy_ratio"] > 0.9999
    assert d["perturbation_rate"] == pytest.approx(d["perturbation_rate_analytic"], rel=0.01)
    assert h["rotation_rate"] == pytest.approx(h["rotation_rate_analytic"], rel=0.01)
    assert h["perturbation_rate"] == pytest.approx(0.3, rel=0.01)
    assert abs(n["energy_ratio"] - 1) < 1e-12
    err = (frames["energy_ratio"] - frames["energy_ratio_analytic"]).abs()
    assert err.max() < 2e-3
    assert frames.loc[frames["viscosity"] > 0, "monotone"].all()
    names = list(arrays["runs"])
    assert len(names) == 3 and all(f"vorticity_{r}" in arrays for r in names)
    assert arrays[f"vorticity_{names[0]}"].shape == (2, model.basis.mesh.n_faces)

    from covder.plots.fluids import fig_viscosity

    rates = fluids_exp.viscous_decay_rates(model, (1, 2), 0.05, 0.5, n_frames=3)
    out = tmp_path / "viscosity.png"
    fig_viscosity(frames, rates, arrays, out, dpi=40)
    assert out.stat().st_size > 1000


# --------------------------------------------------------------------------- convergence
@pytest.mark.slow
def test_decay_rate_error_converges_like_h_squared():
    # measured relative errors, levels 2-5: ℓ = 2 0.027, 0.0066, 0.0017, 0.00041;
    # ℓ = 3 0.088, 0.022, 0.0054, 0.0014 (slope 2.0 against the mean edge length)
    hs, errs = [], {2: [], 3: []}
    for level in (2, 3, 4):
        m = _model(level)
        t = fluids_exp.viscous_decay_rates(m, (2, 3), 0.05, 0.5, n_frames=3,
                                       operators=("deformation",))
        hs.append(m.basis.mesh.mean_edge_length)
        for ell in (2, 3):
            errs[ell].append(float(t.loc[t["degree"] == ell, "relative_error"].iloc[0]))
    for ell in (2, 3):
        slope = np.polyfit(np.log(hs), np.log(errs[ell]), 1)[0]
        assert slope > 1.8, (ell, errs[ell], slope)


def test_benchmark_with_viscosity(model):
    df = bench.benchmark(model, 20, viscosity=0.1, repeat=2, t_end=0.5)
    assert {"build", "rhs", "viscous_form", "simulate", "simulate_viscous"} == set(df["task"])
    viscous = df[df["task"] == "simulate_viscous"]
    assert (viscous["energy_drift"] > 0.3).all()  # energy lost: measured 0.414
    skew = df[(df["task"] == "simulate") & (df["method"] == "exponential-skew")]
    assert skew["energy_drift"].iloc[0] < 1e-12
