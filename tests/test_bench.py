"""Smoke tests of covder.tools.bench on tiny icospheres (levels 1-2): the tables have their
columns and the times are positive. Most run inline; one goes through a spawned
worker to exercise the subprocess path."""

from __future__ import annotations

import importlib.util

import numpy as np
import pandas as pd
import pytest

from covder.core import resources
from covder.tools import bench

INLINE = bench.Runner("inline")

needs_lagrange = pytest.mark.skipif(importlib.util.find_spec("lagrange") is None,
                                    reason="adobe-lagrange not installed")
needs_pp3d = pytest.mark.skipif(importlib.util.find_spec("potpourri3d") is None,
                                reason="potpourri3d not installed")

COVARIANT_COLUMNS = ["level", "faces", "covder_assembly_s", "covder_apply_s", "covder_total_s",
                     "lagrange_s", "ratio", "covder_peak_mb", "lagrange_peak_mb"]


def test_measure_times_and_memory():
    m = resources.measure(lambda: np.ones(4_000_000), keep=True)  # ~30 MiB
    assert m.seconds > 0 and m.runs == resources.REPEATS
    assert m.result.shape == (4_000_000,)
    assert m.peak_mb > 10  # the array's pages count (RSS high-water mark)


@needs_lagrange
def test_covariant_derivative_table():
    df = bench.bench_covariant_derivative(levels=(1, 2), runner=INLINE)
    assert list(df.columns[: len(COVARIANT_COLUMNS)]) == COVARIANT_COLUMNS
    assert df["faces"].tolist() == [80, 320]
    for col in ("covder_assembly_s", "covder_apply_s", "covder_total_s", "lagrange_s", "ratio"):
        assert (df[col] > 0).all(), col
    assert (df[["covder_peak_mb", "lagrange_peak_mb"]] >= 0).all().all()


def test_bases_and_nabla_tables():
    df = bench.bench_bases(levels=(2,), direct_levels=(2,), n_vector=12, n_scalar=16,
                           runner=INLINE, nabla_u=True)
    assert {"task", "level", "faces", "size", "seconds", "runs", "peak_mb"} <= set(df.columns)
    tasks = set(df["task"])
    assert {"vector_basis", "scalar_basis", "laplacian1_direct", "nabla_u_matrix",
            "nabla_u_matrix_first"} <= tasks
    assert (df["seconds"] > 0).all()
    vb = df[df["task"] == "vector_basis"].iloc[0]
    assert vb["eigen_s"] > 0 and vb["sharp_s"] >= 0
    direct = df[df["task"] == "laplacian1_direct"].iloc[0]
    assert direct["edges"] == 480 and direct["direct_over_split"] > 0
    nab = bench.nabla_rows(df)
    assert set(nab["task"]) == {"nabla_u_matrix", "nabla_u_matrix_first"}
    assert direct["eig_mismatches"] >= 0


@needs_lagrange
@needs_pp3d
def test_peers_table():
    df = bench.bench_peers(levels=(1,), runner=INLINE)
    assert list(df.columns) == ["tool", "operation", "level", "faces", "seconds", "runs",
                                "peak_mb", "loadavg"]
    ops = set(zip(df["tool"], df["operation"], strict=True))
    assert ("potpourri3d", "connection_laplacian") in ops
    assert ("potpourri3d", "transport_tangent_vector_cold") in ops
    assert ("lagrange", "connection_laplacian") in ops
    assert (df["seconds"] > 0).all()


@needs_lagrange
def test_spawned_worker_and_outputs(tmp_path):
    """One measurement in a spawned worker, then the CSV, plot and README writers."""
    with bench.Runner("reuse") as runner:
        df = bench.bench_covariant_derivative(levels=(1,), runner=runner)
    assert (df[["covder_total_s", "lagrange_s"]] > 0).all().all()
    bench.write_csv(df, tmp_path / "covariant_derivative.csv")
    back = pd.read_csv(tmp_path / "covariant_derivative.csv")
    assert set(COVARIANT_COLUMNS) <= set(back.columns)
    bench.plot_scaling({"covariant_derivative": df}, tmp_path / "scaling.png")
    assert (tmp_path / "scaling.png").stat().st_size > 1000
    bench.write_readme({"covariant_derivative": df}, tmp_path / "README.md", mode="test",
                       elapsed=1.0, load=(0.0, 0.0))
    assert "ratio" in (tmp_path / "README.md").read_text()
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no temporaries
