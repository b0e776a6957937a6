"""Figure 8: local parameterization from commuting flows (Section 4.4).

Given U, find the unit-L² field V in the basis minimising

    E(V) = ∫‖[U, V]‖² + λ ∫⟨U, V⟩²,

then build local coordinates by flowing along U and V. In the basis (coefficients
a of V, action convention) the bracket's coefficients are ``B a`` with
``B = lie_bracket_matrix(basis, U)``, so ``∫‖[U, V]‖² = aᵀ BᵀB a`` (of the bracket's
projection on the basis), and ``∫⟨U, V⟩² = aᵀ Q a`` with
``Q_ij = ∫⟨U, Ψ_i⟩⟨U, Ψ_j⟩`` assembled directly as an area-weighted face sum. V is
the eigenvector of the smallest eigenvalue of ``BᵀB + λ Q``; since [U, U] = 0 the
coefficients of U are (nearly) in the kernel of B, so for λ = 0 the search runs in
the orthogonal complement of U's coefficients. The sign of V is fixed so that
``∫⟨V, J U⟩ ≥ 0`` (V turns from U counter-clockwise).

The flows of U and V commute iff [U, V] = 0, so the grid points
``Φ_V^{j s} Φ_U^{i s}(p)`` and ``Φ_U^{i s} Φ_V^{j s}(p)`` coincide; their distance is
the measured commutator gap of :func:`grid_lines`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
from numpy.typing import NDArray

from covder.core.flowlines import FlowLines, trace
from covder.core.mesh import Mesh
from covder.core.operators import rotate_90
from covder.reduced.basis import ScalarBasis, VectorBasis, as_scalar_basis
from covder.reduced.operators import covariant_derivative, lie_bracket_matrix

__all__ = [
    "CommutingField",
    "commuting_field",
    "inner_product_matrix",
    "bracket_energy",
    "grid_lines",
]


@dataclass
class CommutingField:
    """Result of :func:`commuting_field`.

    Parameters
    ----------
    field : (m, 3) float64
        V, with ``∫‖V‖² = 1``.
    coefficients : (k,) float64
        Its coefficients a in the basis.
    energy : float
        ``bracket_energy + lam * inner_energy``: the minimised value, in the basis.
    bracket_energy : float
        ``aᵀBᵀBa`` (∫‖[U, V]‖² of the bracket's projection on the basis).
    inner_energy : float
        ``aᵀQa`` (∫⟨U, V⟩²).
    eigenvalues : (≤ n_eigenvalues,) float64
        The smallest few eigenvalues of the energy matrix (on the complement of U
        when λ = 0).
    lam : float
        The weight λ used.

    Examples
    --------
    >>> import numpy as np
    >>> import covder
    >>> mesh = covder.shapes.icosphere(2)
    >>> basis = covder.VectorBasis(mesh, 8, n_scalar=20)
    >>> U = mesh.project_to_faces(np.cross(mesh.barycenters, [0.0, 0.0, 1.0]))
    >>> result = covder.parameterization.commuting_field(basis, U)
    >>> type(result).__name__, result.coefficients.shape, result.lam
    ('CommutingField', (8,), 1.0)
    """

    field: NDArray[np.float64]
    coefficients: NDArray[np.float64]
    energy: float
    bracket_energy: float
    inner_energy: float
    eigenvalues: NDArray[np.float64]
    lam: float


def inner_product_matrix(basis: VectorBasis, U: NDArray[np.float64]) -> NDArray[np.float64]:
    """``Q_ij = ∫⟨U, Ψ_i⟩⟨U, Ψ_j⟩``: the orthogonality term of Figure 8 in a basis.

    ``aᵀ Q a = ∫⟨U, V⟩²`` for ``V = Σ a_i Ψ_i``.

    Parameters
    ----------
    basis : VectorBasis
        k orthonormal fields Ψ_i.
    U : (m, 3) float64
        A tangent face field.

    Returns
    -------
    (k, k) float64
        Symmetric PSD; units ``|U|²`` (the Ψ are L²-normalised).

    Examples
    --------
    >>> import numpy as np
    >>> import covder
    >>> from covder.parameterization import inner_product_matrix
    >>> mesh = covder.shapes.icosphere(2)
    >>> basis = covder.VectorBasis(mesh, 8, n_scalar=20)
    >>> U = basis.field(np.linspace(1.0, 2.0, 8))
    >>> Q = inner_product_matrix(basis, U)
    >>> a = np.linspace(-1.0, 1.0, 8)
    >>> V = basis.field(a)
    >>> exact = np.sum(mesh.face_areas * np.einsum("fc,fc->f", U, V) ** 2)
    >>> Q.shape, bool(np.isclose(a @ Q @ a, exact))
    ((8, 8), True)
    """
    H = np.einsum("fc,kfc->fk", U, basis.fields)
    return (H * basis.mesh.face_areas[:, None]).T @ H


def commuting_field(
    basis: VectorBasis, U: NDArray[np.float64], lam: float = 1.0, *, n_eigenvalues: int = 6
) -> CommutingField:
    """The unit field V in ``basis`` minimising ``∫‖[U, V]‖² + λ ∫⟨U, V⟩²`` (Section 4.4, Figure 8).

    The bracket is :func:`covder.lie_bracket_matrix`, which follows the basis's
    construction.

    Parameters
    ----------
    basis : VectorBasis
        Its reduced scalar basis enters through :func:`covder.lie_bracket_matrix`.
    U : (m, 3) float64
        Face field tangent to ``basis.mesh``.
    lam : float >= 0
        Weight of the orthogonality term (units 1 / length², like the bracket
        energy over ``|U|²``). With ``lam = 0`` U itself is excluded (it has zero
        bracket energy): the minimum is taken over V ⟂ U in coefficients.
    n_eigenvalues : int
        How many of the smallest eigenvalues to keep in the result.

    Returns
    -------
    CommutingField
        V (unit L² norm, turning from U counter-clockwise: ``∫⟨V, J U⟩ ≥ 0``), its
        coefficients and energies.

    Raises
    ------
    ValueError
        For something other than a VectorBasis, a U that is not a tangent face
        field, or a negative or non-finite ``lam``.

    Examples
    --------
    The rotation about the z axis commutes with the gradient of z, which is also
    orthogonal to it: the minimum is (nearly) zero, and V is ±∇z / ‖∇z‖.

    >>> import numpy as np
    >>> import covder
    >>> mesh = covder.shapes.icosphere(2)
    >>> basis = covder.VectorBasis(mesh, 8, n_scalar=20)
    >>> U = mesh.project_to_faces(np.cross(mesh.barycenters, [0.0, 0.0, 1.0]))
    >>> result = covder.parameterization.commuting_field(basis, U, lam=1.0)
    >>> result.field.shape, bool(result.energy < 1e-4)
    ((320, 3), True)
    >>> grad_z = mesh.project_to_faces(np.tile([0.0, 0.0, 1.0], (320, 1)))
    >>> cosine = np.sum(mesh.face_areas * np.einsum("fc,fc->f", result.field, grad_z))
    >>> bool(abs(cosine) / np.sqrt(np.sum(mesh.face_areas[:, None] * grad_z**2)) > 0.99)
    True
    """
    if not isinstance(basis, VectorBasis):
        raise ValueError(f"basis must be a covder.VectorBasis; got {type(basis).__name__}")
    U = basis.mesh.check_face_field(U, "U")
    lam = float(lam)
    if not (np.isfinite(lam) and lam >= 0):
        raise ValueError(f"lam must be a finite non-negative number; got {lam}")
    B = lie_bracket_matrix(basis, U)
    Q = inner_product_matrix(basis, U)
    E = B.T @ B + lam * Q
    E = 0.5 * (E + E.T)
    if lam == 0:
        aU = basis.coefficients(U)
        Z = sla.null_space(aU[None, :] / np.linalg.norm(aU))  # (k, k-1) orthonormal
        w, Y = np.linalg.eigh(Z.T @ E @ Z)
        a = Z @ Y[:, 0]
    else:
        w, Y = np.linalg.eigh(E)
        a = Y[:, 0]
    V = basis.field(a)
    if np.sum(basis.mesh.face_areas * np.einsum("fc,fc->f", V, rotate_90(basis.mesh, U))) < 0:
        a, V = -a, -V
    be, ie = float(np.sum((B @ a) ** 2)), float(a @ Q @ a)
    return CommutingField(V, a, be + lam * ie, be, ie, w[:n_eigenvalues], lam)


def bracket_energy(mesh: Mesh, U: NDArray[np.float64], V: NDArray[np.float64],
                   n_scalar: int | ScalarBasis | None = 100) -> tuple[float, float]:
    """Mesh-level energies of a pair, independent of any vector basis.

    ``(∫‖[U, V]‖², ∫⟨U, V⟩²)`` with ``[U, V] = ∇̃_U V - ∇̃_V U``
    (:func:`covder.covariant_derivative`, which follows the scalar basis's
    construction).

    Parameters
    ----------
    mesh : Mesh
        The surface.
    U, V : (m, 3) float64
        Tangent face fields.
    n_scalar : int, ScalarBasis or None
        As in :func:`covder.covariant_derivative`; an integer N_f builds its
        ScalarBasis once for both terms — pass a ScalarBasis to reuse one.

    Returns
    -------
    bracket : float
        ∫‖[U, V]‖², units ``|U|²`` ``|V|²`` / length² · area.
    inner : float
        ∫⟨U, V⟩², units ``|U|²`` ``|V|²`` · area.

    Raises
    ------
    ValueError
        When U or V is not a tangent face field.

    Examples
    --------
    A field commutes with itself; two rotations about different axes do not:

    >>> import numpy as np
    >>> import covder
    >>> from covder.parameterization import bracket_energy
    >>> mesh = covder.shapes.icosphere(2)
    >>> Uz = mesh.project_to_faces(np.cross(mesh.barycenters, [0.0, 0.0, 1.0]))
    >>> Ux = mesh.project_to_faces(np.cross(mesh.barycenters, [1.0, 0.0, 0.0]))
    >>> bracket_energy(mesh, Uz, Uz, 20)[0]
    0.0
    >>> bool(bracket_energy(mesh, Uz, Ux, 20)[0] > 1.0)
    True
    """
    n_scalar = as_scalar_basis(mesh, n_scalar)
    W = covariant_derivative(mesh, U, V, n_scalar) - covariant_derivative(mesh, V, U, n_scalar)
    a = mesh.face_areas
    return (float(np.sum(a * np.einsum("fc,fc->f", W, W))),
            float(np.sum(a * np.einsum("fc,fc->f", U, V) ** 2)))


def _both_ways(mesh: Mesh, X: NDArray, faces: NDArray, points: NDArray, t_max: float,
               max_steps: int) -> tuple[FlowLines, FlowLines]:
    seeds = (np.asarray(faces), np.asarray(points))
    fwd = trace(mesh, X, seeds, None, max_steps, max_time=t_max)
    bwd = trace(mesh, X, seeds, None, max_steps, max_time=t_max, direction=-1.0)
    return fwd, bwd


def _sample_grid(fwd: FlowLines, bwd: FlowLines, n: int, spacing: float
                 ) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
    """Points at times ``i * spacing``, i = -n..n, of each seed's two half-lines:
    faces (s, 2n+1) (-1 where the line stopped early) and points (s, 2n+1, 3)
    (NaN there)."""
    s = len(fwd)
    faces = np.full((s, 2 * n + 1), -1, dtype=np.int64)
    pts = np.full((s, 2 * n + 1, 3), np.nan)
    for q in range(s):
        for lines, sign in ((fwd, 1.0), (bwd, -1.0)):
            reach = abs(lines.times[q][-1])
            ii = np.arange(0 if sign > 0 else 1, n + 1)
            ii = ii[ii * spacing <= reach * (1 + 1e-12)]
            if ii.size == 0:
                continue
            f, p = lines.sample(q, sign * ii * spacing)
            cols = n + (ii if sign > 0 else -ii)
            faces[q, cols] = f
            pts[q, cols] = p
    return faces, pts


def grid_lines(
    mesh: Mesh,
    U: NDArray[np.float64],
    V: NDArray[np.float64],
    seed_face: int,
    n_lines: int = 6,
    spacing: float = 0.1,
    *,
    max_steps: int = 4000,
) -> dict[str, object]:
    """A local (u, v) grid around the barycenter p of ``seed_face`` by flowing.

    ``spacing`` is a flow *time*: grid point (i, j), i, j = -n..n (n = ``n_lines``),
    is ``Φ_V^{j s} Φ_U^{i s}(p)`` ("UV" order: along U first, then V) or
    ``Φ_U^{i s} Φ_V^{j s}(p)`` ("VU" order). The drawn iso-lines are the V flow lines
    through the U-samples of p (iso-u lines) and the U flow lines through the
    V-samples (iso-v lines), each traced for time ``n s`` both ways with
    :func:`covder.flowlines.trace`.

    Parameters
    ----------
    mesh : Mesh
        The surface.
    U, V : (m, 3) float64
        Tangent face fields (the two flows).
    seed_face : int
        The face whose barycenter is the grid's origin.
    n_lines : int
        n ≥ 1: the grid has 2n + 1 points along each direction.
    spacing : float
        The flow time s between grid points (> 0).
    max_steps : int
        Face crossings allowed per traced line.

    Returns
    -------
    dict
        ``iso_u`` and ``iso_v`` (lists of ``(points (n_i, 3), faces (n_i,))``
        polylines), ``grid_uv`` and ``grid_vu`` ((2n+1, 2n+1, 3) arrays, NaN where a
        line stopped early), ``gap`` ((2n+1, 2n+1) distances between the two orders),
        ``cell`` (the mean distance between neighbouring grid points, for scale).

    Raises
    ------
    ValueError
        For a ``seed_face`` outside the mesh, ``n_lines < 1`` or ``spacing ≤ 0``, or
        fields that are not tangent.

    Examples
    --------
    >>> import numpy as np
    >>> import covder
    >>> from covder.parameterization import grid_lines
    >>> mesh = covder.shapes.icosphere(2)
    >>> U = mesh.project_to_faces(np.cross(mesh.barycenters, [0.0, 0.0, 1.0]))
    >>> V = mesh.project_to_faces(np.tile([0.0, 0.0, 1.0], (320, 1)))
    >>> grid = grid_lines(mesh, U, V, 0, n_lines=2, spacing=0.05)
    >>> sorted(grid)
    ['cell', 'gap', 'grid_uv', 'grid_vu', 'iso_u', 'iso_v']
    >>> grid["grid_uv"].shape, grid["gap"].shape
    ((5, 5, 3), (5, 5))
    """
    U = mesh.check_face_field(U, "U")
    V = mesh.check_face_field(V, "V")
    if not 0 <= int(seed_face) < mesh.n_faces:
        raise ValueError(f"seed_face must be in 0..{mesh.n_faces - 1}; got {seed_face}")
    n = int(n_lines)
    if n < 1 or not spacing > 0:
        raise ValueError(f"need n_lines >= 1 and spacing > 0; got {n_lines}, {spacing}")
    T = n * float(spacing)
    p0 = mesh.barycenters[[int(seed_face)]]
    f0 = np.array([int(seed_face)])
    grids = {}
    lines = {}
    for first, second, key, iso in ((U, V, "grid_uv", "iso_u"), (V, U, "grid_vu", "iso_v")):
        a, b = _both_ways(mesh, first, f0, p0, T, max_steps)
        fs, ps = _sample_grid(a, b, n, spacing)  # (1, 2n+1)
        ok = fs[0] >= 0
        out = np.full((2 * n + 1, 2 * n + 1, 3), np.nan)
        polys = []
        if ok.any():
            c, d = _both_ways(mesh, second, fs[0, ok], ps[0, ok], T, max_steps)
            _, qs = _sample_grid(c, d, n, spacing)
            out[ok] = qs
            for q in range(len(c)):
                polys.append((np.concatenate([d.lines[q][::-1], c.lines[q][1:]]),
                              np.concatenate([d.point_faces(q)[::-1], c.point_faces(q)[1:]])))
        grids[key] = out if key == "grid_uv" else out.transpose(1, 0, 2)
        lines[iso] = polys
    g_uv, g_vu = grids["grid_uv"], grids["grid_vu"]
    gap = np.linalg.norm(g_uv - g_vu, axis=2)
    steps = np.concatenate([np.linalg.norm(np.diff(g_uv, axis=0), axis=2).ravel(),
                            np.linalg.norm(np.diff(g_uv, axis=1), axis=2).ravel()])
    cell = float(np.nanmean(steps)) if np.isfinite(steps).any() else np.nan
    return {"iso_u": lines["iso_u"], "iso_v": lines["iso_v"], "grid_uv": g_uv,
            "grid_vu": g_vu, "gap": gap, "cell": cell}


