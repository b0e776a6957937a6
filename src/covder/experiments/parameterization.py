"""Figure 8: local parameterization by commuting fields, the bracket energy and grid lines."""

from __future__ import annotations

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from covder.apps.parameterization import bracket_energy, commuting_field, grid_lines
from covder.core.flowlines import join_polylines
from covder.core.operators import rotate_90
from covder.reduced.basis import ScalarBasis, VectorBasis, as_scalar_basis


def parameterization_experiment(
    basis: VectorBasis,
    U: NDArray[np.float64],
    lams: tuple[float, ...] = (0.0, 1.0, 10.0),
    *,
    seed_face: int | None = None,
    n_lines: int = 6,
    spacing: float | None = None,
    n_scalar_check: int | ScalarBasis | None = 100,
) -> tuple[pd.DataFrame, dict[str, NDArray]]:
    """Figure 8: commuting fields V for each λ, their energies and the flow grid's gap.

    The commuting fields V for each λ in ``lams`` against the baseline V = J U / ‖J U‖
    (U turned by π/2, which has the same orthogonality but does not commute).

    Parameters
    ----------
    basis : VectorBasis
        The basis V is sought in.
    U : (F, 3) ndarray
        The given field.
    lams : tuple of float, optional
        The weights λ of the orthogonality term.
    seed_face : int, optional
        The grid's seed face (default: the face of largest ``|U|`` among those where the last
        λ's ``|V|`` is at least half its maximum).
    n_lines : int, optional
        Grid lines each way of the seed ((2n+1)² grid points).
    spacing : float, optional
        The grid's flow time per step (default ``1.8 h / median |U|``: about two faces).
    n_scalar_check : int, ScalarBasis or None, optional
        The scalar basis of the mesh-level energies (an N_f, built once, or a ScalarBasis
        such as ``basis.scalar`` to skip the eigensolve; None = full resolution).

    Returns
    -------
    rows : pandas.DataFrame
        One per λ, plus ``V = "JU"`` with lam NaN: ``V`` ("commuting" or "JU"), ``lam``,
        ``bracket_energy``, ``inner_energy``, ``energy`` (in the basis),
        ``bracket_energy_mesh``, ``inner_energy_mesh`` (:func:`bracket_energy`),
        ``cos_UV`` (area-weighted mean ``|⟨U, V⟩| / (|U||V|)``), ``grid_gap`` (mean distance
        between the UV and VU grid points over the mean cell size), ``grid_points`` (how
        many of the (2n+1)² points both orders reached).
    arrays : dict of str to ndarray
        ``vertices, faces, U, V`` (of the last λ), ``JU``, ``seed_face``, and per V (tag
        ``lam<λ>`` or ``JU``): ``iso_u_<tag>``, ``iso_v_<tag>`` (polylines joined with NaN
        rows, :func:`covder.flowlines.join_polylines`) with their ``*_faces``, and
        ``grid_uv_<tag>``, ``grid_vu_<tag>``.

    Examples
    --------
    >>> import covder
    >>> from covder.experiments.parameterization import parameterization_experiment
    >>> basis = covder.VectorBasis(covder.shapes.icosphere(1), 10, n_scalar=20)
    >>> rows, arrays = parameterization_experiment(basis, basis.fields[0], (0.0, 1.0),
    ...                                            n_lines=2, n_scalar_check=basis.scalar)
    >>> rows["V"].tolist(), arrays["V"].shape
    (['commuting', 'commuting', 'JU'], (80, 3))
    """
    mesh = basis.mesh
    U = mesh.check_face_field(U, "U")
    n_scalar_check = as_scalar_basis(mesh, n_scalar_check)
    a = mesh.face_areas
    nU = np.linalg.norm(U, axis=1)
    JU = rotate_90(mesh, U)
    JU = JU / np.sqrt(np.sum(a * np.einsum("fc,fc->f", JU, JU)))
    results = [(float(lam), commuting_field(basis, U, float(lam))) for lam in lams]
    V_last = results[-1][1].field
    results.append(("JU", None))
    if seed_face is None:
        nV = np.linalg.norm(V_last, axis=1)
        cand = np.flatnonzero(nV >= 0.5 * nV.max())
        seed_face = int(cand[np.argmax(nU[cand])])
    if spacing is None:
        spacing = 1.8 * mesh.mean_edge_length / float(np.median(nU[nU > 0]))
    rows = []
    arrays: dict[str, NDArray] = {"vertices": mesh.vertices, "faces": mesh.faces, "U": U,
                                  "V": V_last, "JU": JU, "seed_face": np.array(seed_face)}
    for lam, cf in results:
        V = JU if cf is None else cf.field
        # put V on the scale of U in the seed region, so one flow time fits both
        scale = nU[seed_face] / max(np.linalg.norm(V[seed_face]), 1e-300)
        g = grid_lines(mesh, U, V * scale, seed_face, n_lines, spacing)
        be, ie = bracket_energy(mesh, U, V, n_scalar_check)
        cos = np.abs(np.einsum("fc,fc->f", U, V)) / np.maximum(nU * np.linalg.norm(V, axis=1),
                                                                 1e-300)
        both = np.isfinite(g["gap"])
        row = {"V": "JU" if cf is None else "commuting",
               "lam": np.nan if cf is None else lam, "bracket_energy_mesh": be,
               "inner_energy_mesh": ie, "cos_UV": float(np.sum(a * cos) / a.sum()),
               "grid_gap": float(np.nanmean(g["gap"]) / g["cell"]),
               "grid_points": int(both.sum())}
        if cf is not None:
            row.update(bracket_energy=cf.bracket_energy, inner_energy=cf.inner_energy,
                       energy=cf.energy)
        rows.append(row)
        tag = "JU" if cf is None else f"lam{lam:g}"
        for key in ("iso_u", "iso_v"):
            pts, fcs = join_polylines(g[key])
            arrays[f"{key}_{tag}"] = pts
            arrays[f"{key}_{tag}_faces"] = fcs
        arrays[f"grid_uv_{tag}"] = g["grid_uv"]
        arrays[f"grid_vu_{tag}"] = g["grid_vu"]
    return pd.DataFrame(rows), arrays
