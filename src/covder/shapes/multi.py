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
    """One mesh of the given meshes, each moved by its offset, vertices and faces in order.

    Closed if all are. The pieces must not intersect (not checked: they share no vertex,
    so the result is a valid mesh whatever they do).

    Parameters
    ----------
    meshes : sequence of Mesh
        At least one mesh.
    offsets : (k, 3) array_like of float, optional
        A translation per mesh (default: none).

    Returns
    -------
    Mesh
        One component per piece (ranked by face count, :attr:`Mesh.components`).

    Raises
    ------
    ValueError
        No meshes, or offsets of the wrong shape.

    Examples
    --------
    >>> from covder.shapes import disjoint_union, icosphere, torus
    >>> both = disjoint_union([icosphere(1), torus(0)], [(0, 0, 0), (4, 0, 0)])
    >>> both.n_components, both.genus, both.n_faces
    (2, 1, 336)
    """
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
    """Two disjoint unit icospheres of ``level``, at the origin and at (separation, 0, 0).

    2 · 20 · 4^level faces, two components of genus 0.

    Parameters
    ----------
    level : int, default 3
        Icosphere level.
    separation : float, default 3.0
        Distance between the centres (> 2).

    Returns
    -------
    Mesh
        Closed, two components.

    Raises
    ------
    ValueError
        If ``separation`` is not above 2 (the spheres would touch).

    Examples
    --------
    >>> from covder.shapes import two_spheres
    >>> two_spheres(1)
    Mesh(n_vertices=84, n_faces=160, n_edges=240, genus=0, components=2)
    """
    if not separation > 2.0:
        raise ValueError(f"two unit spheres need a separation > 2; got {separation}")
    s = icosphere(level)
    return disjoint_union([s, s], [(0.0, 0.0, 0.0), (float(separation), 0.0, 0.0)])


def sphere_with_speck(level: int = 3, radius: float = 0.05,
                      center: Sequence[float] = SPECK_CENTER) -> Mesh:
    """The unit icosphere of ``level`` and a floating speck — the debris a raw scan carries.

    The speck is an icosahedron (20 faces) of circumradius ``radius`` at ``center``.

    Parameters
    ----------
    level : int, default 3
        Icosphere level.
    radius : float, default 0.05
        The speck's circumradius.
    center : (float, float, float), default SPECK_CENTER
        The speck's centre, outside the unit sphere.

    Returns
    -------
    Mesh
        Closed, two components (the sphere first).

    Raises
    ------
    ValueError
        If the speck does not float outside the unit sphere.

    Examples
    --------
    >>> from covder.shapes import sphere_with_speck
    >>> mesh = sphere_with_speck(1)
    >>> [c.n_faces for c in mesh.components]
    [80, 20]
    """
    c = np.asarray(center, dtype=np.float64)
    if not (radius > 0 and np.linalg.norm(c) > 1.0 + radius):
        raise ValueError(f"the speck (radius {radius} at {tuple(c)}) must float outside the "
                         f"unit sphere")
    speck = icosphere(0)
    speck = Mesh(speck.vertices * radius, speck.faces)
    return disjoint_union([icosphere(level), speck], [(0.0, 0.0, 0.0), c])
