"""Triangle meshes: validation at the door and cached derived quantities.

A :class:`Mesh` is immutable after construction. Everything the operators need
(face areas, normals, the edge list and the edge-face incidence) is computed once
and cached. Validation raises :class:`MeshError` with a message that names the
offending face, edge or vertex, so that a user loading a scan learns what is wrong
with it rather than meeting a NaN three modules later.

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
"""

from __future__ import annotations

from functools import cached_property

import numpy as np
from numpy.typing import NDArray

__all__ = ["Mesh", "MeshError"]


class MeshError(ValueError):
    """A mesh failed validation; the message names the problem and where it is."""


def _list(ids: NDArray, limit: int = 5) -> str:
    ids = np.asarray(ids).ravel()
    shown = ", ".join(str(int(i)) for i in ids[:limit])
    return shown + (f", ... ({ids.size} in all)" if ids.size > limit else "")


class Mesh:
    """A validated, consistently oriented triangle mesh.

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
        On a closed surface, flip all faces if the enclosed volume is negative so
        normals point outward.
    min_area_ratio : float, default 1e-12
        Faces with area below ``min_area_ratio * mean_edge_length**2`` are rejected
        as degenerate.

    Raises
    ------
    MeshError
        On wrong shapes or dtypes, non-finite coordinates, indices out of range, a
        face repeating a vertex, degenerate faces, non-manifold edges, inconsistent
        orientation, or boundary edges when ``closed`` is True.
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
        v = np.asarray(vertices)
        f = np.asarray(faces)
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

        bad = np.flatnonzero(~np.all(np.isfinite(v), axis=1))
        if bad.size:
            raise MeshError(f"non-finite (NaN or inf) coordinates at vertices {_list(bad)}")
        bad = np.flatnonzero(np.any((f < 0) | (f >= v.shape[0]), axis=1))
        if bad.size:
            raise MeshError(
                f"faces {_list(bad)} index vertices outside 0..{v.shape[0] - 1}"
            )
        bad = np.flatnonzero((f[:, 0] == f[:, 1]) | (f[:, 1] == f[:, 2]) | (f[:, 2] == f[:, 0]))
        if bad.size:
            raise MeshError(f"faces {_list(bad)} repeat a vertex (e.g. face {bad[0]} = "
                            f"{f[bad[0]].tolist()})")

        self._v = v
        self._f = f
        self._v.setflags(write=False)
        self._f.setflags(write=False)
        self.closed = closed

        self._build_edges()
        self._check_manifold(closed)
        cross = self._face_cross()
        area = 0.5 * np.linalg.norm(cross, axis=1)
        tol = min_area_ratio * self.mean_edge_length**2
        bad = np.flatnonzero(area <= tol)
        if bad.size:
            raise MeshError(
                f"degenerate faces (area <= {tol:.3g}): {_list(bad)}; e.g. face {bad[0]} "
                f"has area {area[bad[0]]:.3g}"
            )
        if closed and orient_outward and self.signed_volume < 0:
            self._f = np.ascontiguousarray(self._f[:, [0, 2, 1]])
            self._f.setflags(write=False)
            for name in ("face_normals", "face_areas", "_cross", "signed_volume"):
                self.__dict__.pop(name, None)
            self._build_edges()
            self._check_manifold(closed)

    # ------------------------------------------------------------------ topology
    def _build_edges(self) -> None:
        f = self._f
        m = f.shape[0]
        # half-edge k of face f runs from corner k+1 to corner k+2 (opposite corner k)
        a = f[:, [1, 2, 0]].ravel()
        b = f[:, [2, 0, 1]].ravel()
        lo = np.minimum(a, b)
        hi = np.maximum(a, b)
        key = lo * np.int64(self._v.shape[0]) + hi
        uniq, inv = np.unique(key, return_inverse=True)
        edges = np.stack([uniq // self._v.shape[0], uniq % self._v.shape[0]], axis=1)
        self._edges = edges
        self._face_edges = inv.reshape(m, 3)
        self._face_edge_signs = np.where(a < b, 1, -1).reshape(m, 3).astype(np.int64)
        self._halfedge_dir = (a, b)

    def _check_manifold(self, closed: bool) -> None:
        ne = self._edges.shape[0]
        count = np.bincount(self._face_edges.ravel(), minlength=ne)
        bad = np.flatnonzero(count > 2)
        if bad.size:
            e = self._edges[bad[0]]
            raise MeshError(
                f"non-manifold edges {_list(bad)} (shared by more than two faces); e.g. edge "
                f"{bad[0]} between vertices {e[0]} and {e[1]} is in {count[bad[0]]} faces"
            )
        boundary = np.flatnonzero(count == 1)
        if closed and boundary.size:
            e = self._edges[boundary[0]]
            raise MeshError(
                f"the surface is open: {boundary.size} boundary edges (e.g. edge {boundary[0]} "
                f"between vertices {e[0]} and {e[1]}); a closed surface is required"
            )
        # consistent orientation: the two faces of an interior edge traverse it oppositely
        signs = self._face_edge_signs.ravel()
        order = np.argsort(self._face_edges.ravel(), kind="stable")
        e_sorted = self._face_edges.ravel()[order]
        s_sorted = signs[order]
        first = np.flatnonzero(np.r_[True, e_sorted[1:] != e_sorted[:-1]])
        interior = count[e_sorted[first]] == 2
        i0 = first[interior]
        same = s_sorted[i0] == s_sorted[i0 + 1]
        if np.any(same):
            bad = e_sorted[i0[same]]
            faces = order[i0[same][0]] // 3, order[i0[same][0] + 1] // 3
            raise MeshError(
                f"inconsistent orientation at edges {_list(bad)}: e.g. faces {faces[0]} and "
                f"{faces[1]} traverse edge {bad[0]} in the same direction"
            )
        # edge -> its (up to) two faces, ordered so that column 0 traverses the edge a->b
        ef = np.full((ne, 2), -1, dtype=np.int64)
        fid = order // 3
        pos = (s_sorted < 0).astype(np.int64)
        ef[e_sorted, pos] = fid
        self._edge_faces = ef
        # every vertex must be used, and its faces must form one fan (no bow-ties)
        used = np.zeros(self._v.shape[0], dtype=bool)
        used[self._f.ravel()] = True
        if not used.all():
            bad = np.flatnonzero(~used)
            raise MeshError(f"unreferenced vertices {_list(bad)} (remove them before use)")
        self._check_vertex_fans()

    def _check_vertex_fans(self) -> None:
        # The faces around a manifold vertex form one fan, so the link of the vertex
        # (the edges opposite it) is one cycle. Nodes are the directed pairs (v, u) of
        # an edge; face (i, j, k) joins (i, j) with (i, k) in the link of i.
        from scipy.sparse import coo_matrix
        from scipy.sparse.csgraph import connected_components

        nv = self._v.shape[0]
        e = self._edges
        ne = e.shape[0]
        # node id: 2*edge + (0 if v is the edge's smaller vertex else 1)
        f = self._f
        fe = self._face_edges
        rows, cols = [], []
        for k in range(3):
            v = f[:, k]
            # the two edges of the face at corner k are opposite corners k+1 and k+2
            e1 = fe[:, (k + 1) % 3]
            e2 = fe[:, (k + 2) % 3]
            n1 = 2 * e1 + (e[e1, 0] != v)
            n2 = 2 * e2 + (e[e2, 0] != v)
            rows.append(n1)
            cols.append(n2)
        r = np.concatenate(rows)
        c = np.concatenate(cols)
        g = coo_matrix((np.ones(r.size), (r, c)), shape=(2 * ne, 2 * ne))
        _, labels = connected_components(g, directed=False)
        owner = np.empty(2 * ne, dtype=np.int64)
        owner[0::2] = e[:, 0]
        owner[1::2] = e[:, 1]
        pairs = np.unique(np.stack([owner, labels], axis=1), axis=0)
        per_vertex = np.bincount(pairs[:, 0], minlength=nv)
        bad = np.flatnonzero(per_vertex > 1)
        if bad.size:
            raise MeshError(
                f"non-manifold vertices {_list(bad)}: their faces form more than one fan "
                f"(e.g. vertex {bad[0]} joins {per_vertex[bad[0]]} separate fans)"
            )

    # ------------------------------------------------------------------ basic data
    @property
    def vertices(self) -> NDArray[np.float64]:
        """(n, 3) float64 vertex positions (read-only)."""
        return self._v

    @property
    def faces(self) -> NDArray[np.int64]:
        """(m, 3) int64 vertex indices, consistently oriented (read-only)."""
        return self._f

    @property
    def n_vertices(self) -> int:
        return int(self._v.shape[0])

    @property
    def n_faces(self) -> int:
        return int(self._f.shape[0])

    @property
    def n_edges(self) -> int:
        return int(self._edges.shape[0])

    @property
    def edges(self) -> NDArray[np.int64]:
        """(E, 2) int64 vertex pairs ``(a, b)`` with ``a < b``; orientation a -> b."""
        return self._edges

    @property
    def face_edges(self) -> NDArray[np.int64]:
        """(m, 3) int64: ``face_edges[f, k]`` is the edge opposite corner ``k`` of face ``f``."""
        return self._face_edges

    @property
    def face_edge_signs(self) -> NDArray[np.int64]:
        """(m, 3) ±1: orientation of ``face_edges`` relative to the face boundary."""
        return self._face_edge_signs

    @property
    def edge_faces(self) -> NDArray[np.int64]:
        """(E, 2) int64 faces of each edge; column 0 runs along the edge a -> b, column 1
        against it; -1 marks a missing face on a boundary edge."""
        return self._edge_faces

    @property
    def euler_characteristic(self) -> int:
        return self.n_vertices - self.n_edges + self.n_faces

    @property
    def genus(self) -> int:
        """Genus of a closed connected surface, (2 - chi) / 2."""
        return (2 - self.euler_characteristic) // 2

    # ------------------------------------------------------------------ geometry
    def _face_cross(self) -> NDArray[np.float64]:
        if "_cross" not in self.__dict__:
            p = self._v[self._f]
            self.__dict__["_cross"] = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
        return self.__dict__["_cross"]

    @cached_property
    def face_areas(self) -> NDArray[np.float64]:
        """(m,) float64 triangle areas (length² units)."""
        return 0.5 * np.linalg.norm(self._face_cross(), axis=1)

    @cached_property
    def face_normals(self) -> NDArray[np.float64]:
        """(m, 3) float64 unit normals (outward on closed surfaces)."""
        c = self._face_cross()
        return c / np.linalg.norm(c, axis=1, keepdims=True)

    @cached_property
    def barycenters(self) -> NDArray[np.float64]:
        """(m, 3) float64 face barycenters."""
        return self._v[self._f].mean(axis=1)

    @cached_property
    def edge_lengths(self) -> NDArray[np.float64]:
        """(E,) float64 edge lengths."""
        return np.linalg.norm(self._v[self._edges[:, 1]] - self._v[self._edges[:, 0]], axis=1)

    @cached_property
    def edge_midpoints(self) -> NDArray[np.float64]:
        """(E, 3) float64 edge midpoints."""
        return 0.5 * (self._v[self._edges[:, 0]] + self._v[self._edges[:, 1]])

    @property
    def mean_edge_length(self) -> float:
        """Mean edge length h (the abscissa of the paper's convergence plots)."""
        return float(self.edge_lengths.mean())

    @property
    def total_area(self) -> float:
        return float(self.face_areas.sum())

    @cached_property
    def signed_volume(self) -> float:
        """Enclosed volume (positive when normals point outward on a closed surface)."""
        p = self._v[self._f]
        return float(np.einsum("ij,ij->i", p[:, 0], np.cross(p[:, 1], p[:, 2])).sum() / 6.0)

    @cached_property
    def cotangents(self) -> NDArray[np.float64]:
        """(m, 3) float64 cotangent of each face's angle at corner k."""
        p = self._v[self._f]
        out = np.empty((self.n_faces, 3))
        dbl = 2.0 * self.face_areas
        for k in range(3):
            u = p[:, (k + 1) % 3] - p[:, k]
            w = p[:, (k + 2) % 3] - p[:, k]
            out[:, k] = np.einsum("ij,ij->i", u, w) / dbl
        return out

    def project_to_faces(self, X: NDArray[np.float64]) -> NDArray[np.float64]:
        """Project an (m, 3) ambient field onto each face's plane."""
        n = self.face_normals
        return X - np.einsum("ij,ij->i", X, n)[:, None] * n

    def check_face_field(
        self, X: NDArray, name: str = "field", *, rtol: float = 1e-6
    ) -> NDArray[np.float64]:
        """Validate an (m, 3) face vector field: shape, finiteness, tangency.

        Tangency is tested relative to the field's RMS magnitude: the normal
        component may be at most ``rtol`` times it (round-off level for fields built
        with :meth:`project_to_faces`).
        """
        X = np.asarray(X)
        if X.shape != (self.n_faces, 3):
            raise ValueError(
                f"{name} must be a face field of shape ({self.n_faces}, 3); got {X.shape}"
            )
        X = np.asarray(X, dtype=np.float64)
        bad = np.flatnonzero(~np.all(np.isfinite(X), axis=1))
        if bad.size:
            raise ValueError(f"{name} has non-finite values at faces {_list(bad)}")
        normal = np.abs(np.einsum("ij,ij->i", X, self.face_normals))
        scale = np.sqrt(np.mean(np.einsum("ij,ij->i", X, X))) + 1e-300
        bad = np.flatnonzero(normal > rtol * scale)
        if bad.size:
            raise ValueError(
                f"{name} is not tangent to the faces: normal component up to "
                f"{normal.max() / scale:.2e} of its RMS at faces {_list(bad)}; project it "
                f"with Mesh.project_to_faces first"
            )
        return X

    def check_face_function(self, f: NDArray, name: str = "function") -> NDArray[np.float64]:
        f = np.asarray(f)
        if f.shape != (self.n_faces,):
            raise ValueError(f"{name} must have shape ({self.n_faces},); got {f.shape}")
        if not np.all(np.isfinite(f)):
            raise ValueError(f"{name} has non-finite values")
        return np.asarray(f, dtype=np.float64)

    def __repr__(self) -> str:
        return (
            f"Mesh(n_vertices={self.n_vertices}, n_faces={self.n_faces}, "
            f"n_edges={self.n_edges}, genus={self.genus if self.closed else '?'})"
        )
