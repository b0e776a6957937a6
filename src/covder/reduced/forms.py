"""The building blocks of the :class:`~covder.reduced.basis.VectorBasis` fields: the
field kinds and the P1 ordering convention, P1 gradient fields, harmonic 1-forms and
fields, and the Whitney sharp of many 1-forms at once (Fisher et al. 2007, eq. 4)."""

from __future__ import annotations

from collections.abc import Callable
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
    """The P1 fields' order (basis docstring) and the first ``size`` candidates by it.

    The candidates are n_harmonic harmonic fields, then one exact field per
    ``w_exact`` (potential columns 0..) and one co-exact per ``w_coexact`` (columns
    ``coexact_offset``..); a co-exact field sorts as if its eigenvalue were
    ``λ (1 + COEXACT_ORDER_PENALTY)``, ties by kind.

    Parameters
    ----------
    n_harmonic : int
        Harmonic candidates (eigenvalue 0).
    w_exact, w_coexact : (n,) float64
        The eigenvalues of the exact and co-exact candidates.
    coexact_offset : int
        The potential column of the first co-exact candidate.
    size : int
        How many to keep.

    Returns
    -------
    lam : (c,) float64
        The candidates' eigenvalues.
    kinds : (c,) int
        EXACT, COEXACT or HARMONIC.
    index : (c,) int
        Their potential columns (harmonic: their own index).
    key : (c,) float64
        The ordering key.
    order : (size,) int
        The chosen candidates, in order.

    Examples
    --------
    >>> import numpy as np
    >>> from covder.reduced.forms import p1_order
    >>> w = np.array([2.0, 6.0])
    >>> lam, kinds, index, key, order = p1_order(0, w, w, 2, 3)
    >>> kinds[order], index[order]
    (array([0, 1, 0]), array([0, 2, 1]))
    """
    lam = np.concatenate([np.zeros(n_harmonic), w_exact, w_coexact])
    kinds = np.concatenate([np.full(n_harmonic, HARMONIC), np.full(w_exact.size, EXACT),
                            np.full(w_coexact.size, COEXACT)])
    index = np.concatenate([np.arange(n_harmonic), np.arange(w_exact.size),
                            coexact_offset + np.arange(w_coexact.size)])
    key = lam * np.where(kinds == COEXACT, 1.0 + COEXACT_ORDER_PENALTY, 1.0)
    return lam, kinds, index, key, np.lexsort((kinds, key))[:size]


def used_potentials(X: NDArray, index: NDArray, kinds: NDArray, view: bool = False
                    ) -> tuple[NDArray, NDArray]:
    """The potential columns the fields use, and their index renumbered into them.

    Harmonic fields keep their own index. With ``view`` a contiguous run of columns
    is returned as a view of X (no copy: a P1 basis reusing a scalar basis's
    eigenvectors shares them).

    Parameters
    ----------
    X : (n, p) float64
        Potentials (P1 eigenfunctions).
    index : (k,) int
        The fields' potential columns (or harmonic index).
    kinds : (k,) int
        Their kinds.
    view : bool, default False
        Return a view of X where the columns used are a contiguous run.

    Returns
    -------
    potentials : (n, u) float64
        The u columns used, increasing.
    index : (k,) int
        Renumbered into them.

    Examples
    --------
    >>> import numpy as np
    >>> from covder.reduced.forms import COEXACT, EXACT, used_potentials
    >>> X = np.arange(12.0).reshape(3, 4)
    >>> P, idx = used_potentials(X, np.array([3, 1, 3]), np.array([EXACT, EXACT, COEXACT]))
    >>> P.shape, idx
    ((3, 2), array([1, 0, 1]))
    """
    used = np.unique(index[kinds != HARMONIC])
    remap = np.full(X.shape[1], -1)
    remap[used] = np.arange(used.size)
    run = view and used.size and used[-1] - used[0] + 1 == used.size
    P = X[:, used[0]:used[-1] + 1] if run else X[:, used]
    return P, np.where(kinds == HARMONIC, index, remap[index])


def p1_fields(mesh: Mesh, potentials: NDArray, index: NDArray, kinds: NDArray,
              lam: NDArray, harmonic: NDArray) -> NDArray[np.float64]:
    """The P1 vector fields: ``∇φ/√λ`` (exact), ``J∇φ/√λ`` (co-exact) and harmonic fields.

    Parameters
    ----------
    mesh : Mesh
        The surface (m faces).
    potentials : (n, u) float64
        P1 functions φ (vertex values).
    index : (k,) int
        Each field's potential column (or harmonic index).
    kinds : (k,) int
        EXACT, COEXACT or HARMONIC.
    lam : (k,) float64
        The eigenvalues λ.
    harmonic : (h, m, 3) float64
        The harmonic fields, indexed by ``index`` for harmonic kinds.

    Returns
    -------
    (k, m, 3) float64
        L²-orthonormal when φ are stiffness-orthogonal eigenfunctions.

    Examples
    --------
    >>> import numpy as np
    >>> import scipy.linalg as sla
    >>> import covder
    >>> from covder.core import dec
    >>> from covder.reduced.forms import COEXACT, EXACT, p1_fields
    >>> mesh = covder.shapes.icosphere(1)
    >>> K, M = dec.p1_pencil(mesh)
    >>> w, X = sla.eigh(K.toarray(), M.toarray(), subset_by_index=[1, 3])
    >>> kinds = np.array([EXACT, EXACT, EXACT, COEXACT, COEXACT, COEXACT])
    >>> F = p1_fields(mesh, X, np.r_[0:3, 0:3], kinds, np.r_[w, w], np.zeros((0, 80, 3)))
    >>> F.shape, bool(np.allclose(np.einsum("kfc,lfc,f->kl", F, F, mesh.face_areas), np.eye(6)))
    ((6, 80, 3), True)
    """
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


def p1_frame_fields(mesh: Mesh, potentials: NDArray, index: NDArray, kinds: NDArray,
                    lam: NDArray, harmonic: NDArray, frames: NDArray[np.float64]
                    ) -> NDArray[np.float64]:
    """The P1 fields of :func:`p1_fields` in each face's tangent frame, face chunk by
    face chunk: neither the (3m, u) gradients nor the (k, m, 3) ambient fields are
    formed.

    On a face ``∇φ = Σ_i φ_i ∇b_i`` over its corners i, so its frame coordinates are
    ``(a, b) = Σ_i φ_i (⟨∇b_i, e_1⟩, ⟨∇b_i, e_2⟩)``; in the right-handed frame
    ``(e_1, e_2 = n × e_1, n)`` the co-exact ``J∇φ = n × ∇φ = a e_2 - b e_1`` is
    ``(-b, a)``. The few harmonic fields are projected on the frames as they are.
    The chunks are formed on the two fixed halves of the faces in two threads.

    Parameters
    ----------
    mesh : Mesh
        The surface (m faces).
    potentials, index, kinds, lam, harmonic
        As for :func:`p1_fields`.
    frames : (m, 2, 3) float64
        Orthonormal face frames ``(e_1, e_2 = n × e_1)``
        (:func:`covder.core.operators.face_frames`).

    Returns
    -------
    (k, m, 2) float64
        ``P[i, f, a] = ⟨Ψ_i, e_a⟩`` on face f, Ψ the fields of :func:`p1_fields`.

    Examples
    --------
    >>> import numpy as np
    >>> import scipy.linalg as sla
    >>> import covder
    >>> from covder.core import dec
    >>> from covder.core.operators import face_frames
    >>> from covder.reduced.forms import COEXACT, EXACT, p1_fields, p1_frame_fields
    >>> mesh = covder.shapes.icosphere(1)
    >>> K, M = dec.p1_pencil(mesh)
    >>> w, X = sla.eigh(K.toarray(), M.toarray(), subset_by_index=[1, 3])
    >>> kinds = np.array([EXACT, COEXACT, EXACT, COEXACT])
    >>> args = (mesh, X, np.r_[0, 0, 2, 1], kinds, w[[0, 0, 2, 1]], np.zeros((0, 80, 3)))
    >>> E = face_frames(mesh)
    >>> P = p1_frame_fields(*args, E)
    >>> P.shape, bool(np.allclose(np.einsum("kfa,fac->kfc", P, E), p1_fields(*args)))
    ((4, 80, 2), True)
    """
    k = kinds.size
    out = np.empty((k, mesh.n_faces, 2))
    ex, co = np.flatnonzero(kinds == EXACT), np.flatnonzero(kinds == COEXACT)
    ha = np.flatnonzero(kinds == HARMONIC)
    s_ex, s_co = np.sqrt(lam[ex])[:, None], np.sqrt(lam[co])[:, None]
    i_ex, i_co = index[ex], index[co]
    grads = dec.barycentric_gradients(mesh)  # (m, corner, component)
    faces = mesh.faces
    if ha.size:
        out[ha] = np.einsum("hfc,fac->hfa", harmonic[index[ha]], frames)

    def fields(fs: list[slice]) -> None:
        for f in fs:
            W = np.matmul(frames[f], grads[f].transpose(0, 2, 1))  # (c, 2 dirs, 3 corners)
            # (u, c, 2): the frame coordinates of the potentials' gradients
            A = np.matmul(W, potentials[faces[f]]).transpose(2, 0, 1)
            out[ex, f] = A[i_ex] / s_ex[:, :, None]
            out[co, f, 0] = -A[i_co, :, 1] / s_co
            out[co, f, 1] = A[i_co, :, 0] / s_co

    if potentials.shape[1]:
        _two_halves(mesh, fields)
    return out


def stiffness_orthogonal(mesh: Mesh, X: NDArray[np.float64], w: NDArray[np.float64]
                         ) -> NDArray[np.float64]:
    """X re-combined so that ``Xᵀ K X = diag(w)`` to round-off.

    Lower-triangularly: the leading spans are kept.

    The canonical basis of a near-degenerate cluster (gap below CLUSTER_RTOL) mixes
    eigenvectors of slightly different eigenvalues, whose gradients are then not
    exactly orthogonal.

    Parameters
    ----------
    mesh : Mesh
        The surface (its cotan stiffness K).
    X : (n, p) float64
        P1 eigenfunctions.
    w : (p,) float64
        Their (positive) eigenvalues.

    Returns
    -------
    (n, p) float64

    Examples
    --------
    >>> import numpy as np
    >>> import scipy.linalg as sla
    >>> import covder
    >>> from covder.core import dec
    >>> from covder.reduced.forms import stiffness_orthogonal
    >>> mesh = covder.shapes.icosphere(1)
    >>> K, M = dec.p1_pencil(mesh)
    >>> w, X = sla.eigh(K.toarray(), M.toarray(), subset_by_index=[1, 4])
    >>> Y = stiffness_orthogonal(mesh, X, w)
    >>> bool(np.allclose(Y.T @ (dec.cotan_stiffness(mesh) @ Y), np.diag(w)))
    True
    """
    if X.shape[1] == 0:
        return X
    s = 1.0 / np.sqrt(w)
    G = (X * s).T @ (dec.cotan_stiffness(mesh) @ (X * s))
    L = np.linalg.cholesky(0.5 * (G + G.T))
    return sla.solve_triangular(L, (X * s).T, lower=True).T / s


def boundary_harmonic_fields(mesh: Mesh, rotated: bool) -> NDArray[np.float64]:
    """The L²-orthonormal boundary-harmonic fields ``J∇h`` (``rotated``) or ``∇h`` of an open mesh.

    h are the P1 harmonic functions (``K h = 0`` at the interior vertices) equal to
    1 on one boundary loop and 0 on the others, for every loop but the first
    (longest) of its component; combinations orthonormalised by the Cholesky factor
    of ``h_iᵀ K h_j``. Closed components of an open mesh carry none (h = 0 there).

    Parameters
    ----------
    mesh : Mesh
        An open mesh (m faces).
    rotated : bool
        ``J∇h`` (tangential bases) or ``∇h`` (normal bases).

    Returns
    -------
    (Σ (bᵢ - 1), m, 3) float64
        bᵢ the boundary loops of component i.

    Examples
    --------
    An annulus has one such field, the rotation around the hole:

    >>> import numpy as np
    >>> import covder
    >>> from covder.reduced.forms import boundary_harmonic_fields
    >>> mesh = covder.shapes.annulus(16)
    >>> H = boundary_harmonic_fields(mesh, rotated=True)
    >>> H.shape, bool(np.isclose(np.sum(mesh.face_areas[:, None] * H[0] ** 2), 1.0))
    ((1, 96, 3), True)
    """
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
    """The L²-orthonormal harmonic fields ``♯ω − ∇u`` of the P1 construction (basis docstring).

    ω are the DEC harmonic 1-forms of ``dual``, u the P1 potential of ``♯ω``'s
    gradient part (``K u = Gᵀ A ♯ω``, one vertex pinned per component).

    Parameters
    ----------
    mesh : Mesh
        A closed surface of genus g (m faces).
    dual : str
        The DEC dual of the harmonic forms.
    count : int
        2g.
    solver : str
        The eigensolver (:func:`harmonic_forms`).

    Returns
    -------
    (count, m, 3) float64

    Examples
    --------
    >>> import numpy as np
    >>> import covder
    >>> from covder.reduced.forms import p1_harmonic_fields
    >>> mesh = covder.shapes.torus(1)
    >>> H = p1_harmonic_fields(mesh, "barycentric", 2, "auto")
    >>> H.shape, bool(np.allclose(np.einsum("kfc,lfc,f->kl", H, H, mesh.face_areas), np.eye(2)))
    ((2, 832, 3), True)
    """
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


def face_chunks(n_faces: int, chunk: int) -> list[slice]:
    """Consecutive face slices of at most ``chunk`` faces, covering all ``n_faces`` faces.

    Parameters
    ----------
    n_faces : int
        The number of faces F.
    chunk : int
        The largest chunk (at least one face is taken).

    Returns
    -------
    list of slice
        In order; the last may be shorter.

    Examples
    --------
    >>> from covder.reduced.forms import face_chunks
    >>> face_chunks(5, 2)
    [slice(0, 2, None), slice(2, 4, None), slice(4, 5, None)]
    """
    chunk = max(1, int(chunk))
    return [slice(f, min(n_faces, f + chunk)) for f in range(0, n_faces, chunk)]


def sharp_fields(mesh: Mesh, forms: NDArray[np.float64]) -> NDArray[np.float64]:
    """The Whitney sharps of many 1-forms, face chunk by face chunk (no full-size temporary).

    Parameters
    ----------
    mesh : Mesh
        The surface (E edges, m faces).
    forms : (k, E) float64
        1-forms.

    Returns
    -------
    (k, m, 3) float64
        Face fields (Fisher et al. 2007, eq. 4).

    Examples
    --------
    The sharp of ``d0 φ`` is the P1 gradient of φ:

    >>> import numpy as np
    >>> import covder
    >>> from covder.core import dec
    >>> from covder.reduced.forms import sharp_fields
    >>> mesh = covder.shapes.icosphere(1)
    >>> phi = mesh.vertices[:, 2]
    >>> S = sharp_fields(mesh, (dec.d0(mesh) @ phi)[None])
    >>> S.shape, bool(np.allclose(S[0], (dec.p1_gradient(mesh) @ phi).reshape(-1, 3)))
    ((1, 80, 3), True)
    """
    Ct = _sharp_coefficients(mesh)
    formsT = np.ascontiguousarray(forms.T)
    k = forms.shape[0]
    out = np.empty((k, mesh.n_faces, 3))
    for f in face_chunks(mesh.n_faces, _SHARP_CHUNK):
        A = _sharp_chunk(Ct, mesh.face_edges, formsT, f).reshape(-1, k)
        dst = out[:, f].reshape(k, -1)  # a view: (c, 3) is contiguous in each row
        for i in range(0, k, 64):  # transposed in column blocks: cache-friendly
            dst[i:i + 64] = A[:, i:i + 64].T
    return out


def whitney_gram(mesh: Mesh, forms: NDArray[np.float64]) -> NDArray[np.float64]:
    """``∫⟨♯ω_i, ♯ω_j⟩`` of 1-forms' Whitney images.

    Per face chunk a symmetric rank update, on two fixed halves of the faces in two
    threads with single-threaded BLAS (the same bits whatever the number of cores).

    Parameters
    ----------
    mesh : Mesh
        The surface (E edges).
    forms : (E, k) float64
        1-forms, one per column.

    Returns
    -------
    (k, k) float64
        Symmetric PSD.

    Examples
    --------
    >>> import numpy as np
    >>> import covder
    >>> from covder.reduced.forms import harmonic_forms, sharp_fields, whitney_gram
    >>> mesh = covder.shapes.torus(1)
    >>> forms = harmonic_forms(mesh, "barycentric", 2)
    >>> S = sharp_fields(mesh, forms.T)
    >>> G = whitney_gram(mesh, forms)
    >>> bool(np.allclose(G, np.einsum("kfc,lfc,f->kl", S, S, mesh.face_areas)))
    True
    """
    Ct = _sharp_coefficients(mesh)
    formsT = np.ascontiguousarray(forms)
    return _face_gram(mesh, formsT.shape[1],
                      lambda f: _sharp_chunk(Ct, mesh.face_edges, formsT, f))


def _face_gram(mesh: Mesh, k: int, chunk: Callable[[slice], NDArray]) -> NDArray:
    """``Σ_f area_f A_fᵀ A_f`` (k, k), symmetrised, of the (c, d, k) arrays ``chunk(f)``
    gives on each face chunk f (d components of k fields), by :func:`_two_halves`."""
    sq = np.sqrt(mesh.face_areas)

    def part(fs: list[slice]) -> NDArray:
        G = np.zeros((k, k))
        for f in fs:
            A = chunk(f)
            A *= sq[f, None, None]
            A = A.reshape(-1, k)
            G += A.T @ A
        return G

    G0, G1 = _two_halves(mesh, part)
    G = G0 + G1
    return 0.5 * (G + G.T)


def _two_halves(mesh: Mesh, part: Callable[[list[slice]], object]) -> list:
    """``part`` on the two fixed halves of the face chunks, in two threads with
    single-threaded BLAS (the same bits whatever the number of cores)."""
    chunks = face_chunks(mesh.n_faces, _SHARP_CHUNK)
    half = (len(chunks) + 1) // 2
    with threadpool_limits(1, user_api="blas"), ThreadPoolExecutor(2) as pool:
        return list(pool.map(part, [chunks[:half], chunks[half:]]))


def _two_per_row(D: sp.csr_matrix) -> tuple[NDArray, NDArray]:
    """(n, 2) columns and values of a CSR matrix of at most two entries a row (an
    edge's vertices in d0, its faces in d1ᵀ); a missing entry is (column 0, value 0)."""
    nnz = np.diff(D.indptr)
    if nnz.max(initial=0) > 2:
        raise ValueError("an edge with more than two faces")
    cols = np.zeros((D.shape[0], 2), dtype=np.int64)
    vals = np.zeros((D.shape[0], 2))
    for j in range(2):
        has = nnz > j
        cols[has, j] = D.indices[D.indptr[:-1][has] + j]
        vals[has, j] = D.data[D.indptr[:-1][has] + j]
    return cols, vals


def hodge_frame_fields(
    mesh: Mesh, dual: str, exact: NDArray[np.float64], coexact: NDArray[np.float64],
    harmonic: NDArray[np.float64] | None, order: NDArray[np.intp],
    frames: NDArray[np.float64],
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The orthonormalised Whitney sharps of Hodge 1-forms in each face's tangent
    frame, face chunk by face chunk: neither the (E, k) 1-forms nor the (k, m, 3)
    ambient fields are formed.

    The forms are ``d0 φ`` (exact; φ the columns of ``exact``), ``⋆1⁻¹ d1ᵀ ψ``
    (co-exact; ψ the columns of ``coexact``) and given harmonic forms. On a face the
    sharp of ``d0 φ`` reads φ at the face's three corners, that of ``⋆1⁻¹ d1ᵀ ψ`` ψ
    on the face and its three neighbours, so a chunk needs only those rows. Pass 1
    sums the Whitney Gram ``G = ∫⟨♯ω_i, ♯ω_j⟩`` (its frame coefficients are the
    fields'); pass 2 applies ``L⁻¹`` (``G = L Lᵀ``) to each chunk's coefficients.
    Each pass runs on the two fixed halves of the faces in two threads.

    Parameters
    ----------
    mesh : Mesh
        A closed surface (V vertices, E edges, m faces).
    dual : str
        The DEC dual of ``⋆1``.
    exact : (V, a) float64
        C-ordered vertex functions (scaled as the forms are to be: ``φ / √λ``).
    coexact : (m, b) float64
        C-ordered face functions (``ψ / √λ``).
    harmonic : (E, h) float64 or None
        Harmonic 1-forms.
    order : (a + b + h,) int
        The basis column of each of the concatenated columns ``[exact, coexact,
        harmonic]`` (a permutation).
    frames : (m, 2, 3) float64
        Orthonormal face frames (:func:`covder.core.operators.face_frames`).

    Returns
    -------
    L : (k, k) float64
        Lower-triangular Cholesky factor of the Gram in the basis's column order.
    P : (k, m, 2) float64
        ``P[i, f, a] = ⟨Ψ_i, e_a⟩`` on face f, ``Ψ = ♯(L⁻¹ ω)``: L²-orthonormal.

    Examples
    --------
    >>> import numpy as np
    >>> import covder
    >>> from covder.core import dec
    >>> from covder.core.operators import face_frames
    >>> from covder.reduced.forms import hodge_frame_fields, sharp_fields
    >>> mesh = covder.shapes.icosphere(1)
    >>> phi, psi = mesh.vertices[:, :2].copy(), mesh.barycenters[:, 2:].copy()
    >>> E = face_frames(mesh)
    >>> L, P = hodge_frame_fields(mesh, "circumcentric", phi, psi, None, np.array([2, 0, 1]), E)
    >>> star = dec.star1(mesh, "circumcentric").diagonal()
    >>> d0phi = dec.d0(mesh) @ phi  # basis columns 2 and 0; the co-exact form is column 1
    >>> forms = np.column_stack([d0phi[:, 1], dec.d1(mesh).T @ psi[:, 0] / star, d0phi[:, 0]])
    >>> S = sharp_fields(mesh, np.linalg.solve(L, forms.T))
    >>> bool(np.allclose(np.einsum("kfa,fac->kfc", P, E), S))
    True
    """
    k = order.size
    ne, nc = exact.shape[1], coexact.shape[1]
    inverse = np.argsort(order)
    Ct = _sharp_coefficients(mesh)
    d0c, d0v = _two_per_row(dec.d0(mesh))
    d1c, d1v = _two_per_row(dec.d1(mesh).T.tocsr())
    d1v = d1v / dec.star1(mesh, dual).diagonal()[:, None]
    faces, face_edges = mesh.faces, mesh.face_edges

    def chunk(f: slice) -> NDArray:
        """(c, 2, k) the frame coefficients of the forms' sharps on faces f, in the
        concatenated order."""
        c = f.stop - f.start
        W = np.matmul(frames[f], Ct[f])  # (c, 2 directions, 3 edges)
        e = face_edges[f]
        B = np.empty((c, 2, k))
        # exact: each edge's two vertices, on the face's corners
        W0 = np.zeros((c, 2, 3))
        for p in range(2):
            hit = d0c[e, p][:, :, None] == faces[f][:, None, :]  # (c, edge, corner)
            W0 += np.einsum("cae,ce,cev->cav", W, d0v[e, p], hit)
        np.matmul(W0, exact[faces[f]], out=B[:, :, :ne])
        # co-exact: each edge's two faces, its three neighbours and the face itself
        me = np.arange(f.start, f.stop)
        own = d1c[e] == me[:, None, None]  # (c, edge, 2)
        W2 = np.empty((c, 2, 4))
        W2[:, :, :3] = W * np.sum(d1v[e] * ~own, axis=2)[:, None, :]
        W2[:, :, 3] = np.einsum("cae,ce->ca", W, np.sum(d1v[e] * own, axis=2))
        nbr = np.column_stack([np.where(own[:, :, 0], d1c[e, 1], d1c[e, 0]), me])
        np.matmul(W2, coexact[nbr], out=B[:, :, ne:ne + nc])
        if k > ne + nc:
            np.matmul(W, harmonic[e], out=B[:, :, ne + nc:])
        return B

    G = _face_gram(mesh, k, chunk)[np.ix_(inverse, inverse)]
    L = np.linalg.cholesky(G)
    # L⁻¹ as a product (a GEMM, faster than a triangular solve on this machine), its
    # columns in the concatenated order of the chunks' coefficients
    Linv = sla.solve_triangular(L, np.eye(k), lower=True)[:, order]
    out = np.empty((k, mesh.n_faces, 2))

    def fields(fs: list[slice]) -> None:
        for f in fs:
            B = chunk(f).reshape(-1, k)
            out[:, f] = (Linv @ B.T).reshape(k, -1, 2)  # Bᵀ: a transposed GEMM operand

    _two_halves(mesh, fields)
    return L, out


def harmonic_forms(mesh: Mesh, dual: str, count: int, solver: str = "auto"
                   ) -> NDArray[np.float64]:
    """The ⋆1-orthonormal harmonic 1-forms: the kernel of the 1-form pencil.

    count = 2 · genus; on several components the 2gᵢ forms of each component, in
    the order of :attr:`covder.Mesh.components`.

    Parameters
    ----------
    mesh : Mesh
        A closed surface.
    dual : str
        The DEC dual (``"circumcentric"`` or ``"barycentric"``).
    count : int
        2 · genus.
    solver : str
        ``"auto"`` (ARPACK here), ``"arpack"`` or ``"dense"``.

    Returns
    -------
    (E, count) float64

    Raises
    ------
    ValueError
        On several components, when ``count`` is not the total 2 Σ gᵢ.

    Examples
    --------
    >>> import numpy as np
    >>> import covder
    >>> from covder.core import dec
    >>> from covder.reduced.forms import harmonic_forms
    >>> mesh = covder.shapes.torus(1)
    >>> H = harmonic_forms(mesh, "barycentric", 2)
    >>> H.shape, bool(np.allclose(dec.d1(mesh) @ H, 0.0, atol=1e-8))
    ((1248, 2), True)
    """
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
