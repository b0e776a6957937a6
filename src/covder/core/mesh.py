"""Triangle meshes: validation at the door and cached derived quantities.

A :class:`Mesh` is immutable after construction. Everything the operators need
(face areas, normals, the edge list and the edge-face incidence) is computed once
and cached. Validation raises :class:`MeshError` with a message that names the
offending face, edge or vertex, so that a user loading a scan learns what is wrong
with it rather than meeting a NaN three modules later (the checks are in
:mod:`covder.core.validation`).

Conventions
-----------
* ``faces[f] = (i, j, k)`` is counter-clockwise seen from outside: the face normal
  is ``(x_j - x_i) x (x_k - x_i)`` normalised. On closed surfaces the orientation is
  made outward (positive enclosed volume) by :meth:`Mesh.oriented_outward`.
* Edge ``e`` joins ``edges[e] = (a, b)`` with ``a < b``; this fixes its orientation
  as a 1-simplex (from ``a`` to ``b``).
* ``face_edges[f, k]`` is the edge opposite the face's ``k``-th corner, that is the
  edge ``(faces[f, k+1], faces[f, k+2])``; ``face_edge_signs[f, k]`` is ``+1`` when
  the face's boundary runs along that edge in its orientation (a -> b) and ``-1``
  otherwise.

Construction cost
-----------------
Meshes are built often (every load, every refinement level, every benchmark), so
construction avoids row-wise ``np.unique`` and graph searches: the edge table is one
integer sort of packed half-edge keys, a closed consistently oriented mesh is
confirmed by one comparison of the sorted keys, the bow-tie check walks all vertex
fans at once, and the geometry runs on contiguous coordinate columns with the same
floating-point operations as ``np.cross`` / ``np.linalg.norm`` (identical bits). The
slow exact paths run only on a mesh that fails a check, to name the culprits.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np
from numpy.typing import NDArray

from covder.core.validation import (
    MeshError,
    OpenMeshError,
    UnweldedMeshError,
    check_duplicate_faces,
    check_vertex_fans,
    coincident_vertices,
    general_topology,
    id_list,
    repair_hint,
    validated_arrays,
)

__all__ = ["Mesh", "MeshError", "OpenMeshError", "MeshComponent", "cross_rows"]


def _sorted_half_edges(
    tail: NDArray[np.int64], head: NDArray[np.int64], n: int
) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
    """``(order, key[order])`` for the half-edge keys ``key = min * n + max`` and
    ``order = argsort(key, kind="stable")``. When key and index fit in one int64
    together, one plain sort of ``key << s | index`` gives both at once (the packed
    values are distinct, so any sort is stable, and sorting is cheaper than argsort)."""
    size = tail.size
    shift = max(int(size - 1).bit_length(), 1)
    key = np.minimum(tail, head)
    key *= n
    key += np.maximum(tail, head)
    if n * n < (1 << (62 - shift)):
        key <<= shift
        key |= np.arange(size, dtype=np.int64)
        key.sort()
        order = key & ((1 << shift) - 1)
        key >>= shift
        return order, key
    order = np.argsort(key, kind="stable")
    return order, key[order]


def cross_rows(a: NDArray[np.float64], b: NDArray[np.float64]) -> NDArray[np.float64]:
    """``np.cross`` of two (m, 3) arrays, column by column.

    The same operations in the same order as ``np.cross`` (so the same bits), into a
    C-contiguous (m, 3) result.

    Parameters
    ----------
    a, b : (m, 3) numpy.ndarray of float64
        The row vectors.

    Returns
    -------
    numpy.ndarray
        (m, 3) float64, ``a[i] × b[i]`` per row.

    Examples
    --------
    >>> import numpy as np
    >>> from covder.core.mesh import cross_rows
    >>> a = np.random.default_rng(0).normal(size=(5, 3))
    >>> b = np.random.default_rng(1).normal(size=(5, 3))
    >>> bool(np.array_equal(cross_rows(a, b), np.cross(a, b)))
    True
    """
    out = np.empty(a.shape)
    a0, a1, a2 = a[:, 0], a[:, 1], a[:, 2]
    b0, b1, b2 = b[:, 0], b[:, 1], b[:, 2]
    np.subtract(a1 * b2, a2 * b1, out=out[:, 0])
    np.subtract(a2 * b0, a0 * b2, out=out[:, 1])
    np.subtract(a0 * b1, a1 * b0, out=out[:, 2])
    return out


def _row_sq_norm(a: NDArray[np.float64]) -> NDArray[np.float64]:
    """Squared Euclidean norm of each row of an (m, 3) array, summed left to right
    as ``np.linalg.norm(a, axis=1)`` does (so its square root has the same bits)."""
    s = a[:, 0] * a[:, 0]
    s += a[:, 1] * a[:, 1]
    s += a[:, 2] * a[:, 2]
    return s


def _col_sq_norm(a: NDArray[np.float64]) -> NDArray[np.float64]:
    """:func:`_row_sq_norm` of ``a.T`` for a (3, m) array (the same sums)."""
    s = a[0] * a[0]
    s += a[1] * a[1]
    s += a[2] * a[2]
    return s


def _signed_volume(p0: NDArray, x1: NDArray, x2: NDArray) -> float:
    """Enclosed volume, the sum of p0 . (p1 x p2) / 6, from the (m, 3) positions of
    the first corners and the (3, m) coordinates of the second and third."""
    q = np.empty(p0.shape)
    np.subtract(x1[1] * x2[2], x1[2] * x2[1], out=q[:, 0])
    np.subtract(x1[2] * x2[0], x1[0] * x2[2], out=q[:, 1])
    np.subtract(x1[0] * x2[1], x1[1] * x2[0], out=q[:, 2])
    return float(np.einsum("ij,ij->i", p0, q).sum() / 6.0)


@dataclass(frozen=True)
class MeshComponent:
    """One connected component of a :class:`Mesh` (:attr:`Mesh.components`).

    ``faces`` (k,) int64 are its face indices in the mesh, increasing; ``genus`` is
    ``(2 - euler_characteristic - boundary_loops) / 2``; ``area`` in length² units.

    Parameters
    ----------
    index : int
        Its rank among the components (0: the most faces).
    faces : (k,) numpy.ndarray of int64
        Its face indices in the mesh, increasing.
    n_vertices, n_edges, n_faces : int
        Its counts.
    boundary_loops : int
        Its number of boundary loops (0 when closed).
    euler_characteristic : int
        V - E + F of the component.
    genus : int
        ``(2 - euler_characteristic - boundary_loops) / 2``.
    area : float
        Its area (length²).

    Examples
    --------
    >>> from covder.shapes import two_spheres
    >>> first = two_spheres(1).components[0]
    >>> first.index, first.n_faces, first.genus, first.boundary_loops
    (0, 80, 0, 0)
    """

    index: int
    faces: NDArray[np.int64]
    n_vertices: int
    n_edges: int
    n_faces: int
    boundary_loops: int
    euler_characteristic: int
    genus: int
    area: float


def _per_face_volume(v: NDArray[np.float64], f: NDArray[np.int64]) -> NDArray[np.float64]:
    """(m,) the faces' terms p0 . (p1 x p2) / 6 of the enclosed volume."""
    p0, p1, p2 = (v[f[:, k]] for k in range(3))
    return np.einsum("ij,ij->i", p0, cross_rows(p1, p2)) / 6.0


class Mesh:
    """A validated, consistently oriented triangle mesh.

    Immutable after construction; derived quantities (areas, normals, the edge table,
    the components) are computed once and cached.

    Parameters
    ----------
    vertices : (n, 3) array_like of float64
        Vertex positions.
    faces : (m, 3) array_like of int
        Vertex indices of each triangle.
    closed : bool, default True
        Require a closed surface (every edge shared by exactly two faces). The
        paper's operators (Hodge Laplacians with no boundary conditions, the
        divergence-free projection) assume it.
    orient_outward : bool, default True
        On a closed surface, flip the faces of every connected component whose
        enclosed volume is negative, so normals point outward.
    min_area_ratio : float, default 1e-12
        Faces with area below ``min_area_ratio * mean_edge_length**2`` are rejected
        as degenerate.

    Raises
    ------
    MeshError
        On wrong shapes or dtypes, non-finite coordinates, indices out of range, a
        face repeating a vertex, non-manifold edges, boundary edges when ``closed``
        is True (:class:`OpenMeshError`; :class:`~covder.core.validation.UnweldedMeshError`
        when coincident vertices explain them), inconsistent orientation, unreferenced
        vertices, non-manifold vertices (faces forming more than one fan, e.g. bow-ties)
        or degenerate faces.

    Examples
    --------
    A tetrahedron given inward is turned outward:

    >>> import numpy as np
    >>> from covder import Mesh
    >>> v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=float)
    >>> f = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    >>> tet = Mesh(v, f[:, ::-1])
    >>> tet
    Mesh(n_vertices=4, n_faces=4, n_edges=6, genus=0)
    >>> round(tet.signed_volume, 6)
    0.166667

    An open surface needs ``closed=False``:

    >>> Mesh(v, f[:3])
    Traceback (most recent call last):
    ...
    covder.core.validation.OpenMeshError: the surface is open: 3 boundary edges ...
    """

    def __init__(
        self,
        vertices: NDArray[np.float64],
        faces: NDArray[np.int64],
        *,
        closed: bool = True,
        orient_outward: bool = True,
        min_area_ratio: float = 1e-12,
    ) -> None:
        v, f = validated_arrays(vertices, faces)
        if not (isinstance(min_area_ratio, (int, float, np.integer, np.floating))
                and 0 <= min_area_ratio < np.inf):
            raise MeshError(f"min_area_ratio must be a non-negative number; got "
                            f"{min_area_ratio!r}")
        self._v = v
        self._f = f
        self._v.setflags(write=False)
        self._f.setflags(write=False)
        self.closed = closed

        try:
            rep = self._build_topology(closed)
        except OpenMeshError as exc:
            welded = coincident_vertices(v, f)
            if welded:
                raise UnweldedMeshError(
                    f"{exc}: {welded} vertices coincide with others (an unwelded export, "
                    f"every face with its own vertices?){repair_hint('welds them')}"
                ) from None
            raise OpenMeshError(f"{exc} (closed=False accepts an open surface)") from None
        self._build_geometry(rep, volume=closed and orient_outward)
        area = self.face_areas
        tol = min_area_ratio * self.mean_edge_length**2
        if not (np.isfinite(tol) and np.isfinite(self.__dict__["_cross_norm"]).all()):
            # coordinates beyond ~1e154: squared lengths overflow, normals would be NaN
            raise MeshError(f"edge lengths or face areas overflow (coordinates up to "
                            f"{np.abs(v).max():.3g}); rescale the mesh")
        bad = np.flatnonzero(~(area > tol))
        if bad.size:
            raise MeshError(
                f"degenerate faces (area <= {tol:.3g}): {id_list(bad)}; e.g. face {bad[0]} "
                f"has area {area[bad[0]]:.3g}{repair_hint('removes them')}"
            )
        if closed and orient_outward:
            self._orient_components_outward()

    # ------------------------------------------------------------------ topology
    # Why it is built this way: the edge table is one sort of the 3m half-edge keys
    # ``min * n + max`` (packed with the half-edge index into one int64, so that a
    # plain sort is stable and yields the permutation too). On the common input, a
    # closed and consistently oriented manifold, every key then occurs exactly twice
    # with opposite orientations, which one vectorised comparison confirms; only a mesh
    # failing it takes the general path that locates the offending edges. The vertex
    # fan (bow-tie) check walks the rotation of the outgoing half-edges around every
    # vertex at once, a few gathers of n entries per step, instead of a graph search.
    def _build_topology(self, closed: bool) -> NDArray[np.int64]:
        """Edges, face-edge incidence, signs, edge faces, face neighbours; validates
        the combinatorics. Returns one half-edge per edge (for the edge lengths)."""
        f = self._f
        n, m = self._v.shape[0], f.shape[0]
        nh = 3 * m
        # half-edge h = 3 f + k runs from corner k+1 to corner k+2 (opposite corner k)
        tail = np.take(f, [1, 2, 0], axis=1).ravel()
        head = np.take(f, [2, 0, 1], axis=1).ravel()
        pos = tail < head  # runs along its edge's orientation (a -> b)
        order, skey = _sorted_half_edges(tail, head, n)
        signs = np.where(pos, np.int64(1), np.int64(-1)).reshape(m, 3)

        paired = False
        if nh % 2 == 0:
            k0, k1 = skey[0::2], skey[1::2]
            paired = bool(np.array_equal(k0, k1)) and not np.any(k0[1:] == k1[:-1])
        if paired:
            h0, h1 = order[0::2], order[1::2]
            p0 = np.take(pos, h0)
            paired = not np.any(p0 == np.take(pos, h1))
        if paired:
            # closed, manifold, consistently oriented: each edge has one half-edge in
            # each direction, at sorted positions 2e and 2e + 1
            ne = nh // 2
            edges = np.empty((ne, 2), dtype=np.int64)
            np.divmod(k0, n, out=(edges[:, 0], edges[:, 1]))
            inv = np.empty(nh, dtype=np.int64)  # sorted position of each half-edge
            inv[order] = np.arange(nh, dtype=np.int64)
            fe = inv >> 1
            inv ^= 1
            twin = np.take(order, inv)
            del inv
            ef = np.empty((ne, 2), dtype=np.int64)
            np.floor_divide(np.where(p0, h0, h1), 3, out=ef[:, 0])  # the face running a -> b
            np.floor_divide(np.where(p0, h1, h0), 3, out=ef[:, 1])
            nbr = twin // 3
            rep = h0
        else:
            edges, fe, ef, nbr, twin, rep = general_topology(n, closed, order, skey, pos, signs,
                                                             f)
        # two faces on the same three edges are one face twice (a closed two-face
        # "pillow" passes every other check)
        nb3 = nbr.reshape(m, 3)
        if np.any((nb3[:, 0] == nb3[:, 1]) & (nb3[:, 1] == nb3[:, 2]) & (nb3[:, 0] >= 0)):
            check_duplicate_faces(f)

        self._edges = edges
        self._face_edges = fe.reshape(m, 3)
        self._face_edge_signs = signs
        self._edge_faces = ef
        self._face_neighbors = nbr.reshape(m, 3)
        # every vertex must be used, and its faces must form one fan (no bow-ties)
        deg = np.bincount(f.ravel(), minlength=n)
        if not deg.all():
            bad = np.flatnonzero(deg == 0)
            raise MeshError(f"unreferenced vertices {id_list(bad)} (remove them before use; "
                            f"load_mesh removes them)")
        check_vertex_fans(m, twin, tail, deg)
        return rep

    def _orient_components_outward(self) -> None:
        """Flip every component whose enclosed volume is negative (one connected
        component: the whole mesh, from the volume computed with the geometry)."""
        if self.n_components == 1:
            if self.signed_volume < 0:
                self._flip()
            return
        vol = np.bincount(self.face_components, weights=_per_face_volume(self._v, self._f),
                          minlength=self.n_components)
        inward = np.flatnonzero(vol < 0)
        if inward.size:
            self._flip(np.isin(self.face_components, inward))

    def _flip(self, faces: NDArray[np.bool_] | None = None) -> None:
        """Reverse every face (or the ``faces`` mask: whole components), (i, j, k) ->
        (i, k, j). The edge table is unchanged; half-edge k of the flipped face is the
        reverse of half-edge [0, 2, 1][k]."""
        perm = [0, 2, 1]
        if faces is None:
            self._f = np.ascontiguousarray(self._f[:, perm])
            self._face_edges = np.ascontiguousarray(self._face_edges[:, perm])
            self._face_edge_signs = np.ascontiguousarray(-self._face_edge_signs[:, perm])
            self._edge_faces = np.ascontiguousarray(self._edge_faces[:, ::-1])
            self._face_neighbors = np.ascontiguousarray(self._face_neighbors[:, perm])
        else:
            rows = np.flatnonzero(faces)
            # a component's edges belong to it alone: swap their two faces
            edges = np.flatnonzero(faces[np.max(self._edge_faces, axis=1)])
            f, fe, fs, nb, ef = (np.array(a) for a in (
                self._f, self._face_edges, self._face_edge_signs, self._face_neighbors,
                self._edge_faces))
            f[rows] = f[rows][:, perm]
            fe[rows] = fe[rows][:, perm]
            fs[rows] = -fs[rows][:, perm]
            nb[rows] = nb[rows][:, perm]
            ef[edges] = ef[edges][:, ::-1]
            self._f, self._face_edges, self._face_edge_signs = f, fe, fs
            self._face_neighbors, self._edge_faces = nb, ef
        self._f.setflags(write=False)
        for name in ("face_normals", "face_areas", "_cross", "_cross_norm", "signed_volume",
                     "barycenters", "cotangents"):
            self.__dict__.pop(name, None)
        self._build_geometry(None, volume=False)

    # ------------------------------------------------------------------ basic data
    @property
    def vertices(self) -> NDArray[np.float64]:
        """(n, 3) float64 vertex positions (read-only).

        Returns
        -------
        numpy.ndarray
            (n, 3) float64, not writeable.

        Examples
        --------
        >>> from covder.shapes import icosphere
        >>> mesh = icosphere(1)
        >>> mesh.vertices.shape, mesh.vertices.flags.writeable
        ((42, 3), False)
        """
        return self._v

    @property
    def faces(self) -> NDArray[np.int64]:
        """(m, 3) int64 vertex indices, consistently oriented (read-only).

        Returns
        -------
        numpy.ndarray
            (m, 3) int64, counter-clockwise seen from outside.

        Examples
        --------
        >>> from covder.shapes import icosphere
        >>> mesh = icosphere(1)
        >>> mesh.faces.shape, mesh.faces.dtype
        ((80, 3), dtype('int64'))
        """
        return self._f

    @property
    def n_vertices(self) -> int:
        """The number of vertices n.

        Returns
        -------
        int
            n.

        Examples
        --------
        >>> from covder.shapes import icosphere
        >>> mesh = icosphere(1)
        >>> mesh.n_vertices
        42
        """
        return int(self._v.shape[0])

    @property
    def n_faces(self) -> int:
        """The number of faces m.

        Returns
        -------
        int
            m.

        Examples
        --------
        >>> from covder.shapes import icosphere
        >>> mesh = icosphere(1)
        >>> mesh.n_faces
        80
        """
        return int(self._f.shape[0])

    @property
    def n_edges(self) -> int:
        """The number of edges E.

        Returns
        -------
        int
            E.

        Examples
        --------
        >>> from covder.shapes import icosphere
        >>> mesh = icosphere(1)
        >>> mesh.n_edges
        120
        """
        return int(self._edges.shape[0])

    @property
    def edges(self) -> NDArray[np.int64]:
        """(E, 2) int64 vertex pairs ``(a, b)`` with ``a < b``; orientation a -> b.

        Returns
        -------
        numpy.ndarray
            (E, 2) int64.

        Examples
        --------
        >>> from covder.shapes import icosphere
        >>> mesh = icosphere(1)
        >>> e = mesh.edges
        >>> e.shape, bool((e[:, 0] < e[:, 1]).all())
        ((120, 2), True)
        """
        return self._edges

    @property
    def face_edges(self) -> NDArray[np.int64]:
        """(m, 3) int64: ``face_edges[f, k]`` is the edge opposite corner ``k`` of face ``f``.

        Returns
        -------
        numpy.ndarray
            (m, 3) int64 edge indices.

        Examples
        --------
        >>> from covder.shapes import icosphere
        >>> mesh = icosphere(1)
        >>> f, k = 0, 0
        >>> a, b = sorted(mesh.faces[f, [1, 2]])
        >>> mesh.edges[mesh.face_edges[f, k]].tolist() == [a, b]
        True
        """
        return self._face_edges

    @property
    def face_edge_signs(self) -> NDArray[np.int64]:
        """(m, 3) ±1: orientation of ``face_edges`` relative to the face boundary.

        Returns
        -------
        numpy.ndarray
            (m, 3) int64; +1 where the face runs along the edge a -> b.

        Examples
        --------
        >>> from covder.shapes import icosphere
        >>> mesh = icosphere(1)
        >>> import numpy as np
        >>> s = mesh.face_edge_signs
        >>> sorted(np.unique(s).tolist()), int(s.sum())  # each edge once each way
        ([-1, 1], 0)
        """
        return self._face_edge_signs

    @property
    def edge_faces(self) -> NDArray[np.int64]:
        """(E, 2) int64 faces of each edge.

        Returns
        -------
        numpy.ndarray
            (E, 2) int64; column 0 runs along the edge a -> b, column 1 against it; -1 marks a
            missing face on a boundary edge.

        Examples
        --------
        >>> from covder.shapes import icosphere
        >>> mesh = icosphere(1)
        >>> mesh.edge_faces.shape, int(mesh.edge_faces.min())
        ((120, 2), 0)
        """
        return self._edge_faces

    @property
    def euler_characteristic(self) -> int:
        """The Euler characteristic χ = V - E + F.

        Returns
        -------
        int
            χ (2 on a sphere).

        Examples
        --------
        >>> from covder.shapes import icosphere
        >>> mesh = icosphere(1)
        >>> mesh.euler_characteristic
        2
        """
        return self.n_vertices - self.n_edges + self.n_faces

    @property
    def genus(self) -> int:
        """The total genus Σ gᵢ over the connected components.

        ``(2 - χ) / 2`` on a closed connected surface; 2 · genus is the number of harmonic
        fields. Per component: :attr:`components`.

        Returns
        -------
        int
            (2c - χ - b) / 2 with c components and b boundary loops.

        Examples
        --------
        >>> from covder.shapes import icosphere
        >>> mesh = icosphere(1)
        >>> from covder.shapes import torus
        >>> mesh.genus, torus(0).genus
        (0, 1)
        """
        return (2 * self.n_components - self.euler_characteristic
                - len(self.boundary_loops)) // 2

    # ------------------------------------------------------------------ components
    # Why the vertex graph: its edge table is sorted by first vertex, so its CSR
    # matrix needs no sort (one bincount), and it has E entries against the face
    # graph's 3m. With every vertex fan validated as one fan, vertex-connected and
    # edge-connected faces are the same thing.
    @cached_property
    def _component_labels(self) -> tuple[int, NDArray[np.int64], NDArray[np.int64]]:
        """(c, vertex labels, face labels), components ranked by face count (largest
        first; ties: the one holding the lowest face index)."""
        n, m = self.n_vertices, self.n_faces
        e = self._edges
        from scipy.sparse import csr_matrix
        from scipy.sparse.csgraph import connected_components

        ptr = np.zeros(n + 1, dtype=np.int64)
        np.cumsum(np.bincount(e[:, 0], minlength=n), out=ptr[1:])
        g = csr_matrix((np.ones(e.shape[0], dtype=np.int8), e[:, 1], ptr), shape=(n, n))
        count, vlab = connected_components(g, directed=True, connection="weak")
        if count == 1:
            return 1, np.zeros(n, dtype=np.int64), np.zeros(m, dtype=np.int64)
        flab = vlab[self._f[:, 0]]
        sizes = np.bincount(flab, minlength=count)
        _, first = np.unique(flab, return_index=True)
        rank = np.empty(count, dtype=np.int64)
        rank[np.lexsort((first, -sizes))] = np.arange(count)
        return int(count), rank[vlab], rank[flab]

    @property
    def n_components(self) -> int:
        """The number of connected components.

        Returns
        -------
        int
            c ≥ 1.

        Examples
        --------
        >>> from covder.shapes import icosphere
        >>> mesh = icosphere(1)
        >>> from covder.shapes import two_spheres
        >>> mesh.n_components, two_spheres(1).n_components
        (1, 2)
        """
        return self._component_labels[0]

    @property
    def vertex_components(self) -> NDArray[np.int64]:
        """(n,) int64 component of each vertex (the order of :attr:`components`).

        Returns
        -------
        numpy.ndarray
            (n,) int64.

        Examples
        --------
        >>> from covder.shapes import icosphere
        >>> mesh = icosphere(1)
        >>> from covder.shapes import two_spheres
        >>> import numpy as np
        >>> np.bincount(two_spheres(1).vertex_components).tolist()
        [42, 42]
        """
        return self._component_labels[1]

    @property
    def face_components(self) -> NDArray[np.int64]:
        """(m,) int64 component of each face.

        Returns
        -------
        numpy.ndarray
            (m,) int64: 0 is the component with the most faces (ties: the one holding the
            lowest face index), then decreasing size.

        Examples
        --------
        >>> from covder.shapes import icosphere
        >>> mesh = icosphere(1)
        >>> from covder.shapes import sphere_with_speck
        >>> import numpy as np
        >>> np.bincount(sphere_with_speck(1).face_components).tolist()
        [80, 20]
        """
        return self._component_labels[2]

    @cached_property
    def edge_components(self) -> NDArray[np.int64]:
        """(E,) int64 component of each edge.

        Returns
        -------
        numpy.ndarray
            (E,) int64.

        Examples
        --------
        >>> from covder.shapes import icosphere
        >>> mesh = icosphere(1)
        >>> from covder.shapes import sphere_with_speck
        >>> import numpy as np
        >>> np.bincount(sphere_with_speck(1).edge_components).tolist()
        [120, 30]
        """
        return self.vertex_components[self._edges[:, 0]]

    @cached_property
    def components(self) -> tuple[MeshComponent, ...]:
        """The connected components, largest first (:attr:`face_components`).

        Returns
        -------
        tuple of MeshComponent
            Each with its faces, counts, boundary loops, Euler characteristic and genus.

        Examples
        --------
        >>> from covder.shapes import icosphere
        >>> mesh = icosphere(1)
        >>> from covder.shapes import sphere_with_speck
        >>> [(c.n_faces, c.genus) for c in sphere_with_speck(1).components]
        [(80, 0), (20, 0)]
        """
        c = self.n_components
        nv = np.bincount(self.vertex_components, minlength=c)
        ne = np.bincount(self.edge_components, minlength=c)
        nf = np.bincount(self.face_components, minlength=c)
        nb = np.bincount([int(self.vertex_components[lp[0]]) for lp in self.boundary_loops],
                         minlength=c)
        area = np.bincount(self.face_components, weights=self.face_areas, minlength=c)
        faces = (np.split(np.argsort(self.face_components, kind="stable"), np.cumsum(nf)[:-1])
                 if c > 1 else [np.arange(self.n_faces)])
        out = []
        for i in range(c):
            chi = int(nv[i] - ne[i] + nf[i])
            out.append(MeshComponent(
                index=i, faces=faces[i], n_vertices=int(nv[i]), n_edges=int(ne[i]),
                n_faces=int(nf[i]), boundary_loops=int(nb[i]), euler_characteristic=chi,
                genus=(2 - chi - int(nb[i])) // 2, area=float(area[i])))
        return tuple(out)

    def component_mesh(self, index: int) -> Mesh:
        """Component ``index`` (of :attr:`components`) as a Mesh of its own.

        Its faces in their order, its vertices in theirs, closed if this mesh is.

        Parameters
        ----------
        index : int
            The component, 0 ≤ index < :attr:`n_components`.

        Returns
        -------
        Mesh
            The component alone.

        Raises
        ------
        ValueError
            If ``index`` is out of range.

        Examples
        --------
        >>> from covder.shapes import sphere_with_speck
        >>> sphere_with_speck(1).component_mesh(1)
        Mesh(n_vertices=12, n_faces=20, n_edges=30, genus=0)
        """
        if not 0 <= int(index) < self.n_components:
            raise ValueError(f"component index must be in 0..{self.n_components - 1}; "
                             f"got {index}")
        f = self._f[self.face_components == int(index)]
        used = np.flatnonzero(self.vertex_components == int(index))
        remap = np.full(self.n_vertices, -1, dtype=np.int64)
        remap[used] = np.arange(used.size)
        return Mesh(self._v[used], remap[f], closed=self.closed, orient_outward=False)

    @cached_property
    def boundary_loops(self) -> tuple[NDArray[np.int64], ...]:
        """The boundary as closed vertex loops; empty on a closed mesh.

        Returns
        -------
        tuple of numpy.ndarray
            Each (k,) int64 with the surface on its left (the direction its faces run along
            it), starting at its smallest vertex index; ordered longest first (then by first
            vertex).

        Examples
        --------
        >>> from covder.shapes import icosphere
        >>> mesh = icosphere(1)
        >>> from covder.shapes import hemisphere
        >>> mesh.boundary_loops
        ()
        >>> [len(loop) for loop in hemisphere(1).boundary_loops]
        [8]
        """
        open_edges = self.boundary_edges
        if open_edges.size == 0:
            return ()
        ef = self._edge_faces
        a, b = self._edges[open_edges, 0], self._edges[open_edges, 1]
        along = ef[open_edges, 0] >= 0  # the face runs a -> b on this edge
        tail = np.where(along, a, b)
        head = np.where(along, b, a)
        nxt = np.full(self.n_vertices, -1, dtype=np.int64)
        nxt[tail] = head  # manifold: one boundary half-edge out of each vertex
        seen = np.zeros(self.n_vertices, dtype=bool)
        loops = []
        for start in np.sort(tail):
            if seen[start]:
                continue
            loop = [start]
            seen[start] = True
            v = nxt[start]
            while v != start:
                loop.append(v)
                seen[v] = True
                v = nxt[v]
            loops.append(np.asarray(loop, dtype=np.int64))
        v = self._v
        length = [float(np.linalg.norm(v[np.roll(lp, -1)] - v[lp], axis=1).sum())
                  for lp in loops]
        order = sorted(range(len(loops)), key=lambda i: (-length[i], int(loops[i][0])))
        return tuple(loops[i] for i in order)

    @cached_property
    def boundary_edges(self) -> NDArray[np.int64]:
        """Indices of the edges with one face (empty on a closed mesh).

        Returns
        -------
        numpy.ndarray
            (E_b,) int64.

        Examples
        --------
        >>> from covder.shapes import icosphere
        >>> mesh = icosphere(1)
        >>> from covder.shapes import hemisphere
        >>> mesh.boundary_edges.size, hemisphere(1).boundary_edges.size
        (0, 8)
        """
        ef = self._edge_faces
        return np.flatnonzero((ef[:, 0] < 0) | (ef[:, 1] < 0))

    def boundary_edge_normals(self) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
        """``(faces, normals)`` of :attr:`boundary_edges`.

        Each boundary edge's face and the edge's unit normal in that face's plane
        (``n_f × e``, up to orientation: the squared normal component of a field is what
        uses it).

        Returns
        -------
        faces : numpy.ndarray
            (E_b,) int64, the face of each boundary edge.
        normals : numpy.ndarray
            (E_b, 3) float64 unit vectors in the face planes, orthogonal to the edges.

        Examples
        --------
        >>> import numpy as np
        >>> from covder.shapes import disk
        >>> mesh = disk(2)
        >>> f, nu = mesh.boundary_edge_normals()
        >>> nu.shape, bool(np.allclose(np.abs(nu[:, :2]).sum(axis=1) > 0, True))
        ((16, 3), True)
        >>> bool(np.allclose(np.linalg.norm(nu, axis=1), 1.0))
        True
        """
        e = self.boundary_edges
        f = self._edge_faces[e].max(axis=1)
        d = self._v[self._edges[e, 1]] - self._v[self._edges[e, 0]]
        nu = np.cross(self.face_normals[f], d)
        return f, nu / np.linalg.norm(nu, axis=1, keepdims=True)

    @cached_property
    def boundary_vertex_mask(self) -> NDArray[np.bool_]:
        """(n,) bool: the vertices on the boundary (all False on a closed mesh).

        Returns
        -------
        numpy.ndarray
            (n,) bool.

        Examples
        --------
        >>> from covder.shapes import icosphere
        >>> mesh = icosphere(1)
        >>> from covder.shapes import hemisphere
        >>> int(mesh.boundary_vertex_mask.sum()), int(hemisphere(1).boundary_vertex_mask.sum())
        (0, 8)
        """
        mask = np.zeros(self.n_vertices, dtype=bool)
        for loop in self.boundary_loops:
            mask[loop] = True
        return mask

    def boundary_loop_lengths(self) -> NDArray[np.float64]:
        """The length of each of :attr:`boundary_loops` (length units).

        Returns
        -------
        numpy.ndarray
            (b,) float64, in the order of :attr:`boundary_loops`.

        Examples
        --------
        >>> from covder.shapes import disk
        >>> [round(float(x), 3) for x in disk(3).boundary_loop_lengths()]  # a 32-gon
        [6.273]
        """
        v = self._v
        return np.array([float(np.linalg.norm(v[np.roll(lp, -1)] - v[lp], axis=1).sum())
                         for lp in self.boundary_loops])

    # ------------------------------------------------------------------ geometry
    def _build_geometry(self, rep: NDArray[np.int64] | None, *, volume: bool) -> None:
        """Face cross products, their norms (areas, normals), the edge lengths from
        the half-edge vectors (given one half-edge per edge, ``rep``) and, if asked,
        the signed volume; one gather of the corner positions serves them all.

        The arithmetic is the one of ``np.cross`` and ``np.linalg.norm(axis=1)`` on
        (m, 3) rows, done on contiguous coordinate columns: the same bits, faster."""
        v, f = self._v, self._f
        m = f.shape[0]
        vt = np.ascontiguousarray(v.T)
        x0, x1, x2 = (np.take(vt, f[:, k], axis=1) for k in range(3))  # (3, m) each
        u = x1 - x0
        w = x2 - x0
        c = np.empty((m, 3))
        np.subtract(u[1] * w[2], u[2] * w[1], out=c[:, 0])
        np.subtract(u[2] * w[0], u[0] * w[2], out=c[:, 1])
        np.subtract(u[0] * w[1], u[1] * w[0], out=c[:, 2])
        self.__dict__["_cross"] = c
        self.__dict__["_cross_norm"] = np.sqrt(_row_sq_norm(c))
        if rep is not None:
            # half-edge k runs from corner k+1 to corner k+2: x2 - x1, x0 - x2 (= -w)
            # and x1 - x0 (= u); the sign does not change the squared length
            sq = np.empty((m, 3))
            sq[:, 0] = _col_sq_norm(x2 - x1)
            sq[:, 1] = _col_sq_norm(w)
            sq[:, 2] = _col_sq_norm(u)
            self.__dict__["edge_lengths"] = np.sqrt(sq.ravel()[rep])
        if volume:
            self.__dict__["signed_volume"] = _signed_volume(
                np.take(v, f[:, 0], axis=0), x1, x2
            )

    def _face_cross(self) -> NDArray[np.float64]:
        return self.__dict__["_cross"]

    @property
    def face_neighbors(self) -> NDArray[np.int64]:
        """(m, 3) int64 face across each edge of each face.

        Returns
        -------
        numpy.ndarray
            (m, 3) int64: ``face_neighbors[f, k]`` is the other face of ``face_edges[f, k]``
            (the edge opposite corner ``k``); -1 on a boundary edge.

        Examples
        --------
        >>> from covder.shapes import icosphere
        >>> mesh = icosphere(1)
        >>> nb = mesh.face_neighbors
        >>> nb.shape, int(nb.min())
        ((80, 3), 0)
        """
        return self._face_neighbors

    @cached_property
    def face_areas(self) -> NDArray[np.float64]:
        """(m,) float64 triangle areas (length² units).

        Returns
        -------
        numpy.ndarray
            (m,) float64, all positive.

        Examples
        --------
        >>> from covder.shapes import icosphere
        >>> mesh = icosphere(1)
        >>> round(float(mesh.face_areas.sum()), 4)  # the unit sphere's 4π from below
        11.6659
        """
        return 0.5 * self.__dict__["_cross_norm"]

    @cached_property
    def face_normals(self) -> NDArray[np.float64]:
        """(m, 3) float64 unit normals (outward on closed surfaces).

        Returns
        -------
        numpy.ndarray
            (m, 3) float64.

        Examples
        --------
        >>> from covder.shapes import icosphere
        >>> mesh = icosphere(1)
        >>> import numpy as np
        >>> n = mesh.face_normals
        >>> outward = np.einsum("ij,ij->i", n, mesh.barycenters) > 0
        >>> bool(np.allclose(np.linalg.norm(n, axis=1), 1)), bool(outward.all())
        (True, True)
        """
        return self._face_cross() / self.__dict__["_cross_norm"][:, None]

    @cached_property
    def barycenters(self) -> NDArray[np.float64]:
        """(m, 3) float64 face barycenters.

        Returns
        -------
        numpy.ndarray
            (m, 3) float64.

        Examples
        --------
        >>> from covder.shapes import icosphere
        >>> mesh = icosphere(1)
        >>> import numpy as np
        >>> bool(np.allclose(mesh.barycenters, mesh.vertices[mesh.faces].mean(axis=1)))
        True
        """
        return self._v[self._f].mean(axis=1)

    @cached_property
    def edge_lengths(self) -> NDArray[np.float64]:
        """(E,) float64 edge lengths.

        Returns
        -------
        numpy.ndarray
            (E,) float64.

        Examples
        --------
        >>> from covder.shapes import icosphere
        >>> mesh = icosphere(1)
        >>> mesh.edge_lengths.shape
        (120,)
        """
        return np.linalg.norm(self._v[self._edges[:, 1]] - self._v[self._edges[:, 0]], axis=1)

    @cached_property
    def edge_midpoints(self) -> NDArray[np.float64]:
        """(E, 3) float64 edge midpoints.

        Returns
        -------
        numpy.ndarray
            (E, 3) float64.

        Examples
        --------
        >>> from covder.shapes import icosphere
        >>> mesh = icosphere(1)
        >>> mesh.edge_midpoints.shape
        (120, 3)
        """
        return 0.5 * (self._v[self._edges[:, 0]] + self._v[self._edges[:, 1]])

    @property
    def mean_edge_length(self) -> float:
        """Mean edge length h (the abscissa of the paper's convergence plots).

        Returns
        -------
        float
            h (length units).

        Examples
        --------
        >>> from covder.shapes import icosphere
        >>> mesh = icosphere(1)
        >>> round(mesh.mean_edge_length, 4)
        0.5823
        """
        return float(self.edge_lengths.mean())

    @property
    def total_area(self) -> float:
        """The surface area, the sum of the face areas (length²).

        Returns
        -------
        float
            The area.

        Examples
        --------
        >>> from covder.shapes import icosphere
        >>> mesh = icosphere(1)
        >>> round(mesh.total_area, 4)
        11.6659
        """
        return float(self.face_areas.sum())

    @cached_property
    def signed_volume(self) -> float:
        """Enclosed volume (positive when normals point outward on a closed surface).

        Returns
        -------
        float
            Σ p0 · (p1 × p2) / 6 over the faces (length³).

        Examples
        --------
        >>> from covder.shapes import icosphere
        >>> mesh = icosphere(1)
        >>> round(mesh.signed_volume, 4)  # the unit ball's 4π/3 from below
        3.6587
        """
        v, f = self._v, self._f
        vt = np.ascontiguousarray(v.T)
        return _signed_volume(np.take(v, f[:, 0], axis=0), np.take(vt, f[:, 1], axis=1),
                              np.take(vt, f[:, 2], axis=1))

    @cached_property
    def cotangents(self) -> NDArray[np.float64]:
        """(m, 3) float64 cotangent of each face's angle at corner k.

        Returns
        -------
        numpy.ndarray
            (m, 3) float64 (negative at obtuse corners).

        Examples
        --------
        >>> from covder.shapes import icosphere
        >>> mesh = icosphere(1)
        >>> bool((mesh.cotangents > 0).all())  # the icosphere is acute
        True
        """
        p = self._v[self._f]
        out = np.empty((self.n_faces, 3))
        dbl = 2.0 * self.face_areas
        for k in range(3):
            u = p[:, (k + 1) % 3] - p[:, k]
            w = p[:, (k + 2) % 3] - p[:, k]
            out[:, k] = np.einsum("ij,ij->i", u, w) / dbl
        return out

    def project_to_faces(self, X: NDArray[np.float64]) -> NDArray[np.float64]:
        """Project an (m, 3) ambient field onto each face's plane.

        Parameters
        ----------
        X : (m, 3) numpy.ndarray of float64
            One ambient vector per face.

        Returns
        -------
        numpy.ndarray
            (m, 3) float64, ``X - ⟨X, n⟩ n`` per face (tangent to the faces).

        Examples
        --------
        >>> import numpy as np
        >>> from covder.shapes import icosphere
        >>> mesh = icosphere(1)
        >>> T = mesh.project_to_faces(np.tile([0.0, 0.0, 1.0], (mesh.n_faces, 1)))
        >>> bool(np.allclose(np.einsum("ij,ij->i", T, mesh.face_normals), 0.0))
        True
        """
        n = self.face_normals
        return X - np.einsum("ij,ij->i", X, n)[:, None] * n

    def check_face_field(
        self, X: NDArray, name: str = "field", *, rtol: float = 1e-6
    ) -> NDArray[np.float64]:
        """Validate an (m, 3) face vector field: shape, finiteness, tangency.

        Tangency is tested relative to the field's RMS magnitude: the normal component may
        be at most ``rtol`` times it (round-off level for fields built with
        :meth:`project_to_faces`).

        Parameters
        ----------
        X : (m, 3) array_like
            The face field.
        name : str, default "field"
            Its name in the error messages.
        rtol : float, default 1e-6
            The largest normal component allowed, relative to the RMS of ``|X|``.

        Returns
        -------
        numpy.ndarray
            ``X`` as (m, 3) float64.

        Raises
        ------
        ValueError
            On a wrong shape, non-finite values or a normal component above ``rtol``; the
            message names the faces.

        Examples
        --------
        >>> import numpy as np
        >>> from covder.shapes import icosphere
        >>> mesh = icosphere(1)
        >>> mesh.check_face_field(mesh.project_to_faces(mesh.barycenters + 1.0)).shape
        (80, 3)
        >>> mesh.check_face_field(mesh.face_normals, "U")
        Traceback (most recent call last):
        ...
        ValueError: U is not tangent to the faces: normal component up to 1.00e+00 of its RMS ...
        """
        X = np.asarray(X)
        if X.shape != (self.n_faces, 3):
            raise ValueError(
                f"{name} must be a face field of shape ({self.n_faces}, 3); got {X.shape}"
            )
        X = np.asarray(X, dtype=np.float64)
        if not np.isfinite(X).all():  # whole-array test first; locate only on failure
            bad = np.flatnonzero(~np.all(np.isfinite(X), axis=1))
            raise ValueError(f"{name} has non-finite values at faces {id_list(bad)}")
        normal = np.abs(np.einsum("ij,ij->i", X, self.face_normals))
        scale = np.sqrt(np.mean(np.einsum("ij,ij->i", X, X))) + 1e-300
        tangent = normal <= rtol * scale
        if not tangent.all():
            bad = np.flatnonzero(~tangent)
            raise ValueError(
                f"{name} is not tangent to the faces: normal component up to "
                f"{normal.max() / scale:.2e} of its RMS at faces {id_list(bad)}; project it "
                f"with Mesh.project_to_faces first"
            )
        return X

    def check_face_function(self, f: NDArray, name: str = "function") -> NDArray[np.float64]:
        """Validate an (m,) face function: shape and finiteness.

        Parameters
        ----------
        f : (m,) array_like
            One value per face.
        name : str, default "function"
            Its name in the error messages.

        Returns
        -------
        numpy.ndarray
            ``f`` as (m,) float64.

        Raises
        ------
        ValueError
            On a wrong shape or non-finite values.

        Examples
        --------
        >>> import numpy as np
        >>> from covder.shapes import icosphere
        >>> mesh = icosphere(1)
        >>> mesh.check_face_function(np.ones(80)).dtype
        dtype('float64')
        >>> mesh.check_face_function(np.ones(3), "phi")
        Traceback (most recent call last):
        ...
        ValueError: phi must have shape (80,); got (3,)
        """
        f = np.asarray(f)
        if f.shape != (self.n_faces,):
            raise ValueError(f"{name} must have shape ({self.n_faces},); got {f.shape}")
        if not np.all(np.isfinite(f)):
            raise ValueError(f"{name} has non-finite values")
        return np.asarray(f, dtype=np.float64)

    def __repr__(self) -> str:
        parts = f", components={self.n_components}" if self.n_components > 1 else ""
        return (
            f"Mesh(n_vertices={self.n_vertices}, n_faces={self.n_faces}, "
            f"n_edges={self.n_edges}, genus={self.genus if self.closed else '?'}{parts})"
        )
