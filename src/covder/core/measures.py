"""Measures of face fields on a mesh: L² norms, area-weighted means, angles between fields."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from covder.core.mesh import Mesh


def angle_between(X: NDArray[np.float64], Y: NDArray[np.float64]) -> NDArray[np.float64]:
    """Unsigned angle in [0, π] between the vectors of two (m, 3) fields (rad);
    ``atan2(|X × Y|, ⟨X, Y⟩)`` (accurate for small angles)."""
    return np.arctan2(np.linalg.norm(np.cross(X, Y), axis=1), np.einsum("ij,ij->i", X, Y))


def l2_norm(mesh: Mesh, X: NDArray) -> float:
    """``‖X‖_{L²} = (Σ_f area_f |X_f|²)^½`` of an (m, 3) face field (units |X| · length)."""
    return float(np.sqrt(np.sum(mesh.face_areas * np.einsum("ij,ij->i", X, X))))


def masked_mean(mesh: Mesh, values: NDArray, mask: NDArray) -> float:
    """Area-weighted mean of the (m,) face ``values`` over the faces where ``mask`` holds."""
    a = mesh.face_areas * mask
    return float(np.sum(a * values) / np.sum(a))


def wall_flux(mesh: Mesh, U: NDArray[np.float64]) -> float:
    """Largest ``|⟨U_f, ν_e⟩|`` over the boundary edges e (ν_e the in-plane unit normal
    of the edge in its face f), relative to the largest |U| (0 for a field tangent to
    the boundary)."""
    if mesh.boundary_edges.size == 0:
        return 0.0
    f, nu = mesh.boundary_edge_normals()
    return float(np.abs(np.einsum("ij,ij->i", U[f], nu)).max()
                 / max(np.linalg.norm(U, axis=1).max(), 1e-300))


def angle_defects(mesh: Mesh) -> NDArray[np.float64]:
    """(n,) angle defect ``2π - Σ corner angles`` at each vertex (closed mesh): the
    discrete Gaussian curvature times area; they sum to 2π χ."""
    p = mesh.vertices[mesh.faces]
    total = np.zeros(mesh.n_vertices)
    for k in range(3):
        u = p[:, (k + 1) % 3] - p[:, k]
        w = p[:, (k + 2) % 3] - p[:, k]
        ang = np.arctan2(np.linalg.norm(np.cross(u, w), axis=1), np.einsum("ij,ij->i", u, w))
        np.add.at(total, mesh.faces[:, k], ang)
    return 2 * np.pi - total
