"""The shape operator from the covariant-derivative machinery (beyond the paper, issue 7).

The Weingarten map is the derivative of the unit normal: ``S(U) = D_U N`` for the
outward normal N (equivalently ``S(U) = -D_U ν`` for the inward normal ν = -N, the
textbook ``-dν``), so that the unit sphere has both principal curvatures +1. The three
ambient components of the face normals are face functions, and the paper's face-based
directional derivative ``D̃_U f = ⟨U, ∇̃f⟩`` with ``∇̃ = ∇ A`` (eq. 9: A averages face
values onto the edges with area weights, ∇ is the Crouzeix–Raviart gradient;
:func:`covder.face_gradient`) applies to them as to the components of a vector field in
eq. 10. Restricted to each face's plane (a 2 × 2 matrix in a face frame) it is the
discrete shape operator; its eigenvalues are the principal curvatures.

Which construction, and why
---------------------------
*Full resolution* (``n_scalar=None``): ``S_f(U) = P_f D̃_U N``. On face f this is
``Σ_k s_k (|e_k| / area_f) ν_k ν_kᵀ`` with ν_k the in-plane outward normal of edge k and
``s_k = ⟨A N (e_k), ν_k⟩`` (the normals of the two faces of an edge are both ⟂ to the
edge, so their average bends only across it): the 2 × 2 matrix is **exactly symmetric**
(measured asymmetry ‖S - Sᵀ‖ / ‖S‖ ≤ 3e-14). It is consistent only where the two
barycenters of an edge straddle its midpoint symmetrically: the area-weighted average
sits at the weighted mean of the barycenters, O(h) off the midpoint along the seams of
the subdivided icosahedron, so the curvature there is O(1) wrong (max error 0.21 on the
unit sphere at every level) and the relative RMSE converges like h^0.5 only
(ellipsoid (1, 0.85, 0.7) levels 3-6: 7.6e-2 → 2.5e-2). Renormalising the averaged
normals changes nothing to first order (2.53e-2 either way at level 6, since
``⟨N, dN⟩ = 0``); circumcentric edge weights (the face normal of a sphere-inscribed
triangle is exact at its circumcenter) give order 2 on the sphere but still h^0.5 on the
ellipsoid (the point where a face normal is exact depends on the anisotropy of the
curvature); vertex normals with P1 gradients gave h^0.5-0.75 (all measured, see the
report of issue 7).

*Reduced* (``n_scalar`` = N_f, the default, Section 5.1 of the paper): the paper's accurate
setting, the same as :func:`covder.covariant_derivative`: project the components of N on
the first N_f eigenfunctions Π, differentiate, project again:
``S(U) = P_f Π(D̃_U Π N)``. The final Π integrates the seam errors against smooth
functions, where they cancel (the full-resolution operator converges weakly); only Π on
both sides helps (Π before only: 2.9e-2 at level 6, like full resolution). With the three
tangential coordinate directions ``E_d = P_f e_d`` (a Parseval frame of every tangent
plane, smooth everywhere) the ambient Jacobian ``J_cd = Π(D̃_{E_d} Π N_c)`` is one smooth
face function per (c, d), and since every tangent U = Σ_d U_d E_d (U_d = ⟨U, e_d⟩),
``S(U) = P_f J U = P_f Σ_d U_d Π(D̃_{E_d} Π N)``: the paper's reduced derivative along the
three smooth directions, combined pointwise, so S is tensorial (function-linear) in U
as a shape operator must be (Π(D̃_U ·) itself is not: Π does not commute with
multiplication by the components of U). This is the construction of the design
energies (:mod:`covder.design`, "the pointwise Jacobian"). Measured on
the ellipsoid with N_f = 200: relative RMSE 1.5e-2 / 4.5e-3 / 1.6e-3 / 8.2e-4 at levels
3-6 (81,920 faces), slope 1.42; on the unit sphere 2.7e-4 at level 6 (slope 2); N_f =
100 floors at 4.6e-3 on the ellipsoid (truncation of N). The 2 × 2 matrix is then no
longer exactly symmetric (ellipsoid level 6: max relative asymmetry 1.2e-4); it is
symmetrised (``(S + Sᵀ) / 2``) and the measured asymmetry is returned.

*Reduced in a P1 basis* (what a P1 :class:`~covder.ScalarBasis` gives; the most accurate on
every mesh measured, so the curvature experiments pass one: ``ScalarBasis(mesh, N_f,
construction="p1")``): the same two-sided projection, but the normal is the
piecewise-linear field of the vertex normals with Max's weights (``N_v ∝ Σ (e_a × e_b) /
(|e_a|² |e_b|²)`` over the corner edge pairs: exact for vertices on a sphere,
:func:`vertex_normals`), projected on the first N_f P1 eigenfunctions, and differentiated
exactly (the constant gradient of each piecewise-linear function,
:func:`covder.dec.p1_gradient`). The face-based construction above represents the
normal by the face normals, which are the surface normal at a point that moves inside
each face with the anisotropy of the curvature (on the torus, across the tube: its
principal curvature across the rings, cos v / (R + r cos v), then has an error floor
that does not fall with N_f); the vertices lie on the surface, so the P1 normal has no
such offset. Measured errors are on the docs' Results page and in
``results/tables/curvature_convergence.csv``, where the face-based reduced variant is
kept as ``covder_face``.

Which variant runs follows the basis (the docs' Conventions page): a Hodge basis gives the
face-based one (face normals, the paper's D̃), a P1 basis the P1 one, None the full
resolution (face normals). The face-based variant in a P1 basis is an ablation
(:func:`covder.experiments.ablations.face_shape_operator`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from covder.core.checks import removed_keywords
from covder.core.dec import face_averaging, p1_gradient
from covder.core.mesh import Mesh, MeshError
from covder.core.operators import face_frames, face_gradient
from covder.reduced.basis import DEFAULT_N_SCALAR, ScalarBasis

__all__ = [
    "ShapeOperator",
    "shape_operator",
    "vertex_normals",
    "normal_jacobian",
]

@dataclass(frozen=True)
class ShapeOperator:
    """Per-face discrete shape operator (:func:`shape_operator`).

    Attributes
    ----------
    matrices : (m, 2, 2) float64
        The symmetrised S in the face frames: ``matrices[f, a, b] = ⟨e_a, S(e_b)⟩``
        (1 / length).
    frames : (m, 2, 3) float64
        The orthonormal frames (e_1, e_2 = n × e_1) of the face planes.
    k1, k2 : (m,) float64
        Principal curvatures, ``k1 >= k2`` (positive on a convex surface with outward
        normals), 1 / length.
    d1, d2 : (m, 3) float64
        Unit principal directions, tangent to the faces, ``d2 = n × d1``; the sign of d1
        makes its largest-magnitude ambient component positive (deterministic);
        arbitrary at umbilics (k1 = k2).
    asymmetry : (m,) float64
        ``|S_12 - S_21| / ‖S‖_F`` per face before symmetrising (dimensionless).
    jacobian : (m, 3, 3) float64
        The ambient Jacobian ``J[f, c, d]`` of the (projected) normal: ``S(U) = P_f J U``.
    n_scalar : int or None
        N_f of the reduced derivative (None: full resolution).

    Parameters
    ----------
    matrices, frames, k1, k2, d1, d2, asymmetry, jacobian, n_scalar
        The attributes above, in this order (a frozen dataclass; usually built by
        :func:`shape_operator` or :meth:`from_jacobian`).

    Examples
    --------
    >>> import covder
    >>> S = covder.shape_operator(covder.shapes.icosphere(2), 20)
    >>> S.matrices.shape, S.k1.shape, S.d1.shape, S.n_scalar
    ((320, 2, 2), (320,), (320, 3), 20)
    >>> bool((S.k1 >= S.k2).all())
    True
    """

    matrices: NDArray[np.float64]
    frames: NDArray[np.float64]
    k1: NDArray[np.float64]
    k2: NDArray[np.float64]
    d1: NDArray[np.float64]
    d2: NDArray[np.float64]
    asymmetry: NDArray[np.float64]
    jacobian: NDArray[np.float64]
    n_scalar: int | None

    @classmethod
    def from_jacobian(cls, mesh: Mesh, J: NDArray[np.float64], frames: NDArray[np.float64],
                      n_scalar: int | None) -> ShapeOperator:
        """The shape operator of the ambient Jacobian of the (projected) normal.

        The 2 × 2 matrices ``⟨e_a, J e_b⟩`` in the face frames, their asymmetry, then
        the eigenpairs of the symmetrised matrices.

        Parameters
        ----------
        mesh : Mesh
            The surface (m faces).
        J : (m, 3, 3) float64
            ``J[f, c, d]``, as :func:`normal_jacobian` returns it (1 / length).
        frames : (m, 2, 3) float64
            Orthonormal face frames (e_1, e_2 = n × e_1).
        n_scalar : int or None
            Recorded as :attr:`n_scalar`.

        Returns
        -------
        ShapeOperator

        Examples
        --------
        The Jacobian of the unit sphere's normal is the tangential projector:

        >>> import numpy as np
        >>> import covder
        >>> from covder.curvature import ShapeOperator
        >>> from covder.core.operators import face_frames
        >>> mesh = covder.shapes.icosphere(1)
        >>> n = mesh.face_normals
        >>> J = np.eye(3) - n[:, :, None] * n[:, None, :]
        >>> S = ShapeOperator.from_jacobian(mesh, J, face_frames(mesh), None)
        >>> bool(np.allclose(S.k1, 1.0) and np.allclose(S.k2, 1.0))
        True
        """
        m = mesh.n_faces
        E = frames
        M = np.einsum("fac,fcd,fbd->fab", E, J, E)  # ⟨e_a, J e_b⟩ = ⟨e_a, S(e_b)⟩
        norm = np.linalg.norm(M, axis=(1, 2))
        asym = np.abs(M[:, 0, 1] - M[:, 1, 0]) / np.where(norm > 0, norm, 1.0)
        M = 0.5 * (M + M.transpose(0, 2, 1))
        w, Q = np.linalg.eigh(M)  # ascending
        k2, k1 = w[:, 0], w[:, 1]
        d1 = np.einsum("fa,fai->fi", Q[:, :, 1], E)
        big = d1[np.arange(m), np.argmax(np.abs(d1), axis=1)]
        d1 = d1 * np.where(big < 0, -1.0, 1.0)[:, None]
        d2 = np.cross(mesh.face_normals, d1)
        return cls(M, E, k1, k2, d1, d2, asym, J, n_scalar)

    @property
    def mean_curvature(self) -> NDArray[np.float64]:
        """H = (k1 + k2) / 2 per face: (m,) float64, 1 / length (1 on the unit sphere).

        Returns
        -------
        (m,) float64

        Examples
        --------
        >>> import numpy as np
        >>> import covder
        >>> S = covder.shape_operator(covder.shapes.icosphere(2), 20)
        >>> bool(np.allclose(S.mean_curvature, 1.0, atol=0.02))
        True
        """
        return 0.5 * (self.k1 + self.k2)

    @property
    def gaussian_curvature(self) -> NDArray[np.float64]:
        """K = k1 k2 per face: (m,) float64, 1 / length² (1 on the unit sphere).

        Returns
        -------
        (m,) float64

        Examples
        --------
        >>> import numpy as np
        >>> import covder
        >>> S = covder.shape_operator(covder.shapes.icosphere(2), 20)
        >>> bool(np.allclose(S.gaussian_curvature, 1.0, atol=0.05))
        True
        """
        return self.k1 * self.k2

    @property
    def tensor(self) -> NDArray[np.float64]:
        """The symmetrised S as an ambient tangent tensor ``Eᵀ S E`` (frame-independent).

        Returns
        -------
        (m, 3, 3) float64
            Symmetric per face; 1 / length.

        Examples
        --------
        >>> import numpy as np
        >>> import covder
        >>> T = covder.shape_operator(covder.shapes.icosphere(2), 20).tensor
        >>> T.shape, bool(np.allclose(T, T.transpose(0, 2, 1)))
        ((320, 3, 3), True)
        """
        E = self.frames
        return np.einsum("fai,fab,fbj->fij", E, self.matrices, E)

    def apply(self, U: NDArray[np.float64]) -> NDArray[np.float64]:
        """S(U) = P_f J U for a tangent face field (unsymmetrised: the derivative of the normal).

        Parameters
        ----------
        U : (m, 3) float64
            A tangent face field.

        Returns
        -------
        (m, 3) float64
            Tangent, units ``|U|`` / length.

        Raises
        ------
        ValueError
            When U is not of shape (m, 3).

        Examples
        --------
        On the unit sphere S is the identity on tangent vectors:

        >>> import numpy as np
        >>> import covder
        >>> mesh = covder.shapes.icosphere(2)
        >>> S = covder.shape_operator(mesh, covder.ScalarBasis(mesh, 20, construction="p1"))
        >>> U = mesh.project_to_faces(np.cross(mesh.barycenters, [0.0, 0.0, 1.0]))
        >>> bool(np.linalg.norm(S.apply(U) - U) < 0.01 * np.linalg.norm(U))
        True
        """
        U = np.asarray(U, dtype=np.float64)
        if U.shape != (self.jacobian.shape[0], 3):
            raise ValueError(f"U must be a face field of shape ({self.jacobian.shape[0]}, 3); "
                             f"got {U.shape}")
        W = np.einsum("fcd,fd->fc", self.jacobian, U)
        n = np.cross(self.frames[:, 0], self.frames[:, 1])
        return W - np.einsum("fc,fc->f", W, n)[:, None] * n


def _scalar_basis(mesh: Mesh, n_scalar: int | ScalarBasis | None) -> ScalarBasis | None:
    if n_scalar is None or isinstance(n_scalar, ScalarBasis):
        if isinstance(n_scalar, ScalarBasis) and n_scalar.mesh.n_faces != mesh.n_faces:
            raise ValueError(f"the scalar basis has {n_scalar.mesh.n_faces} faces, the mesh "
                             f"{mesh.n_faces}")
        return n_scalar
    if not isinstance(n_scalar, (int, np.integer)) or not 1 <= n_scalar <= mesh.n_faces:
        raise ValueError(f"n_scalar must be an integer in 1..{mesh.n_faces}, a ScalarBasis "
                         f"or None; got {n_scalar!r}")
    return ScalarBasis(mesh, int(n_scalar))


def vertex_normals(mesh: Mesh) -> NDArray[np.float64]:
    """Unit outward vertex normals with Max's weights.

    N. Max, "Weights for computing vertex normals from facet normals", 1999:
    ``Σ (e_a × e_b) / (|e_a|² |e_b|²)`` over each vertex's corners, e_a, e_b the
    corner's two edges in the face's order. Exact when the vertex and its neighbours
    lie on a sphere.

    Parameters
    ----------
    mesh : Mesh
        The surface (n vertices).

    Returns
    -------
    (n, 3) float64
        Unit vectors (dimensionless).

    Raises
    ------
    MeshError
        When a vertex normal vanishes (the faces around a vertex cancel: the mesh
        folds onto itself there).

    Examples
    --------
    On an icosphere (vertices on the unit sphere) the normal is the position:

    >>> import numpy as np
    >>> import covder
    >>> from covder.curvature import vertex_normals
    >>> mesh = covder.shapes.icosphere(2)
    >>> N = vertex_normals(mesh)
    >>> N.shape, bool(np.allclose(N, mesh.vertices))
    ((162, 3), True)
    """
    p = mesh.vertices[mesh.faces]
    out = np.zeros((mesh.n_vertices, 3))
    for k in range(3):
        a = p[:, (k + 1) % 3] - p[:, k]
        b = p[:, (k + 2) % 3] - p[:, k]
        w = np.cross(a, b) / (np.einsum("ij,ij->i", a, a) * np.einsum("ij,ij->i", b, b))[:, None]
        np.add.at(out, mesh.faces[:, k], w)
    norm = np.linalg.norm(out, axis=1, keepdims=True)
    if np.any(norm < 1e-300):
        raise MeshError("a vertex normal vanishes (the faces around a vertex cancel); the "
                        "mesh folds onto itself there")
    return out / norm


def normal_jacobian(mesh: Mesh, scalar: ScalarBasis | None) -> NDArray[np.float64]:
    """The ambient Jacobian ``J[f, c, d] = ⟨∇ N_c, e_d⟩`` of the normal, projected on ``scalar``.

    The Jacobian that :func:`shape_operator` restricts, projected on ``scalar`` after
    differentiation. It follows the basis's construction: a P1 basis differentiates
    the P1 field of :func:`vertex_normals` exactly (``Π N`` as a P1 function); a Hodge
    basis, or None (full resolution), the face normals with the paper's face gradient
    (eq. 9).

    Parameters
    ----------
    mesh : Mesh
        The surface (m faces).
    scalar : ScalarBasis or None
        The projection Π; None for full resolution.

    Returns
    -------
    (m, 3, 3) float64
        1 / length.

    Examples
    --------
    On the unit sphere J is close to the tangential projector ``I - n nᵀ``:

    >>> import numpy as np
    >>> import covder
    >>> from covder.curvature import normal_jacobian
    >>> mesh = covder.shapes.icosphere(2)
    >>> J = normal_jacobian(mesh, covder.ScalarBasis(mesh, 20, construction="p1"))
    >>> n = mesh.face_normals
    >>> P = np.eye(3) - n[:, :, None] * n[:, None, :]
    >>> J.shape, bool(np.linalg.norm(J - P) < 0.02 * np.linalg.norm(P))
    ((320, 3, 3), True)
    """
    m = mesh.n_faces
    if scalar is not None and scalar.construction == "p1":
        c = scalar.coefficients(face_averaging(mesh) @ vertex_normals(mesh))
        g = (p1_gradient(mesh) @ scalar.vertex_function(c)).reshape(m, 3, 3)
    else:
        N = mesh.face_normals if scalar is None else scalar.project(mesh.face_normals)
        g = (face_gradient(mesh) @ N).reshape(m, 3, 3)
    J = np.ascontiguousarray(g.transpose(0, 2, 1))  # [f, component c, direction d]
    if scalar is not None:
        J = scalar.project(J.reshape(m, 9)).reshape(m, 3, 3)
    return J


@removed_keywords(
    construction="pass a basis built with it, shape_operator(mesh, ScalarBasis(mesh, n, "
                 "construction='p1'))",
    normals="the normal follows the scalar basis (P1: vertex normals; Hodge or None: face "
            "normals); face normals in a P1 basis: covder.experiments.ablations."
            "face_shape_operator",
    gradient="the gradient follows the scalar basis (P1: exact P1 gradient; Hodge or None: "
             "the paper's face gradient); covder.experiments.ablations.face_shape_operator "
             "is the face-based variant in any basis",
)
def shape_operator(
    mesh: Mesh,
    n_scalar: int | ScalarBasis | None = DEFAULT_N_SCALAR,
    *,
    frame: NDArray[np.float64] | None = None,
) -> ShapeOperator:
    """The discrete shape operator ``S(U) = P_f Π(D_U Π N)`` of a closed mesh, per face.

    It follows the scalar basis's construction (the docs' Discretisations page).

    N is the outward unit normal field, ``D_U f = ⟨U, ∇f⟩`` a directional derivative of
    scalar functions: the construction of eq. 10 applied to the three components of N
    instead of a tangent field, with the scalar basis's own normal and gradient
    (:func:`normal_jacobian`: face normals and the paper's D̃_U for a Hodge basis,
    Max's vertex normals and the exact P1 gradient for a P1 basis). Π is the projection
    on the first N_f eigenfunctions (Section 5.1; identity when ``n_scalar is None``).
    See the module docstring for the variants and their accuracy.

    Parameters
    ----------
    mesh : Mesh
        Closed (the outward normal, and the scalar basis, need it).
    n_scalar : int, ScalarBasis or None, default DEFAULT_N_SCALAR (100)
        N_f (a :class:`~covder.ScalarBasis` of that size is built, its construction
        picked by the mesh, as everywhere), or a prebuilt basis (its size is N_f;
        ``ScalarBasis(mesh, 300, construction="p1")`` is the most accurate on every
        mesh measured), or None for full resolution.
    frame : (m, 3) float64, optional
        A nowhere-zero tangent face field giving e_1 of each face frame (normalised);
        default: each face's first edge. The curvatures and :attr:`ShapeOperator.tensor`
        do not depend on it (to round-off).

    Returns
    -------
    ShapeOperator
        2 × 2 symmetrised matrices, principal curvatures k1 >= k2, directions, mean and
        Gaussian curvature (1 / length, 1 / length²), the measured asymmetry.

    Raises
    ------
    MeshError
        When the mesh is open.
    ValueError
        For a bad ``n_scalar`` or ``frame``.
    TypeError
        For the removed keywords ``construction=``, ``normals=`` and ``gradient=``.

    Examples
    --------
    Both principal curvatures of the unit sphere are 1; a P1 basis (Max's vertex
    normals, the exact P1 gradient) is the more accurate:

    >>> import numpy as np
    >>> import covder
    >>> mesh = covder.shapes.icosphere(2)
    >>> S = covder.shape_operator(mesh, covder.ScalarBasis(mesh, 20, construction="p1"))
    >>> bool(np.allclose(S.k1, 1.0, atol=0.01) and np.allclose(S.k2, 1.0, atol=0.01))
    True
    >>> face_based = covder.shape_operator(mesh, 20)  # a Hodge basis: face normals
    >>> bool(np.allclose(face_based.mean_curvature, 1.0, atol=0.02))
    True
    """
    if not isinstance(mesh, Mesh):
        raise ValueError(f"mesh must be a covder.Mesh; got {type(mesh).__name__}")
    if not mesh.closed:
        raise MeshError("shape_operator needs a closed mesh (outward normals, and a "
                        "projection of the normal with no boundary condition: in a Neumann "
                        "basis it is 9 % off at the rim of a hemisphere); this one was "
                        "built with closed=False")
    E = face_frames(mesh, frame)
    sb = _scalar_basis(mesh, n_scalar)
    return ShapeOperator.from_jacobian(mesh, normal_jacobian(mesh, sb), E,
                                       None if sb is None else sb.size)
