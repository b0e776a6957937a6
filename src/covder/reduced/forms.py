"""The building blocks of the :class:`~covder.reduced.basis.VectorBasis` fields: the
field kinds and the P1 ordering convention, P1 gradient fields, harmonic 1-forms and
fields, and the Whitney sharp of many 1-forms at once (Fisher et al. 2007, eq. 4)."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
from numpy.typing import NDArray
from threadpoolctl import threadpool_limits

from covder.core import dec
from covder.core.mesh import Mesh
from covder.reduced.components import component_eigenpairs
from covder.reduced.eigensolver import EigenJob, smallest_eigenpairs

EXACT, COEXACT, HARMONIC = 0, 1, 2
KIND_NAMES = {EXACT: "exact", COEXACT: "co-exact", HARMONIC: "harmonic"}
#: a P1 co-exact field sorts as if its eigenvalue were λ (1 + this) (basis docstring)
COEXACT_ORDER_PENALTY = 0.02


def p1_order(n_harmonic: int, w_exact: NDArray, w_coexact: NDArray, coexact_offset: int,
             size: int) -> tuple[NDArray, NDArray, NDArray, NDArray, NDArray]:
    """The P1 fields' order (basis docstring): ``(lam, kinds, index, key, order)`` of
    the candidates — n_harmonic harmonic fields, then one exact field per ``w_exact``
    (potential columns 0..) and one co-exact per ``w_coexact`` (columns
    ``coexact_offset``..) — and the first ``size`` of them by the ordering key."""
    lam = np.concatenate([np.zeros(n_harmonic), w_exact, w_coexact])
    kinds = np.concatenate([np.full(n_harmonic, HARMONIC), np.full(w_exact.size, EXACT),
                            np.full(w_coexact.size, COEXACT)])
    index = np.concatenate([np.arange(n_harmonic), np.arange(w_exact.size),
                            coexact_offset + np.arange(w_coexact.size)])
    key = lam * np.where(kinds == COEXACT, 1.0 + COEXACT_ORDER_PENALTY, 1.0)
    return lam, kinds, index, key, np.lexsort((kinds, key))[:size]


def used_potentials(X: NDArray, index: NDArray, kinds: NDArray) -> tuple[NDArray, NDArray]:
    """The potential columns the fields (``index``, ``kinds``) use, and ``index``
    renumbered into them (harmonic fields keep their own index)."""
    used = np.unique(index[kinds != HARMONIC])
    remap = np.full(X.shape[1], -1)
    remap[used] = np.arange(used.size)
    return X[:, used], np.where(kinds == HARMONIC, index, remap[index])


def p1_fields(mesh: Mesh, potentials: NDArray, index: NDArray, kinds: NDArray,
              lam: NDArray, harmonic: NDArray) -> NDArray[np.float64]:
    """(k, m, 3): ``∇φ/√λ`` (exact), ``J∇φ/√λ`` (co-exact) of the potential columns
    ``index`` and the harmonic fields ``harmonic[index]``."""
    k = kinds.size
    out = np.empty((k, mesh.n_faces, 3))
    if potentials.shape[1]:
        grads = (dec.p1_gradient(mesh) @ potentials).T.reshape(-1, mesh.n_faces, 3)
        for kind in (EXACT, COEXACT):
            sel = np.flatnonzero(kinds == kind)
            g = grads[index[sel]] / np.sqrt(lam[sel])[:, None, None]
            out[sel] = g if kind == EXACT else np.cross(mesh.face_normals[None], g)
    sel = np.flatnonzero(kinds == HARMONIC)
    out[sel] = harmonic[index[sel]]
    return out


def stiffness_orthogonal(mesh: Mesh, X: NDArray[np.float64], w: NDArray[np.float64]
                         ) -> NDArray[np.float64]:
    """X re-combined (lower-triangularly: leading spans kept) so that ``Xᵀ K X =
    diag(w)`` to round-off: the canonical basis of a near-degenerate cluster (gap
    below CLUSTER_RTOL) mixes eigenvectors of slightly different eigenvalues, whose
    gradients are then not exactly orthogonal."""
    if X.shape[1] == 0:
        return X
    s = 1.0 / np.sqrt(w)
    G = (X * s).T @ (dec.cotan_stiffness(mesh) @ (X * s))
    L = np.linalg.cholesky(0.5 * (G + G.T))
    return sla.solve_triangular(L, (X * s).T, lower=True).T / s


def boundary_harmonic_fields(mesh: Mesh, rotated: bool) -> NDArray[np.float64]:
    """(Σ (bᵢ - 1), m, 3) L²-orthonormal fields ``J∇h`` (``rotated``) or ``∇h`` of the
    P1 harmonic functions h (``K h = 0`` at the interior vertices) equal to 1 on one
    boundary loop and 0 on the others, for every loop but the first (longest) of its
    component; combinations orthonormalised by the Cholesky factor of ``h_iᵀ K h_j``.
    Closed components of an open mesh carry none (h = 0 there)."""
    import scipy.sparse.linalg as spla

    comp = mesh.vertex_components
    loops, seen = [], set()
    for loop in mesh.boundary_loops:  # longest first: a component's first is its longest
        c = int(comp[loop[0]])
        if c in seen:
            loops.append(loop)
        seen.add(c)
    nh = len(loops)
    if nh == 0:
        return np.zeros((0, mesh.n_faces, 3))
    K = sp.csr_matrix(dec.cotan_stiffness(mesh))
    closed = np.array([c.boundary_loops == 0 for c in mesh.components])
    inner = np.flatnonzero(~mesh.boundary_vertex_mask & ~closed[comp])
    H = np.zeros((mesh.n_vertices, nh))
    for i, loop in enumerate(loops):
        H[loop, i] = 1.0
    rhs = -(K[inner] @ H)
    H[inner] = spla.splu(sp.csc_matrix(K[inner][:, inner])).solve(np.asarray(rhs))
    G = H.T @ (K @ H)
    L = np.linalg.cholesky(0.5 * (G + G.T))
    H = sla.solve_triangular(L, H.T, lower=True).T  # ∫⟨∇h_i, ∇h_j⟩ = δ_ij
    grads = (dec.p1_gradient(mesh) @ H).T.reshape(nh, mesh.n_faces, 3)
    return np.cross(mesh.face_normals[None], grads) if rotated else grads


def p1_harmonic_fields(mesh: Mesh, dual: str, count: int, solver: str) -> NDArray[np.float64]:
    """(count, m, 3) L²-orthonormal harmonic fields ``♯ω − ∇u`` of the P1 construction
    (basis docstring): ω the DEC harmonic 1-forms of ``dual``, u the P1 potential of
    ``♯ω``'s gradient part (``K u = Gᵀ A ♯ω``, one vertex pinned)."""
    import scipy.sparse.linalg as spla

    forms = harmonic_forms(mesh, dual, count, solver)  # (E, count), closed cochains
    H = dec.whitney_sharp(mesh) @ forms  # (3m, count)
    G = dec.p1_gradient(mesh)
    a3 = np.repeat(mesh.face_areas, 3)
    K = dec.cotan_stiffness(mesh)
    rhs = G.T @ (a3[:, None] * H)
    u = np.zeros((mesh.n_vertices, count))
    # one vertex pinned per component (u = 0 there) fixes its constant; on a connected
    # mesh vertex 0
    free = np.ones(mesh.n_vertices, dtype=bool)
    free[np.unique(mesh.vertex_components, return_index=True)[1]] = False
    free = np.flatnonzero(free)
    K = sp.csr_matrix(K)
    u[free] = spla.splu(sp.csc_matrix(K[free][:, free])).solve(rhs[free])
    H = H - G @ u
    Gram = H.T @ (a3[:, None] * H)
    L = np.linalg.cholesky(0.5 * (Gram + Gram.T))
    H = sla.solve_triangular(L, H.T, lower=True)  # (count, 3m), rows orthonormal
    return np.ascontiguousarray(H).reshape(count, mesh.n_faces, 3)


#: faces per chunk when Whitney sharps are applied to many 1-forms at once
_SHARP_CHUNK = 4096


def _sharp_chunk(Ct: NDArray, face_edges: NDArray, formsT: NDArray, f: slice) -> NDArray:
    """(c, 3, k): the Whitney sharps on faces f of the 1-forms formsᵀ (E, k); Ct is
    (F, 3 components, 3 edges)."""
    return np.matmul(Ct[f], formsT[face_edges[f]])  # (c, 3, 3) @ (c, 3 edges, k)


def _sharp_coefficients(mesh: Mesh) -> NDArray[np.float64]:
    # (F, 3 components, 3 edges): per face the matrix applied to its edges' values
    return np.ascontiguousarray(dec.whitney_sharp_coefficients(mesh).transpose(0, 2, 1))


def _face_chunks(m: int) -> list[slice]:
    return [slice(a, min(a + _SHARP_CHUNK, m)) for a in range(0, m, _SHARP_CHUNK)]


def sharp_fields(mesh: Mesh, forms: NDArray[np.float64]) -> NDArray[np.float64]:
    """(k, m, 3) Whitney sharps of the (k, E) 1-forms, face chunk by face chunk (no
    full-size temporary)."""
    Ct = _sharp_coefficients(mesh)
    formsT = np.ascontiguousarray(forms.T)
    k = forms.shape[0]
    out = np.empty((k, mesh.n_faces, 3))
    for f in _face_chunks(mesh.n_faces):
        A = _sharp_chunk(Ct, mesh.face_edges, formsT, f).reshape(-1, k)
        dst = out[:, f].reshape(k, -1)  # a view: (c, 3) is contiguous in each row
        for i in range(0, k, 64):  # transposed in column blocks: cache-friendly
            dst[i:i + 64] = A[:, i:i + 64].T
    return out


def whitney_gram(mesh: Mesh, forms: NDArray[np.float64]) -> NDArray[np.float64]:
    """(k, k) ``∫⟨♯ω_i, ♯ω_j⟩`` of the (E, k) 1-forms' Whitney images: per face chunk a
    symmetric rank update, on two fixed halves of the faces in two threads with
    single-threaded BLAS (the same bits whatever the number of cores)."""
    Ct = _sharp_coefficients(mesh)
    formsT = np.ascontiguousarray(forms)
    sq = np.sqrt(mesh.face_areas)
    k = formsT.shape[1]
    chunks = _face_chunks(mesh.n_faces)
    half = (len(chunks) + 1) // 2

    def part(fs: list[slice]) -> NDArray:
        G = np.zeros((k, k))
        for f in fs:
            A = _sharp_chunk(Ct, mesh.face_edges, formsT, f)
            A *= sq[f, None, None]
            A = A.reshape(-1, k)
            G += A.T @ A
        return G

    with threadpool_limits(1, user_api="blas"), ThreadPoolExecutor(2) as pool:
        G0, G1 = pool.map(part, [chunks[:half], chunks[half:]])
    G = G0 + G1
    return 0.5 * (G + G.T)


def harmonic_forms(mesh: Mesh, dual: str, count: int, solver: str = "auto"
                   ) -> NDArray[np.float64]:
    """(E, count) ⋆1-orthonormal harmonic 1-forms: the kernel of the 1-form pencil
    (count = 2 · genus); on several components the 2gᵢ forms of each component, in
    the order of :attr:`covder.Mesh.components`."""
    K1, M1 = dec.laplacian1_pencil(mesh, dual)
    # 2g eigenpairs at λ = 0: a few ARPACK iterations converge to round-off, which
    # the spectrum slicer (built for hundreds of pairs) does not try to reach
    solver = "arpack" if solver == "auto" else solver
    if mesh.n_components == 1:
        w, X = smallest_eigenpairs(K1, M1, count, scale=1.0 / mesh.total_area,
                                   points=mesh.edge_midpoints, solver=solver)
        return X
    genus = np.array([2 * c.genus for c in mesh.components])
    if count != genus.sum():
        raise ValueError(f"a mesh of {mesh.n_components} components has {genus.sum()} "
                         f"harmonic forms; asked for {count}")
    job = EigenJob(K1, M1, count, 1.0 / mesh.total_area, mesh.edge_midpoints)
    return component_eigenpairs(mesh, [job], [mesh.edge_components], solver=solver,
                                counts=[genus])[0][1]
