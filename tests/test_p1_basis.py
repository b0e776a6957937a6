"""The P1 construction of the bases (issue 12): exact orthonormality on any
triangulation, the automatic choice, the spectrum on badly shaped spheres, the
harmonic fields of a torus, persistence and rebinding."""

import numpy as np
import pytest

import covder
from covder import shapes
from covder.core import dec
from covder.reduced.basis import COEXACT, EXACT, HARMONIC, resolve_construction


@pytest.fixture(scope="module")
def rough():
    return shapes.jittered_sphere(4)  # 5,120 faces, ~24 % obtuse


@pytest.fixture(scope="module")
def rough_bases(rough):
    sb = covder.ScalarBasis(rough, 100)
    return sb, covder.VectorBasis(rough, 120, scalar=sb)


def test_auto_picks_hodge_on_delaunay_meshes_and_p1_elsewhere(rough):
    assert resolve_construction(shapes.icosphere(3)) == "hodge"
    assert resolve_construction(shapes.ellipsoid(3)) == "hodge"
    assert resolve_construction(rough) == "p1"
    # an explicit dual asks for the paper's construction with that dual
    assert resolve_construction(rough, "auto", "barycentric") == "hodge"
    with pytest.raises(ValueError, match="construction"):
        resolve_construction(rough, "fem")


def test_p1_fields_are_exactly_orthonormal_on_a_rough_mesh(rough_bases, rough):
    sb, vb = rough_bases
    assert vb.construction == "p1" and sb.construction == "p1"
    assert np.abs(vb.gram() - np.eye(vb.size)).max() < 1e-12  # measured 1.7e-14
    G = sb.functions.T @ (rough.face_areas[:, None] * sb.functions)
    assert np.abs(G - np.eye(sb.size)).max() < 1e-12
    # the P1 functions behind the face functions average to them
    np.testing.assert_allclose(dec.face_averaging(rough) @ sb.vertex_functions, sb.functions,
                               atol=1e-12)
    assert np.all(np.isin(vb.kinds, [EXACT, COEXACT]))


def test_p1_spectrum_of_a_rough_sphere(rough_bases):
    """Unit sphere: ℓ(ℓ + 1) with multiplicity 2ℓ + 1 (scalar), twice that (vector)."""
    sb, vb = rough_bases
    w = sb.eigenvalues
    np.testing.assert_allclose(w[1:4], 2.0, rtol=2e-3)  # measured 2.6e-5 at level 4
    np.testing.assert_allclose(w[4:9], 6.0, rtol=5e-3)  # measured 1.7e-3
    np.testing.assert_allclose(vb.eigenvalues[:6], 2.0, rtol=2e-3)
    # the ordering convention: a cluster's gradients before its rotated gradients
    assert list(vb.kinds[:6]) == [EXACT] * 3 + [COEXACT] * 3
    assert list(vb.kinds[6:16]) == [EXACT] * 5 + [COEXACT] * 5


def test_p1_basis_fixes_the_transport_on_a_rough_sphere(rough_bases, rough):
    """Γ_{U,π/2}(U) on the 24 %-obtuse sphere: the Hodge basis (barycentric dual) is off
    by 0.116 rad at this size and N_D = 120, the P1 basis by 0.014."""
    from covder.core.measures import angle_between
    from covder.shapes.analytic import sphere_transport_reference

    sb, vb = rough_bases
    U, exact = sphere_transport_reference(rough, np.pi / 2)
    ours = covder.parallel_transport(vb, U, U, np.pi / 2)
    err = np.sum(rough.face_areas * angle_between(ours, exact)) / rough.total_area
    hodge = covder.VectorBasis(rough, 120, scalar=covder.ScalarBasis(
        rough, 100, construction="hodge"), construction="hodge")
    bad = covder.parallel_transport(hodge, U, U, np.pi / 2)
    err_hodge = np.sum(rough.face_areas * angle_between(bad, exact)) / rough.total_area
    assert err < 0.02 and err_hodge > 5 * err  # measured 0.0138 and 0.116


def test_save_load_truncate_and_rebind(rough_bases, rough, tmp_path):
    sb, vb = rough_bases
    sb.save(tmp_path / "s.npz")
    vb.save(tmp_path / "v.npz")
    sb2 = covder.ScalarBasis.load(rough, tmp_path / "s.npz")
    vb2 = covder.VectorBasis.load(rough, tmp_path / "v.npz", scalar=sb2)
    assert sb2.construction == vb2.construction == "p1"
    np.testing.assert_array_equal(sb2.functions, sb.functions)
    np.testing.assert_allclose(vb2.fields, vb.fields, rtol=0, atol=1e-15)
    np.testing.assert_array_equal(vb2.kinds, vb.kinds)
    t = vb.truncated(40)
    np.testing.assert_array_equal(t.fields, vb.fields[:40])
    t.save(tmp_path / "t.npz")
    t2 = covder.VectorBasis.load(rough, tmp_path / "t.npz")
    np.testing.assert_allclose(t2.fields, t.fields, atol=1e-15)
    r = vb.with_scalar(sb.truncated(30))
    assert r.n_scalar == 30 and r.fields is not None
    np.testing.assert_array_equal(r.fields, vb.fields)
    assert vb.with_scalar(None).scalar is None


def test_a_p1_scalar_basis_is_reused_by_the_vector_basis(rough_bases, rough, monkeypatch):
    sb, _ = rough_bases
    import covder.reduced.vector_basis as vector_basis_mod

    calls = []
    real = vector_basis_mod.p1_eigenpairs
    monkeypatch.setattr(vector_basis_mod, "p1_eigenpairs",  # where VectorBasis reads it
                        lambda *a, **k: calls.append(a) or real(*a, **k))
    covder.VectorBasis(rough, 60, scalar=sb)
    assert calls == []
    covder.VectorBasis(rough, 60, scalar=sb.truncated(20))  # too few to reuse: solves
    assert len(calls) == 1  # so the patch is in force


def test_p1_harmonic_fields_of_a_rough_torus():
    """Genus 1: two harmonic fields, exactly orthogonal to every ∇φ and J∇φ of P1
    functions (divergence- and curl-free in the P1 weak sense), orthonormal."""
    t = shapes.torus(2)  # 3,328 faces (acute: the P1 construction is asked for)
    vb = covder.VectorBasis(t, 24, n_scalar=None, construction="p1")
    assert list(vb.kinds[:2]) == [HARMONIC, HARMONIC]
    h = vb.fields[:2].reshape(2, -1)
    a3 = np.repeat(t.face_areas, 3)
    G = dec.p1_gradient(t)
    JG = (np.cross(np.repeat(t.face_normals, 1, axis=0)[:, None, :],
                   G.toarray().reshape(t.n_faces, 3, -1).transpose(0, 2, 1))
          .transpose(0, 2, 1).reshape(3 * t.n_faces, -1))
    div = G.T @ (a3[:, None] * h.T)  # ∫⟨∇λ_v, h⟩ for every hat function
    curl = JG.T @ (a3[:, None] * h.T)
    assert np.abs(div).max() < 1e-11 and np.abs(curl).max() < 1e-11  # measured 3e-16
    assert np.abs(vb.gram() - np.eye(24)).max() < 1e-12


def test_sizes_beyond_the_p1_space_are_refused():
    m = shapes.jittered_sphere(1)  # 80 faces, 42 vertices
    with pytest.raises(ValueError, match="P1"):
        covder.VectorBasis(m, 83, n_scalar=None, construction="p1")
    with pytest.raises(ValueError, match="P1 ScalarBasis"):
        covder.ScalarBasis(m, 43, construction="p1")


# --------------------------------------------------------------------------- the P1 gradient
def test_p1_gradient_makes_nabla_u_exactly_skew(rough_bases, rough):
    """With the exact gradients of the P1 functions behind Φ (what a P1 basis uses),
    ∇̃_U is skew for every divergence-free U of the basis (Lemma 4 holds discretely),
    so the transport keeps the L² norm to round-off; the paper's face gradient (the
    ablation) does not."""
    from covder.apps.transport import transport_coefficients
    from covder.experiments.ablations import face_gradient_nabla_u
    from covder.reduced.basis import COEXACT

    sb, vb = rough_bases
    rng = np.random.default_rng(3)
    a = np.where(vb.kinds == COEXACT, rng.standard_normal(vb.size), 0.0)  # div-free
    U = vb.field(a)
    C = covder.nabla_u_matrix(vb, U)
    Cf = face_gradient_nabla_u(vb, U)
    assert np.abs(C + C.T).max() < 1e-12 * np.abs(C).max()  # measured 8e-16
    assert np.abs(Cf + Cf.T).max() > 1e-4 * np.abs(Cf).max()  # measured 4e-3
    c0 = vb.coefficients(U)
    c1 = transport_coefficients(C, c0, 2 * np.pi)
    assert abs(np.linalg.norm(c1) / np.linalg.norm(c0) - 1) < 1e-12


def test_p1_gradient_is_as_accurate_as_the_face_gradient(rough_bases, rough):
    """On the rough sphere the two gradients give the same transport error (to 5 %)."""
    import scipy.linalg as sla

    from covder.core.measures import angle_between
    from covder.experiments.ablations import face_gradient_nabla_u
    from covder.shapes.analytic import sphere_transport_reference

    _, vb = rough_bases
    U, exact = sphere_transport_reference(rough, np.pi / 2)
    errs = []
    for C in (covder.nabla_u_matrix(vb, U), face_gradient_nabla_u(vb, U)):
        ours = vb.field(sla.expm(np.pi / 2 * C) @ vb.coefficients(U))
        errs.append(np.sum(rough.face_areas * angle_between(ours, exact)) / rough.total_area)
    assert abs(errs[0] - errs[1]) < 0.05 * errs[1]


def test_removed_gradient_keyword_names_its_replacement(rough_bases):
    _, vb = rough_bases
    with pytest.raises(TypeError, match="follows the basis's construction"):
        covder.nabla_u_matrix(vb, vb.fields[0], gradient="face")


# --------------------------------------------------------------------------- Bochner
def test_bochner_energies_on_a_rough_sphere(rough_bases):
    """∫‖∇V‖² = ∫div² + curl² − ∫K|V|²: on the unit sphere the six smallest Dirichlet
    energies are 1 (three Killing, three gradients), the Killing ones 0 (Killing
    energy), with no scalar basis (measured at level 4: 0.9984-0.9986 and 4.988; Killing
    -0.006 to -0.005, then 3.994)."""
    from covder.apps import design

    _, vb = rough_bases
    E = design.bochner_energy_matrices(vb)
    w = np.linalg.eigvalsh(E.dirichlet)[:7]
    np.testing.assert_allclose(w[:6], 1.0, atol=3e-3)
    assert 4.9 < w[6] < 5.1
    k = np.linalg.eigvalsh(E.killing)[:4]
    assert np.all(np.abs(k[:3]) < 0.02) and k[3] > 3.5  # next: the gradients, 4
    F, e = design.killing_fields(vb, 3, energies=E)
    assert np.all(np.abs(e) < 0.02)


def test_bochner_energies_need_a_p1_basis():
    from covder.apps import design

    vb = covder.VectorBasis(shapes.icosphere(2), 20, n_scalar=None)
    with pytest.raises(ValueError, match="P1"):
        design.bochner_energy_matrices(vb)


def test_remeshing_a_thin_scan_repairs_non_manifold_vertices():
    cow = shapes.remeshed(shapes.sample_scan("cow"), 0.035)
    assert cow.closed and cow.n_faces > 5000  # a valid closed Mesh (measured 6,750 faces)


def test_vertex_function_is_the_p1_function_of_the_coefficients(rough_bases, rough):
    # vertex_function(c) = vertex_eigenvectors L⁻ᵀ c must equal vertex_functions @ c, and
    # its face averages (the exact L² projection of a P1 function on face constants)
    # must be the face function Φ c the coefficients stand for. Measured on the rough
    # sphere: 8e-16 and 6e-16 relative; a solve with L instead of Lᵀ: 4e-3
    sb, _ = rough_bases
    c = np.random.default_rng(5).normal(size=(sb.size, 3))
    v = sb.vertex_function(c)
    assert v.shape == (rough.n_vertices, 3)
    scale = np.abs(v).max()
    np.testing.assert_allclose(v, sb.vertex_functions @ c, atol=1e-12 * scale)
    np.testing.assert_allclose(dec.face_averaging(rough) @ v, sb.function(c),
                               atol=1e-12 * scale)
    np.testing.assert_allclose(sb.vertex_function(c[:, 0]), v[:, 0], atol=1e-14 * scale)
