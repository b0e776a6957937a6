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
    """Every face with its own three vertices (3m vertices), as many OBJ / PLY exports
    are: geometrically the same surface, combinatorially m separate triangles."""
    v = np.array(mesh.vertices[mesh.faces.ravel()])
    return v, np.arange(v.shape[0], dtype=np.int64).reshape(-1, 3)


def with_duplicate_faces(mesh: Mesh, count: int = 3, seed: int = 0,
                         flipped: bool = False) -> Arrays:
    """``count`` randomly chosen faces repeated at the end (reversed if ``flipped``)."""
    pick = np.random.default_rng(seed).choice(mesh.n_faces, size=count, replace=False)
    extra = mesh.faces[np.sort(pick)]
    return np.array(mesh.vertices), np.vstack([mesh.faces, extra[:, ::-1] if flipped else extra])


def bow_tie(level: int = 1) -> Arrays:
    """Two unit icospheres of ``level`` touching at one shared vertex: the shared
    vertex's faces form two fans (a non-manifold vertex)."""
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
    """Edge ``edge`` (a, b) split by a vertex at ``a + ratio (b - a)``: its two faces
    become four, two of them needles of area ``ratio`` times the originals' (below
    the degenerate-face tolerance for ``ratio`` ≤ 1e-12 · h² / area; the vertex is
    within welding distance of a)."""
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
    """A third face on edge ``edge`` (a fin sticking out by ``height`` mean edge
    lengths along the normal): a non-manifold edge."""
    a, b = (int(x) for x in mesh.edges[edge])
    f0 = int(mesh.edge_faces[edge, 0])
    tip = (0.5 * (mesh.vertices[a] + mesh.vertices[b])
           + height * mesh.mean_edge_length * mesh.face_normals[f0])
    v = np.vstack([mesh.vertices, tip])
    return v, np.vstack([mesh.faces, [[a, b, v.shape[0] - 1]]])


def with_flipped_face(mesh: Mesh, face: int = 0) -> Arrays:
    """Face ``face`` with its orientation reversed (inconsistent with its neighbours)."""
    f = np.array(mesh.faces)
    f[face] = f[face, ::-1]
    return np.array(mesh.vertices), f
