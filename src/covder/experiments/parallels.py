"""Figure 2: constant-norm fields around a surface of revolution and their ∇_U U, against
the exact geodesic curvature of the parallels (:mod:`covder.shapes.revolution`)."""

from __future__ import annotations

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from covder.core.flowlines import seed_faces, trace_both_ways
from covder.core.mesh import Mesh
from covder.reduced.basis import DEFAULT_N_SCALAR, ScalarBasis, VectorBasis
from covder.reduced.operators import covariant_derivative
from covder.shapes.analytic import around_field, revolution_reference
from covder.shapes.revolution import Profile, wavy_profile


def _as_scalar(mesh: Mesh, basis) -> ScalarBasis | None:
    if isinstance(basis, VectorBasis):
        return basis.scalar
    if isinstance(basis, ScalarBasis) or basis is None:
        return basis
    if isinstance(basis, (int, np.integer)):
        return ScalarBasis(mesh, int(basis))
    raise ValueError(f"basis_or_scalar must be a VectorBasis, ScalarBasis, int or None; got "
                     f"{type(basis).__name__}")


def geodesic_parallels_experiment(
    mesh: Mesh,
    basis_or_scalar: VectorBasis | ScalarBasis | int | None = DEFAULT_N_SCALAR,
    profile: Profile | None = None,
    *,
    cap: float = 0.15,
    n_lines: int = 300,
    seed: int = 0,
) -> tuple[pd.DataFrame, dict[str, NDArray]]:
    """Figure 2: ‖∇̃_U U‖ for U = :func:`around_field` against the exact geodesic curvature.

    The faces a geodesic parallel crosses (their vertices' heights straddle it) are "on"
    it; faces within ``cap`` (in z) of a pole are left out of every statistic (U is
    singular at the poles, ‖∇_U U‖ → ∞).

    Parameters
    ----------
    mesh : Mesh
        A surface of revolution about z (``covder.shapes.make("revolution", level)``).
    basis_or_scalar : VectorBasis, ScalarBasis, int or None, optional
        The reduced directional derivative's scalar basis (a ScalarBasis, its size N_f, a
        VectorBasis whose ``scalar`` is used, or None for full resolution).
    profile : Profile, optional
        The profile the mesh was built from (default :func:`wavy_profile`).
    cap : float, optional
        The polar caps left out, in z.
    n_lines : int, optional
        Flow lines of ∇̃_U U drawn.
    seed : int, optional
        The flow lines' seeds' seed.

    Returns
    -------
    rows : pandas.DataFrame
        One per region ("geodesic <z>" for each geodesic parallel, "geodesic" for all of
        them, "elsewhere", "all"): ``faces`` (count), ``mean_ours``, ``mean_exact``
        (area-weighted means of ‖∇̃_U U‖ and of the exact norm), ``rmse_norm`` (of the
        norm difference), ``rel_rmse_vector`` (RMSE of the vector difference over the
        RMSE of the exact field on all faces), and ``mean_cos_UW`` (mean ``|⟨U, ∇̃_U U⟩|`` /
        ‖∇̃_U U‖, 0 when orthogonal), plus ``n_scalar`` and ``total_faces``.
    arrays : dict of str to ndarray
        ``vertices, faces, U, ours, exact, ours_norm, exact_norm, geodesic_z, geodesic_r,
        keep``, and ``lines``, ``lines_faces``: ``n_lines`` flow lines of ∇̃_U U (both
        ways from area-uniform seeds, :func:`covder.flowlines.trace_both_ways`).

    Raises
    ------
    ValueError
        If ``basis_or_scalar`` is of another type.

    Examples
    --------
    >>> import covder
    >>> from covder.experiments.parallels import geodesic_parallels_experiment
    >>> mesh = covder.shapes.make("revolution", 1)
    >>> rows, arrays = geodesic_parallels_experiment(mesh, 20, n_lines=5)
    >>> rows["region"].tolist()[-3:], int(rows["total_faces"].iloc[0])
    (['geodesic', 'elsewhere', 'all'], 36)
    """
    profile = wavy_profile() if profile is None else profile
    sb = _as_scalar(mesh, basis_or_scalar)
    U = around_field(mesh)
    W = covariant_derivative(mesh, U, U, n_scalar=sb)
    exact, k = revolution_reference(mesh, profile)
    ours = np.linalg.norm(W, axis=1)
    z = mesh.barycenters[:, 2]
    zg = profile.geodesic_heights()
    vz = mesh.vertices[mesh.faces][:, :, 2]
    keep = (z > profile.z0 + cap) & (z < profile.z1 - cap)
    a = mesh.face_areas
    near = np.zeros(mesh.n_faces, dtype=bool)
    regions = []
    for g in zg:
        sel = keep & (vz.min(axis=1) <= g) & (vz.max(axis=1) >= g)
        near |= sel
        regions.append((f"geodesic z={g:+.3f}", sel))
    regions += [("geodesic", near), ("elsewhere", keep & ~near), ("all", keep)]
    scale = np.sqrt(np.sum(a[keep] * np.sum(exact[keep] ** 2, 1)) / a[keep].sum())
    cosUW = np.abs(np.einsum("ij,ij->i", U, W)) / np.maximum(ours, 1e-300)
    rows = []
    for name, sel in regions:
        w = a[sel] / a[sel].sum()
        rows.append({
            "region": name, "faces": int(sel.sum()), "total_faces": mesh.n_faces,
            "n_scalar": 0 if sb is None else sb.size,
            "mean_ours": float(w @ ours[sel]), "mean_exact": float(w @ k[sel]),
            "rmse_norm": float(np.sqrt(w @ (ours[sel] - k[sel]) ** 2)),
            "rel_rmse_vector": float(np.sqrt(w @ np.sum((W[sel] - exact[sel]) ** 2, 1))
                                     / scale),
            "mean_cos_UW": float(w @ cosUW[sel]),
        })
    arrays = {"vertices": mesh.vertices, "faces": mesh.faces, "U": U, "ours": W,
              "exact": exact, "ours_norm": ours, "exact_norm": k, "geodesic_z": zg,
              "geodesic_r": profile.r(zg), "keep": keep}
    seeds = seed_faces(mesh, n_lines, seed)
    seeds = seeds[keep[seeds]]
    arrays["lines"], arrays["lines_faces"] = trace_both_ways(mesh, W, seeds, None, 400)
    return pd.DataFrame(rows), arrays
