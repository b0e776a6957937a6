"""The building blocks of the reduced bases (covder.reduced.forms, vector_basis,
scalar_basis) on their own, on small meshes: the P1 field order, the stiffness
re-orthogonalisation, the P1 fields' definitions (∇φ/√λ and its rotation), the
annulus's boundary-harmonic field against the analytic ∇ log r, the harmonic forms of
a two-torus mesh (closed, co-closed, one component each), the chunked Whitney sharps
and Gram, the cluster order of VectorBasis candidates, and the size rules."""

import numpy as np
import pytest
import scipy.linalg as sla

import covder
from covder import shapes
from covder.core import dec
from covder.reduced import forms, vector_basis
from covder.reduced.forms import COEXACT, EXACT, HARMONIC


# --------------------------------------------------------------------------- forms
def test_p1_order_penalises_coexact_fields_and_breaks_ties_by_kind():
    pen = forms.COEXACT_ORDER_PENALTY
    we = np.array([1.0, 1.0 + 0.5 * pen, 1.0 + 1.5 * pen])
    wc = np.array([1.0])
    lam, kinds, index, key, order = forms.p1_order(1, we, wc, 7, 5)
    assert kinds.tolist() == [HARMONIC, EXACT, EXACT, EXACT, COEXACT]
    assert index.tolist() == [0, 0, 1, 2, 7]
    np.testing.assert_allclose(key, [0.0, *we, 1.0 + pen])
    # key 1 + pen sorts after 1 + pen/2 and before 1 + 3 pen/2
    assert order.tolist() == [0, 1, 2, 4, 3]
    assert forms.p1_order(1, we, wc, 7, 2)[4].tolist() == [0, 1]
    # equal keys: exact before co-exact
    assert forms.p1_order(0, np.array([1.0 + pen]), wc, 1, 2)[4].tolist() == [0, 1]


def test_used_potentials_renumbers_the_columns():
    X = np.arange(20.0).reshape(4, 5)
    P, idx = forms.used_potentials(X, np.array([4, 0, 4, 1]),
                                   np.array([EXACT, HARMONIC, COEXACT, EXACT]))
    assert np.array_equal(P, X[:, [1, 4]])
    assert idx.tolist() == [1, 0, 1, 0]


def test_stiffness_orthogonal_makes_any_functions_k_orthogonal_keeping_leading_spans(rng):
    mesh = shapes.icosphere(1)
    K = dec.cotan_stiffness(mesh)
    X = rng.standard_normal((mesh.n_vertices, 4))
    w = np.array([0.5, 2.0, 3.0, 8.0])
    Y = forms.stiffness_orthogonal(mesh, X, w)
    np.testing.assert_allclose(Y.T @ (K @ Y), np.diag(w), atol=1e-12)
    R = np.linalg.lstsq(X, Y, rcond=None)[0]  # Y = X R, R upper triangular
    np.testing.assert_allclose(X @ R, Y, atol=1e-12)
    assert np.abs(np.tril(R, -1)).max() < 1e-12
    assert forms.stiffness_orthogonal(mesh, X[:, :0], w[:0]).shape == (mesh.n_vertices, 0)


def test_p1_fields_are_scaled_gradients_and_their_rotations():
    mesh = shapes.icosphere(1)
    K, M = dec.p1_pencil(mesh)
    w, X = sla.eigh(K.toarray(), M.toarray(), subset_by_index=[1, 3])
    H = np.ones((1, mesh.n_faces, 3))
    kinds = np.array([EXACT, COEXACT, HARMONIC, EXACT])
    F = forms.p1_fields(mesh, X, np.array([0, 2, 0, 1]), kinds, w[[0, 2, 2, 1]], H)
    g = (dec.p1_gradient(mesh) @ X).T.reshape(3, mesh.n_faces, 3)
    np.testing.assert_allclose(F[0], g[0] / np.sqrt(w[0]), atol=1e-14)
    np.testing.assert_allclose(F[1], np.cross(mesh.face_normals, g[2]) / np.sqrt(w[2]),
                               atol=1e-14)
    assert np.array_equal(F[2], H[0])
    np.testing.assert_allclose(F[3], g[1] / np.sqrt(w[1]), atol=1e-14)
    G = np.einsum("kfc,lfc,f->kl", F[[0, 1, 3]], F[[0, 1, 3]], mesh.face_areas)
    np.testing.assert_allclose(G, np.eye(3), atol=1e-12)  # ∫|∇φ|² = λ, φ M-orthonormal


def test_the_annulus_boundary_harmonic_field_is_the_normalised_gradient_of_log_r():
    mesh = shapes.annulus(32)
    for rotated in (False, True):
        H = forms.boundary_harmonic_fields(mesh, rotated)
        assert H.shape == (1, mesh.n_faces, 3)
        assert np.sum(mesh.face_areas[:, None] * H[0] ** 2) == pytest.approx(1.0, rel=1e-12)
        p = mesh.barycenters
        r = np.linalg.norm(p[:, :2], axis=1)
        er = np.c_[p[:, :2] / r[:, None], np.zeros(mesh.n_faces)]
        radial = np.sum(H[0] * er, axis=1)
        # ∇ log r / ‖∇ log r‖ has |H| r = 1 / √(2π log 2) (inner radius 1/2); J∇h is
        # tangential (no radial part), ∇h radial; measured |H| r / c − 1 within 12 %,
        # 5.8 %, 2.8 % on annulus(16, 32, 64): first order in the edge length
        c = 1.0 / np.sqrt(2 * np.pi * np.log(2.0))
        along = np.linalg.norm(H[0], axis=1) if rotated else np.abs(radial)
        np.testing.assert_allclose(along * r, c, rtol=0.07)
        if rotated:
            assert np.abs(radial).max() < 1e-12
    assert forms.boundary_harmonic_fields(shapes.icosphere(1), True).shape == (0, 80, 3)


def test_boundary_harmonic_fields_count_loops_per_component():
    # two annuli and a sphere: one field per annulus, none for the sphere
    mesh = shapes.disjoint_union([shapes.annulus(16), shapes.annulus(12), shapes.icosphere(1)],
                                 [[0, 0, 0], [3, 0, 0], [0, 3, 0]])
    H = forms.boundary_harmonic_fields(mesh, True)
    assert H.shape[0] == 2
    G = np.einsum("kfc,lfc,f->kl", H, H, mesh.face_areas)
    np.testing.assert_allclose(G, np.eye(2), atol=1e-12)
    lab = mesh.face_components
    for h in H:
        assert np.unique(lab[np.linalg.norm(h, axis=1) > 1e-12]).size == 1
    # a VectorBasis there carries exactly these two harmonic fields
    basis = covder.VectorBasis(mesh, 10, n_scalar=None)
    assert int(np.sum(basis.kinds == HARMONIC)) == 2


def test_harmonic_forms_of_two_tori_are_closed_coclosed_and_one_component_each(monkeypatch):
    mesh = shapes.disjoint_union([shapes.torus(0), shapes.torus(0)], [[0, 0, 0], [4, 0, 0]])
    solvers = []
    real = forms.component_eigenpairs
    monkeypatch.setattr(forms, "component_eigenpairs",
                        lambda *a, **kw: solvers.append(kw["solver"]) or real(*a, **kw))
    H = forms.harmonic_forms(mesh, "barycentric", 4)
    assert solvers == ["arpack"]  # "auto" is ARPACK for the kernel
    assert H.shape == (mesh.n_edges, 4)
    S1 = dec.star1(mesh, "barycentric").diagonal()
    np.testing.assert_allclose(H.T @ (S1[:, None] * H), np.eye(4), atol=1e-9)
    assert np.abs(dec.d1(mesh) @ H).max() < 1e-8  # closed
    assert np.abs(dec.d0(mesh).T @ (S1[:, None] * H)).max() < 1e-8  # co-closed
    lab = mesh.edge_components
    assert [np.unique(lab[np.abs(h) > 1e-10]).tolist() for h in H.T] == [[0], [0], [1], [1]]
    with pytest.raises(ValueError, match="has 4 harmonic forms; asked for 2"):
        forms.harmonic_forms(mesh, "barycentric", 2)


def test_harmonic_forms_take_the_asked_solver_and_arpack_for_auto(monkeypatch):
    mesh = shapes.torus(0)
    seen = []
    real = forms.smallest_eigenpairs
    monkeypatch.setattr(forms, "smallest_eigenpairs",
                        lambda *a, **kw: seen.append(kw["solver"]) or real(*a, **kw))
    A = forms.harmonic_forms(mesh, "barycentric", 2)
    B = forms.harmonic_forms(mesh, "barycentric", 2, solver="dense")
    assert seen == ["arpack", "dense"]
    S1 = dec.star1(mesh, "barycentric").diagonal()
    assert np.abs(A @ (A.T @ (S1[:, None] * B)) - B).max() < 1e-8  # the same kernel


def test_p1_harmonic_fields_are_orthogonal_to_every_p1_gradient():
    mesh = shapes.torus(0)
    H = forms.p1_harmonic_fields(mesh, "barycentric", 2, "auto")
    a3 = np.repeat(mesh.face_areas, 3)
    Hf = H.reshape(2, -1)
    np.testing.assert_allclose((Hf * a3) @ Hf.T, np.eye(2), atol=1e-12)
    G = dec.p1_gradient(mesh)
    assert np.abs(G.T @ (a3 * Hf).T).max() < 1e-10  # ∫⟨H, ∇φ⟩ = 0 for every P1 φ


def test_chunked_sharps_and_gram_match_the_whole_matrices(monkeypatch, rng):
    mesh = shapes.icosphere(1)
    monkeypatch.setattr(forms, "_SHARP_CHUNK", 7)  # 12 chunks: odd halves
    om = rng.standard_normal((70, mesh.n_edges))  # more than one 64-column block
    S = forms.sharp_fields(mesh, om)
    want = (dec.whitney_sharp(mesh) @ om.T).T.reshape(70, mesh.n_faces, 3)
    np.testing.assert_allclose(S, want, atol=1e-12)
    G = forms.whitney_gram(mesh, om[:9].T)
    np.testing.assert_allclose(G, np.einsum("kfc,lfc,f->kl", S[:9], S[:9], mesh.face_areas),
                               rtol=1e-12, atol=1e-12)
    assert np.array_equal(G, G.T)


# --------------------------------------------------------------------------- vector_basis
def test_cluster_order_shares_a_split_cluster_member_by_member():
    lam = np.array([1.0, 1.0, 1.0, 1.0, 0.5, 2.0])
    kinds = np.array([EXACT, EXACT, EXACT, EXACT, COEXACT, EXACT])
    comp = np.array([1, 0, 1, 0, 0, 0])
    order = vector_basis._cluster_order(lam, kinds, comp)
    assert order.tolist() == [4, 1, 0, 3, 2, 5]
    # within a cluster, exact before co-exact
    o = vector_basis._cluster_order(np.array([1.0, 1.0]), np.array([COEXACT, EXACT]),
                                    np.array([0, 0]))
    assert o.tolist() == [1, 0]


def test_from_fields_defaults_and_n_scalar_range(icosphere):
    mesh = icosphere(1)
    F = covder.VectorBasis(mesh, 5, n_scalar=None).fields
    b = covder.VectorBasis.from_fields(mesh, F)
    assert b.eigenvalues.shape == (5,) and np.all(np.isnan(b.eigenvalues))
    assert b.kinds.tolist() == [-1] * 5 and b.n_scalar is None
    b = covder.VectorBasis.from_fields(mesh, F, eigenvalues=np.arange(5.0),
                                       kinds=np.array([0, 1, 0, 1, 0]),
                                       scalar=covder.ScalarBasis(mesh, 1))
    assert b.eigenvalues.tolist() == [0, 1, 2, 3, 4] and b.kinds.tolist() == [0, 1, 0, 1, 0]
    assert b.n_scalar == 1  # the smallest scalar basis is allowed
    for bad in (0, mesh.n_faces + 1):
        with pytest.raises(ValueError, match=f"n_scalar must be in 1..{mesh.n_faces}"):
            covder.VectorBasis(mesh, 5, n_scalar=bad)


@pytest.mark.parametrize("construction", ["hodge", "p1"])
def test_the_largest_basis_of_a_torus_is_accepted_and_one_more_refused(construction):
    mesh = shapes.torus(0)  # genus 1: 2 harmonic fields
    if construction == "hodge":
        top = (mesh.n_vertices - 1) + (mesh.n_faces - 1) + 2
    else:
        top = 2 * (mesh.n_vertices - 1) + 2
    with pytest.raises(ValueError, match=f"exceeds the {top}"):
        covder.VectorBasis(mesh, top + 1, n_scalar=None, construction=construction)
    # hodge: the Whitney sharp of torus(0)'s 384 edges has rank 383 (the full basis's
    # Gram is singular), so the largest size built is 3 below the bound; a bound that
    # subtracted the 2g harmonic fields instead of adding them (top − 4) refuses it
    size = top if construction == "p1" else top - 3
    basis = covder.VectorBasis(mesh, size, n_scalar=None, construction=construction)
    assert int(np.sum(basis.kinds == HARMONIC)) == 2
    np.testing.assert_allclose(basis.gram(), np.eye(basis.size), atol=1e-9)


# --------------------------------------------------------------------------- scalar_basis
def _annulus_and_sphere():
    return shapes.disjoint_union([shapes.annulus(16), shapes.icosphere(1)], [[0, 0, 0], [3, 0, 0]])


def test_construction_and_boundary_rules():
    from covder.reduced import scalar_basis as sbm

    sphere, annulus = shapes.icosphere(1), shapes.annulus(16)
    assert sbm.resolve_construction(sphere, "auto", "barycentric") == "hodge"
    assert sbm.resolve_construction(sphere, "p1") == "p1"
    assert sbm.resolve_construction(annulus) == "p1"
    with pytest.raises(ValueError, match="needs a closed mesh"):
        sbm.resolve_construction(annulus, "hodge")
    with pytest.raises(ValueError, match="construction must be one of"):
        sbm.resolve_construction(sphere, "fem")
    with pytest.raises(ValueError, match="boundary must be one of"):
        sbm.check_boundary(annulus, "robin", sbm.SCALAR_BOUNDARIES, "neumann")
    with pytest.raises(ValueError, match="needs an open mesh"):
        sbm.check_boundary(sphere, "dirichlet", sbm.SCALAR_BOUNDARIES, "neumann")
    mixed = _annulus_and_sphere()
    assert sbm.constant_count(mixed, "neumann") == 2
    assert sbm.constant_count(mixed, "dirichlet") == 1  # only the closed sphere keeps one
    assert sbm.constant_count(sphere, "dirichlet") == 1


def test_dirichlet_p1_basis_of_an_open_mesh(tmp_path):
    mesh = shapes.annulus(16)
    inner = ~mesh.boundary_vertex_mask
    with pytest.raises(ValueError, match=f"at most {int(inner.sum())} functions \\(the interior"):
        covder.ScalarBasis(mesh, int(inner.sum()) + 1, boundary="dirichlet")
    sb = covder.ScalarBasis(mesh, 8, boundary="dirichlet")
    assert sb.n_constants == 0 and sb.discretisation == "p1, dirichlet"
    assert "boundary='dirichlet'" in repr(sb)
    V = sb.vertex_functions
    assert np.abs(V[mesh.boundary_vertex_mask]).max() == 0.0  # zero on the boundary
    np.testing.assert_allclose(dec.face_averaging(mesh) @ V, sb.functions, atol=1e-13)
    c = np.linspace(1, 2, 8)
    np.testing.assert_allclose(sb.vertex_function(c), V @ c, atol=1e-13)
    # the Dirichlet pencil of the interior vertices, dense
    K, M = dec.p1_pencil(mesh)
    idx = np.flatnonzero(inner)
    wd = sla.eigh(K.toarray()[np.ix_(idx, idx)], M.toarray()[np.ix_(idx, idx)],
                  eigvals_only=True)
    np.testing.assert_allclose(sb.eigenvalues, wd[:8], rtol=1e-9)
    np.testing.assert_allclose(sb.functions.T @ (mesh.face_areas[:, None] * sb.functions),
                               np.eye(8), atol=1e-12)
    # saved and loaded, truncated: the boundary condition and the functions stay
    sb.save(tmp_path / "s.npz")
    back = covder.ScalarBasis.load(mesh, tmp_path / "s.npz")
    assert back.boundary == "dirichlet" and np.array_equal(back.functions, sb.functions)
    assert np.array_equal(back.vertex_functions, V)
    t = sb.truncated(3)
    assert t.boundary == "dirichlet"
    np.testing.assert_allclose(t.vertex_functions, V[:, :3], atol=1e-13)  # nested spans
    n = covder.ScalarBasis(mesh, 4)
    assert n.n_constants == 1 and n.discretisation == "p1, neumann"
    assert np.ptp(n.functions[:, 0]) < 1e-12


def test_mixed_open_and_closed_components_keep_the_closed_constant():
    mesh = _annulus_and_sphere()
    sb = covder.ScalarBasis(mesh, 6, boundary="dirichlet")
    assert sb.n_constants == 1
    assert abs(sb.eigenvalues[0]) < 1e-10 and sb.eigenvalues[1] > 1.0
    on_sphere = mesh.face_components == mesh.face_components[np.argmax(np.abs(sb.functions[:, 0]))]
    assert np.ptp(sb.functions[on_sphere, 0]) < 1e-10 and not sb.functions[~on_sphere, 0].any()


def test_a_p1_basis_may_have_one_function_per_vertex_and_a_saved_dual_is_kept(tmp_path):
    mesh = shapes.icosphere(1)
    full = covder.ScalarBasis(mesh, mesh.n_vertices, construction="p1")
    np.testing.assert_allclose(full.functions.T @ (mesh.face_areas[:, None] * full.functions),
                               np.eye(mesh.n_vertices), atol=1e-10)
    assert covder.reduced.scalar_basis.resolve_construction(mesh) == "hodge"  # auto here
    sb = covder.ScalarBasis(mesh, 5, "barycentric")
    sb.save(tmp_path / "b.npz")
    back = covder.ScalarBasis.load(mesh, tmp_path / "b.npz")
    assert back.dual == "barycentric" and np.array_equal(back.functions, sb.functions)


def _dense_open_spectra(mesh):
    K, M = dec.p1_pencil(mesh)
    K, M = K.toarray(), M.toarray()
    idx = np.flatnonzero(~mesh.boundary_vertex_mask)
    neu = sla.eigh(K, M, eigvals_only=True)[1:]
    dir_ = sla.eigh(K[np.ix_(idx, idx)], M[np.ix_(idx, idx)], eigvals_only=True)
    return neu, dir_


def test_the_largest_tangential_basis_of_an_annulus_takes_every_eigenpair():
    """Tangential: ∇ of the Neumann eigenfunctions, J∇ of the Dirichlet ones, and the
    one boundary-harmonic field. Asking for nearly all of them forces the exact list
    to grow past its first request (⌈(k − 1)/2⌉ + 12)."""
    mesh = shapes.annulus(16)
    neu, dir_ = _dense_open_spectra(mesh)
    top = neu.size + dir_.size + 1
    with pytest.raises(ValueError, match=f"exceeds the {top} fields"):
        covder.VectorBasis(mesh, top + 1, n_scalar=None)
    nd = top - 2
    basis = covder.VectorBasis(mesh, nd, n_scalar=None)
    lam, kinds, _, _, order = forms.p1_order(1, neu, dir_, neu.size, nd)
    np.testing.assert_allclose(basis.eigenvalues, lam[order], rtol=1e-8, atol=1e-10)
    assert np.array_equal(basis.kinds, kinds[order])
    np.testing.assert_allclose(basis.gram(), np.eye(nd), atol=1e-8)
    # a passed Neumann P1 scalar basis supplies the exact fields' potentials: the same
    small = covder.VectorBasis(mesh, 12, n_scalar=None)
    again = covder.VectorBasis(mesh, 12, scalar=covder.ScalarBasis(mesh, 40))
    np.testing.assert_allclose(again.eigenvalues, small.eigenvalues, rtol=1e-10)
    assert np.abs(again.fields - small.fields).max() < 1e-8


def test_a_basis_of_given_fields_is_saved_with_its_fields(tmp_path, icosphere):
    mesh = icosphere(1)
    hodge = covder.VectorBasis(mesh, 5, n_scalar=None)
    b = covder.VectorBasis.from_fields(mesh, hodge.fields, eigenvalues=hodge.eigenvalues,
                                       kinds=hodge.kinds)
    b.save(tmp_path / "f.npz")
    back = covder.VectorBasis.load(mesh, tmp_path / "f.npz")
    assert back.construction == "fields" and np.array_equal(back.fields, b.fields)
    assert np.array_equal(back.eigenvalues, b.eigenvalues)
    hodge.save(tmp_path / "h.npz")
    with np.load(tmp_path / "h.npz") as z:
        assert "fields" not in z.files and "one_forms" in z.files  # rebuilt on load
    back = covder.VectorBasis.load(mesh, tmp_path / "h.npz")
    assert np.abs(back.fields - hodge.fields).max() < 1e-14


def test_an_open_surface_of_positive_genus_is_refused():
    t = shapes.torus(0)
    holed = covder.Mesh(t.vertices, t.faces[1:], closed=False)  # genus 1, one loop
    with pytest.raises(ValueError, match="open surface of genus 1 is not supported"):
        covder.VectorBasis(holed, 4, n_scalar=None)


def test_what_a_vector_basis_reports_and_refuses(tmp_path, icosphere):
    mesh = icosphere(1)
    full = covder.VectorBasis(mesh, 4, n_scalar=None)
    assert full.discretisation == "full resolution" and full.scalar is None
    with pytest.raises(ValueError, match="component coefficients need a scalar basis"):
        full.component_coefficients()
    hodge = covder.VectorBasis(mesh, 4, n_scalar=10)
    assert hodge.discretisation == f"hodge, {hodge.dual} dual"
    assert hodge.scalar.size == 10 and hodge.scalar.dual == hodge.dual  # built when asked
    p1 = covder.VectorBasis(mesh, 4, n_scalar=10, construction="p1")
    assert p1.discretisation == "p1"
    assert "n_scalar=10" in repr(p1) and "construction='p1'" in repr(p1)
    with pytest.raises(ValueError, match="the scalar basis has 20 faces, the vector basis 80"):
        full.with_scalar(covder.ScalarBasis(shapes.icosphere(0), 3))
    with pytest.raises(ValueError, match="basis must be a covder.VectorBasis; got ScalarBasis"):
        vector_basis.check_vector_basis(covder.ScalarBasis(mesh, 3))
    with pytest.raises(ValueError, match=r"fields must have shape \(4, 80, 3\)"):
        covder.VectorBasis.from_fields(mesh, full.fields[:, :10])
    # the projection onto the span is idempotent and keeps the basis's own fields
    V = mesh.project_to_faces(np.cross(mesh.barycenters, [0.0, 0.0, 1.0]))
    P = full.project(V)
    np.testing.assert_allclose(full.project(P), P, atol=1e-12)
    np.testing.assert_allclose(full.project(full.fields[2]), full.fields[2], atol=1e-12)
    # an open basis keeps its boundary condition through save and load
    annulus = shapes.annulus(16)
    normal = covder.VectorBasis(annulus, 6, n_scalar=None, boundary="normal")
    assert normal.discretisation == "full resolution, normal"
    normal.save(tmp_path / "n.npz")
    back = covder.VectorBasis.load(annulus, tmp_path / "n.npz")
    assert back.boundary == "normal" and np.abs(back.fields - normal.fields).max() < 1e-14
    # a file written before the construction was saved is a hodge basis
    hodge.save(tmp_path / "h.npz")
    with np.load(tmp_path / "h.npz") as z:
        old = {k: z[k] for k in z.files if k != "construction"}
    np.savez(tmp_path / "old.npz", **old)
    assert covder.VectorBasis.load(mesh, tmp_path / "old.npz").construction == "hodge"


def test_what_a_scalar_basis_reports_and_refuses(icosphere):
    from covder.reduced import scalar_basis as sbm

    mesh = icosphere(1)
    hodge = covder.ScalarBasis(mesh, 6)
    assert hodge.vertex_functions is None
    with pytest.raises(ValueError, match="vertex_function needs a P1 basis"):
        hodge.vertex_function(np.ones(6))
    w, X = hodge.eigenvalues, hodge.functions
    again = covder.ScalarBasis(mesh, 6, _data=(w, X))  # from (eigenvalues, functions)
    assert np.array_equal(again.functions, X) and np.array_equal(again.eigenvalues, w)
    assert sbm.as_scalar_basis(mesh, None) is None
    assert sbm.as_scalar_basis(mesh, hodge) is hodge
    made = sbm.as_scalar_basis(mesh, 6)
    assert made.size == 6 and np.array_equal(made.functions, X)


@pytest.mark.parametrize("construction, top", [("hodge", 11 + 19), ("p1", 2 * 11)])
def test_a_sphere_basis_too_large_names_its_bound(construction, top):
    # genus 0: no harmonic fields in the bound (V − 1 exact + F − 1 co-exact, or 2 (V − 1))
    with pytest.raises(ValueError, match=f"size {top + 1} exceeds the {top} "):
        covder.VectorBasis(shapes.icosphere(0), top + 1, n_scalar=None, construction=construction)


def test_a_p1_basis_too_large_for_a_coarse_mesh_names_the_size_asked():
    # 13 vertices, 16 faces: the face averages of 9 or more P1 eigenfunctions are dependent
    mesh = shapes.hemisphere(1)
    with pytest.raises(ValueError, match=r"the face averages of the first 11 P1 eigenfunctions "
                                         r"are linearly dependent on this mesh \(13 vertices, "
                                         r"16 faces\)"):
        covder.ScalarBasis(mesh, 11)


def test_a_vector_basis_whose_vertex_list_must_grow_has_the_lowest_eigenvalues(icosphere):
    """With the barycentric dual on icosphere(1), the vertex Laplacian's eigenvalues lie
    below the faces' near the top: of the 55 lowest 1-form eigenvalues more than
    55 / 2 + 12 are exact, so the vertex list is the one that must grow. The basis
    holds the 55 lowest of the exact and co-exact spectra (dense references)."""
    mesh = icosphere(1)
    K0, M0 = dec.laplacian0_pencil(mesh, "barycentric")
    K2, M2 = dec.laplacian2_pencil(mesh, "barycentric")
    w0 = sla.eigh(K0.toarray(), M0.toarray(), eigvals_only=True)[1:]
    w2 = sla.eigh(K2.toarray(), M2.toarray(), eigvals_only=True)[1:]
    want = np.sort(np.concatenate([w0, w2]))[:55]
    assert np.count_nonzero(want <= want[-1]) == 55 and np.sum(np.isin(want, w0)) > 55 // 2 + 12
    b = covder.VectorBasis(mesh, 55, n_scalar=None, dual="barycentric")
    np.testing.assert_allclose(np.sort(b.eigenvalues), want, rtol=1e-9)


def test_a_p1_list_ending_inside_a_cluster_grows_to_the_whole_cluster():
    """Ten icosahedra beside a larger sphere: a P1 eigenvalue 2 of multiplicity 30 above
    29 lower ones. 88 fields take the 29 + 29 lower exact and co-exact fields and then
    30 exact fields of the cluster (exact before co-exact at equal eigenvalues), more
    than the first request of ⌈88 / 2⌉ + 12 = 56 pairs holds: the list must grow."""
    big = covder.Mesh(3.0 * shapes.icosphere(1).vertices, shapes.icosphere(1).faces)
    mesh = shapes.disjoint_union([big] + [shapes.icosphere(0)] * 10,
                                 [[4.0 * i, 0, 0] for i in range(11)])
    K, M = dec.p1_pencil(mesh)
    w = sla.eigh(K.toarray(), M.toarray(), eigvals_only=True)[mesh.n_components:]
    assert np.sum(np.isclose(w, 2.0)) == 30 and np.sum(w < 1.99) == 29
    lam, kinds, _, _, order = forms.p1_order(0, w, w, 0, 88)
    assert np.sum(kinds[order] == EXACT) == 59
    basis = covder.VectorBasis(mesh, 88, n_scalar=None, construction="p1")
    np.testing.assert_allclose(basis.eigenvalues, lam[order], rtol=1e-9)
    assert np.array_equal(basis.kinds, kinds[order])


def test_the_largest_open_basis_is_accepted_and_one_more_refused():
    mesh = shapes.annulus(16)  # tangential: 63 Neumann + 32 Dirichlet pairs + 1 harmonic
    with pytest.raises(ValueError, match="exceeds the 96 fields"):
        covder.VectorBasis(mesh, 97, n_scalar=None)
    basis = covder.VectorBasis(mesh, 96, n_scalar=None)
    np.testing.assert_allclose(basis.gram(), np.eye(96), atol=1e-9)


def test_a_truncated_scalar_basis_keeps_its_dual(icosphere):
    mesh = icosphere(2)  # "auto" is circumcentric here
    sb = covder.ScalarBasis(mesh, 10, dual="barycentric")
    t = sb.truncated(4)
    assert t.dual == "barycentric" and covder.ScalarBasis(mesh, 4).dual == "circumcentric"
    assert np.array_equal(t.functions, sb.functions[:, :4])


def test_a_saved_basis_with_one_scalar_function_loads_with_one(tmp_path, icosphere):
    mesh = icosphere(1)
    basis = covder.VectorBasis(mesh, 6, n_scalar=1)
    basis.save(tmp_path / "b.npz")
    back = covder.VectorBasis.load(mesh, tmp_path / "b.npz", scalar=covder.ScalarBasis(mesh, 10))
    assert back.n_scalar == 1 and back.scalar.size == 1


def test_a_vector_basis_is_the_same_in_any_units(icosphere):
    """A sphere of radius 10⁴: eigenvalues 10⁻⁸ times the unit sphere's, the same
    kinds in the same order (the candidates' clusters are relative), fields 10⁻⁴ times."""
    mesh = icosphere(1)
    big = covder.Mesh(1e4 * mesh.vertices, mesh.faces)
    a = covder.VectorBasis(mesh, 20, n_scalar=None)
    b = covder.VectorBasis(big, 20, n_scalar=None)
    np.testing.assert_allclose(b.eigenvalues * 1e8, a.eigenvalues, rtol=1e-8)
    assert np.array_equal(a.kinds, b.kinds)
    np.testing.assert_allclose(b.fields * 1e4, a.fields, atol=1e-8)
