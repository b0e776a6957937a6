"""covder.paper_table: the paper-vs-ours rows are picked from the right table rows,
and missing or incomplete tables are skipped, never a crash."""

from __future__ import annotations

import pandas as pd
import pytest

from covder.tools.paper_table import COLUMNS, PAPER_VALUES, build_paper_table, to_markdown

CONFIG = {"fig03": {"n_scalar_default": 25}, "fig04": {"n_scalar": 100},
          "fluids": {"periodic": {"n_scalar": 49}}}


def _tables():
    return {
        "fig03_slopes": pd.DataFrame({
            "pair": ["paper", "paper", "generic"], "n_scalar": [0, 25, 25],
            "slope": [9.0, 1.5, 1.2], "levels": [3, 3, 3], "finest_rmse": [0.1] * 3}),
        "fig06_transport": pd.DataFrame({
            "n_d": [15, 60, 30], "faces": [1280] * 3, "n_scalar": [50] * 3,
            "angle_error": [1.7, 0.4, 1.1], "norm_ratio": [1.0, 0.999, 1.0],
            "expm_multiply_rel": [1e-16, 3e-15, 2e-16]}),
        "fig12_dirichlet_energy": pd.DataFrame({
            "level": [3, 5, 4], "faces": [1280, 20480, 5120], "n_fields": [100] * 3,
            "n_scalar": [100] * 3, "ours": [0.99, 0.9997, 0.998],
            "potpourri3d": [0.9, 0.9999, 0.95], "lagrange": [0.8, 0.9998, 0.85]}),
        "fluid_steady_states": pd.DataFrame({
            "level": [5, 6, 6, 6], "n_faces": [20480, 81920, 81920, 81920],
            "n_scalar": [49, 49, 100, 49], "curl": ["whitney"] * 4,
            "poisson": ["galerkin"] * 4, "field": ["killing", "killing", "killing", "J grad Y"],
            "residual": [1e-4, 2e-5, 7.0, 9.0]}),
        # a smoke-sized table without the columns the pick needs: skipped
        "lemma_checks": pd.DataFrame({"field": ["rotation (0, z, -y)"], "faces": [80]}),
    }


def test_picks_the_right_rows():
    df = build_paper_table(_tables(), CONFIG)
    assert list(df.columns) == COLUMNS
    fig03 = df[df["figure"] == "Fig. 3"]
    assert sorted(fig03["ours"]) == [1.2, 1.5]  # n_scalar_default rows, not N_f = 0
    by_claim = {c: r for c, r in zip(df["claim"], df.itertuples(index=False), strict=True)}
    angle = by_claim[PAPER_VALUES["fig06_angle_error"]["claim"]]
    assert angle.ours == 0.4 and "N_D=60" in angle.config  # the largest N_D
    assert by_claim[PAPER_VALUES["fig06_norm_ratio"]["claim"]].ours == 0.999
    assert by_claim[PAPER_VALUES["fig06_expm"]["claim"]].ours == 3e-15
    ours = by_claim[PAPER_VALUES["fig12_ours"]["claim"]]
    assert (ours.ours, ours.potpourri3d, ours.lagrange) == (0.9997, 0.9999, 0.9998)
    assert ours.paper == 0.9515 and ours.analytic == 1.0
    assert by_claim[PAPER_VALUES["fig12_knoppel"]["claim"]].paper == 1.0017
    steady = df[df["figure"].str.startswith("Sec. 5.3")]
    assert steady["ours"].tolist() == [2e-5]  # Killing, densest level, default N_f
    assert steady["paper"].tolist() == [1e-4]


def test_missing_and_incomplete_tables_are_skipped():
    df = build_paper_table(_tables(), CONFIG)
    assert not df["figure"].str.startswith("Lemma").any()
    assert not df["figure"].eq("Fig. 13").any()  # no fig13 table at all
    assert build_paper_table({}, {}).empty
    empty = {name: pd.DataFrame() for name in _tables()}
    assert build_paper_table(empty, CONFIG).empty


def test_falls_back_to_the_largest_n_scalar():
    tables = _tables()
    tables["fig03_slopes"] = tables["fig03_slopes"].assign(n_scalar=[0, 50, 50])
    df = build_paper_table(tables, CONFIG)  # no N_f = 25 rows: the largest, 50
    fig03 = df[df["figure"] == "Fig. 3"]
    assert sorted(fig03["ours"]) == [1.2, 1.5] and fig03["config"].str.contains("N_f=50").all()


def test_to_markdown_is_a_pipe_table():
    df = build_paper_table(_tables(), CONFIG)
    md = to_markdown(df).splitlines()
    assert md[0].startswith("| claim | figure | paper")
    assert len(md) == len(df) + 2
    assert all(line.count("|") >= len(COLUMNS) + 1 for line in md)
    assert "0.9515" in "\n".join(md)


def test_beyond_the_paper_rows():
    tables = {
        "curvature_slopes": pd.DataFrame({
            "shape": ["ellipsoid"] * 3, "method": ["covder", "covder_full", "lagrange"],
            "levels": ["3-6"] * 3, "slope": [1.4, 0.5, 1.0],
            "rmse_rel_finest": [8e-4, 2.5e-2, 2.6e-3]}),
        "connection_spectrum": pd.DataFrame({
            "index": [0, 1], "analytic": [1.0, 5.0], "covder": [0.999, 5.01],
            "potpourri3d": [1.0, 4.99], "lagrange": [1.0, 5.0], "n_fields": [300] * 2,
            "n_scalar": [200] * 2, "faces": [20480] * 2}),
        "beyond_viscosity_rates": pd.DataFrame({
            "method": ["exponential-skew", "RK45"], "operator": ["deformation"] * 2,
            "degree": [2, 2], "rate_coefficient": [3.998, 3.9], "analytic_coefficient": [4.0] * 2,
            "n_faces": [20480] * 2, "n_vector": [300] * 2, "n_scalar": [49] * 2,
            "viscous_n_scalar": [100] * 2, "viscosity": [0.05] * 2}),
    }
    df = build_paper_table(tables, CONFIG)
    beyond = df[df["figure"].str.startswith("beyond the paper")]
    shape = beyond[beyond["claim"].str.contains("relative RMSE")].iloc[0]
    assert (shape["ours"], shape["lagrange"]) == (8e-4, 2.6e-3)
    spec = beyond[beyond["claim"].str.contains("ℓ\\(ℓ\\+1\\) − 1")].iloc[0]
    assert abs(spec["ours"] - 0.01 / 5) < 1e-12 and abs(spec["potpourri3d"] - 0.01 / 5) < 1e-12
    rate = beyond[beyond["claim"].str.contains("decay rate")]
    assert list(rate["ours"]) == [3.998] and list(rate["analytic"]) == [4.0]


def test_triangle_rows_come_from_the_vortex_table():
    common = {"n_faces": 56172, "n_vector": 300, "n_scalar": 1200, "method": "exponential-skew",
              "energy_ratio_min": 1.0, "smoothing": 0.001, "enstrophy_ratio_end": 1.04}
    vortices = pd.DataFrame([
        {**common, "run": "fig16_triangle", "kind": "triangle", "separation": 0.15,
         "t_end": 0.3, "angle_end": 5.2, "side_ratio_min": 0.8, "merges": 0, "separations": 0},
        {**common, "run": "fig15_scan_pair", "kind": "counter-rotating pair",
         "separation": 0.12, "t_end": 1.0}])
    df = build_paper_table({"fig14_16_vortices": vortices}, CONFIG)
    by_claim = df.set_index("claim")
    shape = by_claim.loc[PAPER_VALUES["fig16_triangle_shape"]["claim"] + " [fig16_triangle]"]
    assert shape.ours == 0.8 and shape.analytic == 1.0 and "turned 5.20 rad" in shape.config
    merges = by_claim.loc[PAPER_VALUES["fig16_triangle_merges"]["claim"] + " [fig16_triangle]"]
    assert merges.ours == 0 and merges.paper == 1.0
    assert df["claim"].str.contains("fig15_scan_pair").sum() == 1  # only its energy row


def test_the_paper_values_file_is_checked(tmp_path):
    from covder.tools.paper_table import PAPER_VALUES_FILE, load_paper_values

    assert load_paper_values(PAPER_VALUES_FILE) == PAPER_VALUES
    assert PAPER_VALUES["fig12_ours"]["paper"] == 0.9515  # a number the paper states
    assert PAPER_VALUES["steady_killing"]["paper"] == 1e-4
    bad = tmp_path / "bad.yaml"
    bad.write_text("fig03_slope: {figure: Fig. 3, paper: many, analytic: null, claim: x}\n")
    with pytest.raises(ValueError, match=r"fig03_slope.paper must be a number"):
        load_paper_values(bad)
    bad.write_text("fig03_slope: {figure: Fig. 3, paper: 1.0}\n")
    with pytest.raises(ValueError, match="entry 'fig03_slope' must have exactly the fields"):
        load_paper_values(bad)


def test_issue_24_rows():
    """Figure 7's ratio, the colliding pairs' turns, the triangle's end shape and the
    invariance claims, each with the paper's words and a verdict computed from the
    numbers."""
    fig07 = pd.DataFrame({
        "mesh": ["cow"] * 2, "faces": [5804] * 2, "n_d": [50, 300], "n_scalar": [100] * 2,
        "variation_U": [0.066] * 2, "variation_result": [0.16, 0.30],
        "variation_result_norm_flown": [0.17, 0.276], "sinks_U": [120] * 2,
        "half_lines": [300] * 2, "variation_flow_reference": [0.389] * 2,
        "variation_flow_reference_projected": [0.126, 0.24],
        "angle_to_flow_reference": [1.8, 1.23], "norm_error": [0.59, 0.52],
        "norm_error_flown": [0.28] * 2, "flow_reference_stopped": [0.16] * 2})
    common = {"n_faces": 5120, "n_vector": 300, "n_scalar": 200, "method": "exponential-skew",
              "energy_ratio_min": 1.0, "smoothing": 0.0, "enstrophy_ratio_end": 1.0}
    vortices = pd.DataFrame([
        {**common, "run": "pairs", "kind": "colliding pairs", "separation": 0.4, "gap": 0.5,
         "t_end": 3.0, "t_collision": 1.15, "direction_a_before": 0.3,
         "direction_b_before": 179.7, "direction_upper_after": 90.8,
         "direction_lower_after": -90.9, "partners_end": "0-3 1-2", "turn_0": 90.6,
         "turn_1": 91.1, "turn_2": 89.4, "turn_3": 88.9},
        {**common, "run": "tri", "kind": "triangle", "separation": 0.15, "t_end": 1.0,
         "angle_end": 3.0, "side_ratio_min": 0.0, "side_ratio_end": 0.8, "merges": 1,
         "separations": 1, "merge_time": 0.4, "merged_fraction": 0.2}])
    rows = []
    for deformation, level, h in (("rigid", 4, 0.06), ("cylinder", 32, 0.08),
                                  ("cylinder", 64, 0.04)):
        for n in (25, 100, 0):
            big = deformation == "cylinder"
            rows.append({"deformation": deformation, "surface": "s", "level": level,
                         "faces": 100, "h": h, "construction": "p1", "gradient": "p1",
                         "n_scalar": n, "quantity": "covariant_derivative",
                         "change": (h / (1 + n / 25) if big else 1e-13)})
    tables = {"fig07_transport_smoothness": fig07, "fig14_16_vortices": vortices,
              "invariance": pd.DataFrame(rows)}
    df = build_paper_table(tables, CONFIG).set_index("claim")
    ratio = df.loc[PAPER_VALUES["fig07_smooth_ratio"]["claim"]]
    assert ratio.ours == pytest.approx(0.30 / 0.066) and ratio.analytic == pytest.approx(
        0.389 / 0.066)
    assert "does not hold" in ratio.config and "N_D=50" in ratio.config
    assert "although the flow lines of U might split" in ratio.name  # the paper's words
    assert df.loc[PAPER_VALUES["fig07_smooth"]["claim"]].ours == 0.30  # the largest N_D
    turn = df.loc[PAPER_VALUES["fig16_collision_turn"]["claim"] + " [pairs, vortex 3]"]
    assert (turn.ours, turn.paper) == (88.9, 90.0) and "0-3 1-2" in turn.config
    assert df.loc[PAPER_VALUES["fig16_collision_time"]["claim"] + " [pairs]"].ours == 1.15
    assert df.loc[PAPER_VALUES["fig16_triangle_end"]["claim"] + " [tri]"].ours == 0.8
    rigid = df.loc[PAPER_VALUES["invariance_rigid_truncated"]["claim"] + " [p1]"]
    assert rigid.ours == 1e-13 and "does not hold" in rigid.config
    full = df.loc[PAPER_VALUES["invariance_isometric_full"]["claim"]]
    assert full.ours == 0.04 and "slope 1.00" in full.config and "holds" in full.config
    trunc = df.loc[PAPER_VALUES["invariance_isometric_truncated"]["claim"] + " [p1 gradient]"]
    assert trunc.ours < 0 and "holds (decreasing)" in trunc.config
