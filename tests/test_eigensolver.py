"""The spectrum-slicing block Lanczos eigensolver (covder.eigensolver) against dense
LAPACK, the ARPACK path and its own guarantees: completeness (whole clusters, the
inertia count), orthonormality, determinism and the recovery of missed copies."""

import numpy as np
import pytest
import scipy.linalg as sla
import scipy.sparse as sp
from threadpoolctl import threadpool_limits

import covder
from covder import shapes
from covder.core import dec
from covder.reduced.eigensolver import (
    CLUSTER_RTOL,
    EigenJob,
    lanczos,
    pencil,
    slicing,
    smallest_eigenpairs,
)


def _dense(K, M):
    return sla.eigh(K.toarray(), np.diag(M.diagonal()))


def _projector_gap(X, Y, Md):
    """Largest entry of P_X − P_Y for two M-orthonormal bases of the same size."""
    PX = X @ (X.T * Md)
    PY = Y @ (Y.T * Md)
    return np.abs(PX - PY).max()


@pytest.fixture(scope="module")
def ico3_pencils():
    mesh = shapes.icosphere(3)  # 1,280 faces, 642 vertices: above the dense threshold
    return mesh, dec.laplacian2_pencil(mesh), dec.laplacian0_pencil(mesh)


@pytest.mark.parametrize("k", [30, 100, 400])
def test_matches_dense_lapack_on_the_face_pencil(ico3_pencils, k):
    mesh, (K, M), _ = ico3_pencils
    w, X = smallest_eigenpairs(K, M, k, scale=1 / mesh.total_area, points=mesh.barycenters,
                               solver="lanczos")
    wd, Xd = _dense(K, M)
    np.testing.assert_allclose(w, wd[:k], rtol=1e-10, atol=1e-10)  # measured 3e-13
    Md = M.diagonal()
    assert np.abs(X.T @ (Md[:, None] * X) - np.eye(k)).max() < 1e-12  # measured 2e-15
    # the same invariant subspace, cluster by cluster (icosahedral multiplicities)
    cut = k
    while cut < wd.size and wd[cut] - wd[cut - 1] <= CLUSTER_RTOL * wd[cut]:
        cut -= 1  # stay below a cluster that straddles k
    assert _projector_gap(X[:, :cut], Xd[:, :cut], Md) < 1e-8  # measured 1e-12


def test_matches_dense_lapack_on_the_vertex_pencil(ico3_pencils):
    mesh, _, (K, M) = ico3_pencils
    w, X = smallest_eigenpairs(K, M, 120, scale=1 / mesh.total_area, points=mesh.vertices)
    wd, _ = _dense(K, M)
    np.testing.assert_allclose(w, wd[:120], rtol=1e-10, atol=1e-10)
    r = K @ X - (M.diagonal()[:, None] * X) * w
    assert np.linalg.norm(r, axis=0).max() < 1e-8 * max(1.0, w.max())


def test_several_slices_cover_the_spectrum_once(ico3_pencils, monkeypatch):
    """k = 400 is cut into several slices (110 eigenvalues each here); every
    eigenvalue appears exactly once."""
    monkeypatch.setattr(slicing, "SLICE_SIZE", 110)  # read there
    mesh, (K, M), _ = ico3_pencils
    job = EigenJob(K, M, 400, 1 / mesh.total_area, mesh.barycenters)
    with threadpool_limits(1):
        p = pencil.Pencil(job)
        from concurrent.futures import ThreadPoolExecutor

        with ThreadPoolExecutor(1) as pool:
            (bounds, counts), = slicing._plan_slices([p], pool)
    assert len(counts) >= 3
    wd, _ = _dense(K, M)
    for a, b, c in zip(bounds[:-1], bounds[1:], counts, strict=True):
        assert c == np.count_nonzero((wd >= a) & (wd < b))  # Sylvester's count is exact


def test_cluster_at_the_cut_is_returned_whole():
    """On the unit icosphere the ℓ-clusters have 2ℓ + 1 members; asking for k inside
    a cluster returns k pairs whose last cluster's members agree with LAPACK's."""
    mesh = shapes.icosphere(3)
    K, M = dec.laplacian0_pencil(mesh)
    wd, _ = _dense(K, M)
    k = 20  # ℓ = 4 occupies indices 16..24
    w, _ = smallest_eigenpairs(K, M, k, scale=1 / mesh.total_area, points=mesh.vertices)
    np.testing.assert_allclose(w, wd[:k], rtol=1e-10, atol=1e-12)


def test_agrees_with_the_arpack_path():
    mesh = shapes.icosphere(4)  # 5,120 faces
    K, M = dec.laplacian2_pencil(mesh)
    kw = dict(scale=1 / mesh.total_area, points=mesh.barycenters)
    w1, X1 = smallest_eigenpairs(K, M, 150, solver="lanczos", **kw)
    w2, X2 = smallest_eigenpairs(K, M, 150, solver="arpack", **kw)
    np.testing.assert_allclose(w1, w2, rtol=1e-10, atol=1e-12)  # measured 1e-13
    # canonicalised clusters and fixed signs: the same vectors, not just the same span
    assert np.abs(X1 - X2).max() < 1e-7 * np.abs(X2).max()


def test_slice_counts_do_not_depend_on_the_cores():
    """About SLICE_SIZE eigenvalues a slice, at least MIN_SLICES over the pencils
    solved together, the largest split first; nothing depends on the core count."""
    sc = slicing._slice_counts
    size = slicing.SLICE_SIZE
    assert slicing.MIN_SLICES == 1  # one slice runs its halves in two threads
    assert sc([0.9 * size]) == [1]
    assert sc([0.7 * size, 0.7 * size]) == [1, 1]  # a VectorBasis: one slice each
    assert sc([0.3 * size, 0.9 * size]) == [1, 1]
    assert sc([1.6 * size]) == [2]
    assert sc([4.1 * size]) == [4]


def test_unsorted_input_is_left_alone_and_gives_the_same_bits(ico3_pencils):
    """The pencil's ordering is computed on a canonical copy: a caller's matrix with
    unsorted column indices (as covder's own DEC products come out) is not sorted in
    place, and gives the bits its sorted copy gives."""
    mesh, (K, M), _ = ico3_pencils
    K = K.tocsr()
    assert not K.has_sorted_indices
    before = K.indices.copy()
    Ks = K.copy()
    Ks.sort_indices()
    kw = dict(scale=1 / mesh.total_area, points=mesh.barycenters)
    w1, X1 = smallest_eigenpairs(K, M, 60, **kw)
    w2, X2 = smallest_eigenpairs(Ks, M, 60, **kw)
    assert np.array_equal(K.indices, before)
    assert np.array_equal(w1, w2) and np.array_equal(X1, X2)


def test_reruns_and_thread_counts_are_bit_identical(monkeypatch):
    mesh = shapes.icosphere(4)
    K, M = dec.laplacian2_pencil(mesh)
    kw = dict(scale=1 / mesh.total_area, points=mesh.barycenters)
    monkeypatch.setenv("COVDER_THREADS", "2")
    w1, X1 = smallest_eigenpairs(K, M, 240, **kw)
    w2, X2 = smallest_eigenpairs(K, M, 240, **kw)
    monkeypatch.setenv("COVDER_THREADS", "1")
    w3, X3 = smallest_eigenpairs(K, M, 240, **kw)
    assert np.array_equal(w1, w2) and np.array_equal(X1, X2)
    assert np.array_equal(w1, w3) and np.array_equal(X1, X3)


def test_missed_copies_are_recovered(ico3_pencils, monkeypatch):
    """If the Lanczos process comes back short (a missed copy of a repeated
    eigenvalue), the slice restarts deflated against what it found."""
    mesh, (K, M), _ = ico3_pencils
    real = lanczos.block_lanczos
    calls = []

    def short(f, a, b, count, **kw):
        lam, Y = real(f, a, b, count, **kw)
        calls.append(count)
        if len(calls) == 1:  # drop three pairs the first time
            return lam[:-3], Y[:, :-3]
        return lam, Y

    monkeypatch.setattr(slicing, "block_lanczos", short)  # where the slices call it
    monkeypatch.setenv("COVDER_THREADS", "1")
    w, X = smallest_eigenpairs(K, M, 60, scale=1 / mesh.total_area, points=mesh.barycenters)
    assert calls[:2] == [calls[0], 3]  # the restart looked for exactly the three missing
    wd, _ = _dense(K, M)
    np.testing.assert_allclose(w, wd[:60], rtol=1e-10, atol=1e-12)
    assert np.abs(X.T @ (M.diagonal()[:, None] * X) - np.eye(60)).max() < 1e-12


def test_an_indefinite_pencil_is_reported():
    """A cotan stiffness with negative weights (forced circumcentric dual on an obtuse
    mesh) has negative eigenvalues: a clear error, not garbage."""
    mesh = shapes.ellipsoid(3, axes=(1.0, 0.8, 0.6))  # obtuse faces, negative weights
    K, M = dec.laplacian2_pencil(mesh, "circumcentric")
    if np.all(sla.eigvalsh(K.toarray(), np.diag(M.diagonal())) > -1e-9):
        pytest.skip("this mesh happens to give a PSD pencil")
    with pytest.raises(ValueError, match="not positive semidefinite"):
        smallest_eigenpairs(K, M, 10, scale=1 / mesh.total_area, points=mesh.barycenters,
                            solver="lanczos")


def test_bad_arguments():
    mesh = shapes.icosphere(2)
    K, M = dec.laplacian2_pencil(mesh)
    with pytest.raises(ValueError, match="solver"):
        smallest_eigenpairs(K, M, 5, scale=1.0, solver="eigs")
    with pytest.raises(ValueError, match="k must be"):
        smallest_eigenpairs(K, M, 0, scale=1.0)
    with pytest.raises(ValueError, match="diagonal"):
        smallest_eigenpairs(K, M + sp.eye(M.shape[0], k=1), 5, scale=1.0)
    with pytest.raises(ValueError, match="COVDER_THREADS"):
        import os

        os.environ["COVDER_THREADS"] = "two"
        try:
            smallest_eigenpairs(sp.csr_matrix(K), M, 5, scale=1.0, solver="lanczos")
        finally:
            del os.environ["COVDER_THREADS"]


def test_bases_accept_the_solver_and_agree():
    mesh = shapes.icosphere(3)
    a = covder.ScalarBasis(mesh, 60)
    b = covder.ScalarBasis(mesh, 60, solver="arpack")
    np.testing.assert_allclose(a.eigenvalues, b.eigenvalues, rtol=1e-10, atol=1e-12)
    va = covder.VectorBasis(mesh, 80, n_scalar=None)
    vb = covder.VectorBasis(mesh, 80, n_scalar=None, solver="arpack")
    np.testing.assert_allclose(va.eigenvalues, vb.eigenvalues, rtol=1e-10, atol=1e-12)
    assert np.array_equal(va.kinds, vb.kinds)
    assert np.abs(va.fields - vb.fields).max() < 1e-7 * np.abs(vb.fields).max()


def test_moved_shifts_keep_the_counts_consistent(ico3_pencils, monkeypatch):
    """When a factorisation near a slice boundary is unstable, the shift moves; the
    boundary must move with it (its inertia count belongs to the moved shift). Forcing
    every first attempt to fail moves every shift: the spectrum must still be exact.
    (Found on pymeshlab's raw bunny, k = 600: 112 eigenvalues in a slice counted 113.)"""
    mesh, (K, M), _ = ico3_pencils
    real = pencil.Factor._stable
    monkeypatch.setattr(pencil.Factor, "_stable",
                        staticmethod(lambda A, lu, attempt: attempt > 0 and real(A, lu, attempt)))
    monkeypatch.setattr(pencil, "SHIFT_STEP", 0.1)  # read there; moves past eigenvalues
    w, X = smallest_eigenpairs(K, M, 250, scale=1 / mesh.total_area, points=mesh.barycenters,
                               solver="lanczos")
    wd, _ = _dense(K, M)
    np.testing.assert_allclose(w, wd[:250], rtol=1e-10, atol=1e-10)
    # both patches were in force: every first attempt failed, the shift moved by 0.1 span
    p = pencil.Pencil(EigenJob(K, M, 250, 1 / mesh.total_area, mesh.barycenters))
    c = 50.0
    assert p.count_below(c)[0] == c + 0.1 * max(c, p.scale)


# These two call the block routine and the public entry directly; when the eigensolver
# package is reorganised, point them at the new block routine (the Factor-like object
# passed in is the only interface they rely on: .p.n, .c, .apply).
class _RecordingFactor:
    """A Factor that keeps a copy of every block the Lanczos process applies it to: the
    Lanczos blocks Q_0, Q_1, … in order."""

    def __init__(self, f):
        self.f, self.p, self.c, self.blocks = f, f.p, f.c, []

    def apply(self, Y, pool=None):
        self.blocks.append(np.array(Y))
        return self.f.apply(Y, pool)


def test_lanczos_blocks_are_orthonormal_before_rayleigh_ritz(ico3_pencils):
    # Each new block is orthogonalised twice against the current one (the local second
    # Gram-Schmidt pass) and semi-orthogonal (≤ √ε) to all earlier ones (partial
    # reorthogonalisation); Rayleigh-Ritz cannot repair what is lost here.
    # Measured on the face pencil of icosphere(3), 40 pairs, seed 0: adjacent blocks
    # 4e-16 (1.8 ε), whole basis 1.5e-10; without the local pass: 4e-15 (18 ε).
    mesh, (K, M), _ = ico3_pencils
    p = pencil.Pencil(EigenJob(K, M, 60, 1 / mesh.total_area, mesh.barycenters))
    f = _RecordingFactor(p.factor(1.0))
    lam, Y = lanczos.block_lanczos(f, 0.5, 1e6, 40, seed=0, tol=1e-12,
                                   locked=np.empty((p.n, 0)))
    assert lam.size == 40
    B = f.blocks
    eps = np.finfo(np.float64).eps
    adjacent = max(np.abs(B[i].T @ B[i + 1]).max() for i in range(len(B) - 1))
    assert adjacent < 8 * eps
    Q = np.hstack(B)
    assert np.abs(Q.T @ Q - np.eye(Q.shape[1])).max() < np.sqrt(eps)
    assert np.abs(Y.T @ Y - np.eye(40)).max() < 1e-9  # measured 2.4e-11


def test_eigenvectors_have_the_solver_tolerance_residual(ico3_pencils):
    # the relative residual ‖Kx − λMx‖_{M⁻¹} / max(λ, λ_1) of every returned pair, at the
    # default tolerance (TOL_LANCZOS = 1e-12): measured 1.1e-10 on the face pencil of
    # icosphere(3), k = 100; with a tolerance 1e4 looser: 1.6e-8. Eigenvalues and
    # orthonormality are quadratically better, so they cannot see the tolerance.
    mesh, (K, M), _ = ico3_pencils
    w, X = smallest_eigenpairs(K, M, 100, scale=1 / mesh.total_area, points=mesh.barycenters,
                               solver="lanczos")
    Md = M.diagonal()
    R = K @ X - (Md[:, None] * X) * w
    r = np.sqrt((R**2 / Md[:, None]).sum(axis=0)) / np.maximum(w, w[1])
    assert r.max() < 1e-9


def test_a_kernel_of_dimension_two_is_found_whole():
    """Two components (two spheres' face pencils side by side): two constants in the
    kernel. The lowest slice locks the global constant and the Lanczos process finds
    the other; the spectrum equals LAPACK's and the basis is M-orthonormal."""
    a, b = shapes.icosphere(3), shapes.icosphere(2)
    (Ka, Ma), (Kb, Mb) = dec.laplacian2_pencil(a), dec.laplacian2_pencil(b)
    K = sp.block_diag([Ka, Kb]).tocsr()
    M = sp.diags(np.concatenate([Ma.diagonal(), Mb.diagonal()]))
    points = np.vstack([a.barycenters, b.barycenters + 3.0])
    w, X = smallest_eigenpairs(K, M, 60, scale=1 / (a.total_area + b.total_area),
                               points=points, solver="lanczos")
    wd, _ = _dense(K, M)
    assert np.abs(w[:2]).max() < 1e-12 and w[2] > 1.0  # measured 4e-15, 2.01
    np.testing.assert_allclose(w[2:], wd[2:60], rtol=1e-10)
    assert np.abs(X.T @ (M.diagonal()[:, None] * X) - np.eye(60)).max() < 1e-12  # 2e-15


def test_spilled_bases_give_the_same_bits(monkeypatch, tmp_path):
    """With the Lanczos bases and the Ritz vectors on disk (the regime of a million
    unknowns, forced here by a zero workspace budget) the eigenpairs are the in-memory
    ones bit for bit, for one pencil and for two solved together."""
    mesh = shapes.icosphere(4)
    K2, M2 = dec.laplacian2_pencil(mesh)
    K0, M0 = dec.laplacian0_pencil(mesh)
    jobs = [EigenJob(K2, M2, 150, 1 / mesh.total_area, mesh.barycenters),
            EigenJob(K0, M0, 90, 1 / mesh.total_area, mesh.vertices)]
    monkeypatch.setenv("COVDER_THREADS", "2")
    ref = covder.eigensolver.smallest_eigenpairs_many(jobs)
    p = pencil.Pencil(jobs[0])
    assert not slicing.spills_to_disk(p, [p])
    monkeypatch.setattr(slicing, "WORKSPACE_BYTES", 0)
    assert slicing.spills_to_disk(p, [p])
    monkeypatch.setenv("TMPDIR", str(tmp_path))
    import tempfile

    monkeypatch.setattr(tempfile, "tempdir", None)  # TMPDIR is read again
    got = covder.eigensolver.smallest_eigenpairs_many(jobs)
    for (w1, X1), (w2, X2) in zip(ref, got, strict=True):
        assert np.array_equal(w1, w2) and np.array_equal(X1, X2)
    assert list(tmp_path.iterdir()) == []  # the spill files are gone


def test_covder_workspace_sets_the_budget_and_never_the_bits(monkeypatch, tmp_path):
    """COVDER_WORKSPACE replaces WORKSPACE_BYTES: 0 spills a pencil that the default
    keeps in memory, with the same eigenpairs bit for bit; a bad size is refused by
    name."""
    mesh = shapes.icosphere(3)
    K2, M2 = dec.laplacian2_pencil(mesh)
    job = EigenJob(K2, M2, 60, 1 / mesh.total_area, mesh.barycenters)
    p = pencil.Pencil(job)
    monkeypatch.delenv("COVDER_WORKSPACE", raising=False)
    assert slicing.workspace_bytes() == slicing.WORKSPACE_BYTES
    assert not slicing.spills_to_disk(p, [p])
    ref = covder.eigensolver.smallest_eigenpairs_many([job])[0]
    for value, expect in (("0", 0), ("512M", 512 * 1024**2), ("1.5GiB", 3 * 1024**3 // 2),
                          ("4096", 4096)):
        monkeypatch.setenv("COVDER_WORKSPACE", value)
        assert slicing.workspace_bytes() == expect
    monkeypatch.setenv("COVDER_WORKSPACE", "0")
    assert slicing.spills_to_disk(p, [p])
    monkeypatch.setenv("TMPDIR", str(tmp_path))
    import tempfile

    monkeypatch.setattr(tempfile, "tempdir", None)
    w, X = covder.eigensolver.smallest_eigenpairs_many([job])[0]
    assert np.array_equal(w, ref[0]) and np.array_equal(X, ref[1])
    for bad in ("lots", "-1G", "2T", "nan"):
        monkeypatch.setenv("COVDER_WORKSPACE", bad)
        with pytest.raises(ValueError, match="COVDER_WORKSPACE must be a size"):
            slicing.workspace_bytes()
