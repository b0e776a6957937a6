"""Measures of a flow: steady-state residuals, vorticity histograms, vortex cores and
their tracking, viscous decay rates, eigenvalue groups of the sphere's spectrum."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from covder.apps.fluids.model import VISCOUS_REMOVED
from covder.apps.fluids.projection import CurlProjection
from covder.core.checks import removed_keywords
from covder.core.mesh import Mesh
from covder.reduced.basis import ScalarBasis
from covder.reduced.operators import covariant_derivative


def steady_state_residual(
    projection: CurlProjection, U: NDArray[np.float64]
) -> float:
    """``mean‖P_curl(∇̃_U U)‖ / mean‖U‖`` on the mesh, for any tangent face field.

    The Euler right-hand side of eq. 13 evaluated on the mesh (area-weighted means):
    ∇̃_U U with the projection's scalar basis (:func:`covder.covariant_derivative`,
    following its construction), then P_curl. For U in a vector basis,
    :meth:`FluidModel.rhs` gives the same right-hand side in coefficients.

    Parameters
    ----------
    projection : CurlProjection
        P_curl, with its scalar basis.
    U : (m, 3) float64
        A tangent face field.

    Returns
    -------
    float
        Units 1 / length (per unit ``|U|``).

    Raises
    ------
    ValueError
        When U is not a tangent face field.

    Examples
    --------
    A rotation and a sectoral harmonic flow are steady (to the discretisation):

    >>> import covder
    >>> from covder.fluids import CurlProjection, steady_state_residual
    >>> mesh = covder.shapes.icosphere(2)
    >>> P = CurlProjection(covder.ScalarBasis(mesh, 20))
    >>> bool(steady_state_residual(P, covder.fluids.killing_field(mesh)) < 1e-12)
    True
    >>> bool(steady_state_residual(P, covder.fluids.harmonic_stream_field(mesh, 2)) < 0.01)
    True
    """
    mesh = projection.mesh
    U = mesh.check_face_field(U, "U")
    W = projection.project(covariant_derivative(mesh, U, U, projection.scalar))
    return mean_norm(mesh, W) / mean_norm(mesh, U)


def _clusters(eigenvalues: NDArray[np.float64], rtol: float = 0.05) -> list[tuple[int, int]]:
    """[start, stop) ranges of nearly equal eigenvalues (the sphere's ℓ groups)."""
    out, i = [], 0
    for j in range(1, len(eigenvalues) + 1):
        if j == len(eigenvalues) or eigenvalues[j] - eigenvalues[j - 1] > rtol * max(
            eigenvalues[j], 1e-12
        ):
            out.append((i, j))
            i = j
    return out


def eigenvalue_group(scalar: ScalarBasis, group: int) -> NDArray[np.int64]:
    """Indices of the scalar basis functions in eigenvalue group ``group``.

    Group 0 is the constant; on the unit sphere group ℓ holds the 2ℓ + 1 functions
    of degree ℓ, eigenvalue ≈ ℓ(ℓ + 1). Groups are runs of eigenvalues within 5 %.

    Parameters
    ----------
    scalar : ScalarBasis
        The basis.
    group : int
        The group, ≥ 0.

    Returns
    -------
    (2ℓ + 1,) int64 on the sphere
        Indices into the basis.

    Raises
    ------
    ValueError
        When the group is not complete in the basis (the last one may be cut).

    Examples
    --------
    >>> import covder
    >>> from covder.fluids import eigenvalue_group
    >>> scalar = covder.ScalarBasis(covder.shapes.icosphere(2), 20)
    >>> eigenvalue_group(scalar, 1), eigenvalue_group(scalar, 2)
    (array([1, 2, 3]), array([4, 5, 6, 7, 8]))
    >>> eigenvalue_group(scalar, 4)
    Traceback (most recent call last):
        ...
    ValueError: eigenvalue group 4 is not complete in a basis of 20 functions (4 complete groups)
    """
    groups = _clusters(scalar.eigenvalues)
    if not 0 <= group < len(groups) or (group == len(groups) - 1 and group > 0):
        raise ValueError(f"eigenvalue group {group} is not complete in a basis of "
                         f"{scalar.size} functions ({len(groups) - 1} complete groups)")
    i, j = groups[group]
    return np.arange(i, j)


def vorticity_histogram_distance(
    mesh: Mesh, first: NDArray[np.float64], last: NDArray[np.float64]
) -> tuple[float, float]:
    """The area-weighted Wasserstein-1 distance between the values of two face functions.

    Parameters
    ----------
    mesh : Mesh
        The surface (its face areas are the weights).
    first, last : (m,) float64
        Two face functions (e.g. the vorticity at the first and the last frame).

    Returns
    -------
    distance : float
        W₁, in the units of the functions.
    relative : float
        W₁ over the first function's area-weighted standard deviation (NaN when it
        is constant).

    Examples
    --------
    A shift by 0.1 moves the distribution by 0.1:

    >>> import covder
    >>> from covder.fluids import vorticity_histogram_distance
    >>> mesh = covder.shapes.icosphere(2)
    >>> z = mesh.barycenters[:, 2]
    >>> d, relative = vorticity_histogram_distance(mesh, z, z + 0.1)
    >>> round(d, 6), round(relative, 2)
    (0.1, 0.18)
    """
    from scipy.stats import wasserstein_distance

    a = mesh.face_areas
    d = float(wasserstein_distance(first, last, u_weights=a, v_weights=a))
    mu = a @ first / a.sum()
    spread = float(np.sqrt(a @ (first - mu) ** 2 / a.sum()))
    return d, d / spread if spread > 0 else np.nan


# --------------------------------------------------------------------------- viscosity
@removed_keywords(operator=VISCOUS_REMOVED + " (its rate: ℓ(ℓ+1))")
def viscous_rate_coefficient(degree: int) -> float:
    """Analytic decay rate over ν of a divergence-free mode of degree ℓ on the unit sphere.

    The velocity ``U = J∇Y_ℓ`` (the rotations are ℓ = 1) under ``2 div Def`` (the
    deformation operator, ``-∇*∇ + K_G``: Bochner eigenvalue ``ℓ(ℓ+1) - 1``, Gauss
    curvature 1) decays at ``ℓ(ℓ+1) - 2``. The kinetic energy decays at twice the rate.

    Parameters
    ----------
    degree : int
        ℓ ≥ 1.

    Returns
    -------
    float
        The rate over ν (1 / length²).

    Raises
    ------
    ValueError
        For ``degree < 1``.
    TypeError
        For the removed keyword ``operator=``.

    Examples
    --------
    >>> from covder.fluids import viscous_rate_coefficient
    >>> [viscous_rate_coefficient(ell) for ell in (1, 2, 3)]
    [0.0, 4.0, 10.0]
    """
    ell = int(degree)
    if ell < 1:
        raise ValueError(f"degree must be at least 1; got {degree}")
    return ell * (ell + 1.0) - 2.0


def vorticity_maxima(
    mesh: Mesh,
    vorticity: NDArray,
    radius: float,
    threshold: float = 0.5,
    sign: float = 1.0,
) -> NDArray[np.int64]:
    """Faces of the distinct maxima of ``sign · ω``.

    A face is kept if no face whose barycenter lies within ``radius`` of its own has
    a larger value, its value is at least ``threshold`` times the largest on the
    mesh, and no stronger kept maximum lies within ``radius`` (plateaus count once).
    Two cores closer than ``radius`` count as one.

    Parameters
    ----------
    mesh : Mesh
        The surface.
    vorticity : (m,) float64
        A face function.
    radius : float
        The neighbourhood (length).
    threshold : float
        The fraction of the largest value a maximum must reach.
    sign : float
        +1 for maxima, −1 for minima.

    Returns
    -------
    (n,) int64
        The faces, the strongest first (empty when ``sign · ω`` has no positive
        value).

    Examples
    --------
    z² has its maxima at the two poles:

    >>> import covder
    >>> from covder.fluids import vorticity_maxima
    >>> mesh = covder.shapes.icosphere(2)
    >>> faces = vorticity_maxima(mesh, mesh.barycenters[:, 2] ** 2, 0.5)
    >>> faces.shape, mesh.barycenters[faces, 2].round(2)
    ((2,), array([ 0.97, -0.97]))
    """
    from scipy.spatial import cKDTree

    w = float(np.sign(sign)) * np.asarray(vorticity, dtype=np.float64)
    top = w.max()
    if not top > 0:
        return np.zeros(0, dtype=np.int64)
    bary = mesh.barycenters
    cand = np.flatnonzero(w >= threshold * top)
    cand = cand[np.argsort(-w[cand], kind="stable")]
    # a face below the threshold is below every candidate, so only a candidate can
    # beat one within radius: the pairs of candidates, not a ball of the whole mesh each
    pairs = cKDTree(bary[cand]).query_pairs(radius, output_type="ndarray")
    wc = w[cand]
    beaten = np.zeros(cand.size, dtype=bool)
    i, j = pairs[:, 0], pairs[:, 1]
    beaten[i[wc[j] > wc[i]]] = True
    beaten[j[wc[i] > wc[j]]] = True
    keep: list[int] = []
    for f in cand[~beaten]:
        if keep and np.min(np.linalg.norm(bary[keep] - bary[f], axis=1)) <= radius:
            continue
        keep.append(int(f))
    return np.asarray(keep, dtype=np.int64)


def track_cores(
    mesh: Mesh,
    vorticity: NDArray,
    start_faces: NDArray | list,
    signs: NDArray | list,
    radius: float,
    threshold: float = 0.5,
) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.int64]]:
    """Follow vortex cores as the distinct maxima of the vorticity (merges included).

    In each frame the maxima of ``sign · ω`` are :func:`vorticity_maxima` (``radius``,
    ``threshold``) for each sign; the vortices of that sign are matched one-to-one
    to the maxima nearest their previous positions (the barycenters of
    ``start_faces`` before frame 0; least total distance), and when there are fewer
    maxima than vortices the unmatched ones join the maximum nearest to them: merged
    vortices share one position. A core's position is the centroid of the faces within
    ``radius`` of its maximum, weighted by area times the part of ``sign · ω`` above
    half the peak.

    Parameters
    ----------
    mesh : Mesh
        The surface.
    vorticity : (n_frames, m) float64
        The vorticity of each frame.
    start_faces : (n_vortices,) int
        Where the vortices start.
    signs : (n_vortices,)
        The sign of each vortex's circulation.
    radius : float
        As :func:`vorticity_maxima` (length).
    threshold : float
        As :func:`vorticity_maxima`.

    Returns
    -------
    positions : (n_frames, n_vortices, 3) float64
        The cores' positions.
    peaks : (n_frames, n_vortices) float64
        The signed vorticity at each core's maximum.
    cores : (n_frames,) int64
        The number of distinct maxima the vortices occupy (n_vortices while all are
        apart).

    Examples
    --------
    Two steady "vortices" at the poles of z²:

    >>> import numpy as np
    >>> import covder
    >>> from covder.fluids import track_cores
    >>> mesh = covder.shapes.icosphere(2)
    >>> w = mesh.barycenters[:, 2] ** 2
    >>> start = [int(np.argmax(mesh.barycenters[:, 2])), int(np.argmin(mesh.barycenters[:, 2]))]
    >>> positions, peaks, cores = track_cores(mesh, np.stack([w, w]), start, [1, 1], 0.5)
    >>> positions.shape, cores
    ((2, 2, 3), array([2, 2]))
    >>> positions[0, :, 2].round(2)
    array([ 0.92, -0.92])
    """
    from scipy.optimize import linear_sum_assignment
    from scipy.spatial import cKDTree

    V = np.asarray(vorticity, dtype=np.float64)
    bary = mesh.barycenters
    tree = cKDTree(bary)
    s = np.sign(np.asarray(signs, dtype=np.float64))
    prev = bary[np.asarray(start_faces, dtype=np.int64)].copy()
    n, nv = V.shape[0], prev.shape[0]
    pos, peak = np.empty((n, nv, 3)), np.empty((n, nv))
    cores = np.zeros(n, dtype=np.int64)
    for t in range(n):
        for sg in np.unique(s):
            idx = np.flatnonzero(s == sg)
            mx = vorticity_maxima(mesh, V[t], radius, threshold, sg)
            if mx.size == 0:  # no extremum of this sign: the cores stay where they were
                pos[t, idx], peak[t, idx] = prev[idx], V[t, tree.query(prev[idx])[1]]
                continue
            dist = np.linalg.norm(prev[idx, None] - bary[mx][None], axis=2)
            rows, cols = linear_sum_assignment(dist)
            pick = np.empty(idx.size, dtype=np.int64)
            pick[rows] = cols
            rest = np.setdiff1d(np.arange(idx.size), rows)
            pick[rest] = np.argmin(dist[rest], axis=1)
            cores[t] += np.unique(pick).size
            for j, c in zip(idx, mx[pick], strict=True):
                core = np.asarray(tree.query_ball_point(bary[c], radius), dtype=np.int64)
                wc = sg * V[t, core]
                wc = np.clip(wc - 0.5 * wc.max(), 0, None) * mesh.face_areas[core]
                pos[t, j] = (wc @ bary[core]) / wc.sum() if wc.sum() > 0 else bary[c]
                peak[t, j] = V[t, c]
        prev = pos[t].copy()
    return pos, peak, cores


def merge_events(cores: NDArray, n_vortices: int) -> tuple[int, int]:
    """How often the core count of :func:`track_cores` drops below ``n_vortices``, and comes back.

    The point vortices are apart before frame 0, so fewer cores at frame 0 is a merge.

    Parameters
    ----------
    cores : (n_frames,) int
        The core counts.
    n_vortices : int
        The number of vortices.

    Returns
    -------
    merges : int
    separations : int

    Examples
    --------
    >>> import numpy as np
    >>> from covder.fluids import merge_events
    >>> merge_events(np.array([2, 2, 1, 1, 2, 1]), 2)
    (2, 1)
    """
    apart = np.r_[True, np.asarray(cores) >= n_vortices]
    change = np.diff(apart.astype(np.int64))
    return int(np.sum(change < 0)), int(np.sum(change > 0))


def mean_norm(mesh: Mesh, X: NDArray[np.float64]) -> float:
    """Area-weighted mean of the pointwise norm of a face field, ``∫‖X‖ / area``.

    Parameters
    ----------
    mesh : Mesh
        The surface.
    X : (m, 3) float64
        A face field.

    Returns
    -------
    float
        Units of ``|X|``.

    Examples
    --------
    >>> import covder
    >>> from covder.fluids import mean_norm
    >>> mesh = covder.shapes.icosphere(2)
    >>> round(mean_norm(mesh, 2.0 * mesh.face_normals), 12)
    2.0
    """
    return float(mesh.face_areas @ np.linalg.norm(X, axis=1) / mesh.total_area)
