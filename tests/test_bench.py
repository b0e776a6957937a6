"""Tests of covder.tools.bench on tiny icospheres (levels 1-3): the tables have their
columns, their derived columns (speed-ups, splits, ratios) agree with the measured
ones, and the eigenvalue checks they report are recounted against dense LAPACK. Most
run inline; one goes through a spawned worker to exercise the subprocess path."""

from __future__ import annotations

import importlib.util

import numpy as np
import pandas as pd
import pytest
import scipy.linalg as sla

import covder
from covder import shapes
from covder.core import dec, resources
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


def _consistent_timing(df):
    """A best-of-three time under FAST_S, one run at or above it (repeat=True rows)."""
    fast = df["seconds"] < resources.FAST_S
    assert (df.loc[fast, "runs"] == resources.REPEATS).all()
    assert (df.loc[~fast, "runs"] == 1).all()


def test_bases_and_nabla_tables():
    df = bench.bench_bases(levels=(2,), direct_levels=(2,), n_vector=12, n_scalar=16,
                           runner=INLINE, nabla_u=True)
    assert {"task", "level", "faces", "size", "seconds", "runs", "peak_mb"} <= set(df.columns)
    tasks = set(df["task"])
    assert {"vector_basis", "scalar_basis", "laplacian1_direct", "nabla_u_matrix",
            "nabla_u_matrix_first"} <= tasks
    _consistent_timing(df[df["task"] != "nabla_u_matrix_first"])  # that one runs once
    vb = df[df["task"] == "vector_basis"].iloc[0]
    # the library's own eigen / sharp split is a split of the row's time
    assert 0 < vb["eigen_s"] and 0 <= vb["sharp_s"]
    assert vb["eigen_s"] + vb["sharp_s"] <= vb["seconds"]
    direct = df[df["task"] == "laplacian1_direct"].iloc[0]
    assert direct["edges"] == 480
    assert direct["direct_over_split"] == pytest.approx(direct["seconds"] / vb["seconds"])
    nab = bench.nabla_rows(df)
    assert set(nab["task"]) == {"nabla_u_matrix", "nabla_u_matrix_first"}
    # eig_mismatches counts what the direct (single-vector, unchecked) eigsh gets wrong:
    # recounted here against dense LAPACK, with the split solve itself exact
    mesh = shapes.icosphere(2)
    K1, M1 = dec.laplacian1_pencil(mesh)
    exact = sla.eigh(K1.toarray(), np.diag(M1.diagonal()), eigvals_only=True)[:12]
    split = covder.VectorBasis(mesh, 12, n_scalar=None).eigenvalues
    np.testing.assert_allclose(split, exact, rtol=1e-10)  # measured 2e-15
    w = bench.bases._w_laplacian1_direct(level=2, size=12)["eigenvalues"]
    missed = int(np.sum(np.abs(w - exact) > 1e-6 * exact))
    assert direct["eig_mismatches"] == missed  # 2 here: ARPACK misses cluster copies
    assert direct["max_rel_eig_diff"] == pytest.approx(np.max(np.abs(w - split) / split))


def test_eigensolvers_table():
    """The speed-ups are the baselines' times over the rows', and every solver's
    eigenvalues equal its baseline's to 1e-10 (issue 26)."""
    df = bench.bench_eigensolvers(levels=(3,), baseline_levels=(3,), k_scalar=30,
                                  k_vector=40, runner=INLINE)
    assert set(zip(df["task"], df["solver"], strict=True)) == {
        ("scalar_basis", "textbook"), ("scalar_basis", "arpack"), ("scalar_basis", "lanczos"),
        ("vector_basis", "arpack"), ("vector_basis", "lanczos")}
    _consistent_timing(df[df["solver"] != "textbook"])  # the textbook call runs once
    t = df.set_index(["task", "solver"])["seconds"]
    for (task, solver), row in df.set_index(["task", "solver"]).iterrows():
        assert row["speedup_textbook"] == pytest.approx(t["scalar_basis", "textbook"]
                                                        / row["seconds"])
        if solver == "textbook" or (task, solver) == ("vector_basis", "arpack"):
            assert np.isnan(row["speedup"]) and np.isnan(row["max_rel_eig_diff"])
            continue
        base = ("scalar_basis", "textbook") if task == "scalar_basis" else (
            "vector_basis", "arpack")
        assert row["speedup"] == pytest.approx(t[base] / row["seconds"])
        assert row["max_rel_eig_diff"] <= 1e-10  # measured 1e-14


def test_scale_table():
    """The million-face rows' bookkeeping on a small sphere: the bytes returned are
    the basis's own array, its peak ratio is peak / returned, and the eigensolver's
    split is part of the row's time."""
    df = bench.bench_scale(levels=(3,), k_scalar=20, k_vector=30, runner=INLINE)
    assert list(df["task"]) == ["scalar_basis", "vector_basis"]
    sb, vb = df.iloc[0], df.iloc[1]
    assert sb["returned_mb"] * 2**20 == 1280 * 20 * 8
    assert vb["returned_mb"] * 2**20 == 30 * 1280 * 3 * 8
    assert (df["held_mb"] >= df["returned_mb"]).all()
    assert np.allclose(df["peak_over_returned"], df["peak_mb"] / df["returned_mb"])
    parts = df[["plan_s", "slices_s", "rayleigh_ritz_s"]]
    # the parts come from the eigensolver's log line, rounded to 0.01 s (± 0.005 each, up
    # to two eigensolves of three parts): at 1,280 faces a sum of 0.06 against 0.0576 s;
    # a Rayleigh-Ritz step under 5 ms (a quiet machine: 4 ms measured) is logged as 0.00
    assert (parts >= 0).all().all() and (parts["slices_s"] > 0).all()
    assert (parts.sum(axis=1) <= df["seconds"] + 0.03).all()
    assert not df["spilled"].any()  # 1,280 faces fit the workspace budget
    from covder.reduced.eigensolver import memory
    from covder.tools.bench.scale import icosphere_sizes

    mesh = icosphere_sizes(3)
    assert sb["estimate_mb"] * 2**20 == pytest.approx(memory.scalar_basis_bytes(mesh, 20, "hodge"))
    assert vb["estimate_mb"] * 2**20 == pytest.approx(memory.vector_basis_bytes(mesh, 30, "hodge"))
    assert (df["cpu_s"] > 0).all()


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


def test_scale_table_says_when_the_solver_spilled(monkeypatch):
    """A zero workspace budget makes the scalar basis spill (the million-face
    regime); the row says so."""
    from covder.reduced.eigensolver import slicing

    monkeypatch.setattr(slicing, "WORKSPACE_BYTES", 0)
    df = bench.bench_scale(levels=(3,), k_scalar=20, k_vector=30, runner=INLINE)
    assert bool(df.iloc[0]["spilled"])


def test_measure_reports_the_peak_above_the_base_in_mib(monkeypatch):
    from types import SimpleNamespace

    monkeypatch.setattr(resources, "_reset_peak", lambda: True)
    monkeypatch.setattr(resources, "_proc_status_kib", lambda field: 1000)
    monkeypatch.setattr(resources, "_self_peak_kib", lambda: 1000 + 50 * 1024)
    monkeypatch.setattr(resources.resource, "getrusage",
                        lambda who: SimpleNamespace(ru_maxrss=1000 + 10 * 1024))
    m = resources.measure(lambda: None, repeat=False)
    assert (m.peak_mb, m.children_peak_mb, m.runs) == (50.0, 10.0, 1)


def test_proc_status_is_none_when_proc_cannot_be_read(monkeypatch):
    import builtins

    def no_proc(*args, **kwargs):
        raise PermissionError("no /proc here")

    monkeypatch.setattr(builtins, "open", no_proc)
    assert resources._proc_status_kib("VmRSS") is None
