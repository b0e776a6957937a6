"""covder.reduced.energies against analytic values on the unit sphere: a rotation
(Killing: Dirichlet 1, Killing 0, as-gradient 4 per unit ∫|V|²) and the gradient of
z (Hess z = −z g: Dirichlet 1, Killing 4, as-gradient 0); the matrices' Rayleigh
quotients equal the field energies; Gauss–Bonnet for the curvature density; the
size rule's message; weights; truncation."""

import numpy as np
import pytest

import covder
from covder.reduced import energies


def _fields(mesh):
    rot = mesh.project_to_faces(np.cross(mesh.barycenters, [0.0, 0.0, 1.0]))
    grad = mesh.project_to_faces(np.tile([0.0, 0.0, 1.0], (mesh.n_faces, 1)))
    return rot, grad


@pytest.mark.parametrize("reduced", [False, True])
def test_field_energies_of_the_sphere_killing_and_gradient_fields(icosphere,
                                                                  sphere_scalar_basis, reduced):
    mesh = icosphere(3)
    sb = sphere_scalar_basis(3, 100) if reduced else None
    rot, grad = _fields(mesh)
    # measured on icosphere(3): within 2.3 % of the analytic values (full resolution:
    # rotation 1.010 / 0.018 / 4.023, gradient 1.007 / 4.029 / 1e-29)
    e = energies.field_energies(mesh, rot, sb)
    assert e["dirichlet"] == pytest.approx(1.0, rel=0.02)
    assert e["killing"] < 0.025
    assert e["antisymmetric"] == pytest.approx(4.0, rel=0.02)
    assert e["represented"] == pytest.approx(1.0, abs=1e-4 if reduced else 0)
    e = energies.field_energies(mesh, grad, sb)
    assert e["dirichlet"] == pytest.approx(1.0, rel=0.02)
    assert e["killing"] == pytest.approx(4.0, rel=0.02)
    assert e["antisymmetric"] < 1e-4
    # chunks change nothing but the summation order
    e2 = energies.field_energies(mesh, grad, sb, chunk=97)
    assert e2 == pytest.approx(e, rel=1e-12, abs=1e-15)


@pytest.mark.parametrize("reduced", [False, True])
def test_energy_matrices_rayleigh_quotients_are_the_field_energies(icosphere,
                                                                   sphere_scalar_basis,
                                                                   reduced, rng):
    mesh = icosphere(2)
    sb = sphere_scalar_basis(2, 40) if reduced else None
    basis = covder.VectorBasis(mesh, 12, scalar=sb, n_scalar=None if sb is None else 40)
    E = energies.energy_matrices(basis, chunk=101)
    assert E.size == 12 and E.n_scalar == (40 if reduced else None)
    for name in ("dirichlet", "killing", "antisymmetric", "represented"):
        M = getattr(E, name)
        assert np.array_equal(M, M.T)
    for _ in range(2):
        a = rng.standard_normal(12)
        V = basis.field(a)
        mass = float(np.sum(mesh.face_areas[:, None] * V * V))
        e = energies.field_energies(mesh, V, sb)
        for name in ("dirichlet", "killing", "antisymmetric", "represented"):
            assert a @ getattr(E, name) @ a / mass == pytest.approx(e[name], rel=1e-9), name
    # the pointwise identity |∇V|² = (|∇V + ∇Vᵀ|² + |∇V − ∇Vᵀ|²) / 4
    np.testing.assert_allclose(E.dirichlet, 0.25 * (E.killing + E.antisymmetric), atol=1e-10)
    # weights multiply the area of the energies, not the represented mass
    W = energies.energy_matrices(basis, weights=np.full(mesh.n_faces, 2.0))
    np.testing.assert_allclose(W.dirichlet, 2 * E.dirichlet, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(W.represented, E.represented, rtol=1e-12, atol=1e-14)
    with pytest.raises(ValueError, match="non-negative"):
        energies.energy_matrices(basis, weights=np.full(mesh.n_faces, -1.0))
    T = E.truncated(5)
    assert T.size == 5 and np.array_equal(T.killing, E.killing[:5, :5])
    assert np.array_equal(T.represented, E.represented[:5, :5])
    with pytest.raises(ValueError, match="unknown energy 'bochner'"):
        E.energy("bochner")


def test_curvature_density_is_one_on_the_unit_sphere_and_gauss_bonnet_exact(icosphere):
    mesh = icosphere(3)
    kappa = energies.curvature_density(mesh)
    assert np.sum(mesh.face_areas * kappa) == pytest.approx(4 * np.pi, rel=1e-13)
    assert np.abs(kappa - 1.0).max() < 0.06  # measured 1.0014 … 1.0505


def test_the_size_rule_names_the_bound():
    energies.check_sizes(56, 20)
    energies.check_sizes(10**6, None)
    with pytest.raises(ValueError, match=r"N_D >= 3 \(N_f - 1\) = 57 gives.*use N_f > 20"):
        energies.check_sizes(57, 20)


def test_the_energy_form_follows_the_basis_and_bochner_is_analytic_on_the_sphere(icosphere):
    hemi = covder.shapes.hemisphere(2)
    assert energies.energy_form(covder.VectorBasis(hemi, 4, n_scalar=None)) == "bochner"
    normal = covder.VectorBasis(hemi, 4, n_scalar=None, boundary="normal")
    assert energies.energy_form(normal) == "pointwise"
    with pytest.raises(ValueError, match="needs boundary='tangential'"):
        energies.bochner_energy_matrices(normal)
    sphere = icosphere(2)
    hodge = covder.VectorBasis(sphere, 6, n_scalar=None, construction="hodge")
    assert energies.energy_form(hodge) == "pointwise"
    with pytest.raises(ValueError, match="needs a P1 VectorBasis"):
        energies.bochner_energy_matrices(hodge)
    torus = covder.VectorBasis(covder.shapes.torus(0), 4, n_scalar=None, construction="p1")
    with pytest.raises(ValueError, match="harmonic fields"):
        energies.bochner_energy_matrices(torus)
    # the six ℓ = 1 fields of the unit sphere (K = 1, λ ≈ 2): gradients of x, y, z
    # (Dirichlet 1, as-gradient 0, Killing 4) and rotations (1, 4, 0); measured on
    # icosphere(2): Bochner Dirichlet 0.981 (1.9 %), the pointwise form at full
    # resolution 1.016 / 1.033 (3.3 %)
    p1 = covder.VectorBasis(sphere, 6, n_scalar=None, construction="p1")
    B = energies.bochner_energy_matrices(p1)
    ex = p1.kinds == 0
    np.testing.assert_allclose(np.diag(B.dirichlet), 1.0, rtol=0.025)
    np.testing.assert_allclose(np.diag(B.antisymmetric), np.where(ex, 0.0, 4.0), atol=0.08)
    np.testing.assert_allclose(np.diag(B.killing), np.where(ex, 4.0, 0.0), atol=0.08)
    assert np.array_equal(B.represented, np.eye(6)) and B.n_scalar is None
    np.testing.assert_allclose(B.killing, 4 * B.dirichlet - B.antisymmetric, atol=1e-12)
    P = energies.energy_matrices(p1)
    np.testing.assert_allclose(np.diag(P.dirichlet), 1.0, rtol=0.04)


def test_the_reduced_frame_dirichlet_form_of_the_sphere_fields(icosphere, sphere_scalar_basis):
    """The frame Dirichlet form with a scalar basis, for the rotation and ∇z on the unit
    sphere (analytic Dirichlet energy 1 per unit ∫|V|², in any orthonormal frame), in
    two frames. Measured at level 2, N_f = 40: 0.944 to 1.018 (the Parseval frame's
    0.981 and 1.014); 0.983 to 1.004 at level 3, N_f = 100."""
    mesh = icosphere(2)
    basis = covder.VectorBasis(mesh, 12, scalar=sphere_scalar_basis(2, 40), n_scalar=40)
    for d in ([0.3, 0.4, 1.0], [1.0, -0.2, 0.1]):
        E1 = mesh.project_to_faces(np.cross(mesh.barycenters, d))
        E1 /= np.linalg.norm(E1, axis=1, keepdims=True)
        Q = energies.frame_dirichlet_matrix(basis, E1)
        for V in _fields(mesh):
            a = basis.coefficients(V)
            W = basis.field(a)
            mass = float(np.sum(mesh.face_areas[:, None] * W * W))
            assert a @ Q @ a / mass == pytest.approx(1.0, rel=0.08)


@pytest.mark.parametrize("reduced", [False, True])
def test_weighted_energies_add_over_a_partition_of_the_surface(icosphere, sphere_scalar_basis,
                                                              reduced):
    """Weights that vanish on part of the surface (an indicator: allowed, non-negative)
    split each energy form: the northern and southern forms sum to the whole."""
    mesh = icosphere(2)
    sb = sphere_scalar_basis(2, 40) if reduced else None
    basis = covder.VectorBasis(mesh, 8, scalar=sb, n_scalar=None if sb is None else 40)
    north = (mesh.barycenters[:, 2] > 0).astype(float)
    E = energies.energy_matrices(basis)
    N = energies.energy_matrices(basis, weights=north)
    S = energies.energy_matrices(basis, weights=1.0 - north)
    for name in ("dirichlet", "killing", "antisymmetric"):
        np.testing.assert_allclose(getattr(N, name) + getattr(S, name), getattr(E, name),
                                   rtol=1e-10, atol=1e-12)
        assert np.abs(getattr(N, name)).max() > 0.1 * np.abs(getattr(E, name)).max()
