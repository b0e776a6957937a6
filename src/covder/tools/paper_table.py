"""Paper vs ours: one row per number the paper states or plots (issue 6).

:data:`PAPER_VALUES` holds the paper's own numbers (constants of the paper, with the
figure/section they come from and the analytic value); every "ours" number is read
by :func:`build_paper_table` from the workflow's saved tables (``results/tables/*.csv``),
never typed here. :func:`to_markdown` renders the table as a pipe table.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

__all__ = ["PAPER_VALUES", "PAPER_VALUES_FILE", "COLUMNS", "load_paper_values",
           "build_paper_table", "to_markdown"]

#: where the paper's numbers live (package data, shipped with covder)
PAPER_VALUES_FILE = Path(__file__).with_name("paper_values.yaml")

_FIELDS = ("figure", "paper", "analytic", "claim")


def load_paper_values(path: str | os.PathLike = PAPER_VALUES_FILE) -> dict[str, dict[str, Any]]:
    """The paper's numbers, read from the YAML data file ``path``.

    Parameters
    ----------
    path : str or os.PathLike, optional
        The data file (:data:`PAPER_VALUES_FILE`).

    Returns
    -------
    dict of str to dict
        Claim key -> ``{figure, paper, analytic, claim}``; ``paper`` / ``analytic`` are
        floats or None.

    Raises
    ------
    ValueError
        If an entry is malformed (naming it).

    Examples
    --------
    >>> from covder.tools.paper_table import load_paper_values
    >>> values = load_paper_values()
    >>> sorted(values["fig03_slope"])
    ['analytic', 'claim', 'figure', 'paper']
    """
    import yaml

    with open(path, encoding="utf-8") as fh:
        data = yaml.safe_load(fh)
    if not isinstance(data, dict):
        raise ValueError(f"{path}: expected a mapping of claim keys, got {type(data).__name__}")
    for key, spec in data.items():
        if not isinstance(spec, dict) or set(spec) != set(_FIELDS):
            raise ValueError(f"{path}: entry {key!r} must have exactly the fields "
                             f"{', '.join(_FIELDS)}; got {spec!r}")
        for f in ("paper", "analytic"):
            v = spec[f]
            if v is not None and (isinstance(v, bool) or not isinstance(v, (int, float))):
                raise ValueError(f"{path}: {key}.{f} must be a number or null; got {v!r}")
            spec[f] = None if v is None else float(v)
        if not isinstance(spec["claim"], str) or not isinstance(spec["figure"], str):
            raise ValueError(f"{path}: {key}.claim and .figure must be text")
    return data


#: claim key -> paper value (None where the paper only plots a qualitative result),
#: figure/section, analytic (continuous) value and a one-line claim text; read from
#: :data:`PAPER_VALUES_FILE`
PAPER_VALUES: dict[str, dict[str, Any]] = load_paper_values()

COLUMNS = ["claim", "figure", "paper", "analytic", "ours", "potpourri3d", "lagrange",
           "config"]


def _row(key: str, ours: float, config: str, *, suffix: str = "", analytic=None,
         **peers: float) -> dict[str, Any]:
    spec = PAPER_VALUES[key]
    claim = spec["claim"] + (f" [{suffix}]" if suffix else "")
    return {"claim": claim, "figure": spec["figure"], "paper": spec["paper"],
            "analytic": spec["analytic"] if analytic is None else float(analytic),
            "ours": float(ours), "potpourri3d": peers.get("potpourri3d"),
            "lagrange": peers.get("lagrange"), "config": config}


def _pick_n_scalar(values, wanted):
    """``wanted`` if present, else the largest available (None if there are none)."""
    values = sorted(int(v) for v in pd.unique(values))
    if not values:
        return None
    return int(wanted) if wanted is not None and int(wanted) in values else values[-1]


def _fig03(t, cfg):
    df = t["fig03_slopes"]
    n = _pick_n_scalar(df["n_scalar"], cfg.get("fig03", {}).get("n_scalar_default"))
    for _, r in df[df["n_scalar"] == n].sort_values("pair").iterrows():
        yield _row("fig03_slope", r["slope"], f"sphere levels x{int(r['levels'])}, "
                   f"N_f={n}", suffix=f"pair {r['pair']}")


def _fig04(t, cfg):
    df = t["fig04_slopes"]
    for _, r in df[df["property"].between(4, 7)].sort_values("property").iterrows():
        yield _row("fig04_slope", r["slope"], f"ellipsoid levels x{int(r['levels'])}, "
                   f"N_f={cfg.get('fig04', {}).get('n_scalar')}",
                   suffix=f"property {int(r['property'])}")


def _fig06(t, cfg):
    df = t["fig06_transport"]
    r = df.loc[df["n_d"].idxmax()]
    conf = f"sphere {int(r['faces'])} faces, N_D={int(r['n_d'])}, N_f={int(r['n_scalar'])}"
    yield _row("fig06_angle_error", r["angle_error"], conf)
    yield _row("fig06_norm_ratio", r["norm_ratio"], conf)
    yield _row("fig06_expm", df["expm_multiply_rel"].max(), conf + " (max over N_D)")


def _lemma(t, cfg):
    df = t["lemma_checks"]
    rot = df[df["field"].str.startswith("rotation")]
    for _, r in rot.iterrows():
        yield _row("lemma4_skew", r["skew_defect"], f"sphere {int(r['faces'])} faces, "
                   f"N_D={int(r['n_d'])}, N_f={int(r['n_scalar'])}", suffix=r["field"])
    r = df.loc[df["bracket_residual"].idxmax()]
    yield _row("bracket_uu", r["bracket_residual"], f"sphere {int(r['faces'])} faces, "
               f"N_D={int(r['n_d'])}, N_f={int(r['n_scalar'])}, fields: "
               + ", ".join(df["field"]))


def _fig02(t, cfg):
    df = t["fig02_geodesic_parallels"].set_index("region")
    for region, key in (("geodesic", "fig02_geodesic"), ("elsewhere", "fig02_elsewhere")):
        if region in df.index:
            r = df.loc[region]
            yield _row(key, r["mean_ours"], f"surface of revolution "
                       f"{int(r['total_faces'])} faces, N_f={int(r['n_scalar'])} (0 = full)",
                       analytic=r["mean_exact"])


def _fig12(t, cfg):
    df = t["fig12_dirichlet_energy"]
    r = df.loc[df["level"].idxmax()]
    conf = (f"sphere L{int(r['level'])} ({int(r['faces'])} faces), "
            f"N_D={int(r['n_fields'])}, N_f={int(r['n_scalar'])}")
    peers = {k: float(r[k]) for k in ("potpourri3d", "lagrange") if k in r and pd.notna(r[k])}
    yield _row("fig12_ours", r["ours"], conf, **peers)
    if "potpourri3d" in peers:
        yield _row("fig12_knoppel", peers["potpourri3d"], conf + " (potpourri3d)", **peers)


def _steady(t, cfg):
    df = t["fluid_steady_states"]
    df = df[df["field"].str.lower().str.contains("killing")]
    df = df[df["level"] == df["level"].max()]
    wanted = cfg.get("fluids", {}).get("periodic", {}).get("n_scalar")
    n = _pick_n_scalar(df["n_scalar"], wanted)
    for _, r in df[df["n_scalar"] == n].sort_values("curl").iterrows():
        yield _row("steady_killing", r["residual"], f"sphere L{int(r['level'])} "
                   f"({int(r['n_faces'])} faces), N_f={n}, curl={r['curl']}, "
                   f"poisson={r['poisson']}", suffix=f"curl {r['curl']}")


def _fig13(t, cfg):
    df = t["fig13_periodic"]
    for key, col in (("fig13_energy", "energy_ratio_min"),
                     ("fig13_histogram", "wasserstein_relative")):
        for _, r in df.iterrows():
            yield _row(key, r[col], f"sphere {int(r['n_faces'])} faces, "
                       f"N_D={int(r['n_vector'])}, N_f={int(r['n_scalar'])}, "
                       f"t_end={r['t_end']:.3g}", suffix=r["method"])


def _fig05(t, cfg):
    df = t["fig05_killing"]
    for shape, g in df.groupby("shape", sort=False):
        r = g.loc[g["rank"].idxmin()]
        yield _row("fig05_killing", r["ratio"], f"{shape} {int(r['faces'])} faces, "
                   f"N_D={int(r['n_fields'])}, N_f={int(r['n_scalar'])}", suffix=shape)


def _fig07(t, cfg):
    df = t["fig07_transport_smoothness"]
    r = df.loc[df["n_d"].idxmax()] if "n_d" in df else df.iloc[0]
    mesh = str(r["mesh"]).replace("_", " ") if "mesh" in r else "irregular sphere"
    conf = f"{mesh} {int(r['faces'])} faces, N_D={int(r['n_d'])}, N_f={int(r['n_scalar'])}"
    ref = r.get("variation_reference")
    yield _row("fig07_smooth", r["variation_result"], conf,
               analytic=ref if ref is not None and pd.notna(ref) else None)
    yield _row("fig07_merging", r["sinks_U"] / r["half_lines"], conf)
    if "angle_error" in r and pd.notna(r["angle_error"]):
        yield _row("fig07_angle", r["angle_error"], conf)
    if "variation_flow_reference" not in r:
        return
    u = r["variation_U"]
    by_nd = ", ".join(f"{v / u:.2f} at N_D={int(n)}" for n, v in
                      zip(df["n_d"], df["variation_result"], strict=True))
    flown = r["variation_result_norm_flown"] / u
    holds = "holds" if r["variation_result"] / u <= 1.5 else "does not hold"
    yield _row("fig07_smooth_ratio", r["variation_result"] / u,
               f"{conf}; {by_nd}; norm flown by D̃_U {flown:.2f}; the flow-line transport's "
               f"best in the span {r['variation_flow_reference_projected'] / u:.2f}; ours vs "
               f"the flow-line transport {r['angle_to_flow_reference']:.2f} rad; bar 1.5: "
               f"{holds}", analytic=r["variation_flow_reference"] / u)
    yield _row("fig07_norm_flown", r["norm_error_flown"],
               f"{conf}; the transported field's own norm: {r['norm_error']:.3g}; "
               f"{100 * r['flow_reference_stopped']:.0f} % of the flow lines stop early")


def _fig08(t, cfg):
    df = t["fig08_parameterization"]
    df = df[df["V"] == "commuting"]
    r = df.loc[df["lam"].idxmin()]
    yield _row("fig08_bracket", r["bracket_energy"], f"λ={r['lam']:g} (basis); "
               f"on the mesh {r['bracket_energy_mesh']:.3g}", suffix=f"λ = {r['lam']:g}")


def _fig09(t, cfg):
    df = t["fig09_oloid_geodesic"]
    drawn = cfg.get("design", {}).get("fig09_drawn_smoothness")
    grad = df[df["field"].str.startswith("as_gradient")]
    r = grad.loc[(grad["smoothness"] - (drawn if drawn is not None else 0)).abs().idxmin()]
    rulings = df[df["field"].str.contains("ruling")]
    analytic = float(rulings["window_curvature"].iloc[0]) if len(rulings) else None
    yield _row("fig09_curvature", r["window_curvature"],
               f"Oloid, smoothness {r['smoothness']:g}, {int(r['lines'])} lines",
               analytic=analytic)
    cn = df[df["field"].str.startswith("constant_norm")]
    if len(cn):
        mu = cfg.get("design", {}).get("fig09_drawn_norm_weight")
        r = cn.loc[(cn["norm_weight"] - (mu if mu is not None else 0)).abs().idxmin()]
        ratio = (f", {r['window_curvature'] / analytic:.2f}× the floor"
                 if analytic else "")
        yield _row("fig09_constant_norm", r["window_curvature"],
                   f"Oloid, μ {r['norm_weight']:g}, smoothness {r['smoothness']:g}, "
                   f"σ|V|/|V| {r['norm_deviation']:.2f}, {int(r['iterations'])} iterations"
                   f"{ratio}", analytic=analytic)


def _fig10(t, cfg):
    df = t["fig10_symmetry"].sort_values("weight")
    shape = cfg.get("design", {}).get("fig10_shape", "")
    for _, r in df.iloc[[0, -1]].iterrows():
        yield _row("fig10_asymmetry", r["asymmetry"], f"{shape}, symmetry weight "
                   f"{r['weight']:g}", suffix=f"weight {r['weight']:g}")


def _fig11(t, cfg):
    df = t["fig11_smoothest"]
    for shape, g in df.groupby("shape", sort=False):
        r = g.loc[g["rank"].idxmin()]
        conf = f"{shape} {int(r['faces'])} faces, N_D={int(r['n_fields'])}, " \
               f"N_f={int(r['n_scalar'])}, represented {r['represented']:.4f}"
        yield _row("fig11_energy", r["energy"], conf, suffix=shape)


def _fig14(t, cfg):
    df = t["fig14_16_vortices"]
    for _, r in df.iterrows():
        conf = f"{r['run']}: {int(r['n_faces'])} faces, N_D={int(r['n_vector'])}, " \
               f"N_f={int(r['n_scalar'])}, {r['method']}, t_end={r['t_end']:g}"
        yield _row("fig14_energy", r["energy_ratio_min"], conf, suffix=r["run"])
    pair = df[df["kind"] == "co-rotating pair"]
    for _, r in pair.iterrows():
        if pd.notna(r.get("rotation_rate")):
            yield _row("fig14_rotation", r["rotation_rate"], f"{r['run']}, separation "
                       f"{r['separation']:g}", analytic=r["planar_rate"])
    for _, r in df[df["kind"] == "triangle"].iterrows():
        if "side_ratio_min" not in r or pd.isna(r["side_ratio_min"]):
            continue
        turned = (f"turned {r['angle_end']:.2f} rad while apart" if pd.notna(r["angle_end"])
                  else "merged from the start")
        conf = f"{r['run']}: side {r['separation']:g}, smoothing {r['smoothing']:g}, " \
               f"t_end={r['t_end']:g}, {turned}"
        yield _row("fig16_triangle_shape", r["side_ratio_min"], conf, suffix=r["run"])
        yield _row("fig16_triangle_enstrophy", r["enstrophy_ratio_end"], conf, suffix=r["run"])
        if "merges" in r and pd.notna(r["merges"]):
            yield _row("fig16_triangle_merges", r["merges"], conf, suffix=r["run"])
            yield _row("fig16_triangle_separations", r["separations"], conf, suffix=r["run"])
            if r["merges"] >= 1 and r["separations"] >= 1:
                yield _row("fig16_triangle_end", r["side_ratio_end"],
                           f"{conf}; first merge at t = {r['merge_time']:g}, merged "
                           f"{100 * r['merged_fraction']:.0f} % of the time", suffix=r["run"])
    for _, r in df[df["kind"] == "colliding pairs"].iterrows():
        if "t_collision" not in r or pd.isna(r["t_collision"]):
            continue
        conf = (f"{r['run']}: {int(r['n_faces'])} faces, separation {r['separation']:g}, "
                f"gap {r['gap']:g}, smoothing {r['smoothing']:g}, t_end={r['t_end']:g}; "
                f"directions before {r['direction_a_before']:.0f}° / "
                f"{r['direction_b_before']:.0f}°, after {r['direction_upper_after']:.0f}° / "
                f"{r['direction_lower_after']:.0f}°; partners after: {r['partners_end']}")
        yield _row("fig16_collision_time", r["t_collision"], conf, suffix=r["run"])
        for j in range(4):
            if pd.notna(r.get(f"turn_{j}")):
                yield _row("fig16_collision_turn", r[f"turn_{j}"], conf,
                           suffix=f"{r['run']}, vortex {j}")


def _invariance(t, cfg):
    df = t["invariance"]
    dv = df[df["quantity"] == "covariant_derivative"]
    rigid = dv[dv["deformation"] == "rigid"]
    for construction, g in rigid.groupby("construction", sort=True):
        red, full = g[g["n_scalar"] > 0], g[g["n_scalar"] == 0]
        tr = df[(df["deformation"] == "rigid") & (df["quantity"] == "transport")
                & (df["construction"] == construction)]
        conf = (f"{g['surface'].iloc[0]} {int(g['faces'].iloc[0])} faces moved by a rotation "
                f"and translation, bases recomputed; {construction} bases "
                f"({g['gradient'].iloc[0]} gradient)")
        if len(red):
            lo, hi = red["change"].min(), red["change"].max()
            decreasing = red.sort_values("n_scalar")["change"].iloc[-1] < 0.5 * hi
            yield _row("invariance_rigid_truncated", hi,
                       f"{conf}; N_f {', '.join(str(int(n)) for n in red['n_scalar'])}: "
                       f"{lo:.2g}-{hi:.2g} (transport up to {tr['change'].max():.2g}); "
                       + ("holds" if decreasing and lo > 1e-10 else
                          "does not hold here: round-off at every N_f, no decrease"),
                       suffix=construction)
        if len(full):
            yield _row("invariance_rigid_full", full["change"].iloc[0],
                       f"{conf}; " + ("holds" if full["change"].iloc[0] < 1e-10
                                      else "does not hold"), suffix=construction)
    bend = dv[dv["deformation"] == "cylinder"]
    if not len(bend):
        return
    full = bend[bend["n_scalar"] == 0].sort_values("h")
    slope_h = (float(np.polyfit(np.log(full["h"]), np.log(full["change"]), 1)[0])
               if len(full) >= 2 else float("nan"))
    fine = full.iloc[0]
    yield _row("invariance_isometric_full", fine["change"],
               f"strip of {int(fine['faces'])} faces rolled through "
               f"{cfg.get('invariance', {}).get('cylinder', {}).get('arc_degrees', '?')}° "
               f"onto a cylinder (exactly isometric), face operator of eq. 9; "
               f"{', '.join(f'{c:.3g}' for c in full['change'][::-1])} at h = "
               f"{', '.join(f'{h:.3g}' for h in full['h'][::-1])} (slope {slope_h:.2f}): "
               + ("holds (an error, O(h))" if fine["change"] > 1e-10 else "does not hold"))
    level = bend["level"].max()
    for gradient, g in bend[(bend["level"] == level) & (bend["n_scalar"] > 0)].groupby(
            "gradient", sort=True):
        g = g.sort_values("n_scalar")
        slope = float(np.polyfit(np.log(g["n_scalar"]), np.log(g["change"]), 1)[0])
        yield _row("invariance_isometric_truncated", slope,
                   f"strip of {int(g['faces'].iloc[0])} faces, P1 bases, {gradient} "
                   f"gradient; change {', '.join(f'{c:.3g}' for c in g['change'])} at N_f "
                   f"{', '.join(str(int(n)) for n in g['n_scalar'])}: "
                   + ("holds (decreasing)" if slope < 0 else "does not hold"),
                   suffix=f"{gradient} gradient")


def _curvature(t, cfg):
    df = t["curvature_slopes"]
    for shape, g in df.groupby("shape", sort=False):
        g = g.set_index("method")
        if "covder" not in g.index:
            continue
        r = g.loc["covder"]
        peer = g["rmse_rel_finest"].get("lagrange")
        peer_slope = g["slope"].get("lagrange")
        nf = cfg.get("curvature", {}).get("n_scalar", "?")
        conf = f"{shape} levels {r['levels']}, P1 N_f={nf} (face-based: " \
               f"{g['rmse_rel_finest'].get('covder_face', float('nan')):.3g}, full " \
               f"resolution: {g['rmse_rel_finest'].get('covder_full', float('nan')):.3g})"
        yield _row("beyond_shape_rmse", r["rmse_rel_finest"], conf, suffix=shape,
                   lagrange=peer)
        yield _row("beyond_shape_slope", r["slope"], conf, suffix=shape, lagrange=peer_slope)


def _connection(t, cfg):
    df = t["connection_spectrum"]
    err = {c: float(((df[c] - df["analytic"]).abs() / df["analytic"]).max())
           for c in ("covder", "potpourri3d", "lagrange") if c in df}
    r = df.iloc[0]
    yield _row("beyond_connection", err["covder"], f"sphere {int(r['faces'])} faces, "
               f"N_D={int(r['n_fields'])}, N_f={int(r['n_scalar'])}, {len(df)} eigenvalues",
               **{k: v for k, v in err.items() if k != "covder"})


def _viscosity_rates(t, cfg):
    df = t["beyond_viscosity_rates"]
    df = df[df["method"] == "exponential-skew"]
    for _, r in df.sort_values(["operator", "degree"]).iterrows():
        yield _row("beyond_viscosity_rate", r["rate_coefficient"],
                   f"sphere {int(r['n_faces'])} faces, N_D={int(r['n_vector'])}, "
                   f"N_f={int(r['n_scalar'])} (viscous {int(r['viscous_n_scalar'])}), "
                   f"ν={r['viscosity']:g}", suffix=f"{r['operator']}, ℓ = {int(r['degree'])}",
                   analytic=r["analytic_coefficient"])


def _viscosity_energy(t, cfg):
    df = t["beyond_viscosity"]
    df = df[(df["operator"] == "deformation") & (df["viscosity"] > 0)]
    for (nu, method), g in df.groupby(["viscosity", "method"]):
        r = g.loc[g["time"].idxmax()]
        yield _row("beyond_viscosity_energy", abs(r["energy_ratio"] - r["energy_ratio_analytic"]),
                   f"sphere {int(r['n_faces'])} faces, ν={nu:g}, {method}, t={r['time']:g}",
                   suffix=f"ν = {nu:g}, {method}")


def _fullres(t, cfg):
    df = t["fullres_transport"]
    level = df.loc[df["method"].str.startswith("basis"), "level"]
    df = df[df["level"] == (int(level.iloc[0]) if len(level) else df["level"].max())]
    for _, r in df.sort_values("method").iterrows():
        conf = f"sphere {int(r['faces'])} faces, {r['discretisation']}, stabilise " \
               f"{r['stabilise']}, mass {r['mass']}"
        yield _row("beyond_fullres_angle", r["angle_error"], conf, suffix=r["method"])
        yield _row("beyond_fullres_norm", r["norm_ratio"], conf, suffix=r["method"])


def _fullres_singular(t, cfg):
    for _, r in t["fullres_singularities"].iterrows():
        yield _row("beyond_fullres_singular", r["relative_error"],
                   f"sphere {int(r['faces'])} faces, degree {int(r['degree'])}, best in "
                   f"the discretisation {r['projection_error']:.3g}", suffix=r["method"])


def _rough(t, cfg):
    df = t["rough_meshes"]
    df = df[df["surface"] == "sphere"]
    for name, g in df.groupby("mesh", sort=False):
        by = g.set_index("method")
        for method in ("covder hodge", "covder auto"):
            if method not in by.index:
                continue
            r = by.loc[method]
            conf = (f"{name} {int(r['faces'])} faces, {r['obtuse_pct']:.1f} % obtuse, "
                    f"{int(r['non_delaunay_edges'])} non-Delaunay edges; construction "
                    f"{r['construction']}")
            suffix = f"{name}, {method.split()[1]}"
            peers = {p: float(by.loc[p, "connection_error"]) for p in ("potpourri3d", "lagrange")
                     if p in by.index and pd.notna(by.loc[p, "connection_error"])}
            yield _row("rough_transport", r["transport_error"], conf, suffix=suffix)
            yield _row("rough_connection", r["connection_error"], conf, suffix=suffix, **peers)
            e1 = {p: float(by.loc[p, "dirichlet_e1"]) for p in ("potpourri3d", "lagrange")
                  if p in by.index and pd.notna(by.loc[p, "dirichlet_e1"])}
            if pd.notna(r["dirichlet_e1"]):
                yield _row("rough_dirichlet", r["dirichlet_e1"], conf, suffix=suffix, **e1)
            yield _row("rough_steady", r["steady_residual"], conf, suffix=suffix)


def _open(t, cfg):
    df = t["open_surfaces"]
    for _, r in df.iterrows():
        conf = (f"{r['surface']} {int(r['faces'])} faces, {int(r['loops'])} boundary "
                f"loop(s), {100 * r['obtuse_fraction']:.1f} % obtuse")
        if pd.notna(r.get("neumann_error")):
            peers = {p: float(r[f"neumann_error_{p}"]) for p in ("potpourri3d", "lagrange")
                     if pd.notna(r.get(f"neumann_error_{p}"))}
            yield _row("open_eigen", r["neumann_error"], conf, suffix=r["surface"], **peers)
        if pd.notna(r.get("transport_error")):
            yield _row("open_transport", r["transport_error"],
                       f"{conf}; best in the basis {r['transport_best']:.3g}, norm ratio "
                       f"{r['transport_norm_ratio']:.5f}", suffix=r["surface"])
        if pd.notna(r.get("connection_error_bochner")):
            free = ""
            if pd.notna(r.get("peer_first_potpourri3d")):
                free = (f"; the peers' connection Laplacians have the free boundary "
                        f"condition (first eigenvalue {r['peer_first_potpourri3d']:.4g} / "
                        f"{r['peer_first_lagrange']:.4g}, ours 1)")
            yield _row("open_connection", r["connection_error_bochner"],
                       f"{conf}; pointwise Jacobian {r['connection_error_pointwise']:.3g}"
                       f"{free}", suffix=r["surface"])
        if pd.notna(r.get("steady_residual")):
            yield _row("open_steady", r["steady_residual"], conf, suffix=r["surface"],
                       analytic=r["steady_residual_closed"])
        yield _row("open_fluid_energy", r["energy_drift_skew"],
                   f"{conf}; wall flux {r['wall_flux']:.2g}, RK45 drift "
                   f"{r['energy_drift_rk45']:.2g}", suffix=r["surface"])


#: table name -> row builder; a builder may raise KeyError/ValueError/... on a table
#: without the columns it needs, which skips that table's rows
PICKS: dict[str, Callable] = {
    "fig03_slopes": _fig03, "fig04_slopes": _fig04, "fig06_transport": _fig06,
    "lemma_checks": _lemma, "fig02_geodesic_parallels": _fig02,
    "fig12_dirichlet_energy": _fig12, "fluid_steady_states": _steady,
    "fig13_periodic": _fig13, "fig05_killing": _fig05,
    "fig07_transport_smoothness": _fig07, "fig08_parameterization": _fig08,
    "fig09_oloid_geodesic": _fig09, "fig10_symmetry": _fig10, "fig11_smoothest": _fig11,
    "fig14_16_vortices": _fig14,
    "curvature_slopes": _curvature, "connection_spectrum": _connection,
    "beyond_viscosity_rates": _viscosity_rates, "beyond_viscosity": _viscosity_energy,
    "fullres_transport": _fullres, "fullres_singularities": _fullres_singular,
    "rough_meshes": _rough, "open_surfaces": _open, "invariance": _invariance,
}


def build_paper_table(tables: Mapping[str, pd.DataFrame],
                      config: Mapping[str, Any]) -> pd.DataFrame:
    """The paper-vs-ours table from the workflow's tables.

    Missing or empty tables, and tables lacking a needed column, are skipped; rows whose
    "ours" is not finite are dropped.

    Parameters
    ----------
    tables : mapping of str to pandas.DataFrame
        Name (the CSV's stem) -> table.
    config : mapping
        The workflow's resolved config.

    Returns
    -------
    pandas.DataFrame
        One row per claim reached.

    Examples
    --------
    >>> from covder.tools.paper_table import build_paper_table
    >>> build_paper_table({}, {}).empty  # no tables yet: no rows
    True
    """
    rows: list[dict[str, Any]] = []
    for name, pick in PICKS.items():
        df = tables.get(name)
        if df is None or len(df) == 0:
            continue
        try:
            rows += list(pick(tables, config))
        except (KeyError, ValueError, TypeError, IndexError, AttributeError):
            continue
    out = pd.DataFrame(rows, columns=COLUMNS)
    return out[out["ours"].map(lambda v: math.isfinite(v))].reset_index(drop=True)


def _fmt(value: Any) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return ""
    if isinstance(value, float):
        return f"{value:.5g}"
    return str(value).replace("|", "\\|")


def to_markdown(df: pd.DataFrame) -> str:
    """``df`` as a GitHub pipe table (numbers to 5 significant digits, NaN blank).

    Parameters
    ----------
    df : pandas.DataFrame

    Returns
    -------
    str

    Examples
    --------
    >>> import numpy as np
    >>> import pandas as pd
    >>> from covder.tools.paper_table import to_markdown
    >>> print(to_markdown(pd.DataFrame({"a": [1.234567, np.nan], "b": ["x", "y"]})))
    | a | b |
    |---|---|
    | 1.2346 | x |
    |  | y |
    """
    lines = ["| " + " | ".join(map(str, df.columns)) + " |",
             "|" + "|".join("---" for _ in df.columns) + "|"]
    for row in df.itertuples(index=False):
        lines.append("| " + " | ".join(_fmt(v) for v in row) + " |")
    return "\n".join(lines) + "\n"
