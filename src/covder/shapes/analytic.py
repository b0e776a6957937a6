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
    """Exact principal curvatures and directions of ``surface`` at the points x (p, 3)
    (on the surface; use :meth:`Ellipsoid.to_surface` first).

    The level set F(x) = Σ x_i²/a_i² = 1 has the outward normal n = ∇F/|∇F| and the
    shape operator ``S = dn = P ∇²F P / |∇F| = P diag(1/a_i²) P / |x/a²|`` on the tangent
    plane (P = I - n nᵀ): positive curvatures for the outward normal (1, 1 on the unit
    sphere). Returns ``(k1, k2, d1, d2)``: k1 >= k2 (p,) in 1 / length, d1, d2 (p, 3) unit
    tangent, ``d2 = n × d1``. At the four umbilics (k1 = k2) the directions are arbitrary.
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
    """The torus of revolution about z with major radius R and minor radius r
    (:func:`covder.shapes.torus`): ``((R + r cos v) cos u, (R + r cos v) sin u, r sin v)``."""

    R: float = 1.0
    r: float = 0.4

    def to_surface(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """Closest point on the torus (points off the z-axis and off the core circle)."""
        x = np.asarray(x, dtype=np.float64)
        rho = np.hypot(x[:, 0], x[:, 1])
        radial = np.stack([x[:, 0] / rho, x[:, 1] / rho, np.zeros_like(rho)], axis=1)
        d = x - self.R * radial  # from the core circle
        return self.R * radial + self.r * d / np.linalg.norm(d, axis=1, keepdims=True)

    def normal(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """Unit outward normal at the surface points x (p, 3)."""
        rho = np.hypot(x[:, 0], x[:, 1])
        radial = np.stack([x[:, 0] / rho, x[:, 1] / rho, np.zeros_like(rho)], axis=1)
        return (x - self.R * radial) / self.r

    def principal_curvatures(
        self, x: NDArray[np.float64]
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """``(k1, k2, d1, d2)`` at surface points x (p, 3), outward normal: k1 = 1 / r
        along the meridian, k2 = cos v / (R + r cos v) along the parallel (k1 > k2
        everywhere, no umbilics); ``d2 = n × d1``."""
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
    """Exact ``(k1, k2, d1, d2)`` of an :class:`Ellipsoid` (the unit sphere included) or a
    :class:`Torus` at the points ``x`` mapped onto the surface first (``to_surface``);
    see :func:`ellipsoid_principal_curvatures` and :meth:`Torus.principal_curvatures`."""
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
    ``-t cos θ`` (module docstring). ``sign=-1`` gives the wrong-sign answer (turn by
    ``+t cos θ``), for tests that must tell the two apart. Both fields are sampled
    as ``P_face(P_smooth ·)`` at the faces' surface points. Returns ``(U, exact)``,
    each (m, 3).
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
    """Exact ``Γ_{U,t}(V)`` on the unit sphere for the rotation field ``U = x × w`` and
    any tangent field ``V = P a`` (``field``: the ambient map a). The flow is the
    rotation ``R_t`` by -t about w; V at ``R_t p`` pulled back by ``R_tᵀ`` is turned
    by ``-t ⟨p, w⟩`` about p (the difference between the rotation's differential and
    parallel transport along the circle, as in
    :func:`covder.analytic.sphere_transport_reference`, to which this reduces for
    V = U). Sampled as ``P_face(P_smooth ·)`` at the face points; returns
    ``(U, V, exact)``, each (m, 3)."""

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
    """The ``count`` smallest eigenvalues of ∇*∇ on the unit sphere, ℓ(ℓ + 1) - 1 with
    multiplicity 2(2ℓ + 1) for ℓ = 1, 2, ...: 1 (6 times), 5 (10), 11 (14), ..."""
    out: list[float] = []
    ell = 1
    while len(out) < count:
        out += [ell * (ell + 1) - 1.0] * (2 * (2 * ell + 1))
        ell += 1
    return np.array(out[:count])
