"""covder.curvature's ShapeOperator from a Jacobian built by hand (issue 23: the module's
own tests catch its mutants): principal curvatures and directions, their sign and
handedness, the asymmetry, H, K, the tensor and S(U) are read back from a known
per-face tensor ``k1 d1 d1ᵀ + k2 d2 d2ᵀ + c (d1 d2ᵀ - d2 d1ᵀ) + (normal part)``; and the
vertex normals of a sphere mesh with irregular triangles (Max's weights are exact for
any mesh inscribed in a sphere). Small meshes only (icosphere 1, 80 faces).
"""

from __future__ import annotations

import numpy as np

from covder import shapes
from covder.apps.curvature import ShapeOperator, vertex_normals
from covder.core.operators import face_frames


def _known(mesh, k1, k2, c=0.0, phi=0.4):
    """A per-face Jacobian with principal directions at angle phi in the face frame."""
    E = face_frames(mesh)  # (F, 2, 3)
    n = mesh.face_normals
    d1 = np.cos(phi) * E[:, 0] + np.sin(phi) * E[:, 1]
    d2 = np.cross(n, d1)
    outer = np.einsum
    J = (k1 * outer("fi,fj->fij", d1, d1) + k2 * outer("fi,fj->fij", d2, d2)
         + c * (outer("fi,fj->fij", d1, d2) - outer("fi,fj->fij", d2, d1))
         + 0.7 * outer("fi,fj->fij", n, d1))  # a normal component the frame ignores
    return E, d1, d2, J


def test_principal_curvatures_directions_and_asymmetry_of_a_known_tensor():
    mesh = shapes.icosphere(1)
    E, d1, d2, J = _known(mesh, 2.0, -0.5, c=0.3)
    S = ShapeOperator.from_jacobian(mesh, J, E, 12)
    np.testing.assert_allclose(S.k1, 2.0, atol=1e-13)
    np.testing.assert_allclose(S.k2, -0.5, atol=1e-13)
    np.testing.assert_allclose(S.mean_curvature, 0.75, atol=1e-13)
    np.testing.assert_allclose(S.gaussian_curvature, -1.0, atol=1e-13)
    # d1 up to sign, with its largest component positive; d2 = n × d1
    sign = np.sign(np.einsum("fc,fc->f", S.d1, d1))
    np.testing.assert_allclose(S.d1, sign[:, None] * d1, atol=1e-13)
    big = S.d1[np.arange(mesh.n_faces), np.argmax(np.abs(S.d1), axis=1)]
    assert np.all(big > 0)
    np.testing.assert_allclose(S.d2, np.cross(mesh.face_normals, S.d1), atol=1e-15)
    # in the frame, M = [[k1 c2 + k2 s2, ...]]: the antisymmetric part 2c over ‖M‖
    M = np.einsum("fac,fcd,fbd->fab", E, J, E)
    norm = np.linalg.norm(M, axis=(1, 2))
    np.testing.assert_allclose(S.asymmetry, 2 * 0.3 / norm, rtol=1e-12)
    np.testing.assert_allclose(norm, np.sqrt(4.0 + 0.25 + 2 * 0.09), rtol=1e-12)
    # the symmetrised tensor, ambient: k1 d1 d1ᵀ + k2 d2 d2ᵀ
    T = 2.0 * np.einsum("fi,fj->fij", d1, d1) - 0.5 * np.einsum("fi,fj->fij", d2, d2)
    np.testing.assert_allclose(S.tensor, T, atol=1e-13)
    # S(U) = P J U: unsymmetrised, the normal part removed
    U = d1 + 2.0 * d2
    want = 2.0 * d1 - 0.3 * d2 + 2.0 * (-0.5 * d2 + 0.3 * d1)
    np.testing.assert_allclose(S.apply(U), want, atol=1e-13)
    assert S.n_scalar == 12 and S.jacobian is J


def test_zero_tensor_has_zero_asymmetry_not_nan():
    mesh = shapes.icosphere(1)
    E, _, _, J = _known(mesh, 1.0, 1.0)
    J[:5] = 0.0  # a flat patch: S = 0 there
    S = ShapeOperator.from_jacobian(mesh, J, E, None)
    assert np.all(np.isfinite(S.asymmetry)) and np.all(S.asymmetry[:5] == 0.0)
    np.testing.assert_allclose(S.k1[:5], 0.0, atol=1e-15)
    np.testing.assert_allclose(S.asymmetry[5:], 0.0, atol=1e-15)
    assert S.n_scalar is None


def test_a_left_handed_tensor_order_is_read_correctly():
    # k2 > k1 as given: from_jacobian still returns k1 >= k2 and d1 along the larger one
    mesh = shapes.icosphere(1)
    E, d1, d2, J = _known(mesh, -1.0, 3.0, phi=1.1)
    S = ShapeOperator.from_jacobian(mesh, J, E, None)
    np.testing.assert_allclose(S.k1, 3.0, atol=1e-13)
    np.testing.assert_allclose(S.k2, -1.0, atol=1e-13)
    np.testing.assert_allclose(np.abs(np.einsum("fc,fc->f", S.d1, d2)), 1.0, atol=1e-13)


def test_vertex_normals_exact_on_an_irregular_inscribed_mesh():
    mesh = shapes.jittered_sphere(2)
    r = np.linalg.norm(mesh.vertices, axis=1)
    assert np.ptp(r) < 1e-12  # the jitter moves vertices along the sphere
    x = mesh.vertices / r[:, None]
    assert np.abs(vertex_normals(mesh) - x).max() < 1e-12
    # an area-weighted average is not exact on it: Max's weights matter
    w = np.zeros((mesh.n_vertices, 3))
    for k in range(3):
        np.add.at(w, mesh.faces[:, k], mesh.face_areas[:, None] * mesh.face_normals)
    w /= np.linalg.norm(w, axis=1, keepdims=True)
    assert np.abs(w - x).max() > 1e-3
    # scaling the mesh does not change the normals
    big = type(mesh)(3.0 * mesh.vertices, mesh.faces)
    np.testing.assert_allclose(vertex_normals(big), vertex_normals(mesh), atol=1e-14)
