"""Reflective symmetry of a field (Figure 10): the mirror plane of a mesh, a field's mirror
image, and the symmetry operator in a VectorBasis."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import cKDTree

from covder.core.mesh import Mesh
from covder.reduced.basis import VectorBasis


# =========================================================================== symmetry
@dataclass(frozen=True)
class Reflection:
    """The reflection in the plane ``{x : ⟨x, normal⟩ = offset}`` (unit normal)."""

    normal: NDArray[np.float64]
    offset: float

    @property
    def matrix(self) -> NDArray[np.float64]:
        """The linear part ``I - 2 n nᵀ`` (3 × 3), which also maps vectors."""
        n = self.normal
        return np.eye(3) - 2.0 * np.outer(n, n)

    def apply(self, points: NDArray[np.float64]) -> NDArray[np.float64]:
        """Reflect points (n, 3)."""
        n = self.normal
        d = points @ n - self.offset
        return points - 2.0 * d[:, None] * n

    def face_map(self, mesh: Mesh) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
        """``(π (m,), distance (m,))``: for each face the face whose barycenter is
        nearest its mirrored barycenter (cKDTree), and that distance."""
        dist, idx = cKDTree(mesh.barycenters).query(self.apply(mesh.barycenters))
        return idx.astype(np.int64), dist


def reflection_plane(mesh: Mesh, normal: NDArray[np.float64] | None = None,
                     iterations: int = 200) -> Reflection:
    """A reflection symmetry plane of ``mesh``, by iterated closest points.

    Starts from ``normal`` (or tries the three principal axes of the vertex cloud and
    keeps the best) through the area-weighted centroid. Each iteration mirrors every
    vertex x, matches the image to the tangent plane of its nearest vertex
    (point-to-plane, so the match is not snapped to the vertex grid) at q, and refits
    the plane to the pairs: normal = dominant direction of ``x - q``, offset = mean of
    ``⟨(x + q)/2, n⟩``. Convergence is linear: measured on a shifted ellipsoid
    (1,280 faces) started 9° off, 7e-3 / 7e-7 / 3e-12 rad from the true plane after
    50 / 200 / 400 iterations; from the principal axes it lands on the exact planes."""
    x = mesh.vertices
    c = (mesh.barycenters * mesh.face_areas[:, None]).sum(0) / mesh.total_area
    tree = cKDTree(x)
    vn = np.zeros_like(x)
    for k in range(3):
        np.add.at(vn, mesh.faces[:, k], mesh.face_normals * mesh.face_areas[:, None])
    vn /= np.linalg.norm(vn, axis=1, keepdims=True)

    def matched(R):
        p = R.apply(x)
        _, j = tree.query(p)
        return p - np.einsum("ij,ij->i", p - x[j], vn[j])[:, None] * vn[j]

    def refine(n):
        n = n / np.linalg.norm(n)
        R = Reflection(n, float(c @ n))
        for _ in range(int(iterations)):
            q = matched(R)  # the surface point x is paired with
            d = x - q
            big = np.linalg.norm(d, axis=1) > 1e-12
            if big.sum() < 3:
                break
            _, _, vt = np.linalg.svd(d[big], full_matrices=False)
            n_new = vt[0] * (np.sign(vt[0] @ R.normal) or 1.0)
            R = Reflection(n_new, float(np.mean(0.5 * (x + q) @ n_new)))
        err = float(np.mean(np.linalg.norm(matched(R) - R.apply(x), axis=1)))
        return R, err

    if normal is not None:
        return refine(np.asarray(normal, dtype=np.float64))[0]
    _, _, vt = np.linalg.svd(x - c, full_matrices=False)
    return min((refine(v) for v in vt), key=lambda r: r[1])[0]


def reflect_field(mesh: Mesh, reflection: Reflection, V: NDArray[np.float64],
                  face_map: NDArray[np.int64] | None = None) -> NDArray[np.float64]:
    """The push-forward ``(S V)_f = P_f R V_{π(f)}`` of a face field (or a stack
    (k, m, 3) of them) by the reflection: R is the reflection's linear part and π the
    face map :meth:`Reflection.face_map`."""
    pi = reflection.face_map(mesh)[0] if face_map is None else face_map
    RV = np.asarray(V)[..., pi, :] @ reflection.matrix.T
    n = mesh.face_normals
    return RV - np.einsum("...fc,fc->...f", RV, n)[..., None] * n


def symmetry_matrix(basis: VectorBasis, reflection: Reflection) -> NDArray[np.float64]:
    """The k × k form of ``∫|V - S V|²`` (exact face sums, no projection):
    ``Q[i, j] = ∫⟨Ψ_i - SΨ_i, Ψ_j - SΨ_j⟩``. Dimensionless per unit ``∫|V|²``: 0 for a
    symmetric field, 4 for an antisymmetric one (S V = -V)."""
    mesh = basis.mesh
    D = basis.fields - reflect_field(mesh, reflection, basis.fields)
    F = D.reshape(basis.size, -1)
    Q = (F * np.repeat(mesh.face_areas, 3)[None]) @ F.T
    return 0.5 * (Q + Q.T)


# =========================================================================== flow lines
def rotate_into(d: NDArray[np.float64], n_from: NDArray[np.float64],
                 n_to: NDArray[np.float64]) -> NDArray[np.float64]:
    """Rotate vectors d (s, 3) by the minimal rotation taking unit n_from to n_to (for
    two faces sharing an edge: the unfolding about that edge)."""
    ax = np.cross(n_from, n_to)
    s = np.linalg.norm(ax, axis=1)
    c = np.einsum("ij,ij->i", n_from, n_to)
    k = ax / np.where(s > 0, s, 1.0)[:, None]
    kd = np.einsum("ij,ij->i", k, d)
    return (d * c[:, None] + np.cross(k, d) * s[:, None]
            + k * (kd * (1 - c))[:, None])
