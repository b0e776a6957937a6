"""covder.fullres piece by piece against identities computed by hand (issue 23: the
module's own tests catch its mutants): the vertex frames, the frame lift, the skew part,
the P1 matrices, the masses (``I - QM = (I - M_L⁻¹M)²`` exactly), the conversions, the
norms, the spectral radius against a dense eigensolver and the Chebyshev exponential
over many turns. Small meshes only (icosphere 1-2, at most 162 vertices).
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

from covder.apps.fullres import (
    FullResolutionOperator,
    OperatorParts,
    corrected_inverse_mass,
    frame_blocks,
    full_resolution_advection,
    lumped_inverse_mass,
    p1_advection_matrices,
    skew_part,
    vertex_frames,
)
from covder.core.operators import face_frames
from covder.experiments.ablations import full_resolution_variant as variant
from covder.shapes import ellipsoid, icosphere


def _rotation(mesh, axis=(0.0, 0.3, 1.0)):
    return mesh.project_to_faces(np.cross(mesh.barycenters, axis))


def test_vertex_frames_are_orthonormal_right_handed_and_area_weighted():
    mesh = ellipsoid(1)
    n, B = vertex_frames(mesh)
    e1, e2 = B[..., 0], B[..., 1]
    np.testing.assert_allclose(np.linalg.norm(n, axis=1), 1.0, atol=1e-14)
    np.testing.assert_allclose(np.einsum("vc,vci->vi", n, B), 0.0, atol=1e-14)
    np.testing.assert_allclose(np.einsum("vci,vcj->vij", B, B),
                               np.broadcast_to(np.eye(2), (mesh.n_vertices, 2, 2)), atol=1e-14)
    np.testing.assert_allclose(np.cross(e1, e2), n, atol=1e-14)  # (e1, e2, n) right-handed
    # the area-weighted mean of the incident face normals, at vertex 0 by hand
    inc = np.flatnonzero(np.any(mesh.faces == 0, axis=1))
    m = mesh.face_areas[inc] @ mesh.face_normals[inc]
    np.testing.assert_allclose(n[0], m / np.linalg.norm(m), atol=1e-14)


def test_frame_blocks_are_s_ij_times_bi_transpose_bj():
    mesh = icosphere(1)
    B = vertex_frames(mesh)[1]
    rng = np.random.default_rng(0)
    S = sp.random(mesh.n_vertices, mesh.n_vertices, density=0.1, random_state=1, format="csr")
    T = frame_blocks(S, B).toarray()
    Sd = S.toarray()
    for i, j in [tuple(x) for x in np.argwhere(Sd != 0)[rng.choice(np.count_nonzero(Sd), 5)]]:
        np.testing.assert_allclose(T[2 * i:2 * i + 2, 2 * j:2 * j + 2],
                                   Sd[i, j] * B[i].T @ B[j], atol=1e-14)
    assert np.count_nonzero(T[:2, :2]) == 4 * (Sd[0, 0] != 0)


def test_skew_part_in_a_weighted_inner_product():
    rng = np.random.default_rng(1)
    C = sp.csr_matrix(rng.normal(size=(5, 5)))
    w = rng.uniform(0.5, 2.0, size=5)
    S = skew_part(C, w).toarray()
    W = np.diag(w)
    np.testing.assert_allclose(W @ S, -(W @ S).T, atol=1e-14)  # skew in <x, y>_w
    np.testing.assert_allclose(S, 0.5 * (C.toarray() - np.linalg.inv(W) @ C.toarray().T @ W),
                               atol=1e-14)
    np.testing.assert_allclose(skew_part(sp.csr_matrix(S), w).toarray(), S, atol=1e-14)
    with pytest.raises(ValueError, match="weights must be 5 positive"):
        skew_part(C, np.ones(4))


def test_p1_matrices_against_their_integrals():
    mesh = icosphere(1)
    U = _rotation(mesh)
    N, M = p1_advection_matrices(mesh, U)
    A = mesh.face_areas
    # M: ∫φ_kφ_l, so 1ᵀM1 = area and M1 = a third of the incident faces' area
    assert M.sum() == pytest.approx(mesh.total_area, rel=1e-13)
    vertex_area = np.zeros(mesh.n_vertices)
    for k in range(3):
        np.add.at(vertex_area, mesh.faces[:, k], A / 3.0)
    np.testing.assert_allclose(np.asarray(M.sum(axis=1)).ravel(), vertex_area, rtol=1e-13)
    np.testing.assert_allclose(M.diagonal(), 2 * vertex_area / 4, rtol=1e-13)  # A/6 per face
    # N: ∫φ_k ⟨U, ∇φ_l⟩: zero on constants; on the coordinate x, ∫φ_k U_x
    np.testing.assert_allclose(N @ np.ones(mesh.n_vertices), 0.0, atol=1e-15)
    ux = np.zeros(mesh.n_vertices)
    for k in range(3):
        np.add.at(ux, mesh.faces[:, k], A / 3.0 * U[:, 0])
    np.testing.assert_allclose(N @ mesh.vertices[:, 0], ux, atol=1e-14)


def test_corrected_inverse_mass_is_one_richardson_step():
    mesh = icosphere(1)
    M = p1_advection_matrices(mesh, np.zeros((mesh.n_faces, 3)))[1]
    L = lumped_inverse_mass(M, block=1)
    np.testing.assert_allclose(L.diagonal(), 1.0 / np.asarray(M.sum(axis=1)).ravel())
    np.testing.assert_array_equal(lumped_inverse_mass(M).diagonal(), np.repeat(L.diagonal(), 2))
    Q = corrected_inverse_mass(M, L)
    eye = np.eye(mesh.n_vertices)
    E = eye - (L @ M).toarray()
    np.testing.assert_allclose(eye - (Q @ M).toarray(), E @ E, atol=1e-13)
    np.testing.assert_allclose(Q.toarray(), Q.toarray().T, atol=1e-13)
    assert np.linalg.eigvalsh(Q.toarray()).min() > 0


def test_conversions_and_norms():
    mesh = icosphere(2)
    U = _rotation(mesh)
    op = FullResolutionOperator(mesh, U)
    assert repr(op) == f"FullResolutionOperator(vertex, skew=True, size={2 * mesh.n_vertices})"
    a = op.coefficients(U)
    # the area-weighted mean of the incident faces' vectors, in the frame of vertex 0
    inc = np.flatnonzero(np.any(mesh.faces == 0, axis=1))
    v0 = mesh.face_areas[inc] @ U[inc] / mesh.face_areas[inc].sum()
    np.testing.assert_allclose(a[:2], op.frames[0].T @ v0, atol=1e-14)
    # back on the faces: the mean of the three vertex vectors, projected on the face
    X = np.einsum("vci,vi->vc", op.frames, a.reshape(-1, 2))
    np.testing.assert_allclose(op.field(a), mesh.project_to_faces(X[mesh.faces].mean(axis=1)),
                               atol=1e-14)
    with pytest.raises(ValueError, match="coefficients must have shape"):
        op.field(a[:-1])
    # norm: ‖a‖² = aᵀ Q⁻¹ a (Q the corrected inverse mass)
    Qd = op.parts.inverse_mass.toarray()
    assert op.norm(a) == pytest.approx(np.sqrt(a @ np.linalg.solve(Qd, a)), rel=1e-9)
    # face unknowns: the frame coordinates, and the mass norm
    Bf = np.ascontiguousarray(face_frames(mesh).transpose(0, 2, 1))  # (F, 3, 2)
    mass = sp.diags(np.repeat(mesh.face_areas, 2)).tocsr()
    parts = OperatorParts(sp.csr_matrix((2 * mesh.n_faces,) * 2), Bf, on_vertices=False,
                          skew=True, mass=mass)
    face = FullResolutionOperator.from_parts(mesh, parts)
    b = face.coefficients(U)
    np.testing.assert_allclose(face.field(b), U, atol=1e-14)
    assert face.norm(b) == pytest.approx(np.sqrt(np.sum(mesh.face_areas[:, None] * U**2)),
                                         rel=1e-12)
    assert repr(face).startswith("FullResolutionOperator(face")


def test_spectral_radius_against_a_dense_eigensolver():
    mesh = icosphere(1)
    op = FullResolutionOperator(mesh, _rotation(mesh))
    dense = np.abs(np.linalg.eigvals((op.parts.inverse_mass @ op.matrix).toarray())).max()
    assert op.spectral_radius() == pytest.approx(dense, rel=2e-3)  # ARPACK tol 1e-3
    assert op.spectral_radius() == op.spectral_radius()  # cached, not re-estimated


def test_chebyshev_over_many_turns_matches_expm_multiply():
    # t = 30: τ = t ρ ≈ 100 terms of the expansion (not only the first few)
    mesh = icosphere(2)
    op = variant(mesh, _rotation(mesh), "vertex", "skew", "consistent")
    a = op.coefficients(np.cross(mesh.face_normals, _rotation(mesh, (1.0, 0.0, 0.0))))
    t = 30.0
    assert t * op.spectral_radius() > 50
    c1 = op.transport_coefficients(a, t, method="chebyshev")
    c2 = op.transport_coefficients(a, t, method="expm_multiply")
    assert np.linalg.norm(c1 - c2) < 1e-9 * np.linalg.norm(c2)
    np.testing.assert_array_equal(op.transport_coefficients(a, t), c1)  # auto: chebyshev
    back = op.transport_coefficients(c1, -t, method="chebyshev")  # backwards in time
    assert np.linalg.norm(back - a) < 1e-9 * np.linalg.norm(a)
    assert op.norm(c1) == pytest.approx(op.norm(a), rel=1e-10)  # an isometry


def test_advection_at_time_zero_and_of_a_constant():
    mesh = icosphere(2)
    U = _rotation(mesh)
    one = np.ones(mesh.n_faces)
    np.testing.assert_allclose(full_resolution_advection(mesh, U, one, 0.0), 1.0, atol=1e-14)
    # the skew part of N moves a constant only by the discrete divergence of the
    # projected rotation: measured 2.6e-3 at level 2
    assert np.abs(full_resolution_advection(mesh, U, one, 2.0) - 1.0).max() < 5e-3
    # t = 0: the area-weighted vertex average, then the mean over each face's vertices
    f = mesh.barycenters[:, 2] ** 2
    acc, wsum = np.zeros(mesh.n_vertices), np.zeros(mesh.n_vertices)
    for k in range(3):
        np.add.at(acc, mesh.faces[:, k], f * mesh.face_areas)
        np.add.at(wsum, mesh.faces[:, k], mesh.face_areas)
    np.testing.assert_allclose(full_resolution_advection(mesh, U, f, 0.0),
                               (acc / wsum)[mesh.faces].mean(axis=1), atol=1e-14)
    with pytest.raises(ValueError, match="finite"):
        full_resolution_advection(mesh, U, f, np.nan)


def test_transport_history_by_expm_multiply():
    # the library operator (corrected mass, a sparse generator) through expm_multiply's
    # frames (auto takes the Chebyshev expansion for this skew operator)
    mesh = icosphere(2)
    op = FullResolutionOperator(mesh, _rotation(mesh))
    a = op.coefficients(np.cross(mesh.face_normals, _rotation(mesh, (1.0, 0.0, 0.0))))
    t, em = 1.5, "expm_multiply"
    two = op.transport_coefficients(a, t, num=2, method=em)  # the start and the end
    assert two.shape == (2, op.size)
    np.testing.assert_array_equal(two[0], a)
    end = op.transport_coefficients(a, t, method=em)
    np.testing.assert_allclose(two[1], end, atol=1e-10 * np.linalg.norm(end))
    hist = op.transport_coefficients(a, t, num=4, method=em)  # t = 0, 0.5, 1, 1.5
    np.testing.assert_allclose(hist[1], op.transport_coefficients(a, 0.5, method=em),
                               atol=1e-10 * np.linalg.norm(a))
    np.testing.assert_allclose(hist[-1], end, atol=1e-10 * np.linalg.norm(end))
