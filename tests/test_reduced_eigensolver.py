"""The parts of the spectrum-slicing eigensolver (covder.reduced.eigensolver) one by
one, on small pencils with known answers: the path graph's Laplacian (eigenvalues
2 − 2 cos(πj/n), simple) and the icosphere's (exact multiplicities). What each part
means — the block Cholesky QR, the ω-recurrence, the Krylov basis in chunks and on
disk, the canonical cluster basis and signs, the solver choice, the inertia count
and the shift's stability test — is asserted directly, so a slip in one of them is
caught by this file and not only by a wrong spectrum somewhere downstream.
"""

import numpy as np
import pytest
import scipy.linalg as sla
import scipy.sparse as sp

import covder.reduced.eigensolver as es
from covder import shapes
from covder.core import dec
from covder.reduced.eigensolver import EigenJob, arpack, canonical, lanczos, pencil, slicing

EPS = np.finfo(np.float64).eps


def _path(n: int) -> tuple[sp.csr_matrix, sp.dia_matrix, np.ndarray]:
    """The path graph's Laplacian (free ends), identity mass, points on a line."""
    main = np.full(n, 2.0)
    main[[0, -1]] = 1.0
    K = sp.diags([-np.ones(n - 1), main, -np.ones(n - 1)], [-1, 0, 1]).tocsr()
    points = np.zeros((n, 3))
    points[:, 0] = np.arange(n) / n
    return K, sp.identity(n, format="dia"), points


def _path_eigenvalues(n: int) -> np.ndarray:
    return 2.0 - 2.0 * np.cos(np.pi * np.arange(n) / n)


@pytest.fixture(scope="module")
def ico2_vertex_pencil():
    mesh = shapes.icosphere(2)  # 162 vertices: clusters of 1, 3, 5, 7, 9 (then split)
    K, M = dec.laplacian0_pencil(mesh, "circumcentric")
    return mesh, K, M


# --------------------------------------------------------------------------- lanczos
def test_cholesky_qr_is_an_orthonormal_factorisation_and_refuses_rank_deficiency(rng):
    W = rng.standard_normal((50, 6)) @ np.diag([1, 1e-3, 1e-5, 1, 1, 1e-6])
    Q, R = lanczos._cholqr(W)
    assert np.abs(Q.T @ Q - np.eye(6)).max() < 10 * EPS  # two rounds: to round-off
    assert np.abs(Q @ R - W).max() < 1e-14 * np.abs(W).max()
    assert np.array_equal(R, np.triu(R))
    W[:, 3] = W[:, 0]  # exactly dependent columns
    assert lanczos._cholqr(W) is None
    W[:, 3] = 0.0  # a zero column: the Gram's Cholesky factorisation itself fails
    assert lanczos._cholqr(W) is None


def test_the_omega_recurrence_is_exact_for_exact_three_term_blocks(rng):
    """Blocks made by the three-term relation T Q_i = Q_{i−1} B_{i−1}ᵀ + Q_i A_i +
    Q_{i+1} B_i with arbitrary A_i, B_i (no orthogonality at all): Ω_{i,j} = Q_iᵀ Q_j
    then obeys the ω-recurrence exactly, and without the round-off term (norm_t = 0)
    the step must return Q_iᵀ Q_{j+1} to round-off."""
    n, bs, steps = 30, 3, 5
    T = rng.standard_normal((n, n))
    T = 0.1 * (T + T.T)
    Q = [rng.standard_normal((n, bs))]
    A, B = [], []
    for i in range(steps):
        Ai = rng.standard_normal((bs, bs))
        A.append(0.5 * (Ai + Ai.T))
        B.append(np.triu(rng.standard_normal((bs, bs))) + 2 * np.eye(bs))
        W = T @ Q[i] - Q[i] @ A[i] - (Q[i - 1] @ B[i - 1].T if i else 0)
        Q.append(np.linalg.solve(B[i].T, W.T).T)  # Q_{i+1} = W B_i⁻¹
    om = [[Q[i].T @ Q[j] for i in range(steps + 1)] for j in range(steps + 1)]
    for j in range(1, steps):
        prev = np.stack(om[j - 1][:j])  # Ω_{i, j−1}, i = 0 … j−1
        cur = np.stack(om[j][:j + 1])  # Ω_{i, j}, i = 0 … j
        got = lanczos._omega_step(prev, cur, A[:j + 1], B[:j], B[j], 0.0, n)
        want = np.stack(om[j + 1][:j])
        assert np.abs(got - want).max() < 1e-10 * np.abs(want).max()


def test_the_omega_state_resets_and_shifts():
    om = lanczos._Omega(2, 100)
    assert np.array_equal(om.cur, np.eye(2)[None])
    om.reset(3)
    assert om.next.shape == (3, 2, 2) and np.all(om.next == EPS)
    om.shift()
    assert om.cur.shape == (5, 2, 2)
    assert np.array_equal(om.cur[-1], np.eye(2)) and np.all(om.cur[:-1] == EPS)


def test_the_block_tridiagonal_eigensolve_matches_the_assembled_matrix(rng):
    bs = 2
    A = [0.5 * (a + a.T) for a in rng.standard_normal((3, bs, bs))]
    B = list(rng.standard_normal((2, bs, bs)))
    H = np.block([[A[0], B[0].T, np.zeros((2, 2))],
                  [B[0], A[1], B[1].T],
                  [np.zeros((2, 2)), B[1], A[2]]])
    th, S = lanczos._eig_block_tridiagonal(A, B, bs)
    np.testing.assert_allclose(th, np.linalg.eigvalsh(H), atol=1e-13)
    assert np.abs(H @ S - S * th).max() < 1e-13


def test_ritz_pairs_are_wanted_inside_the_interval_and_converged():
    # H = diag(θ) with a zero coupling: every pair converged; λ = c + 1/θ
    bs, c = 2, 1.0
    th = np.array([-2.0, 0.5, 1.0, 4.0])  # λ = 0.5, 3, 2, 1.25
    A = [np.diag(th[:2]), np.diag(th[2:])]
    B = [np.zeros((bs, bs))]
    r = lanczos._Ritz(A, B, np.zeros((bs, bs)), c, 1.0, 2.5, 1e-12)
    lam = c + 1.0 / r.th
    np.testing.assert_allclose(np.sort(lam[r.good]), [1.25, 2.0])  # [1, 2.5): not 0.5, 3
    assert r.count == 2
    assert np.allclose(c + 1.0 / r.th[r.select(2)], [1.25, 2.0])  # nearest the shift first
    assert r.select(1).size == 1
    # an unconverged pair (a residual of 1e-3 |θ| against tol 1e-12) is not wanted
    Bj = np.diag([0.0, 1e-3])
    r = lanczos._Ritz([np.diag([4.0, 1.0])], [], Bj, c, 1.0, 2.5, 1e-12)
    assert r.count == 1 and np.isclose(c + 1.0 / r.th[r.good][0], 1.25)


def test_the_basis_limit_never_exceeds_the_space_left():
    assert lanczos._limit(100, 20, 50, 8) == 80  # the 80 dimensions not locked
    assert lanczos._limit(10_000, 0, 5, 8) == 312  # 12·5 + 32·8 = 316, cut to 8s
    assert lanczos._limit(10_000, 0, 5, 7) % 7 == 0


@pytest.mark.parametrize("spill", [False, True])
def test_the_krylov_basis_in_chunks_projects_and_combines_like_the_dense_basis(
        rng, monkeypatch, spill):
    n, bs = 100, 8
    monkeypatch.setattr(lanczos, "ROW_BLOCK", 15)  # several row blocks, an odd count
    Qd, _ = np.linalg.qr(rng.standard_normal((n, 10 * bs)))  # 80 columns: two chunks
    Q = lanczos.KrylovBasis(n, bs, spill=spill)
    for j in range(10):
        Q.append(Qd[:, j * bs:(j + 1) * bs])
    assert Q.m == 80 and Q.n_chunks == 2
    for j in (8, 9):  # the last two blocks (all a spilled basis keeps in memory)
        assert np.array_equal(Q.block(j), Qd[:, j * bs:(j + 1) * bs])
    if not spill:
        assert np.array_equal(Q.block(3), Qd[:, 24:32])
    W = np.asfortranarray(rng.standard_normal((n, 3)))
    W0 = W.copy()
    Q.project_out(W)
    np.testing.assert_allclose(W, W0 - Qd @ (Qd.T @ W0), atol=1e-13)
    S = rng.standard_normal((80, 5))
    lead = rng.standard_normal((n, 2))
    out = Q.combine(S, lead)
    np.testing.assert_allclose(out, np.hstack([lead, Qd @ S]), atol=1e-13)
    np.testing.assert_allclose(Q.combine(S), Qd @ S, atol=1e-13)  # again, no lead
    Q.close()
    assert Q.chunks == [] and Q._file is None


def _krylov_of(rng, n, bs, columns, blocks):
    """An orthonormal (n, columns) basis and a KrylovBasis of its first ``blocks``
    blocks."""
    basis, _ = np.linalg.qr(rng.standard_normal((n, columns)))
    Q = lanczos.KrylovBasis(n, bs)
    for j in range(blocks):
        Q.append(basis[:, j * bs:(j + 1) * bs])
    return basis, Q


def test_a_fresh_block_is_orthonormal_and_orthogonal_to_the_basis_and_the_locked(rng):
    n, bs = 24, 4
    basis, Q = _krylov_of(rng, n, bs, 20, 3)
    locked = basis[:, 12:16]
    Z, exhausted = lanczos._fresh_block(rng, Q, locked)
    assert not exhausted
    assert np.abs(Z.T @ Z - np.eye(bs)).max() < 1e-13
    assert np.abs(basis[:, :16].T @ Z).max() < 1e-13


def test_the_block_lanczos_process_finds_the_path_spectrum_in_its_interval():
    n = 400
    K, M, points = _path(n)
    p = pencil.Pencil(EigenJob(K, M, 30, 1e-3, points))
    f = p.factor(0.02)
    lam, Y = lanczos.block_lanczos(f, 0.0, 0.05, 30, seed=0, tol=1e-12,
                                   locked=np.empty((n, 0)))
    want = _path_eigenvalues(n)
    want = want[want < 0.05]
    assert lam.size == min(30, want.size)
    np.testing.assert_allclose(np.sort(lam), want[:lam.size], rtol=1e-10, atol=1e-13)
    assert np.abs(Y.T @ Y - np.eye(lam.size)).max() < 1e-9
    # the space left is smaller than one block: nothing is done
    lam, Y = lanczos.block_lanczos(f, 0.0, 0.05, 30, seed=0, tol=1e-12,
                                   locked=np.eye(n)[:, :n - 4])
    assert lam.size == 0 and Y.shape == (n, n - 4)


# --------------------------------------------------------------------------- canonical
def test_clusters_are_relative_to_the_spectrum():
    w = np.array([0.0, 1e-12, 1.0, 1.0 + 1e-8, 2.0, 2.0, 2.0, 3.0])
    assert canonical._clusters(w) == [(0, 2), (2, 4), (4, 7), (7, 8)]
    assert canonical._clusters(1e-9 * w) == canonical._clusters(w)
    assert canonical._clusters(np.array([1.0, 1.0 + 1e-5])) == [(0, 1), (1, 2)]


def test_weak_signs_are_relative_to_the_sign_probe():
    w = np.array([1.0, 2.0])
    # a sign probe of norm 1e-6: an inner product of 1e-10 still decides the sign
    T, weak = canonical._canonical_transform(w, np.array([[1e-6], [-1e-10]]))
    assert not weak.any() and np.array_equal(T, np.diag([1.0, -1.0]))
    # the threshold is relative to the sign probe's own norm (column 0), not to its
    # product with the other probes
    T, weak = canonical._canonical_transform(w, np.array([[1e-6, 100.0], [-1e-12, 100.0]]))
    assert not weak.any()
    T, weak = canonical._canonical_transform(w, np.array([[1e4], [1e-5]]))
    assert list(weak) == [False, True]
    X = np.array([[0.1, -3.0], [0.2, 1.0]])
    canonical._fix_weak_signs(X, weak)
    assert np.array_equal(X, [[0.1, 3.0], [0.2, -1.0]])  # largest entry positive
    canonical._fix_weak_signs(X, np.array([False, False, True]))  # longer mask: ignored
    assert X[0, 1] == 3.0


def test_a_cluster_the_probes_cannot_resolve_keeps_the_solvers_basis():
    # the cluster (0, 1) sees probes 1 and 2 as zero: its block stays the identity
    w = np.array([1.0, 1.0, 2.0])
    C = np.array([[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0], [2.0, 0.0, 0.0]])
    T, weak = canonical._canonical_transform(w, C)
    assert np.array_equal(T, np.diag([1.0, -1.0, 1.0])) and not weak.any()


def test_the_canonical_basis_does_not_depend_on_the_solvers_rotation(ico2_vertex_pencil, rng):
    """Any rotation within the clusters, and any signs, of the same eigenvectors give
    the same canonical eigenvectors (the meaning of finish)."""
    mesh, K, M = ico2_vertex_pencil
    job = EigenJob(K, M, 16, 1 / mesh.total_area, mesh.vertices)
    w, X = sla.eigh(K.toarray(), M.toarray())
    w, X = w[:25], X[:, :25]  # 1 + 3 + 5 + 7 + 9: whole clusters
    Xr = X.copy()
    for i, j in canonical._clusters(w):
        R, _ = np.linalg.qr(rng.standard_normal((j - i, j - i)))
        Xr[:, i:j] = X[:, i:j] @ R
    wa, Xa = canonical.finish(job, w, X)
    wb, Xb = canonical.finish(job, w[::-1].copy(), Xr[:, ::-1].copy())
    assert np.array_equal(wa, wb) and wa.size == 16
    assert np.abs(Xa - Xb).max() < 1e-10
    assert np.abs(Xa.T @ M @ Xa - np.eye(16)).max() < 1e-12
    # the signs: positive against the sign probe (probe 0)
    P = canonical._scalar_probes(mesh.vertices, 1)
    assert np.all(Xa.T @ (M.diagonal() * P[:, 0]) > 0)


def test_the_canonical_basis_is_the_same_for_a_moved_and_scaled_mesh(ico2_vertex_pencil):
    """The probes live in the frame (center, radius) of the point set: translating and
    scaling the points changes nothing."""
    mesh, K, M = ico2_vertex_pencil
    w, X = sla.eigh(K.toarray(), M.toarray())
    w, X = w[:25], X[:, :25]
    a = canonical.finish(EigenJob(K, M, 16, 1.0, mesh.vertices), w, X)[1]
    b = canonical.finish(EigenJob(K, M, 16, 1.0, 3.0 * mesh.vertices + [5.0, -2.0, 1.0]),
                         w, X)[1]
    assert np.abs(a - b).max() < 1e-10


def test_probe_points_are_the_jobs_points_or_a_ramp():
    K, M, points = _path(10)
    assert np.array_equal(canonical._probe_points(EigenJob(K, M, 2, 1.0, points)), points)
    ramp = canonical._probe_points(EigenJob(K, M, 2, 1.0))
    assert np.array_equal(ramp[:, 0], np.arange(10) / 10) and not ramp[:, 1:].any()


def test_probes_are_drawn_for_the_largest_cluster_and_do_not_depend_on_how_many():
    pts = shapes.icosphere(1).vertices
    assert canonical._probes_for(np.array([0.0, 1.0, 1.0, 1.0, 2.0]), pts).shape == (42, 4)
    a, b = canonical._scalar_probes(pts, 2), canonical._scalar_probes(pts, 5)
    assert np.array_equal(a, b[:, :2])
    frame = canonical._probe_frame(pts)
    np.testing.assert_allclose(canonical._scalar_probes(pts[:10], 3, frame),
                               canonical._scalar_probes(pts, 3)[:10], atol=1e-15)


def test_row_blocks_cover_the_rows_once_in_two_halves(monkeypatch):
    monkeypatch.setattr(canonical, "RR_ROWS", 3)
    for n in (1, 3, 10, 12):
        halves = canonical._row_blocks(n)
        rows = [r for h in halves for b in h for r in range(b.start, b.stop)]
        assert rows == list(range(n)) and len(halves) == 2


# --------------------------------------------------------------------------- arpack, dense
def test_the_dense_solver_returns_whole_clusters_at_any_scale(ico2_vertex_pencil):
    mesh, K, M = ico2_vertex_pencil
    for s in (1.0, 1e-9):  # clusters are relative: the same at any units
        w, X = arpack.dense_eigenpairs(EigenJob(s * K, M, 2, s / mesh.total_area, mesh.vertices))
        assert w.size == 4  # the constant and the three ℓ = 1 functions
        np.testing.assert_allclose(w[1:] / s, 2.0 * np.ones(3), rtol=0.05)
        assert np.abs(X.T @ M @ X - np.eye(4)).max() < 1e-12


def test_arpack_returns_the_path_spectrum_without_recovery():
    n = 300
    K, M, points = _path(n)
    w, X = arpack.arpack_eigenpairs(EigenJob(K, M, 12, 1e-3, points), 1e-10)
    assert w.size == 12  # a simple spectrum: nothing beyond k
    np.testing.assert_allclose(w, _path_eigenvalues(n)[:12], rtol=1e-8, atol=1e-12)
    assert np.abs(X.T @ X - np.eye(12)).max() < 1e-8


def test_arpack_recovers_whole_clusters(ico2_vertex_pencil):
    mesh, K, M = ico2_vertex_pencil
    w, X = arpack.arpack_eigenpairs(EigenJob(K, M, 6, 1 / mesh.total_area, mesh.vertices),
                                    1e-10)
    wd = sla.eigh(K.toarray(), M.toarray(), eigvals_only=True)
    assert w.size == 9  # 1 + 3 + 5: the cluster at the cut is whole
    np.testing.assert_allclose(w, wd[:9], rtol=1e-8, atol=1e-10)
    assert np.abs(X.T @ M @ X - np.eye(9)).max() < 1e-8


# --------------------------------------------------------------------------- pencil
def test_the_factor_stability_test_refuses_a_tiny_pivot():
    def stable(d):
        A = sp.csc_matrix(np.array([[d, 1.0, 0.0], [1.0, d, 1.0], [0.0, 1.0, 2.0]]))
        lu = sp.linalg.splu(A, permc_spec="NATURAL", diag_pivot_thresh=0.0,
                            options={"SymmetricMode": True})
        return pencil.Factor._stable(A, lu, 0)

    assert stable(3.0)
    assert not stable(1e-8)  # backward error ~1e-8 with a pivot of 1e-8


@pytest.mark.parametrize("refusals, steps", [(2, -1), (5, 3)])
def test_an_unstable_shift_moves_a_little(monkeypatch, refusals, steps):
    """Alternating sides, growing: c + s, c − s, c + 2s, … (s = SHIFT_STEP max(|c|,
    scale)); two refusals end at c − s, five (the sixth and last shift tried) at c + 3s."""
    K, M, points = _path(50)
    p = pencil.Pencil(EigenJob(K, M, 5, 1.0, points))
    real = pencil.Factor._stable
    monkeypatch.setattr(pencil.Factor, "_stable", staticmethod(
        lambda A, lu, attempt: attempt >= refusals and real(A, lu, attempt)))
    f = p.factor(0.5)
    assert f.c == pytest.approx(0.5 + steps * pencil.SHIFT_STEP * 1.0, rel=1e-12)
    assert abs(f.c - 0.5) <= 1e-2 * 1.0
    want = int(np.sum(_path_eigenvalues(50) < f.c))
    assert f.neg == want


def test_a_released_factor_is_factorised_again_at_its_shift():
    K, M, points = _path(30)
    p = pencil.Pencil(EigenJob(K, M, 5, 1.0, points))
    f = p.factor(0.3)
    assert f.refactor() is f  # held: nothing to do
    neg = f.neg
    f.release()
    assert f.lu is None
    g = f.refactor()
    assert g is not f and g.lu is not None and g.c == f.c and g.neg == neg


def test_a_pencil_that_cannot_be_factorised_stably_is_reported(monkeypatch):
    K, M, points = _path(20)
    p = pencil.Pencil(EigenJob(K, M, 5, 1.0, points))
    monkeypatch.setattr(pencil.Factor, "_stable", staticmethod(lambda A, lu, attempt: False))
    with pytest.raises(RuntimeError, match="could not factorise K - cM near c"):
        p.factor(0.5)


def test_a_slice_that_finds_fewer_than_its_count_is_reported(monkeypatch):
    K, M, points = _path(50)
    p = pencil.Pencil(EigenJob(K + 0.01 * sp.identity(50), M, 5, 1.0, points))
    monkeypatch.setattr(slicing, "block_lanczos",
                        lambda f, a, b, need, **kw: (np.empty(0), kw["locked"]))
    with pytest.raises(RuntimeError, match=r"0 eigenvalues found in .* where the inertia "
                                           r"counts 3"):
        slicing._slice_task(p, -0.01, 0.05, 3, 1, 1e-12)


def test_the_pencil_knows_a_constant_kernel():
    K, M, points = _path(40)
    assert pencil.Pencil(EigenJob(K, M, 5, 1.0, points)).constant_kernel
    assert not pencil.Pencil(EigenJob(K + 1e-6 * sp.identity(40), M, 5, 1.0, points)
                             ).constant_kernel


def test_the_factor_applies_the_scaled_inverse(rng):
    K, _, points = _path(40)
    Md = rng.uniform(0.5, 2.0, 40)
    M = sp.diags(Md)
    p = pencil.Pencil(EigenJob(K, M, 5, 1.0, points))
    f = p.factor(-0.1)
    Y = rng.standard_normal((40, 5))
    D = np.diag(np.sqrt(p.Mp))
    A = p.Kp.toarray() + 0.1 * np.diag(p.Mp)
    np.testing.assert_allclose(f.apply(Y), D @ np.linalg.solve(A, D @ Y), rtol=1e-10)
    assert f.neg == 0 and p.count_below(0.05)[1] == 1 + int(np.sum(
        np.linalg.eigvalsh(np.diag(1 / np.sqrt(Md)) @ K.toarray() @ np.diag(1 / np.sqrt(Md)))[1:]
        < 0.05))


# --------------------------------------------------------------------------- slicing, driver
def test_slice_counts_and_boundaries():
    assert slicing._slice_counts([10.0]) == [1]
    assert slicing._slice_counts([4.6 * slicing.SLICE_SIZE, 0.2 * slicing.SLICE_SIZE]) == [5, 1]
    b = slicing._boundaries(0.0, 1.0, 3)  # the lowest slice twice as wide
    np.testing.assert_allclose(b, [0.5, 0.75, 1.0])


def test_extra_slices_go_to_the_pencil_with_the_most_eigenvalues_per_slice(monkeypatch):
    monkeypatch.setattr(slicing, "MIN_SLICES", 4)
    # 100 and 60: split the first (50 | 60), then the second (50 | 30)
    assert slicing._slice_counts([100.0, 60.0]) == [2, 2]
    monkeypatch.setattr(slicing, "MIN_SLICES", 5)
    assert slicing._slice_counts([100.0, 60.0]) == [3, 2]


def test_a_first_guess_below_the_whole_spectrum_is_bracketed():
    # no kernel and a scale 1e6 too small: Weyl's first cut has no eigenvalue below it
    n = 700
    K, M, points = _path(n)
    w, _ = es.smallest_eigenpairs(K + 0.01 * sp.identity(n), M, 20, scale=1e-9,
                                  points=points, solver="lanczos")
    np.testing.assert_allclose(w, 0.01 + _path_eigenvalues(n)[:20], rtol=1e-10)


def test_threads_come_from_the_environment(monkeypatch):
    monkeypatch.setenv("COVDER_THREADS", "3")
    assert slicing._threads() == 3
    monkeypatch.setenv("COVDER_THREADS", "100")
    assert slicing._threads() == slicing.MAX_THREADS
    monkeypatch.setenv("COVDER_THREADS", "0")
    assert slicing._threads() == 1


def test_the_path_spectrum_by_slices(monkeypatch):
    n = 700
    K, M, points = _path(n)
    monkeypatch.setattr(slicing, "SLICE_SIZE", 20)  # three slices
    w, X = es.smallest_eigenpairs(K, M, 60, scale=1e-4, points=points, solver="lanczos")
    np.testing.assert_allclose(w, _path_eigenvalues(n)[:60], rtol=1e-10, atol=1e-13)
    assert np.abs(X.T @ X - np.eye(60)).max() < 1e-12
    assert np.all(X[np.argmax(np.abs(X), axis=0), np.arange(60)] != 0)


def test_the_solver_is_dense_for_small_or_wide_problems(monkeypatch):
    used = []
    real = es.dense_eigenpairs
    monkeypatch.setattr(es, "dense_eigenpairs", lambda job: used.append(job.k) or real(job))
    for n, k, dense in [(es.DENSE_MAX, 5, True), (es.DENSE_MAX + 1, 5, False),
                        (es.DENSE_MAX + 1, -(-(es.DENSE_MAX + 1) // es.DENSE_FRACTION), True),
                        (es.DENSE_MAX + 1, (es.DENSE_MAX + 1) // es.DENSE_FRACTION, False)]:
        used.clear()
        K, M, points = _path(n)
        w, _ = es.smallest_eigenpairs(K, M, k, scale=1e-4, points=points)
        assert bool(used) == dense, (n, k)
        np.testing.assert_allclose(w, _path_eigenvalues(n)[:k], rtol=1e-9, atol=1e-12)
    used.clear()
    K, M, points = _path(20)  # k ≥ n − 1: dense whatever the solver asked
    es.smallest_eigenpairs(K, M, 19, scale=1.0, points=points, solver="lanczos")
    assert used == [19]


def test_bad_jobs_are_refused_with_what_is_wrong():
    K, M, points = _path(10)
    with pytest.raises(ValueError, match="square of the same size"):
        es.smallest_eigenpairs(K, sp.identity(9), 2, scale=1.0)
    with pytest.raises(ValueError, match=r"k must be in 1\.\.10; got 11"):
        es.smallest_eigenpairs(K, M, 11, scale=1.0)
    Md = np.full(10, 0.5)
    Md[[2, 7]] = [0.0, -1.0]
    with pytest.raises(ValueError, match="M must be positive; 2 diagonal entries"):
        es.smallest_eigenpairs(K, sp.diags(Md), 2, scale=1.0)
    Md = np.full(10, 0.5)
    Md[4] = 0.0  # zero alone is not positive either
    with pytest.raises(ValueError, match="M must be positive; 1 diagonal entries"):
        es.smallest_eigenpairs(K, sp.diags(Md), 2, scale=1.0)
    with pytest.raises(ValueError, match="solver must be one of"):
        es.smallest_eigenpairs_many([EigenJob(K, M, 2, 1.0)], solver="eig")


class _CountingPencil:
    """A pencil stand-in for slicing._bracket: ν(c) from a given counting function,
    recording every cut asked for."""

    def __init__(self, nu, n=10_000, k=30):
        self.nu, self.n, self.k, self.asked = nu, n, k, []

    def count_below(self, c):
        self.asked.append(c)
        return c, int(self.nu(c))


def test_bracketing_aims_at_the_middle_of_the_window():
    # a linear count (Weyl's law exact): the secant step lands in the window at once
    p = _CountingPencil(np.floor)
    assert slicing._bracket(p, 0.0, 10.0, 10, 40, 60) == (50.0, 50)
    assert p.asked == [50.0]
    # too many below the first cut: the step back is the larger of the secant and the
    # midpoint with the highest cut known to have too few (here lo)
    p = _CountingPencil(np.floor)
    assert slicing._bracket(p, 0.0, 200.0, 200, 40, 60) == (50.0, 50)
    assert p.asked == [100.0, 50.0]
    # nothing below the first cut: it grows 4x until something is
    p = _CountingPencil(lambda c: np.floor(c - 30.0) if c > 30.0 else 0)
    hi, nu = slicing._bracket(p, 0.0, 1.0, 0, 40, 60)
    assert p.asked[0] == 4.0 and p.asked[1] == 16.0 and 40 <= nu <= 60


def test_a_cluster_jumping_over_the_window_is_bracketed_below_it():
    # ν jumps from 10 to 100 at c = 5: no cut has 40..60; the result is a cut with
    # the fewest eigenvalues above want_lo, between the jump and the first overshoot
    p = _CountingPencil(lambda c: 10 if c < 5.0 else 100, k=30)
    hi, nu = slicing._bracket(p, 0.0, 4.0, 10, 40, 60)
    assert nu == 100 and 5.0 <= hi <= 20.0
    assert all(c >= 0 for c in p.asked) and len(p.asked) == 16
    # when even the best count is below k, the error says so
    p = _CountingPencil(lambda c: 10 if c < 5.0 else 20, k=30)
    with pytest.raises(RuntimeError, match="could not bracket the 30 smallest"):
        slicing._bracket(p, 0.0, 4.0, 10, 40, 60)


def test_every_eigenpair_of_a_small_pencil():
    K, M, points = _path(20)  # k = n: LAPACK, the cut at the last eigenvalue
    w, X = es.smallest_eigenpairs(K, M, 20, scale=1.0, points=points)
    np.testing.assert_allclose(w, _path_eigenvalues(20), atol=1e-12)
    assert np.abs(X.T @ X - np.eye(20)).max() < 1e-12


# --------------------------------------------------------------------------- limits and units
def test_a_block_that_lost_most_of_its_norm_is_reorthogonalised_to_round_off(rng):
    """W almost in the basis's span (the Lanczos process near an invariant subspace):
    one Gram–Schmidt pass leaves a residual of size 1e-9 whose overlap with the basis
    is the first pass's round-off (~ε ‖W‖, i.e. 1e-7 of the residual); the second
    pass, taken because the first removed most of the norm, brings it to round-off."""
    n, bs = 60, 4
    basis, Q = _krylov_of(rng, n, bs, 24, 4)
    locked = basis[:, 16:24]
    W = basis @ rng.standard_normal((24, bs)) + 1e-9 * rng.standard_normal((n, bs))
    W = np.asfortranarray(W)
    lanczos._reorthogonalize(W, Q, locked)
    norms = np.linalg.norm(W, axis=0)
    assert np.all(norms > 1e-10) and np.all(norms < 1e-8)  # the 1e-9 part is kept
    assert np.abs(basis.T @ W / norms).max() < 50 * EPS  # measured 2e-16


def test_the_omega_round_off_term_only_ever_enlarges_the_estimate(rng):
    """Ω estimates the loss of orthogonality |Q_iᵀ Q_{j+1}|; the round-off term models
    what rounding adds to it (ε ‖T‖ √n / σ_min(B_j)), so with it every entry of the
    estimate is larger in magnitude by exactly that term, never smaller."""
    n, bs, j = 200, 3, 4
    A = [0.5 * (a + a.T) for a in rng.standard_normal((j + 1, bs, bs))]
    B = [np.triu(b) + 2 * np.eye(bs) for b in rng.standard_normal((j + 1, bs, bs))]
    cur = 1e-6 * rng.standard_normal((j + 1, bs, bs))
    cur[-1] = np.eye(bs)
    prev = 1e-6 * rng.standard_normal((j, bs, bs))
    prev[-1] = np.eye(bs)
    exact = lanczos._omega_step(prev, cur, A, B[:j], B[j], 0.0, n)
    norm_t = 3.0
    bounded = lanczos._omega_step(prev, cur, A, B[:j], B[j], norm_t, n)
    noise = EPS * norm_t * np.sqrt(n) / np.abs(np.diag(B[j])).min()
    assert np.all(exact != 0)
    np.testing.assert_allclose(np.abs(bounded) - np.abs(exact), noise, rtol=1e-6)


def test_a_slice_with_exactly_one_block_of_space_left_finds_its_eigenpairs():
    """All but one block (bs = 8 dimensions) locked: the process still runs, and the
    eigenpairs of the space left are found (fewer than a block: nothing to do)."""
    n, bs = 60, 8
    K, M, points = _path(n)
    p = pencil.Pencil(EigenJob(K, M, 8, 1.0, points))
    f = p.factor(0.1)
    w, V = np.linalg.eigh(p.Kp.toarray())  # M = I: D-scaled = Euclidean eigenvectors
    free = np.arange(2, 2 + bs)  # the 2nd to 9th eigenpairs are the space left
    locked = np.delete(V, free, axis=1)
    assert locked.shape[1] == n - bs
    lam, Y = lanczos.block_lanczos(f, -1.0, 4.0, bs, seed=0, tol=1e-12, locked=locked, bs=bs)
    np.testing.assert_allclose(np.sort(lam), w[free], rtol=1e-10, atol=1e-12)
    new = Y[:, n - bs:]
    assert np.abs(new.T @ new - np.eye(bs)).max() < 1e-10
    assert np.abs(locked.T @ new).max() < 1e-10


def test_the_lanczos_process_gives_up_at_its_basis_limit(monkeypatch):
    """_limit bounds the basis (a slice that does not converge: an indefinite pencil,
    or too few eigenvalues in the interval); the process stops there even when its
    next scheduled convergence check lies beyond, and returns the pairs converged."""
    n = 400
    K, M, points = _path(n)
    p = pencil.Pencil(EigenJob(K, M, 30, 1e-3, points))
    f = p.factor(0.02)
    applied = []
    real = f.apply
    monkeypatch.setattr(f, "apply", lambda Y, pool=None: applied.append(Y.shape[1])
                        or real(Y, pool))
    monkeypatch.setattr(lanczos, "_limit", lambda n, nl, count, bs: 48)
    lam, Y = lanczos.block_lanczos(f, 0.0, 0.05, 30, seed=0, tol=1e-12,
                                   locked=np.empty((n, 0)))
    assert sum(applied) == 48  # six blocks: the limit, not the check at 2 × 30 = 60
    want = _path_eigenvalues(n)
    assert 0 < lam.size < 30
    assert np.all(np.min(np.abs(lam[:, None] - want[None, :]), axis=1) < 1e-10)


def test_bracketing_is_the_same_in_any_units():
    """Counts are unitless and cuts scale with the spectrum: the bracketing of λ s asks
    for s times the cuts asked for λ and returns s times the cut (s a power of two, so
    the arithmetic is exact). Mixing a cut and a count (best[0] against best[1])
    breaks this."""
    def run(s, nu, hi, nu0):
        p = _CountingPencil(lambda c: nu(c / s))
        return slicing._bracket(p, 0.0, s * hi, nu0, 40, 60), p.asked

    cases = [(np.floor, 200.0, 200),  # too many below the first cut: steps back
             (lambda c: np.floor(100 * c), 2.0, 200),  # the same, 100 per unit
             (lambda c: 10 if c < 5.0 else 100, 4.0, 10),  # a cluster over the window
             (lambda c: 10 if c < 0.05 else 100, 0.04, 10)]
    for nu, hi, nu0 in cases:
        (cut, count), asked = run(1.0, nu, hi, nu0)
        for s in (2.0**-7, 2.0**7):
            (cut_s, count_s), asked_s = run(s, nu, hi, nu0)
            assert count_s == count and cut_s == s * cut
            assert asked_s == [s * c for c in asked]
    # a cut in the window is returned as soon as it is counted
    (cut, count), asked = run(1.0, lambda c: np.floor(100 * c), 2.0, 200)
    assert (cut, count) == (0.5, 50) and asked == [1.0, 0.5]


def test_one_eigenpair_may_be_asked_for():
    K, M, points = _path(10)
    w, X = es.smallest_eigenpairs(K, M, 1, scale=1.0, points=points)
    assert w.size == 1 and abs(w[0]) < 1e-12
    np.testing.assert_allclose(np.abs(X[:, 0]), np.full(10, 10**-0.5), rtol=1e-10)


def test_clusters_are_relative_to_each_eigenvalue_not_the_top_of_the_spectrum():
    # 1 and 1 + 1e-5 differ by 1e-5 relative (ten times CLUSTER_RTOL) whatever lies above
    assert canonical._clusters(np.array([1.0, 1.0 + 1e-5, 1000.0])) == [(0, 1), (1, 2), (2, 3)]
    # near zero, the floor is 1e-3 of the spectrum's top: 0 and 1e-12 are one cluster
    assert canonical._clusters(np.array([0.0, 1e-12, 1000.0])) == [(0, 2), (2, 3)]


@pytest.mark.parametrize("s", [1e-6, 1e6])
def test_arpack_recovers_whole_clusters_in_any_units(ico2_vertex_pencil, s):
    mesh, K, M = ico2_vertex_pencil
    w, X = arpack.arpack_eigenpairs(EigenJob(s * K, M, 6, s / mesh.total_area, mesh.vertices),
                                    1e-10)
    wd = sla.eigh(K.toarray(), M.toarray(), eigvals_only=True)
    assert w.size == 9  # 1 + 3 + 5: the cluster at the cut is whole
    np.testing.assert_allclose(w / s, wd[:9], rtol=1e-8, atol=1e-10)
    assert np.abs(X.T @ M @ X - np.eye(9)).max() < 1e-8


def test_threads_default_to_the_cores_this_process_may_use_and_refuse_a_bad_setting(
        monkeypatch):
    monkeypatch.delenv("COVDER_THREADS", raising=False)
    monkeypatch.setattr(slicing.os, "sched_getaffinity", lambda pid: {0, 1, 2})
    assert slicing._threads() == 3
    monkeypatch.setattr(slicing.os, "sched_getaffinity", lambda pid: set(range(64)))
    assert slicing._threads() == slicing.MAX_THREADS
    monkeypatch.setenv("COVDER_THREADS", " 2 ")
    assert slicing._threads() == 2
    monkeypatch.setenv("COVDER_THREADS", "two")
    with pytest.raises(ValueError, match="COVDER_THREADS must be a positive integer; got 'two'"):
        slicing._threads()


def test_an_inertia_count_voided_by_pivoting_is_none_never_a_wrong_count():
    """Sylvester's count holds for diagonal pivots only: K − cM with an exactly zero
    diagonal (the path graph at c = 2) makes SuperLU pivot off the diagonal, and the
    count is reported as unknown; nearby shifts count exactly."""
    n = 21
    K, M, _ = _path(n)
    want = _path_eigenvalues(n)
    assert pencil.count_eigenvalues_below(K, M, 2.0) is None
    for c in (0.5, 2.05, 3.9):
        assert pencil.count_eigenvalues_below(K, M, c) == int(np.sum(want < c))
    swap = sp.csc_matrix(np.array([[0.0, 1.0], [1.0, 0.0]]))
    assert pencil.count_eigenvalues_below(swap, sp.identity(2), 0.0) is None


def test_the_omega_recurrence_sees_the_blocks_it_estimates(monkeypatch):
    """At step j the ω-recurrence holds Ω_{i,j} for i = 0 … j (the last the identity: a
    block against itself) and Ω_{i,j−1} for i = 0 … j−1, whether or not the first
    block was reorthogonalised: its estimates are of the blocks the basis has."""
    n = 200
    K, M, points = _path(n)
    p = pencil.Pencil(EigenJob(K, M, 8, 1e-3, points))
    seen = []
    real = lanczos._omega_step

    def step(om_prev, om_cur, A, B, Bj, norm_t, n):
        seen.append((len(A), om_prev.shape[0], om_cur.shape[0],
                     np.array_equal(om_cur[-1], np.eye(Bj.shape[0]))))
        return real(om_prev, om_cur, A, B, Bj, norm_t, n)

    monkeypatch.setattr(lanczos, "_omega_step", step)
    lam, _ = lanczos.block_lanczos(p.factor(0.01), 0.0, 0.02, 8, seed=0, tol=1e-12,
                                   locked=np.empty((n, 0)))
    assert lam.size == 8 and len(seen) > 5
    assert all(cur == steps and prev == steps - 1 and eye for steps, prev, cur, eye in seen)


def test_a_perfectly_conditioned_factor_is_stable_at_any_scale():
    """The backward error ‖Ax − b‖ / (‖A‖ ‖x‖ + ‖b‖) is normwise relative: a multiple of
    the identity is solved exactly, whatever its scale (a denominator that cancelled
    ‖A‖ ‖x‖ against ‖b‖ would be 0 here)."""
    for s in (1e-8, 5.0, 1e8):
        A = sp.csc_matrix(s * sp.identity(6))
        lu = sp.linalg.splu(A, permc_spec="NATURAL", diag_pivot_thresh=0.0,
                            options={"SymmetricMode": True})
        assert pencil.Factor._stable(A, lu, 0)


@pytest.mark.parametrize("k, below", [(10, 16), (20, 25), (30, 36), (40, 49)])
def test_weyls_first_guess_of_the_cut_is_right_on_the_sphere(icosphere, monkeypatch, k, below):
    """N(λ) ≈ λ / (4π scale) with scale = 1 / area: on the unit sphere (λ = ℓ(ℓ + 1),
    multiplicity 2ℓ + 1, so N(ℓ(ℓ + 1)) = (ℓ + 1)²) the first guess already has the
    whole clusters up to just past k below it, with no bracketing."""
    from concurrent.futures import ThreadPoolExecutor

    mesh = icosphere(2)
    K, M = dec.laplacian2_pencil(mesh, "circumcentric")
    p = pencil.Pencil(EigenJob(K, M, k, 1 / mesh.total_area, mesh.barycenters))
    monkeypatch.setattr(slicing, "_bracket", lambda *a: pytest.fail("bracketed"))
    with ThreadPoolExecutor(1) as pool:
        [(bounds, counts)] = slicing._plan_slices([p], pool)
    assert counts == [below] and bounds[0] < 0 < bounds[1]


class _MovingPencil(_CountingPencil):
    """ν(c) = ⌊c⌋, and a factorisation near c = 50.4 unstable: its shift moves to 33
    (below the boundary before it)."""

    def __init__(self):
        super().__init__(np.floor, n=10_000, k=60)
        self.scale = 1 / (4 * np.pi)  # Weyl's first cut at 1.05 · 64

    def count_below(self, c):
        c = 33.0 if 50.0 < c < 51.0 else c
        self.asked.append(c)
        return c, int(np.floor(c))


def test_slice_boundaries_increase_even_when_a_shift_moves_past_its_neighbour(monkeypatch):
    from concurrent.futures import ThreadPoolExecutor

    monkeypatch.setattr(slicing, "SLICE_SIZE", 20)  # three slices of the 64 to 72 wanted
    with ThreadPoolExecutor(1) as pool:
        [(bounds, counts)] = slicing._plan_slices([_MovingPencil()], pool)
    assert np.all(np.diff(bounds) > 0)
    assert sum(counts) == int(np.floor(bounds[-1])) and min(counts) >= 0
    assert 64 <= sum(counts) <= 72


def test_each_slice_is_solved_around_a_shift_inside_it(monkeypatch):
    """The lowest slice's shift at LOWEST_SHIFT of its width, the others' at the middle."""
    n = 300
    K, M, points = _path(n)
    p = pencil.Pencil(EigenJob(K + 0.01 * sp.identity(n), M, 12, 1e-3, points))
    shifts = []
    real = p.factor
    monkeypatch.setattr(p, "factor", lambda c: shifts.append(c) or real(c))
    want = 0.01 + _path_eigenvalues(n)
    for seed, (a, b) in enumerate([(0.0, 0.012), (0.012, 0.03)]):
        shifts.clear()
        count = int(np.sum((want >= a) & (want < b)))
        lam, _ = slicing._slice_task(p, a, b, count, seed, 1e-12)
        np.testing.assert_allclose(np.sort(lam), want[(want >= a) & (want < b)], rtol=1e-10)
        frac = slicing.LOWEST_SHIFT if seed == 0 else 0.5
        assert shifts[0] == pytest.approx(a + frac * (b - a), rel=1e-12)


def test_the_spilled_rayleigh_ritz_step_reads_every_row_block(monkeypatch):
    """With the Ritz vectors on disk, the rows are read back block by block (RR_ROWS):
    with blocks of 7 rows the eigenpairs are the in-memory ones bit for bit."""
    from concurrent.futures import ThreadPoolExecutor

    n = 300
    K, M, points = _path(n)
    job = EigenJob(K + 0.01 * sp.identity(n), M, 12, 1e-3, points)
    p = pencil.Pencil(job)
    want = 0.01 + _path_eigenvalues(n)
    b = 0.5 * (want[13] + want[14])
    _, Y = slicing._slice_task(p, 0.0, b, 14, 0, 1e-12)
    monkeypatch.setattr(canonical, "RR_ROWS", 7)
    with ThreadPoolExecutor(2) as pool:
        w1, X1 = canonical.rayleigh_ritz(job, p, [Y.copy()], pool)
        w2, X2 = canonical.rayleigh_ritz(job, p, [Y.copy()], pool, spill=True)
    assert np.array_equal(w1, w2) and np.array_equal(X1, X2)
    np.testing.assert_allclose(w1, want[:w1.size], rtol=1e-10)
