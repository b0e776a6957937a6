"""Meshes as users have them, with the defects a repair must handle (issue 23): the
(vertices, faces) arrays of a valid mesh with one kind of defect added. They are
arrays, not :class:`~covder.core.mesh.Mesh` objects — a Mesh refuses every one of
them (naming the defect); ``covder.load_mesh(path, repair=True)`` or
:func:`covder.core.repair.repair_mesh` fixes them."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from covder.core.mesh import Mesh
from covder.shapes.generated import icosphere

__all__ = ["unwelded", "with_duplicate_faces", "bow_tie", "with_sliver", "with_fin",
           "with_flipped_face"]

Arrays = tuple[NDArray[np.float64], NDArray[np.int64]]


def unwelded(mesh: Mesh) -> Arrays:
    """Every face with its own three vertices (3m vertices), as many OBJ / PLY exports are.

    Geometrically the same surface, combinatorially m separate triangles.

    Parameters
    ----------
    mesh : Mesh
        A valid mesh.

    Returns
    -------
    vertices : numpy.ndarray
        (3m, 3) float64.
    faces : numpy.ndarray
        (m, 3) int64, ``[[0, 1, 2], [3, 4, 5], ...]``.

    Examples
    --------
    >>> from covder.shapes import icosphere
    >>> from covder.shapes.defects import unwelded
    >>> v, f = unwelded(icosphere(1))
    >>> v.shape, f[:2].tolist()
    ((240, 3), [[0, 1, 2], [3, 4, 5]])
    """
    v = np.array(mesh.vertices[mesh.faces.ravel()])
    return v, np.arange(v.shape[0], dtype=np.int64).reshape(-1, 3)


def with_duplicate_faces(mesh: Mesh, count: int = 3, seed: int = 0,
                         flipped: bool = False) -> Arrays:
    """``count`` randomly chosen faces repeated at the end (reversed if ``flipped``).

    Parameters
    ----------
    mesh : Mesh
        A valid mesh.
    count : int, default 3
        How many faces to repeat.
    seed : int, default 0
        Which ones (seeded).
    flipped : bool, default False
        Repeat them with the opposite orientation.

    Returns
    -------
    vertices : numpy.ndarray
        (n, 3) float64, the mesh's.
    faces : numpy.ndarray
        (m + count, 3) int64.

    Examples
    --------
    >>> from covder import Mesh, MeshError
    >>> from covder.shapes import icosphere
    >>> from covder.shapes.defects import with_duplicate_faces
    >>> v, f = with_duplicate_faces(icosphere(1))
    >>> f.shape
    (83, 3)
    >>> try:
    ...     Mesh(v, f)
    ... except MeshError as exc:
    ...     print(str(exc).split(":")[0])
    duplicate faces 80, 81, 82
    """
    pick = np.random.default_rng(seed).choice(mesh.n_faces, size=count, replace=False)
    extra = mesh.faces[np.sort(pick)]
    return np.array(mesh.vertices), np.vstack([mesh.faces, extra[:, ::-1] if flipped else extra])


def bow_tie(level: int = 1) -> Arrays:
    """Two unit icospheres of ``level`` touching at one shared vertex.

    The shared vertex's faces form two fans (a non-manifold vertex).

    Parameters
    ----------
    level : int, default 1
        Icosphere level.

    Returns
    -------
    vertices : numpy.ndarray
        (2n - 1, 3) float64.
    faces : numpy.ndarray
        (2m, 3) int64.

    Examples
    --------
    >>> from covder.shapes.defects import bow_tie
    >>> v, f = bow_tie(1)
    >>> v.shape, f.shape
    ((83, 3), (160, 3))
    """
    s = icosphere(level)
    a = int(np.argmax(s.vertices[:, 0]))  # the first sphere's point at +x
    b = int(np.argmin(s.vertices[:, 0]))  # the second's at -x, moved onto it
    vb = s.vertices - s.vertices[b] + s.vertices[a]
    keep = np.flatnonzero(np.arange(s.n_vertices) != b)
    remap = np.empty(s.n_vertices, dtype=np.int64)
    remap[keep] = s.n_vertices + np.arange(keep.size)
    remap[b] = a
    return np.vstack([s.vertices, vb[keep]]), np.vstack([s.faces, remap[s.faces]])


def with_sliver(mesh: Mesh, ratio: float = 1e-9, edge: int = 0) -> Arrays:
    """Edge ``edge`` (a, b) split by a vertex at ``a + ratio (b - a)``.

    Its two faces become four, two of them needles of area ``ratio`` times the
    originals' (below the degenerate-face tolerance for ``ratio`` ≤ 1e-12 · h² / area;
    the vertex is within welding distance of a).

    Parameters
    ----------
    mesh : Mesh
        A valid mesh.
    ratio : float, default 1e-9
        Where the new vertex sits along the edge.
    edge : int, default 0
        The edge to split.

    Returns
    -------
    vertices : numpy.ndarray
        (n + 1, 3) float64.
    faces : numpy.ndarray
        (m + 2, 3) int64.

    Examples
    --------
    >>> from covder.shapes import icosphere
    >>> from covder.shapes.defects import with_sliver
    >>> v, f = with_sliver(icosphere(1))
    >>> v.shape, f.shape
    ((43, 3), (82, 3))
    """
    a, b = (int(x) for x in mesh.edges[edge])
    v = np.vstack([mesh.vertices, mesh.vertices[a] + ratio * (mesh.vertices[b] - mesh.vertices[a])])
    p = v.shape[0] - 1
    faces = []
    for face in mesh.faces.tolist():
        if a in face and b in face:
            i = face.index(a)
            if face[(i + 1) % 3] == b:  # (a, b, c) -> (a, p, c), (p, b, c)
                c = face[(i + 2) % 3]
                faces += [[a, p, c], [p, b, c]]
            else:  # (b, a, c) -> (b, p, c), (p, a, c)
                c = face[(i + 1) % 3]
                faces += [[b, p, c], [p, a, c]]
        else:
            faces.append(face)
    return v, np.asarray(faces, dtype=np.int64)


def with_fin(mesh: Mesh, edge: int = 0, height: float = 0.5) -> Arrays:
    """A third face on edge ``edge``: a fin sticking out, a non-manifold edge.

    The fin's tip is ``height`` mean edge lengths from the edge's midpoint along a face
    normal.

    Parameters
    ----------
    mesh : Mesh
        A valid mesh.
    edge : int, default 0
        The edge that gets a third face.
    height : float, default 0.5
        The fin's height in mean edge lengths.

    Returns
    -------
    vertices : numpy.ndarray
        (n + 1, 3) float64.
    faces : numpy.ndarray
        (m + 1, 3) int64.

    Examples
    --------
    >>> from covder import Mesh, MeshError
    >>> from covder.shapes import icosphere
    >>> from covder.shapes.defects import with_fin
    >>> try:
    ...     Mesh(*with_fin(icosphere(1)))
    ... except MeshError as exc:
    ...     print(str(exc).split(" (")[0])
    non-manifold edges 0
    """
    a, b = (int(x) for x in mesh.edges[edge])
    f0 = int(mesh.edge_faces[edge, 0])
    tip = (0.5 * (mesh.vertices[a] + mesh.vertices[b])
           + height * mesh.mean_edge_length * mesh.face_normals[f0])
    v = np.vstack([mesh.vertices, tip])
    return v, np.vstack([mesh.faces, [[a, b, v.shape[0] - 1]]])


def with_flipped_face(mesh: Mesh, face: int = 0) -> Arrays:
    """Face ``face`` with its orientation reversed (inconsistent with its neighbours).

    Parameters
    ----------
    mesh : Mesh
        A valid mesh.
    face : int, default 0
        The face to flip.

    Returns
    -------
    vertices : numpy.ndarray
        (n, 3) float64, the mesh's.
    faces : numpy.ndarray
        (m, 3) int64.

    Examples
    --------
    >>> from covder import Mesh, MeshError
    >>> from covder.shapes import icosphere
    >>> from covder.shapes.defects import with_flipped_face
    >>> try:
    ...     Mesh(*with_flipped_face(icosphere(1)))
    ... except MeshError as exc:
    ...     print(str(exc).split(":")[0])
    inconsistent orientation at edges 0, 1, 6
    """
    f = np.array(mesh.faces)
    f[face] = f[face, ::-1]
    return np.array(mesh.vertices), f
