"""covder.reduced.operators in both constructions and at full resolution: the sphere's
rotation field transports itself to −(x, y, 0) (its covariant derivative along
itself), ∇̃_V a = ∇̃_U b for U = Σ a Ψ, V = Σ b Ψ, the Lie bracket [U, U] = 0, and the
P1 scalar gradients are those of the vertex functions."""

import numpy as np
import pytest

import covder
from covder.core import dec
from covder.reduced import operators


def _rotation(mesh):
    return mesh.project_to_faces(np.cross(mesh.barycenters, [0.0, 0.0, 1.0]))


@pytest.mark.parametrize("construction", ["hodge", "p1"])
def test_the_rotation_derivative_along_itself(icosphere, construction):
    mesh = icosphere(2)
    U = _rotation(mesh)
    exact = -mesh.project_to_faces(mesh.barycenters * [1.0, 1.0, 0.0])
    sb = covder.ScalarBasis(mesh, 30, construction=construction)
    W = operators.covariant_derivative(mesh, U, U, n_scalar=sb)
    # measured on icosphere(2), N_f = 30: relative error 3.4 % (hodge), 0.22 % (p1);
    # on icosphere(3) 1.5 % and 0.05 %
    tol = 0.05 if construction == "hodge" else 0.01
    assert np.linalg.norm(W - exact) < tol * np.linalg.norm(exact)
    assert np.abs(np.einsum("fc,fc->f", W, mesh.face_normals)).max() < 1e-12  # tangent
    # full resolution: 12 % on icosphere(2), 8 % on icosphere(3)
    W0 = operators.covariant_derivative(mesh, U, U, n_scalar=None)
    assert np.linalg.norm(W0 - exact) < 0.15 * np.linalg.norm(exact)


def test_p1_scalar_gradients_are_the_vertex_functions_gradients(icosphere):
    mesh = icosphere(2)
    sb = covder.ScalarBasis(mesh, 12, construction="p1")
    g = operators.scalar_gradients(sb)
    want = (dec.p1_gradient(mesh) @ sb.vertex_functions).reshape(mesh.n_faces, 3, 12)
    np.testing.assert_allclose(g, want, atol=1e-13)
    assert np.abs(g[:, :, 0]).max() < 1e-10  # the constant
    c = np.linspace(-1, 1, 12)
    np.testing.assert_allclose(operators.scalar_gradients(sb, c[:, None])[:, :, 0], want @ c,
                               atol=1e-13)
    D = operators.reduced_directional_matrix(sb, _rotation(mesh))
    assert np.abs(D[:, 0]).max() < 1e-12
    # a divergence-free U: D_U is skew-adjoint (measured ‖D + Dᵀ‖ / ‖D‖ = 6e-16)
    assert np.linalg.norm(D + D.T) < 1e-10 * np.linalg.norm(D)


@pytest.mark.parametrize("n_scalar", [None, 20])
def test_nabla_v_is_nabla_u_read_the_other_way(icosphere, n_scalar):
    mesh = icosphere(2)
    basis = covder.VectorBasis(mesh, 8, n_scalar=n_scalar)
    a, b = np.linspace(1.0, 2.0, 8), np.linspace(-1.0, 1.0, 8)
    U, V = basis.field(a), basis.field(b)
    G = operators.nabla_v_matrix(basis, V)
    Cu = operators.nabla_u_matrix(basis, U)
    np.testing.assert_allclose(G @ a, Cu @ b, atol=1e-12 * np.linalg.norm(Cu))
    B = operators.lie_bracket_matrix(basis, U)
    assert np.linalg.norm(B @ a) < 1e-12 * np.linalg.norm(B)
    # ∇̃_U V against the field-level derivative, projected on the basis
    W = operators.covariant_derivative(mesh, U, V, n_scalar=basis.scalar)
    if n_scalar is None:
        np.testing.assert_allclose(Cu @ b, basis.coefficients(W), atol=1e-10)
