"""Paper vs ours: one row per number the paper states or plots (issue 6).

:data:`PAPER_VALUES` holds the paper's own numbers (constants of the paper, with the
figure/section they come from and the analytic value); every "ours" number is read
by :func:`build_paper_table` from the workflow's saved tables (results/tables/*.csv),
never typed here. :func:`to_markdown` renders the table as a pipe table.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from typing import Any

import pandas as pd

__all__ = ["PAPER_VALUES", "COLUMNS", "build_paper_table", "to_markdown"]

#: claim key -> paper value (None where the paper only plots a qualitative result),
#: figure/section, analytic (continuous) value and a one-line claim text
PAPER_VALUES: dict[str, dict[str, Any]] = {
    "fig03_slope": dict(figure="Fig. 3", paper=None, analytic=None,
                        claim="RMSE of ∇̃_U V on the sphere converges polynomially in h "
                              "(log-log slope > 0)"),
    "fig04_slope": dict(figure="Fig. 4", paper=None, analytic=None,
                        claim="RMSE of properties 4-7 on the ellipsoid converges "
                              "polynomially in h (slope m > 0)"),
    "fig06_angle_error": dict(figure="Fig. 6", paper=None, analytic=0.0,
                              claim="parallel-transport angle error decreases with N_D "
                                    "(largest N_D)"),
    "fig06_norm_ratio": dict(figure="Sec. 4.1", paper=1.0, analytic=1.0,
                             claim="Γ_{U,t} (exp of a skew operator) preserves ‖U‖"),
    "fig06_expm": dict(figure="Sec. 4.1", paper=None, analytic=0.0,
                       claim="expm and expm_multiply give the same transport "
                             "(relative difference)"),
    "lemma4_skew": dict(figure="Lemma 4", paper=0.0, analytic=0.0,
                        claim="∇̃_U is antisymmetric for divergence-free U "
                              "(skew defect)"),
    "bracket_uu": dict(figure="Sec. 4 ([U, U] = 0)", paper=0.0, analytic=0.0,
                       claim="[U, U] = 0 (largest residual over the fields)"),
    "fig02_geodesic": dict(figure="Fig. 2", paper=None, analytic=None,
                           claim="‖∇̃_U U‖ is small on geodesic parallels (mean there; "
                                 "analytic = exact mean)"),
    "fig02_elsewhere": dict(figure="Fig. 2", paper=None, analytic=None,
                            claim="‖∇̃_U U‖ away from the geodesic parallels (mean; "
                                  "analytic = exact mean)"),
    "fig12_ours": dict(figure="Fig. 12 / Sec. 5.2", paper=0.9515, analytic=1.0,
                       claim="smallest Dirichlet energy on the unit sphere (ours)"),
    "fig12_knoppel": dict(figure="Fig. 12 / Sec. 5.2", paper=1.0017, analytic=1.0,
                          claim="smallest Dirichlet energy, Knöppel et al. 2013 "
                                "(ours = potpourri3d peer)"),
    "steady_killing": dict(figure="Sec. 5.3 (steady states)", paper=1e-4, analytic=0.0,
                           claim="steady-state residual ‖P_curl(∇̃_U U)‖/‖U‖ of a "
                                 "Killing field (order of)"),
    "fig13_energy": dict(figure="Fig. 13", paper=0.98, analytic=1.0,
                         claim="periodic flow keeps ≥ 98 % of the kinetic energy "
                               "(min ratio)"),
    "fig13_histogram": dict(figure="Fig. 13", paper=0.0, analytic=0.0,
                            claim="vorticity histogram preserved (W1 distance / spread, "
                                  "first vs last frame)"),
    "fig05_killing": dict(figure="Fig. 5 / Sec. 5.2", paper=None, analytic=None,
                          claim="as-Killing-as-possible field: Killing energy relative to a "
                                "random field's (0 for an exact Killing field)"),
    "fig07_smooth": dict(figure="Fig. 7", paper=None, analytic=None,
                         claim="transport along merging flow lines stays smooth: face "
                               "variation of Γ̃_{U,t}(U) (analytic = exact transport's, "
                               "where known)"),
    "fig07_merging": dict(figure="Fig. 7", paper=None, analytic=None,
                          claim="flow lines of U merge: fraction of the traced half flow "
                                "lines that end in a sink"),
    "fig07_angle": dict(figure="Fig. 7", paper=None, analytic=0.0,
                        claim="transport on an irregular mesh: mean angle error vs the "
                              "exact transport"),
    "fig08_bracket": dict(figure="Fig. 8 / Sec. 5.2", paper=None, analytic=0.0,
                          claim="designed commuting field: ∫‖[U, V]‖² in the basis"),
    "fig09_curvature": dict(figure="Fig. 9", paper=None, analytic=None,
                            claim="as-gradient field on the Oloid flows along geodesics: "
                                  "windowed geodesic curvature of its flow lines "
                                  "(analytic = the exact rulings' on this mesh)"),
    "fig09_constant_norm": dict(figure="Fig. 9 / Sec. 5.2", paper=None, analytic=None,
                                claim="with Pottmann et al.'s constant-norm condition the "
                                      "as-gradient field's flow lines are nearly straight: "
                                      "windowed geodesic curvature (analytic = the exact "
                                      "rulings' floor on this mesh)"),
    "fig10_asymmetry": dict(figure="Fig. 10", paper=None, analytic=0.0,
                            claim="symmetric design: asymmetry of the field under the "
                                  "reflection"),
    "fig11_energy": dict(figure="Fig. 11 / Sec. 5.2", paper=None, analytic=None,
                         claim="smoothest field: Dirichlet energy (rank 0) and the "
                               "represented fraction"),
    "fig14_energy": dict(figure="Figs. 14-16", paper=None, analytic=1.0,
                         claim="vortex flows conserve kinetic energy (min ratio)"),
    # beyond the paper (issue 7): the paper's future-work items; paper value None
    "beyond_shape_rmse": dict(figure="beyond the paper: shape operator", paper=None,
                              analytic=0.0,
                              claim="principal curvatures from ∇N (P1 shape operator): "
                                    "relative RMSE on the finest mesh"),
    "beyond_shape_slope": dict(figure="beyond the paper: shape operator", paper=None,
                               analytic=None,
                               claim="principal curvatures from ∇N (P1 shape operator): "
                                     "convergence slope"),
    "beyond_connection": dict(figure="beyond the paper: connection Laplacian", paper=None,
                              analytic=0.0,
                              claim="∇*∇ on the unit sphere has eigenvalues ℓ(ℓ+1) − 1: "
                                    "largest relative error of the first 30"),
    "beyond_viscosity_rate": dict(figure="beyond the paper: viscosity", paper=None,
                                  analytic=None,
                                  claim="viscous decay rate / ν of a single J∇Y_ℓ mode on "
                                        "the sphere"),
    "beyond_viscosity_energy": dict(figure="beyond the paper: viscosity", paper=None,
                                    analytic=0.0,
                                    claim="viscous energy follows the continuum solution "
                                          "(|ratio − analytic| at the end)"),
    "beyond_fullres_angle": dict(figure="beyond the paper: full-resolution transport",
                                 paper=None, analytic=0.0,
                                 claim="transport exp(t∇̃_U) at full resolution (hat "
                                       "basis, expm_multiply) vs the reduced basis: "
                                       "angle error of Γ_{U,2π}U"),
    "beyond_fullres_norm": dict(figure="beyond the paper: full-resolution transport",
                                paper=None, analytic=1.0,
                                claim="full-resolution transport preserves ‖U‖ "
                                      "(‖Γ_{U,2π}U‖/‖U‖)"),
    "beyond_fullres_singular": dict(figure="beyond the paper: full-resolution transport",
                                    paper=None, analytic=0.0,
                                    claim="a field with many singularities (degree-16 "
                                          "gradient): relative error of its transport"),
    # beyond the paper (issue 12): badly shaped triangulations of the same surfaces
    "rough_transport": dict(figure="beyond the paper: rough meshes", paper=None,
                            analytic=0.0,
                            claim="transport Γ_{U,π/2}U on a badly shaped unit sphere: "
                                  "mean angle error (hodge = the paper's bases)"),
    "rough_connection": dict(figure="beyond the paper: rough meshes", paper=None,
                             analytic=0.0,
                             claim="connection Laplacian ℓ = 1, 2 on a badly shaped unit "
                                   "sphere: largest relative eigenvalue error"),
    "rough_dirichlet": dict(figure="beyond the paper: rough meshes", paper=None,
                            analytic=1.0,
                            claim="smallest Dirichlet energy on a badly shaped unit sphere "
                                  "(smoothest_fields)"),
    "rough_steady": dict(figure="beyond the paper: rough meshes", paper=None, analytic=0.0,
                         claim="steady-state residual of a Killing field on a badly shaped "
                               "unit sphere"),
    # beyond the paper (issue 15): open surfaces, against analytic answers
    "open_eigen": dict(figure="beyond the paper: open surfaces", paper=None, analytic=0.0,
                       claim="Neumann eigenvalues on an open surface (hemisphere: ℓ(ℓ+1), "
                             "ℓ <= 3; disk: Bessel zeros): largest relative error"),
    "open_transport": dict(figure="beyond the paper: open surfaces", paper=None,
                           analytic=0.0,
                           claim="transport of the axial rotation on the hemisphere "
                                 "(sphere's holonomy): mean angle error"),
    "open_connection": dict(figure="beyond the paper: open surfaces", paper=None,
                            analytic=0.0,
                            claim="tangential connection Laplacian on the hemisphere "
                                  "(Bochner with the boundary term), first 15 eigenvalues: "
                                  "largest relative error"),
    "open_steady": dict(figure="beyond the paper: open surfaces", paper=None, analytic=None,
                        claim="steady residual of the axial rotation with the wall "
                              "(analytic = the closed sphere's)"),
    "open_fluid_energy": dict(figure="beyond the paper: open surfaces", paper=None,
                              analytic=0.0,
                              claim="wall-bounded Euler flow on an open surface: largest "
                                    "kinetic-energy drift (exponential-skew)"),
    "fig14_rotation": dict(figure="Fig. 14", paper=None, analytic=None,
                           claim="co-rotating vortex pair rotates about its center "
                                 "(rate; analytic = planar point-vortex rate Γ/(π d²))"),
    "fig16_triangle_shape": dict(figure="Fig. 16 (video)", paper=None, analytic=1.0,
                                 claim="three co-rotating vortices turn as a single unit "
                                       "(smallest shortest/longest side of the tracked "
                                       "cores; 0 while two are merged)"),
    "fig16_triangle_enstrophy": dict(figure="Fig. 16 (video)", paper=None, analytic=1.0,
                                     claim="three co-rotating vortices: enstrophy at the "
                                           "end / start (conserved by the Euler equations)"),
    "fig16_triangle_merges": dict(figure="Fig. 16 (video)", paper=1.0, analytic=0.0,
                                  claim="two of the three vortices merge (merge events of "
                                        "the tracked vorticity maxima)"),
    "fig16_triangle_separations": dict(figure="Fig. 16 (video)", paper=1.0, analytic=0.0,
                                       claim="the merged vortices separate again "
                                             "(re-separation events)"),
}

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
    r = t["fig07_transport_smoothness"].iloc[0]
    mesh = str(r["mesh"]).replace("_", " ") if "mesh" in r else "irregular sphere"
    conf = f"{mesh} {int(r['faces'])} faces, N_D={int(r['n_d'])}, N_f={int(r['n_scalar'])}"
    ref = r.get("variation_reference")
    yield _row("fig07_smooth", r["variation_result"], conf,
               analytic=ref if ref is not None and pd.notna(ref) else None)
    yield _row("fig07_merging", r["sinks_U"] / r["half_lines"], conf)
    if "angle_error" in r and pd.notna(r["angle_error"]):
        yield _row("fig07_angle", r["angle_error"], conf)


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
    "rough_meshes": _rough, "open_surfaces": _open,
}


def build_paper_table(tables: Mapping[str, pd.DataFrame],
                      config: Mapping[str, Any]) -> pd.DataFrame:
    """The paper-vs-ours table from the workflow's tables (name -> DataFrame, name =
    the CSV's stem). Missing or empty tables, and tables lacking a needed column, are
    skipped; rows whose "ours" is not finite are dropped."""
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
    """``df`` as a GitHub pipe table (numbers to 5 significant digits, NaN blank)."""
    lines = ["| " + " | ".join(map(str, df.columns)) + " |",
             "|" + "|".join("---" for _ in df.columns) + "|"]
    for row in df.itertuples(index=False):
        lines.append("| " + " | ".join(_fmt(v) for v in row) + " |")
    return "\n".join(lines) + "\n"
