"""The limitations of Section 5.1 measured: how ∇̃_U V and the parallel transport
Γ̃_{U,t}(V) change when the mesh moves rigidly or bends isometrically.

The paper (Section 5.1, "Limitations"): the covariant derivative is defined through
the embedding, so discretely it is not intrinsic. "For rigid deformations ... If we use
a small number of basis functions ... we lose invariance to rigid transformations.
However, the error introduced by the rigid transformation decreases polynomially in the
number of basis functions. If, on the other hand, we use the full basis in Eq. (9), the
operator will be invariant to rigid transformations ... For isometric deformations,
the averaging operator A introduces some error even when using the full basis (as it
causes averaging of vectors on faces which undergo different rotations), and for a
truncated basis we again have an error which decreases polynomially."

Two experiments, each computing everything twice — on a mesh and on its image, with
every basis recomputed on the image (as a user moving the mesh would):

* :func:`rigid_motion_experiment`: a mesh and its image under a rotation and
  translation ``x ↦ R x + b``; U, V carried by R. Both constructions of the bases
  (the paper's Hodge bases, whose D̃_U uses the paper's face gradient, and the P1
  bases with the exact P1 gradient), at each N_f and at full resolution.
* :func:`isometric_bending_experiment`: a flat strip and the same strip folded along
  its grid columns onto a polygonal cylinder (:func:`rolled_strip`): every triangle
  is congruent to its flat original, so the two piecewise-flat surfaces are exactly
  isometric and the differential is one rotation per face; U, V are carried by it.
  P1 bases (an open mesh), D̃_U with the face gradient of eq. 9 and with the P1
  gradient, at each N_f and at full resolution, on a sequence of grids (h).

The change is the relative L² difference ``‖T X − X'‖ / ‖X‖`` of the field computed
on the moved mesh (X') against the original's carried along (T X). Units: none.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from covder.apps.fullres import FullResolutionOperator
from covder.apps.transport import parallel_transport
from covder.core.measures import l2_norm
from covder.core.mesh import Mesh
from covder.core.operators import directional_derivative
from covder.reduced.basis import ScalarBasis, VectorBasis
from covder.reduced.operators import (
    covariant_derivative,
    nabla_u_matrix,
    reduced_directional_matrix,
)

__all__ = ["rotation_matrix", "moved_mesh", "flat_strip", "rolled_strip", "strip_fields",
           "relative_change", "rigid_motion_experiment", "isometric_bending_experiment"]


def rotation_matrix(axis: Sequence[float], angle: float) -> NDArray[np.float64]:
    """The rotation by ``angle`` about ``axis`` (Rodrigues' formula).

    Parameters
    ----------
    axis : (3,) sequence of float
        The axis (any non-zero length).
    angle : float
        The angle, rad (counter-clockwise about ``axis``).

    Returns
    -------
    (3, 3) ndarray
        An orthogonal matrix of determinant 1.

    Examples
    --------
    >>> import numpy as np
    >>> from covder.experiments.invariance import rotation_matrix
    >>> rotation_matrix((0, 0, 1), np.pi / 2).round(6) + 0.0
    array([[ 0., -1.,  0.],
           [ 1.,  0.,  0.],
           [ 0.,  0.,  1.]])
    """
    a = np.asarray(axis, dtype=np.float64)
    a = a / np.linalg.norm(a)
    K = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * (K @ K)


def moved_mesh(mesh: Mesh, R: NDArray, b: Sequence[float] = (0.0, 0.0, 0.0)) -> Mesh:
    """The image of ``mesh`` under ``x ↦ R x + b`` (same faces).

    Parameters
    ----------
    mesh : Mesh
        The surface.
    R : (3, 3) ndarray
        A rotation.
    b : (3,) sequence of float, optional
        The translation.

    Returns
    -------
    Mesh
        The moved copy.

    Examples
    --------
    >>> import numpy as np
    >>> import covder
    >>> from covder.experiments.invariance import moved_mesh, rotation_matrix
    >>> mesh = covder.shapes.icosphere(1)
    >>> moved = moved_mesh(mesh, rotation_matrix((1, 2, 3), 1.0), (0.3, 0.0, 0.0))
    >>> bool(np.allclose(moved.face_areas, mesh.face_areas))
    True
    """
    return Mesh(mesh.vertices @ np.asarray(R).T + np.asarray(b, dtype=np.float64),
                mesh.faces, closed=mesh.closed)


def _grid_faces(nx: int, ny: int) -> NDArray[np.int64]:
    idx = np.arange((nx + 1) * (ny + 1)).reshape(nx + 1, ny + 1)
    a, b = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel()
    c, d = idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()
    # alternate diagonals (a criss-cross-free, direction-balanced grid)
    flip = ((np.arange(nx)[:, None] + np.arange(ny)[None, :]) % 2).ravel() == 1
    t1 = np.where(flip[:, None], np.stack([a, b, d], 1), np.stack([a, b, c], 1))
    t2 = np.where(flip[:, None], np.stack([b, c, d], 1), np.stack([a, c, d], 1))
    return np.concatenate([t1, t2])


def _columns(n: int, radius: float, arc: float) -> tuple[float, float]:
    """(chord, angle step) of ``n`` grid columns folded onto the cylinder of ``radius``
    over the total angle ``arc``."""
    step = arc / n
    return 2 * radius * math.sin(step / 2), step


def flat_strip(n: int, radius: float = 0.5, arc: float = 1.5 * math.pi,
               aspect: float = 0.5) -> Mesh:
    """The flat strip that :func:`rolled_strip` folds.

    An n × ⌈aspect n⌉ grid of rectangles (alternating diagonals) in the plane z = 0, its
    columns one chord ``2 r sin(arc / 2n)`` wide, its rows of the same spacing. Open mesh.

    Parameters
    ----------
    n : int
        Columns (≥ 2).
    radius : float, optional
        The cylinder's radius r.
    arc : float, optional
        The angle the rolled strip covers, rad.
    aspect : float, optional
        Rows per column.

    Returns
    -------
    Mesh
        2 n ⌈aspect n⌉ triangles.

    Raises
    ------
    ValueError
        If ``n`` < 2.

    Examples
    --------
    >>> from covder.experiments.invariance import flat_strip
    >>> strip = flat_strip(4)
    >>> strip.n_faces, strip.n_vertices
    (16, 15)
    """
    n = int(n)
    if n < 2:
        raise ValueError(f"the strip needs at least 2 columns; got {n}")
    c, _ = _columns(n, radius, arc)
    ny = max(1, int(math.ceil(aspect * n)))
    x = c * np.arange(n + 1)
    y = c * np.arange(ny + 1)
    X, Y = np.meshgrid(x, y, indexing="ij")
    v = np.stack([X.ravel(), Y.ravel(), np.zeros(X.size)], 1)
    return Mesh(v, _grid_faces(n, ny), closed=False)


def rolled_strip(n: int, radius: float = 0.5, arc: float = 1.5 * math.pi,
                 aspect: float = 0.5) -> Mesh:
    """:func:`flat_strip` folded along its grid columns onto a polygonal cylinder.

    The cylinder has ``radius`` (axis along y) and the strip covers the angle ``arc``:
    column k goes to angle ``k · arc / n``. Each grid rectangle stays flat with the same
    side lengths, so every triangle is congruent to its flat original: the two meshes
    are exactly isometric as piecewise-flat surfaces (same faces, edge lengths equal to
    round-off).

    Parameters
    ----------
    n : int
        Columns (≥ 2).
    radius : float, optional
        The cylinder's radius.
    arc : float, optional
        The angle covered, rad.
    aspect : float, optional
        Rows per column.

    Returns
    -------
    Mesh
        The same faces as ``flat_strip(n, radius, arc, aspect)``.

    Raises
    ------
    ValueError
        If ``n`` < 2.

    Examples
    --------
    >>> import numpy as np
    >>> from covder.experiments.invariance import flat_strip, rolled_strip
    >>> bool(np.allclose(rolled_strip(4).face_areas, flat_strip(4).face_areas))
    True
    """
    flat = flat_strip(n, radius, arc, aspect)
    _, step = _columns(int(n), radius, arc)
    ny1 = flat.n_vertices // (int(n) + 1)
    k = np.repeat(np.arange(int(n) + 1), ny1)
    th = step * k
    v = np.stack([radius * np.sin(th), flat.vertices[:, 1], radius * (1 - np.cos(th))], 1)
    return Mesh(v, flat.faces, closed=False)


def face_rotations(flat: Mesh, bent: Mesh) -> NDArray[np.float64]:
    """(m, 3, 3) the differential of an isometry between two meshes with the same faces:
    the rotation taking each flat face's (edge, normal) frame to the bent face's."""
    def frames(mesh: Mesh) -> NDArray:
        e = mesh.vertices[mesh.faces[:, 1]] - mesh.vertices[mesh.faces[:, 0]]
        e /= np.linalg.norm(e, axis=1, keepdims=True)
        n = mesh.face_normals
        return np.stack([e, np.cross(n, e), n], axis=2)

    return np.einsum("fij,fkj->fik", frames(bent), frames(flat))


def strip_fields(mesh: Mesh) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Smooth fields (U, V) on the flat strip, at the barycenters.

    U = J∇ψ with ψ = sin(πx/L) sin(πy/W) (divergence-free, tangent to the boundary),
    V = ∇φ with φ = cos(2πx/L) cos(πy/W) + x y / (L W).

    Parameters
    ----------
    mesh : Mesh
        A :func:`flat_strip`.

    Returns
    -------
    U, V : (F, 3) ndarray
        Face fields in the plane z = 0.

    Examples
    --------
    >>> from covder.experiments.invariance import flat_strip, strip_fields
    >>> U, V = strip_fields(flat_strip(4))
    >>> U.shape, float(abs(U[:, 2]).max())
    ((16, 3), 0.0)
    """
    v = mesh.vertices
    L, W = float(np.ptp(v[:, 0])), float(np.ptp(v[:, 1]))
    x, y = mesh.barycenters[:, 0] - v[:, 0].min(), mesh.barycenters[:, 1] - v[:, 1].min()
    px, py = math.pi / L, math.pi / W
    gpsi = np.stack([px * np.cos(px * x) * np.sin(py * y),
                     py * np.sin(px * x) * np.cos(py * y)], 1)
    U = np.stack([-gpsi[:, 1], gpsi[:, 0], np.zeros_like(x)], 1)
    V = np.stack([-2 * px * np.sin(2 * px * x) * np.cos(py * y) + y / (L * W),
                  -py * np.cos(2 * px * x) * np.sin(py * y) + x / (L * W),
                  np.zeros_like(x)], 1)
    return U, V


def relative_change(mesh: Mesh, carried: NDArray, moved: NDArray) -> float:
    """``‖carried − moved‖ / ‖carried‖``, area-weighted L² on ``mesh``.

    Parameters
    ----------
    mesh : Mesh
        The surface the fields live on (F faces).
    carried, moved : (F, 3) ndarray
        The result carried over from the original mesh and the one computed on the image.

    Returns
    -------
    float
        The relative change.

    Examples
    --------
    >>> import numpy as np
    >>> import covder
    >>> from covder.experiments.invariance import relative_change
    >>> mesh = covder.shapes.icosphere(1)
    >>> round(relative_change(mesh, np.ones((80, 3)), 1.1 * np.ones((80, 3))), 12)
    0.1
    """
    return l2_norm(mesh, carried - moved) / max(l2_norm(mesh, carried), 1e-300)


def _face_directional(scalar: ScalarBasis, U: NDArray) -> NDArray[np.float64]:
    """(N, N) ``Φᵀ A D̃_U Φ`` with the paper's face gradient of eq. 9 whatever the
    basis's construction (for a Hodge basis it is the library's own)."""
    Phi = scalar.functions
    D = directional_derivative(scalar.mesh, U)
    return Phi.T @ (scalar.mesh.face_areas[:, None] * (D @ Phi))


def _own_gradient(scalar: ScalarBasis) -> str:
    """The gradient a basis's operators use: the exact P1 one for a P1 basis, the
    paper's face gradient for a Hodge basis."""
    return "p1" if scalar.construction == "p1" else "face"


def _derivative(mesh: Mesh, U: NDArray, V: NDArray, scalar: ScalarBasis | None,
                gradient: str) -> NDArray[np.float64]:
    """∇̃_U V = P_f Π D̃_U Π V (eq. 10) with the reduced scalar basis Π (None: full
    resolution, eq. 9) and the gradient of D̃_U: the basis's own, or ``"face"``."""
    if scalar is None:
        return covariant_derivative(mesh, U, V, None)
    Dhat = (reduced_directional_matrix(scalar, U) if gradient == _own_gradient(scalar)
            else _face_directional(scalar, U))
    return mesh.project_to_faces(scalar.function(Dhat @ scalar.coefficients(V)))


def _transport(basis: VectorBasis | None, mesh: Mesh, U: NDArray, V: NDArray, t: float,
               gradient: str) -> NDArray[np.float64]:
    """Γ̃_{U,t}(V) in ``basis`` (its scalar basis; the gradient of D̃_U the basis's own,
    or ``"face"``), or at full resolution (``basis`` None: the library's sparse P1
    transport, :class:`~covder.apps.fullres.FullResolutionOperator`)."""
    if basis is None:
        return FullResolutionOperator(mesh, U).transport(V, t)
    if gradient == _own_gradient(basis.scalar):
        C = nabla_u_matrix(basis, U)
    else:  # Σ_c C_cᵀ (Φᵀ A D̃_U Φ) C_c with the face gradient (the paper's eq. 9)
        Cc = basis.component_coefficients()
        Dhat = _face_directional(basis.scalar, U)
        C = sum(Cc[c].T @ Dhat @ Cc[c] for c in range(3))
    return parallel_transport(basis, U, V, t, C=C)


def _full_transport(n: int, quantity: str) -> dict[str, str]:
    """A full-resolution row's discretisation: eq. 9's face gradient for ∇̃_U V, the P1
    vertex operator for the transport."""
    if n:
        return {}
    return {"gradient": "vertex" if quantity == "transport" else "face"}


def _on_both(meshes, Us, Vs, scalars, bases, n: int, t: float, gradient: str
             ) -> tuple[list[NDArray], list[NDArray]]:
    """``([∇̃_U V on each mesh], [Γ̃_{U,t}(V) on each mesh])`` with the first ``n``
    functions of each mesh's scalar basis and its vector basis (``n`` 0: full
    resolution)."""
    sb = [None] * len(meshes) if n == 0 else [s.truncated(n) for s in scalars]
    d = [_derivative(m, u, v, s, gradient)
         for m, u, v, s in zip(meshes, Us, Vs, sb, strict=True)]
    g = [_transport(None if n == 0 else w.with_scalar(s), m, u, v, t, gradient)
         for w, s, m, u, v in zip(bases, sb, meshes, Us, Vs, strict=True)]
    return d, g


def rigid_motion_experiment(
    mesh: Mesh,
    U: NDArray[np.float64],
    V: NDArray[np.float64],
    *,
    n_scalars: Sequence[int] = (25, 50, 100, 200),
    n_vector: int = 100,
    t: float = 1.0,
    constructions: Sequence[str] = ("hodge", "p1"),
    axis: Sequence[float] = (1.0, 2.0, 3.0),
    angle: float = 1.0,
    shift: Sequence[float] = (0.3, -0.2, 0.5),
    label: str = "mesh",
) -> pd.DataFrame:
    """∇̃_U V and Γ̃_{U,t}(V) on ``mesh`` and on its image under a rigid motion.

    The rotation by ``angle`` about ``axis`` followed by the translation ``shift`` (U, V
    carried by the rotation), every basis recomputed on the image.

    Parameters
    ----------
    mesh : Mesh
        The surface.
    U, V : (F, 3) ndarray
        The tangent face fields.
    n_scalars : sequence of int, optional
        The N_f (then 0 = full resolution).
    n_vector : int, optional
        The transport's basis fields.
    t : float, optional
        The transport time.
    constructions : sequence of str, optional
        The bases' constructions ("hodge": the face gradient; "p1": the P1 gradient).
    axis, angle, shift : optional
        The rigid motion.
    label : str, optional
        The surface's name in the rows.

    Returns
    -------
    pandas.DataFrame
        Rows ``deformation="rigid", surface=label, faces, h, construction, gradient,
        n_scalar, n_vector, quantity`` ("covariant_derivative" or "transport"; full
        resolution: eq. 9 for ∇̃_U V, the library's sparse P1 transport for Γ̃, gradient
        "vertex"), ``change`` (:func:`relative_change`), ``magnitude`` (‖X‖ / ‖V‖).

    Examples
    --------
    >>> import covder
    >>> from covder.experiments.invariance import rigid_motion_experiment
    >>> mesh = covder.shapes.icosphere(1)
    >>> U, V = covder.VectorBasis(mesh, 2, n_scalar=10).fields
    >>> table = rigid_motion_experiment(mesh, U, V, n_scalars=(10,), n_vector=6)
    >>> full = table[table.n_scalar == 0]
    >>> len(table), bool((full["change"] < 1e-12).all())  # full resolution is invariant
    (8, True)
    """
    R = rotation_matrix(axis, angle)
    image = moved_mesh(mesh, R, shift)
    U = mesh.check_face_field(U, "U")
    V = mesh.check_face_field(V, "V")
    U2, V2 = U @ R.T, V @ R.T
    rows = []
    n_max = max(int(n) for n in n_scalars)
    for construction in constructions:
        gradient = "face" if construction == "hodge" else "p1"
        S = [ScalarBasis(m, n_max, construction=construction) for m in (mesh, image)]
        W = [VectorBasis(m, n_vector, scalar=s, construction=construction)
             for m, s in zip((mesh, image), S, strict=True)]
        for n in [int(n) for n in n_scalars] + [0]:
            d, g = _on_both((mesh, image), (U, U2), (V, V2), S, W, n, t, gradient)
            base = {"deformation": "rigid", "surface": label, "level": np.nan,
                    "faces": mesh.n_faces, "h": mesh.mean_edge_length,
                    "construction": construction, "gradient": gradient, "n_scalar": n,
                    "n_vector": 0 if n == 0 else int(n_vector)}
            for q, (X, X2) in (("covariant_derivative", d), ("transport", g)):
                rows.append({**base, **_full_transport(n, q), "quantity": q,
                             "change": relative_change(mesh, X @ R.T, X2),
                             "magnitude": l2_norm(mesh, X) / l2_norm(mesh, V)})
    return pd.DataFrame(rows)


def isometric_bending_experiment(
    levels: Sequence[int] = (16, 32, 64),
    *,
    n_scalars: Sequence[int] = (25, 50, 100, 200),
    n_vector: int = 60,
    t: float = 0.5,
    gradients: Sequence[str] = ("face", "p1"),
    radius: float = 0.5,
    arc: float = 1.5 * math.pi,
) -> pd.DataFrame:
    """∇̃_U V and Γ̃_{U,t}(V) on the flat strip and on the same strip rolled onto a cylinder.

    :func:`rolled_strip` is exactly isometric; U and V of :func:`strip_fields` are carried
    by the differential (:func:`face_rotations`). For each grid of ``levels`` columns (h =
    the chord), each N_f of ``n_scalars`` up to 0.4 × the vertices (then 0 = full
    resolution) and each gradient of D̃_U ("face": eq. 9; "p1": the P1 functions' exact
    gradient; full resolution: the face operator only), on P1 bases (Neumann scalar
    functions, tangential fields; the strip is open) computed on each mesh.

    Parameters
    ----------
    levels : sequence of int, optional
        The grids' columns.
    n_scalars : sequence of int, optional
        The N_f.
    n_vector : int, optional
        The transport's basis fields.
    t : float, optional
        The transport time.
    gradients : sequence of str, optional
        "face" and / or "p1".
    radius, arc : float, optional
        The cylinder (:func:`rolled_strip`).

    Returns
    -------
    pandas.DataFrame
        Rows as :func:`rigid_motion_experiment`'s with ``deformation="cylinder"``,
        ``level`` (columns) and ``surface="strip"``.

    Examples
    --------
    >>> from covder.experiments.invariance import isometric_bending_experiment
    >>> table = isometric_bending_experiment((4,), n_scalars=(5,), n_vector=4)
    >>> table[["gradient", "n_scalar", "quantity"]].values.tolist()[:2]
    [['face', 5, 'covariant_derivative'], ['face', 5, 'transport']]
    """
    rows = []
    for level in [int(n) for n in levels]:
        flat, bent = flat_strip(level, radius, arc), rolled_strip(level, radius, arc)
        T = face_rotations(flat, bent)
        U, V = strip_fields(flat)
        U2, V2 = (np.einsum("fij,fj->fi", T, X) for X in (U, V))
        # a P1 basis much beyond half the vertices has face averages that vanish
        # (checkerboard modes): their Gram matrix is singular
        sizes = [int(n) for n in n_scalars if int(n) <= 0.4 * flat.n_vertices]
        n_max = max(sizes)
        S = [ScalarBasis(m, n_max) for m in (flat, bent)]
        W = [VectorBasis(m, n_vector, scalar=s) for m, s in zip((flat, bent), S, strict=True)]
        for n in sizes + [0]:
            for gradient in (gradients if n else ("face",)):
                d, g = _on_both((flat, bent), (U, U2), (V, V2), S, W, n, t, gradient)
                base = {"deformation": "cylinder", "surface": "strip", "level": level,
                        "faces": flat.n_faces, "h": flat.mean_edge_length,
                        "construction": "p1", "gradient": gradient, "n_scalar": n,
                        "n_vector": 0 if n == 0 else int(n_vector)}
                for q, (X, X2) in (("covariant_derivative", d), ("transport", g)):
                    carried = np.einsum("fij,fj->fi", T, X)
                    rows.append({**base, **_full_transport(n, q), "quantity": q,
                                 "change": relative_change(bent, carried, X2),
                                 "magnitude": l2_norm(flat, X) / l2_norm(flat, V)})
    return pd.DataFrame(rows)
