"""Eigenpairs of a mesh of several connected components, solved one component at a time.

On a mesh of c components every pencil of the bases (the P1 and DEC Laplacians) is
block diagonal once its unknowns are grouped by component: its spectrum is the union
of the components' spectra and its kernel holds one constant per component (χ and
the harmonic forms are per component too: χ = Σ (2 − 2gᵢ − bᵢ)). Solving the whole
pencil returns the kernel as an arbitrary rotation of the c indicator functions, and
mixes the components in every cluster of equal eigenvalues (two equal spheres). So
:func:`component_eigenpairs` solves each component's block with
:mod:`covder.eigensolver` and merges the lists by eigenvalue:

* every eigenvector lives on one component; ties (equal eigenvalues within the
  eigensolver's ``CLUSTER_RTOL``) are ordered by component (largest first,
  :attr:`covder.Mesh.face_components`), then by the component's own order;
* a component's constant (its kernel vector where the block has one) is its
  normalised indicator function, positive;
* a connected mesh goes straight to :func:`~covder.eigensolver.smallest_eigenpairs_many`,
  bit for bit as before.

Each component is asked for ``⌈k aᵢ / A⌉ + 12`` pairs (Weyl's law: eigenvalues below
λ grow like the area), and a component whose list does not reach past the merged
cut is solved again with twice as many, so the merged list is complete.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from covder.core.mesh import Mesh
from covder.reduced.eigensolver import CLUSTER_RTOL, EigenJob, smallest_eigenpairs_many

__all__ = ["component_eigenpairs", "kernel_components"]

#: pairs asked of each component beyond its share of k
EXTRA_PAIRS = 12


def _blocks(labels: NDArray[np.int64], count: int) -> list[NDArray[np.int64]]:
    """The unknowns of each component, increasing."""
    order = np.argsort(labels, kind="stable")
    return np.split(order, np.cumsum(np.bincount(labels, minlength=count))[:-1])


def _sub_job(job: EigenJob, idx: NDArray[np.int64], k: int, area: float) -> EigenJob:
    K = sp.csr_matrix(job.K)[idx][:, idx]
    M = sp.diags(np.asarray(job.M.diagonal())[idx])
    points = None if job.points is None else np.asarray(job.points)[idx]
    return EigenJob(K, M, k, 1.0 / area, points)


def kernel_components(K: sp.spmatrix, labels: NDArray[np.int64], count: int) -> NDArray[np.bool_]:
    """Whether each component's block of K has the constant in its kernel.

    Rows summing to zero, as the eigensolver's own test.

    Parameters
    ----------
    K : (n, n) sparse matrix
        A stiffness, block diagonal by component.
    labels : (n,) int64
        The component of each unknown.
    count : int
        The number of components.

    Returns
    -------
    (count,) bool

    Examples
    --------
    >>> import covder
    >>> from covder.core import dec
    >>> from covder.reduced.components import kernel_components
    >>> mesh = covder.shapes.two_spheres(1)
    >>> kernel_components(dec.cotan_stiffness(mesh), mesh.vertex_components, 2)
    array([ True,  True])
    """
    K = sp.csr_matrix(K)
    rowsum = np.abs(K @ np.ones(K.shape[0]))
    scale = np.asarray(abs(K).sum(axis=1)).ravel()
    worst = np.zeros(count)
    np.maximum.at(worst, labels, rowsum)
    size = np.zeros(count)
    np.maximum.at(size, labels, scale)
    return worst <= 1e-12 * np.maximum(size, 1e-300)


def _merge(w_parts: list[NDArray], scale: float) -> NDArray[np.int64]:
    """(total, 2) (component, index) of the merged order: by eigenvalue, ties (one
    cluster within CLUSTER_RTOL) by component, then by the component's order."""
    lam = np.concatenate(w_parts)
    comp = np.concatenate([np.full(w.size, c) for c, w in enumerate(w_parts)])
    idx = np.concatenate([np.arange(w.size) for w in w_parts])
    order = np.argsort(lam, kind="stable")
    w = lam[order]
    gap = np.diff(w) > CLUSTER_RTOL * np.maximum(np.abs(w[1:]), 1e-3 * scale)
    cluster = np.concatenate([[0], np.cumsum(gap)])
    order = order[np.lexsort((idx[order], comp[order], cluster))]
    return np.stack([comp[order], idx[order]], axis=1)


def component_eigenpairs(
    mesh: Mesh, jobs: list[EigenJob], labels: list[NDArray[np.int64]], *, solver: str,
    counts: list[NDArray[np.int64]] | None = None,
) -> list[tuple[NDArray[np.float64], NDArray[np.float64]]]:
    """:func:`~covder.eigensolver.smallest_eigenpairs_many` on a mesh of several components.

    For each job, the ``job.k`` smallest eigenpairs of its pencil, each eigenvector
    supported on one component (module docstring). With ``counts[j]`` given, exactly
    that many pairs are taken from each component (the 2gᵢ harmonic forms) instead of
    the k smallest overall. A connected mesh goes straight to the eigensolver.

    Parameters
    ----------
    mesh : Mesh
        The surface (its components).
    jobs : list of EigenJob
        The pencils.
    labels : list of (n_j,) int64
        ``labels[j]`` is the component of each unknown of job j (vertices, faces,
        edges, or a subset such as the interior vertices).
    solver : str
        The eigensolver (``"auto"``, ``"arpack"``, ``"dense"``).
    counts : list of (c,) int64, optional
        Pairs per component, for each job.

    Returns
    -------
    list of (eigenvalues (k,), eigenvectors (n, k))
        One pair of arrays per job.

    Examples
    --------
    Two unit spheres: two constants (one per sphere, positive), then the ℓ = 1
    functions of each:

    >>> import numpy as np
    >>> import covder
    >>> from covder.core import dec
    >>> from covder.reduced.components import component_eigenpairs
    >>> from covder.reduced.eigensolver import EigenJob
    >>> mesh = covder.shapes.two_spheres(1)
    >>> K, M = dec.p1_pencil(mesh)
    >>> job = EigenJob(K, M, 4, 1.0 / mesh.total_area, mesh.vertices)
    >>> [(w, X)] = component_eigenpairs(mesh, [job], [mesh.vertex_components], solver="dense")
    >>> np.round(w, 1) + 0.0, X.shape
    (array([0., 0., 2., 2.]), (84, 4))
    >>> bool((X[:, :2] >= 0).all())
    True
    """
    c = mesh.n_components
    if c == 1:
        return smallest_eigenpairs_many(jobs, solver=solver)
    areas = np.array([comp.area for comp in mesh.components])
    total = float(areas.sum())
    out = []
    for j, job in enumerate(jobs):
        blocks = _blocks(np.asarray(labels[j], dtype=np.int64), c)
        sizes = np.array([b.size for b in blocks])
        if counts is not None:
            want = np.minimum(np.asarray(counts[j], dtype=np.int64), sizes)
        else:
            want = np.minimum(sizes, np.ceil(job.k * areas / total).astype(np.int64)
                              + EXTRA_PAIRS)
        kernel = kernel_components(job.K, labels[j], c)
        solved: dict[int, tuple[NDArray, NDArray]] = {}
        while True:
            todo = [i for i in range(c) if want[i] > 0 and (
                i not in solved or solved[i][0].size < want[i])]
            if todo:
                res = smallest_eigenpairs_many(
                    [_sub_job(job, blocks[i], int(want[i]), areas[i]) for i in todo],
                    solver=solver)
                solved.update(zip(todo, res, strict=True))
            w_parts = [solved[i][0] if i in solved else np.empty(0) for i in range(c)]
            merged = _merge(w_parts, job.scale)
            if counts is not None:
                break
            k = min(int(job.k), merged.shape[0])
            cut = w_parts[merged[k - 1, 0]][merged[k - 1, 1]]
            # a component whose list stops at or below the cut may miss pairs there
            grow = [i for i in range(c) if want[i] < sizes[i] and w_parts[i].size
                    and w_parts[i][-1] <= cut * (1 + CLUSTER_RTOL) + 1e-3 * CLUSTER_RTOL
                    * job.scale]
            if not grow:
                merged = merged[:k]
                break
            for i in grow:
                want[i] = min(2 * want[i], sizes[i])
        n = job.K.shape[0]
        w = np.array([w_parts[ci][ii] for ci, ii in merged])
        X = np.zeros((n, merged.shape[0]))
        for col, (ci, ii) in enumerate(merged):
            x = solved[ci][1][:, ii]
            if ii == 0 and kernel[ci] and x.sum() < 0:
                x = -x  # the component's constant: its indicator, positive
            X[blocks[ci], col] = x
        out.append((w, X))
    return out
