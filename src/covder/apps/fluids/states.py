"""Initial states of the fluid experiments: Killing (rigid rotation) fields, harmonic
stream functions, periodic states, point vortices placed on the surface."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from covder.apps.fluids.diagnostics import eigenvalue_group, mean_norm
from covder.apps.fluids.model import FluidModel
from covder.core.mesh import Mesh
from covder.shapes import analytic as an

#: a fixed generic rotation, so the analytic test fields are not aligned with the mesh
_GENERIC = np.linalg.qr(np.random.default_rng(20150531).normal(size=(3, 3)))[0]

#: the vortex configurations of Figures 14-16 (see :func:`vortex_layout`)
VORTEX_KINDS = ("co-rotating pair", "counter-rotating pair", "colliding pairs", "triangle")


def killing_field(
    mesh: Mesh, axis: NDArray | tuple = (0.0, 0.0, 1.0), omega: float = 1.0
) -> NDArray[np.float64]:
    """The rotation ``Ω axis × x`` of the unit sphere, sampled on the faces.

    Counter-clockwise about ``axis`` seen from outside, angular speed Ω:
    ``P_face(P_sphere a)`` at each face's point on the sphere
    (:func:`covder.analytic.sample_face_field`). Its vorticity is ``2Ω ⟨axis, x⟩``.

    Parameters
    ----------
    mesh : Mesh
        A mesh of the unit sphere.
    axis : (3,) float
        The rotation axis (normalised).
    omega : float
        The angular speed Ω (1 / time).

    Returns
    -------
    (F, 3) float64
        Tangent to the faces; units length / time.

    Raises
    ------
    ValueError
        For a zero or non-finite axis.

    Examples
    --------
    >>> import numpy as np
    >>> import covder
    >>> mesh = covder.shapes.icosphere(2)
    >>> U = covder.fluids.killing_field(mesh, (0.0, 0.0, 1.0), omega=2.0)
    >>> U.shape, bool(np.allclose(np.einsum("fc,fc->f", U, mesh.face_normals), 0.0))
    ((320, 3), True)
    """

    w = omega * _unit(axis)
    return an.sample_face_field(mesh, an.UNIT_SPHERE,
                                lambda x: np.cross(np.broadcast_to(w, x.shape), x))


def harmonic_stream_field(
    mesh: Mesh, degree: int, rotation: NDArray | None = None
) -> NDArray[np.float64]:
    """``J ∇Y`` on the unit sphere for a sectoral spherical harmonic: an exact steady Euler flow.

    ``Y = Re((y₁ + i y₂)^ℓ)``, ``y = R x`` (a sectoral harmonic of degree ℓ turned by
    the rotation R, a fixed generic one by default; ``ΔY = -ℓ(ℓ+1) Y``). The ambient
    field ``x × ∇p`` of the harmonic polynomial p is sampled as
    ``P_face(P_sphere ·)``.

    Parameters
    ----------
    mesh : Mesh
        A mesh of the unit sphere.
    degree : int
        ℓ ≥ 1.
    rotation : (3, 3) float64, optional
        R; default a fixed generic rotation (so the field is not aligned with the
        mesh).

    Returns
    -------
    (F, 3) float64
        Tangent to the faces, unit mean norm.

    Raises
    ------
    ValueError
        For ``degree < 1``.

    Examples
    --------
    >>> import covder
    >>> mesh = covder.shapes.icosphere(2)
    >>> U = covder.fluids.harmonic_stream_field(mesh, 3)
    >>> U.shape, round(covder.fluids.mean_norm(mesh, U), 12)
    ((320, 3), 1.0)
    """

    ell = int(degree)
    if ell < 1:
        raise ValueError(f"degree must be at least 1; got {degree}")
    R = _GENERIC if rotation is None else np.asarray(rotation, dtype=np.float64)

    def a(x: NDArray) -> NDArray:
        y = x @ R.T
        z = (y[..., 0] + 1j * y[..., 1]) ** (ell - 1) * ell
        grad_y = np.stack([z.real, -z.imag, np.zeros_like(z.real)], axis=-1)
        return np.cross(x, grad_y @ R)

    U = an.sample_face_field(mesh, an.UNIT_SPHERE, a)
    return U / mean_norm(mesh, U)


# --------------------------------------------------------------------------- Figure 13
def periodic_initial_state(
    model: FluidModel,
    degree: int = 2,
    amplitude: float = 0.5,
    *,
    axis: NDArray | tuple = (0.0, 0.0, 1.0),
    omega: float = 1.0,
    seed: int = 0,
) -> tuple[NDArray[np.float64], dict]:
    """The initial state of the periodic sphere flow (Figure 13).

    ``U(0) = U₀ + Σ_i α_i J∇̃φ_i``, U₀ the rotation ``Ω axis × x`` (Killing) and φ_i
    the scalar basis functions of eigenvalue group ``degree`` (group ℓ has 2ℓ + 1
    functions; the paper's "third group" is ℓ = 2 counting the constant as the first).
    α is a seeded random direction scaled so that ``‖Σ α_i J∇̃φ_i‖ = amplitude ‖U₀‖``
    (L² norms of the basis projections).

    In the continuum (derivation: :func:`covder.experiments.fluids.periodic_flow`) ``U₀``
    is steady and the stream function of the second part is carried by the rotation
    ``(1 - 2/λ) U₀``, λ = ℓ(ℓ + 1): the vorticity turns rigidly about ``axis`` at the
    angular speed ``(1 - 2/λ) Ω``.

    Parameters
    ----------
    model : FluidModel
        The reduced model (its scalar basis holds the groups).
    degree : int
        The eigenvalue group ℓ.
    amplitude : float
        The perturbation's size relative to U₀ (≥ 0).
    axis : (3,) float
        The rotation axis.
    omega : float
        The rotation's angular speed Ω.
    seed : int
        Seed of the random direction α.

    Returns
    -------
    a0 : (k,) float64
        The initial state.
    info : dict
        ``indices``, ``eigenvalues``, ``degree``, ``lambda``, ``rotation_rate``,
        ``period`` (2π / rotation_rate; infinite for ℓ = 1), ``axis``, ``omega``, ``amplitude``.

    Raises
    ------
    ValueError
        For a negative amplitude, a degree below 1 or an incomplete group.

    Examples
    --------
    >>> import numpy as np
    >>> import covder
    >>> basis = covder.VectorBasis(covder.shapes.icosphere(1), 8, n_scalar=16)
    >>> model = covder.fluids.FluidModel.build(basis)
    >>> a0, info = covder.fluids.periodic_initial_state(model, 2)
    >>> a0.shape, info["indices"], round(info["rotation_rate"], 6)
    ((8,), array([4, 5, 6, 7, 8]), 0.666667)
    """
    if not amplitude >= 0:
        raise ValueError(f"amplitude must be non-negative; got {amplitude}")
    if int(degree) < 1:  # group 0 is the constant, which has no flow
        raise ValueError(f"degree must be at least 1; got {degree}")
    idx = eigenvalue_group(model.scalar, int(degree))
    aK = model.basis.coefficients(killing_field(model.basis.mesh, axis, omega))
    rng = np.random.default_rng(seed)
    alpha = rng.normal(size=idx.size)
    aW = model.stream_fields[:, idx] @ alpha
    if amplitude > 0:
        aW *= amplitude * np.linalg.norm(aK) / np.linalg.norm(aW)
    else:
        aW[:] = 0.0
    lam = degree * (degree + 1.0)
    rate = (1.0 - 2.0 / lam) * omega
    period = 2 * np.pi / abs(rate) if rate else np.inf  # ℓ = 1: nothing turns
    info = {"indices": idx, "eigenvalues": model.scalar.eigenvalues[idx], "degree": degree,
            "lambda": lam, "rotation_rate": rate, "period": period,
            "axis": _unit(axis), "omega": omega, "amplitude": amplitude}
    return aK + aW, info


class SphereRotation:
    """Rigid rotations of a smooth function on the unit sphere about one axis.

    The face function f (values at the faces' points on the sphere) is fitted, in
    the area-weighted least-squares sense, by polynomials of degree ≤ ``degree``
    written in coordinates adapted to the axis (``z`` along it, ``w = x + i y``
    around it): ``f ≈ Σ_{m, j} z^j (p_mj Re w^m + q_mj Im w^m)``. Rotating the
    fit by θ (counter-clockwise about the axis) is then exact:
    ``f(R_{-θ} x) = Σ_m cos(mθ) P_m + sin(mθ) Q_m``. :attr:`fit_residual` is the relative
    L² misfit of the fit.

    Parameters
    ----------
    mesh : Mesh
        A mesh of the unit sphere.
    f : (F,) float64
        The face function.
    axis : (3,) float
        The rotation axis.
    degree : int
        The polynomial degree of the fit.

    Raises
    ------
    ValueError
        For a zero or non-finite axis.

    Examples
    --------
    >>> import covder
    >>> from covder.fluids import SphereRotation
    >>> mesh = covder.shapes.icosphere(2)
    >>> R = SphereRotation(mesh, mesh.barycenters[:, 0], (0.0, 0.0, 1.0), degree=3)
    >>> bool(R.fit_residual < 0.01)
    True
    """

    def __init__(self, mesh: Mesh, f: NDArray[np.float64], axis: NDArray | tuple,
                 degree: int = 6) -> None:

        w = _unit(axis)
        e1 = np.cross(w, [1.0, 0.0, 0.0] if abs(w[0]) < 0.9 else [0.0, 1.0, 0.0])
        e1 /= np.linalg.norm(e1)
        e2 = np.cross(w, e1)
        x = an.face_points(mesh, an.UNIT_SPHERE)
        z = x @ w
        wc = x @ e1 + 1j * (x @ e2)
        self.area = mesh.face_areas
        cols, keys = [], []
        for m in range(degree + 1):
            wm = wc**m
            for j in range(degree - m + 1):
                cols.append(z**j * wm.real)
                keys.append((m, j, 0))
                if m > 0:
                    cols.append(z**j * wm.imag)
                    keys.append((m, j, 1))
        B = np.stack(cols, axis=1)
        sw = np.sqrt(self.area)[:, None]
        coef, *_ = np.linalg.lstsq(B * sw, f * sw[:, 0], rcond=None)
        fit = B @ coef
        self.fit_residual = self.relative_misfit(f - fit, f)
        self.P = np.zeros((degree + 1, mesh.n_faces))
        self.Q = np.zeros((degree + 1, mesh.n_faces))
        for (m, j, part), c, col in zip(keys, coef, cols, strict=True):
            wm = wc**m
            other = z**j * (wm.imag if part == 0 else wm.real)
            self.P[m] += c * col
            self.Q[m] += c * (other if part == 0 else -other)
        self.m = np.arange(degree + 1)

    def relative_misfit(self, d: NDArray, f: NDArray) -> float:
        """``‖d‖ / ‖f‖`` in the area-weighted L² norm of face functions.

        Parameters
        ----------
        d, f : (F,) float64
            The difference and the reference.

        Returns
        -------
        float
            Dimensionless.

        Examples
        --------
        >>> import covder
        >>> from covder.fluids import SphereRotation
        >>> mesh = covder.shapes.icosphere(2)
        >>> x = mesh.barycenters[:, 0]
        >>> R = SphereRotation(mesh, x, (0.0, 0.0, 1.0), degree=3)
        >>> R.relative_misfit(0.5 * x, x)
        0.5
        """
        return float(np.sqrt(self.area @ d**2 / max(self.area @ f**2, 1e-300)))

    def rotated(self, theta: float) -> NDArray[np.float64]:
        """The fitted f turned by θ about the axis: ``f(R_{-θ} x)``.

        Parameters
        ----------
        theta : float
            The angle (radians, counter-clockwise about the axis).

        Returns
        -------
        (F,) float64

        Examples
        --------
        x turned by θ about z is ``cos θ x + sin θ y``:

        >>> import numpy as np
        >>> import covder
        >>> from covder.fluids import SphereRotation
        >>> mesh = covder.shapes.icosphere(2)
        >>> x, y = mesh.barycenters[:, 0], mesh.barycenters[:, 1]
        >>> R = SphereRotation(mesh, x, (0.0, 0.0, 1.0), degree=3)
        >>> bool(np.allclose(R.rotated(0.5), np.cos(0.5) * x + np.sin(0.5) * y, atol=0.05))
        True
        """
        return np.cos(self.m * theta) @ self.P + np.sin(self.m * theta) @ self.Q

    def best_angle(self, g: NDArray[np.float64], n_grid: int = 720) -> tuple[float, float]:
        """The angle θ in [0, 2π) minimising ``‖g - f∘R_{-θ}‖`` (area L²), and that misfit.

        The misfit is relative to ‖g‖.

        A grid of ``n_grid`` angles refined by a bounded scalar search.

        Parameters
        ----------
        g : (F,) float64
            The face function to match.
        n_grid : int
            Angles of the initial grid.

        Returns
        -------
        theta : float
            Radians.
        misfit : float
            Dimensionless.

        Examples
        --------
        >>> import covder
        >>> from covder.fluids import SphereRotation
        >>> mesh = covder.shapes.icosphere(2)
        >>> R = SphereRotation(mesh, mesh.barycenters[:, 0], (0.0, 0.0, 1.0), degree=3)
        >>> theta, misfit = R.best_angle(R.rotated(0.5))
        >>> round(theta, 6), round(misfit, 6)
        (0.5, 0.0)
        """
        from scipy.optimize import minimize_scalar

        a = self.area
        basis = np.concatenate([self.P, self.Q])  # (2(d+1), F)
        G = (basis * a) @ basis.T
        b = (basis * a) @ g
        gg = float(a @ g**2)

        def cost(t: float) -> float:
            c = np.concatenate([np.cos(self.m * t), np.sin(self.m * t)])
            return gg - 2 * c @ b + c @ G @ c

        grid = np.linspace(0, 2 * np.pi, n_grid, endpoint=False)
        # the grid's costs at once: C (2(d+1), n_grid) of cost's c, one GEMM for G c
        C = np.concatenate([np.cos(np.outer(self.m, grid)), np.sin(np.outer(self.m, grid))])
        vals = gg - 2 * (b @ C) + np.einsum("kn,kn->n", C, G @ C)
        i = int(np.argmin(vals))
        step = grid[1] - grid[0]
        res = minimize_scalar(cost, bounds=(grid[i] - step, grid[i] + step), method="bounded",
                              options={"xatol": 1e-10})
        theta = float(res.x) % (2 * np.pi)
        return theta, float(np.sqrt(max(cost(theta), 0.0) / max(gg, 1e-300)))


# --------------------------------------------------------------------------- Figures 14-16
def tangent_frame(
    mesh: Mesh, center: NDArray | tuple, direction: NDArray | tuple, normal_radius: float = 0.0
) -> tuple[int, NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """The face nearest to ``center`` and an orthonormal tangent frame there.

    ``e1`` is the projection of ``direction`` on the tangent plane, ``e2 = n × e1``.
    ``n`` is the face normal (``normal_radius`` 0) or the area-weighted mean normal
    of the faces whose barycenters lie within ``normal_radius`` of that face's (a
    scan's single face normal can be tilted by tens of degrees against the surface
    it samples).

    Parameters
    ----------
    mesh : Mesh
        The surface.
    center : (3,) float
        A point near the surface.
    direction : (3,) float
        The direction e1 is taken from.
    normal_radius : float
        Radius of the normal's average (length); 0: the face normal.

    Returns
    -------
    face : int
        The face whose barycenter is nearest ``center``.
    e1, e2, n : (3,) float64
        The frame and the normal.

    Raises
    ------
    ValueError
        When ``direction`` is normal to the surface there.

    Examples
    --------
    >>> import numpy as np
    >>> import covder
    >>> from covder.fluids import tangent_frame
    >>> mesh = covder.shapes.icosphere(2)
    >>> face, e1, e2, n = tangent_frame(mesh, (0.0, 0.0, 1.0), (1.0, 0.0, 0.0))
    >>> bool(np.allclose([e1 @ n, e2 @ n, e1 @ e2], 0.0)), bool(n[2] > 0.98)
    (True, True)
    """
    c = np.asarray(center, dtype=np.float64)
    f = int(np.argmin(np.linalg.norm(mesh.barycenters - c, axis=1)))
    n = mesh.face_normals[f]
    if normal_radius > 0:
        near = np.linalg.norm(mesh.barycenters - mesh.barycenters[f], axis=1) <= normal_radius
        n = mesh.face_areas[near] @ mesh.face_normals[near]
        n = n / np.linalg.norm(n)
    d = np.asarray(direction, dtype=np.float64)
    e1 = d - (d @ n) * n
    if np.linalg.norm(e1) < 1e-9 * max(np.linalg.norm(d), 1e-300):
        raise ValueError(f"direction {d.tolist()} is normal to the surface at face {f}")
    e1 /= np.linalg.norm(e1)
    return f, e1, np.cross(n, e1), n


def place_vortices(
    mesh: Mesh,
    center: NDArray | tuple,
    direction: NDArray | tuple,
    offsets: NDArray | list,
    normal_radius: float = 0.0,
) -> NDArray[np.int64]:
    """Faces for point vortices at ``center + o₁ e1 + o₂ e2`` for each 2-D offset.

    The offsets (o₁, o₂) are in the tangent frame of :func:`tangent_frame` (nearest
    barycenter; fine for offsets small against the curvature radius).

    Parameters
    ----------
    mesh : Mesh
        The surface.
    center, direction : (3,) float
        As :func:`tangent_frame`.
    offsets : (n, 2) float
        The vortices' offsets (length).
    normal_radius : float
        As :func:`tangent_frame`.

    Returns
    -------
    (n,) int64
        Distinct faces.

    Raises
    ------
    ValueError
        For offsets that are not (n, 2) or land on the same face.

    Examples
    --------
    >>> import covder
    >>> from covder.fluids import place_vortices
    >>> mesh = covder.shapes.icosphere(2)
    >>> faces = place_vortices(mesh, (0.0, 0.0, 1.0), (1.0, 0.0, 0.0), [[-0.3, 0.0], [0.3, 0.0]])
    >>> faces.shape, bool(faces[0] != faces[1])
    ((2,), True)
    """
    f0, e1, e2, _ = tangent_frame(mesh, center, direction, normal_radius)
    o = np.atleast_2d(np.asarray(offsets, dtype=np.float64))
    if o.shape[1] != 2:
        raise ValueError(f"offsets must be (n, 2); got {o.shape}")
    p = mesh.barycenters[f0] + o[:, :1] * e1 + o[:, 1:] * e2
    faces = np.array([int(np.argmin(np.linalg.norm(mesh.barycenters - q, axis=1))) for q in p])
    if np.unique(faces).size != faces.size:
        raise ValueError(f"vortex offsets {o.tolist()} land on the same faces {faces.tolist()}"
                         "; spread them further apart")
    return faces


def point_vortex_state(
    model: FluidModel,
    faces: NDArray | list,
    circulations: NDArray | list,
    smoothing: float = 0.0,
) -> NDArray[np.float64]:
    """The state whose vorticity is point vortices projected on the scalar basis (Figures 14-16).

    ``ω = Σ_j Γ_j δ_{f_j}`` minus its mean, i.e. scalar coefficients
    ``ω_a = Σ_j Γ_j φ_a(f_j)`` (a ≥ 1), optionally damped by the heat kernel
    ``exp(-λ_a · smoothing)`` against Gibbs ringing. The paper puts vorticity 1 at
    two vertices and a constant elsewhere; a δ of circulation Γ is the same up to the
    vertex area, and does not depend on the mesh.

    Parameters
    ----------
    model : FluidModel
        The reduced model (its stream basis).
    faces : (n,) int
        The vortices' faces.
    circulations : (n,) float
        Their circulations Γ_j (length² / time).
    smoothing : float
        The heat-kernel time (length², ≥ 0).

    Returns
    -------
    (k,) float64
        The state.

    Raises
    ------
    ValueError
        For mismatched ``faces`` and ``circulations`` or a negative smoothing.

    Examples
    --------
    >>> import numpy as np
    >>> import covder
    >>> basis = covder.VectorBasis(covder.shapes.icosphere(1), 8, n_scalar=16)
    >>> model = covder.fluids.FluidModel.build(basis)
    >>> a = covder.fluids.point_vortex_state(model, [0, 40], [1.0, -1.0])
    >>> a.shape, bool(np.allclose(model.projector @ a, a))
    ((8,), True)
    """
    f = np.asarray(faces, dtype=np.int64)
    g = np.asarray(circulations, dtype=np.float64)
    if f.shape != g.shape or f.ndim != 1:
        raise ValueError(f"faces and circulations must be matching 1-D arrays; got "
                         f"{f.shape} and {g.shape}")
    if not smoothing >= 0:
        raise ValueError(f"smoothing must be non-negative; got {smoothing}")
    sb = model.stream_basis  # Φ on a closed mesh; the Dirichlet stream basis with walls
    omega = sb.functions[f].T @ g
    omega *= np.exp(-sb.eigenvalues * smoothing)
    # each component's mean (no flow); a Dirichlet basis of an open mesh has none
    omega[:sb.n_constants] = 0.0
    return model.vorticity_state(omega)


# --------------------------------------------------------------------------- experiments
def _unit(v: NDArray) -> NDArray[np.float64]:
    v = np.asarray(v, dtype=np.float64)
    n = np.linalg.norm(v)
    if not (np.isfinite(n) and n > 0):
        raise ValueError(f"expected a nonzero finite vector; got {v}")
    return v / n
