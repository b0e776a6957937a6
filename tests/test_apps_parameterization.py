"""covder.parameterization's pieces by their definitions (issue 23: the module's own tests
catch its mutants): the energy's weights and defaults, the returned spectrum, the
bracket of a field with itself, the grids' axes (where the two flows start from the seed
both grids coincide for any pair of fields) and the inputs refused. Small meshes only
(icosphere 2, 320 faces).
"""

from __future__ import annotations

import functools

import numpy as np
import pytest

import covder
from covder.apps import parameterization as pz
from covder.shapes import analytic as an


@functools.cache
def _case():
    mesh = covder.shapes.icosphere(2)
    basis = covder.VectorBasis(mesh, 20, n_scalar=30)
    U = an.sample_face_field(mesh, an.UNIT_SPHERE, an.rotation_field((1.0, 0.0, 0.0)))
    return basis, U


def test_energy_weights_default_and_spectrum():
    basis, U = _case()
    default = pz.commuting_field(basis, U)
    one = pz.commuting_field(basis, U, 1.0)
    assert default.lam == 1.0
    np.testing.assert_array_equal(default.coefficients, one.coefficients)
    two = pz.commuting_field(basis, U, 2.0, n_eigenvalues=3)
    assert two.lam == 2.0 and two.eigenvalues.shape == (3,)
    assert two.energy == pytest.approx(two.bracket_energy + 2.0 * two.inner_energy, rel=1e-12)
    assert two.eigenvalues[0] == pytest.approx(two.energy, rel=1e-8)
    assert np.all(np.diff(two.eigenvalues) >= 0)
    # the energy is that of the quadratic form: bracket ‖B a‖² and Q = ∫⟨U, V⟩²
    from covder.reduced.operators import lie_bracket_matrix

    B = lie_bracket_matrix(basis, U)
    a = two.coefficients
    assert two.bracket_energy == pytest.approx(np.sum((B @ a) ** 2), rel=1e-12)
    assert two.inner_energy == pytest.approx(a @ pz.inner_product_matrix(basis, U) @ a,
                                             rel=1e-12)
    # a larger weight on ⟨U, V⟩ gives a field at least as orthogonal to U
    assert two.inner_energy <= one.inner_energy * (1 + 1e-9)
    with pytest.raises(ValueError, match="finite non-negative"):
        pz.commuting_field(basis, U, np.inf)


def test_bracket_of_a_field_with_itself():
    basis, U = _case()
    mesh = basis.mesh
    be, ie = pz.bracket_energy(mesh, U, U, basis.scalar)
    assert be == 0.0
    assert ie == pytest.approx(np.sum(mesh.face_areas * np.sum(U * U, axis=1) ** 2), rel=1e-13)
    # antisymmetric: [U, V] and [V, U] have the same energy
    V = an.sample_face_field(mesh, an.UNIT_SPHERE, an.linear_gradient_field((0.0, 0.0, 1.0)))
    assert pz.bracket_energy(mesh, U, V, basis.scalar)[0] == pytest.approx(
        pz.bracket_energy(mesh, V, U, basis.scalar)[0], rel=1e-12)


def test_grids_agree_on_their_axes_for_any_pair():
    basis, U = _case()
    mesh = basis.mesh
    # ∇z does not commute with the rotation about x: the grids differ off the axes
    V = an.sample_face_field(mesh, an.UNIT_SPHERE, an.linear_gradient_field((0.0, 0.0, 1.0)))
    seed = int(np.argmin(np.linalg.norm(mesh.barycenters - [0.5, 0.7, 0.4], axis=1)))
    n = 2
    g = pz.grid_lines(mesh, U, V, seed, n, 0.2)
    uv, vu = g["grid_uv"], g["grid_vu"]
    assert uv.shape == vu.shape == (2 * n + 1, 2 * n + 1, 3)
    # [i, j]: i steps along U, j along V; at j = n (no V step) both are the U line, at
    # i = n both the V line
    np.testing.assert_allclose(uv[:, n], vu[:, n], atol=1e-12)
    np.testing.assert_allclose(uv[n, :], vu[n, :], atol=1e-12)
    np.testing.assert_allclose(g["gap"][:, n], 0.0, atol=1e-12)
    np.testing.assert_allclose(uv[n, n], mesh.barycenters[seed], atol=1e-15)
    # which is which: the U line (the rotation about x) keeps x, the V line (∇z) does not
    x = uv[:, :, 0]
    assert np.ptp(x[:, n]) < 0.01 < np.ptp(x[n, :])
    # spacing is flow time: a step of the U line is a chord of 0.2 |U| = 0.2 sqrt(1 - x²)
    r = np.sqrt(1.0 - x[n, n] ** 2)
    np.testing.assert_allclose(np.linalg.norm(np.diff(uv[:, n], axis=0), axis=1),
                               2 * r * np.sin(0.1), rtol=0.06)  # measured 0.9-4.5 %
    assert np.nanmax(g["gap"]) > 0.02  # off the axes the two orders disagree
    assert 0.15 < g["cell"] < 0.25
    assert len(g["iso_u"]) == len(g["iso_v"]) == 2 * n + 1


def test_grid_inputs_are_refused():
    basis, U = _case()
    mesh = basis.mesh
    for seed in (-1, mesh.n_faces):
        with pytest.raises(ValueError, match="seed_face must be in 0..319"):
            pz.grid_lines(mesh, U, U, seed)
    for n_lines, spacing in ((0, 0.1), (2, 0.0), (2, -0.1)):
        with pytest.raises(ValueError, match="n_lines >= 1 and spacing > 0"):
            pz.grid_lines(mesh, U, U, 0, n_lines, spacing)


def test_bracket_energy_default_scalar_basis_has_100_functions():
    mesh = covder.shapes.icosphere(2)
    _, U = _case()
    # a rough field, so that every scalar function up to the 101st changes the bracket
    V = mesh.project_to_faces(np.random.default_rng(3).normal(size=(mesh.n_faces, 3)))
    default = pz.bracket_energy(mesh, U, V)
    assert default == pz.bracket_energy(mesh, U, V, covder.ScalarBasis(mesh, 100))
    for n in (99, 101):
        assert default[0] != pytest.approx(pz.bracket_energy(mesh, U, V, n)[0], rel=1e-9)


def test_the_commuting_field_is_its_coefficients_with_the_chosen_sign():
    basis, U = _case()
    mesh = basis.mesh
    # the energy is even in U, so one of U and -U has its minimiser's sign flipped
    for lam, W in ((0.0, U), (0.0, -U), (1.0, U), (1.0, -U)):
        r = pz.commuting_field(basis, W, lam)
        np.testing.assert_allclose(r.field, basis.field(r.coefficients), atol=1e-15)
        # the sign: positive flux against the rotated field
        JU = np.cross(mesh.face_normals, W)
        assert np.sum(mesh.face_areas * np.einsum("fc,fc->f", r.field, JU)) > 0


def test_iso_lines_are_continuous_and_the_cell_is_both_directions_mean_step():
    basis, U = _case()
    mesh = basis.mesh
    # V = ∇z / 2: its steps are shorter than U's (the rotation about x)
    V = 0.5 * an.sample_face_field(mesh, an.UNIT_SPHERE,
                                   an.linear_gradient_field((0.0, 0.0, 1.0)))
    seed = int(np.argmin(np.linalg.norm(mesh.barycenters - [0.5, 0.7, 0.4], axis=1)))
    g = pz.grid_lines(mesh, U, V, seed, 2, 0.2)
    uv, vu = g["grid_uv"], g["grid_vu"]
    assert np.isfinite(uv).all() and np.isfinite(vu).all()  # every line ran its time
    # each iso line is one polyline from its sample's -n s flow to its +n s flow: its
    # ends are the grid's ends of that line (iso_u: uv[q, ±n]; iso_v: vu[±n, q])
    for q, (points, faces) in enumerate(g["iso_u"]):
        np.testing.assert_allclose(points[[0, -1]], uv[q, [0, -1]], atol=1e-12)
        assert len(faces) == len(points)
    for q, (points, _) in enumerate(g["iso_v"]):
        np.testing.assert_allclose(points[[0, -1]], vu[[0, -1], q], atol=1e-12)
    along_u = np.linalg.norm(np.diff(uv, axis=0), axis=2)
    along_v = np.linalg.norm(np.diff(uv, axis=1), axis=2)
    assert abs(np.nanmean(along_u) - np.nanmean(along_v)) > 0.02  # the speeds differ
    assert g["cell"] == pytest.approx(np.nanmean(np.concatenate(
        [along_u.ravel(), along_v.ravel()])), rel=1e-12)
