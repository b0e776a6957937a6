"""covder.design's solvers on given energy forms (issue 23: the module's own tests catch its
mutants): with diagonal forms the minimisers and their energies are known exactly, so
the negative-energy floor, the represented-mass guard, the signs, the weights of every
term and the boundary alignment are each checked against a value computed by hand.

Small meshes only: VectorBasis(icosphere(2), 8) and VectorBasis(hemisphere(2), 8) with
20 scalar functions (0.1 s each).
"""

from __future__ import annotations

import functools
import logging

import numpy as np
import pytest

import covder
from covder import shapes
from covder.apps import design
from covder.reduced.energies import EnergyMatrices


@functools.cache
def _basis(shape: str = "icosphere") -> covder.VectorBasis:
    mesh = shapes.icosphere(2) if shape == "icosphere" else shapes.hemisphere(2)
    return covder.VectorBasis(mesh, 8, n_scalar=20)


def _diag(values, **others):
    """EnergyMatrices with the given diagonal forms (the others the identity)."""
    k = len(values)
    forms = {"dirichlet": np.diag(values), "killing": np.eye(k), "antisymmetric": np.eye(k),
             "represented": np.eye(k)}
    forms.update({name: np.diag(v) for name, v in others.items()})
    return EnergyMatrices(n_scalar=20, **forms)


def _floor(basis):
    """5 % of 4π / area: the most negative energy accepted as discretisation error."""
    return 0.05 * 4.0 * np.pi / basis.mesh.total_area


def test_minimisers_of_diagonal_forms_are_the_basis_fields_with_positive_signs():
    basis = _basis()
    values = np.array([3.0, 0.5, 2.0, 1.0, 4.0, 5.0, 6.0, 7.0])
    fields, w = design.smoothest_fields(basis, 3, energies=_diag(values))
    np.testing.assert_allclose(w, [0.5, 1.0, 2.0], atol=1e-14)
    # the largest coefficient made positive: +Ψ_1, +Ψ_3, +Ψ_2 (never -Ψ_i)
    np.testing.assert_allclose(fields, basis.fields[[1, 3, 2]], atol=1e-14)
    assert design.smoothest_fields(basis, 8, energies=_diag(values))[1].size == 8
    for bad in (0, 9):
        with pytest.raises(ValueError, match="count must be in 1..8"):
            design.smoothest_fields(basis, bad, energies=_diag(values))
    with pytest.raises(ValueError, match="energies are for 7 fields, basis has 8"):
        design.smoothest_fields(basis, 1, energies=_diag(values[:7]))


def test_negative_energy_floor_is_five_percent_of_4pi_over_the_area():
    basis = _basis()
    f = _floor(basis)
    rest = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0]
    _, w = design.smoothest_fields(basis, 1, energies=_diag([-0.9 * f, *rest]))
    assert w[0] == pytest.approx(-0.9 * f)  # consistency error of the Bochner form: kept
    with pytest.raises(ValueError, match="minimiser 0 has negative energy"):
        design.smoothest_fields(basis, 1, energies=_diag([-1.1 * f, *rest]))
    # the same floor for each solver
    with pytest.raises(ValueError, match="killing_fields: minimiser 0 has negative"):
        design.killing_fields(basis, 1, energies=_diag(np.ones(8), killing=[-1.1 * f, *rest]))
    with pytest.raises(ValueError, match="as_gradient_fields: minimiser 0 has negative"):
        design.as_gradient_fields(basis, 1, smoothness=0.0,
                                  energies=_diag(np.ones(8), antisymmetric=[-1.1 * f, *rest]))


def test_represented_mass_guard_and_its_boundary():
    basis = _basis()
    values = np.arange(1.0, 9.0)
    rep = np.ones(8)
    rep[0] = 0.8  # exactly the default bound: accepted
    _, w = design.smoothest_fields(basis, 1, energies=_diag(values, represented=rep))
    assert w[0] == 1.0
    rep[1] = 0.5  # the second minimiser is half represented: refused when asked for
    with pytest.raises(ValueError, match=r"minimiser 1 \(energy 2\) has only 0.500"):
        design.smoothest_fields(basis, 2, energies=_diag(values, represented=rep))
    design.smoothest_fields(basis, 2, energies=_diag(values, represented=rep),
                            min_represented=0.5)


def test_each_solver_minimises_its_own_weighted_form():
    basis = _basis()
    D = np.arange(1.0, 9.0)
    K = D[::-1].copy()  # the Killing energy orders the fields the other way
    A = np.array([5.0, 5.0, 1.0, 5.0, 5.0, 5.0, 5.0, 0.9])
    E = _diag(D, killing=K, antisymmetric=A)
    assert design.killing_fields(basis, 1, energies=E)[1][0] == 1.0  # field 7
    np.testing.assert_allclose(design.killing_fields(basis, 1, energies=E)[0][0],
                               basis.fields[7], atol=1e-14)
    # as_gradient: antisymmetric + smoothness × dirichlet (+ weight × symmetry)
    _, w = design.as_gradient_fields(basis, 1, smoothness=0.1, energies=E)
    assert w[0] == pytest.approx(1.0 + 0.1 * 3.0)  # field 2: 1.3 against 0.9 + 0.8 = 1.7
    S = np.diag([0, 0, 10.0, 0, 0, 0, 0, 0])
    _, w = design.as_gradient_fields(basis, 1, smoothness=0.1, symmetry=S,
                                     symmetry_weight=0.5, energies=E)
    assert w[0] == pytest.approx(0.9 + 0.1 * 8.0)  # field 2 now costs 6.3
    with pytest.raises(ValueError, match=r"symmetry must be \(8, 8\)"):
        design.as_gradient_fields(basis, 1, symmetry=np.eye(3), symmetry_weight=1.0,
                                  energies=E)
    with pytest.raises(ValueError, match="symmetry_weight"):
        design.as_gradient_fields(basis, 1, symmetry_weight=-1.0, symmetry=S, energies=E)


def test_boundary_alignment_is_the_normal_flux_squared_on_the_boundary():
    basis = _basis("hemisphere")
    mesh = basis.mesh
    B = design.boundary_alignment_matrix(basis)
    np.testing.assert_array_equal(B, B.T)
    a = np.random.default_rng(2).normal(size=basis.size)
    V = basis.field(a)
    f, nu = mesh.boundary_edge_normals()
    flux = np.einsum("ec,ec->e", V[f], nu)
    assert a @ B @ a == pytest.approx(np.sum(mesh.edge_lengths[mesh.boundary_edges] * flux**2),
                                      rel=1e-12)
    assert np.linalg.eigvalsh(B).min() > -1e-12 and np.abs(B).max() > 0.1
    # the penalty enters the smoothest fields' form with its weight
    E = _diag(np.arange(1.0, 9.0))
    _, w = design.smoothest_fields(basis, 8, energies=E, alignment=2.0)
    np.testing.assert_allclose(w, np.linalg.eigvalsh(np.diag(np.arange(1.0, 9.0)) + 2.0 * B),
                               rtol=1e-12)
    _, w0 = design.smoothest_fields(basis, 8, energies=E, alignment=0.0)
    np.testing.assert_array_equal(w0, np.arange(1.0, 9.0))
    with pytest.raises(ValueError, match="alignment must be >= 0"):
        design.smoothest_fields(basis, 1, energies=E, alignment=-1.0)
    with pytest.raises(ValueError, match="needs an open mesh"):
        design.boundary_alignment_matrix(_basis())


def test_norm_deviation_by_hand():
    mesh = shapes.icosphere(1)
    V = np.zeros((mesh.n_faces, 3))
    V[:, 0] = 1.0
    assert design.norm_deviation(mesh, V) == 0.0
    V[::2, 0] = 3.0  # norms 3 and 1 on area fractions p and 1 - p
    p = mesh.face_areas[::2].sum() / mesh.total_area
    mean = 3 * p + (1 - p)
    std = np.sqrt(p * (3 - mean) ** 2 + (1 - p) * (1 - mean) ** 2)
    assert design.norm_deviation(mesh, V) == pytest.approx(std / mean, rel=1e-12)
    assert design.norm_deviation(mesh, -2.0 * V) == pytest.approx(std / mean, rel=1e-12)


def test_constant_norm_fields_stopping_and_guards(caplog):
    basis = _basis()
    E = design.energy_matrices(basis)
    with caplog.at_level(logging.WARNING, logger="covder.apps.design"):
        r = design.constant_norm_fields(basis, energies=E, max_iterations=1)
    assert not r.converged and r.iterations == 1 and r.objective.size == 2
    assert any("no convergence in 1 iterations" in rec.getMessage() for rec in caplog.records)
    full = design.constant_norm_fields(basis, energies=E)
    assert full.converged and 1 < full.iterations < 2000
    # the unit-L² field of its coefficients, and the energies are of that field
    a = full.coefficients
    assert a @ a == pytest.approx(1.0)
    assert full.antisymmetric == pytest.approx(a @ E.antisymmetric @ a, rel=1e-12)
    assert full.dirichlet == pytest.approx(a @ E.dirichlet @ a, rel=1e-12)
    np.testing.assert_allclose(full.field, basis.field(a), atol=1e-14)
    for kwargs in ({"tol": 0.0}, {"max_iterations": 0}):
        with pytest.raises(ValueError, match="tol must be > 0 and max_iterations >= 1"):
            design.constant_norm_fields(basis, energies=E, **kwargs)
    with pytest.raises(ValueError, match="smoothness"):
        design.constant_norm_fields(basis, energies=E, smoothness=-1.0)
    with pytest.raises(ValueError, match="start"):
        design.constant_norm_fields(basis, energies=E, start=np.ones(3))
    # a start: the same fixed point as from the default start (the smoothest gradient)
    again = design.constant_norm_fields(basis, energies=E, start=full.coefficients)
    assert again.converged and again.iterations < full.iterations
    low = EnergyMatrices(E.dirichlet, E.killing, E.antisymmetric, 0.5 * E.represented, 20)
    with pytest.raises(ValueError, match="constant_norm_fields: only 0.500"):
        design.constant_norm_fields(basis, energies=low, start=full.coefficients)


def test_window_curvature_is_the_cumulative_turning_over_windows_by_hand():
    from covder.core import flowlines
    from covder.shapes import analytic as an

    mesh = shapes.icosphere(2)
    U = an.sample_face_field(mesh, an.UNIT_SPHERE, an.rotation_field((0.0, 0.0, 1.0)))
    seed = int(np.argmin(np.linalg.norm(mesh.barycenters - [0.8, 0.0, 0.6], axis=1)))
    lines = flowlines.trace(mesh, U, [seed], None, 400, stop_on_return=True)
    w = 0.3
    row = design.geodesic_curvature(mesh, lines, window=w).iloc[0]
    th, L, _ = design.turning_angles(mesh, lines.lines[0], lines.faces[0])
    s = np.cumsum(L) - 0.5 * L  # each turn at the middle of its two segments

    def turned(x):  # the turning of every turn at or before arc length x
        return th[s <= x].sum()

    starts = np.arange(0.0, L.sum() - w + 1e-12, 0.5 * w)
    want = np.mean([abs(turned(a + w) - turned(a)) / w for a in starts])
    assert row["window_curvature"] == pytest.approx(want, rel=1e-12)
    assert row["turns"] == th.size and row["length"] == pytest.approx(L.sum())
    assert row["net_curvature"] == pytest.approx(abs(th.sum()) / L.sum())
    # κ_g = cot(colatitude) = 0.75 at z = 0.6: measured 0.84 on 320 faces
    assert 0.5 < row["window_curvature"] < 1.0
    # excluding the faces of the first half of the line splits it: shorter runs
    ex = np.zeros(mesh.n_faces, dtype=bool)
    ex[lines.faces[0][: len(lines.faces[0]) // 2]] = True
    parts = design.geodesic_curvature(mesh, lines, exclude=ex, window=w)
    assert parts["length"].sum() < L.sum()


def test_rotate_into_is_the_minimal_rotation_at_any_angle():
    from scipy.spatial.transform import Rotation

    rng = np.random.default_rng(4)
    n_from = rng.normal(size=(50, 3))
    n_to = rng.normal(size=(50, 3))
    n_from /= np.linalg.norm(n_from, axis=1)[:, None]
    n_to /= np.linalg.norm(n_to, axis=1)[:, None]
    d = rng.normal(size=(50, 3))
    got = design.rotate_into(d, n_from, n_to)
    # the rotation about n_from × n_to by the angle between them (a second construction)
    axis = np.cross(n_from, n_to)
    angle = np.arctan2(np.linalg.norm(axis, axis=1), np.einsum("ij,ij->i", n_from, n_to))
    R = Rotation.from_rotvec(axis / np.linalg.norm(axis, axis=1)[:, None] * angle[:, None])
    np.testing.assert_allclose(got, R.apply(d), atol=1e-13)
    np.testing.assert_allclose(design.rotate_into(n_from, n_from, n_to), n_to, atol=1e-13)


def test_turning_of_a_single_segment_is_empty():
    mesh = _basis().mesh
    p = mesh.barycenters[:2]
    for points in (p, p[:1], np.vstack([p, p[1:]])):  # one segment (and a repeated point)
        out = design.turning_angles(mesh, points, np.zeros(len(points) - 1, dtype=np.int64))
        assert [a.shape for a in out] == [(0,), (0,), (0,)]
        assert out[2].dtype == np.int64


def test_the_solvers_options_are_keyword_only():
    basis = _basis()
    with pytest.raises(TypeError):
        design.as_gradient_fields(basis, 1, 1e-2)
    with pytest.raises(TypeError):
        design.constant_norm_fields(basis, 1e-2)
