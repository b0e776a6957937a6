"""covder.ScalarBasis and covder.VectorBasis: orthonormality, spectra, determinism,
truncation and persistence."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sla
import scipy.sparse.linalg as spla

import covder
from covder import shapes
from covder.core import dec
from covder.shapes import analytic as an

S2 = an.UNIT_SPHERE
EXACT, COEXACT, HARMONIC = 0, 1, 2


def _dense_spectrum(K, M, k):
    """The k smallest eigenvalues of K x = lambda M x (M diagonal), densely."""
    d = 1.0 / np.sqrt(M.diagonal())
    return sla.eigh(d[:, None] * K.toarray() * d[None], eigvals_only=True,
                    subset_by_index=[0, k - 1])


def _smooth_probes(mesh, count=12):
    """Area-weighted inner products need smooth fields to compare bases across meshes:
    the sphere-tangent parts of generic quadratic ambient fields."""
    return [an.sample_face_field(mesh, S2, an.quadratic_field(s)) for s in range(count)]


def _field_signature(basis, count=12):
    """(size, count): inner products of each basis field with the smooth probes."""
    a = basis.mesh.face_areas[None, :, None]
    return np.stack([np.einsum("kfc,fc->k", basis.fields * a, p)
                     for p in _smooth_probes(basis.mesh, count)], axis=1)


@pytest.fixture(scope="module")
def ico3(icosphere):
    return icosphere(3)


# =========================================================================== scalar
@pytest.mark.parametrize(("level", "size"), [(3, 16), (3, 100), (4, 100)])
def test_scalar_basis_is_area_orthonormal(sphere_scalar_basis, level, size):
    sb = sphere_scalar_basis(level, size) if size == 100 else covder.ScalarBasis(
        shapes.icosphere(level), size)
    Phi, a = sb.functions, sb.mesh.face_areas
    assert Phi.shape == (sb.mesh.n_faces, size)
    # measured 2-norm 3e-12 (level 3, 16), 9.7e-12 (level 3, 100), 1.4e-11 (level 4, 100)
    assert np.linalg.norm(Phi.T @ (a[:, None] * Phi) - np.eye(size), 2) < 1e-10


def test_scalar_basis_starts_with_the_constant(sphere_scalar_basis):
    sb = sphere_scalar_basis(3, 100)
    w = sb.eigenvalues
    assert abs(w[0]) < 1e-12 * w[-1]  # measured 4e-15
    phi0 = sb.functions[:, 0]
    assert np.ptp(phi0) < 1e-12 * abs(phi0).max()
    np.testing.assert_allclose(np.abs(phi0), 1 / np.sqrt(sb.mesh.total_area), rtol=1e-12)
    assert np.all(np.diff(w) >= 0)
    assert w[1] > 1.0  # a gap after the constant (measured 2.011)


@pytest.mark.parametrize("level", [3, 4])
def test_scalar_spectrum_of_the_sphere_clusters_at_l_l_plus_1(sphere_scalar_basis, level):
    w = sphere_scalar_basis(level, 100).truncated(16).eigenvalues
    # measured relative error of the cluster means, l = 1, 2, 3:
    #   level 3: 5.7e-3, 3.6e-3, 5.7e-4;  level 4: 1.43e-3, 9.1e-4, 1.4e-4
    tol = {3: 6e-3, 4: 1.5e-3}[level]
    start = 1
    for ell in (1, 2, 3):
        stop = start + 2 * ell + 1
        cluster = w[start:stop]
        exact = ell * (ell + 1)
        assert abs(cluster.mean() - exact) <= tol * exact
        # the cluster is tight (l = 1, 2 exactly degenerate; l = 3 splits 3 + 4 by
        # 5.0e-3 / 1.2e-3 relative) and well apart from its neighbours
        assert np.ptp(cluster) <= 6e-3 * exact
        start = stop
    assert w[9] / w[8] > 1.9  # next cluster l = 3 starts near 12 (measured ratio 1.99)


def test_scalar_basis_has_the_smallest_eigenvalues(ico3):
    K, M = dec.laplacian2_pencil(ico3)
    ref = _dense_spectrum(K, M, 36)
    bad = {}
    # (l_max + 1)^2 functions: complete sets of spherical harmonics l <= 2, 3, 4, 5
    for size in (9, 16, 25, 36):
        w = covder.ScalarBasis(ico3, size).eigenvalues
        err = np.abs(w - ref[:size]).max() / ref[size - 1]
        if err > 1e-8:
            bad[size] = err  # measured 25: 0.48 (one l = 4 copy missing), 36: 0.38
    assert not bad, bad


def test_scalar_basis_truncation_and_projection(sphere_scalar_basis, rng):
    full = sphere_scalar_basis(3, 100)
    t = full.truncated(30)
    assert t.size == 30
    np.testing.assert_array_equal(t.functions, full.functions[:, :30])
    np.testing.assert_array_equal(t.eigenvalues, full.eigenvalues[:30])
    with pytest.raises(ValueError, match="cannot truncate a 100-function basis to 101"):
        full.truncated(101)
    f = rng.normal(size=full.mesh.n_faces)
    p = full.project(f)
    np.testing.assert_allclose(full.project(p), p, rtol=0, atol=1e-12 * np.abs(p).max())
    np.testing.assert_allclose(full.project(full.functions[:, 7]), full.functions[:, 7],
                               atol=1e-12)
    # column-wise on (m, c)
    F = rng.normal(size=(full.mesh.n_faces, 3))
    np.testing.assert_allclose(full.coefficients(F)[:, 1], full.coefficients(F[:, 1]))


def test_scalar_basis_save_load_round_trip(tmp_path, ico3, icosphere):
    sb = covder.ScalarBasis(ico3, 20)
    p = tmp_path / "scalar.npz"
    sb.save(p)
    back = covder.ScalarBasis.load(ico3, p)
    np.testing.assert_array_equal(back.functions, sb.functions)
    np.testing.assert_array_equal(back.eigenvalues, sb.eigenvalues)
    assert back.size == 20 and back.dual == sb.dual
    with pytest.raises(ValueError, match="basis for 1280 faces, mesh has 320"):
        covder.ScalarBasis.load(icosphere(2), p)


@pytest.mark.parametrize("size", [0, -1, 2.5, "3", None])
def test_scalar_basis_rejects_bad_sizes(icosphere, size):
    with pytest.raises(ValueError, match="ScalarBasis size must be a positive integer"):
        covder.ScalarBasis(icosphere(1), size)


def test_scalar_basis_rejects_too_many_functions(icosphere):
    with pytest.raises(ValueError, match="ScalarBasis size 81 exceeds the 80 faces"):
        covder.ScalarBasis(icosphere(1), 81)
    # but the whole spectrum is fine (dense path)
    assert covder.ScalarBasis(icosphere(1), 80).size == 80


# =========================================================================== vector
def test_vector_basis_is_orthonormal_and_tangent(sphere_vector_basis):
    vb = sphere_vector_basis
    assert vb.fields.shape == (60, vb.mesh.n_faces, 3)
    assert np.abs(vb.gram() - np.eye(60)).max() < 1e-10  # measured 6.7e-16
    normal = np.einsum("kfc,fc->kf", vb.fields, vb.mesh.face_normals)
    assert np.abs(normal).max() < 1e-14 * np.abs(vb.fields).max()  # measured 1.9e-16


def test_vector_basis_eigenvalues_match_the_one_form_pencil(sphere_vector_basis):
    vb = sphere_vector_basis
    m = vb.mesh
    K1, M1 = dec.laplacian1_pencil(m, vb.dual)
    # a fixed start vector and 10 more pairs than compared: with a random start ARPACK
    # once missed one copy of the 5-fold cluster at 28.67 that the 60 pairs reach
    v0 = np.random.default_rng(0).standard_normal(K1.shape[0])
    w = np.sort(spla.eigsh(K1, k=70, M=M1, sigma=-0.01 / m.total_area, which="LM",
                           v0=v0, return_eigenvectors=False))[:60]
    np.testing.assert_allclose(vb.eigenvalues, w, rtol=1e-8)  # measured 7e-15
    assert np.all(np.diff(vb.eigenvalues) >= 0)


def test_vector_basis_has_the_smallest_eigenvalues(ico3):
    K1, M1 = dec.laplacian1_pencil(ico3)
    ref = _dense_spectrum(K1, M1, 56)
    bad = {}
    for size in (42, 56):
        w = covder.VectorBasis(ico3, size, n_scalar=None).eigenvalues
        err = np.abs(w - ref[:size]).max() / ref[size - 1]
        if err > 1e-8:
            bad[size] = err  # measured 42: 0.0195, 56: 0.30
    assert not bad, bad


def test_one_form_spectrum_of_the_sphere(sphere_vector_basis):
    vb = sphere_vector_basis
    w, kinds = vb.eigenvalues, vb.kinds
    # measured at level 3, l = 1, 2, 3: cluster mean relative error 2.9e-3, -1.0e-3, -6.8e-3;
    # spread (exact vs co-exact and icosahedral splitting) 5.7e-3, 9.3e-3, 2.0e-2 relative
    start = 0
    for ell in (1, 2, 3):
        stop = start + 2 * (2 * ell + 1)
        exact = ell * (ell + 1)
        cluster = w[start:stop]
        assert abs(cluster.mean() - exact) <= 8e-3 * exact
        assert np.ptp(cluster) <= 2.5e-2 * exact
        assert np.sum(kinds[start:stop] == EXACT) == 2 * ell + 1
        assert np.sum(kinds[start:stop] == COEXACT) == 2 * ell + 1
        start = stop
    assert w[30] / w[29] > 1.5  # l = 4 starts near 20 (measured ratio 1.62)
    assert set(np.unique(kinds)) <= {EXACT, COEXACT, HARMONIC}
    assert not np.any(kinds == HARMONIC)  # genus 0


def test_vector_basis_is_deterministic(ico3, icosphere):
    a = covder.VectorBasis(ico3, 30, n_scalar=None)
    b = covder.VectorBasis(ico3, 30, n_scalar=None)
    rebuilt = covder.VectorBasis(shapes.icosphere(3), 30, n_scalar=None)
    for other in (b, rebuilt):
        np.testing.assert_array_equal(other.fields, a.fields)
        np.testing.assert_array_equal(other.eigenvalues, a.eigenvalues)
        np.testing.assert_array_equal(other.kinds, a.kinds)
        np.testing.assert_array_equal(other.one_forms, a.one_forms)


def test_scalar_basis_is_deterministic(ico3):
    a = covder.ScalarBasis(ico3, 16)
    b = covder.ScalarBasis(shapes.icosphere(3), 16)
    np.testing.assert_array_equal(a.functions, b.functions)
    np.testing.assert_array_equal(a.eigenvalues, b.eigenvalues)


def test_vector_basis_of_a_rotated_mesh(ico3, rng):
    # rigid motions leave the intrinsic spectrum alone and rotate every eigenspace
    Q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    Q *= np.sign(np.linalg.det(Q))
    moved = covder.Mesh(ico3.vertices @ Q.T + [0.5, -2.0, 1.0], ico3.faces)
    a = covder.VectorBasis(ico3, 30, n_scalar=None)
    b = covder.VectorBasis(moved, 30, n_scalar=None)
    np.testing.assert_allclose(b.eigenvalues, a.eigenvalues, rtol=1e-10)  # measured 3e-15
    np.testing.assert_array_equal(b.kinds, a.kinds)
    rotated = np.einsum("kfc,dc->kfd", a.fields, Q)
    T = np.einsum("kfc,jfc->kj", rotated * ico3.face_areas[None, :, None], b.fields)
    # 30 fields = complete clusters l <= 3: the two spans agree
    assert np.abs(T.T @ T - np.eye(30)).max() < 1e-8  # measured 3.6e-15


def test_sign_rule_is_stable_across_levels(icosphere):
    bases = {L: covder.VectorBasis(icosphere(L), 16, n_scalar=None) for L in (3, 4)}
    # the first exact field is the gradient of a linear function: its components along
    # the analytic gradients of x, y, z agree in sign between the levels
    comps = {}
    for L, vb in bases.items():
        m = vb.mesh
        grads = [an.sample_face_field(m, S2, an.linear_gradient_field(tuple(e)))
                 for e in np.eye(3)]
        assert vb.kinds[0] == EXACT
        comps[L] = np.array([np.sum(m.face_areas[:, None] * vb.fields[0] * g) for g in grads])
    np.testing.assert_array_equal(np.sign(comps[3]), np.sign(comps[4]))
    big = np.abs(comps[3]) > 0.1 * np.abs(comps[3]).max()
    assert big.any()
    # more: every field of the exact clusters l = 1, 2 (the icosahedral group keeps
    # them unsplit) is the same smooth field at both levels -- same canonical rotation
    # and sign. Measured relative difference of the probe signatures <= 4.9e-3.
    s3, s4 = _field_signature(bases[3]), _field_signature(bases[4])
    rel = np.linalg.norm(s3 - s4, axis=1) / np.linalg.norm(s3, axis=1)
    assert rel.max() <= 1e-2


def test_scalar_sign_rule_is_stable_across_levels(sphere_scalar_basis):
    # functions 1..8 (l = 1, 2) against x, y, z and the degree-2 monomials
    sig = {}
    for L in (3, 4):
        sb = sphere_scalar_basis(L, 100).truncated(9)
        x = an.face_points(sb.mesh, S2)
        mono = np.stack([x[:, 0], x[:, 1], x[:, 2], x[:, 0] * x[:, 1], x[:, 1] * x[:, 2],
                         x[:, 0] * x[:, 2], x[:, 0] ** 2 - x[:, 1] ** 2,
                         3 * x[:, 2] ** 2 - 1], axis=1)
        sig[L] = sb.coefficients(mono)[1:]
    rel = np.linalg.norm(sig[3] - sig[4], axis=1) / np.linalg.norm(sig[3], axis=1)
    assert rel.max() <= 1e-2  # measured <= 3.9e-3


def test_vector_basis_truncation(sphere_vector_basis, ico3):
    full = sphere_vector_basis
    t = full.truncated(30)
    assert t.size == 30
    np.testing.assert_array_equal(t.fields, full.fields[:30])
    np.testing.assert_array_equal(t.eigenvalues, full.eigenvalues[:30])
    np.testing.assert_array_equal(t.kinds, full.kinds[:30])
    assert t.scalar is full.scalar
    with pytest.raises(ValueError, match="cannot truncate a 60-field basis to 61"):
        full.truncated(61)
    # the leading subsets are nested: a basis computed with 30 fields is the same
    # (30 = complete clusters l <= 3)
    fresh = covder.VectorBasis(ico3, 30, n_scalar=None)
    np.testing.assert_allclose(fresh.eigenvalues, t.eigenvalues, rtol=1e-12)
    np.testing.assert_allclose(fresh.fields, t.fields, rtol=0,
                               atol=1e-11 * np.abs(t.fields).max())  # measured 1.5e-13


def test_vector_basis_save_load_round_trip(tmp_path, sphere_vector_basis, icosphere):
    vb = sphere_vector_basis
    p = tmp_path / "vector.npz"
    vb.save(p)
    back = covder.VectorBasis.load(vb.mesh, p, scalar=vb.scalar)
    np.testing.assert_array_equal(back.eigenvalues, vb.eigenvalues)
    np.testing.assert_array_equal(back.kinds, vb.kinds)
    np.testing.assert_array_equal(back.one_forms, vb.one_forms)
    # the fields are not stored: they are the sharps of the saved forms, recomputed
    # identically (measured bit-identical)
    np.testing.assert_array_equal(back.fields, vb.fields)
    assert back.n_scalar == vb.n_scalar == 100
    np.testing.assert_array_equal(back.scalar.functions, vb.scalar.functions)
    assert back.dual == vb.dual
    with pytest.raises(ValueError, match="basis for 1280 faces, mesh has 320"):
        covder.VectorBasis.load(icosphere(2), p)
    with pytest.raises(ValueError, match="scalar basis has 20 functions; need 100"):
        covder.VectorBasis.load(vb.mesh, p, scalar=vb.scalar.truncated(20))


def test_vector_basis_full_resolution_round_trip(tmp_path, icosphere):
    vb = covder.VectorBasis(icosphere(2), 10, n_scalar=None)
    p = tmp_path / "v.npz"
    vb.save(p)
    back = covder.VectorBasis.load(icosphere(2), p)
    assert back.n_scalar is None and back.scalar is None
    np.testing.assert_allclose(back.fields, vb.fields, rtol=0, atol=1e-15)


def test_torus_has_two_harmonic_fields():
    t = shapes.torus(1)
    vb = covder.VectorBasis(t, 10, n_scalar=None, construction="hodge")
    assert np.sum(vb.kinds == HARMONIC) == 2
    assert list(vb.kinds[:2]) == [HARMONIC, HARMONIC]  # eigenvalue 0 sorts first
    np.testing.assert_array_equal(vb.eigenvalues[:2], 0.0)
    assert vb.eigenvalues[2] > 0.5  # measured 0.942
    assert set(np.unique(vb.kinds)) <= {EXACT, COEXACT, HARMONIC}
    # the harmonic forms are closed and co-closed
    h = vb.one_forms[:2].T
    S1 = dec.star1(t, vb.dual)
    assert np.abs(dec.d1(t) @ h).max() <= 1e-12 * np.abs(h).max()  # measured 1.4e-15
    assert np.abs(dec.d0(t).T @ (S1 @ h)).max() <= 1e-12 * np.abs(h).max()  # measured 2e-15
    assert np.abs(vb.gram() - np.eye(10)).max() < 1e-10


@pytest.mark.parametrize("size", [0, -1, 2.5])
def test_vector_basis_rejects_bad_sizes(icosphere, size):
    with pytest.raises(ValueError, match="VectorBasis size must be a positive integer"):
        covder.VectorBasis(icosphere(1), size)


def test_vector_basis_open_meshes_and_bad_n_scalar(icosphere):
    s = icosphere(1)
    # open meshes get P1 bases with a boundary condition (tests/test_open_surfaces.py)
    vb = covder.VectorBasis(covder.Mesh(s.vertices, s.faces[1:], closed=False), 4, 20)
    assert vb.construction == "p1" and vb.boundary == "tangential"
    with pytest.raises(ValueError, match="construction='hodge' needs a closed mesh"):
        covder.VectorBasis(covder.Mesh(s.vertices, s.faces[1:], closed=False), 4,
                           construction="hodge")
    for bad in (0, 81):
        with pytest.raises(ValueError, match=r"n_scalar must be in 1\.\.80 or None"):
            covder.VectorBasis(s, 4, n_scalar=bad)


def test_coefficients_and_field_are_inverse(sphere_vector_basis, rng):
    vb = sphere_vector_basis
    a = rng.normal(size=vb.size)
    np.testing.assert_allclose(vb.coefficients(vb.field(a)), a, rtol=0, atol=1e-12)
    with pytest.raises(ValueError, match=r"coefficients must have shape \(60,\)"):
        vb.field(a[:5])
    with pytest.raises(ValueError, match="V is not tangent"):
        vb.coefficients(vb.mesh.face_normals)


@pytest.mark.parametrize("dual", ["circumcentric", "barycentric"])
def test_each_form_is_built_with_the_basis_dual(icosphere, dual):
    # Before the Gram re-orthonormalisation (one_forms = L⁻¹ formsᵀ) every column is an
    # eigenform of the 1-form pencil of the basis's own dual: exact ones d0φ/√λ are
    # closed, co-exact ones ⋆1⁻¹ d1ᵀ f/√λ co-closed (d0ᵀ ⋆1 ω = 0) for THAT dual's ⋆1.
    # The Gram-Cholesky step keeps any wrong form orthonormal, so only this sees a ⋆1
    # of the other dual (or ⋆1 instead of ⋆1⁻¹). On icosphere(2) the two duals' ⋆1
    # differ by up to 23 % (measured).
    m = icosphere(2)
    vb = covder.VectorBasis(m, 30, n_scalar=None, dual=dual, construction="hodge")
    assert vb.dual == dual
    raw = (vb.cholesky @ vb.one_forms).T  # (E, 30), the eigenforms as computed
    K1, M1 = dec.laplacian1_pencil(m, dual)
    R = K1 @ raw - (M1 @ raw) * vb.eigenvalues
    rel = np.linalg.norm(R, axis=0) / np.linalg.norm(K1 @ raw, axis=0)
    assert rel.max() < 1e-9  # measured 7e-13 / 1e-12 (the eigensolver's residual)
    star1 = dec.star1(m, dual).diagonal()
    other = dec.star1(m, "barycentric" if dual == "circumcentric" else "circumcentric")
    co = vb.kinds == COEXACT
    ex = vb.kinds == EXACT
    scale = np.abs(star1[:, None] * raw).max()
    # measured 5e-16 / 8e-16 (co-closed), 4e-16 (closed), relative
    assert np.abs(dec.d0(m).T @ (star1[:, None] * raw[:, co])).max() < 1e-12 * scale
    assert np.abs(dec.d1(m) @ raw[:, ex]).max() < 1e-12 * np.abs(raw).max()
    # the check discriminates: the other dual's ⋆1 does not make them co-closed
    wrong = np.abs(dec.d0(m).T @ (other.diagonal()[:, None] * raw[:, co])).max()
    assert wrong > 1e-2 * scale  # measured 0.21 / 0.25
