"""Tests of the million-face pipeline bench (covder.tools.bench.million, issue 26 item 3)
on the jittered sphere of level 2 (320 faces; the command at the quick sizes on level
1), inline: every stage
writes its row with a finite time and peak, and each stage's check means something
(the unit sphere's eigenvalue 2, a rotation keeps the transported field's norm, the
smoothest energy is 1 and below a random field's, the skew integrator conserves the
fluid's energy to round-off)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from covder.apps import design as apps_design
from covder.tools.bench import million
from covder.tools.bench.command import main
from covder.tools.bench.runner import Runner

INLINE = Runner("inline")


@pytest.fixture(scope="module")
def table() -> pd.DataFrame:
    # 20 fields on 162 vertices: the transported norm within 1e-4 (40 fields, the
    # quick plan's, give 5e-3 here: their top modes are barely resolved)
    return million.bench_million((2,), 20, 30, 50, runner=INLINE)


def _row(df: pd.DataFrame, stage: str) -> pd.Series:
    return df.set_index("stage").loc[stage]


def test_every_stage_has_its_row(table):
    assert list(table.columns) == million.COLUMNS
    assert table["stage"].tolist() == [*million.STAGES, "pipeline"]
    assert (table["faces"] == 320).all() and (table["level"] == 2).all()
    for col in ("seconds", "cpu_s", "peak_mb", "process_peak_mb"):
        v = table[col].to_numpy(float)
        assert np.isfinite(v).all() and (v >= 0).all(), col
    assert (table["process_peak_mb"] > 10).all()  # an interpreter's RSS at the least
    stages = table[table["stage"] != "pipeline"]
    assert stages["check"].notna().all()


def test_pipeline_row_sums_the_stages(table):
    stages, total = table.iloc[:-1], _row(table, "pipeline")
    assert total["seconds"] == pytest.approx(stages["seconds"].sum())
    assert total["cpu_s"] == pytest.approx(stages["cpu_s"].sum())
    assert total["process_peak_mb"] == stages["process_peak_mb"].max()
    assert total["bar_seconds"] == 300 and total["bar_peak_mb"] == 18 * 1024
    # a 320-face pipeline is far inside both bars
    assert bool(total["within_bars"]) is True


def test_checks_mean_something(table):
    # the unit sphere's first nonzero Laplacian and 1-form eigenvalue is 2 (measured
    # 1.9949 on this jittered level-2 mesh)
    for stage in ("scalar_basis", "vector_basis"):
        assert _row(table, stage)["value"] == pytest.approx(2.0, abs=0.02)
    # transport along a rotation is an isometry: measured 1 + 9e-5
    tr = _row(table, "transport")
    assert tr["value"] == pytest.approx(1.0, abs=1e-3)
    # the smoothest energy: 1 on the unit sphere (measured 1.03 here), a random field's
    # of the same basis far above
    sm = _row(table, "smoothest")
    assert sm["value"] == pytest.approx(1.0, abs=0.1)
    assert sm["value"] < 0.5 * sm["reference"]
    assert _row(table, "fluid_model")["value"] >= 3  # at least the three rotations
    assert _row(table, "fluid_tensor")["value"] > 0
    # the skew exponential integrator conserves the energy to round-off (measured 3e-15)
    assert 0 <= _row(table, "fluid_run")["value"] < 1e-10


def test_a_failed_stage_keeps_the_stages_before(monkeypatch, capsys):
    def broken(*args, **kwargs):
        raise ValueError("no smoothest field today")

    monkeypatch.setattr(apps_design, "smoothest_fields", broken)  # what the task calls
    df = million.bench_million((1,), 12, 20, 10, runner=INLINE)
    assert df["stage"].tolist() == ["mesh", "scalar_basis", "vector_basis", "transport",
                                    "pipeline"]
    total = _row(df, "pipeline")
    assert "(stopped)" in total["call"] and bool(total["within_bars"]) is False
    assert total["check"] == "smoothest FAILED: ValueError: no smoothest field today"
    assert total["check"] in capsys.readouterr().err


def test_a_stage_too_large_is_refused_before_it_starts(monkeypatch, capsys):
    monkeypatch.setattr(million, "available_bytes", lambda: 2.0**20)  # 1 MiB free
    df = million.bench_million((1,), 12, 20, 10, runner=INLINE)
    assert df["stage"].tolist() == ["mesh", "pipeline"]
    why = _row(df, "pipeline")["check"]
    assert why.startswith("scalar_basis refused: ScalarBasis(20) needs about ")
    assert why.endswith("GiB, 0.0 GiB available")
    assert why in capsys.readouterr().err


def test_the_stage_estimates_are_the_measured_ones():
    # peaks above the bases measured with (N_f, N_D) = (400, 300), r = 143, after the
    # face chunking: transport 78 / 269 MiB and design energies 193 / 207 MiB at levels
    # 5 / 6 (20,480 / 81,920 faces; energies 213 at level 5 with frame storage); the
    # model build 112 / 454; the tensor (frame storage, row blocks, A from the face
    # functions) 98 / 248 (and 745 at level 7)
    for faces, measured in ((20480, 213), (81920, 269)):
        est = million.reduced_operator_bytes(faces, 400, 300) / 2**20
        assert measured <= est <= 1.15 * measured, faces
    for faces, measured in ((20480, 112), (81920, 454)):
        est = million.fluid_model_bytes(faces, 400, 300) / 2**20
        assert measured <= est <= 1.15 * measured, faces
    for faces, measured in ((20480, 98), (81920, 248), (327680, 745)):
        est = million.fluid_tensor_bytes(faces, 143) / 2**20
        assert measured <= est <= 1.15 * measured, faces
    # level 7 (327,680 faces) with frame storage: the transport 650, energies 661, model
    # 946 MiB; the estimates err high there
    assert 661 <= million.reduced_operator_bytes(327680, 400, 300) / 2**20 <= 2 * 661
    assert 946 <= million.fluid_model_bytes(327680, 400, 300) / 2**20 <= 2 * 946


def test_the_command_writes_million_csv(tmp_path, monkeypatch):
    from covder.tools.bench import report

    monkeypatch.setattr(report, "plot_scaling", lambda tables, path: None)  # matplotlib
    assert main(["--quick", "--tasks", "million", "--million-levels", "1",
                 "--million-sizes", "12", "20", "10", "--runner", "inline",
                 "--out", str(tmp_path)]) == 0
    df = pd.read_csv(tmp_path / "million.csv")
    assert df["stage"].tolist() == [*million.STAGES, "pipeline"]
    assert (df["faces"] == 80).all()
    assert "## A million-face scan end to end" in (tmp_path / "README.md").read_text()
