"""Commuting fields and flow grids (Section 4.4, Figure 8).

On the unit icosphere of level 3 (conftest basis: 60 fields, N_f = 100) the rotation
U = (0, z, -y) commutes with every f(x) U + g(x) ∇x, so the minimiser is known up to
that family; on the ellipsoid (1, 0.85, 0.7) the projected rotation about x is not
Killing. Tolerances sit above the measured values quoted beside them.
"""

from __future__ import annotations

import numpy as np
import pytest

import covder
from covder.apps import parameterization as pz
from covder.experiments import parameterization as pz_exp
from covder.shapes import analytic as an

AXES = (1.0, 0.85, 0.7)


@pytest.fixture(scope="module")
def sphere_U(sphere_vector_basis):
    m = sphere_vector_basis.mesh
    return an.sample_face_field(m, an.UNIT_SPHERE, an.rotation_field((1.0, 0.0, 0.0)))


@pytest.fixture(scope="module")
def ellipsoid_case():
    mesh = covder.shapes.ellipsoid(3, AXES)
    basis = covder.VectorBasis(mesh, 40)
    U = an.sample_face_field(mesh, an.Ellipsoid(AXES), an.rotation_field((1.0, 0.0, 0.0)))
    return basis, U


def test_inner_product_matrix_is_the_face_integral(sphere_vector_basis, sphere_U, rng):
    basis = sphere_vector_basis
    a = rng.normal(size=basis.size)
    Q = pz.inner_product_matrix(basis, sphere_U)
    direct = np.sum(basis.mesh.face_areas * np.einsum("fc,fc->f", sphere_U, basis.field(a)) ** 2)
    assert a @ Q @ a == pytest.approx(direct, rel=1e-12)
    np.testing.assert_allclose(Q, Q.T, atol=1e-15)


def test_commuting_field_on_the_sphere(sphere_vector_basis, sphere_U, rng):
    basis = sphere_vector_basis
    m = basis.mesh
    cf = pz.commuting_field(basis, sphere_U, 1.0)
    assert np.sum(m.face_areas * np.sum(cf.field**2, 1)) == pytest.approx(1.0)
    np.testing.assert_allclose(cf.coefficients @ cf.coefficients, 1.0)
    # a random unit field has bracket energy 4.16; the minimiser about 1e-6 of it
    assert cf.bracket_energy <= 1e-5  # measured 3.4e-6
    assert cf.inner_energy <= 1e-5  # measured 4.5e-6 (∫<U, U>^2 = 0.53)
    assert cf.energy == pytest.approx(cf.bracket_energy + cf.inner_energy)
    assert cf.eigenvalues[0] == pytest.approx(cf.energy, rel=1e-8)
    # mesh-level energies (no vector basis), the bracket from covariant_derivative
    be, ie = pz.bracket_energy(m, sphere_U, cf.field)
    assert be <= 5e-5  # measured 2.6e-5 (the Killing partner ∇x: 3.2e-5)
    assert ie == pytest.approx(cf.inner_energy, rel=1e-9)
    # sign rule: V turns counter-clockwise from U
    assert np.sum(m.face_areas * np.einsum("fc,fc->f", cf.field,
                                           np.cross(m.face_normals, sphere_U))) > 0


def test_lambda_zero_excludes_U_itself(sphere_vector_basis, sphere_U):
    basis = sphere_vector_basis
    cf = pz.commuting_field(basis, sphere_U, 0.0)
    aU = basis.coefficients(sphere_U)
    assert abs(cf.coefficients @ aU) <= 1e-12 * np.linalg.norm(aU)  # measured 9e-19
    assert cf.bracket_energy <= 1e-12  # measured 1.4e-24: f(x) U family
    with pytest.raises(ValueError, match="non-negative"):
        pz.commuting_field(basis, sphere_U, -1.0)
    with pytest.raises(ValueError, match="VectorBasis"):
        pz.commuting_field(basis.mesh, sphere_U)


def test_grid_of_commuting_flows_closes(sphere_vector_basis, sphere_U):
    # [U, ∇x] = 0 (∇x is invariant under the rotation about x); [U, ∇z] = ∇(-y) != 0
    m = sphere_vector_basis.mesh
    gx = an.sample_face_field(m, an.UNIT_SPHERE, an.linear_gradient_field((1.0, 0, 0)))
    gz = an.sample_face_field(m, an.UNIT_SPHERE, an.linear_gradient_field((0, 0, 1.0)))
    good = pz.grid_lines(m, sphere_U, gx, 100, 4, 0.15)
    bad = pz.grid_lines(m, sphere_U, gz, 100, 4, 0.15)
    assert np.isfinite(good["gap"]).all() and good["gap"].shape == (9, 9)
    assert good["gap"][4, 4] == 0.0  # the seed itself
    assert np.nanmean(good["gap"]) <= 0.03 * good["cell"]  # measured 0.011 cells
    assert np.nanmean(bad["gap"]) >= 0.2 * bad["cell"]  # measured 0.33 cells
    assert len(good["iso_u"]) == 9 and len(good["iso_v"]) == 9
    pts, faces = good["iso_u"][0]
    assert pts.shape == (faces.size, 3)
    with pytest.raises(ValueError, match="seed_face"):
        pz.grid_lines(m, sphere_U, gx, m.n_faces)


def test_parameterization_experiment_on_the_ellipsoid(ellipsoid_case, tmp_path):
    from covder.plots import transport as tp

    basis, U = ellipsoid_case
    df, arrays = pz_exp.parameterization_experiment(basis, U, (0.0, 1.0), n_lines=4)
    t = df.set_index("V")
    com = df[(df["V"] == "commuting") & (df["lam"] == 1.0)].iloc[0]
    ju = t.loc["JU"]
    # the commuting V's grid closes better than the one of U turned by π/2
    assert com["grid_gap"] <= 0.6 * ju["grid_gap"]  # measured 0.028 vs 0.075 cells
    assert com["bracket_energy_mesh"] <= 0.3 * ju["bracket_energy_mesh"]  # 4.5e-4 vs 2.5e-3
    assert com["cos_UV"] <= 0.01  # measured 0.0039
    assert com["grid_points"] == 81
    assert arrays["iso_u_lam1"].shape[1] == 3
    tp.fig08_grid(df, arrays, tmp_path / "f8.png", dpi=40)
    assert (tmp_path / "f8.png").stat().st_size > 1000
