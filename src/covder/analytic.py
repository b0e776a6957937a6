"""Analytic references on smooth implicit surfaces (unit sphere, ellipsoids).

A tangent field is given by an ambient map ``a: R³ -> R³`` and made tangent by the
smooth surface's projection ``P(x) = I - n(x) n(x)ᵀ``. Sampled on a mesh it is
``P_face(P_smooth a)`` at the surface point of each face: projecting the ambient
field straight onto faces would inject O(h) face-to-face noise, which a derivative
turns into O(1) error.

The exact covariant derivative uses any smooth extension of V off the surface
(eq. 2): ``∇_U V(p) = P(p) (J_V(p) U(p))``, with ``J_V U`` evaluated by a complex
step, which is exact to round-off for the analytic fields here (every map must
therefore accept complex arrays).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from .mesh import Mesh

__all__ = [
    "Ellipsoid",
    "UNIT_SPHERE",
    "AmbientField",
    "rotation_field",
    "linear_gradient_field",
    "quadratic_field",
    "sample_face_field",
    "covariant_derivative_reference",
    "face_points",
]

AmbientField = Callable[[NDArray], NDArray]


@dataclass(frozen=True)
class Ellipsoid:
    """The ellipsoid Σ x_i² / a_i² = 1 (the unit sphere for axes (1, 1, 1))."""

    axes: tuple[float, float, float] = (1.0, 1.0, 1.0)

    def normal(self, x: NDArray) -> NDArray:
        """Unit outward normal of the level set through x (complex-step safe)."""
        g = x / np.asarray(self.axes) ** 2
        return g / np.sqrt(np.sum(g * g, axis=-1, keepdims=True))

    def to_surface(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """Radial map of points onto the surface (the point 'of' a face barycenter)."""
        r = np.sqrt(np.sum((x / np.asarray(self.axes)) ** 2, axis=-1, keepdims=True))
        return x / r

    def tangent(self, a: AmbientField) -> AmbientField:
        """The field x ↦ P(x) a(x), defined (smoothly) off the surface too."""

        def V(x: NDArray) -> NDArray:
            n = self.normal(x)
            ax = a(x)
            return ax - np.sum(ax * n, axis=-1, keepdims=True) * n

        return V

    def project(self, x: NDArray, v: NDArray) -> NDArray:
        n = self.normal(x)
        return v - np.sum(v * n, axis=-1, keepdims=True) * n


UNIT_SPHERE = Ellipsoid()


def rotation_field(axis: tuple[float, float, float] = (1.0, 0.0, 0.0)) -> AmbientField:
    """The Killing field x ↦ x × axis of rotation about ``axis``; for axis e_x it is
    the paper's U = (0, z, -y)."""
    w = np.asarray(axis, dtype=np.float64)
    return lambda x: np.cross(x, np.broadcast_to(w, x.shape))


def linear_gradient_field(direction: tuple[float, float, float] = (0.0, 0.0, 1.0)) -> AmbientField:
    """The constant ambient field ``direction``; its tangent part on a surface is the
    gradient of the linear function x ↦ ⟨direction, x⟩."""
    d = np.asarray(direction, dtype=np.float64)
    return lambda x: np.broadcast_to(d, x.shape) + 0 * x


def quadratic_field(seed: int) -> AmbientField:
    """A generic quadratic ambient field ``a(x) = a0 + A1 x + (xᵀ Q_i x)_i`` with
    normally distributed coefficients (seeded)."""
    rng = np.random.default_rng(seed)
    a0 = rng.normal(size=3)
    A1 = rng.normal(size=(3, 3))
    Q = rng.normal(size=(3, 3, 3)) * 0.5

    def a(x: NDArray) -> NDArray:
        return a0 + x @ A1.T + np.einsum("...j,ijk,...k->...i", x, Q, x)

    return a


def face_points(mesh: Mesh, surface: Ellipsoid) -> NDArray[np.float64]:
    """(m, 3) the surface point of each face: its barycenter mapped onto the surface."""
    return surface.to_surface(mesh.barycenters)


def sample_face_field(mesh: Mesh, surface: Ellipsoid, a: AmbientField) -> NDArray[np.float64]:
    """The face field ``P_face(P_smooth a)`` at each face's surface point: (m, 3)."""
    x = face_points(mesh, surface)
    return mesh.project_to_faces(surface.project(x, np.real(a(x))))


def covariant_derivative_reference(
    mesh: Mesh, surface: Ellipsoid, a_U: AmbientField, a_V: AmbientField,
    *, project_to_faces: bool = True,
) -> NDArray[np.float64]:
    """Exact ∇_U V of the tangent fields ``P a_U`` and ``P a_V`` at each face's
    surface point (eq. 2), by a complex step on the smooth extension of V; projected
    onto the faces (the discrete result's space) unless told otherwise. (m, 3)."""
    x = face_points(mesh, surface)
    U = np.real(surface.tangent(a_U)(x))
    V = surface.tangent(a_V)
    h = 1e-20
    JU = np.imag(V(x + 1j * h * U)) / h
    out = surface.project(x, JU)
    return mesh.project_to_faces(out) if project_to_faces else out
