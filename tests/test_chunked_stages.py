"""Issue 26 item 3: the face-chunked stages after the basis equal the unchunked sums.

Each sum over faces is forced through tiny chunks (the modules' chunk constants) and
compared with a whole-mesh reference: the (F, 3, N) gradients of
:func:`covder.operators.scalar_gradients`, the (k, N, N) directional tensor, the
(N, F, 3) rotated gradients. Round-off only (measured ≤ 5e-15 relative)."""

import numpy as np
import pytest

import covder
from covder.apps.fluids import model as fm
from covder.apps.fluids import projection
from covder.reduced import energies, operators

TOL = 1e-12


def _rel(x, y):
    return float(np.abs(x - y).max() / np.abs(y).max())


@pytest.fixture(scope="module", params=["p1", "hodge"])
def model(request):
    mesh = covder.shapes.jittered_sphere(1, seed=1)
    basis = covder.VectorBasis(mesh, 12, n_scalar=20, construction=request.param)
    return covder.fluids.FluidModel.build(basis)


def test_reduced_directional_matrix_in_face_chunks(model, monkeypatch):
    sb = model.scalar
    mesh = sb.mesh
    U = mesh.project_to_faces(np.cross(mesh.barycenters, [0.3, 0.4, 1.0]))
    monkeypatch.setattr(operators, "FACE_CHUNK", 7)
    D = operators.reduced_directional_matrix(sb, U)
    g = operators.scalar_gradients(sb)
    ref = sb.functions.T @ (mesh.face_areas[:, None] * np.einsum("fdn,fd->fn", g, U))
    assert _rel(D, ref) < TOL


def test_jacobian_coefficients_in_face_chunks(model, monkeypatch):
    sb = model.scalar
    comp = model.basis.component_coefficients()
    g = operators.scalar_gradients(sb)
    a = sb.mesh.face_areas[:, None]
    Dh = [sb.functions.T @ (a * g[:, d, :]) for d in range(3)]
    ref = np.concatenate([Dh[d] @ comp[c] for c in range(3) for d in range(3)], axis=1)
    monkeypatch.setattr(energies, "FACE_CHUNK", 7)
    assert _rel(energies._jacobian_coefficients(sb.mesh, sb, comp), ref) < TOL


def _reference_tensor(model, Q):
    # T[i, l, j] = Σ_c (Qᵀ L_c D̂(ΨQ_i) C_c Q)[l, j] from the (k, N, N) directional tensor
    DQ = np.tensordot(Q, model.directional, axes=(0, 0))  # (r, N, N)
    return sum(np.einsum("nl,inm,mj->ilj", (Q.T @ model.left[c]).T, DQ,
                         model.components[c] @ Q) for c in range(3))


@pytest.mark.parametrize("skew_tolerance", [fm.SKEW_TOLERANCE, -1.0])
def test_advection_tensor_in_face_chunks_and_blocks(model, monkeypatch, skew_tolerance):
    # -1: the P1 skew check fails on purpose, so the full pass (Hodge's) is taken
    Q = model.subspace
    ref = _reference_tensor(model, Q)
    monkeypatch.setattr(fm, "TENSOR_FACE_CHUNK", 7)
    monkeypatch.setattr(fm, "TENSOR_BLOCKS", 3)
    monkeypatch.setattr(fm, "SKEW_TOLERANCE", skew_tolerance)
    assert _rel(fm._advection_tensor(model, Q), ref) < TOL
    if model.scalar.construction == "p1":  # skew to round-off (measured 1.7e-15)
        assert fm._tensor_pass(model, Q, 3)[1] < 1e-13
        assert np.linalg.norm(ref + ref.transpose(0, 2, 1)) < 1e-12 * np.linalg.norm(ref)


def test_advection_tensor_frames_equal_ambient():
    mesh = covder.shapes.jittered_sphere(1, seed=1)
    T = []
    for budget in (None, 0):
        kw = {} if budget is None else {"ambient_budget": 0}
        m = covder.fluids.FluidModel.build(covder.VectorBasis(mesh, 12, n_scalar=20, **kw))
        assert m.basis.storage == ("ambient" if budget is None else "frames")
        Q = m.subspace  # its rotation within degenerate groups is free: compare Q T Qᵀ
        T.append(np.einsum("ai,bl,cj,ilj->abc", Q, Q, Q, m.reduced().T))
    assert _rel(T[1], T[0]) < TOL


def test_fluid_model_build_in_blocks(model, monkeypatch):
    monkeypatch.setattr(fm, "BUILD_BLOCK", 5)
    monkeypatch.setattr(fm, "VERTEX_BLOCK", 7)  # flushes of 2 blocks, a partial last
    small = covder.fluids.FluidModel.build(model.basis, scalar=model.scalar)
    for name in ("components", "curl_components", "stream_fields", "left"):
        assert _rel(getattr(small, name), getattr(model, name)) < TOL, name


def test_p1_projection_factored_equals_rotated_gradients():
    mesh = covder.shapes.jittered_sphere(1, seed=1)
    P = projection.CurlProjection(covder.ScalarBasis(mesh, 20))
    assert P.curl == "p1" and P._rotated is None  # not formed by the constructor
    X = mesh.project_to_faces(np.cross(mesh.barycenters, [0.3, 0.4, 1.0]))
    s = np.linspace(-1.0, 1.0, 20)
    w, Y = P.vorticity_coefficients(X), P.rotated_gradient(s)
    Z = P.rotated_gradients
    a = mesh.face_areas
    assert _rel(w, -np.einsum("afc,fc->a", Z, a[:, None] * X)) < TOL
    assert _rel(Y, np.einsum("a,afc->fc", s, Z)) < TOL
