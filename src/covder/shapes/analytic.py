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

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from covder.core.checks import check_time
from covder.core.mesh import Mesh
from covder.shapes import analytic as an
from covder.shapes.revolution import Profile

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
    "Torus",
    "ellipsoid_principal_curvatures",
    "principal_curvatures_reference",
    "sphere_transport_reference",
    "rotation_transport_reference",
    "sphere_connection_spectrum",
]

AmbientField = Callable[[NDArray], NDArray]


@dataclass(frozen=True)
class Ellipsoid:
    """The ellipsoid Σ x_i² / a_i² = 1 (the unit sphere for axes (1, 1, 1)).

    Its maps accept any leading shape ``(..., 3)`` and complex arrays (the complex step of
    :func:`covariant_derivative_reference`).

    Parameters
    ----------
    axes : (float, float, float), default (1, 1, 1)
        The semi-axes a_i.

    Examples
    --------
    >>> import numpy as np
    >>> from covder.shapes.analytic import Ellipsoid
    >>> E = Ellipsoid((1.0, 0.85, 0.7))
    >>> E.to_surface(np.array([[2.0, 0.0, 0.0]])).tolist()
    [[1.0, 0.0, 0.0]]
    """

    axes: tuple[float, float, float] = (1.0, 1.0, 1.0)

    def normal(self, x: NDArray) -> NDArray:
        """Unit outward normal of the level set through x (complex-step safe).

        Parameters
        ----------
        x : (..., 3) numpy.ndarray
            Points (on or off the surface; real or complex).

        Returns
        -------
        numpy.ndarray
            (..., 3) ``∇F / |∇F|`` with ``F = Σ x_i² / a_i²``.

        Examples
        --------
        >>> import numpy as np
        >>> from covder.shapes.analytic import Ellipsoid
        >>> Ellipsoid((1.0, 0.85, 0.7)).normal(np.array([[0.0, 0.0, 0.7]])).tolist()
        [[0.0, 0.0, 1.0]]
        """
        g = x / np.asarray(self.axes) ** 2
        return g / np.sqrt(np.sum(g * g, axis=-1, keepdims=True))

    def to_surface(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """Radial map of points onto the surface (the point 'of' a face barycenter).

        Parameters
        ----------
        x : (..., 3) numpy.ndarray of float64
            Points other than the origin.

        Returns
        -------
        numpy.ndarray
            (..., 3) ``x / r(x)`` with ``r(x)² = Σ x_i² / a_i²``.

        Examples
        --------
        >>> import numpy as np
        >>> from covder.shapes.analytic import UNIT_SPHERE
        >>> UNIT_SPHERE.to_surface(np.array([[0.0, 3.0, 4.0]])).tolist()
        [[0.0, 0.6, 0.8]]
        """
        r = np.sqrt(np.sum((x / np.asarray(self.axes)) ** 2, axis=-1, keepdims=True))
        return x / r

    def tangent(self, a: AmbientField) -> AmbientField:
        """The field x ↦ P(x) a(x), defined (smoothly) off the surface too.

        Parameters
        ----------
        a : callable
            The ambient map ``(..., 3) -> (..., 3)`` (:data:`AmbientField`).

        Returns
        -------
        callable
            The map ``x ↦ a(x) - ⟨a(x), n(x)⟩ n(x)``.

        Examples
        --------
        >>> import numpy as np
        >>> from covder.shapes.analytic import UNIT_SPHERE, linear_gradient_field
        >>> V = UNIT_SPHERE.tangent(linear_gradient_field((0.0, 0.0, 1.0)))
        >>> V(np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])).tolist()  # zero at the pole
        [[0.0, 0.0, 0.0], [0.0, 0.0, 1.0]]
        """

        def V(x: NDArray) -> NDArray:
            n = self.normal(x)
            ax = a(x)
            return ax - np.sum(ax * n, axis=-1, keepdims=True) * n

        return V

    def project(self, x: NDArray, v: NDArray) -> NDArray:
        """Project vectors ``v`` at points ``x`` onto the tangent planes of the level sets.

        Parameters
        ----------
        x : (..., 3) numpy.ndarray
            Points.
        v : (..., 3) numpy.ndarray
            Vectors at those points.

        Returns
        -------
        numpy.ndarray
            (..., 3) ``v - ⟨v, n(x)⟩ n(x)``.

        Examples
        --------
        >>> import numpy as np
        >>> from covder.shapes.analytic import UNIT_SPHERE
        >>> UNIT_SPHERE.project(np.array([[1.0, 0.0, 0.0]]), np.array([[1.0, 1.0, 0.0]])).tolist()
        [[0.0, 1.0, 0.0]]
        """
        n = self.normal(x)
        return v - np.sum(v * n, axis=-1, keepdims=True) * n


UNIT_SPHERE = Ellipsoid()


def rotation_field(axis: tuple[float, float, float] = (1.0, 0.0, 0.0)) -> AmbientField:
    """The Killing field x ↦ x × axis of rotation about ``axis``.

    For axis e_x it is the paper's U = (0, z, -y).

    Parameters
    ----------
    axis : (float, float, float), default (1, 0, 0)
        The rotation axis (its length scales the field).

    Returns
    -------
    callable
        The ambient map ``(..., 3) -> (..., 3)``.

    Examples
    --------
    >>> import numpy as np
    >>> from covder.shapes.analytic import rotation_field
    >>> rotation_field()(np.array([[0.0, 1.0, 2.0]])).tolist()  # (0, z, -y)
    [[0.0, 2.0, -1.0]]
    """
    w = np.asarray(axis, dtype=np.float64)
    return lambda x: np.cross(x, np.broadcast_to(w, x.shape))


def linear_gradient_field(direction: tuple[float, float, float] = (0.0, 0.0, 1.0)) -> AmbientField:
    """The constant ambient field ``direction``.

    Its tangent part on a surface is the gradient of the linear function
    x ↦ ⟨direction, x⟩.

    Parameters
    ----------
    direction : (float, float, float), default (0, 0, 1)
        The constant vector.

    Returns
    -------
    callable
        The ambient map ``(..., 3) -> (..., 3)`` (complex-step safe).

    Examples
    --------
    >>> import numpy as np
    >>> from covder.shapes.analytic import linear_gradient_field
    >>> linear_gradient_field()(np.zeros((2, 3))).tolist()
    [[0.0, 0.0, 1.0], [0.0, 0.0, 1.0]]
    """
    d = np.asarray(direction, dtype=np.float64)
    return lambda x: np.broadcast_to(d, x.shape) + 0 * x


def quadratic_field(seed: int) -> AmbientField:
    """A generic quadratic ambient field ``a(x) = a0 + A1 x + (xᵀ Q_i x)_i``.

    Normally distributed coefficients (seeded; ``Q`` scaled by 1/2).

    Parameters
    ----------
    seed : int
        The seed of the coefficients.

    Returns
    -------
    callable
        The ambient map ``(..., 3) -> (..., 3)``.

    Examples
    --------
    >>> import numpy as np
    >>> from covder.shapes.analytic import quadratic_field
    >>> a = quadratic_field(0)
    >>> bool(np.allclose(a(np.ones((1, 3))), quadratic_field(0)(np.ones((1, 3)))))  # seeded
    True
    >>> a(np.zeros((4, 3))).shape
    (4, 3)
    """
    rng = np.random.default_rng(seed)
    a0 = rng.normal(size=3)
    A1 = rng.normal(size=(3, 3))
    Q = rng.normal(size=(3, 3, 3)) * 0.5

    def a(x: NDArray) -> NDArray:
        return a0 + x @ A1.T + np.einsum("...j,ijk,...k->...i", x, Q, x)

    return a


def face_points(mesh: Mesh, surface: Ellipsoid) -> NDArray[np.float64]:
    """(m, 3) the surface point of each face: its barycenter mapped onto the surface.

    Parameters
    ----------
    mesh : Mesh
        A mesh of the surface.
    surface : Ellipsoid
        The smooth surface (``to_surface`` is used).

    Returns
    -------
    numpy.ndarray
        (m, 3) float64.

    Examples
    --------
    >>> import numpy as np
    >>> from covder.shapes import icosphere
    >>> from covder.shapes.analytic import UNIT_SPHERE, face_points
    >>> x = face_points(icosphere(2), UNIT_SPHERE)
    >>> x.shape, bool(np.allclose(np.linalg.norm(x, axis=1), 1.0))
    ((320, 3), True)
    """
    return surface.to_surface(mesh.barycenters)


def sample_face_field(mesh: Mesh, surface: Ellipsoid, a: AmbientField) -> NDArray[np.float64]:
    """The face field ``P_face(P_smooth a)`` at each face's surface point: (m, 3).

    Projecting the ambient field straight onto the faces would inject O(h)
    face-to-face noise; the smooth projection first avoids it (module docstring).

    Parameters
    ----------
    mesh : Mesh
        A mesh of the surface.
    surface : Ellipsoid
        The smooth surface.
    a : callable
        The ambient map (:data:`AmbientField`).

    Returns
    -------
    numpy.ndarray
        (m, 3) float64, tangent to the faces.

    Examples
    --------
    >>> import numpy as np
    >>> from covder.shapes import icosphere
    >>> from covder.shapes.analytic import UNIT_SPHERE, rotation_field, sample_face_field
    >>> mesh = icosphere(2)
    >>> U = sample_face_field(mesh, UNIT_SPHERE, rotation_field((0.0, 0.0, 1.0)))
    >>> U.shape, bool(np.allclose(np.einsum("ij,ij->i", U, mesh.face_normals), 0.0))
    ((320, 3), True)
    """
    x = face_points(mesh, surface)
    return mesh.project_to_faces(surface.project(x, np.real(a(x))))


def covariant_derivative_reference(
    mesh: Mesh, surface: Ellipsoid, a_U: AmbientField, a_V: AmbientField,
    *, project_to_faces: bool = True,
) -> NDArray[np.float64]:
    """Exact ∇_U V of the tangent fields ``P a_U`` and ``P a_V`` at each face's surface point.

    Eq. 2, ``∇_U V = P (J_V U)``, by a complex step on the smooth extension of V
    (exact to round-off for these analytic fields); projected onto the faces (the
    discrete result's space) unless told otherwise. (m, 3), units ``|U| |V|`` / length.

    Parameters
    ----------
    mesh : Mesh
        A mesh of the surface.
    surface : Ellipsoid
        The smooth surface.
    a_U, a_V : callable
        The ambient maps of U and V (complex-step safe).
    project_to_faces : bool, default True
        Project the result onto the faces (else: onto the smooth tangent planes).

    Returns
    -------
    numpy.ndarray
        (m, 3) float64.

    Examples
    --------
    For the rotation about z on the unit sphere, ∇_U U = P(-(x, y, 0)):

    >>> import numpy as np
    >>> from covder.shapes import icosphere
    >>> from covder.shapes.analytic import (UNIT_SPHERE, covariant_derivative_reference,
    ...                                     face_points, rotation_field)
    >>> mesh = icosphere(2)
    >>> U = rotation_field((0.0, 0.0, 1.0))
    >>> R = covariant_derivative_reference(mesh, UNIT_SPHERE, U, U)
    >>> x = face_points(mesh, UNIT_SPHERE)
    >>> a = -x * [1.0, 1.0, 0.0]
    >>> bool(np.allclose(R, mesh.project_to_faces(a - np.sum(a * x, axis=1, keepdims=True) * x)))
    True
    """
    x = face_points(mesh, surface)
    U = np.real(surface.tangent(a_U)(x))
    V = surface.tangent(a_V)
    h = 1e-20
    JU = np.imag(V(x + 1j * h * U)) / h
    out = surface.project(x, JU)
    return mesh.project_to_faces(out) if project_to_faces else out


# --------------------------------------------------------------------------- curvature
def _frame_eigen(S: NDArray[np.float64], n: NDArray[np.float64]):
    """Principal curvatures k1 >= k2 and unit directions (d1, d2 = n × d1) of the
    (p, 3, 3) symmetric tangent tensors S (normal n (p, 3) in their kernel)."""
    w, Q = np.linalg.eigh(S + n[:, :, None] * n[:, None, :] * 1e6)  # normal out of the way
    # columns 0, 1: tangent eigenvectors (ascending), column 2: the shifted normal
    k2, k1 = w[:, 0], w[:, 1]
    d1 = Q[:, :, 1]
    big = d1[np.arange(len(d1)), np.argmax(np.abs(d1), axis=1)]
    d1 = d1 * np.where(big < 0, -1.0, 1.0)[:, None]  # deterministic sign
    return k1, k2, d1, np.cross(n, d1)


def ellipsoid_principal_curvatures(
    surface: Ellipsoid, x: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Exact principal curvatures and directions of ``surface`` at the points x.

    The points must be on the surface (use :meth:`Ellipsoid.to_surface` first). The
    level set F(x) = Σ x_i²/a_i² = 1 has the outward normal ``n = ∇F / |∇F|`` and the
    shape operator ``S = dn = P ∇²F P / |∇F| = P diag(1/a_i²) P / |x/a²|`` on the tangent
    plane (P = I - n nᵀ): positive curvatures for the outward normal (1, 1 on the unit
    sphere). At the four umbilics (k1 = k2) the directions are arbitrary.

    Parameters
    ----------
    surface : Ellipsoid
        The ellipsoid.
    x : (p, 3) numpy.ndarray of float64
        Points on it.

    Returns
    -------
    k1, k2 : numpy.ndarray
        (p,) float64, k1 >= k2, in 1 / length.
    d1, d2 : numpy.ndarray
        (p, 3) float64 unit tangent principal directions, ``d2 = n × d1``.

    Examples
    --------
    At the tip of the prolate spheroid with axes (2, 1, 1) both curvatures are a / b² = 2:

    >>> import numpy as np
    >>> from covder.shapes.analytic import Ellipsoid, ellipsoid_principal_curvatures
    >>> k1, k2, d1, d2 = ellipsoid_principal_curvatures(Ellipsoid((2.0, 1.0, 1.0)),
    ...                                                 np.array([[2.0, 0.0, 0.0]]))
    >>> round(float(k1[0]), 12), round(float(k2[0]), 12)
    (2.0, 2.0)
    """
    x = np.asarray(x, dtype=np.float64)
    a2 = np.asarray(surface.axes, dtype=np.float64) ** 2
    g = x / a2
    ng = np.linalg.norm(g, axis=1)
    n = g / ng[:, None]
    P = np.eye(3)[None] - n[:, :, None] * n[:, None, :]
    S = np.einsum("pij,j,pjk->pik", P, 1.0 / a2, P) / ng[:, None, None]
    return _frame_eigen(S, n)


@dataclass(frozen=True)
class Torus:
    """The torus of revolution about z with major radius R and minor radius r.

    ``((R + r cos v) cos u, (R + r cos v) sin u, r sin v)``, as
    :func:`covder.shapes.torus` samples it.

    Parameters
    ----------
    R : float, default 1.0
        Major radius (of the core circle).
    r : float, default 0.4
        Minor radius (of the tube).

    Examples
    --------
    >>> import numpy as np
    >>> from covder.shapes.analytic import Torus
    >>> Torus().to_surface(np.array([[2.0, 0.0, 0.0]])).tolist()
    [[1.4, 0.0, 0.0]]
    """

    R: float = 1.0
    r: float = 0.4

    def to_surface(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """Closest point on the torus (points off the z-axis and off the core circle).

        Parameters
        ----------
        x : (p, 3) numpy.ndarray of float64
            Points.

        Returns
        -------
        numpy.ndarray
            (p, 3) float64 points on the torus.

        Examples
        --------
        >>> import numpy as np
        >>> from covder.shapes.analytic import Torus
        >>> np.round(Torus().to_surface(np.array([[0.0, 1.0, 1.0]])), 4).tolist()
        [[0.0, 1.0, 0.4]]
        """
        x = np.asarray(x, dtype=np.float64)
        rho = np.hypot(x[:, 0], x[:, 1])
        radial = np.stack([x[:, 0] / rho, x[:, 1] / rho, np.zeros_like(rho)], axis=1)
        d = x - self.R * radial  # from the core circle
        return self.R * radial + self.r * d / np.linalg.norm(d, axis=1, keepdims=True)

    def normal(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """Unit outward normal at the surface points x (p, 3).

        Parameters
        ----------
        x : (p, 3) numpy.ndarray of float64
            Points on the torus.

        Returns
        -------
        numpy.ndarray
            (p, 3) float64, ``(x - R ρ̂) / r`` with ρ̂ the unit radial direction.

        Examples
        --------
        >>> import numpy as np
        >>> from covder.shapes.analytic import Torus
        >>> np.round(Torus().normal(np.array([[1.4, 0.0, 0.0], [0.6, 0.0, 0.0]])), 12).tolist()
        [[1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]]
        """
        rho = np.hypot(x[:, 0], x[:, 1])
        radial = np.stack([x[:, 0] / rho, x[:, 1] / rho, np.zeros_like(rho)], axis=1)
        return (x - self.R * radial) / self.r

    def principal_curvatures(
        self, x: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """``(k1, k2, d1, d2)`` at surface points x (p, 3), outward normal.

        k1 = 1 / r along the meridian, k2 = cos v / (R + r cos v) along the parallel
        (k1 > k2 everywhere, no umbilics); ``d2 = n × d1``.

        Parameters
        ----------
        x : (p, 3) numpy.ndarray of float64
            Points on the torus.

        Returns
        -------
        k1, k2 : numpy.ndarray
            (p,) float64, 1 / length.
        d1, d2 : numpy.ndarray
            (p, 3) float64 unit principal directions (meridian, parallel).

        Examples
        --------
        >>> import numpy as np
        >>> from covder.shapes.analytic import Torus
        >>> x = np.array([[1.4, 0.0, 0.0], [0.6, 0.0, 0.0]])
        >>> k1, k2, d1, d2 = Torus().principal_curvatures(x)
        >>> np.round(k1, 4).tolist(), np.round(k2, 4).tolist()  # outer and inner equator
        ([2.5, 2.5], [0.7143, -1.6667])
        """
        x = np.asarray(x, dtype=np.float64)
        n = self.normal(x)
        rho = np.hypot(x[:, 0], x[:, 1])
        cos_v = (rho - self.R) / self.r
        k1 = np.full(len(x), 1.0 / self.r)
        k2 = cos_v / (self.R + self.r * cos_v)
        parallel = np.stack([-x[:, 1] / rho, x[:, 0] / rho, np.zeros_like(rho)], axis=1)
        d1 = np.cross(parallel, n)  # meridian direction, unit (parallel ⟂ n)
        return k1, k2, d1, np.cross(n, d1)


def principal_curvatures_reference(
    surface: Ellipsoid | Torus, x: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Exact ``(k1, k2, d1, d2)`` of an :class:`Ellipsoid` or a :class:`Torus` at the points ``x``.

    The points are mapped onto the surface first (``to_surface``); see
    :func:`ellipsoid_principal_curvatures` and :meth:`Torus.principal_curvatures`.

    Parameters
    ----------
    surface : Ellipsoid or Torus
        The smooth surface (the unit sphere included).
    x : (p, 3) numpy.ndarray of float64
        Points near the surface (e.g. face barycenters).

    Returns
    -------
    k1, k2 : numpy.ndarray
        (p,) float64, k1 >= k2, in 1 / length.
    d1, d2 : numpy.ndarray
        (p, 3) float64 unit principal directions.

    Raises
    ------
    ValueError
        If ``surface`` is neither an Ellipsoid nor a Torus.

    Examples
    --------
    >>> import numpy as np
    >>> from covder.shapes import icosphere
    >>> from covder.shapes.analytic import UNIT_SPHERE, principal_curvatures_reference
    >>> k1, k2, d1, d2 = principal_curvatures_reference(UNIT_SPHERE, icosphere(1).barycenters)
    >>> bool(np.allclose(k1, 1.0) and np.allclose(k2, 1.0))
    True
    """
    if isinstance(surface, Torus):
        return surface.principal_curvatures(surface.to_surface(np.asarray(x, dtype=np.float64)))
    if isinstance(surface, Ellipsoid):
        return ellipsoid_principal_curvatures(
            surface, surface.to_surface(np.asarray(x, dtype=np.float64)))
    raise ValueError(f"surface must be an Ellipsoid or a Torus; got {type(surface).__name__}")


def around_field(mesh: Mesh) -> NDArray[np.float64]:
    """The constant-norm field going around the z axis: ``e_φ = (-y, x, 0) / r`` at
    each face barycenter, projected onto the face and normalised to unit length.
    (m, 3). Faces touching the axis (r = 0 at the barycenter) raise."""
    b = mesh.barycenters
    e = np.stack([-b[:, 1], b[:, 0], np.zeros(len(b))], axis=1)
    P = mesh.project_to_faces(e)
    n = np.linalg.norm(P, axis=1, keepdims=True)
    if np.any(n <= 1e-12):
        raise ValueError(f"faces {np.flatnonzero(n.ravel() <= 1e-12)[:5].tolist()} sit on "
                         "the axis: e_φ is undefined there")
    return P / n


def revolution_reference(mesh: Mesh, profile: Profile
                         ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Exact ∇_U U for U = e_φ at each face (module docstring), evaluated at the
    surface point of the barycenter's height: ``(vectors (m, 3) projected on the
    faces, norms (m,) = |r'| / (r sqrt(1 + r'²)))``."""
    b = mesh.barycenters
    z = np.clip(b[:, 2], profile.z0, profile.z1)
    r, d = profile.r(z), profile.dr(z)
    rho = np.hypot(b[:, 0], b[:, 1])
    er = np.stack([b[:, 0] / rho, b[:, 1] / rho, np.zeros(len(b))], axis=1)
    s = np.sqrt(1 + d * d)
    T = (d[:, None] * er + np.array([0.0, 0.0, 1.0])) / s[:, None]
    k = np.abs(d) / (r * s)
    return mesh.project_to_faces((-d / (r * s))[:, None] * T), k


# --------------------------------------------------------------------------- reference
def check_unit_sphere(mesh: Mesh, tol: float = 1e-6) -> None:
    r = np.linalg.norm(mesh.vertices, axis=1)
    if np.max(np.abs(r - 1.0)) > tol:
        raise ValueError(
            f"the sphere reference needs a unit sphere: vertex {int(np.argmax(np.abs(r - 1)))} "
            f"has radius {r[np.argmax(np.abs(r - 1))]:.6g}"
        )


def sphere_transport_reference(
    mesh: Mesh, t: float = 2 * np.pi, axis: Sequence[float] = (1.0, 0.0, 0.0),
    *, sign: float = 1.0,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Exact ``Γ_{U,t}(U)`` for the rotation field ``U = x × w`` on the unit sphere.

    ``Γ_{U,t}(U)(p) = Rot_{p}(-t ⟨p, w⟩) U(p)``: U turned about the outward normal p by
    ``-t cos θ``. ``sign=-1`` gives the wrong-sign answer (turn by ``+t cos θ``), for
    tests that must tell the two apart. Both fields are sampled as
    ``P_face(P_smooth ·)`` at the faces' surface points.

    Parameters
    ----------
    mesh : Mesh
        A mesh of the unit sphere (vertices on it to 1e-6; checked).
    t : float, default 2π
        The transport time.
    axis : (float, float, float), default (1, 0, 0)
        The rotation axis w (normalised).
    sign : float, default 1.0
        -1 for the wrong-sign answer.

    Returns
    -------
    U, exact : numpy.ndarray
        Each (m, 3) float64, tangent to the faces.

    Raises
    ------
    ValueError
        If the mesh is not a unit sphere or ``t`` is not a finite number.

    Examples
    --------
    >>> import numpy as np
    >>> from covder.shapes import icosphere
    >>> from covder.shapes.analytic import sphere_transport_reference
    >>> mesh = icosphere(2)
    >>> U, exact = sphere_transport_reference(mesh, t=0.0)
    >>> bool(np.allclose(U, exact))  # no time, no turn
    True
    >>> _, wrong = sphere_transport_reference(mesh, sign=-1.0)
    >>> bool(np.allclose(sphere_transport_reference(mesh)[1], wrong))
    False
    """
    check_unit_sphere(mesh)
    w = np.asarray(axis, dtype=np.float64)
    w = w / np.linalg.norm(w)
    x = an.face_points(mesh, an.UNIT_SPHERE)
    Ux = np.cross(x, w)
    ang = -sign * check_time(t) * (x @ w)
    exact = np.cos(ang)[:, None] * Ux + np.sin(ang)[:, None] * np.cross(x, Ux)
    return mesh.project_to_faces(Ux), mesh.project_to_faces(exact)


def rotation_transport_reference(
    mesh: Mesh, field: Callable[[NDArray], NDArray], t: float = 2 * np.pi,
    axis: Sequence[float] = (1.0, 0.0, 0.0),
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """Exact ``Γ_{U,t}(V)`` on the unit sphere for ``U = x × w`` and any tangent field ``V = P a``.

    The flow is the rotation ``R_t`` by -t about w; V at ``R_t p`` pulled back by
    ``R_tᵀ`` is turned by ``-t ⟨p, w⟩`` about p (the difference between the rotation's
    differential and parallel transport along the circle, as in
    :func:`covder.analytic.sphere_transport_reference`, to which this reduces for
    V = U). Sampled as ``P_face(P_smooth ·)`` at the face points.

    Parameters
    ----------
    mesh : Mesh
        A mesh of the unit sphere (checked).
    field : callable
        The ambient map a of V.
    t : float, default 2π
        The transport time.
    axis : (float, float, float), default (1, 0, 0)
        The rotation axis w (normalised).

    Returns
    -------
    U, V, exact : numpy.ndarray
        Each (m, 3) float64, tangent to the faces.

    Raises
    ------
    ValueError
        If the mesh is not a unit sphere or ``t`` is not a finite number.

    Examples
    --------
    >>> import numpy as np
    >>> from covder.shapes import icosphere
    >>> from covder.shapes.analytic import (rotation_field, rotation_transport_reference,
    ...                                     sphere_transport_reference)
    >>> mesh = icosphere(2)
    >>> U, V, exact = rotation_transport_reference(mesh, rotation_field((1.0, 0.0, 0.0)))
    >>> bool(np.allclose(exact, sphere_transport_reference(mesh)[1]))  # V = U
    True
    """

    check_unit_sphere(mesh)
    t = check_time(t)
    w = np.asarray(axis, dtype=np.float64)
    w = w / np.linalg.norm(w)
    x = an.face_points(mesh, an.UNIT_SPHERE)
    K = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])
    R = np.eye(3) + np.sin(-t) * K + (1 - np.cos(-t)) * (K @ K)  # rotation by -t about w
    y = x @ R.T
    Vy = an.UNIT_SPHERE.project(y, np.real(field(y)))
    pulled = Vy @ R  # R_tᵀ V(R_t p), row-wise
    ang = -t * (x @ w)
    exact = np.cos(ang)[:, None] * pulled + np.sin(ang)[:, None] * np.cross(x, pulled)
    V = an.UNIT_SPHERE.project(x, np.real(field(x)))
    return (mesh.project_to_faces(np.cross(x, w)), mesh.project_to_faces(V),
            mesh.project_to_faces(exact))


def sphere_connection_spectrum(count: int) -> NDArray[np.float64]:
    """The ``count`` smallest eigenvalues of ∇*∇ on the unit sphere.

    ℓ(ℓ + 1) - 1 with multiplicity 2(2ℓ + 1) for ℓ = 1, 2, ...: 1 (6 times), 5 (10),
    11 (14), ...

    Parameters
    ----------
    count : int
        How many eigenvalues.

    Returns
    -------
    numpy.ndarray
        (count,) float64, non-decreasing.

    Examples
    --------
    >>> from covder.shapes.analytic import sphere_connection_spectrum
    >>> sphere_connection_spectrum(8).tolist()
    [1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 5.0, 5.0]
    """
    out: list[float] = []
    ell = 1
    while len(out) < count:
        out += [ell * (ell + 1) - 1.0] * (2 * (2 * ell + 1))
        ell += 1
    return np.array(out[:count])
