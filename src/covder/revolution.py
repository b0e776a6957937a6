"""Figure 2: constant-norm fields around a surface of revolution and their ∇_U U.

The surface is ``{(r(z) cos φ, r(z) sin φ, z)}`` for a radius profile r on
``[z0, z1]`` vanishing at both ends (the poles). The unit field ``U = e_φ`` goes
around the axis; its flow lines are the parallels. A parallel is a circle of
radius r with curvature vector ``-e_r / r``; its tangential part is

    ∇_U U = -r' / (r sqrt(1 + r'²)) · T,   T = (r' e_r + e_z) / sqrt(1 + r'²),

(T the unit meridian tangent, r' = dr/dz), so ``‖∇_U U‖ = |r'| / (r sqrt(1 + r'²))``,
the geodesic curvature of the parallel. It vanishes exactly on the parallels with
r'(z) = 0 — the geodesic parallels (red in the paper's figure) — and ∇_U U ⟂ U
everywhere (U has constant norm). ∇_U U points away from the bulges (maxima of r)
and into the necks (minima), so its flow lines run along meridians from the
former to the latter.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from .basis import DEFAULT_N_SCALAR, ScalarBasis, VectorBasis
from .flowlines import seed_faces, trace_both_ways
from .mesh import Mesh
from .operators import covariant_derivative

__all__ = [
    "Profile",
    "wavy_profile",
    "surface_of_revolution",
    "around_field",
    "revolution_reference",
    "geodesic_parallels_experiment",
]


@dataclass(frozen=True)
class Profile:
    """A radius profile ``r(z)`` on ``[z0, z1]`` with ``r(z0) = r(z1) = 0`` and its
    derivative ``dr(z)``; both vectorised over z."""

    r: Callable[[NDArray], NDArray]
    dr: Callable[[NDArray], NDArray]
    z0: float
    z1: float

    def geodesic_heights(self, samples: int = 4001) -> NDArray[np.float64]:
        """Heights z of the interior critical points of r (the geodesic parallels),
        by sign changes of r' on a fine grid refined with bisection."""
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
    """``r(z) = radius · sqrt(1 - u²) · (1 + amplitude · cos(waves π u))``, ``u = z /
    height``, on ``[-height, height]``: a closed, smooth (sphere-like caps) vase with
    alternating bulges and necks. The defaults give five geodesic parallels: bulges
    at z = 0 and ±0.916, necks at ±0.520."""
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


def _as_scalar(mesh: Mesh, basis) -> ScalarBasis | None:
    if isinstance(basis, VectorBasis):
        return basis.scalar
    if isinstance(basis, ScalarBasis) or basis is None:
        return basis
    if isinstance(basis, (int, np.integer)):
        return ScalarBasis(mesh, int(basis))
    raise ValueError(f"basis_or_scalar must be a VectorBasis, ScalarBasis, int or None; got "
                     f"{type(basis).__name__}")


def geodesic_parallels_experiment(
    mesh: Mesh,
    basis_or_scalar: VectorBasis | ScalarBasis | int | None = DEFAULT_N_SCALAR,
    profile: Profile | None = None,
    *,
    cap: float = 0.15,
    n_lines: int = 300,
    seed: int = 0,
) -> tuple[pd.DataFrame, dict[str, NDArray]]:
    """Figure 2: ‖∇̃_U U‖ for U = :func:`around_field` against the exact geodesic
    curvature of the parallels.

    ``basis_or_scalar``: the reduced directional derivative's scalar basis (a
    ScalarBasis, its size N_f, a VectorBasis whose ``scalar`` is used, or None for
    full resolution). ``profile``: the profile the mesh was built from (default
    :func:`wavy_profile`). The faces a geodesic parallel crosses (their vertices'
    heights straddle it) are "on" it; faces within ``cap`` (in z) of a pole are left
    out of every statistic (U is singular at the poles, ‖∇_U U‖ → ∞).

    Rows, one per region ("geodesic <z>" for each geodesic parallel, "geodesic"
    for all of them, "elsewhere", "all"): ``faces`` (count), ``mean_ours``,
    ``mean_exact`` (area-weighted means of ‖∇̃_U U‖ and of the exact norm),
    ``rmse_norm`` (of the norm difference), ``rel_rmse_vector`` (RMSE of the
    vector difference over the RMSE of the exact field on all faces), and
    ``mean_cos_UW`` (mean |⟨U, ∇̃_U U⟩| / ‖∇̃_U U‖, 0 when orthogonal), plus
    ``n_scalar`` and ``total_faces``. Arrays: ``vertices, faces, U, ours, exact,
    ours_norm, exact_norm, geodesic_z, geodesic_r, keep``, and ``lines``,
    ``lines_faces``: ``n_lines`` flow lines of ∇̃_U U (both ways from
    area-uniform seeds, :func:`covder.flowlines.trace_both_ways`).
    """
    profile = wavy_profile() if profile is None else profile
    sb = _as_scalar(mesh, basis_or_scalar)
    U = around_field(mesh)
    W = covariant_derivative(mesh, U, U, n_scalar=sb)
    exact, k = revolution_reference(mesh, profile)
    ours = np.linalg.norm(W, axis=1)
    z = mesh.barycenters[:, 2]
    zg = profile.geodesic_heights()
    vz = mesh.vertices[mesh.faces][:, :, 2]
    keep = (z > profile.z0 + cap) & (z < profile.z1 - cap)
    a = mesh.face_areas
    near = np.zeros(mesh.n_faces, dtype=bool)
    regions = []
    for g in zg:
        sel = keep & (vz.min(axis=1) <= g) & (vz.max(axis=1) >= g)
        near |= sel
        regions.append((f"geodesic z={g:+.3f}", sel))
    regions += [("geodesic", near), ("elsewhere", keep & ~near), ("all", keep)]
    scale = np.sqrt(np.sum(a[keep] * np.sum(exact[keep] ** 2, 1)) / a[keep].sum())
    cosUW = np.abs(np.einsum("ij,ij->i", U, W)) / np.maximum(ours, 1e-300)
    rows = []
    for name, sel in regions:
        w = a[sel] / a[sel].sum()
        rows.append({
            "region": name, "faces": int(sel.sum()), "total_faces": mesh.n_faces,
            "n_scalar": 0 if sb is None else sb.size,
            "mean_ours": float(w @ ours[sel]), "mean_exact": float(w @ k[sel]),
            "rmse_norm": float(np.sqrt(w @ (ours[sel] - k[sel]) ** 2)),
            "rel_rmse_vector": float(np.sqrt(w @ np.sum((W[sel] - exact[sel]) ** 2, 1))
                                     / scale),
            "mean_cos_UW": float(w @ cosUW[sel]),
        })
    arrays = {"vertices": mesh.vertices, "faces": mesh.faces, "U": U, "ours": W,
              "exact": exact, "ours_norm": ours, "exact_norm": k, "geodesic_z": zg,
              "geodesic_r": profile.r(zg), "keep": keep}
    seeds = seed_faces(mesh, n_lines, seed)
    seeds = seeds[keep[seeds]]
    arrays["lines"], arrays["lines_faces"] = trace_both_ways(mesh, W, seeds, None, 400)
    return pd.DataFrame(rows), arrays
