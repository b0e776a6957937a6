"""Validation of a :class:`~covder.core.mesh.Mesh` at the door: its errors, the checks
of the input arrays, and the checks of the combinatorics (manifold edges and vertices,
boundary, orientation) with the general edge table that locates the offenders; every
message names the offending face, edge or vertex, and says so when
``load_mesh(path, repair=True)`` / ``covder check MESH --repair OUT``
(:mod:`covder.core.repair`) fixes the defect."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

__all__ = ["MeshError", "OpenMeshError", "UnweldedMeshError", "id_list", "validated_arrays",
           "general_topology", "check_vertex_fans", "check_duplicate_faces",
           "duplicate_faces", "repair_hint", "coincident_vertices",
           "WELD_TOLERANCE"]

#: coincident vertices: closer than this times the mean edge length (the default of
#: covder.core.repair's welding)
WELD_TOLERANCE = 1e-4


class MeshError(ValueError):
    """A mesh failed validation; the message names the problem and where it is.

    A ``ValueError``, so callers that catch bad input generally catch it too.

    Parameters
    ----------
    *args : str
        The message (as for any exception).

    Examples
    --------
    >>> import numpy as np
    >>> from covder import Mesh, MeshError
    >>> try:
    ...     Mesh(np.zeros((3, 3)), [[0, 1, 1]])
    ... except MeshError as exc:
    ...     print(str(exc).split(";")[0])
    faces 0 repeat a vertex (e.g. face 0 = [0, 1, 1])
    """


class OpenMeshError(MeshError):
    """The mesh has boundary edges where a closed surface was required.

    Raised by ``Mesh(..., closed=True)`` or an operation that needs a closed surface.

    Parameters
    ----------
    *args : str
        The message (as for any exception).

    Examples
    --------
    >>> from covder import Mesh, OpenMeshError
    >>> from covder.shapes import hemisphere
    >>> h = hemisphere(1)
    >>> try:
    ...     Mesh(h.vertices, h.faces)
    ... except OpenMeshError as exc:
    ...     print(str(exc).split(";")[0])
    the surface is open: 8 boundary edges (e.g. edge 0 between vertices 0 and 5)
    """


class UnweldedMeshError(OpenMeshError):
    """The mesh is open because coincident vertices are not merged.

    An unwelded export: every face with its own vertices; welding (``repair=True``)
    closes it.

    Parameters
    ----------
    *args : str
        The message (as for any exception).

    Examples
    --------
    >>> from covder import Mesh
    >>> from covder.core.validation import UnweldedMeshError
    >>> from covder.shapes import icosphere
    >>> from covder.shapes.defects import unwelded
    >>> v, f = unwelded(icosphere(0))
    >>> try:
    ...     Mesh(v, f)
    ... except UnweldedMeshError as exc:
    ...     print("coincide" in str(exc))
    True
    """


def repair_hint(does: str) -> str:
    """The end of a message for a defect that the repair fixes: what it does.

    Parameters
    ----------
    does : str
        What the repair does to the defect ("removes them").

    Returns
    -------
    str
        ``"; load_mesh(path, repair=True) or covder check MESH --repair OUT " + does``.

    Examples
    --------
    >>> from covder.core.validation import repair_hint
    >>> repair_hint("removes them")
    '; load_mesh(path, repair=True) or covder check MESH --repair OUT removes them'
    """
    return f"; load_mesh(path, repair=True) or covder check MESH --repair OUT {does}"


def coincident_vertices(v: NDArray[np.float64], f: NDArray[np.int64],
                        tolerance: float = WELD_TOLERANCE) -> int:
    """How many vertices coincide with a vertex of lower index (welding would remove them).

    Coincide: closer than ``tolerance`` × the mean face-edge length.

    Parameters
    ----------
    v : (n, 3) numpy.ndarray of float64
        Vertex positions.
    f : (m, 3) numpy.ndarray of int64
        Faces (for the mean edge length).
    tolerance : float, default WELD_TOLERANCE
        Relative to the mean face-edge length.

    Returns
    -------
    int
        The number of vertices that coincide with an earlier one.

    Examples
    --------
    >>> from covder.core.validation import coincident_vertices
    >>> from covder.shapes import icosphere
    >>> from covder.shapes.defects import unwelded
    >>> s = icosphere(0)
    >>> coincident_vertices(s.vertices, s.faces), coincident_vertices(*unwelded(s))
    (0, 48)
    """
    from scipy.spatial import cKDTree

    h = float(np.linalg.norm(v[f[:, [1, 2, 0]]] - v[f], axis=2).mean())
    pairs = cKDTree(v).query_pairs(tolerance * h, output_type="ndarray")
    return int(np.unique(pairs.max(axis=1)).size) if pairs.size else 0

def id_list(ids: NDArray, limit: int = 5) -> str:
    """The first ``limit`` ids, comma-separated, and how many there are in all.

    Parameters
    ----------
    ids : array_like of int
        The ids (any shape; flattened).
    limit : int, default 5
        How many to show.

    Returns
    -------
    str
        E.g. ``"3, 4, 5, 6, 7, ... (10 in all)"``.

    Examples
    --------
    >>> from covder.core.validation import id_list
    >>> id_list([4, 8])
    '4, 8'
    >>> id_list(range(10))
    '0, 1, 2, 3, 4, ... (10 in all)'
    """
    ids = np.asarray(ids).ravel()
    shown = ", ".join(str(int(i)) for i in ids[:limit])
    return shown + (f", ... ({ids.size} in all)" if ids.size > limit else "")


def validated_arrays(vertices: NDArray, faces: NDArray
                     ) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """Own C-contiguous float64 / int64 copies of the vertex and face arrays, checked.

    Checks shapes, dtypes (float faces holding whole numbers are accepted), finite
    coordinates, index range and faces repeating a vertex.

    Parameters
    ----------
    vertices : (n, 3) array_like
        Vertex positions, n ≥ 3.
    faces : (m, 3) array_like
        Vertex indices of the triangles, m ≥ 1.

    Returns
    -------
    vertices : numpy.ndarray
        (n, 3) float64 copy.
    faces : numpy.ndarray
        (m, 3) int64 copy.

    Raises
    ------
    MeshError
        On any failed check; the message names the offending vertices or faces.

    Examples
    --------
    >>> import numpy as np
    >>> from covder.core.validation import validated_arrays
    >>> v, f = validated_arrays([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0.0, 1.0, 2.0]])
    >>> v.dtype, f.dtype
    (dtype('float64'), dtype('int64'))
    >>> validated_arrays(np.zeros((3, 3)), [[0, 1, 3]])
    Traceback (most recent call last):
    ...
    covder.core.validation.MeshError: faces 0 index vertices outside 0..2
    """
    try:
        v = np.asarray(vertices)
        f = np.asarray(faces)
    except (ValueError, TypeError) as exc:  # ragged nested lists, unconvertible objects
        raise MeshError(f"vertices and faces must be arrays of shape (n, 3) and (m, 3): "
                        f"{exc}") from None
    if v.ndim != 2 or v.shape[1] != 3:
        raise MeshError(f"vertices must have shape (n, 3); got {v.shape}")
    if f.ndim != 2 or f.shape[1] != 3:
        raise MeshError(f"faces must have shape (m, 3) (triangles only); got {f.shape}")
    if v.shape[0] < 3:
        raise MeshError(f"a mesh needs at least 3 vertices; got {v.shape[0]}")
    if f.shape[0] == 0:
        raise MeshError("the mesh has no faces")
    if not np.issubdtype(v.dtype, np.number) or np.iscomplexobj(v):
        raise MeshError(f"vertices must be real numbers; got dtype {v.dtype}")
    if not np.issubdtype(f.dtype, np.integer):
        if np.issubdtype(f.dtype, np.floating) and np.all(np.isfinite(f)) and np.all(
            f == np.round(f)
        ):
            f = f.astype(np.int64)
        else:
            raise MeshError(f"faces must hold integer vertex indices; got dtype {f.dtype}")
    # own copies: the mesh is immutable and must not alias the caller's arrays
    v = np.array(v, dtype=np.float64, order="C", copy=True)
    f = np.array(f, dtype=np.int64, order="C", copy=True)

    n = v.shape[0]
    # each check runs a cheap whole-array test first and locates the culprits only
    # when it fails
    if not np.isfinite(v).all():
        bad = np.flatnonzero(~np.all(np.isfinite(v), axis=1))
        raise MeshError(f"non-finite (NaN or inf) coordinates at vertices {id_list(bad)}")
    if f.min() < 0 or f.max() >= n:
        bad = np.flatnonzero(np.any((f < 0) | (f >= n), axis=1))
        raise MeshError(f"faces {id_list(bad)} index vertices outside 0..{n - 1}")
    bad = np.flatnonzero((f[:, 0] == f[:, 1]) | (f[:, 1] == f[:, 2]) | (f[:, 2] == f[:, 0]))
    if bad.size:
        raise MeshError(f"faces {id_list(bad)} repeat a vertex (e.g. face {bad[0]} = "
                        f"{f[bad[0]].tolist()}){repair_hint('removes them')}")
    return v, f


def duplicate_faces(f: NDArray[np.int64]) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """Faces with the vertex set of an earlier face (either orientation), and that face.

    Parameters
    ----------
    f : (m, 3) numpy.ndarray of int64
        The faces.

    Returns
    -------
    duplicates : numpy.ndarray
        (d,) int64, increasing.
    originals : numpy.ndarray
        (d,) int64, the earlier face each duplicate repeats.

    Examples
    --------
    >>> import numpy as np
    >>> from covder.core.validation import duplicate_faces
    >>> dup, orig = duplicate_faces(np.array([[0, 1, 2], [1, 2, 3], [2, 1, 0]]))
    >>> dup.tolist(), orig.tolist()
    ([2], [0])
    """
    key = np.sort(f, axis=1)
    _, first, inv = np.unique(key, axis=0, return_index=True, return_inverse=True)
    orig = first[inv.ravel()]
    dup = np.flatnonzero(orig != np.arange(f.shape[0]))
    return dup, orig[dup]


def general_topology(n: int, closed: bool, order: NDArray[np.int64], skey: NDArray[np.int64],
                     pos: NDArray[np.bool_], signs: NDArray[np.int64],
                     faces: NDArray[np.int64]) -> tuple[NDArray, ...]:
    """The edge table of any mesh, raising on its combinatorial defects.

    The general (slow) path of :class:`~covder.core.mesh.Mesh` construction, taken when
    the sorted half-edge keys are not a closed, consistently oriented manifold: it
    raises on duplicate faces and non-manifold edges, boundary edges (when ``closed``)
    and inconsistent orientation, in that order.

    Parameters
    ----------
    n : int
        The number of vertices.
    closed : bool
        Refuse boundary edges.
    order : (3m,) numpy.ndarray of int64
        The half-edges sorted by key (half-edge ``3 f + k`` is opposite corner k of f).
    skey : (3m,) numpy.ndarray of int64
        Their sorted keys ``min * n + max``.
    pos : (3m,) numpy.ndarray of bool
        Whether each half-edge runs along its edge's orientation (a -> b).
    signs : (m, 3) numpy.ndarray of int64
        ±1, ``pos`` as signs.
    faces : (m, 3) numpy.ndarray of int64
        The faces (for the duplicate-face message).

    Returns
    -------
    tuple of numpy.ndarray
        ``(edges (E, 2), face_edges (3m,), edge_faces (E, 2), neighbours (3m,),
        twins (3m,), one half-edge per edge (E,))``; -1 marks a missing face or twin.

    Raises
    ------
    MeshError
        Duplicate faces, non-manifold edges, inconsistent orientation.
    OpenMeshError
        Boundary edges when ``closed``.

    Examples
    --------
    A single triangle: three boundary edges, each with one face.

    >>> import numpy as np
    >>> from covder.core.validation import general_topology
    >>> f = np.array([[0, 1, 2]])
    >>> tail, head = f[:, [1, 2, 0]].ravel(), f[:, [2, 0, 1]].ravel()
    >>> key = np.minimum(tail, head) * 3 + np.maximum(tail, head)
    >>> order = np.argsort(key, kind="stable")
    >>> pos = tail < head
    >>> out = general_topology(3, False, order, key[order], pos,
    ...                        np.where(pos, 1, -1).reshape(1, 3), f)
    >>> out[0].tolist(), out[2].tolist()
    ([[0, 1], [0, 2], [1, 2]], [[0, -1], [-1, 0], [0, -1]])
    """
    nh = order.size
    step = skey[1:] != skey[:-1]
    first = np.flatnonzero(np.r_[True, step])
    e_sorted = np.concatenate([[0], np.cumsum(step)])  # edge of each sorted half-edge
    fe = np.empty(nh, dtype=np.int64)
    fe[order] = e_sorted
    ukey = skey[first]
    edges = np.stack([ukey // n, ukey % n], axis=1)
    ne = edges.shape[0]
    count = np.diff(np.r_[first, nh])
    bad = np.flatnonzero(count > 2)
    if bad.size:
        check_duplicate_faces(faces)
        e = edges[bad[0]]
        raise MeshError(
            f"non-manifold edges {id_list(bad)} (shared by more than two faces); e.g. edge "
            f"{bad[0]} between vertices {e[0]} and {e[1]} is in {count[bad[0]]} faces"
            + repair_hint("removes the faces that make them non-manifold")
        )
    boundary = np.flatnonzero(count == 1)
    if closed and boundary.size:
        e = edges[boundary[0]]
        raise OpenMeshError(
            f"the surface is open: {boundary.size} boundary edges (e.g. edge {boundary[0]} "
            f"between vertices {e[0]} and {e[1]}); a closed surface is required"
        )
    # consistent orientation: the two faces of an interior edge traverse it oppositely
    s_sorted = signs.ravel()[order]
    i0 = first[count == 2]
    same = s_sorted[i0] == s_sorted[i0 + 1]
    if np.any(same):
        bad = e_sorted[i0[same]]
        check_duplicate_faces(faces)
        pair = order[i0[same][0]] // 3, order[i0[same][0] + 1] // 3
        raise MeshError(
            f"inconsistent orientation at edges {id_list(bad)}: e.g. faces {pair[0]} and "
            f"{pair[1]} traverse edge {bad[0]} in the same direction"
            + repair_hint("orients the faces coherently")
        )
    # edge -> its (up to) two half-edges, column 0 the one traversing it a -> b
    col = (s_sorted < 0).astype(np.int64)
    eh = np.full((ne, 2), -1, dtype=np.int64)
    eh[e_sorted, col] = order
    ef = np.where(eh >= 0, eh // 3, -1)
    side = pos.astype(np.int64)  # column of the twin: 1 for a -> b, 0 otherwise
    twin = eh[fe, side]
    nbr = ef[fe, side]
    return edges, fe, ef, nbr, twin, order[first]


def check_vertex_fans(m: int, twin: NDArray, tail: NDArray, deg: NDArray) -> None:
    """Raise :class:`MeshError` on vertices whose faces form more than one fan.

    The faces around a manifold vertex form one fan (a cycle, or a path from a boundary
    edge); a bow-tie vertex joins two or more.

    Parameters
    ----------
    m : int
        The number of faces.
    twin : (3m,) numpy.ndarray of int64
        The opposite half-edge of each half-edge (-1 on the boundary).
    tail : (3m,) numpy.ndarray of int64
        The vertex each half-edge leaves.
    deg : (n,) numpy.ndarray of int64
        The number of faces at each vertex.

    Raises
    ------
    MeshError
        Naming the non-manifold vertices and their fan counts.

    Examples
    --------
    >>> from covder import Mesh, MeshError
    >>> from covder.shapes.defects import bow_tie
    >>> try:
    ...     Mesh(*bow_tie(0))
    ... except MeshError as exc:
    ...     print(str(exc).split(":")[0])
    non-manifold vertices 4
    """
    # The faces around a manifold vertex form one fan. Around vertex v, the
    # outgoing half-edge h is followed by rot(h) = twin(prev(h)), prev(h) being the
    # half-edge before h in its face (it ends at v). rot is injective; its orbits
    # at v are v's fans: cycles, or paths starting at a boundary half-edge. So v is
    # manifold iff the orbit of one start (a boundary half-edge if v has one)
    # holds all deg(v) half-edges at v and v has at most one boundary half-edge out.
    n = deg.size
    nh = 3 * m
    rot = np.take(twin.reshape(m, 3), [2, 0, 1], axis=1).ravel()
    start = np.empty(n, dtype=np.int64)
    start[tail] = np.arange(nh, dtype=np.int64)
    suspect = np.zeros(n, dtype=bool)
    boundary = np.flatnonzero(twin < 0)
    if boundary.size:
        vb = tail[boundary]
        start[vb] = boundary
        suspect |= np.bincount(vb, minlength=n) > 1
    length = np.zeros(n, dtype=np.int64)
    act = np.arange(n, dtype=np.int64)
    st = start
    cur = start
    for steps in range(1, int(deg.max()) + 1):
        nxt = np.take(rot, cur)
        done = nxt == st
        if boundary.size:
            done |= nxt < 0
        if done.any():
            length[act[done]] = steps
            keep = ~done
            act, st, nxt = act[keep], st[keep], nxt[keep]
            if not act.size:
                break
        cur = nxt
    suspect |= length != deg
    if not suspect.any():
        return
    # locate and count the fans exactly (connected components of the rotation)
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    src = np.flatnonzero(rot >= 0)
    g = coo_matrix((np.ones(src.size), (src, rot[src])), shape=(nh, nh))
    ncomp, labels = connected_components(g, directed=False)
    owner = np.empty(ncomp, dtype=np.int64)
    owner[labels] = tail
    per_vertex = np.bincount(owner, minlength=n)
    bad = np.flatnonzero(per_vertex > 1)
    if bad.size:
        raise MeshError(
            f"non-manifold vertices {id_list(bad)}: their faces form more than one fan "
            f"(e.g. vertex {bad[0]} joins {per_vertex[bad[0]]} separate fans)"
            + repair_hint("splits them")
        )


def check_duplicate_faces(faces: NDArray[np.int64]) -> None:
    """Raise :class:`MeshError` naming the faces that repeat an earlier face's vertices.

    Parameters
    ----------
    faces : (m, 3) numpy.ndarray of int64
        The faces.

    Raises
    ------
    MeshError
        If any face has the vertex set of an earlier one (either orientation).

    Examples
    --------
    >>> import numpy as np
    >>> from covder.core.validation import check_duplicate_faces
    >>> check_duplicate_faces(np.array([[0, 1, 2], [1, 2, 3]]))  # none: returns None
    >>> check_duplicate_faces(np.array([[0, 1, 2], [2, 0, 1]]))
    Traceback (most recent call last):
    ...
    covder.core.validation.MeshError: duplicate faces 1: e.g. face 1 has the vertices of face 0 ...
    """
    dup, orig = duplicate_faces(faces)
    if dup.size:
        raise MeshError(
            f"duplicate faces {id_list(dup)}: e.g. face {dup[0]} has the vertices of face "
            f"{orig[0]} ({faces[orig[0]].tolist()}){repair_hint('removes them')}")
