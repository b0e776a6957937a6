"""The paper's operators on face functions and face vector fields (Sections 3.4–3.5).

Face functions are ``(m,)`` arrays, face vector fields ``(m, 3)`` arrays tangent to
their faces; a field flattened to ``(3m,)`` is row-major (component c of face f at
``3 f + c``). Every operator here is sparse; none builds a dense F×F matrix.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from covder.core.dec import barycentric_gradients
from covder.core.mesh import Mesh, cross_rows

__all__ = [
    "averaging_matrix",
    "crouzeix_raviart_gradient",
    "face_gradient",
    "directional_derivative",
    "rotate_90",
    "face_frames",
]


def averaging_matrix(mesh: Mesh) -> sp.csr_matrix:
    """Area-weighted averaging A of face values onto edges (eq. 9): (E, F) sparse.

    ``A[e, f] = area_f / Σ_{g ∋ e} area_g`` for the faces f of edge e. Rows sum to one;
    dimensionless.

    Parameters
    ----------
    mesh : Mesh
        The triangle mesh (open or closed).

    Returns
    -------
    scipy.sparse.csr_matrix
        (E, F) float64, two entries a row (one on a boundary edge).

    Examples
    --------
    >>> import numpy as np
    >>> from covder import averaging_matrix
    >>> from covder.shapes import icosphere
    >>> A = averaging_matrix(icosphere(1))
    >>> A.shape
    (120, 80)
    >>> bool(np.allclose(A.sum(axis=1), 1.0))
    True
    """
    fe = mesh.face_edges.ravel()
    fid = np.repeat(np.arange(mesh.n_faces), 3)
    w = np.repeat(mesh.face_areas, 3)
    total = np.bincount(fe, weights=w, minlength=mesh.n_edges)
    return sp.csr_matrix((w / total[fe], (fe, fid)), shape=(mesh.n_edges, mesh.n_faces))


def crouzeix_raviart_gradient(mesh: Mesh) -> sp.csr_matrix:
    """Gradient of non-conforming (Crouzeix–Raviart) edge-midpoint functions: (3F, E) sparse.

    Polthier 2005, §2.3: row ``3 f + c`` gives component c of the constant gradient in
    face f. The midpoint hat of the edge opposite corner k is ``1 - 2 λ_k``, so its
    gradient is ``-2 ∇λ_k``. Units: 1 / length.

    Parameters
    ----------
    mesh : Mesh
        The triangle mesh (open or closed).

    Returns
    -------
    scipy.sparse.csr_matrix
        (3F, E) float64.

    Examples
    --------
    The CR gradient of a linear function's edge-midpoint values is exact:

    >>> import numpy as np
    >>> from covder import crouzeix_raviart_gradient
    >>> from covder.shapes import icosphere
    >>> mesh = icosphere(1)
    >>> G = crouzeix_raviart_gradient(mesh) @ mesh.edge_midpoints[:, 2]
    >>> ez = np.tile([0.0, 0.0, 1.0], (mesh.n_faces, 1))
    >>> bool(np.allclose(G.reshape(-1, 3), mesh.project_to_faces(ez)))
    True
    """
    g = barycentric_gradients(mesh)
    m = mesh.n_faces
    rows = (3 * np.arange(m)[:, None, None] + np.arange(3)[None, None, :]).repeat(3, axis=1)
    cols = np.broadcast_to(mesh.face_edges[:, :, None], (m, 3, 3))
    vals = -2.0 * g  # (m, k, c)
    return sp.csr_matrix(
        (vals.ravel(), (rows.ravel(), cols.ravel())), shape=(3 * m, mesh.n_edges)
    )


def _averaging_stencil(mesh: Mesh) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
    """For face f and its edge k: the faces of that edge (m, 3, 2) and their weights
    in A (m, 3, 2); a missing face (boundary) has index 0 and weight 0."""
    ef = mesh.edge_faces[mesh.face_edges]  # (m, 3, 2)
    valid = ef >= 0
    idx = np.where(valid, ef, 0)
    w = np.where(valid, mesh.face_areas[idx], 0.0)
    return idx, w / w.sum(axis=2, keepdims=True)


def face_gradient(mesh: Mesh) -> sp.csr_matrix:
    """The paper's gradient of face functions ∇̃f = ∇ A f (Section 3.4): (3F, F) sparse.

    The CR gradient (:func:`crouzeix_raviart_gradient`) of the edge-averaged values
    (:func:`averaging_matrix`). Tangent to each face. Units: 1 / length.

    Parameters
    ----------
    mesh : Mesh
        The triangle mesh (open or closed).

    Returns
    -------
    scipy.sparse.csr_matrix
        (3F, F) float64; row ``3 f + c`` is component c in face f.

    Examples
    --------
    >>> import numpy as np
    >>> from covder import averaging_matrix, crouzeix_raviart_gradient, face_gradient
    >>> from covder.shapes import icosphere
    >>> mesh = icosphere(1)
    >>> G = face_gradient(mesh)
    >>> G.shape
    (240, 80)
    >>> GA = crouzeix_raviart_gradient(mesh) @ averaging_matrix(mesh)
    >>> bool(abs(G - GA).max() < 1e-12)
    True
    """
    idx, w = _averaging_stencil(mesh)
    g = -2.0 * barycentric_gradients(mesh)  # (m, k, c): gradient of edge k's CR hat
    m = mesh.n_faces
    vals = g[:, :, None, :] * w[:, :, :, None]  # (m, k, j, c)
    rows = np.broadcast_to(3 * np.arange(m)[:, None, None, None] + np.arange(3), vals.shape)
    cols = np.broadcast_to(idx[:, :, :, None], vals.shape)
    return sp.csr_matrix((vals.ravel(), (rows.ravel(), cols.ravel())), shape=(3 * m, m))


def directional_derivative(mesh: Mesh, U: NDArray[np.float64]) -> sp.csr_matrix:
    """The directional derivative of face functions D̃_U f = ⟨∇ A f, U⟩ (eq. 9): (F, F) sparse.

    CSR with exactly four stored entries a row (the face and its three edge
    neighbours; on a boundary edge the face itself). Units: ``|U|`` / length.

    Assembled directly from the stencil (no sparse-sparse product): row f holds
    ``c_fk A[e_k, g]`` for the faces g of its edges e_k, with ``c_fk = ⟨-2∇λ_k, U_f⟩
    = -⟨e_k, U_f × n_f⟩ / area_f`` (e_k the edge opposite corner k, counter-clockwise).

    Parameters
    ----------
    mesh : Mesh
        The triangle mesh (open or closed).
    U : (F, 3) numpy.ndarray of float64
        A face vector field tangent to the faces (checked).

    Returns
    -------
    scipy.sparse.csr_matrix
        (F, F) float64.

    Raises
    ------
    ValueError
        If ``U`` has the wrong shape, non-finite values or is not tangent.

    Examples
    --------
    It equals ``U`` dotted with :func:`face_gradient`, face by face:

    >>> import numpy as np
    >>> from covder import directional_derivative, face_gradient
    >>> from covder.shapes import icosphere
    >>> mesh = icosphere(1)
    >>> U = mesh.project_to_faces(np.cross(mesh.barycenters, [1.0, 0.0, 0.0]))
    >>> D = directional_derivative(mesh, U)
    >>> D.shape, D.nnz
    ((80, 80), 320)
    >>> f = mesh.barycenters[:, 2]
    >>> ref = np.einsum("ij,ij->i", (face_gradient(mesh) @ f).reshape(-1, 3), U)
    >>> bool(np.allclose(D @ f, ref))
    True
    """
    return _directional_derivative(mesh, mesh.check_face_field(U, "U"))


def _directional_derivative(mesh: Mesh, U: NDArray[np.float64]) -> sp.csr_matrix:
    # The same arithmetic as the textbook form (corner positions mesh.vertices[faces],
    # np.cross, edge_faces[face_edges] for the neighbours), on contiguous row gathers
    # (np.take) and the mesh's cached face neighbours: identical values, a fraction of
    # the memory traffic.
    m = mesh.n_faces
    f = np.arange(m)
    v, faces = mesh.vertices, mesh.faces
    p0, p1, p2 = (np.take(v, faces[:, k], axis=0) for k in range(3))
    area = mesh.face_areas
    w = cross_rows(U, mesh.face_normals) / -area[:, None]
    c = np.empty((m, 3))
    c[:, 0] = np.einsum("ij,ij->i", p2 - p1, w)
    c[:, 1] = np.einsum("ij,ij->i", p0 - p2, w)
    c[:, 2] = -c[:, 0] - c[:, 1]  # the hat gradients sum to zero
    other = mesh.face_neighbors  # (m, 3): the other face of each edge, -1 on a boundary
    boundary = other < 0
    has_boundary = bool(boundary.any())
    if has_boundary:
        other = np.where(boundary, f[:, None], other)
    own = area[:, None] / (area[:, None] + np.take(area, other))  # A[e_k, f]
    if has_boundary:
        own[boundary] = 1.0
    data = np.empty((m, 4))
    data[:, 0] = np.einsum("ij,ij->i", c, own)
    data[:, 1:] = c * (1.0 - own)
    # the index dtype scipy would pick anyway (int32 while it fits), built directly
    itype = np.int32 if 4 * m < np.iinfo(np.int32).max else np.int64
    idx = np.empty((m, 4), dtype=itype)
    idx[:, 0] = f
    idx[:, 1:] = other
    indptr = np.arange(0, 4 * m + 1, 4, dtype=itype)
    D = sp.csr_matrix((data.ravel(), idx.ravel(), indptr), shape=(m, m))
    D.sum_duplicates()  # sorts each row; boundary rows repeat the diagonal
    return D


def face_frames(mesh: Mesh, frame: NDArray[np.float64] | None = None) -> NDArray[np.float64]:
    """(m, 2, 3) orthonormal frames ``(e_1, e_2 = n × e_1)`` of the face planes.

    Counter-clockwise about the outward normal: e_1 along ``frame`` (a nowhere-zero
    tangent face field, normalised), by default along each face's first edge (corner
    0 -> 1). Dimensionless.

    Parameters
    ----------
    mesh : Mesh
        The triangle mesh.
    frame : (m, 3) numpy.ndarray of float64, optional
        The direction of e_1 in each face (tangent; checked).

    Returns
    -------
    numpy.ndarray
        (m, 2, 3) float64, ``[face, (e_1, e_2), component]``.

    Raises
    ------
    ValueError
        If ``frame`` is not a tangent face field or has (near-)zero vectors.

    Examples
    --------
    >>> import numpy as np
    >>> from covder.core.operators import face_frames
    >>> from covder.shapes import icosphere
    >>> mesh = icosphere(1)
    >>> E = face_frames(mesh)
    >>> E.shape
    (80, 2, 3)
    >>> bool(np.allclose(np.einsum("fic,fjc->fij", E, E), np.eye(2)))
    True
    """
    if frame is None:
        p = mesh.vertices[mesh.faces]
        e1 = p[:, 1] - p[:, 0]
    else:
        e1 = mesh.check_face_field(frame, "frame")
    norm = np.linalg.norm(e1, axis=1, keepdims=True)
    if np.any(norm < 1e-12):
        raise ValueError("frame has (near-)zero vectors; it must be a nowhere-zero tangent field")
    e1 = e1 / norm
    return np.stack([e1, np.cross(mesh.face_normals, e1)], axis=1)


def rotate_90(mesh: Mesh, X: NDArray[np.float64]) -> NDArray[np.float64]:
    """J X: each face vector turned by +π/2 about the outward face normal (n × X).

    Parameters
    ----------
    mesh : Mesh
        The triangle mesh.
    X : (m, 3) numpy.ndarray of float64
        A tangent face field.

    Returns
    -------
    numpy.ndarray
        (m, 3) float64, tangent, same norms; ``J J X = -X``.

    Examples
    --------
    >>> import numpy as np
    >>> from covder.core.operators import rotate_90
    >>> from covder.shapes import icosphere
    >>> mesh = icosphere(1)
    >>> X = mesh.project_to_faces(np.tile([0.0, 0.0, 1.0], (mesh.n_faces, 1)))
    >>> bool(np.allclose(rotate_90(mesh, rotate_90(mesh, X)), -X))
    True
    """
    return np.cross(mesh.face_normals, X)
