"""The Snakemake workflow end to end on the smoke config, its config validation and its
target planning; plus the provenance sidecars its tables carry.

Each test runs snakemake (the one installed next to this interpreter) in a copy of
the workflow in a temporary directory, so the repository's results/ is never touched.
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from covder import provenance

pytestmark = pytest.mark.workflow

ROOT = Path(__file__).resolve().parents[1]
SNAKEMAKE = Path(sys.executable).with_name("snakemake")
WORKFLOW_FILES = ("Snakefile", "workflow", "config", "profiles")

FIGURES = ["results/figures/fig03_sphere_convergence.png",
           "results/figures/fig04_ellipsoid_properties.png"]
TABLE_COLUMNS = {
    "fig03_sphere_convergence": ["level", "faces", "h", "pair", "n_scalar", "rmse",
                                 "rel_rmse", "slope"],
    "fig03_slopes": ["pair", "n_scalar", "slope", "levels", "finest_rmse"],
    "fig04_ellipsoid_properties": ["level", "faces", "h", "property", "rmse", "rel_rmse",
                                   "slope"],
    "fig04_slopes": ["property", "slope", "levels", "finest_rmse"],
}


def _copy_workflow(dest: Path) -> Path:
    for name in WORKFLOW_FILES:
        src = ROOT / name
        if src.is_dir():
            shutil.copytree(src, dest / name, ignore=shutil.ignore_patterns("__pycache__"))
        else:
            shutil.copy2(src, dest / name)
    return dest


def _snakemake(cwd: Path, *args: str, timeout: float = 600) -> subprocess.CompletedProcess:
    """Run snakemake in ``cwd``; stdout and stderr merged into ``.stdout``."""
    return subprocess.run([str(SNAKEMAKE), *args], cwd=cwd, stdout=subprocess.PIPE,
                          stderr=subprocess.STDOUT, text=True, timeout=timeout)


def _job_stats(output: str) -> dict[str, int]:
    """The 'Job stats' table of a snakemake (dry) run as {rule: count}."""
    block = output.split("Job stats:", 1)[1]
    stats = {}
    for line in block.splitlines()[3:]:
        m = re.fullmatch(r"\s*(\w+)\s+(\d+)\s*", line)
        if not m:
            break
        stats[m[1]] = int(m[2])
    return stats


# --------------------------------------------------------------------------- end to end
@pytest.fixture(scope="module")
def smoke_run(tmp_path_factory):
    """The smoke workflow run once from an empty results/ in a fresh copy."""
    wd = _copy_workflow(tmp_path_factory.mktemp("smoke"))
    proc = _snakemake(wd, "--cores", "2", "--configfile", "config/smoke.yaml")
    return wd, proc


def test_smoke_workflow_runs_to_completion(smoke_run):
    wd, proc = smoke_run
    assert proc.returncode == 0, proc.stdout[-5000:]
    for fig in FIGURES:
        path = wd / fig
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", fig
        assert path.stat().st_size > 20_000, fig


def test_smoke_tables_have_the_expected_columns_and_finite_values(smoke_run):
    wd, proc = smoke_run
    assert proc.returncode == 0, proc.stdout[-5000:]
    smoke = {"sphere_levels": [1, 2, 3], "ellipsoid_levels": [2, 3, 4]}
    for name, columns in TABLE_COLUMNS.items():
        df = pd.read_csv(wd / f"results/tables/{name}.csv")
        assert list(df.columns) == columns, name
        assert len(df) > 0, name
        numeric = df.select_dtypes("number").to_numpy()
        assert np.isfinite(numeric).all(), name
        record = json.loads((wd / f"results/tables/{name}.provenance.json").read_text())
        assert record["config"]["sphere_levels"] == smoke["sphere_levels"]
        assert record["versions"]["numpy"] == np.__version__
        assert {"covder", "scipy", "pymeshlab", "snakemake"} <= set(record["versions"])
        assert record["inputs"] and all(len(i["sha256"]) == 64 for i in record["inputs"])
    fig03 = pd.read_csv(wd / "results/tables/fig03_sphere_convergence.csv")
    assert sorted(fig03["level"].unique()) == smoke["sphere_levels"]
    assert set(fig03["pair"]) == {"paper", "generic"}
    assert set(fig03["n_scalar"]) == {0, 25, 50}  # full resolution + fig03_n_scalars
    fig04 = pd.read_csv(wd / "results/tables/fig04_ellipsoid_properties.csv")
    assert sorted(fig04["level"].unique()) == smoke["ellipsoid_levels"]
    assert sorted(fig04["property"].unique()) == [3, 4, 5, 6, 7]
    assert fig04.loc[fig04["property"] == 3, "rmse"].max() < 1e-12  # linearity is exact


def test_smoke_workflow_logs_every_job(smoke_run):
    wd, proc = smoke_run
    assert proc.returncode == 0, proc.stdout[-5000:]
    logs = list((wd / "results/logs").rglob("*.log"))
    # 6 meshes, 6 scalar and 3 vector bases, 3 + 3 experiments, 2 tables, 2 figures
    assert len(logs) == 25
    assert all(p.stat().st_size > 0 for p in logs)
    assert (wd / "results/benchmarks/compute_scalar_basis/sphere_L1_50.tsv").exists()


def test_smoke_workflow_second_run_has_nothing_to_do(smoke_run):
    wd, proc = smoke_run
    assert proc.returncode == 0, proc.stdout[-5000:]
    again = _snakemake(wd, "--cores", "2", "--configfile", "config/smoke.yaml")
    assert again.returncode == 0, again.stdout[-3000:]
    assert "Nothing to be done" in again.stdout


# --------------------------------------------------------------------------- validation
@pytest.mark.parametrize(
    ("bad", "expected"),
    [
        ("sphere_level: [1, 2]\n", r"unknown key 'sphere_level' \(did you mean 'sphere_levels'"),
        ("scalar_basis_size: many\n", r"'many' is not of type 'integer'[\s\S]*scalar_basis_size"),
        ("sphere_levels: [1, 9]\n", r"9 is greater than the maximum of 7[\s\S]*sphere_levels"),
        ("ellipsoid_levels: [-1, 2]\n", r"-1 is less than the minimum of 0[\s\S]*ellipsoid_lev"),
        ("fig04_n_scalar: 500\n", r"fig04_n_scalar \(500\) exceeds scalar_basis_size"),
    ],
    ids=["misspelt-key", "wrong-type", "level-too-high", "level-negative", "nf-too-big"],
)
def test_a_bad_config_fails_before_any_job(tmp_path, bad, expected):
    wd = _copy_workflow(tmp_path)
    (wd / "config/bad.yaml").write_text(bad)
    proc = _snakemake(wd, "-n", "--configfile", "config/bad.yaml", timeout=120)
    assert proc.returncode != 0
    assert re.search(expected, proc.stdout), proc.stdout[-3000:]
    assert "Job stats" not in proc.stdout and "rule make_mesh" not in proc.stdout


def test_the_default_configs_are_valid(tmp_path):
    wd = _copy_workflow(tmp_path)
    for extra in ([], ["--configfile", "config/smoke.yaml"]):
        proc = _snakemake(wd, "-n", "--quiet", "rules", *extra, timeout=120)
        assert proc.returncode == 0, proc.stdout[-3000:]


# --------------------------------------------------------------------------- planning
def test_one_figure_plans_only_the_jobs_it_needs(tmp_path):
    wd = _copy_workflow(tmp_path)
    # the target goes first: --configfile takes every argument after it
    proc = _snakemake(wd, "results/figures/fig03_sphere_convergence.png", "-n",
                      "--configfile", "config/smoke.yaml", timeout=120)
    assert proc.returncode == 0, proc.stdout[-3000:]
    assert _job_stats(proc.stdout) == {
        "make_mesh": 3, "compute_scalar_basis": 3, "run_sphere_convergence": 3,
        "make_fig03_table": 1, "plot_fig03_sphere_convergence": 1, "total": 11,
    }
    assert "ellipsoid" not in proc.stdout and "fig04" not in proc.stdout


def test_the_full_config_plans_the_paper_series(tmp_path):
    wd = _copy_workflow(tmp_path)
    proc = _snakemake(wd, "-n", timeout=120)
    assert proc.returncode == 0, proc.stdout[-3000:]
    stats = _job_stats(proc.stdout)
    assert stats["make_mesh"] == 5 + 4
    assert stats["compute_vector_basis"] == stats["run_ellipsoid_properties"] == 4
    assert "results/bases/sphere_L6/scalar_200.npz" in proc.stdout
    assert "results/bases/sphere_L2/scalar_200.npz" in proc.stdout  # 320 faces: not capped


# --------------------------------------------------------------------------- provenance
def test_provenance_sidecar(tmp_path):
    result = tmp_path / "table.csv"
    result.write_text("a,b\n1,2\n")
    path = provenance.write_provenance(result, config={"levels": (1, 2)}, inputs=[result],
                                       directory=tmp_path)
    assert path == tmp_path / "table.provenance.json"
    record = json.loads(path.read_text())
    assert record["config"] == {"levels": [1, 2]}
    assert record["git"] is None  # tmp_path is not a git work tree
    assert record["inputs"][0]["bytes"] == result.stat().st_size
    assert record["versions"]["covder"] is not None
