"""Issue 26 item 3 (the million-face pipeline): the fast paths of FluidModel.build and of
the advection tensor against what they replace, on small meshes.

A frame-stored basis forms its ambient fields without an einsum (the same bits); a
basis handed its own scalar basis keeps its component coefficients (FluidModel.build
does not recompute them); the curl products of frame-stored fields go through one
sparse operator with the frames folded in; the tensor pass's frame gradients are the
ambient gradients seen in the frames; and the blocked pass (any number of row blocks)
equals the full one to round-off."""

import numpy as np
import pytest

import covder
from covder.apps.fluids import model as fm
from covder.apps.fluids.projection import CurlProjection
from covder.reduced.operators import scalar_gradient_factors


@pytest.fixture(scope="module")
def frames_basis():
    mesh = covder.shapes.jittered_sphere(2, seed=1)  # irregular: P1 bases
    return covder.VectorBasis(mesh, 20, n_scalar=24, ambient_budget=0)


def test_ambient_fields_from_frames_are_the_einsum_bit_for_bit(frames_basis):
    b = frames_basis
    assert b.storage == "frames"
    want = np.einsum("kfa,fac->kfc", b.frame_fields, b.face_frames)
    np.testing.assert_array_equal(b.fields, want)
    np.testing.assert_array_equal(b.field_block(3, 9), want[3:9])
    np.testing.assert_array_equal(b.component(1), want[:, :, 1])


def test_with_scalar_keeps_the_component_coefficients_of_its_own_scalar_basis(frames_basis):
    b = frames_basis
    C = b.component_coefficients()
    same = b.with_scalar(b.scalar)
    assert same.component_coefficients() is C and same.face_frames is b.face_frames
    other = b.with_scalar(b.scalar.truncated(16))  # another basis: recomputed
    assert other.component_coefficients().shape == (3, 16, b.size)
    np.testing.assert_allclose(other.component_coefficients(), C[:, :16], rtol=0,
                               atol=1e-13 * np.abs(C).max())
    model = covder.fluids.FluidModel.build(b)
    assert model.components is C  # not recomputed by the build


def test_frame_curl_products_equal_the_ambient_ones(frames_basis):
    b = frames_basis
    ambient = covder.VectorBasis(b.mesh, b.size, scalar=b.scalar, ambient_budget=np.inf,
                                 _data={**b._state(b.size), "fields": b.fields})
    P = CurlProjection(b.scalar)
    E0, M0 = fm._curl_products(ambient, b.scalar, P)
    E1, M1 = fm._curl_products(b, b.scalar, P)
    np.testing.assert_array_equal(E1, E0)
    np.testing.assert_allclose(M1, M0, rtol=0, atol=1e-13 * np.abs(M0).max())
    with pytest.raises(ValueError, match="P1 curl"):
        CurlProjection(covder.ScalarBasis(covder.shapes.icosphere(2), 6)
                       ).frame_vertex_operator(b.face_frames)


@pytest.mark.parametrize("construction", ["p1", "hodge"])
def test_frame_gradient_is_the_gradient_in_the_frames(construction):
    mesh = covder.shapes.jittered_sphere(1, seed=2)
    sb = covder.ScalarBasis(mesh, 10, construction=construction)
    G, X = scalar_gradient_factors(sb)
    E = covder.VectorBasis(mesh, 4, n_scalar=None).face_frames
    got = (fm._frame_gradient(G, E) @ X).reshape(mesh.n_faces, 2, -1)
    want = np.einsum("fdn,fad->fan", (G @ X).reshape(mesh.n_faces, 3, -1), E)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-13 * np.abs(want).max())


@pytest.mark.parametrize("blocks", [1, 4, 7])
def test_blocked_tensor_pass_equals_the_full_pass(frames_basis, monkeypatch, blocks):
    model = covder.fluids.FluidModel.build(frames_basis)
    Q = model.subspace
    monkeypatch.setattr(fm, "TENSOR_FACE_CHUNK", 50)  # 7 chunks of 320 faces, a partial last
    full, sym = fm._tensor_pass(model, Q, 0)
    assert sym == 0.0 and Q.shape[1] >= 7
    T, sym = fm._tensor_pass(model, Q, blocks)  # rows of uneven sizes for r = 9..11
    assert sym < 1e-13  # P1: skew to round-off
    scale = np.abs(full).max()
    np.testing.assert_allclose(T, 0.5 * (full - full.transpose(0, 2, 1)), rtol=0,
                               atol=1e-13 * scale)
    S, _ = fm._tensor_pass(model, Q, blocks, skew_part=True)
    np.testing.assert_allclose(S, T, rtol=0, atol=1e-13 * scale)
