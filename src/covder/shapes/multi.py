"""Meshes of several connected components, as raw scans often are: disjoint unions of
the test surfaces (issue 22). Every component keeps its own outward orientation."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import NDArray

from covder.core.mesh import Mesh
from covder.shapes.generated import icosphere

__all__ = ["disjoint_union", "two_spheres", "sphere_with_speck", "SPECK_CENTER"]

#: where :func:`sphere_with_speck` puts its speck (outside the unit sphere)
SPECK_CENTER = (0.0, 0.0, 1.5)


def disjoint_union(meshes: Sequence[Mesh],
                   offsets: Sequence[Sequence[float]] | None = None) -> Mesh:
    """One mesh of the given meshes, each moved by its offset (3,), vertices and faces
    in the given order; closed if all are. The pieces must not intersect (not
    checked: they share no vertex, so the result is a valid mesh whatever they do)."""
    if not meshes:
        raise ValueError("disjoint_union needs at least one mesh")
    offs = np.zeros((len(meshes), 3)) if offsets is None else np.asarray(offsets, np.float64)
    if offs.shape != (len(meshes), 3):
        raise ValueError(f"offsets must have shape ({len(meshes)}, 3); got {offs.shape}")
    verts: list[NDArray] = []
    faces: list[NDArray] = []
    start = 0
    for m, o in zip(meshes, offs, strict=True):
        verts.append(m.vertices + o)
        faces.append(m.faces + start)
        start += m.n_vertices
    return Mesh(np.vstack(verts), np.vstack(faces), closed=all(m.closed for m in meshes))


def two_spheres(level: int = 3, separation: float = 3.0) -> Mesh:
    """Two disjoint unit icospheres of ``level``, centred at the origin and at
    (separation, 0, 0): 2 · 20 · 4^level faces, two components of genus 0."""
    if not separation > 2.0:
        raise ValueError(f"two unit spheres need a separation > 2; got {separation}")
    s = icosphere(level)
    return disjoint_union([s, s], [(0.0, 0.0, 0.0), (float(separation), 0.0, 0.0)])


def sphere_with_speck(level: int = 3, radius: float = 0.05,
                      center: Sequence[float] = SPECK_CENTER) -> Mesh:
    """The unit icosphere of ``level`` and a floating speck, an icosahedron (20 faces)
    of circumradius ``radius`` at ``center`` — the debris a raw scan carries."""
    c = np.asarray(center, dtype=np.float64)
    if not (radius > 0 and np.linalg.norm(c) > 1.0 + radius):
        raise ValueError(f"the speck (radius {radius} at {tuple(c)}) must float outside the "
                         f"unit sphere")
    speck = icosphere(0)
    speck = Mesh(speck.vertices * radius, speck.faces)
    return disjoint_union([icosphere(level), speck], [(0.0, 0.0, 0.0), c])
