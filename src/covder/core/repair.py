"""Mesh repair on request (issue 23): the defects of meshes as users have them, fixed
with pymeshlab's own filters and counted.

:func:`repair_mesh` takes (vertices, faces) arrays that :class:`~covder.core.mesh.Mesh`
may refuse and returns arrays it accepts (or still refuses, naming what is left), with
a :class:`RepairReport` of what changed. ``covder.load_mesh(path, repair=True)`` and
``covder check MESH --repair OUT`` run it and log / print the report. The steps, in
order (each a pymeshlab filter unless noted):

1. ``welded_vertices`` — vertices within ``weld_tolerance`` × the mean edge length of
   another are merged (``meshing_merge_close_vertices``): an unwelded export, every
   face with its own three vertices, becomes one surface; a needle sliver whose short
   edge is below the tolerance collapses (its faces, counted as zero-area faces,
   vanish with it);
2. ``zero_area_faces`` — faces of zero area (``meshing_remove_null_faces``), and those
   below the degenerate-face tolerance of :class:`~covder.core.mesh.Mesh`
   (``min_area_ratio`` × h², numpy: pymeshlab's filter takes exact zeros only);
3. ``duplicate_faces`` — faces with the vertices of another, in either orientation
   (``meshing_remove_duplicate_faces``);
4. ``non_manifold_edge_faces`` — faces removed so that no edge has more than two:
   first those that also have a boundary edge (fins and flaps sticking out of the
   surface; numpy), then pymeshlab's ``meshing_repair_non_manifold_edges`` ("Remove
   Faces", which keeps the two largest faces of each edge);
5. ``split_vertices`` — vertices added by splitting the non-manifold ones, whose
   faces form several fans (bow-ties; ``meshing_repair_non_manifold_vertices``);
6. ``reoriented_faces`` — faces flipped to orient every component coherently
   (``meshing_re_orient_faces_coherently``; the fewer side of each component is
   counted, the Mesh then turns each component outward);
7. ``small_components`` / ``small_component_faces`` — components of fewer than
   ``min_component_faces`` faces dropped
   (``meshing_remove_connected_component_by_face_number``; off by default);
8. ``unreferenced_vertices`` — vertices no face uses any more
   (``meshing_remove_unreferenced_vertices``).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from covder.core.meshlab import pymeshlab_module
from covder.core.validation import WELD_TOLERANCE, MeshError

__all__ = ["RepairReport", "repair_mesh", "REPAIR_KINDS", "WELD_TOLERANCE"]

log = logging.getLogger(__name__)

#: the report's counts, in the order of the steps (module docstring)
REPAIR_KINDS = ("welded_vertices", "zero_area_faces", "duplicate_faces",
                "non_manifold_edge_faces", "split_vertices", "reoriented_faces",
                "small_components", "small_component_faces", "unreferenced_vertices")

_LABELS = {
    "welded_vertices": "welded {} coincident vertices",
    "zero_area_faces": "removed {} zero-area faces",
    "duplicate_faces": "removed {} duplicate faces",
    "non_manifold_edge_faces": "removed {} faces at non-manifold edges",
    "split_vertices": "split non-manifold vertices ({} vertices added)",
    "reoriented_faces": "re-oriented {} faces",
    "small_components": "dropped {} small components",
    "unreferenced_vertices": "removed {} unreferenced vertices",
}


@dataclass
class RepairReport:
    """What :func:`repair_mesh` changed; ``str()`` gives a one-line summary.

    Parameters
    ----------
    counts : dict of str to int
        ``counts[kind]`` for each of :data:`REPAIR_KINDS` (default: all 0).
    vertices : (int, int)
        The vertex counts before and after.
    faces : (int, int)
        The face counts before and after.

    Examples
    --------
    >>> from covder.core.repair import RepairReport
    >>> report = RepairReport(vertices=(10, 10), faces=(16, 16))
    >>> str(report)
    '10 -> 10 vertices, 16 -> 16 faces: nothing to repair'
    """

    counts: dict[str, int] = field(default_factory=lambda: dict.fromkeys(REPAIR_KINDS, 0))
    vertices: tuple[int, int] = (0, 0)
    faces: tuple[int, int] = (0, 0)

    @property
    def changed(self) -> bool:
        """Whether any repair step changed the mesh.

        Returns
        -------
        bool
            True if any count is non-zero.

        Examples
        --------
        >>> from covder.core.repair import RepairReport
        >>> report = RepairReport()
        >>> report.changed
        False
        >>> report.counts["duplicate_faces"] = 2
        >>> report.changed
        True
        """
        return any(self.counts.values())

    def __str__(self) -> str:
        parts = [_LABELS[k].format(v) for k, v in self.counts.items()
                 if v and k in _LABELS]
        if self.counts["small_components"]:
            i = [k for k in self.counts if self.counts[k] and k in _LABELS].index(
                "small_components")
            parts[i] += f" ({self.counts['small_component_faces']} faces)"
        head = (f"{self.vertices[0]} -> {self.vertices[1]} vertices, {self.faces[0]} -> "
                f"{self.faces[1]} faces")
        return f"{head}: {', '.join(parts)}" if parts else f"{head}: nothing to repair"


def _arrays(ms) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    m = ms.current_mesh()
    return (np.asarray(m.vertex_matrix(), dtype=np.float64),
            np.asarray(m.face_matrix(), dtype=np.int64))


def _meshset(v: NDArray, f: NDArray):
    pml = pymeshlab_module()
    ms = pml.MeshSet()
    ms.add_mesh(pml.Mesh(np.ascontiguousarray(v, dtype=np.float64),
                         np.ascontiguousarray(f, dtype=np.int32)))
    return ms


def _mean_edge_length(v: NDArray, f: NDArray) -> float:
    """The mean length of the distinct edges (as :attr:`Mesh.mean_edge_length`)."""
    e = np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1)
    e = np.unique(e[e[:, 0] != e[:, 1]], axis=0)
    return float(np.linalg.norm(v[e[:, 1]] - v[e[:, 0]], axis=1).mean()) if e.size else 0.0


def _dangling_faces(f: NDArray[np.int64]) -> NDArray[np.int64]:
    """Faces on a non-manifold edge that also have a boundary edge (fins and flaps
    sticking out of a surface), found again after each removal: removing them leaves
    the surface they stick out of whole, where pymeshlab's filter keeps the two
    largest faces of each edge whatever they are."""
    removed = np.zeros(f.shape[0], dtype=bool)
    for _ in range(16):
        live = np.flatnonzero(~removed)
        e = np.sort(np.stack([f[live][:, [1, 2]], f[live][:, [2, 0]], f[live][:, [0, 1]]],
                             axis=1), axis=2).reshape(-1, 2)
        _, inv, count = np.unique(e, axis=0, return_inverse=True, return_counts=True)
        per_face = count[inv.ravel()].reshape(-1, 3)
        bad = np.any(per_face > 2, axis=1) & np.any(per_face == 1, axis=1)
        if not bad.any():
            break
        removed[live[bad]] = True
    return np.flatnonzero(removed)


def _face_labels(f: NDArray[np.int64], n: int) -> NDArray[np.int64]:
    """The connected component (through shared vertices) of each face."""
    import scipy.sparse as sp
    from scipy.sparse.csgraph import connected_components

    rows = np.repeat(np.arange(f.shape[0]), 3)
    g = sp.coo_matrix((np.ones(rows.size), (rows, f.ravel())), shape=(f.shape[0], n))
    both = sp.bmat([[None, g], [g.T, None]])
    return connected_components(both, directed=False)[1][: f.shape[0]]


def _reoriented(before: NDArray, after: NDArray, n: int) -> int:
    """Faces of ``after`` whose orientation differs from ``before`` (same faces), the
    smaller side of each component (a whole component flipped is no change)."""
    same = np.any([np.all(np.roll(before, r, axis=1) == after, axis=1) for r in range(3)],
                  axis=0)
    lab = _face_labels(after, n)
    flipped = np.bincount(lab, weights=~same)
    size = np.bincount(lab)
    return int(np.minimum(flipped, size - flipped).sum())


def repair_mesh(
    vertices: NDArray, faces: NDArray, *, weld_tolerance: float = WELD_TOLERANCE,
    min_component_faces: int = 0, min_area_ratio: float = 1e-12,
) -> tuple[NDArray[np.float64], NDArray[np.int64], RepairReport]:
    """Repair a triangle mesh given as arrays (the steps: module docstring).

    The input must be readable as a triangle mesh (shapes, finite coordinates, indices
    in range); faces repeating a vertex are accepted (and removed).

    Parameters
    ----------
    vertices : (n, 3) array_like of float
        Vertex positions.
    faces : (m, 3) array_like of int
        Triangles.
    weld_tolerance : float, default WELD_TOLERANCE
        Vertices closer than this times the mean edge length are merged (0: no welding).
    min_component_faces : int, default 0
        Drop the components with fewer faces (0: keep all).
    min_area_ratio : float, default 1e-12
        The degenerate-face tolerance of :class:`~covder.core.mesh.Mesh` (faces below
        ``min_area_ratio * h²`` are removed).

    Returns
    -------
    vertices : numpy.ndarray
        (n', 3) float64.
    faces : numpy.ndarray
        (m', 3) int64.
    report : RepairReport
        What changed, counted per kind.

    Raises
    ------
    MeshError
        Unreadable input, a pymeshlab filter failure, or no faces left.
    ValueError
        A negative or non-finite ``weld_tolerance``, or a ``min_component_faces`` that is
        not a non-negative integer.

    Examples
    --------
    An unwelded export becomes one closed surface again:

    >>> from covder import Mesh
    >>> from covder.core.repair import repair_mesh
    >>> from covder.shapes import icosphere
    >>> from covder.shapes.defects import unwelded
    >>> v, f, report = repair_mesh(*unwelded(icosphere(1)))
    >>> report.counts["welded_vertices"], Mesh(v, f)
    (198, Mesh(n_vertices=42, n_faces=80, n_edges=120, genus=0))
    >>> print(report)
    240 -> 42 vertices, 80 -> 80 faces: welded 198 coincident vertices
    """
    v, f = _readable(vertices, faces)
    _check_tolerances(weld_tolerance, min_component_faces)
    rep = RepairReport()
    rep.vertices = (v.shape[0], 0)
    rep.faces = (f.shape[0], 0)
    pml = pymeshlab_module()
    ms = _meshset(v, f)
    c = rep.counts

    def apply(name: str, **kw) -> None:
        if ms.current_mesh().face_number() == 0:
            raise MeshError(f"no faces are left after the repair ({rep})")
        try:
            getattr(ms, name)(**kw)
        except Exception as exc:  # pymeshlab raises its own PyMeshLabException
            raise MeshError(f"the repair failed in pymeshlab's {name}: {exc}") from None

    def run(name: str, kind: str, counted: str, **kw) -> None:
        m = ms.current_mesh()
        nv, nf = m.vertex_number(), m.face_number()
        apply(name, **kw)
        m = ms.current_mesh()
        c[kind] += (nv - m.vertex_number()) if counted == "v" else (
            (m.vertex_number() - nv) if counted == "+v" else (nf - m.face_number()))

    apply("meshing_remove_unreferenced_vertices")
    c["unreferenced_vertices"] += v.shape[0] - ms.current_mesh().vertex_number()
    h = _mean_edge_length(*_arrays(ms))
    if weld_tolerance > 0 and h > 0:
        nf = ms.current_mesh().face_number()
        run("meshing_merge_close_vertices", "welded_vertices", "v",
            threshold=pml.PureValue(weld_tolerance * h))
        # faces whose corners merged (needle slivers) are dropped by the filter itself
        c["zero_area_faces"] += nf - ms.current_mesh().face_number()
    run("meshing_remove_null_faces", "zero_area_faces", "f")
    ms = _without_tiny_faces(ms, c, min_area_ratio)
    run("meshing_remove_duplicate_faces", "duplicate_faces", "f")
    v, f = _arrays(ms)
    fins = _dangling_faces(f)
    if fins.size:
        c["non_manifold_edge_faces"] += int(fins.size)
        ms = _meshset(v, np.delete(f, fins, axis=0))
    run("meshing_repair_non_manifold_edges", "non_manifold_edge_faces", "f",
        method="Remove Faces")
    run("meshing_repair_non_manifold_vertices", "split_vertices", "+v", vertdispratio=0.0)
    run("meshing_remove_unreferenced_vertices", "unreferenced_vertices", "v")
    before = _arrays(ms)[1]
    apply("meshing_re_orient_faces_coherently")
    v, f = _arrays(ms)
    if f.shape == before.shape and f.size:
        c["reoriented_faces"] += _reoriented(before, f, v.shape[0])
    if min_component_faces > 0:
        n0 = ms.current_mesh().face_number()
        comps = np.bincount(_face_labels(f, v.shape[0])) if f.size else np.zeros(0, int)
        apply("meshing_remove_connected_component_by_face_number",
              mincomponentsize=int(min_component_faces), removeunref=False)
        c["small_components"] += int(np.sum(comps < min_component_faces))
        c["small_component_faces"] += n0 - ms.current_mesh().face_number()
        run("meshing_remove_unreferenced_vertices", "unreferenced_vertices", "v")
    v, f = _arrays(ms)
    rep.vertices = (rep.vertices[0], int(v.shape[0]))
    rep.faces = (rep.faces[0], int(f.shape[0]))
    if f.shape[0] == 0:
        raise MeshError(f"no faces are left after the repair ({rep})")
    return v, f, rep


def _check_tolerances(weld_tolerance: float, min_component_faces: int) -> None:
    if not (weld_tolerance >= 0 and np.isfinite(weld_tolerance)):
        raise ValueError(f"weld_tolerance must be a non-negative number; got {weld_tolerance}")
    if not (isinstance(min_component_faces, (int, np.integer)) and min_component_faces >= 0):
        raise ValueError(f"min_component_faces must be a non-negative integer; got "
                         f"{min_component_faces!r}")


def _without_tiny_faces(ms, counts: dict, min_area_ratio: float):
    """The mesh set without the faces below the Mesh's degenerate-area tolerance (counted
    as zero-area faces); ``ms`` itself when there are none."""
    v, f = _arrays(ms)
    if f.size:
        p = v[f]
        area = 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1)
        keep = area > min_area_ratio * _mean_edge_length(v, f) ** 2
        if not keep.all():
            counts["zero_area_faces"] += int(np.sum(~keep))
            return _meshset(v, f[keep])
    return ms


def _readable(vertices: NDArray, faces: NDArray) -> tuple[NDArray[np.float64], NDArray[np.int64]]:
    """float64 / int64 arrays after the array checks of a Mesh, but for faces repeating
    a vertex (a defect the repair removes); MeshError for what no repair can read."""
    from covder.core.validation import validated_arrays

    f = np.asarray(faces)
    if f.ndim == 2 and f.shape[1] == 3 and f.shape[0] and np.issubdtype(f.dtype, np.integer):
        ok = (f[:, 0] != f[:, 1]) & (f[:, 1] != f[:, 2]) & (f[:, 2] != f[:, 0])
        if ok.any() and not ok.all():
            v, _ = validated_arrays(vertices, f[ok])
            return v, np.array(f, dtype=np.int64)
    return validated_arrays(vertices, faces)
