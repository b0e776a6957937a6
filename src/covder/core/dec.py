"""Discrete exterior calculus on a triangle mesh (Hirani 2003; Desbrun et al. 2005).

Primal k-forms live on vertices (k=0), oriented edges (k=1) and faces (k=2); edge
orientation is ``mesh.edges[e] = (a, b)``, a -> b, and faces are oriented by their
vertex order. All matrices are ``scipy.sparse.csr_matrix``.

Two dual constructions are offered:

``"circumcentric"``
    The classical cotan Hodge star ⋆1 = (cot α + cot β) / 2 and Voronoi (mixed,
    Meyer et al. 2003) vertex areas. Second-order accurate on well-shaped meshes,
    but ⋆1 has non-positive entries on edges opposite obtuse angles (real scans),
    which makes the Hodge Laplacians' pencils indefinite.
``"barycentric"``
    Dual edges through face barycenters and edge midpoints, ⋆1 = ``|dual| / |primal|`` > 0
    always, and barycentric vertex areas. Robust on any mesh; first-order.
``"auto"`` (default)
    circumcentric when every cotan weight is positive, barycentric otherwise.
"""

from __future__ import annotations

import logging

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

from covder.core.mesh import Mesh

__all__ = [
    "d0",
    "d1",
    "star0",
    "star1",
    "star2",
    "resolve_dual",
    "laplacian0_pencil",
    "laplacian1_pencil",
    "laplacian2_pencil",
    "hodge_laplacian",
    "barycentric_gradients",
    "whitney_sharp",
    "whitney_sharp_coefficients",
    "cotan_stiffness",
    "p1_pencil",
    "p1_gradient",
    "face_averaging",
    "triangulation_quality",
    "DUALS",
]

log = logging.getLogger(__name__)
DUALS = ("auto", "circumcentric", "barycentric")


def d0(mesh: Mesh) -> sp.csr_matrix:
    """Exterior derivative on 0-forms: (E, V) sparse, ``(d0 φ)_e = φ_b - φ_a``.

    Edge ``e`` runs from ``a`` to ``b`` (``mesh.edges[e] = (a, b)``); each row has one
    -1 and one +1. Dimensionless (a difference of vertex values).

    Parameters
    ----------
    mesh : Mesh
        The triangle mesh (open or closed).

    Returns
    -------
    scipy.sparse.csr_matrix
        (E, V) float64, the signed edge-vertex incidence.

    Examples
    --------
    >>> import numpy as np
    >>> from covder.shapes import icosphere
    >>> from covder.core.dec import d0
    >>> mesh = icosphere(1)
    >>> D0 = d0(mesh)
    >>> D0.shape
    (120, 42)
    >>> bool(np.allclose(D0 @ np.ones(mesh.n_vertices), 0.0))  # constants have no gradient
    True
    """
    e = mesh.edges
    ne = mesh.n_edges
    rows = np.repeat(np.arange(ne), 2)
    cols = e.ravel()
    vals = np.tile([-1.0, 1.0], ne)
    return sp.csr_matrix((vals, (rows, cols)), shape=(ne, mesh.n_vertices))


def d1(mesh: Mesh) -> sp.csr_matrix:
    """Exterior derivative on 1-forms: (F, E) sparse, the signed sum of a face's edge values.

    Row ``f`` holds ``face_edge_signs[f, k]`` at column ``face_edges[f, k]``: +1 where the
    face boundary runs along the edge's orientation. ``d1 @ d0 = 0`` exactly.

    Parameters
    ----------
    mesh : Mesh
        The triangle mesh (open or closed).

    Returns
    -------
    scipy.sparse.csr_matrix
        (F, E) float64 face-edge incidence.

    Examples
    --------
    >>> from covder.shapes import icosphere
    >>> from covder.core.dec import d0, d1
    >>> mesh = icosphere(1)
    >>> D1 = d1(mesh)
    >>> D1.shape
    (80, 120)
    >>> float(abs(D1 @ d0(mesh)).max())  # the boundary of a boundary is zero
    0.0
    """
    m = mesh.n_faces
    rows = np.repeat(np.arange(m), 3)
    return sp.csr_matrix(
        (mesh.face_edge_signs.ravel().astype(np.float64), (rows, mesh.face_edges.ravel())),
        shape=(m, mesh.n_edges),
    )


def _cotan_weights(mesh: Mesh) -> NDArray[np.float64]:
    w = np.zeros(mesh.n_edges)
    np.add.at(w, mesh.face_edges.ravel(), 0.5 * mesh.cotangents.ravel())
    return w


def resolve_dual(mesh: Mesh, dual: str = "auto") -> str:
    """The concrete dual construction ``dual`` stands for on ``mesh``.

    ``"auto"`` becomes ``"circumcentric"`` when every cotan weight ``(cot α + cot β) / 2``
    is positive (above 1e-10 of the largest) and ``"barycentric"`` otherwise (logged);
    the other two are returned unchanged.

    Parameters
    ----------
    mesh : Mesh
        The triangle mesh.
    dual : {"auto", "circumcentric", "barycentric"}, default "auto"
        The requested construction (:data:`DUALS`).

    Returns
    -------
    str
        ``"circumcentric"`` or ``"barycentric"``.

    Raises
    ------
    ValueError
        If ``dual`` is not one of :data:`DUALS`.

    Examples
    --------
    >>> from covder.shapes import icosphere, flipped_sphere
    >>> from covder.core.dec import resolve_dual
    >>> resolve_dual(icosphere(2))  # all faces acute
    'circumcentric'
    >>> resolve_dual(flipped_sphere(2))  # non-Delaunay edges
    'barycentric'
    """
    if dual not in DUALS:
        raise ValueError(f"dual must be one of {DUALS}; got {dual!r}")
    if dual != "auto":
        return dual
    w = _cotan_weights(mesh)
    tol = 1e-10 * np.abs(w).max()
    if np.all(w > tol):
        return "circumcentric"
    log.info(
        "%d of %d edges have non-positive cotan weights: using the barycentric dual",
        int(np.sum(w <= tol)), mesh.n_edges,
    )
    return "barycentric"


def star0(mesh: Mesh, dual: str = "auto") -> sp.dia_matrix:
    """Hodge star on 0-forms: (V, V) diagonal of dual (vertex) areas, units length².

    Circumcentric: the mixed Voronoi areas of Meyer et al. 2003 (Voronoi on non-obtuse
    faces, half / quarter of an obtuse face's area); barycentric: a third of each
    incident face's area. Either way the areas sum to the total area.

    Parameters
    ----------
    mesh : Mesh
        The triangle mesh.
    dual : {"auto", "circumcentric", "barycentric"}, default "auto"
        The dual construction (:func:`resolve_dual`).

    Returns
    -------
    scipy.sparse.dia_matrix
        (V, V) float64 diagonal.

    Raises
    ------
    ValueError
        If ``dual`` is not one of :data:`DUALS`.

    Examples
    --------
    >>> from covder.shapes import icosphere
    >>> from covder.core.dec import star0
    >>> mesh = icosphere(2)
    >>> S0 = star0(mesh)
    >>> S0.shape
    (162, 162)
    >>> bool(abs(S0.diagonal().sum() - mesh.total_area) < 1e-12)
    True
    """
    dual = resolve_dual(mesh, dual)
    a = np.zeros(mesh.n_vertices)
    f = mesh.faces
    if dual == "barycentric":
        np.add.at(a, f.ravel(), np.repeat(mesh.face_areas / 3.0, 3))
    else:
        # mixed Voronoi areas (Meyer et al. 2003): Voronoi on non-obtuse faces
        p = mesh.vertices[f]
        cot = mesh.cotangents
        l2 = np.stack(
            [np.sum((p[:, (k + 2) % 3] - p[:, (k + 1) % 3]) ** 2, axis=1) for k in range(3)], 1
        )
        A = mesh.face_areas
        obtuse = cot < 0
        any_obt = obtuse.any(axis=1)
        for k in range(3):
            # Voronoi part at corner k: edges k->k+1 (opposite k+2) and k->k+2 (opposite k+1)
            vor = (l2[:, (k + 2) % 3] * cot[:, (k + 2) % 3]
                   + l2[:, (k + 1) % 3] * cot[:, (k + 1) % 3]) / 8.0
            val = np.where(any_obt, np.where(obtuse[:, k], A / 2.0, A / 4.0), vor)
            np.add.at(a, f[:, k], val)
    return sp.diags(a)


def star1(mesh: Mesh, dual: str = "auto") -> sp.dia_matrix:
    """Hodge star on 1-forms: (E, E) diagonal of dual/primal edge-length ratios (dimensionless).

    Circumcentric: the cotan weights ``(cot α + cot β) / 2`` (non-positive on edges
    opposite obtuse angles); barycentric: the length of the dual path through the two
    barycenters and the edge midpoint over the edge length (always positive).

    Parameters
    ----------
    mesh : Mesh
        The triangle mesh.
    dual : {"auto", "circumcentric", "barycentric"}, default "auto"
        The dual construction (:func:`resolve_dual`).

    Returns
    -------
    scipy.sparse.dia_matrix
        (E, E) float64 diagonal.

    Raises
    ------
    ValueError
        If ``dual`` is not one of :data:`DUALS`.

    Examples
    --------
    >>> from covder.shapes import icosphere
    >>> from covder.core.dec import star1
    >>> S1 = star1(icosphere(1), "barycentric")
    >>> S1.shape
    (120, 120)
    >>> bool((S1.diagonal() > 0).all())
    True
    """
    dual = resolve_dual(mesh, dual)
    if dual == "circumcentric":
        return sp.diags(_cotan_weights(mesh))
    dl = np.zeros(mesh.n_edges)
    fe = mesh.face_edges.ravel()
    mid = mesh.edge_midpoints[fe]
    bc = np.repeat(mesh.barycenters, 3, axis=0)
    np.add.at(dl, fe, np.linalg.norm(bc - mid, axis=1))
    return sp.diags(dl / mesh.edge_lengths)


def star2(mesh: Mesh) -> sp.dia_matrix:
    """Hodge star on 2-forms: (F, F) diagonal ``1 / area`` (units 1 / length²).

    Parameters
    ----------
    mesh : Mesh
        The triangle mesh.

    Returns
    -------
    scipy.sparse.dia_matrix
        (F, F) float64 diagonal of inverse face areas.

    Examples
    --------
    >>> import numpy as np
    >>> from covder.shapes import icosphere
    >>> from covder.core.dec import star2
    >>> mesh = icosphere(1)
    >>> bool(np.allclose(star2(mesh).diagonal() * mesh.face_areas, 1.0))
    True
    """
    return sp.diags(1.0 / mesh.face_areas)


def laplacian0_pencil(mesh: Mesh, dual: str = "auto") -> tuple[sp.csr_matrix, sp.dia_matrix]:
    """(K0, M0) of the 0-form Hodge Laplacian ``M0⁻¹ K0`` (positive semidefinite convention).

    ``K0 = d0ᵀ ⋆1 d0`` is the cotan stiffness (dimensionless), ``M0 = ⋆0`` the vertex
    areas (length²); the eigenvalues of ``K0 φ = λ M0 φ`` are in 1 / length², 0 for the
    constants.

    Parameters
    ----------
    mesh : Mesh
        The triangle mesh.
    dual : {"auto", "circumcentric", "barycentric"}, default "auto"
        The dual construction (:func:`resolve_dual`).

    Returns
    -------
    K0 : scipy.sparse.csr_matrix
        (V, V) symmetric stiffness.
    M0 : scipy.sparse.dia_matrix
        (V, V) diagonal mass.

    Raises
    ------
    ValueError
        If ``dual`` is not one of :data:`DUALS`.

    Examples
    --------
    >>> import numpy as np
    >>> from covder.shapes import icosphere
    >>> from covder.core.dec import laplacian0_pencil
    >>> K0, M0 = laplacian0_pencil(icosphere(2))
    >>> K0.shape, M0.shape
    ((162, 162), (162, 162))
    >>> bool(np.allclose(K0 @ np.ones(162), 0.0))
    True
    """
    D0 = d0(mesh)
    return (D0.T @ star1(mesh, dual) @ D0).tocsr(), star0(mesh, dual)


def laplacian2_pencil(mesh: Mesh, dual: str = "auto") -> tuple[sp.csr_matrix, sp.dia_matrix]:
    """(K2, M2) of the 2-form Hodge Laplacian written on face *functions* f.

    The 2-form is ``area * f``. ``K2 = d1 ⋆1⁻¹ d1ᵀ``, ``M2 = diag(area)`` (length²); eigenpairs of
    ``K2 f = λ M2 f`` are area-orthonormal face functions, eigenvalues in 1 / length².

    Parameters
    ----------
    mesh : Mesh
        The triangle mesh.
    dual : {"auto", "circumcentric", "barycentric"}, default "auto"
        The dual construction (:func:`resolve_dual`).

    Returns
    -------
    K2 : scipy.sparse.csr_matrix
        (F, F) symmetric stiffness.
    M2 : scipy.sparse.dia_matrix
        (F, F) diagonal of face areas.

    Raises
    ------
    ValueError
        If ``dual`` is not one of :data:`DUALS`.

    Examples
    --------
    >>> import numpy as np
    >>> from covder.shapes import icosphere
    >>> from covder.core.dec import laplacian2_pencil
    >>> K2, M2 = laplacian2_pencil(icosphere(1))
    >>> K2.shape
    (80, 80)
    >>> bool(np.allclose(K2 @ np.ones(80), 0.0))  # d1ᵀ of a constant is zero (closed)
    True
    """
    D1 = d1(mesh)
    s1 = star1(mesh, dual).diagonal()
    return (D1 @ sp.diags(1.0 / s1) @ D1.T).tocsr(), sp.diags(mesh.face_areas)


def laplacian1_pencil(mesh: Mesh, dual: str = "auto") -> tuple[sp.csr_matrix, sp.dia_matrix]:
    """(K1, M1) of the 1-form Hodge Laplacian ``Δ1 = d0 ⋆0⁻¹ d0ᵀ ⋆1 + ⋆1⁻¹ d1ᵀ ⋆2 d1``.

    ``K1 = ⋆1 d0 ⋆0⁻¹ d0ᵀ ⋆1 + d1ᵀ ⋆2 d1`` (symmetric), ``M1 = ⋆1``; its kernel holds
    the 2g harmonic 1-forms (none on a sphere).

    Parameters
    ----------
    mesh : Mesh
        The triangle mesh.
    dual : {"auto", "circumcentric", "barycentric"}, default "auto"
        The dual construction (:func:`resolve_dual`).

    Returns
    -------
    K1 : scipy.sparse.csr_matrix
        (E, E) symmetric stiffness.
    M1 : scipy.sparse.dia_matrix
        (E, E) diagonal, ⋆1.

    Raises
    ------
    ValueError
        If ``dual`` is not one of :data:`DUALS`.

    Examples
    --------
    >>> from covder.shapes import icosphere
    >>> from covder.core.dec import laplacian1_pencil
    >>> K1, M1 = laplacian1_pencil(icosphere(1))
    >>> K1.shape, M1.shape
    ((120, 120), (120, 120))
    >>> bool(abs(K1 - K1.T).max() < 1e-12)
    True
    """
    D0, D1 = d0(mesh), d1(mesh)
    S1 = star1(mesh, dual)
    S0inv = sp.diags(1.0 / star0(mesh, dual).diagonal())
    K = S1 @ D0 @ S0inv @ D0.T @ S1 + D1.T @ star2(mesh) @ D1
    return K.tocsr(), S1


def hodge_laplacian(mesh: Mesh, degree: int, dual: str = "auto") -> sp.csr_matrix:
    """The Hodge Laplacian on primal ``degree``-forms as one sparse matrix ``M⁻¹ K``.

    Positive semidefinite sign, units 1 / length². For degree 2 it acts on face
    functions (2-form divided by area), which is the same operator up to the diagonal
    similarity.

    Parameters
    ----------
    mesh : Mesh
        The triangle mesh.
    degree : {0, 1, 2}
        The form degree (vertices, edges, faces).
    dual : {"auto", "circumcentric", "barycentric"}, default "auto"
        The dual construction (:func:`resolve_dual`).

    Returns
    -------
    scipy.sparse.csr_matrix
        (V, V), (E, E) or (F, F).

    Raises
    ------
    ValueError
        If ``degree`` is not 0, 1 or 2, or ``dual`` is not one of :data:`DUALS`.

    Examples
    --------
    >>> from covder.shapes import icosphere
    >>> from covder.core.dec import hodge_laplacian
    >>> mesh = icosphere(1)
    >>> [hodge_laplacian(mesh, k).shape for k in (0, 1, 2)]
    [(42, 42), (120, 120), (80, 80)]
    """
    pencil = {0: laplacian0_pencil, 1: laplacian1_pencil, 2: laplacian2_pencil}
    if degree not in pencil:
        raise ValueError(f"degree must be 0, 1 or 2; got {degree}")
    K, M = pencil[degree](mesh, dual)
    return (sp.diags(1.0 / M.diagonal()) @ K).tocsr()


def barycentric_gradients(mesh: Mesh) -> NDArray[np.float64]:
    """(m, 3, 3) gradients of the hat functions: ``out[f, k]`` is ∇λ_k of corner k in face f.

    ``∇λ_k = n × e_k / (2 area)`` with ``e_k`` the edge opposite k, counter-clockwise;
    tangent to the face, units 1 / length; the three of a face sum to zero.

    Parameters
    ----------
    mesh : Mesh
        The triangle mesh.

    Returns
    -------
    numpy.ndarray
        (m, 3, 3) float64, ``[face, corner, component]``.

    Examples
    --------
    >>> import numpy as np
    >>> from covder.shapes import icosphere
    >>> from covder.core.dec import barycentric_gradients
    >>> g = barycentric_gradients(icosphere(1))
    >>> g.shape
    (80, 3, 3)
    >>> bool(np.allclose(g.sum(axis=1), 0.0))
    True
    """
    p = mesh.vertices[mesh.faces]
    n = mesh.face_normals
    out = np.empty((mesh.n_faces, 3, 3))
    for k in range(3):
        e = p[:, (k + 2) % 3] - p[:, (k + 1) % 3]
        out[:, k] = np.cross(n, e) / (2.0 * mesh.face_areas[:, None])
    return out


def whitney_sharp_coefficients(mesh: Mesh) -> NDArray[np.float64]:
    """(F, 3, 3) the Whitney sharp face by face.

    Entry ``[f, k, c]`` is component c of the field at face f's barycenter of the unit
    1-form on its edge k (``face_edges[f, k]``, with its orientation).
    :func:`whitney_sharp` assembles these; applying them directly to many 1-forms avoids
    the sparse product's layouts. Units 1 / length.

    Parameters
    ----------
    mesh : Mesh
        The triangle mesh.

    Returns
    -------
    numpy.ndarray
        (F, 3, 3) float64, ``[face, edge of the face, component]``.

    Examples
    --------
    >>> import numpy as np
    >>> from covder.shapes import icosphere
    >>> from covder.core.dec import whitney_sharp, whitney_sharp_coefficients
    >>> mesh = icosphere(1)
    >>> C = whitney_sharp_coefficients(mesh)
    >>> C.shape
    (80, 3, 3)
    >>> w = np.arange(mesh.n_edges, dtype=float)
    >>> X = np.einsum("fkc,fk->fc", C, w[mesh.face_edges])
    >>> bool(np.allclose(X.ravel(), whitney_sharp(mesh) @ w))
    True
    """
    g = barycentric_gradients(mesh)
    out = np.empty((mesh.n_faces, 3, 3))
    for k in range(3):
        a, b = (k + 1) % 3, (k + 2) % 3  # edge opposite k runs a -> b along the face
        out[:, k] = (g[:, b] - g[:, a]) / 3.0 * mesh.face_edge_signs[:, k, None]
    return out


def whitney_sharp(mesh: Mesh) -> sp.csr_matrix:
    """Whitney sharp at barycenters (Fisher et al. 2007, eq. 4): (3F, E) sparse.

    Maps a primal 1-form ω to the face vector field ``Σ_{ij} ω_ij (λ_i∇λ_j - λ_j∇λ_i)``
    evaluated at λ = 1/3; rows ``3 f + c`` hold component c of face f. Exact on d0 φ: it
    gives the gradient of the piecewise-linear φ. Units 1 / length.

    Parameters
    ----------
    mesh : Mesh
        The triangle mesh.

    Returns
    -------
    scipy.sparse.csr_matrix
        (3F, E) float64.

    Examples
    --------
    >>> import numpy as np
    >>> from covder.shapes import icosphere
    >>> from covder.core.dec import d0, p1_gradient, whitney_sharp
    >>> mesh = icosphere(1)
    >>> W = whitney_sharp(mesh)
    >>> W.shape
    (240, 120)
    >>> phi = mesh.vertices[:, 2]
    >>> bool(np.allclose(W @ (d0(mesh) @ phi), p1_gradient(mesh) @ phi))
    True
    """
    C = whitney_sharp_coefficients(mesh)
    m = mesh.n_faces
    rows, cols, vals = [], [], []
    for k in range(3):
        for c in range(3):
            rows.append(3 * np.arange(m) + c)
            cols.append(mesh.face_edges[:, k])
            vals.append(C[:, k, c])
    return sp.csr_matrix(
        (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))),
        shape=(3 * m, mesh.n_edges),
    )


# --------------------------------------------------------------------------- P1 (FEM)
def cotan_stiffness(mesh: Mesh) -> sp.csr_matrix:
    """The cotan Laplacian ``K = d0ᵀ diag(½(cot α + cot β)) d0``: (V, V) sparse, dimensionless.

    The Galerkin stiffness ``K_ij = ∫⟨∇λ_i, ∇λ_j⟩`` of the piecewise-linear hat
    functions. Unlike the circumcentric Hodge star it is a Gram matrix, so it is positive
    semidefinite on every triangulation, negative weights or not; its kernel is the
    constants on a connected surface.

    Parameters
    ----------
    mesh : Mesh
        The triangle mesh.

    Returns
    -------
    scipy.sparse.csr_matrix
        (V, V) float64, symmetric positive semidefinite.

    Examples
    --------
    >>> import numpy as np
    >>> from covder.shapes import flipped_sphere
    >>> from covder.core.dec import cotan_stiffness
    >>> K = cotan_stiffness(flipped_sphere(1))  # has negative cotan weights
    >>> bool(np.linalg.eigvalsh(K.toarray()).min() > -1e-12)
    True
    """
    D0 = d0(mesh)
    return (D0.T @ sp.diags(_cotan_weights(mesh)) @ D0).tocsr()


def p1_pencil(mesh: Mesh) -> tuple[sp.csr_matrix, sp.dia_matrix]:
    """(K, M) of the P1 Laplace–Beltrami eigenproblem ``K φ = λ M φ``.

    The cotan stiffness (:func:`cotan_stiffness`, dimensionless) and the lumped
    barycentric mass (a third of each incident face's area; units length²).
    Eigenvalues in 1 / length².

    Parameters
    ----------
    mesh : Mesh
        The triangle mesh.

    Returns
    -------
    K : scipy.sparse.csr_matrix
        (V, V) stiffness.
    M : scipy.sparse.dia_matrix
        (V, V) diagonal lumped mass.

    Examples
    --------
    >>> import numpy as np
    >>> from covder.shapes import icosphere
    >>> from covder.core.dec import p1_pencil
    >>> K, M = p1_pencil(icosphere(1))
    >>> s = 1.0 / np.sqrt(M.diagonal())  # M is diagonal: K φ = λ M φ made symmetric
    >>> lam = np.linalg.eigvalsh(s[:, None] * K.toarray() * s[None, :])
    >>> bool(abs(lam[0]) < 1e-10), np.round(lam[1:4], 1).tolist()  # ℓ(ℓ + 1) = 2 (ℓ = 1)
    (True, [2.0, 2.0, 2.0])
    """
    return cotan_stiffness(mesh), star0(mesh, "barycentric")


def p1_gradient(mesh: Mesh) -> sp.csr_matrix:
    """Gradient of piecewise-linear vertex functions: (3F, V) sparse, units 1 / length.

    Row ``3 f + c`` is component c of the constant gradient in face f, ``Σ_k φ_k ∇λ_k``.
    Tangent to each face; equals ``whitney_sharp(mesh) @ d0(mesh)``.

    Parameters
    ----------
    mesh : Mesh
        The triangle mesh.

    Returns
    -------
    scipy.sparse.csr_matrix
        (3F, V) float64.

    Examples
    --------
    >>> import numpy as np
    >>> from covder.shapes import icosphere
    >>> from covder.core.dec import p1_gradient
    >>> mesh = icosphere(1)
    >>> G = (p1_gradient(mesh) @ mesh.vertices[:, 0]).reshape(-1, 3)
    >>> G.shape
    (80, 3)
    >>> bool(np.allclose(np.einsum("fc,fc->f", G, mesh.face_normals), 0.0))  # tangent
    True
    """
    g = barycentric_gradients(mesh)  # (m, k, c)
    m = mesh.n_faces
    rows = np.broadcast_to(3 * np.arange(m)[:, None, None] + np.arange(3)[None, None, :],
                           (m, 3, 3))
    cols = np.broadcast_to(mesh.faces[:, :, None], (m, 3, 3))
    return sp.csr_matrix((g.ravel(), (rows.ravel(), cols.ravel())),
                         shape=(3 * m, mesh.n_vertices))


def face_averaging(mesh: Mesh) -> sp.csr_matrix:
    """(F, V) sparse: the mean of a vertex function's three corner values per face.

    That is the P1 function's value at the barycenter and its exact L² projection onto
    face-constant functions. Dimensionless.

    Parameters
    ----------
    mesh : Mesh
        The triangle mesh.

    Returns
    -------
    scipy.sparse.csr_matrix
        (F, V) float64, three entries 1/3 per row.

    Examples
    --------
    >>> import numpy as np
    >>> from covder.shapes import icosphere
    >>> from covder.core.dec import face_averaging
    >>> mesh = icosphere(1)
    >>> A = face_averaging(mesh)
    >>> A.shape
    (80, 42)
    >>> bool(np.allclose(A @ mesh.vertices, mesh.barycenters))
    True
    """
    m = mesh.n_faces
    return sp.csr_matrix((np.full(3 * m, 1.0 / 3.0),
                          (np.repeat(np.arange(m), 3), mesh.faces.ravel())),
                         shape=(m, mesh.n_vertices))


def triangulation_quality(mesh: Mesh) -> dict[str, float]:
    """Angle statistics of a triangulation.

    Parameters
    ----------
    mesh : Mesh
        The triangle mesh.

    Returns
    -------
    dict of str to float
        ``faces``, ``obtuse_fraction`` (faces with an angle > 90°), ``non_delaunay_edges``
        (edges with ``cot α + cot β < 0``, i.e. a negative cotan weight),
        ``nonpositive_cotan_edges`` (``≤ 0``, what :func:`resolve_dual` counts, up to its
        tolerance), ``min_angle_deg``, ``max_angle_deg``, ``area_ratio`` (largest /
        smallest face area).

    Examples
    --------
    >>> from covder.shapes import icosphere
    >>> from covder.core.dec import triangulation_quality
    >>> q = triangulation_quality(icosphere(2))
    >>> q["faces"], q["obtuse_fraction"], q["non_delaunay_edges"]
    (320, 0.0, 0)
    >>> round(q["min_angle_deg"], 1), round(q["max_angle_deg"], 1)
    (54.4, 71.2)
    """
    cot = mesh.cotangents
    w = _cotan_weights(mesh)
    ang = np.degrees(np.arctan2(1.0, cot))  # cot -> angle in (0, 180)
    tol = 1e-10 * np.abs(w).max()
    return {
        "faces": int(mesh.n_faces),
        "obtuse_fraction": float(np.mean(np.any(cot < 0, axis=1))),
        "non_delaunay_edges": int(np.sum(w < 0)),
        "nonpositive_cotan_edges": int(np.sum(w <= tol)),
        "min_angle_deg": float(ang.min()),
        "max_angle_deg": float(ang.max()),
        "area_ratio": float(mesh.face_areas.max() / mesh.face_areas.min()),
    }
