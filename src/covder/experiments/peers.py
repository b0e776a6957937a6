"""Knöppel-style smoothest fields from peer libraries, as face fields (Figure 12).

Both peers discretise the connection Laplacian ∇*∇ on *vertex* tangent planes and
take its smallest generalised eigenvector (Knöppel et al. 2013 with n = 1):

* potpourri3d ``MeshVectorHeatSolver(V, F, use_intrinsic_delaunay=False)
  .get_connection_laplacian()``: a complex Hermitian (n, n) matrix on vertex tangent
  coordinates ``z = x + i y`` in the frames ``get_tangent_frames()`` (basis X, basis
  Y, normal), solved with the barycentric vertex areas ``potpourri3d.vertex_areas``
  as mass;
* adobe-lagrange ``polyddg.DifferentialOperators(mesh).connection_laplacian()``: a real
  (2n, 2n) matrix on the local coordinates of ``vertex_tangent_coordinates()``
  (2n × 3n, global → local), with the lumped ``inner_product_0_form()`` ⊗ I₂ as mass.
  ``polyddg.compute_smooth_direction_field(mesh, ops, nrosy=1)`` returns the same
  eigenvector *normalised to unit length* at every vertex (a unit field on the sphere
  has singularities and an unbounded Dirichlet energy as h → 0), so the un-normalised
  eigenvector is taken from the operator; :func:`lagrange_direction_field` gives the
  library's own output for comparison.

A vertex field becomes a face field by averaging the three corner vectors (in R³) and
projecting the mean onto the face plane (:func:`vertex_to_face_field`); it is then
evaluated with covder's energy (:func:`covder.design.field_energies`).

pymeshlab and lagrange each bundle a TBB and only lagrange's serves both, so lagrange's
must be mapped first: ``import covder`` does that (:func:`covder.core.meshlab.preload_tbb`),
so lagrange itself is imported only when a lagrange peer runs (:func:`lagrange_module`).
When pymeshlab was imported before covder and lagrange, no import order can recover, and
:func:`lagrange_module` raises :class:`PeerImportError` saying so.
"""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass
from types import ModuleType

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numpy.typing import NDArray
from threadpoolctl import threadpool_limits

from covder.core.mesh import Mesh
from covder.reduced.eigensolver import TOL_LANCZOS, smallest_eigenpairs
from covder.reduced.eigensolver.job import EigenJob
from covder.reduced.eigensolver.lanczos import block_lanczos
from covder.reduced.eigensolver.pencil import Pencil

__all__ = [
    "PeerImportError",
    "lagrange_module",
    "PeerField",
    "vertex_to_face_field",
    "potpourri3d_smoothest",
    "lagrange_smoothest",
    "lagrange_direction_field",
    "PeerCurvatures",
    "lagrange_principal_curvatures",
    "PeerSpectrum",
    "potpourri3d_connection_spectrum",
    "lagrange_connection_spectrum",
    "PEERS",
]

#: the peers this module drives
PEERS = ("potpourri3d", "lagrange")


class PeerImportError(ImportError):
    """adobe-lagrange cannot be loaded into this process: pymeshlab's TBB was mapped first.

    Raised by :func:`lagrange_module` when pymeshlab was imported before covder and
    lagrange; its message names the cause and the fix (an ``ImportError``).

    Examples
    --------
    >>> from covder.experiments.peers import PeerImportError
    >>> issubclass(PeerImportError, ImportError)
    True
    """


#: what :class:`PeerImportError` says
TBB_CLASH_MESSAGE = (
    "adobe-lagrange cannot be loaded in this process: pymeshlab was imported before both "
    "covder and lagrange, so pymeshlab's older TBB (libtbb.so.12) is the one mapped and "
    "lagrange needs symbols it lacks ({error}). Fix: import covder (or lagrange) before "
    "pymeshlab, e.g. put `import covder` first in the script.")


def lagrange_module() -> ModuleType:
    """The ``lagrange`` module (adobe-lagrange).

    Returns
    -------
    module
        ``lagrange``.

    Raises
    ------
    PeerImportError
        An ``ImportError`` naming the cause and the fix when pymeshlab's TBB, mapped
        first, keeps lagrange from loading.
    ImportError
        Any other import failure (lagrange not installed), re-raised as it is.

    Examples
    --------
    >>> from covder.experiments.peers import lagrange_module
    >>> lagrange_module().__name__
    'lagrange'
    """
    try:
        import lagrange
    except ImportError as exc:
        text = str(exc)
        if "pymeshlab" in sys.modules and "undefined symbol" in text and "tbb" in text:
            raise PeerImportError(TBB_CLASH_MESSAGE.format(error=text)) from exc
        raise
    return lagrange


@dataclass(frozen=True)
class PeerField:
    """A peer's smoothest field.

    Parameters
    ----------
    name : str
        The peer ("potpourri3d" or "lagrange").
    vertex_field : (n, 3) ndarray
        The eigenvector as R³ vectors tangent to the peer's vertex frames.
    face_field : (m, 3) ndarray
        :func:`vertex_to_face_field` of it, scaled to ``∫|V|² = 1`` over the faces.
    eigenvalue : float
        The peer's own energy (its generalised eigenvalue, ∫‖∇V‖² / ∫|V|² in its
        discretisation, 1 / length²).
    seconds : float
        Wall time of the peer's assembly and solve.

    Examples
    --------
    >>> import covder
    >>> from covder.experiments import peers
    >>> mesh = covder.shapes.icosphere(1)
    >>> field = peers.potpourri3d_smoothest(mesh)
    >>> field.name, field.vertex_field.shape, field.face_field.shape
    ('potpourri3d', (42, 3), (80, 3))
    """

    name: str
    vertex_field: NDArray[np.float64]
    face_field: NDArray[np.float64]
    eigenvalue: float
    seconds: float


def vertex_to_face_field(mesh: Mesh, X: NDArray[np.float64]) -> NDArray[np.float64]:
    """Face field from a vertex field: the mean of each face's corners, projected to the face.

    For a smooth tangent field sampled at the vertices the result differs from the field
    at the barycenter by O(h²).

    Parameters
    ----------
    mesh : Mesh
        The surface (n vertices, m faces).
    X : (n, 3) ndarray
        R³ vectors at the vertices.

    Returns
    -------
    (m, 3) ndarray
        Tangent to the faces.

    Raises
    ------
    ValueError
        If ``X`` has another shape or non-finite values.

    Examples
    --------
    >>> import numpy as np
    >>> import covder
    >>> from covder.experiments.peers import vertex_to_face_field
    >>> mesh = covder.shapes.icosphere(1)
    >>> V = vertex_to_face_field(mesh, np.tile([0.0, 0.0, 1.0], (mesh.n_vertices, 1)))
    >>> V.shape, bool(np.allclose(np.sum(V * mesh.face_normals, axis=1), 0))
    ((80, 3), True)
    """
    X = np.asarray(X, dtype=np.float64)
    if X.shape != (mesh.n_vertices, 3):
        raise ValueError(f"vertex field must have shape ({mesh.n_vertices}, 3); got {X.shape}")
    if not np.all(np.isfinite(X)):
        raise ValueError("vertex field has non-finite values")
    return mesh.project_to_faces(X[mesh.faces].mean(axis=1))


def _unit_l2(mesh: Mesh, V: NDArray[np.float64]) -> NDArray[np.float64]:
    return V / np.sqrt(np.sum(mesh.face_areas[:, None] * V * V))


def _real_pencil(K: sp.spmatrix, M: sp.spmatrix) -> tuple[sp.csr_matrix, sp.dia_matrix]:
    """The real symmetric form of a Hermitian pencil on z = x + i y: ``[[Re K, -Im K],
    [Im K, Re K]]`` (each eigenvalue twice: z and i z) and ``diag(M, M)``."""
    K = sp.csr_matrix(K)
    if not np.iscomplexobj(K.data):
        return K, sp.diags(np.asarray(M.diagonal()).real)
    Re, Im = K.real, K.imag
    m = np.asarray(M.diagonal()).real
    return sp.bmat([[Re, -Im], [Im, Re]], format="csr"), sp.diags(np.concatenate([m, m]))


#: eigenvalues past the k-th that :func:`_one_shift_eigenvalues` resolves, to find the
#: gap above the k-th (a cut inside a cluster would void the count)
PEER_PAD = 8
#: relative gap between consecutive eigenvalues that a counting cut may sit in
PEER_GAP = 1e-3


def _one_shift_eigenvalues(K: sp.spmatrix, M: sp.spmatrix, k: int, area: float
                           ) -> NDArray[np.float64] | None:
    """The k smallest eigenvalues of the real pencil from one shift-invert solve, as a
    peer would compute its spectrum: one LDLᵀ factor below the spectrum, block Lanczos
    for k + PEER_PAD pairs, and one inertia count at a cut in the first clear gap above
    the k-th, which tells whether a copy of a repeated eigenvalue was missed (those
    are then found deflated, from the same factor). None when no gap shows or the
    count stays short (the caller then slices the spectrum).

    The spectrum slicer would bracket its cut into a window of k + 4 to k + 12
    eigenvalues below it, which a cluster straddling that window (the icosphere's
    ℓ = 4 connection eigenvalues) turns into a dozen factorisations."""
    n = K.shape[0]
    if n <= k + PEER_PAD + 64:
        return None
    p = Pencil(EigenJob(sp.csr_matrix(K), sp.diags(np.asarray(M.diagonal())), k,
                        1.0 / area))
    with threadpool_limits(1, user_api="blas"):  # as the slicer: the same bits anywhere
        f = p.factor(-0.01 * p.scale)
        lam, Y = block_lanczos(f, f.c, np.inf, k + PEER_PAD, seed=0, tol=TOL_LANCZOS,
                               locked=np.empty((n, 0)))
        order = np.argsort(lam, kind="stable")
        lam, Y = lam[order], Y[:, order]
        if lam.size <= k:
            return None
        # the first clear gap at or above the k-th; else (a copy below was missed, so
        # the k-th found sits a cluster too high) the highest gap below it
        gaps = np.flatnonzero(np.diff(lam) > PEER_GAP * np.maximum(np.abs(lam[1:]), p.scale))
        if gaps.size == 0:
            return None
        j = int(gaps[gaps >= k - 1][0]) if np.any(gaps >= k - 1) else int(gaps[-1])
        c, nu = p.count_below(0.5 * (lam[j] + lam[j + 1]))
        if nu < k:
            return None
        below = lam < c
        lam, Y = lam[below], Y[:, below]
        # copies of a repeated eigenvalue beyond the block size can be missed: restart
        # deflated against the pairs found, as the slicer does, until the count agrees
        for attempt in range(1, 4):
            if lam.size >= nu:
                break
            new, Y = block_lanczos(f, f.c, c, nu - lam.size, seed=attempt, tol=TOL_LANCZOS,
                                   locked=Y)
            if new.size == 0:
                break
            lam = np.concatenate([lam, new])
    return np.sort(lam)[:k] if lam.size == nu else None


def _peer_eigen(K: sp.spmatrix, M: sp.spmatrix, k: int, area: float,
                vectors: bool) -> tuple[NDArray, NDArray | None]:
    """The k smallest eigenpairs of a peer's (Hermitian, diagonal-mass) pencil, with
    covder's eigensolver on its real form (the same solver for every method, so the
    comparison's times are the operators'); ARPACK's shift-invert when that refuses
    the pencil (an indefinite one). Complex eigenvectors are returned for complex K.
    Eigenvalues alone (``vectors=False``) come from one certified shift-invert solve
    (:func:`_one_shift_eigenvalues`) when it succeeds."""
    Kr, Mr = _real_pencil(K, M)
    complex_k = Kr.shape[0] != K.shape[0]
    kk = 2 * k if complex_k else k
    if not vectors:
        w = _one_shift_eigenvalues(Kr, Mr, kk, area)
        if w is not None:
            return w, None
    try:
        w, X = smallest_eigenpairs(Kr, Mr, kk, scale=1.0 / area, solver="auto")
    except (ValueError, RuntimeError):
        w, X = spla.eigsh(sp.csc_matrix(Kr), k=min(Kr.shape[0] - 2, kk + 12),
                          M=sp.csc_matrix(Mr), sigma=-1e-3 / area, which="LM",
                          v0=np.ones(Kr.shape[0]), ncv=min(Kr.shape[0], 2 * kk + 40))
        order = np.argsort(w)
        w, X = w[order][:kk], X[:, order][:, :kk]
    if not vectors:
        return w, None
    if complex_k:
        n = K.shape[0]
        X = X[:n] + 1j * X[n:]
    return w, X


def _smallest(K: sp.spmatrix, M: sp.spmatrix, area: float) -> tuple[float, NDArray]:
    """Smallest eigenpair of the (Hermitian) pencil K x = λ M x."""
    w, X = _peer_eigen(K, M, 1, area, vectors=True)
    return float(w[0]), X[:, 0]


def potpourri3d_smoothest(mesh: Mesh) -> PeerField:
    """The smallest eigenvector of potpourri3d's connection Laplacian.

    Cotan weights, ``use_intrinsic_delaunay=False``, with the barycentric vertex areas as
    mass.

    Parameters
    ----------
    mesh : Mesh
        The surface.

    Returns
    -------
    PeerField
        Named "potpourri3d".

    Examples
    --------
    >>> import covder
    >>> from covder.experiments import peers
    >>> mesh = covder.shapes.icosphere(1)
    >>> round(peers.potpourri3d_smoothest(mesh).eigenvalue, 2)  # the unit sphere: 1
    1.0
    """
    import potpourri3d as pp3d

    t = time.perf_counter()
    V = np.ascontiguousarray(mesh.vertices)
    F = np.ascontiguousarray(mesh.faces)
    solver = pp3d.MeshVectorHeatSolver(V, F, use_intrinsic_delaunay=False)
    L = solver.get_connection_laplacian()
    bx, by, _ = (np.asarray(b) for b in solver.get_tangent_frames())
    M = sp.diags(pp3d.vertex_areas(V, F).astype(np.complex128))
    lam, z = _smallest(L, M, mesh.total_area)
    # fix the arbitrary complex phase: the largest entry real and positive
    z = z * np.exp(-1j * np.angle(z[np.argmax(np.abs(z))]))
    X = z.real[:, None] * bx + z.imag[:, None] * by
    secs = time.perf_counter() - t
    return PeerField("potpourri3d", X, _unit_l2(mesh, vertex_to_face_field(mesh, X)), lam, secs)


def _lagrange_mesh(mesh: Mesh):
    lagrange = lagrange_module()

    sm = lagrange.SurfaceMesh()
    sm.add_vertices(np.array(mesh.vertices, dtype=np.float64, order="C"))
    sm.add_triangles(np.array(mesh.faces, dtype=np.uint32, order="C"))
    return sm


def lagrange_smoothest(mesh: Mesh, beta: float = 1.0) -> PeerField:
    """The smallest eigenvector of adobe-lagrange's polyddg connection Laplacian.

    ``beta`` is its stabilisation weight (default as in
    ``compute_smooth_direction_field``); the mass is the lumped 0-form inner product;
    the eigenvector is mapped to R³ by the transpose of ``vertex_tangent_coordinates()``.

    Parameters
    ----------
    mesh : Mesh
        The surface.
    beta : float, optional
        lagrange's stabilisation weight.

    Returns
    -------
    PeerField
        Named "lagrange".

    Examples
    --------
    >>> import covder
    >>> from covder.experiments import peers
    >>> mesh = covder.shapes.icosphere(1)
    >>> field = peers.lagrange_smoothest(mesh)
    >>> field.name, field.face_field.shape
    ('lagrange', (80, 3))
    """
    lagrange = lagrange_module()

    t = time.perf_counter()
    sm = _lagrange_mesh(mesh)
    ops = lagrange.polyddg.DifferentialOperators(sm)
    L = ops.connection_laplacian(beta=beta)
    M0 = ops.inner_product_0_form()
    M = sp.kron(M0, sp.eye(2))
    lam, y = _smallest(L, M, mesh.total_area)
    T = ops.vertex_tangent_coordinates()  # (2n, 3n): global -> local
    X = np.asarray(T.T @ y).reshape(-1, 3)
    X = X * np.sign(X.ravel()[np.argmax(np.abs(X))])
    secs = time.perf_counter() - t
    return PeerField("lagrange", X, _unit_l2(mesh, vertex_to_face_field(mesh, X)), lam, secs)


def lagrange_direction_field(mesh: Mesh) -> NDArray[np.float64]:
    """adobe-lagrange's own ``compute_smooth_direction_field(mesh, ops, nrosy=1)``.

    Parameters
    ----------
    mesh : Mesh
        The surface (n vertices).

    Returns
    -------
    (n, 3) ndarray
        Unit vertex vectors (the normalised smallest eigenvector).

    Examples
    --------
    >>> import covder
    >>> from covder.experiments import peers
    >>> mesh = covder.shapes.icosphere(1)
    >>> import numpy as np
    >>> D = peers.lagrange_direction_field(mesh)
    >>> D.shape, bool(np.allclose(np.linalg.norm(D, axis=1), 1))
    ((42, 3), True)
    """
    lagrange = lagrange_module()

    sm = _lagrange_mesh(mesh)
    ops = lagrange.polyddg.DifferentialOperators(sm)
    aid = lagrange.polyddg.compute_smooth_direction_field(sm, ops, nrosy=1)
    return np.array(sm.attribute(aid).data, dtype=np.float64)


# --------------------------------------------------------------------------- curvature
@dataclass(frozen=True)
class PeerCurvatures:
    """adobe-lagrange's per-vertex principal curvatures.

    Parameters
    ----------
    kmin, kmax : (n,) ndarray
        The principal curvatures, ``kmin <= kmax``.
    dmin, dmax : (n, 3) ndarray
        Their directions.
    seconds : float
        Wall time of the operators and the curvatures.

    Examples
    --------
    >>> import covder
    >>> from covder.experiments import peers
    >>> mesh = covder.shapes.icosphere(1)
    >>> curv = peers.lagrange_principal_curvatures(mesh)
    >>> curv.kmin.shape, bool((curv.kmin <= curv.kmax).all())
    ((42,), True)
    """

    kmin: NDArray[np.float64]
    kmax: NDArray[np.float64]
    dmin: NDArray[np.float64]
    dmax: NDArray[np.float64]
    seconds: float


def lagrange_principal_curvatures(mesh: Mesh) -> PeerCurvatures:
    """``lagrange.polyddg.compute_principal_curvatures(mesh, ops)``, timed from the mesh.

    The eigenvalues of its per-vertex adjoint shape operator (positive on a convex mesh
    with outward normals, like covder's); the time covers building
    ``DifferentialOperators`` and the curvatures.

    Parameters
    ----------
    mesh : Mesh
        The surface.

    Returns
    -------
    PeerCurvatures

    Examples
    --------
    >>> import covder
    >>> from covder.experiments import peers
    >>> mesh = covder.shapes.icosphere(1)
    >>> curv = peers.lagrange_principal_curvatures(mesh)
    >>> bool((curv.kmin > 0).all())  # convex
    True
    """
    lagrange = lagrange_module()

    sm = _lagrange_mesh(mesh)
    t = time.perf_counter()
    ops = lagrange.polyddg.DifferentialOperators(sm)
    ids = lagrange.polyddg.compute_principal_curvatures(sm, ops)
    secs = time.perf_counter() - t
    kmin, kmax, dmin, dmax = (np.array(sm.attribute(i).data, dtype=np.float64) for i in ids)
    return PeerCurvatures(kmin, kmax, dmin.reshape(-1, 3), dmax.reshape(-1, 3), secs)


# --------------------------------------------------------------------------- spectra
@dataclass(frozen=True)
class PeerSpectrum:
    """The smallest generalised eigenvalues of a peer's connection (or scalar) Laplacian.

    Counted as real eigenvalues (a complex eigenvalue of potpourri3d's Hermitian operator
    on ``z = x + i y`` stands for the two real fields z and i z, so it is listed twice);
    ascending, 1 / length².

    Parameters
    ----------
    name : str
        The peer.
    eigenvalues : (count,) ndarray
        Ascending.
    seconds : float
        Assembly and eigensolve.

    Examples
    --------
    >>> import covder
    >>> from covder.experiments import peers
    >>> mesh = covder.shapes.icosphere(1)
    >>> spectrum = peers.potpourri3d_connection_spectrum(mesh, 4)
    >>> spectrum.name, spectrum.eigenvalues.shape
    ('potpourri3d', (4,))
    """

    name: str
    eigenvalues: NDArray[np.float64]
    seconds: float


def _smallest_k(K: sp.spmatrix, M: sp.spmatrix, k: int, area: float) -> NDArray[np.float64]:
    """The k smallest eigenvalues of K x = λ M x (:func:`_peer_eigen`: complete, whole
    clusters, by Sylvester's inertia; a complex Hermitian K gives each twice)."""
    return np.sort(_peer_eigen(K, M, k, area, vectors=False)[0])[:k]


def potpourri3d_connection_spectrum(mesh: Mesh, count: int) -> PeerSpectrum:
    """The ``count`` smallest real eigenvalues of potpourri3d's connection Laplacian.

    ``MeshVectorHeatSolver(..., use_intrinsic_delaunay=False)``, cotan weights, with the
    barycentric vertex areas as mass (``count / 2`` complex eigenpairs, each twice).

    Parameters
    ----------
    mesh : Mesh
        The surface.
    count : int
        How many real eigenvalues.

    Returns
    -------
    PeerSpectrum
        Named "potpourri3d".

    Examples
    --------
    >>> import covder
    >>> from covder.experiments import peers
    >>> mesh = covder.shapes.icosphere(1)
    >>> peers.potpourri3d_connection_spectrum(mesh, 4).eigenvalues.round(2)  # sphere: ℓ(ℓ+1) - 1
    array([1., 1., 1., 1.])
    """
    import potpourri3d as pp3d

    t = time.perf_counter()
    V = np.ascontiguousarray(mesh.vertices)
    F = np.ascontiguousarray(mesh.faces)
    solver = pp3d.MeshVectorHeatSolver(V, F, use_intrinsic_delaunay=False)
    L = solver.get_connection_laplacian()
    M = sp.diags(pp3d.vertex_areas(V, F).astype(np.complex128))
    # the real form lists each complex eigenvalue twice, as PeerSpectrum counts them
    w = np.sort(_peer_eigen(L, M, (int(count) + 1) // 2, mesh.total_area, vectors=False)[0])
    secs = time.perf_counter() - t
    return PeerSpectrum("potpourri3d", w[: int(count)], secs)


def lagrange_connection_spectrum(mesh: Mesh, count: int, beta: float = 1.0) -> PeerSpectrum:
    """The ``count`` smallest eigenvalues of adobe-lagrange's polyddg connection Laplacian.

    ``connection_laplacian(beta)`` (real, 2n × 2n) with the lumped 0-form inner product ⊗
    I₂ as mass.

    Parameters
    ----------
    mesh : Mesh
        The surface.
    count : int
        How many eigenvalues.
    beta : float, optional
        lagrange's stabilisation weight.

    Returns
    -------
    PeerSpectrum
        Named "lagrange".

    Examples
    --------
    >>> import covder
    >>> from covder.experiments import peers
    >>> mesh = covder.shapes.icosphere(1)
    >>> spectrum = peers.lagrange_connection_spectrum(mesh, 4)
    >>> spectrum.name, spectrum.eigenvalues.shape
    ('lagrange', (4,))
    """
    lagrange = lagrange_module()

    t = time.perf_counter()
    sm = _lagrange_mesh(mesh)  # must outlive ops (ops keeps a reference into it)
    ops = lagrange.polyddg.DifferentialOperators(sm)
    L = ops.connection_laplacian(beta=beta)
    M = sp.kron(ops.inner_product_0_form(), sp.eye(2))
    w = _smallest_k(L, M, int(count), mesh.total_area)
    return PeerSpectrum("lagrange", w, time.perf_counter() - t)


def potpourri3d_laplace_spectrum(mesh: Mesh, count: int) -> PeerSpectrum:
    """The ``count`` smallest eigenvalues of potpourri3d's cotan Laplacian with its
    vertex areas as mass: on an open mesh the natural (Neumann) condition."""
    import potpourri3d as pp3d

    t = time.perf_counter()
    V = np.ascontiguousarray(mesh.vertices)
    F = np.ascontiguousarray(mesh.faces)
    L = pp3d.cotan_laplacian(V, F)
    M = sp.diags(pp3d.vertex_areas(V, F))
    w = np.sort(_peer_eigen(L, M, int(count), mesh.total_area, vectors=False)[0])
    return PeerSpectrum("potpourri3d", w[: int(count)], time.perf_counter() - t)


def lagrange_laplace_spectrum(mesh: Mesh, count: int) -> PeerSpectrum:
    """The ``count`` smallest eigenvalues of adobe-lagrange's polyddg ``laplacian()``
    with ``inner_product_0_form()`` as mass (natural condition on an open mesh)."""
    lagrange = lagrange_module()

    t = time.perf_counter()
    sm = _lagrange_mesh(mesh)  # must outlive ops (ops keeps a reference into it)
    ops = lagrange.polyddg.DifferentialOperators(sm)
    K = ops.laplacian()  # positive semidefinite
    w = _smallest_k(K, ops.inner_product_0_form(), int(count), mesh.total_area)
    return PeerSpectrum("lagrange", w, time.perf_counter() - t)
