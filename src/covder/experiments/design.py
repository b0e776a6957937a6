"""The design figures' experiments: the sphere's Dirichlet energies (Figure 12), Killing
fields (Figure 5), smoothest fields (Figure 11), the Oloid's constant-norm fields
(Figure 9) and reflective symmetry (Figure 10); the design meshes and saved bases."""

from __future__ import annotations

import logging

import numpy as np
import pandas as pd
import scipy.linalg as sla
from numpy.typing import NDArray

from covder.apps.design import (
    as_gradient_fields,
    constant_norm_fields,
    geodesic_curvature,
    killing_fields,
    norm_deviation,
    reflection_plane,
    smoothest_fields,
    symmetry_matrix,
)
from covder.apps.transport import face_variation
from covder.core.flowlines import join_polylines, seed_faces, trace, trace_both_ways
from covder.core.io import load_mesh
from covder.core.mesh import Mesh
from covder.core.operators import rotate_90
from covder.core.progress import track
from covder.experiments import peers as peer_mod
from covder.experiments.ablations import operator_energy_matrices
from covder.reduced.basis import ScalarBasis, VectorBasis
from covder.reduced.energies import (
    EnergyMatrices,
    bochner_energy_matrices,
    energy_matrices,
    field_energies,
)
from covder.shapes import oloid

#: the energy forms the design configs name (``design.shapes.<shape>.energy``)
ENERGY_FORMS = {"pointwise": energy_matrices, "bochner": bochner_energy_matrices}


def energy_forms(basis: VectorBasis, energy: str = "pointwise"):
    """The design energies of ``basis`` in the form a design config names.

    Parameters
    ----------
    basis : VectorBasis
        The basis the energies are quadratic forms on.
    energy : {"pointwise", "bochner"}, optional
        :data:`ENERGY_FORMS`: the reduced ambient Jacobian, or the P1 bases' Bochner form.

    Returns
    -------
    EnergyMatrices
        The (k, k) forms ``dirichlet``, ``killing``, ``antisymmetric``, ``represented``
        (:class:`~covder.design.EnergyMatrices`).

    Raises
    ------
    ValueError
        If ``energy`` is not a name of :data:`ENERGY_FORMS`.

    Examples
    --------
    >>> import covder
    >>> from covder.experiments.design import energy_forms
    >>> basis = covder.VectorBasis(covder.shapes.icosphere(1), 10, n_scalar=40)
    >>> energy_forms(basis).dirichlet.shape
    (10, 10)
    """
    if energy not in ENERGY_FORMS:
        raise ValueError(f"energy must be one of {', '.join(ENERGY_FORMS)}; got {energy!r}")
    return ENERGY_FORMS[energy](basis)


#: the paper's smallest Dirichlet energy on the unit sphere (Section 5.2)
PAPER_ENERGY = 0.9515

log = logging.getLogger(__name__)


#: the paper's value for Knöppel et al. [2013] on the same sphere
PAPER_KNOPPEL_ENERGY = 1.0017


def load_design_basis(
    mesh_path, scalar_path, vector_path, n_fields: int, n_scalar: int | None = None,
) -> tuple[Mesh, ScalarBasis, VectorBasis]:
    """``(mesh, scalar, basis)`` for a design experiment from saved files.

    The mesh, the scalar basis (all of it is returned), and the saved vector basis
    truncated to ``n_fields`` and re-bound to the first ``n_scalar`` scalar functions
    (default: all; the N_f saved with the vector basis is not used — the fields do not
    depend on it).

    Parameters
    ----------
    mesh_path, scalar_path, vector_path : str or os.PathLike
        The mesh file and the saved bases (:meth:`ScalarBasis.save`, :meth:`VectorBasis.save`).
    n_fields : int
        The vector basis's size after truncation.
    n_scalar : int, optional
        The scalar functions the vector basis uses (default: all saved).

    Returns
    -------
    mesh : Mesh
    scalar : ScalarBasis
        The whole saved scalar basis.
    basis : VectorBasis
        ``n_fields`` fields bound to ``n_scalar`` scalar functions.

    Raises
    ------
    ValueError
        If the saved vector basis has fewer than ``n_fields`` fields.

    Examples
    --------
    >>> import os, tempfile
    >>> import covder
    >>> from covder.experiments.design import load_design_basis
    >>> mesh = covder.shapes.icosphere(1)
    >>> basis = covder.VectorBasis(mesh, 10, n_scalar=20)
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     paths = [os.path.join(tmp, name) for name in ("m.ply", "s.npz", "v.npz")]
    ...     covder.save_mesh(mesh, paths[0])
    ...     basis.scalar.save(paths[1])
    ...     basis.save(paths[2])
    ...     _, scalar, loaded = load_design_basis(*paths, 6, n_scalar=12)
    >>> scalar.size, loaded.size, loaded.n_scalar
    (20, 6, 12)
    """

    mesh = load_mesh(mesh_path)
    scalar = ScalarBasis.load(mesh, scalar_path)
    vector = VectorBasis.load(mesh, vector_path)
    if n_fields > vector.size:
        raise ValueError(f"{vector_path}: {vector.size} fields, {n_fields} requested")
    sb = scalar if n_scalar is None else scalar.truncated(int(n_scalar))
    return mesh, scalar, vector.with_scalar(sb).truncated(int(n_fields))


# =========================================================================== experiments
def _random_unit_energy(E: NDArray[np.float64], seed: int) -> float:
    """Energy of a random unit-L² field of the basis (normal coefficients, seeded)."""
    a = np.random.default_rng(seed).normal(size=E.shape[0])
    a /= np.linalg.norm(a)
    return float(a @ E @ a)


def sphere_dirichlet_experiment(
    mesh: Mesh, basis: VectorBasis, level: int, *, count: int = 7,
    operator_fields: int = 100, n_scalars: tuple[int, ...] = (),
    scalar: ScalarBasis | None = None, peers: tuple[str, ...] = ("potpourri3d", "lagrange"),
) -> tuple[pd.DataFrame, pd.DataFrame, dict[str, NDArray]]:
    """Figure 12 on one unit-sphere level: our smoothest field beside the peers'.

    A peer's "ours" value is the phase average ``(E(V) + E(JV)) / 2`` of its unit field
    V and the quarter-turn JV (its own energy is phase invariant; ours differs slightly
    between the Killing and gradient triplets).

    Parameters
    ----------
    mesh : Mesh
        A unit-sphere mesh.
    basis : VectorBasis
        The design basis (with a scalar basis).
    level : int
        The mesh's level (written in the row).
    count : int, optional
        How many smoothest fields (the 7th is ``ours_second``, analytic 5).
    operator_fields : int, optional
        Fields of the paper-style rescaled Hilbert–Schmidt minimum ``ours_operator``
        (0 skips it).
    n_scalars : tuple of int, optional
        The N_f of the sweep (re-projections of ``scalar``).
    scalar : ScalarBasis, optional
        The scalar basis of the sweep (at least as large as ``n_scalars``).
    peers : tuple of str, optional
        Which of "potpourri3d" and "lagrange" to run (their packages needed).

    Returns
    -------
    row : pandas.DataFrame
        One row: ``level, faces, paper, paper_knoppel, analytic, ours`` and
        ``ours_second``, ``ours_six_mean``, ``ours_operator``, ``potpourri3d_own`` /
        ``lagrange_own`` (each peer's own eigenvalue), the peers' represented fractions and
        timings.
    sweep : pandas.DataFrame
        One row per N_f of ``n_scalars``: the six smallest energies.
    arrays : dict of str to ndarray
        vertices, faces and the fields drawn.

    Examples
    --------
    >>> import covder
    >>> from covder.experiments.design import sphere_dirichlet_experiment
    >>> mesh = covder.shapes.icosphere(1)
    >>> basis = covder.VectorBasis(mesh, 10, n_scalar=40)
    >>> row, sweep, arrays = sphere_dirichlet_experiment(mesh, basis, 1, operator_fields=0,
    ...                                                  peers=())
    >>> row.loc[0, ["faces", "paper", "analytic"]].tolist(), sweep.empty
    ([80.0, 0.9515, 1.0], True)
    """
    import time


    t0 = time.perf_counter()
    E = energy_matrices(basis)
    F, w = smoothest_fields(basis, count, energies=E)
    t_ours = time.perf_counter() - t0
    row = {"level": int(level), "faces": mesh.n_faces, "paper": PAPER_ENERGY,
           "paper_knoppel": PAPER_KNOPPEL_ENERGY, "analytic": 1.0, "ours": float(w[0]),
           "ours_six_mean": float(np.mean(w[:6])),
           "ours_second": float(w[6]) if count > 6 else np.nan,
           "n_fields": basis.size, "n_scalar": basis.n_scalar, "seconds_ours": t_ours}
    k_op = min(int(operator_fields), basis.size)
    if k_op and basis.scalar is not None:
        t = time.perf_counter()
        Eo = operator_energy_matrices(basis.truncated(k_op))
        row["ours_operator"] = float(sla.eigvalsh(Eo.dirichlet, subset_by_index=[0, 0])[0])
        row["operator_fields"] = k_op
        row["seconds_operator"] = time.perf_counter() - t
    arrays: dict[str, NDArray] = {"vertices": mesh.vertices, "faces": mesh.faces,
                                  "ours": F[0], "ours_energy": np.array(w)}
    for name in track(peers, "Figure 12 peers", info=str):
        fn = {"potpourri3d": peer_mod.potpourri3d_smoothest,
              "lagrange": peer_mod.lagrange_smoothest}[name]
        p = fn(mesh)
        e1 = field_energies(mesh, p.face_field, basis.scalar)
        e2 = field_energies(mesh, rotate_90(mesh, p.face_field), basis.scalar)
        row[name] = 0.5 * (e1["dirichlet"] + e2["dirichlet"])
        row[f"{name}_own"] = p.eigenvalue
        row[f"{name}_represented"] = e1["represented"]
        row[f"seconds_{name}"] = p.seconds
        arrays[name] = p.face_field
    arrays.update(_flow_arrays(mesh, {n: arrays[n] for n in ("ours", *peers)}))
    sweep = []
    for nf in n_scalars:
        if scalar is None or nf > scalar.size:
            raise ValueError(f"the N_f sweep needs a scalar basis of at least {nf} functions")
        b = basis.with_scalar(scalar.truncated(int(nf)))
        try:
            ws = smoothest_fields(b, 6)[1]
        except ValueError as exc:  # spurious modes at this N_f: record, do not fail
            log.warning("N_f = %d: %s", nf, exc)
            ws = np.full(6, np.nan)
        sweep.append({"level": int(level), "faces": mesh.n_faces, "n_scalar": int(nf),
                      "n_fields": basis.size, **{f"energy_{i}": float(x)
                                                 for i, x in enumerate(ws)}})
    return pd.DataFrame([row]), pd.DataFrame(sweep), arrays


def killing_experiment(
    mesh: Mesh, basis: VectorBasis, shape: str, *, count: int = 4, seed: int = 0,
    operator_fields: int = 0, energy: str = "pointwise",
) -> tuple[pd.DataFrame, dict[str, NDArray]]:
    """Figure 5 on one shape: the ``count`` most Killing fields.

    Parameters
    ----------
    mesh : Mesh
        The surface.
    basis : VectorBasis
        The design basis.
    shape : str
        The shape's name (written in the rows).
    count : int, optional
        How many fields.
    seed : int, optional
        The seed of the random reference field.
    operator_fields : int, optional
        When > 0, also ``operator_energy`` (the paper's ‖C + Cᵀ‖², rescaled) on that
        many fields.
    energy : {"pointwise", "bochner"}, optional
        The reduced ambient Jacobian, or (P1 bases) :func:`bochner_energy_matrices`.

    Returns
    -------
    table : pandas.DataFrame
        One row per rank: ``energy`` (``∫‖∇V + ∇Vᵀ‖² / ∫|V|²``), ``random_energy`` (a
        random unit-L² field of the same basis, seeded), ``ratio = energy /
        random_energy``, ``ratio_to_next`` (energy / next energy), ``operator_energy``.
    arrays : dict of str to ndarray
        vertices, faces, fields (count, m, 3), energies and the first fields' flow lines.

    Raises
    ------
    ValueError
        If ``energy`` is unknown.

    Examples
    --------
    >>> import covder
    >>> from covder.experiments.design import killing_experiment
    >>> mesh = covder.shapes.icosphere(1)
    >>> table, arrays = killing_experiment(mesh, covder.VectorBasis(mesh, 6, n_scalar=40),
    ...                                    "sphere", count=1)
    >>> bool(table.loc[0, "ratio"] < 0.01), arrays["fields"].shape  # a rotation
    (True, (1, 80, 3))
    """
    E = energy_forms(basis, energy)
    F, w = killing_fields(basis, count + 1, energies=E)
    rnd = _random_unit_energy(E.killing, seed)
    op = np.full(count, np.nan)
    if operator_fields:
        Eo = operator_energy_matrices(basis.truncated(min(operator_fields, basis.size)))
        op = sla.eigvalsh(Eo.killing, subset_by_index=[0, count - 1])
    rows = [{"shape": shape, "faces": mesh.n_faces, "n_fields": basis.size,
             "n_scalar": basis.n_scalar, "construction": basis.construction,
             "energy_form": energy, "rank": r, "energy": float(w[r]),
             "random_energy": rnd, "ratio": float(w[r] / rnd),
             "ratio_to_next": float(w[r] / w[r + 1]), "operator_energy": float(op[r])}
            for r in range(count)]
    arrays = {"vertices": mesh.vertices, "faces": mesh.faces, "fields": F[:count],
              "energies": w[:count]}
    arrays.update(_flow_arrays(mesh, {str(r): F[r] for r in range(min(count, 2))}))
    return pd.DataFrame(rows), arrays


def smoothest_experiment(mesh: Mesh, basis: VectorBasis, shape: str, *, count: int = 2,
                         energy: str = "pointwise"
                         ) -> tuple[pd.DataFrame, dict[str, NDArray]]:
    """Figure 11 on one shape: the ``count`` smoothest fields.

    Their Dirichlet energies, represented fractions and face-to-face variations
    (:func:`covder.transport.face_variation` of V and ``|V|``).

    Parameters
    ----------
    mesh : Mesh
        The surface.
    basis : VectorBasis
        The design basis.
    shape : str
        The shape's name (written in the rows).
    count : int, optional
        How many fields.
    energy : {"pointwise", "bochner"}, optional
        As in :func:`killing_experiment`.

    Returns
    -------
    table : pandas.DataFrame
        One row per rank: energy, variation, variation_norm, represented, …
    arrays : dict of str to ndarray
        vertices, faces, fields, energies and each field's flow lines.

    Raises
    ------
    ValueError
        If ``energy`` is unknown.

    Examples
    --------
    >>> import covder
    >>> from covder.experiments.design import smoothest_experiment
    >>> mesh = covder.shapes.icosphere(1)
    >>> table, arrays = smoothest_experiment(mesh, covder.VectorBasis(mesh, 10, n_scalar=40),
    ...                                      "sphere")
    >>> table["rank"].tolist(), arrays["fields"].shape
    ([0, 1], (2, 80, 3))
    """

    E = energy_forms(basis, energy)
    F, w = smoothest_fields(basis, count, energies=E)
    rows = [{"shape": shape, "faces": mesh.n_faces, "n_fields": basis.size,
             "n_scalar": basis.n_scalar, "construction": basis.construction,
             "energy_form": energy, "rank": r, "energy": float(w[r]),
             "variation": face_variation(mesh, F[r]),
             "variation_norm": _norm_variation(mesh, F[r]),
             "represented": field_energies(mesh, F[r], basis.scalar)["represented"]}
            for r in range(count)]
    arrays = {"vertices": mesh.vertices, "faces": mesh.faces, "fields": F, "energies": w}
    arrays.update(_flow_arrays(mesh, {str(r): F[r] for r in range(count)}))
    return pd.DataFrame(rows), arrays


def _norm_variation(mesh: Mesh, V: NDArray[np.float64]) -> float:
    """Face-to-face variation of |V| (a speckled norm shows up here), defined as
    :func:`covder.transport.face_variation` is for V: the mean jump of |V| across the
    interior edges over the area-weighted mean of |V|."""
    nv = np.linalg.norm(V, axis=1)
    ef = mesh.edge_faces
    inner = np.all(ef >= 0, axis=1)
    jump = float(np.abs(nv[ef[inner, 0]] - nv[ef[inner, 1]]).mean())
    return jump / float(np.sum(mesh.face_areas * nv) / mesh.total_area)


def _flow_arrays(mesh: Mesh, fields: dict[str, NDArray], n_seeds: int = 120, seed: int = 0,
                 max_steps: int = 300) -> dict[str, NDArray]:
    """Flow lines for drawing: ``lines_<name>`` (NaN-separated points) and
    ``line_faces_<name>`` for each field, traced both ways from area-uniform faces."""

    seeds = seed_faces(mesh, n_seeds, seed)
    out = {}
    for name, V in fields.items():
        pts, pf = trace_both_ways(mesh, V, seeds, None, max_steps)
        out[f"lines_{name}"] = pts
        out[f"line_faces_{name}"] = pf
    return out


def _rayleigh_energies(E: EnergyMatrices, a: NDArray[np.float64]) -> dict[str, float]:
    """:func:`field_energies`' three energies of the field with coefficients ``a`` in
    the basis of ``E`` (orthonormal: ``∫|V|² = aᵀa``), per unit ``∫|V|²``."""
    mass = float(a @ a)
    return {name: float(a @ getattr(E, name) @ a) / mass
            for name in ("dirichlet", "killing", "antisymmetric")}


def _traced(mesh: Mesh, V: NDArray, seeds: NDArray, max_steps: int):

    return [trace(mesh, V, seeds, None, max_steps, direction=s) for s in (1.0, -1.0)]


def oloid_experiment(
    mesh: Mesh, basis: VectorBasis, *, smoothness: tuple[float, ...] = (1e-3, 1e-2, 1e-1),
    norm_weights: tuple[float, ...] = (1.0,), norm_smoothness: float = 1e-2,
    n_seeds: int = 300, seed: int = 0, crease_margin: float = 3.0, window: float = 0.25,
    max_steps: int = 400,
) -> tuple[pd.DataFrame, dict[str, NDArray]]:
    """Figure 9: as-gradient fields on the Oloid and the straightness of their flow lines.

    For each ``smoothness`` the paper's as-gradient field (:func:`as_gradient_fields`,
    rows ``as_gradient_<s>``); for each ``norm_weights`` μ the constant-norm variant
    (:func:`constant_norm_fields` with tie-breaker ``norm_smoothness``, rows
    ``constant_norm_<μ>``: Pottmann et al.'s geodesic-field condition); and as
    references the smoothest field, the most Killing field and the ruling field
    (:func:`covder.shapes.oloid.ruling_field`: the straight rulings, a geodesic field — its
    flow lines measure the discretisation floor). Flow lines are traced both ways from
    ``n_seeds`` area-uniform faces farther than ``crease_margin`` mean edge lengths from
    the creases; turns within that margin are excluded.

    Parameters
    ----------
    mesh : Mesh
        An Oloid mesh (``covder.shapes.make("oloid", level)``).
    basis : VectorBasis
        The design basis.
    smoothness : tuple of float, optional
        The as-gradient fields' smoothness weights.
    norm_weights : tuple of float, optional
        The constant-norm fields' weights μ (empty: none).
    norm_smoothness : float, optional
        The constant-norm fields' tie-breaker.
    n_seeds : int, optional
        Flow-line seeds (before the crease margin removes some).
    seed : int, optional
        The seeds' random seed.
    crease_margin : float, optional
        Distance from the creases, in mean edge lengths, where lines are not measured.
    window : float, optional
        The window of the windowed geodesic curvature.
    max_steps : int, optional
        Steps per flow line.

    Returns
    -------
    table : pandas.DataFrame
        One row per field: the three energies, :func:`norm_deviation`, the length-weighted
        means of the windowed and raw geodesic curvature (:func:`geodesic_curvature`),
        ``floor_ratio`` (windowed curvature over the ruling field's), and for the
        constant-norm rows ``norm_weight``, ``iterations``, ``converged`` and the final
        ``objective``.
    arrays : dict of str to ndarray
        The fields, the developed vertices, every field's flow lines in 3-D and developed
        (NaN-separated), and each constant-norm run's objective history.

    Examples
    --------
    The Oloid's development alone takes seconds, so this example is not run:

    >>> import covder
    >>> from covder.experiments.design import oloid_experiment
    >>> mesh = covder.shapes.make("oloid", 1)
    >>> table, arrays = oloid_experiment(mesh, covder.VectorBasis(mesh, 6, n_scalar=30),
    ...                                  smoothness=(1e-2,), norm_weights=(), n_seeds=10,
    ...                                  crease_margin=0.5)  # doctest: +SKIP
    >>> table["field"].tolist()  # doctest: +SKIP
    ['as_gradient_0.01', 'smoothest', 'killing', 'ruling']
    """

    E = energy_matrices(basis)
    h = mesh.mean_edge_length
    near = oloid.crease_distance(mesh.barycenters) < crease_margin * h
    seeds = seed_faces(mesh, n_seeds, seed)
    seeds = seeds[~near[seeds]]
    fields: dict[str, NDArray] = {}
    for s in smoothness:
        fields[f"as_gradient_{s:g}"] = as_gradient_fields(basis, 1, smoothness=s,
                                                          energies=E)[0][0]
    extra: dict[str, dict] = {f: {"smoothness": float(s)} for f, s in
                              zip(fields, smoothness, strict=True)}
    arrays: dict[str, NDArray] = {}
    for mu in norm_weights:
        res = constant_norm_fields(basis, smoothness=norm_smoothness, norm_weight=mu,
                                   energies=E)
        name = f"constant_norm_{mu:g}"
        fields[name] = res.field
        extra[name] = {"smoothness": float(norm_smoothness), "norm_weight": float(mu),
                       "iterations": res.iterations, "converged": res.converged,
                       "objective": float(res.objective[-1])}
        arrays[f"objective_{name}"] = res.objective
    fields["smoothest"] = smoothest_fields(basis, 1, energies=E)[0][0]
    fields["killing"] = killing_fields(basis, 1, energies=E)[0][0]
    fields["ruling"] = oloid.ruling_field(mesh)
    dev = oloid.development()
    uv, patch = oloid.develop(mesh.vertices, dev)
    arrays.update({"vertices": mesh.vertices, "faces": mesh.faces, "developed": uv,
                   "patch": patch})
    rows = []
    for name, V in fields.items():
        traced = _traced(mesh, V, seeds, max_steps)
        curv = pd.concat([geodesic_curvature(mesh, t, exclude=near, window=window)
                          for t in traced])
        wts = curv.length / curv.length.sum()
        # every field but the ruling field is the basis's, in its span, where
        # field_energies is the Rayleigh quotient of E (its documented identity): read
        # it off the coefficients instead of re-assembling the reduced Jacobians
        en = (field_energies(mesh, V, basis.scalar) if name == "ruling"
              else _rayleigh_energies(E, basis.coefficients(V)))
        rows.append({"field": name, "smoothness": np.nan, "norm_weight": np.nan,
                     **extra.get(name, {}),
                     "dirichlet": en["dirichlet"], "killing": en["killing"],
                     "antisymmetric": en["antisymmetric"],
                     "norm_deviation": norm_deviation(mesh, V), "lines": len(curv),
                     "length": float(curv.length.sum()),
                     "window_curvature": float(np.sum(wts * curv.window_curvature)),
                     "raw_curvature": float(np.sum(wts * curv.mean_abs_curvature)),
                     "median_window_curvature": float(curv.window_curvature.median())})
        parts = []
        for t in traced:
            for i in range(len(t)):
                if len(t.lines[i]) >= 2:
                    parts.append((t.lines[i], t.point_faces(i)))
        pts, pf = join_polylines(parts)
        ok = pf >= 0
        duv = np.full((pts.shape[0], 2), np.nan)
        dpatch = np.full(pts.shape[0], -1, dtype=np.int64)
        if ok.any():
            duv[ok], dpatch[ok] = oloid.develop(pts[ok], dev)
        arrays[f"field_{name}"] = V
        arrays[f"lines_{name}"] = pts
        arrays[f"line_faces_{name}"] = pf
        arrays[f"lines_developed_{name}"] = duv
        arrays[f"line_patches_{name}"] = dpatch
    table = pd.DataFrame(rows)
    floor = float(table.loc[table.field == "ruling", "window_curvature"].iloc[0])
    table["floor_ratio"] = table["window_curvature"] / floor
    return table, arrays


def symmetry_experiment(
    mesh: Mesh, basis: VectorBasis, *, weights: tuple[float, ...] = (0.0, 1.0, 10.0, 100.0),
    smoothness: float = 1e-2, normal: NDArray[np.float64] | None = None,
    energy: str = "pointwise",
) -> tuple[pd.DataFrame, dict[str, NDArray]]:
    """Figure 10: the trade-off between the as-gradient energy and the reflection symmetry.

    The symmetry energy ``∫|V - SV|²`` for each weight (:func:`as_gradient_fields` with
    :func:`symmetry_matrix`; the plane from :func:`reflection_plane`, started from
    ``normal`` if given). On an exactly symmetric mesh the energies commute with S and
    any positive weight jumps to the best symmetric field; an approximately symmetric
    scan (the cow) gives a gradual trade-off.

    Parameters
    ----------
    mesh : Mesh
        The surface.
    basis : VectorBasis
        The design basis.
    weights : tuple of float, optional
        The symmetry weights.
    smoothness : float, optional
        The as-gradient field's smoothness weight.
    normal : (3,) ndarray, optional
        The reflection plane's starting normal.
    energy : {"pointwise", "bochner"}, optional
        As in :func:`killing_experiment`.

    Returns
    -------
    table : pandas.DataFrame
        One row per weight: objective, as-gradient (antisymmetric), Dirichlet and asymmetry
        energies of the unit field, and the face-to-face variation of V and of ``|V|``.
    arrays : dict of str to ndarray
        vertices, faces, fields (one per weight), weights, plane_normal, plane_offset and
        the flow lines.

    Raises
    ------
    ValueError
        If ``energy`` is unknown.

    Examples
    --------
    >>> import covder
    >>> from covder.experiments.design import symmetry_experiment
    >>> mesh = covder.shapes.icosphere(1)
    >>> table, arrays = symmetry_experiment(mesh, covder.VectorBasis(mesh, 10, n_scalar=40),
    ...                                     weights=(0.0, 1.0))
    >>> table["weight"].tolist(), bool(table.loc[1, "asymmetry"] < 1e-6), arrays["fields"].shape
    ([0.0, 1.0], True, (2, 80, 3))
    """

    E = energy_forms(basis, energy)
    R = reflection_plane(mesh, normal)
    S = symmetry_matrix(basis, R)
    rows, fields = [], []
    for wgt in track(weights, "Figure 10 weights", info=lambda w: f"weight {w:g}"):
        F, val = as_gradient_fields(basis, 1, smoothness=smoothness, symmetry=S,
                                    symmetry_weight=float(wgt), energies=E)
        a = basis.coefficients(F[0])
        rows.append({"weight": float(wgt), "smoothness": smoothness, "objective": float(val[0]),
                     "antisymmetric": float(a @ E.antisymmetric @ a),
                     "dirichlet": float(a @ E.dirichlet @ a), "asymmetry": float(a @ S @ a),
                     "variation": face_variation(mesh, F[0]),
                     "variation_norm": _norm_variation(mesh, F[0]), "energy_form": energy})
        fields.append(F[0])
    arrays = {"vertices": mesh.vertices, "faces": mesh.faces, "fields": np.stack(fields),
              "weights": np.asarray(weights, dtype=np.float64), "plane_normal": R.normal,
              "plane_offset": np.array(R.offset)}
    arrays.update(_flow_arrays(mesh, {str(i): f for i, f in enumerate(fields)}))
    return pd.DataFrame(rows), arrays
