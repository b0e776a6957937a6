"""Measures of face fields on a mesh: L² norms, area-weighted means, angles between fields."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from covder.core.mesh import Mesh


def angle_between(X: NDArray[np.float64], Y: NDArray[np.float64]) -> NDArray[np.float64]:
    """Unsigned angle in [0, π] between the vectors of two (m, 3) fields (radians).

    ``atan2(|X × Y|, ⟨X, Y⟩)``, accurate for small angles (unlike ``arccos``).

    Parameters
    ----------
    X, Y : (m, 3) numpy.ndarray of float64
        The fields.

    Returns
    -------
    numpy.ndarray
        (m,) float64 angles.

    Examples
    --------
    >>> import numpy as np
    >>> from covder.core.measures import angle_between
    >>> X = np.array([[1.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    >>> Y = np.array([[0.0, 2.0, 0.0], [1.0, 1e-9, 0.0]])
    >>> angle_between(X, Y).tolist()
    [1.5707963267948966, 1e-09]
    """
    return np.arctan2(np.linalg.norm(np.cross(X, Y), axis=1), np.einsum("ij,ij->i", X, Y))


def l2_norm(mesh: Mesh, X: NDArray) -> float:
    """``‖X‖_{L²} = (Σ_f area_f |X_f|²)^½`` of an (m, 3) face field.

    Units ``|X|`` · length.

    Parameters
    ----------
    mesh : Mesh
        The triangle mesh.
    X : (m, 3) numpy.ndarray of float64
        The face field.

    Returns
    -------
    float
        The L² norm.

    Examples
    --------
    >>> import numpy as np
    >>> from covder.shapes import icosphere
    >>> mesh = icosphere(2)
    >>> from covder.core.measures import l2_norm
    >>> X = mesh.project_to_faces(np.cross(mesh.barycenters, [0.0, 0.0, 1.0]))
    >>> round(l2_norm(mesh, X) ** 2, 2)  # ∫ sin²θ = 8π/3 ≈ 8.38 on the smooth sphere
    7.97
    """
    return float(np.sqrt(np.sum(mesh.face_areas * np.einsum("ij,ij->i", X, X))))


def masked_mean(mesh: Mesh, values: NDArray, mask: NDArray) -> float:
    """Area-weighted mean of the (m,) face ``values`` over the faces where ``mask`` holds.

    Parameters
    ----------
    mesh : Mesh
        The triangle mesh.
    values : (m,) numpy.ndarray of float64
        One value per face.
    mask : (m,) numpy.ndarray of bool
        The faces to average over (at least one).

    Returns
    -------
    float
        ``Σ area values / Σ area`` over the masked faces.

    Raises
    ------
    ValueError
        If the mask selects no face of positive area.

    Examples
    --------
    >>> import numpy as np
    >>> from covder.shapes import icosphere
    >>> mesh = icosphere(2)
    >>> from covder.core.measures import masked_mean
    >>> z = mesh.barycenters[:, 2]
    >>> round(masked_mean(mesh, np.ones(mesh.n_faces), z > 0), 12)
    1.0
    >>> round(masked_mean(mesh, z, z > 0), 2)  # the smooth hemisphere's: 1/2
    0.52
    """
    a = mesh.face_areas * mask
    total = np.sum(a)
    if not total > 0:  # 0/0 would be a silent NaN in a table
        raise ValueError("masked_mean: the mask selects no face of positive area")
    return float(np.sum(a * values) / total)


def wall_flux(mesh: Mesh, U: NDArray[np.float64]) -> float:
    """Largest ``|⟨U_f, ν_e⟩|`` over the boundary edges e, relative to the largest ``|U|``.

    ν_e is the in-plane unit normal of the edge in its face f; 0 for a field tangent to
    the boundary, and on a closed mesh.

    Parameters
    ----------
    mesh : Mesh
        The triangle mesh.
    U : (m, 3) numpy.ndarray of float64
        The face field.

    Returns
    -------
    float
        In [0, 1].

    Examples
    --------
    >>> import numpy as np
    >>> from covder.core.measures import wall_flux
    >>> from covder.shapes import disk
    >>> d = disk(2)
    >>> around = np.cross([0.0, 0.0, 1.0], d.barycenters)  # tangent to the rim
    >>> across = np.tile([1.0, 0.0, 0.0], (d.n_faces, 1))
    >>> wall_flux(d, around) < 0.2, round(wall_flux(d, across), 2)
    (True, 1.0)
    """
    if mesh.boundary_edges.size == 0:
        return 0.0
    f, nu = mesh.boundary_edge_normals()
    return float(np.abs(np.einsum("ij,ij->i", U[f], nu)).max()
                 / max(np.linalg.norm(U, axis=1).max(), 1e-300))


def angle_defects(mesh: Mesh) -> NDArray[np.float64]:
    """(n,) angle defect ``2π - Σ corner angles`` at each vertex (closed mesh).

    The discrete Gaussian curvature times area; they sum to 2π χ (Gauss–Bonnet).

    Parameters
    ----------
    mesh : Mesh
        A closed triangle mesh.

    Returns
    -------
    numpy.ndarray
        (n,) float64, radians.

    Examples
    --------
    >>> import numpy as np
    >>> from covder.shapes import icosphere
    >>> mesh = icosphere(2)
    >>> from covder.core.measures import angle_defects
    >>> round(float(angle_defects(mesh).sum() / np.pi), 12)  # 2π χ with χ = 2
    4.0
    """
    p = mesh.vertices[mesh.faces]
    total = np.zeros(mesh.n_vertices)
    for k in range(3):
        u = p[:, (k + 1) % 3] - p[:, k]
        w = p[:, (k + 2) % 3] - p[:, k]
        ang = np.arctan2(np.linalg.norm(np.cross(u, w), axis=1), np.einsum("ij,ij->i", u, w))
        np.add.at(total, mesh.faces[:, k], ang)
    return 2 * np.pi - total
