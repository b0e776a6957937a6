"""Parallel transport along the flow of a vector field (Section 4.3, eq. 12).

``Γ_{U,t}(V)(p)`` is the vector ``V(Φ^t_U(p))`` parallel transported along the flow
line of U from ``Φ^t_U(p)`` back to ``p``. Its derivative at t = 0 is ∇_U V (eq. 11),
and the family is a one-parameter group, so ``Γ_{U,t} = exp(t ∇_U)``. Discretely
(eq. 12) ``Γ̃_{U,t} = exp(t ∇̃_U)`` with ∇̃_U the k × k matrix of the covariant
derivative in an orthonormal :class:`~covder.basis.VectorBasis`.

Conventions
-----------
* The matrix exponentiated here is :func:`covder.nabla_u_matrix` in the *action*
  convention: ``C[j, i] = ∫⟨∇̃_U Ψ_i, Ψ_j⟩``, so the coefficients of ∇̃_U V are
  ``C @ a``. The paper's ``R_ij = ∫⟨R(Ψ_i), Ψ_j⟩`` is ``Cᵀ``; exponentiating it
  transports backwards (for a divergence-free U it is close to ``exp(-t C)``) —
  see :func:`transport_sphere_experiment`, whose ``angle_error_transposed`` column
  measures exactly that mistake.
* Sphere reference (do Carmo): for the rotation field ``U = x × w`` (``|w|`` = 1; for
  ``w = e_x`` the paper's ``U = (0, z, -y)``) the flow is the rotation by ``-t``
  about ``w``, the flow lines are the circles ``⟨x, w⟩ = cos θ``, and along an arc of
  angle t a parallel vector turns by ``t cos θ`` against the circle's tangent (its
  geodesic curvature is cot θ, the arc length t sin θ). As U is invariant under its
  flow, ``Γ_{U,t}(U)(p)`` is ``U(p)`` turned by ``-t ⟨p, w⟩`` about the outward normal
  (check: d/dt at 0 gives ``⟨p, w⟩ ∇⟨x, w⟩ = ∇_U U``). At t = 2π this is the
  holonomy ``2π (1 - cos θ)`` of the cap enclosed counter-clockwise by the reversed
  flow line, modulo 2π.

Functions return face fields ``(m, 3)`` float64 tangent to the faces and
coefficient vectors ``(k,)``; time ``t`` is in the units of ``length / |U|``.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from numpy.typing import NDArray

from covder.core.checks import check_time
from covder.core.mesh import Mesh
from covder.core.operators import directional_derivative
from covder.reduced.basis import ScalarBasis, VectorBasis, check_vector_basis
from covder.reduced.operators import nabla_u_matrix, reduced_directional_matrix

__all__ = [
    "METHODS",
    "transport_operator",
    "transport_coefficients",
    "parallel_transport",
    "scalar_derivative_matrix",
    "transport_norm",
    "face_variation",
]

METHODS = ("expm", "expm_multiply")

#: Figure 6 angle errors are averaged over faces with |U| above this (|U| = sin θ on
#: the unit sphere; 0.05 drops the two polar caps of about 0.25 % of the area, where
#: the direction of U, and hence its angle, is undefined at the poles)
DEFAULT_NORM_THRESHOLD = 0.05


def _check_method(method: str) -> str:
    if method not in METHODS:
        raise ValueError(f"method must be one of {', '.join(METHODS)}; got {method!r}")
    return method


def _check_matrix(C: NDArray, k: int) -> NDArray[np.float64]:
    C = np.asarray(C, dtype=np.float64)
    if C.shape != (k, k):
        raise ValueError(f"C must be the ({k}, {k}) matrix of nabla_u_matrix; got {C.shape}")
    return C


# --------------------------------------------------------------------------- transport
def transport_operator(
    basis: VectorBasis, U: NDArray[np.float64], t: float, *, C: NDArray | None = None
) -> NDArray[np.float64]:
    """The discrete parallel transport ``Γ̃_{U,t} = exp(t ∇̃_U)`` (eq. 12) as a dense matrix.

    It acts on coefficient columns (action convention: the coefficients of ``Γ̃ V``
    are ``Γ̃ @ a``); ∇̃_U is :func:`covder.nabla_u_matrix`, which follows the basis's
    construction.

    Parameters
    ----------
    basis : VectorBasis
        k orthonormal fields.
    U : (m, 3) float64
        Face field tangent to ``basis.mesh``.
    t : float
        Flow time, in length / ``|U|``.
    C : (k, k) float64, optional
        A precomputed ``nabla_u_matrix(basis, U)`` (action convention) to skip its
        assembly.

    Returns
    -------
    (k, k) float64
        ``expm(t C)``; orthogonal when C is skew (a Killing U, Lemma 4).

    Raises
    ------
    ValueError
        For something other than a VectorBasis, a non-finite ``t``, a U that is not
        a tangent face field, or a C of the wrong shape.

    Examples
    --------
    Along a rotation of the sphere the transport is an isometry:

    >>> import numpy as np
    >>> import covder
    >>> mesh = covder.shapes.icosphere(2)
    >>> basis = covder.VectorBasis(mesh, 6, n_scalar=20)
    >>> U = mesh.project_to_faces(np.cross(mesh.barycenters, [0.0, 0.0, 1.0]))
    >>> G = covder.transport.transport_operator(basis, U, 1.0)
    >>> G.shape, bool(np.allclose(G.T @ G, np.eye(6)))
    ((6, 6), True)
    """
    check_vector_basis(basis)
    t = check_time(t)
    if C is None:
        C = nabla_u_matrix(basis, basis.mesh.check_face_field(U, "U"))
    C = _check_matrix(C, basis.size)
    return sla.expm(t * C)


def transport_coefficients(
    C: NDArray[np.float64], a: NDArray[np.float64], t: float, method: str = "expm"
) -> NDArray[np.float64]:
    """``exp(t C) a`` for a (k, k) matrix C and coefficients a.

    Parameters
    ----------
    C : (k, k) float64
        Typically :func:`covder.nabla_u_matrix` (action convention).
    a : (k,) float64
        Coefficients in the basis C acts on.
    t : float
        Flow time.
    method : {"expm", "expm_multiply"}
        ``"expm"`` forms the dense exponential (scipy's scaling and squaring),
        ``"expm_multiply"`` only its action (Al-Mohy & Higham 2011), which never
        forms exp(t C).

    Returns
    -------
    (k,) float64
        The transported coefficients.

    Raises
    ------
    ValueError
        For an unknown ``method``, a non-finite ``t`` or a C that is not (k, k).

    Examples
    --------
    >>> import numpy as np
    >>> from covder.transport import transport_coefficients
    >>> C = np.array([[0.0, -1.0], [1.0, 0.0]])  # a rotation generator
    >>> np.round(transport_coefficients(C, np.array([1.0, 0.0]), np.pi / 2), 6) + 0.0
    array([0., 1.])
    >>> b = transport_coefficients(C, np.array([1.0, 0.0]), 1.0, "expm_multiply")
    >>> bool(np.allclose(b, [np.cos(1.0), np.sin(1.0)]))
    True
    """
    method = _check_method(method)
    t = check_time(t)
    a = np.asarray(a, dtype=np.float64)
    C = _check_matrix(C, a.shape[0])
    if method == "expm":
        return sla.expm(t * C) @ a
    return spla.expm_multiply(t * C, a)


def parallel_transport(
    basis: VectorBasis,
    U: NDArray[np.float64],
    V: NDArray[np.float64],
    t: float,
    method: str = "expm",
    *,
    C: NDArray | None = None,
) -> NDArray[np.float64]:
    """Discrete parallel transport ``Γ̃_{U,t}(V) = exp(t ∇̃_U) V`` (eq. 12).

    ∇̃_U is :func:`covder.nabla_u_matrix`, which follows the basis's construction
    (``basis.discretisation``).

    Parameters
    ----------
    basis : VectorBasis
        Orthonormal basis of N_D fields; ∇̃_U is its (N_D, N_D) matrix
        :func:`covder.nabla_u_matrix` (action convention, reduced scalar basis
        ``basis.scalar``).
    U, V : (m, 3) float64
        Face fields tangent to ``basis.mesh`` (checked). V enters through its L²
        projection on the basis (coefficients ``basis.coefficients(V)``).
    t : float
        Flow time (``t = 2π`` is one turn of the unit rotation field).
    method : "expm" or "expm_multiply"
        Dense matrix exponential, or its action on the coefficient vector only.
    C : (N_D, N_D) array, optional
        Precomputed ``nabla_u_matrix(basis, U)``.

    Returns
    -------
    (m, 3) float64
        ``basis.field(exp(t C) a)``, in the span of the basis. It is V carried
        *backwards* along the flow: ``Γ_{U,t}(V)(p)`` is V at ``Φ^t_U(p)``
        transported to p.

    Raises
    ------
    ValueError
        For something other than a VectorBasis, U or V not tangent face fields, a
        non-finite ``t`` or an unknown ``method``.

    Examples
    --------
    Transport along a rotation keeps the L² norm:

    >>> import numpy as np
    >>> import covder
    >>> mesh = covder.shapes.icosphere(2)
    >>> basis = covder.VectorBasis(mesh, 6, n_scalar=20)
    >>> U = mesh.project_to_faces(np.cross(mesh.barycenters, [0.0, 0.0, 1.0]))
    >>> V = basis.field(np.linspace(1.0, 2.0, 6))
    >>> W = covder.parallel_transport(basis, U, V, 1.0)
    >>> W.shape, bool(np.isclose(np.linalg.norm(W), np.linalg.norm(V)))
    ((320, 3), True)
    """
    check_vector_basis(basis)
    mesh = basis.mesh
    V = mesh.check_face_field(V, "V")
    if C is None:
        C = nabla_u_matrix(basis, mesh.check_face_field(U, "U"))
    return basis.field(transport_coefficients(C, basis.coefficients(V), t, method))


def scalar_derivative_matrix(
    mesh: Mesh, U: NDArray[np.float64], scalar: ScalarBasis | None
) -> NDArray[np.float64] | sp.csr_matrix:
    """D̃_U (eq. 9) on face functions, reduced in a ScalarBasis Φ or at full resolution.

    Action convention: the (N_f, N_f) dense ``D̂ = Φᵀ diag(area) D̃_U Φ`` of
    :func:`covder.operators.reduced_directional_matrix` (the basis's own gradient: it
    follows the scalar basis's construction) maps the coefficients ``c`` of f
    (``f = Φ c``) to those of ``Π D̃_U f``.

    Parameters
    ----------
    mesh : Mesh
        The surface.
    U : (m, 3) float64
        A tangent face field.
    scalar : ScalarBasis or None
        The basis Φ; None for the full-resolution operator.

    Returns
    -------
    (N_f, N_f) float64 or sparse (F, F) csr_matrix
        ``D̂``, or with ``scalar=None`` the sparse full-resolution D̃_U itself. Units
        ``|U|`` / length.

    Examples
    --------
    >>> import numpy as np
    >>> import covder
    >>> from covder.transport import scalar_derivative_matrix
    >>> mesh = covder.shapes.icosphere(2)
    >>> U = mesh.project_to_faces(np.cross(mesh.barycenters, [0.0, 0.0, 1.0]))
    >>> scalar_derivative_matrix(mesh, U, covder.ScalarBasis(mesh, 10)).shape
    (10, 10)
    >>> scalar_derivative_matrix(mesh, U, None).shape
    (320, 320)
    """
    if scalar is None:
        return directional_derivative(mesh, U)
    return reduced_directional_matrix(scalar, U)


def transport_norm(
    basis: VectorBasis,
    U: NDArray[np.float64],
    V: NDArray[np.float64],
    t: float,
    method: str = "expm",
    *,
    scalar: ScalarBasis | None | str = "basis",
) -> NDArray[np.float64]:
    """The norm of the transported field, flown separately with D̃_U on functions (Section 4.3).

    Parallel transport keeps lengths, so
    ``|Γ_{U,t}(V)|(p) = |V|(Φ^t_U(p)) = (exp(t D_U) |V|)(p)``. ``|V|`` (a face
    function) is projected on the scalar basis Φ and flown by ``exp(t D̂)``, D̂ from
    :func:`scalar_derivative_matrix` (action convention; the scalar basis's own
    gradient).

    Parameters
    ----------
    basis : VectorBasis
        Its ``scalar`` basis is the default Φ.
    U, V : (m, 3) float64
        Tangent face fields: the flow and the transported field.
    t : float
        Flow time.
    method : {"expm", "expm_multiply"}
        The exponential of D̂ or only its action.
    scalar : "basis", ScalarBasis or None
        ``"basis"`` (default) uses ``basis.scalar``; a ScalarBasis uses that one;
        None the sparse full-resolution D̃_U (``expm_multiply`` only — the dense
        exponential of an F × F matrix is not formed).

    Returns
    -------
    (m,) float64
        The face function ``Φ exp(t D̂) Φᵀ A |V|``, units of ``|V|``.

    Raises
    ------
    ValueError
        For something other than a VectorBasis, a ``scalar`` that is none of the
        three, a scalar basis of another mesh, a non-finite ``t``, an unknown
        ``method`` or fields that are not tangent.

    Examples
    --------
    ``|U|`` of a rotation field is invariant under its own flow (here to the
    resolution of 20 scalar functions):

    >>> import numpy as np
    >>> import covder
    >>> mesh = covder.shapes.icosphere(2)
    >>> basis = covder.VectorBasis(mesh, 6, n_scalar=20)
    >>> U = mesh.project_to_faces(np.cross(mesh.barycenters, [0.0, 0.0, 1.0]))
    >>> n0 = covder.transport.transport_norm(basis, U, U, 0.0)
    >>> n1 = covder.transport.transport_norm(basis, U, U, 1.0)
    >>> n1.shape, round(float(np.linalg.norm(n1 - n0) / np.linalg.norm(n0)), 2)
    ((320,), 0.04)
    """
    check_vector_basis(basis)
    mesh = basis.mesh
    U = mesh.check_face_field(U, "U")
    V = mesh.check_face_field(V, "V")
    t = check_time(t)
    method = _check_method(method)
    sb = basis.scalar if isinstance(scalar, str) and scalar == "basis" else scalar
    if sb is not None and not isinstance(sb, ScalarBasis):
        raise ValueError(f"scalar must be 'basis', a ScalarBasis or None; got {scalar!r}")
    if sb is not None and sb.mesh.n_faces != mesh.n_faces:
        raise ValueError(f"scalar basis has {sb.mesh.n_faces} faces, mesh {mesh.n_faces}")
    f = np.linalg.norm(V, axis=1)
    D = scalar_derivative_matrix(mesh, U, sb)
    if sb is None:
        return spla.expm_multiply(t * D, f)
    c = sb.coefficients(f)
    c = sla.expm(t * D) @ c if method == "expm" else spla.expm_multiply(t * D, c)
    return sb.function(c)


def face_variation(mesh: Mesh, X: NDArray[np.float64], *, intrinsic: bool = True) -> float:
    """Smoothness of a face field: the mean jump across interior edges over the mean norm.

    The mean over interior edges of ``|X_f - R X_g|`` (the two faces of the edge)
    divided by the area-weighted mean of ``|X|``.

    Parameters
    ----------
    mesh : Mesh
        The surface.
    X : (m, 3) float64
        A face field.
    intrinsic : bool
        ``True`` (default): R is the hinge map — the rotation about the shared
        edge that unfolds g onto f's plane (the discrete Levi-Civita connection
        across the edge), so the bending of a bumpy mesh does not count as
        variation; ``False``: R = I (ambient jump).

    Returns
    -------
    float
        Dimensionless; ~ h ``|∇X|`` / ``|X|`` for a smooth field, O(1) for noise.

    Examples
    --------
    A smooth rotation field varies little, random vectors a lot:

    >>> import numpy as np
    >>> import covder
    >>> from covder.transport import face_variation
    >>> mesh = covder.shapes.icosphere(2)
    >>> U = mesh.project_to_faces(np.cross(mesh.barycenters, [0.0, 0.0, 1.0]))
    >>> noise = mesh.project_to_faces(np.random.default_rng(0).normal(size=(320, 3)))
    >>> bool(face_variation(mesh, U) < 0.2 < 1.0 < face_variation(mesh, noise))
    True
    """
    X = np.asarray(X, dtype=np.float64)
    ef = mesh.edge_faces
    keep = np.all(ef >= 0, axis=1)
    f, g = ef[keep, 0], ef[keep, 1]
    Xg = X[g]
    if intrinsic:
        e = mesh.edges[keep]
        d = mesh.vertices[e[:, 1]] - mesh.vertices[e[:, 0]]
        d /= np.linalg.norm(d, axis=1, keepdims=True)
        nf, ng = mesh.face_normals[f], mesh.face_normals[g]
        cos = np.einsum("ij,ij->i", nf, ng)[:, None]
        sin = np.einsum("ij,ij->i", d, np.cross(ng, nf))[:, None]
        Xg = (Xg * cos + np.cross(d, Xg) * sin
              + d * np.einsum("ij,ij->i", d, Xg)[:, None] * (1 - cos))
    jump = np.linalg.norm(X[f] - Xg, axis=1).mean()
    mean_norm = np.sum(mesh.face_areas * np.linalg.norm(X, axis=1)) / mesh.total_area
    return float(jump / mean_norm)




