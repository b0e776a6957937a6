"""Surfaces of revolution: a radius profile r(z) swept around the z axis (Figure 2's vase)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from covder.core.mesh import Mesh


@dataclass(frozen=True)
class Profile:
    """A radius profile ``r(z)`` on ``[z0, z1]`` with ``r(z0) = r(z1) = 0``, and its derivative.

    Both ``r`` and ``dr`` are vectorised over z.

    Parameters
    ----------
    r : callable
        ``r(z)``, the radius at height z.
    dr : callable
        ``r'(z)``.
    z0, z1 : float
        The poles (where r vanishes).

    Examples
    --------
    The unit sphere's profile:

    >>> import numpy as np
    >>> from covder.shapes import Profile
    >>> sphere = Profile(lambda z: np.sqrt(np.clip(1 - z * z, 0, None)),
    ...                  lambda z: -z / np.sqrt(np.clip(1 - z * z, 1e-300, None)), -1.0, 1.0)
    >>> float(sphere.r(np.array(0.6)))
    0.8
    """

    r: Callable[[NDArray], NDArray]
    dr: Callable[[NDArray], NDArray]
    z0: float
    z1: float

    def geodesic_heights(self, samples: int = 4001) -> NDArray[np.float64]:
        """Heights z of the interior critical points of r (the geodesic parallels).

        By sign changes of r' on a fine grid refined with bisection (exact zeros on the
        grid are kept).

        Parameters
        ----------
        samples : int, default 4001
            Grid points on ``[z0, z1]``.

        Returns
        -------
        numpy.ndarray
            The heights, increasing.

        Examples
        --------
        >>> import numpy as np
        >>> from covder.shapes import wavy_profile
        >>> np.round(wavy_profile().geodesic_heights(), 3).tolist()
        [-0.916, -0.52, 0.0, 0.52, 0.916]
        """
        z = np.linspace(self.z0, self.z1, samples)[1:-1]
        sg = np.sign(self.dr(z))
        out = list(z[sg == 0])  # exact zeros on the grid (e.g. z = 0 by symmetry)
        for i in np.flatnonzero(sg[:-1] * sg[1:] < 0):
            a, b = z[i], z[i + 1]
            sa = sg[i]
            for _ in range(60):
                c = 0.5 * (a + b)
                if np.sign(self.dr(np.array([c]))[0]) == sa:
                    a = c
                else:
                    b = c
            out.append(0.5 * (a + b))
        out.sort()
        return np.array(out)


def wavy_profile(height: float = 1.5, radius: float = 0.75, amplitude: float = 0.25,
                 waves: float = 3.0) -> Profile:
    """A closed, smooth vase profile with alternating bulges and necks.

    ``r(z) = radius · sqrt(1 - u²) · (1 + amplitude · cos(waves π u))``, ``u = z /
    height``, on ``[-height, height]`` (sphere-like caps). The defaults give five
    geodesic parallels: bulges at z = 0 and ±0.916, necks at ±0.520.

    Parameters
    ----------
    height : float, default 1.5
        Half the height (> 0).
    radius : float, default 0.75
        The radius at z = 0 without waves (> 0).
    amplitude : float, default 0.25
        The waves' relative amplitude, in [0, 1).
    waves : float, default 3.0
        The number of half-waves over the height.

    Returns
    -------
    Profile
        On ``[-height, height]``.

    Raises
    ------
    ValueError
        On a non-positive height or radius, or an amplitude outside [0, 1).

    Examples
    --------
    >>> import numpy as np
    >>> from covder.shapes import wavy_profile
    >>> p = wavy_profile()
    >>> p.z0, p.z1, float(p.r(np.array(0.0)))
    (-1.5, 1.5, 0.9375)
    """
    if not (0 <= amplitude < 1) or height <= 0 or radius <= 0:
        raise ValueError("need height > 0, radius > 0 and 0 <= amplitude < 1")

    def r(z):
        u = np.asarray(z) / height
        return radius * np.sqrt(np.clip(1 - u * u, 0, None)) * (1 + amplitude *
                                                               np.cos(waves * np.pi * u))

    def dr(z):
        u = np.asarray(z) / height
        s = np.sqrt(np.clip(1 - u * u, 1e-300, None))
        w = 1 + amplitude * np.cos(waves * np.pi * u)
        dw = -amplitude * waves * np.pi * np.sin(waves * np.pi * u)
        return radius * (-u / s * w + s * dw) / height

    return Profile(r, dr, -height, height)


def _zip_rings(a: NDArray[np.int64], ta: NDArray, b: NDArray[np.int64], tb: NDArray
               ) -> list[tuple[int, int, int]]:
    """Triangulate the band between two closed rings of vertices ``a`` (angles
    ``ta``, increasing in [0, 2π)) and ``b`` (angles ``tb``), ring a below ring b:
    march around by angle, always advancing the ring whose next vertex comes first.
    Counter-clockwise seen from outside for a band whose ring a is lower."""
    na, nb = len(a), len(b)
    j0 = int(np.argmin(np.abs(np.angle(np.exp(1j * (tb - ta[0]))))))
    ua = np.concatenate([ta, [ta[0] + 2 * np.pi]])
    ub = np.unwrap(np.concatenate([tb[j0:], tb[:j0]]))
    ub = ub - 2 * np.pi * np.round((ub[0] - ta[0]) / (2 * np.pi))
    ub = np.concatenate([ub, [ub[0] + 2 * np.pi]])
    bb = np.concatenate([b[j0:], b[:j0]])
    tris, i, j = [], 0, 0
    while i < na or j < nb:
        if j >= nb or (i < na and ua[i + 1] <= ub[j + 1]):
            tris.append((a[i % na], a[(i + 1) % na], bb[j % nb]))
            i += 1
        else:
            tris.append((a[i % na], bb[(j + 1) % nb], bb[j % nb]))
            j += 1
    return tris


def surface_of_revolution(profile: Profile, n_theta: int, n_z: int) -> Mesh:
    """A closed triangle mesh of the surface of revolution of ``profile`` about z.

    ``n_z - 1`` interior rings at equal arc length of the meridian, plus one vertex
    at each pole; ring i has about ``n_theta · r_i / max r`` vertices (at least 6)
    so that triangles stay near equilateral, consecutive rings offset by half a
    step, and the bands between rings triangulated by angle order; fans close the
    poles. Validated (closed, manifold, oriented outward) by :class:`Mesh`.

    Parameters
    ----------
    profile : Profile
        The radius profile (vanishing at its ends, positive in between).
    n_theta : int
        Vertices on the widest ring (≥ 6).
    n_z : int
        Intervals along the meridian (≥ 3).

    Returns
    -------
    Mesh
        Closed, genus 0.

    Raises
    ------
    ValueError
        On too few vertices or rings, or a profile that does not vanish at its ends.

    Examples
    --------
    >>> import numpy as np
    >>> from covder.shapes import Profile, surface_of_revolution
    >>> sphere = Profile(lambda z: np.sqrt(np.clip(1 - z * z, 0, None)),
    ...                  lambda z: -z / np.sqrt(np.clip(1 - z * z, 1e-300, None)), -1.0, 1.0)
    >>> mesh = surface_of_revolution(sphere, 24, 12)
    >>> mesh.genus, round(mesh.total_area, 3)  # 4π = 12.566
    (0, 12.356)
    """
    n_theta, n_z = int(n_theta), int(n_z)
    if n_theta < 6 or n_z < 3:
        raise ValueError(f"need n_theta >= 6 and n_z >= 3; got {n_theta}, {n_z}")
    zz = np.linspace(profile.z0, profile.z1, 20001)
    rr = profile.r(zz)
    if abs(rr[0]) > 1e-9 or abs(rr[-1]) > 1e-9 or np.any(rr[1:-1] <= 0):
        raise ValueError("profile must vanish at z0 and z1 and be positive in between")
    arc = np.concatenate([[0], np.cumsum(np.hypot(np.diff(zz), np.diff(rr)))])
    z_ring = np.interp(np.linspace(0, arc[-1], n_z + 1)[1:-1], arc, zz)
    r_ring = profile.r(z_ring)
    counts = np.maximum(6, np.round(n_theta * r_ring / r_ring.max()).astype(int))
    verts = [np.array([[0.0, 0.0, profile.z0]])]
    rings, angles, start = [], [], 1
    for i, (z, r, c) in enumerate(zip(z_ring, r_ring, counts, strict=True)):
        t = (2 * np.pi * (np.arange(c) + 0.5 * (i % 2)) / c) % (2 * np.pi)
        order = np.argsort(t)
        t = t[order]
        verts.append(np.stack([r * np.cos(t), r * np.sin(t), np.full(c, z)], axis=1))
        rings.append(np.arange(start, start + c))
        angles.append(t)
        start += c
    verts.append(np.array([[0.0, 0.0, profile.z1]]))
    top = start
    faces = []
    a = rings[0]
    faces += [(0, a[(k + 1) % len(a)], a[k]) for k in range(len(a))]
    for i in range(len(rings) - 1):
        faces += _zip_rings(rings[i], angles[i], rings[i + 1], angles[i + 1])
    a = rings[-1]
    faces += [(top, a[k], a[(k + 1) % len(a)]) for k in range(len(a))]
    return Mesh(np.concatenate(verts), np.array(faces, dtype=np.int64))


def wavy_vase(level: int) -> Mesh:
    """The Figure 2 vase: :func:`surface_of_revolution` of :func:`wavy_profile`.

    ``3 * 2**level`` vertices around the widest ring and ``2**(level + 1)`` rings
    (level 5: 96 x 64, 7,300 faces; about four times the faces per level).

    Parameters
    ----------
    level : int
        Resolution level, 1 to 7.

    Returns
    -------
    Mesh
        Closed, genus 0.

    Raises
    ------
    ValueError
        If ``level`` is outside 1..7.

    Examples
    --------
    >>> from covder.shapes import wavy_vase
    >>> wavy_vase(2)
    Mesh(n_vertices=60, n_faces=116, n_edges=174, genus=0)
    """
    if not (1 <= int(level) <= 7):
        raise ValueError(f"wavy_vase level must be in 1..7; got {level}")
    return surface_of_revolution(wavy_profile(), 3 * 2 ** int(level), 2 ** (int(level) + 1))
