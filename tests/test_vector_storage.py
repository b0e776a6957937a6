"""Issue 26 items 2-3: a VectorBasis stored in each face's tangent frame ((N, F, 2), no
1-forms) is the ambient basis ((N, F, 3) and the 1-forms) to round-off, on icospheres,
a torus (harmonic columns), a badly shaped sphere and open meshes; a P1 basis in
frames is formed without its ambient fields (a jittered sphere, a P1 torus, a
hemisphere, an annulus with its boundary-harmonic field); the ambient storage keeps
today's bits; the memory model and the bench follow the storage."""

import functools
import math

import numpy as np
import pytest

import covder
from covder.core.operators import face_frames
from covder.reduced import vector_basis
from covder.reduced.basis import VectorBasis
from covder.reduced.eigensolver import memory
from covder.reduced.energies import energy_matrices
from covder.reduced.forms import sharp_fields
from covder.reduced.operators import lie_bracket_matrix, nabla_u_matrix, nabla_v_matrix
from covder.tools.bench.scale import held_bytes, icosphere_sizes, returned_bytes

#: measured: frames against ambient fields ≤ 2.0e-15 relative (max |Δ| / max |Ψ|) on
#: these meshes (P1: ≤ 4.2e-15), Gram off the identity ≤ 9e-16 (P1 on the torus
#: 2.6e-14, as its ambient basis); the bar leaves a decade or two
TOL = 1e-13


def _rel(a, b):
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


@functools.cache
def _pair(name: str):
    """(ambient, frames) bases of the same construction on one small mesh."""
    if name == "sphere":
        mesh, size, kw = covder.shapes.icosphere(3), 40, {}
    elif name == "torus":  # genus 1: two harmonic columns
        mesh, size, kw = covder.shapes.torus(0), 30, {"construction": "hodge"}
    elif name == "jittered":  # the Hodge construction on a badly shaped sphere
        mesh, size, kw = covder.shapes.jittered_sphere(2), 40, {"construction": "hodge",
                                                                "dual": "barycentric"}
    elif name == "p1_jittered":  # a badly shaped sphere: auto picks P1
        mesh, size, kw = covder.shapes.jittered_sphere(2), 40, {}
    elif name == "p1_torus":  # P1 with its two harmonic fields
        mesh, size, kw = covder.shapes.torus(0), 30, {"construction": "p1"}
    elif name == "annulus":  # P1 with a boundary-harmonic field (two boundary loops)
        mesh, size, kw = covder.shapes.annulus(24), 20, {}
    else:  # an open mesh: the P1 construction
        mesh, size, kw = covder.shapes.hemisphere(2), 20, {}
    return tuple(VectorBasis(mesh, size, n_scalar=None, ambient_budget=b, **kw)
                 for b in (math.inf, 0))


P1_MESHES = ["open", "p1_jittered", "p1_torus", "annulus"]
MESHES = ["sphere", "torus", "jittered"] + P1_MESHES


@pytest.mark.parametrize("name", MESHES)
def test_frame_storage_is_the_ambient_basis(name):
    amb, fr = _pair(name)
    mesh = amb.mesh
    assert (amb.storage, fr.storage) == ("ambient", "frames")
    assert fr.frame_fields.shape == (fr.size, mesh.n_faces, 2) and amb.frame_fields is None
    if amb.construction == "hodge":
        assert amb.one_forms is not None and fr.one_forms is None
        assert np.allclose(fr.cholesky, amb.cholesky, rtol=0, atol=TOL)
    if amb.construction == "p1":
        assert np.array_equal(fr.potentials, amb.potentials)
        assert np.array_equal(fr.potential_index, amb.potential_index)
        assert np.array_equal(fr.harmonic, amb.harmonic)
    if name in ("torus", "p1_torus", "annulus"):
        assert np.sum(fr.kinds == 2) == (1 if name == "annulus" else 2)
    assert np.array_equal(fr.eigenvalues, amb.eigenvalues)
    assert np.array_equal(fr.kinds, amb.kinds)
    assert _rel(fr.fields, amb.fields) <= TOL
    assert np.abs(fr.gram() - np.eye(fr.size)).max() <= TOL
    # the fields are the frame coefficients on the face frames, and tangent
    assert np.array_equal(fr.fields, np.einsum("kfa,fac->kfc", fr.frame_fields,
                                               face_frames(mesh)))
    rng = np.random.default_rng(3)
    V = mesh.project_to_faces(rng.standard_normal((mesh.n_faces, 3)))
    a = rng.standard_normal(fr.size)
    assert _rel(fr.coefficients(V), amb.coefficients(V)) <= TOL
    assert _rel(fr.project(V), amb.project(V)) <= TOL
    assert _rel(fr.field(a), amb.field(a)) <= TOL
    scale = np.abs(amb.fields).max()  # a flat mesh's z components are all zero
    for c in range(3):
        assert np.abs(fr.component(c) - amb.fields[:, :, c]).max() <= TOL * scale
    W = rng.standard_normal((mesh.n_faces, 3))  # its normal part drops out in both
    assert _rel(fr.pointwise_dot(W), amb.pointwise_dot(W)) <= TOL
    w = rng.uniform(0.5, 2.0, mesh.n_faces)
    assert _rel(fr.gram(w), amb.gram(w)) <= TOL


@pytest.mark.parametrize("name", ["p1_torus", "annulus"])
def test_a_p1_frame_basis_never_forms_its_ambient_fields(name, monkeypatch):
    """Frames face chunk by face chunk (forms.p1_frame_fields): the (N, F, 3) fields
    of forms.p1_fields are never formed, and the result is the same bits."""
    amb, fr = _pair(name)
    assert fr.construction == "p1" and fr.storage == "frames"

    def ambient(*args, **kwargs):
        raise AssertionError("the ambient P1 fields were formed")

    monkeypatch.setattr(vector_basis, "p1_fields", ambient)
    again = VectorBasis(fr.mesh, fr.size, n_scalar=None, dual=fr.dual,
                        construction=fr.construction, boundary=fr.boundary,
                        ambient_budget=0)
    assert np.array_equal(again.frame_fields, fr.frame_fields)
    if not fr.mesh.closed:  # the exact and co-exact potentials differ (Neumann, Dirichlet)
        return
    # the co-exact fields are J∇φ = n × ∇φ: (-b, a) of the exact (a, b) of the same φ
    ex = np.flatnonzero(fr.kinds == 0)
    co = np.flatnonzero(fr.kinds == 1)
    pairs = [(i, j) for i in ex for j in co
             if fr.potential_index[i] == fr.potential_index[j]]
    assert len(pairs) >= 10
    for i, j in pairs:
        P, Q = fr.frame_fields[i], fr.frame_fields[j]
        assert np.array_equal(Q[:, 0], -P[:, 1]) and np.array_equal(Q[:, 1], P[:, 0])


def test_a_p1_frame_basis_shares_the_scalar_basis_eigenvectors():
    mesh = covder.shapes.icosphere(2)
    sb = covder.ScalarBasis(mesh, 40, construction="p1")
    fr = VectorBasis(mesh, 30, scalar=sb, construction="p1", ambient_budget=0)
    amb = VectorBasis(mesh, 30, scalar=sb, construction="p1", ambient_budget=math.inf)
    assert np.shares_memory(fr.potentials, sb.vertex_eigenvectors)  # a view, no copy
    assert np.array_equal(fr.potentials, amb.potentials)
    assert _rel(fr.fields, amb.fields) <= TOL


@pytest.mark.parametrize("name", ["sphere", "torus"])
def test_frame_storage_holds_the_expected_fraction(name):
    amb, fr = _pair(name)
    F, E = amb.mesh.n_faces, amb.mesh.n_edges
    # the ambient fields and 1-forms, 8 N (3F + E) bytes, against 16 N F
    assert amb.fields.nbytes + amb.one_forms.nbytes == 8 * amb.size * (3 * F + E)
    assert returned_bytes(fr) == fr.frame_fields.nbytes == 16 * fr.size * F
    assert returned_bytes(amb) == amb.fields.nbytes
    # beyond those the same small arrays (eigenvalues, kinds, Cholesky factor), and the
    # frame basis's cached face frames (F × 6 doubles): (3F + E) / 2F = 2.25 times less
    rest = held_bytes(amb) - 8 * amb.size * (3 * F + E)
    assert held_bytes(fr) == rest + 16 * fr.size * F + 48 * F


def test_the_ambient_path_keeps_its_bits():
    """The default storage is ambient on a small mesh and its fields are the sharps
    of its 1-forms, bit for bit, as before frame storage existed."""
    amb, _ = _pair("sphere")
    assert memory.vector_storage(amb.mesh, amb.size, "hodge") == "ambient"
    assert np.array_equal(amb.fields, sharp_fields(amb.mesh, amb.one_forms))


@pytest.mark.parametrize("name", ["sphere", "torus", "open", "p1_torus"])
def test_frame_storage_survives_save_load_and_truncation(name, tmp_path):
    amb, fr = _pair(name)
    path = tmp_path / "frames.npz"
    fr.save(path)
    back = VectorBasis.load(fr.mesh, path)
    assert back.storage == "frames" and back.one_forms is None
    assert np.array_equal(back.frame_fields, fr.frame_fields)
    assert np.array_equal(back.cholesky, fr.cholesky)
    assert np.array_equal(back.eigenvalues, fr.eigenvalues)
    assert "one_forms" not in np.load(path).files
    t = fr.truncated(7)
    assert t.storage == "frames" and t.frame_fields.shape[0] == 7
    assert _rel(t.fields, amb.truncated(7).fields) <= TOL
    # storage can be asked for: an ambient basis stored in frames, and back
    again = VectorBasis.load(fr.mesh, path, ambient_budget=math.inf)
    assert again.storage == "ambient" and np.array_equal(again.fields, fr.fields)
    again.save(path)  # Hodge without 1-forms: its ambient fields are written; P1 rebuilds
    assert _rel(VectorBasis.load(fr.mesh, path).fields, fr.fields) <= TOL
    F = VectorBasis.from_fields(amb.mesh, amb.fields, ambient_budget=0)
    assert F.storage == "frames" and _rel(F.fields, amb.fields) <= TOL


def test_the_reduced_operators_agree_between_storages(sphere_scalar_basis):
    amb, fr = _pair("sphere")
    mesh = amb.mesh
    U = mesh.project_to_faces(np.cross(mesh.barycenters, [0.3, 0.4, 1.0]))
    sb = sphere_scalar_basis(3, 100)
    for scalar in (None, sb):
        A, B = amb.with_scalar(scalar), fr.with_scalar(scalar)
        assert B.storage == "frames"
        for op in (nabla_u_matrix, nabla_v_matrix, lie_bracket_matrix):
            assert _rel(op(B, U), op(A, U)) <= TOL, (op.__name__, scalar)
    EA, EB = energy_matrices(amb.with_scalar(sb)), energy_matrices(fr.with_scalar(sb))
    assert _rel(EB.dirichlet, EA.dirichlet) <= TOL
    assert _rel(EB.killing, EA.killing) <= TOL
    assert _rel(fr.with_scalar(sb).component_coefficients(),
                amb.with_scalar(sb).component_coefficients()) <= TOL


def test_fields_are_formed_on_each_access_with_frames():
    _, fr = _pair("sphere")
    a, b = fr.fields, fr.fields
    assert a is not b and np.array_equal(a, b)
    amb, _ = _pair("sphere")
    assert amb.fields is amb.fields


def test_the_storage_rule_and_the_memory_model():
    with pytest.raises(ValueError, match="ambient_budget must be a non-negative"):
        VectorBasis(covder.shapes.icosphere(1), 4, n_scalar=None, ambient_budget=-1.0)
    # by default ambient while 8 N (3F + E) bytes fit AMBIENT_STORAGE_BYTES
    for level, want in ((7, "ambient"), (8, "frames")):
        assert memory.vector_storage(icosphere_sizes(level), 300, "hodge") == want
    s8 = icosphere_sizes(8)
    frames = memory.vector_basis_bytes(s8, 300, "hodge", ambient_budget=0)
    assert frames == memory.vector_basis_bytes(s8, 300, "hodge")  # the default is frames
    # issue 26 item 2: the estimate at level 8 is below its 10 GiB bar, the ambient one
    # is not
    assert frames < 10 * 2**30 < memory.vector_basis_bytes(s8, 300, "hodge", math.inf)


def test_a_frame_basis_fits_where_the_ambient_one_does_not(monkeypatch):
    mesh = covder.shapes.icosphere(2)
    need_f = memory.vector_basis_bytes(mesh, 20, "hodge", ambient_budget=0)
    need_a = memory.vector_basis_bytes(mesh, 20, "hodge", ambient_budget=math.inf)
    assert need_f < need_a
    monkeypatch.setattr(memory, "available_bytes", lambda: 0.5 * (need_f + need_a))
    with pytest.raises(memory.BasisMemoryError):
        VectorBasis(mesh, 20, n_scalar=None, ambient_budget=math.inf)
    assert VectorBasis(mesh, 20, n_scalar=None, ambient_budget=0).storage == "frames"


def test_a_fluid_model_on_a_frame_basis_is_the_ambient_one():
    mesh = covder.shapes.icosphere(2)
    amb = VectorBasis(mesh, 20, n_scalar=30, ambient_budget=math.inf)
    fr = VectorBasis(mesh, 20, scalar=amb.scalar, ambient_budget=0)
    mA, mB = (covder.fluids.FluidModel.build(b) for b in (amb, fr))
    a = np.linspace(-1.0, 1.0, 20)
    assert _rel(mB.directional, mA.directional) <= TOL  # measured 4.8e-16
    assert _rel(mB.rhs(a), mA.rhs(a)) <= TOL  # measured 2.3e-15
    # the subspace is a span (its basis Q may turn by round-off): K = Q K_Q Qᵀ is not
    assert _rel(mB.viscous_matrix(), mA.viscous_matrix()) <= TOL
    assert _rel(fr.field_block(3, 9), amb.fields[3:9]) <= TOL
    Q = np.linalg.qr(np.random.default_rng(0).standard_normal((20, 5)))[0]
    sub = fr.combined(Q)
    assert sub.storage == "frames" and sub.construction == "fields"
    assert _rel(sub.fields, amb.combined(Q).fields) <= TOL
