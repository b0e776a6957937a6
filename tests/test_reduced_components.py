"""covder.reduced.components on its own: the merge order of the components' spectra,
the per-component kernel test, and the growth of a component's request when its
list stops below the merged cut (a thin ellipsoid has far more low eigenvalues than
its area's Weyl share)."""

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp

import covder
from covder import shapes
from covder.core import dec
from covder.reduced import components
from covder.reduced.eigensolver import CLUSTER_RTOL, EigenJob


def _solve_recorded(monkeypatch, pieces, offset, k):
    """component_eigenpairs of the P1 pencil of ``pieces`` side by side, recording the
    pairs asked of each component per call of the eigensolver; with the dense
    spectrum of the whole pencil."""
    mesh = shapes.disjoint_union(pieces, [[0, 0, 0], offset])
    K, M = dec.p1_pencil(mesh)
    calls = []
    real = components.smallest_eigenpairs_many
    monkeypatch.setattr(components, "smallest_eigenpairs_many",
                        lambda jobs, solver: calls.append([j.k for j in jobs])
                        or real(jobs, solver=solver))
    job = EigenJob(K, M, k, 1 / mesh.total_area, mesh.vertices)
    [(w, X)] = components.component_eigenpairs(mesh, [job], [mesh.vertex_components],
                                               solver="auto")
    wd = sla.eigh(K.toarray(), M.toarray(), eigvals_only=True)
    return mesh, M, calls, w, X, wd


def test_merge_orders_by_eigenvalue_then_component_then_own_order():
    w0 = np.array([0.0, 2.0, 2.0])
    w1 = np.array([0.0, 1.0, 2.0 * (1 + 0.1 * CLUSTER_RTOL), 3.0])
    got = components._merge([w0, w1], 1.0)
    assert got.tolist() == [[0, 0], [1, 0], [1, 1], [0, 1], [0, 2], [1, 2], [1, 3]]
    # a gap of 10 CLUSTER_RTOL is a gap: the component order no longer decides
    w1[2] = 2.0 * (1 - 10 * CLUSTER_RTOL)
    assert components._merge([w0, w1], 1.0)[3].tolist() == [1, 2]


def test_kernel_components_test_each_block_for_the_constant():
    def path(n):
        main = np.full(n, 2.0)
        main[[0, -1]] = 1.0
        return sp.diags([-np.ones(n - 1), main, -np.ones(n - 1)], [-1, 0, 1])

    K = sp.block_diag([path(5), path(4) + 1e-9 * sp.identity(4), 1e6 * path(3)])
    labels = np.repeat([0, 1, 2], [5, 4, 3])
    assert components.kernel_components(K, labels, 3).tolist() == [True, False, True]
    # relative to each block's own scale, however small its entries
    tiny = sp.block_diag([1e-20 * path(5), 1e-20 * (path(4) + 1e-9 * sp.identity(4))])
    assert components.kernel_components(tiny, labels[:9], 2).tolist() == [True, False]
    blocks = components._blocks(np.array([1, 0, 1, 2, 0]), 3)
    assert [b.tolist() for b in blocks] == [[1, 4], [0, 2], [3]]


def test_a_component_short_of_the_cut_is_solved_again_with_twice_as_many(monkeypatch):
    mesh, M, calls, w, X, wd = _solve_recorded(
        monkeypatch, [shapes.icosphere(2), shapes.ellipsoid(2, axes=(4, 0.15, 0.15))],
        [10, 0, 0], 60)
    areas = np.array([c.area for c in mesh.components])
    first = (np.ceil(60 * areas / areas.sum()) + components.EXTRA_PAIRS).astype(int).tolist()
    assert calls[0] == first
    # one component (the sphere: 53 of its 162 pairs end below the cut) is asked again
    # for twice as many, the other is not re-solved
    assert len(calls) == 2 and len(calls[1]) == 1 and calls[1][0] in [2 * f for f in first]
    np.testing.assert_allclose(w, wd[:60], rtol=1e-9, atol=1e-11)  # measured 1.2e-12
    # every eigenvector on one component; each constant its indicator, positive
    lab = mesh.vertex_components
    on = np.array([np.unique(lab[np.abs(X[:, c]) > 0]).size for c in range(60)])
    assert np.all(on == 1)
    assert np.all(X[:, :2] >= 0) and np.all(X[:, :2].sum(axis=0) > 0)
    assert np.abs(X.T @ M @ X - np.eye(60)).max() < 1e-10


def test_a_component_solved_whole_below_the_cut_is_not_grown_again(monkeypatch):
    # icosphere(0)'s whole P1 spectrum (12 pairs, up to ~12) lies below the 40th pair
    # of the merged list: it is asked for all 12 once, and never again
    _, _, calls, w, _, wd = _solve_recorded(
        monkeypatch, [shapes.icosphere(2), shapes.icosphere(0)], [4, 0, 0], 40)
    assert [12 in c for c in calls].count(True) == 1
    assert wd[39] > 12.0  # the small sphere is complete below the cut
    np.testing.assert_allclose(w, wd[:40], rtol=1e-9, atol=1e-11)


def test_the_components_constants_are_positive_in_any_units():
    """A mesh 30 times larger (its constants n / √area in sum: below 1) has the same
    eigenpairs in its units, λ / 30² and x / 30, each constant still its positive
    indicator; the solver returns them with either sign."""
    base = shapes.disjoint_union([shapes.icosphere(1), shapes.icosphere(0)],
                                 [[0, 0, 0], [4, 0, 0]])
    out = []
    for s in (1.0, 30.0):
        mesh = covder.Mesh(s * base.vertices, base.faces)
        K, M = dec.p1_pencil(mesh)
        job = EigenJob(K, M, 12, 1 / mesh.total_area, mesh.vertices)
        [(w, X)] = components.component_eigenpairs(mesh, [job], [mesh.vertex_components],
                                                   solver="auto")
        assert np.all(X[:, :2] >= 0) and np.all(X[:, :2].sum(axis=0) > 0)
        out.append((w, X))
    assert abs(out[1][1][:, :2].sum(axis=0)).max() < 1  # the case a sign test on −1 misses
    np.testing.assert_allclose(out[1][0] * 30.0**2, out[0][0], rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(out[1][1] * 30.0, out[0][1], atol=1e-9)
