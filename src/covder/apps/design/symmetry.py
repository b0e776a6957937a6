"""Reflective symmetry of a field (Figure 10): the mirror plane of a mesh, a field's mirror
image, and the symmetry operator in a VectorBasis."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from covder.core.mesh import Mesh
from covder.reduced.basis import VectorBasis


# =========================================================================== symmetry
@dataclass(frozen=True)
class Reflection:
    """The reflection in the plane ``{x : ⟨x, normal⟩ = offset}`` (unit normal).

    Parameters
    ----------
    normal : (3,) float64
        The plane's unit normal.
    offset : float
        Its signed distance from the origin (length).

    Examples
    --------
    >>> import numpy as np
    >>> from covder.design import Reflection
    >>> R = Reflection(np.array([0.0, 0.0, 1.0]), 0.5)
    >>> R.apply(np.array([[1.0, 2.0, 0.0]]))
    array([[1., 2., 1.]])
    """

    normal: NDArray[np.float64]
    offset: float

    @property
    def matrix(self) -> NDArray[np.float64]:
        """The linear part ``I - 2 n nᵀ``, which also maps vectors.

        Returns
        -------
        (3, 3) float64
            Orthogonal, symmetric, determinant −1.

        Examples
        --------
        >>> import numpy as np
        >>> from covder.design import Reflection
        >>> Reflection(np.array([1.0, 0.0, 0.0]), 0.0).matrix
        array([[-1.,  0.,  0.],
               [ 0.,  1.,  0.],
               [ 0.,  0.,  1.]])
        """
        n = self.normal
        return np.eye(3) - 2.0 * np.outer(n, n)

    def apply(self, points: NDArray[np.float64]) -> NDArray[np.float64]:
        """Reflect points.

        Parameters
        ----------
        points : (n, 3) float64
            Points in space.

        Returns
        -------
        (n, 3) float64
            Their mirror images.

        Examples
        --------
        >>> import numpy as np
        >>> from covder.design import Reflection
        >>> R = Reflection(np.array([1.0, 0.0, 0.0]), 1.0)
        >>> R.apply(np.array([[0.0, 1.0, 2.0], [1.0, 0.0, 0.0]]))
        array([[2., 1., 2.],
               [1., 0., 0.]])
        """
        n = self.normal
        d = points @ n - self.offset
        return points - 2.0 * d[:, None] * n

    def face_map(self, mesh: Mesh) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
        """For each face, the face whose barycenter is nearest its mirrored barycenter (cKDTree).

        Parameters
        ----------
        mesh : Mesh
            The surface (m faces).

        Returns
        -------
        faces : (m,) int64
            The face map π.
        distance : (m,) float64
            The distance of each mirrored barycenter to its match (length; 0 for an
            exact symmetry of the triangulation).

        Examples
        --------
        The icosphere is symmetric in the plane z = 0:

        >>> import numpy as np
        >>> import covder
        >>> from covder.design import Reflection
        >>> mesh = covder.shapes.icosphere(2)
        >>> pi, distance = Reflection(np.array([0.0, 0.0, 1.0]), 0.0).face_map(mesh)
        >>> pi.shape, bool(distance.max() < 1e-12), bool((pi[pi] == np.arange(320)).all())
        ((320,), True, True)
        """
        from scipy.spatial import cKDTree  # here: it loads scipy.special, rarely needed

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
    ``⟨(x + q)/2, n⟩``. Convergence is linear in the iterations; from the principal
    axes it lands on the exact planes. A ``normal`` started off a plane whose normal
    is not the longest principal axis can drift to the plane normal to that axis (on
    the ellipsoid of axes (1, 0.85, 0.7), 6° off the z plane ends on the x plane):
    the refit favours the direction of largest spread.

    Parameters
    ----------
    mesh : Mesh
        The surface.
    normal : (3,) float64, optional
        A starting normal; default: the best of the three principal axes.
    iterations : int
        Closest-point iterations per start.

    Returns
    -------
    Reflection

    Examples
    --------
    >>> import numpy as np
    >>> import covder
    >>> mesh = covder.shapes.ellipsoid(2)
    >>> R = covder.design.reflection_plane(mesh)  # the ellipsoid's axes are (1, 0.85, 0.7)
    >>> np.abs(R.normal).round(6), bool(abs(R.offset) < 1e-9)
    (array([1., 0., 0.]), True)
    """
    x = mesh.vertices
    c = (mesh.barycenters * mesh.face_areas[:, None]).sum(0) / mesh.total_area
    from scipy.spatial import cKDTree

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
    """The push-forward ``(S V)_f = P_f R V_{π(f)}`` of a face field by a reflection.

    R is the reflection's linear part and π the face map :meth:`Reflection.face_map`.

    Parameters
    ----------
    mesh : Mesh
        The surface (m faces).
    reflection : Reflection
        The mirror.
    V : (m, 3) or (k, m, 3) float64
        A face field, or a stack of them.
    face_map : (m,) int64, optional
        π, to skip its computation.

    Returns
    -------
    (m, 3) or (k, m, 3) float64
        Tangent to the faces, same shape as V.

    Examples
    --------
    Under the mirror z → −z the rotation about z maps to itself, the rotation about
    x changes sign:

    >>> import numpy as np
    >>> import covder
    >>> from covder.design import Reflection, reflect_field
    >>> mesh = covder.shapes.icosphere(2)
    >>> R = Reflection(np.array([0.0, 0.0, 1.0]), 0.0)
    >>> Uz = mesh.project_to_faces(np.cross(mesh.barycenters, [0.0, 0.0, 1.0]))
    >>> Ux = mesh.project_to_faces(np.cross(mesh.barycenters, [1.0, 0.0, 0.0]))
    >>> bool(np.allclose(reflect_field(mesh, R, Uz), Uz))
    True
    >>> bool(np.allclose(reflect_field(mesh, R, Ux), -Ux))
    True
    """
    pi = reflection.face_map(mesh)[0] if face_map is None else face_map
    RV = np.asarray(V)[..., pi, :] @ reflection.matrix.T
    n = mesh.face_normals
    return RV - np.einsum("...fc,fc->...f", RV, n)[..., None] * n


def symmetry_matrix(basis: VectorBasis, reflection: Reflection) -> NDArray[np.float64]:
    """The k × k form of ``∫|V - S V|²`` (exact face sums, no projection).

    ``Q[i, j] = ∫⟨Ψ_i - SΨ_i, Ψ_j - SΨ_j⟩``, the ``symmetry`` term of
    :func:`covder.design.as_gradient_fields`.

    Parameters
    ----------
    basis : VectorBasis
        k fields.
    reflection : Reflection
        The mirror S acts by (:func:`reflect_field`).

    Returns
    -------
    (k, k) float64
        Symmetric PSD; dimensionless per unit ``∫|V|²``: 0 for a symmetric field, 4
        for an antisymmetric one (S V = -V).

    Examples
    --------
    >>> import numpy as np
    >>> import covder
    >>> from covder.design import Reflection, symmetry_matrix
    >>> basis = covder.VectorBasis(covder.shapes.icosphere(2), 8, n_scalar=20)
    >>> Q = symmetry_matrix(basis, Reflection(np.array([0.0, 0.0, 1.0]), 0.0))
    >>> Q.shape, bool(np.allclose(Q, Q.T))
    ((8, 8), True)
    >>> bool(np.linalg.eigvalsh(Q).max() <= 4.0 + 1e-9)
    True
    """
    mesh = basis.mesh
    D = basis.fields - reflect_field(mesh, reflection, basis.fields)
    F = D.reshape(basis.size, -1)
    Q = (F * np.repeat(mesh.face_areas, 3)[None]) @ F.T
    return 0.5 * (Q + Q.T)


# =========================================================================== flow lines
def rotate_into(d: NDArray[np.float64], n_from: NDArray[np.float64],
                 n_to: NDArray[np.float64]) -> NDArray[np.float64]:
    """Rotate vectors by the minimal rotation taking unit ``n_from`` to ``n_to``.

    For two faces sharing an edge this is the unfolding about that edge.

    Parameters
    ----------
    d : (s, 3) float64
        Vectors.
    n_from, n_to : (s, 3) float64
        Unit vectors, one pair per vector.

    Returns
    -------
    (s, 3) float64
        The rotated vectors (same lengths).

    Examples
    --------
    >>> import numpy as np
    >>> from covder.design import rotate_into
    >>> rotate_into(np.array([[1.0, 0.0, 0.0]]), np.array([[0.0, 0.0, 1.0]]),
    ...             np.array([[1.0, 0.0, 0.0]]))
    array([[ 0.,  0., -1.]])
    """
    ax = np.cross(n_from, n_to)
    s = np.linalg.norm(ax, axis=1)
    c = np.einsum("ij,ij->i", n_from, n_to)
    k = ax / np.where(s > 0, s, 1.0)[:, None]
    kd = np.einsum("ij,ij->i", k, d)
    return (d * c[:, None] + np.cross(k, d) * s[:, None]
            + k * (kd * (1 - c))[:, None])
