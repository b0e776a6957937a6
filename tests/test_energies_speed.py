"""The P1 vertex-space assembly of the design energies and of D̃_U (issue 26 item 3)
against the face formulas it replaces: the reduced directional derivative
``Φᵀ A ⟨U, ∇Φ⟩``, the energy matrices from the face Jacobian ``J = Φ B`` and the
frames' 2 × 2 matrices (einsum, as before), and neither forms the (V, N) vertex
functions (a triangular solve on every access)."""

import numpy as np
import pytest

import covder
from covder.core.operators import face_frames
from covder.reduced import energies, operators


@pytest.fixture(scope="module")
def p1_basis():
    mesh = covder.shapes.jittered_sphere(3, seed=1)  # P1 (obtuse faces), 1,280 faces
    scalar = covder.ScalarBasis(mesh, 40)
    assert scalar.construction == "p1"
    return covder.VectorBasis(mesh, 30, scalar=scalar)


def _rel(A, B):
    return float(np.abs(A - B).max() / np.abs(B).max())


def test_p1_directional_matrix_is_the_face_formula(p1_basis):
    sb = p1_basis.scalar
    mesh = sb.mesh
    U = mesh.project_to_faces(np.cross(mesh.barycenters, [0.36, 0.48, 0.8]))
    U += mesh.project_to_faces(np.tile([0.0, 0.3, 0.1], (mesh.n_faces, 1)))  # not Killing
    g = operators.scalar_gradients(sb)  # (F, 3, N) through the vertex functions
    ref = sb.functions.T @ (mesh.face_areas[:, None] * np.einsum("fdn,fd->fn", g, U))
    assert _rel(operators.reduced_directional_matrix(sb, U), ref) < 1e-12
    c = np.random.default_rng(1).normal(size=(sb.size, 3))
    assert _rel(operators.scalar_gradients(sb, c), np.einsum("fdn,nr->fdr", g, c)) < 1e-12


def test_p1_energy_matrices_are_the_face_jacobians(p1_basis):
    basis = p1_basis
    sb, mesh = basis.scalar, basis.mesh
    a = mesh.face_areas
    g = operators.scalar_gradients(sb)
    Dh = np.einsum("fn,fdm->dnm", sb.functions * a[:, None], g)
    comp = basis.component_coefficients()
    B = np.concatenate([Dh[d] @ comp[c] for c in range(3) for d in range(3)], axis=1)
    J = (sb.functions @ B).reshape(mesh.n_faces, 3, 3, -1)  # [f, c, d, i]
    e = face_frames(mesh)
    M = np.einsum("fbc,fcdi,fad->abfi", e, J, e)  # M[a, b] = ⟨e_b, J e_a⟩
    gram = lambda X, Y: X.T @ (a[:, None] * Y)  # noqa: E731
    P, Q = M[0, 1] + M[1, 0], M[0, 1] - M[1, 0]
    dirichlet = sum(gram(M[i, j], M[i, j]) for i in range(2) for j in range(2))
    E = energies.energy_matrices(basis)
    assert _rel(E.dirichlet, dirichlet) < 1e-12
    assert _rel(E.killing, 4 * gram(M[0, 0], M[0, 0]) + 4 * gram(M[1, 1], M[1, 1])
                + 2 * gram(P, P)) < 1e-12
    assert _rel(E.antisymmetric, 2 * gram(Q, Q)) < 1e-12
    # the face route (a chunk whose corners are scattered) gives the same matrices
    share = energies.VERTEX_SHARE
    try:
        energies.VERTEX_SHARE = 0.0
        F = energies.energy_matrices(basis, chunk=333)
    finally:
        energies.VERTEX_SHARE = share
    assert _rel(F.dirichlet, E.dirichlet) < 1e-12
    assert _rel(F.killing, E.killing) < 1e-12


def test_the_vertex_functions_are_not_formed(p1_basis, monkeypatch):
    basis = p1_basis
    mesh = basis.mesh
    E = energies.energy_matrices(basis)
    U = basis.field(np.linspace(1.0, 2.0, basis.size))
    C = covder.nabla_u_matrix(basis, U)
    e = energies.field_energies(mesh, U, basis.scalar)

    def refuse(self):
        raise AssertionError("vertex_functions formed")

    monkeypatch.setattr(covder.ScalarBasis, "vertex_functions", property(refuse))
    assert np.array_equal(energies.energy_matrices(basis).dirichlet, E.dirichlet)
    assert np.array_equal(covder.nabla_u_matrix(basis, U), C)
    assert energies.field_energies(mesh, U, basis.scalar) == e
