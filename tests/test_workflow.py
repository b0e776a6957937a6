"""The Snakemake workflow end to end on the smoke config (Figures 2-16), its
config validation and its target planning; plus the provenance sidecars its tables carry.

Each test runs snakemake (the one installed next to this interpreter) in a copy of
the workflow in a temporary directory, so the repository's results/ is never touched.
The end-to-end tests share one smoke run (``smoke_run``, tests/conftest.py), started in
the background at the first test of the session; they run last, after the others.
"""

from __future__ import annotations

import base64
import json
import re
import subprocess
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from conftest import (
    ROOT,
    SMOKE_ARGS,
    SMOKE_RESULTS,
    WorkflowRun,
    copy_workflow,
    run_snakemake,
)
from covder.tools import provenance
from covder.tools.workflow import all_targets, products

pytestmark = pytest.mark.workflow

# the products (covder.tools.workflow.PRODUCTS), relative to the results folder
FIGURES = [p for p in products() if p.startswith("figures/")]
FLUID_TABLES = ["fluid_steady_states", "fluid_steady_slopes", "fig13_periodic",
                "fig13_periodic_frames", "fig14_16_vortices"]
FLUID_ANIMATIONS = [p for p in products() if p.startswith("animations/")]
DESIGN_TABLES = ["fig05_killing", "fig09_oloid_geodesic", "fig10_symmetry", "fig11_smoothest",
                 "fig12_dirichlet_energy", "fig12_n_scalar_sweep"]
TABLE_COLUMNS = {
    "fig03_sphere_convergence": ["level", "faces", "h", "pair", "n_scalar", "rmse",
                                 "rel_rmse", "slope"],
    "fig03_slopes": ["pair", "n_scalar", "slope", "levels", "finest_rmse"],
    "fig04_ellipsoid_properties": ["level", "faces", "h", "property", "rmse", "rel_rmse",
                                   "slope"],
    "fig04_slopes": ["property", "slope", "levels", "finest_rmse"],
}
# the one-mesh experiments of Figures 2, 6-8 write their tables directly
TRANSPORT_TABLE_COLUMNS = {
    "fig02_geodesic_parallels": ["region", "faces", "total_faces", "n_scalar", "mean_ours",
                                 "mean_exact", "rmse_norm", "rel_rmse_vector", "mean_cos_UW"],
    "fig06_transport": ["n_d", "faces", "n_scalar", "t", "angle_error", "angle_error_max",
                        "best_angle_error", "angle_error_transposed", "norm_ratio",
                        "norm_error_vector", "norm_error_scalar", "expm_multiply_rel",
                        "time_assemble", "time_expm", "time_expm_multiply"],
    "lemma_checks": ["field", "faces", "n_d", "n_scalar", "skew_defect", "max_real_eig",
                     "bracket_residual", "sigma_min_rel", "alignment_min", "n_null",
                     "alignment_null"],
    "fig07_transport_smoothness": ["mesh", "field", "faces", "n_d", "n_scalar", "t",
                                   "variation_U", "variation_U_proj", "variation_result",
                                   "variation_result_norm_flown", "variation_basis_last",
                                   "variation_flow_reference",
                                   "variation_flow_reference_projected",
                                   "variation_U_ambient", "variation_result_ambient",
                                   "norm_ratio", "skew_defect", "high_share",
                                   "angle_to_flow_reference",
                                   "angle_flow_reference_projected", "norm_error",
                                   "norm_error_flown", "flow_reference_stopped", "time",
                                   "sinks_U", "half_lines", "variation_reference",
                                   "angle_error", "norm_error_exact",
                                   "norm_error_flown_exact"],
    "fig08_parameterization": ["V", "lam", "bracket_energy_mesh", "inner_energy_mesh",
                               "cos_UV", "grid_gap", "grid_points", "bracket_energy",
                               "inner_energy", "energy"],
}


def _snakemake(cwd: Path, *args: str, timeout: float = 600) -> subprocess.CompletedProcess:
    """Run snakemake in ``cwd`` (conftest.run_snakemake); stdout and stderr merged into
    ``.stdout``."""
    return run_snakemake(cwd, *args, timeout=timeout)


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
# smoke_run (tests/conftest.py): (work dir, finished process) of the shared smoke run.
def test_smoke_workflow_runs_to_completion(smoke_run):
    wd, proc = smoke_run
    assert proc.returncode == 0, proc.stdout[-5000:]
    for fig in FIGURES:
        path = wd / SMOKE_RESULTS / fig
        assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", fig
        assert path.stat().st_size > 20_000, fig
    # rule all builds the one list of products (and every table's sidecar), and the
    # smoke run writes into its own folder only
    missing = [t for t in all_targets(SMOKE_RESULTS) if not (wd / t).is_file()]
    assert not missing, missing
    assert sorted(p.name for p in (wd / "results").iterdir()) == ["smoke"]


def test_smoke_tables_have_the_expected_columns_and_finite_values(smoke_run):
    wd, proc = smoke_run
    assert proc.returncode == 0, proc.stdout[-5000:]
    smoke = {"fig03": [1, 2, 3], "fig04": [2, 3, 4]}  # the levels of each series
    for name, columns in TABLE_COLUMNS.items():
        df = pd.read_csv(wd / SMOKE_RESULTS / f"tables/{name}.csv")
        assert list(df.columns) == columns, name
        assert len(df) > 0, name
        numeric = df.select_dtypes("number").to_numpy()
        assert np.isfinite(numeric).all(), name
        record = json.loads((wd / SMOKE_RESULTS / f"tables/{name}.provenance.json").read_text())
        assert record["config"]["fig03"]["levels"] == smoke["fig03"]
        assert record["versions"]["numpy"] == np.__version__
        assert {"covder", "scipy", "pymeshlab", "snakemake"} <= set(record["versions"])
        assert record["inputs"] and all(len(i["sha256"]) == 64 for i in record["inputs"])
    fig03 = pd.read_csv(wd / SMOKE_RESULTS / "tables/fig03_sphere_convergence.csv")
    assert sorted(fig03["level"].unique()) == smoke["fig03"]
    assert set(fig03["pair"]) == {"paper", "generic"}
    assert set(fig03["n_scalar"]) == {0, 25, 50}  # full resolution + fig03_n_scalars
    fig04 = pd.read_csv(wd / SMOKE_RESULTS / "tables/fig04_ellipsoid_properties.csv")
    assert sorted(fig04["level"].unique()) == smoke["fig04"]
    assert sorted(fig04["property"].unique()) == [3, 4, 5, 6, 7]
    assert fig04.loc[fig04["property"] == 3, "rmse"].max() < 1e-12  # linearity is exact


def test_smoke_transport_tables(smoke_run):
    """Figures 2, 6-8 and the lemma checks: columns, provenance, and the qualitative
    facts that hold even on the smoke meshes."""
    wd, proc = smoke_run
    assert proc.returncode == 0, proc.stdout[-5000:]
    tables = {}
    for name, columns in TRANSPORT_TABLE_COLUMNS.items():
        df = tables[name] = pd.read_csv(wd / SMOKE_RESULTS / f"tables/{name}.csv")
        assert list(df.columns) == columns, name
        assert len(df) > 0, name
        record = json.loads((wd / SMOKE_RESULTS / f"tables/{name}.provenance.json").read_text())
        assert record["config"]["fig06"]["n_ds"] == [15, 30, 60]
        assert record["inputs"] and all(len(i["sha256"]) == 64 for i in record["inputs"])
    fig06 = tables["fig06_transport"]
    assert fig06["n_d"].tolist() == [15, 30, 60]  # fig06_n_ds
    assert (fig06["n_scalar"] == 50).all() and (fig06["faces"] == 1280).all()
    assert fig06["expm_multiply_rel"].max() < 1e-8  # the two exponentials agree
    assert fig06["norm_ratio"].sub(1).abs().max() < 0.01  # transport keeps lengths
    assert np.isfinite(fig06.to_numpy(dtype=float)).all()
    lemma = tables["lemma_checks"].set_index("field")
    # Lemma 4: antisymmetric for the divergence-free rotation (measured 0.0014), not for
    # the gradient of z (0.54); [U, U] = 0 for both
    assert lemma.loc["rotation (0, z, -y)", "skew_defect"] < 0.01
    assert lemma.loc["gradient of z", "skew_defect"] > 0.1
    assert (lemma["bracket_residual"] < 1e-3).all()
    fig02 = tables["fig02_geodesic_parallels"].set_index("region")
    # measured 0.31 on the geodesic parallels vs 1.09 elsewhere (1,820 faces)
    assert fig02.loc["geodesic", "mean_ours"] < 0.5 * fig02.loc["elsewhere", "mean_ours"]
    assert (fig02["n_scalar"] == 0).all()  # full resolution
    fig07 = tables["fig07_transport_smoothness"].set_index("n_d").loc[60]
    assert tables["fig07_transport_smoothness"]["n_d"].tolist() == [30, 60]
    assert fig07["sinks_U"] > 0  # discrete flow lines merge
    assert abs(fig07["norm_ratio"] - 1) < 0.02  # measured 0.9956
    fig08 = tables["fig08_parameterization"]
    assert fig08["V"].tolist() == ["commuting"] * 3 + ["JU"]
    commuting = fig08[fig08["V"] == "commuting"]
    ju = fig08[fig08["V"] == "JU"].iloc[0]
    # the commuting V's flow grid closes better than JU's (measured 0.054 vs 0.114 cell)
    assert commuting["grid_gap"].iloc[-1] < ju["grid_gap"]
    assert (commuting["bracket_energy_mesh"] < ju["bracket_energy_mesh"]).all()


def test_smoke_design_tables(smoke_run):
    """Figures 5, 9-12: every table is there, non-empty, with provenance; the smoke
    config's design sizes reach the experiments."""
    wd, proc = smoke_run
    assert proc.returncode == 0, proc.stdout[-5000:]
    tables = {}
    for name in DESIGN_TABLES:
        df = tables[name] = pd.read_csv(wd / SMOKE_RESULTS / f"tables/{name}.csv")
        assert len(df) > 0, name
        record = json.loads((wd / SMOKE_RESULTS / f"tables/{name}.provenance.json").read_text())
        assert record["config"]["design"]["sphere_levels"] == [2, 3], name
        assert record["inputs"] and all(len(i["sha256"]) == 64 for i in record["inputs"])
    fig12 = tables["fig12_dirichlet_energy"]
    assert sorted(fig12["level"]) == [2, 3]
    assert (fig12["analytic"] == 1).all()
    assert np.isfinite(fig12["ours"]).all()
    # the smallest pointwise Dirichlet energy on the unit sphere is 1 (six-fold); even
    # the 1,280-face smoke sphere is within a few per cent
    assert fig12.sort_values("level")["ours"].sub(1).abs().iloc[-1] < 0.05


BEYOND_TABLES = ["curvature_convergence", "curvature_slopes", "connection_spectrum",
                 "connection_smoothing", "fullres_transport", "fullres_slopes",
                 "fullres_singularities", "beyond_viscosity", "beyond_viscosity_rates"]


def test_smoke_beyond_the_paper_tables(smoke_run):
    """Issue 7's tables exist with provenance, and reach the paper-vs-ours table."""
    wd, proc = smoke_run
    assert proc.returncode == 0, proc.stdout[-5000:]
    for name in BEYOND_TABLES:
        df = pd.read_csv(wd / SMOKE_RESULTS / f"tables/{name}.csv")
        assert len(df) > 0, name
        assert (wd / SMOKE_RESULTS / f"tables/{name}.provenance.json").exists(), name
    fullres = pd.read_csv(wd / SMOKE_RESULTS / "tables/fullres_transport.csv")
    skew = fullres[fullres["stabilise"] == "skew"]
    assert len(skew) and (skew["norm_ratio_operator"] - 1).abs().max() < 1e-8  # isometry
    paper = pd.read_csv(wd / SMOKE_RESULTS / "tables/paper_vs_ours.csv")
    beyond = paper[paper["figure"].str.startswith("beyond the paper")]
    for topic in ("shape operator", "connection Laplacian", "full-resolution", "viscosity",
                  "open surfaces"):
        assert beyond["figure"].str.contains(topic).any(), topic
    # open surfaces (issue 15): the smoke surfaces' walls hold and the energy is kept
    opened = pd.read_csv(wd / SMOKE_RESULTS / "tables/open_surfaces.csv")
    assert list(opened["surface"]) == ["hemisphere", "annulus", "bunny10k"]
    assert (opened["wall_flux"] < 1e-12).all() and (opened["energy_drift_skew"] < 1e-12).all()
    assert list(opened["loops"]) == [1, 2, 5]


def test_smoke_fluid_tables_and_animations(smoke_run):
    """Figures 13-16: every table is there, finite, with provenance naming the smoke
    fluid sizes; every GIF is a small multi-frame animation."""
    wd, proc = smoke_run
    assert proc.returncode == 0, proc.stdout[-5000:]
    tables = {}
    for name in FLUID_TABLES:
        df = tables[name] = pd.read_csv(wd / SMOKE_RESULTS / f"tables/{name}.csv")
        assert len(df) > 0, name
        # the vortex table leaves the measures of the other kinds empty
        numeric = df.select_dtypes("number")
        if name == "fig14_16_vortices":
            numeric = numeric[["energy_ratio_min", "energy_ratio_max", "enstrophy_ratio_end",
                               "peak_ratio_min"]]
        assert np.isfinite(numeric.to_numpy()).all(), name
        record = json.loads((wd / SMOKE_RESULTS / f"tables/{name}.provenance.json").read_text())
        assert record["config"]["fluids"]["periodic"]["level"] == 3, name
        assert record["inputs"] and all(len(i["sha256"]) == 64 for i in record["inputs"])
    assert sorted(tables["fluid_steady_states"]["level"].unique()) == [2, 3]
    assert len(tables["fig14_16_vortices"]) == 7  # one row per vortex experiment
    for gif in FLUID_ANIMATIONS:
        data = (wd / SMOKE_RESULTS / gif).read_bytes()
        assert data[:6] in (b"GIF87a", b"GIF89a"), gif
        assert 2_000 < len(data) < 2_000_000, gif


def test_smoke_paper_vs_ours_table(smoke_run):
    """Issue 6: the paper-vs-ours table is built from the smoke tables, with the
    paper's own numbers beside ours and a provenance sidecar."""
    wd, proc = smoke_run
    assert proc.returncode == 0, proc.stdout[-5000:]
    df = pd.read_csv(wd / SMOKE_RESULTS / "tables/paper_vs_ours.csv")
    assert list(df.columns) == ["claim", "figure", "paper", "analytic", "ours",
                                "potpourri3d", "lagrange", "config"]
    assert len(df) >= 10 and np.isfinite(df["ours"]).all()
    assert {"Fig. 3", "Fig. 4", "Fig. 6", "Lemma 4", "Fig. 12 / Sec. 5.2",
            "Fig. 13"} <= set(df["figure"])
    assert {0.9515, 1.0017, 0.98} <= set(df["paper"].dropna())
    fig12 = pd.read_csv(wd / SMOKE_RESULTS / "tables/fig12_dirichlet_energy.csv")
    densest = fig12.loc[fig12["level"].idxmax()]
    ours = df[df["paper"] == 0.9515].iloc[0]
    assert np.isclose(ours["ours"], densest["ours"])
    assert np.isclose(ours["potpourri3d"], densest["potpourri3d"])
    md = (wd / SMOKE_RESULTS / "tables/paper_vs_ours.md").read_text().splitlines()
    assert md[0].startswith("| claim |") and len(md) == len(df) + 2
    record = json.loads((wd / SMOKE_RESULTS / "tables/paper_vs_ours.provenance.json").read_text())
    assert record["config"]["fluids"]["periodic"]["level"] == 3
    assert len(record["inputs"]) >= 17


def test_smoke_workflow_logs_every_job(smoke_run):
    wd, proc = smoke_run
    assert proc.returncode == 0, proc.stdout[-5000:]
    # (the VTK export is a follow-up call that may already be running: not a smoke job)
    root = wd / SMOKE_RESULTS / "logs"
    logs = [p for p in root.rglob("*.log") if p.relative_to(root).parts[0] != "export_vtk"]
    # Figures 3-4: 6 meshes, 6 scalar and 3 vector bases, 3 + 3 experiments, 2 tables,
    # 2 figures; Figures 2, 6-8: 2 meshes, 1 scalar and 3 vector bases, 5 experiments
    # (with the lemma checks), 4 figures; design (Figures 5, 9-12): 3 meshes (torus,
    # spheroid, Oloid), 3 scalar (the spheres' are Figure 3's) and 5 vector bases,
    # 8 experiments (2 spheres, 2 Killing, 2 smoothest, Oloid, symmetry), 3 tables,
    # 5 figures; fluids (Figures 13-16): 1 mesh (the scan; the torus_L1 is the design
    # torus), 2 scalar and 2 vector bases (the spheres' are Figure 3's and Figure 6's),
    # 2 steady-state levels, the periodic flow, 2 vortex jobs (one per surface), 3
    # tables, 3 figure jobs (steady states, Figure 13, Figures 14-16), 5 GIFs; beyond the
    # paper: curvature (4 meshes' curvatures, 1 table, 1 spectrum, 2 figures; meshes and
    # bases shared), full-resolution transport (2 levels, basis run, singularities,
    # table, figure), viscosity (run, table, figure); rough meshes (2 runs, table,
    # figure); open surfaces (3 runs, table, figure); make_paper_table and report_tables;
    # the earlier Figure 16 triangle's GIF; the four interactive views
    # issue 24: the sphere's vortex job, two GIFs, the four invariance rules
    assert len(logs) == 25 + 15 + 27 + 21 + (8 + 6 + 3) + 4 + 5 + 2 + 1 + 4 + 7
    assert all(p.stat().st_size > 0 for p in logs)
    assert (wd / SMOKE_RESULTS / "benchmarks/compute_scalar_basis/sphere_L1_50.tsv").exists()


def test_smoke_workflow_second_run_has_nothing_to_do(smoke_run, smoke_followups):
    wd, proc = smoke_run
    assert proc.returncode == 0, proc.stdout[-5000:]
    again = smoke_followups.result("again")  # snakemake *SMOKE_ARGS once more
    assert again.returncode == 0, again.stdout[-3000:]
    assert "Nothing to be done" in again.stdout


def test_smoke_experiment_exports_to_vtk(smoke_run, smoke_followups):
    import meshio

    wd, proc = smoke_run
    assert proc.returncode == 0, proc.stdout[-5000:]
    npz = sorted((wd / SMOKE_RESULTS / "experiments/fig06").glob("*.npz"))[0]
    target = f"{SMOKE_RESULTS}/vtk/fig06/{npz.stem}.vtu"
    assert smoke_followups.args["vtk"][0] == target
    run = smoke_followups.result("vtk")  # snakemake target --cores 1 --configfile smoke
    assert run.returncode == 0, run.stdout[-3000:]
    assert "rule export_vtk" in run.stdout and "rule run_sphere_transport" not in run.stdout
    m = meshio.read(wd / target)
    with np.load(npz) as z:
        np.testing.assert_allclose(m.points, z["vertices"])
        assert m.cell_data["U"][0].shape == z["U"].shape


def test_smoke_report_has_every_figure_and_the_tables_page(smoke_run, smoke_followups):
    wd, proc = smoke_run
    assert proc.returncode == 0, proc.stdout[-5000:]
    tables = (wd / SMOKE_RESULTS / "report/tables.html").read_text()
    assert tables.index("paper_vs_ours.csv") < tables.index("fig03_slopes.csv")
    assert "Paper:</b> Figure 6" in tables and "commit" in tables
    run = smoke_followups.result("report")  # snakemake --configfile smoke --report
    assert run.returncode == 0, run.stdout[-3000:]
    assert "(ERROR/" not in run.stdout, run.stdout[-3000:]  # every caption is valid RST
    report = (wd / "report.html").read_text(errors="replace")
    assert len(report) > 100_000 and "Figure 13" in report and "Tables" in report


# --------------------------------------------------------------------------- robustness
def _readable(path: Path) -> None:
    """Open ``path`` fully with the reader of its kind (raises on a truncated file)."""
    suffix = path.suffix
    if suffix == ".csv":
        pd.read_csv(path)
    elif suffix == ".npz":
        with np.load(path) as z:
            for k in z.files:
                z[k]
    elif suffix == ".json":
        json.loads(path.read_text())
    elif suffix in (".png", ".gif"):
        from PIL import Image

        with Image.open(path) as im:
            im.load()
    elif suffix == ".ply":
        from covder.core.io import load_mesh

        load_mesh(path, closed=False)


def _incomplete(wd: Path) -> list[str]:
    """The outputs snakemake has marked incomplete in ``wd`` (the jobs running, or
    killed mid-way): its .snakemake/incomplete/ entries are the base64 of the paths."""
    names = []
    for p in (wd / ".snakemake" / "incomplete").glob("*"):
        try:
            names.append(base64.urlsafe_b64decode(p.name.encode()).decode())
        except ValueError:  # e.g. migration_underway
            pass
    return sorted(names)


def _kill_mid_run(wd: Path, *targets: str, ready, timeout: float = 600) -> list[str]:
    """Run snakemake on ``targets`` (none: the default target) with the smoke config in
    ``wd``; SIGKILL it and its jobs (the whole process group) at the first moment
    ``ready()`` holds while some job is running. Returns the outputs that were mid-way,
    after checking that every file left in the results folder parses."""
    run = WorkflowRun(wd, *targets, *SMOKE_ARGS, log=wd / "killed.log")
    deadline = time.monotonic() + timeout
    running: list[str] = []
    try:
        while time.monotonic() < deadline and run.poll() is None:
            if ready() and (running := _incomplete(wd)):
                break
            time.sleep(0.1)
        assert run.poll() is None, ("the run ended before it could be killed:\n"
                                    + run.log.read_text()[-3000:])
    finally:
        run.kill()
        run.wait()
    assert running, f"not killed: no job running once ready() held, within {timeout:.0f} s"
    for path in (wd / SMOKE_RESULTS).rglob("*"):
        if path.is_file() and not path.name.startswith("."):
            _readable(path)  # no corrupt file at any final name
    return running


def _resume(wd: Path, *targets: str) -> subprocess.CompletedProcess:
    """Snakemake's own recovery after a kill -9 (README): release the stale lock, rerun;
    the jobs that were running are rerun (profiles/default: rerun-incomplete)."""
    unlock = _snakemake(wd, "--unlock", "--configfile", "config/smoke.yaml", timeout=120)
    assert unlock.returncode == 0, unlock.stdout[-3000:]
    again = _snakemake(wd, *targets, *SMOKE_ARGS, timeout=900)
    assert again.returncode == 0, again.stdout[-5000:]
    return again


# Figure 6 and the lemma checks: the sphere_L3 mesh, its scalar and vector bases (2
# threads each) and the two experiments writing the tables; 5 jobs, 3 after the scalar
# basis (several seconds each: imports alone take ~1.5 s).
KILL_TARGETS = (f"{SMOKE_RESULTS}/tables/fig06_transport.csv",
                f"{SMOKE_RESULTS}/tables/lemma_checks.csv")
KILL_AFTER = f"{SMOKE_RESULTS}/bases/sphere_L3/scalar_50.npz"


def test_a_run_killed_mid_rule_resumes_to_the_same_tables(smoke_background, tmp_path):
    """SIGKILL a run of one figure's chain (snakemake and its jobs) once the scalar
    basis is done and a later job is running, check every file it left parses (writes
    are atomic), rerun: only the interrupted jobs and those after them run again, and
    the tables equal the uninterrupted smoke run's to 1e-10 relative, wall-clock columns
    aside. The whole smoke workflow killed and resumed is the slow test below."""
    from covder.tools.compare import compare_tables

    wd = copy_workflow(tmp_path)
    running = _kill_mid_run(wd, *KILL_TARGETS, ready=lambda: (
        (wd / KILL_AFTER).exists() and KILL_AFTER not in _incomplete(wd)))
    again = _resume(wd, *KILL_TARGETS)
    rerun = set(_job_stats(again.stdout)) - {"total"}
    assert rerun <= {"compute_vector_basis", "run_sphere_transport", "run_lemma_checks"}, (
        running, again.stdout[-3000:])
    assert rerun, again.stdout[-3000:]
    left = _incomplete(wd)
    assert not left, left
    ref, proc = smoke_background.wd, smoke_background.wait()
    assert proc.returncode == 0, proc.stdout[-5000:]
    problems = []
    for target in KILL_TARGETS:
        name = Path(target).stem
        problems += compare_tables(pd.read_csv(ref / target), pd.read_csv(wd / target), name)
    assert not problems, "\n".join(problems)


@pytest.mark.slow
def test_a_whole_smoke_run_killed_mid_rule_resumes_to_the_same_tables(smoke_run, tmp_path):
    """The same for the whole smoke workflow, killed once a third of the tables exist:
    every table of the resumed run equals the uninterrupted run's (to 1e-10 relative,
    wall-clock columns aside), which is also the two-runs-give-identical-tables check of
    every table. Slow (a second smoke run): `make test-all`."""
    from covder.tools.compare import compare_table_dirs

    ref, proc = smoke_run
    assert proc.returncode == 0, proc.stdout[-5000:]
    wd = copy_workflow(tmp_path)
    _kill_mid_run(wd, ready=lambda: len(list((wd / SMOKE_RESULTS / "tables").glob("*.csv"))) >= 8)
    _resume(wd)
    n, problems = compare_table_dirs(ref / SMOKE_RESULTS / "tables",
                                     wd / SMOKE_RESULTS / "tables")
    assert not problems, "\n".join(problems)
    assert n >= 20


# --------------------------------------------------------------------------- layout
RULE_FILES = sorted((ROOT / "workflow" / "rules").glob("*.smk"))


def _rules() -> dict[str, str | None]:
    """{rule name: the stem of the script it runs} from the rule files. A rule written
    once per item in a loop (``name: f"run_fluid_vortices_{_surface}"``) counts once,
    under its name's fixed prefix."""
    rules = {}
    for smk in RULE_FILES:
        text = smk.read_text()
        starts = [m.start() for m in re.finditer(r"^ *rule\b[^:\n]*:", text, re.M)]
        for a, b in zip(starts, [*starts[1:], len(text)][: len(starts)], strict=True):
            block = text[a:b]
            named = re.match(r" *rule (\w+):", block)
            name = named[1] if named else re.search(r'name:\s*f"(\w+?)_\{', block)[1]
            script = re.search(r'script:\s*"\.\./scripts/(\w+)\.py"', block)
            assert name not in rules, f"rule {name} twice"
            rules[name] = script[1] if script else None
    return rules


def test_every_rule_runs_the_script_named_after_it():
    rules = _rules()
    assert len(rules) > 50
    wrong = {r: s for r, s in rules.items() if s is not None and s != r}
    assert not wrong, wrong
    scripts = {p.stem for p in (ROOT / "workflow" / "scripts").glob("*.py")}
    assert scripts == {s for s in rules.values() if s}, "scripts no rule runs"


def test_rule_files_hold_rules_only():
    """Functions live in covder.tools.workflow (tested there), not in the rule files:
    no def, no lambda; every local rule exists."""
    for smk in RULE_FILES:
        for n, line in enumerate(smk.read_text().splitlines(), 1):
            code = line.split("#", 1)[0]
            assert not re.search(r"\blambda\b|^\s*def ", code), f"{smk.name}:{n}: {line}"
    common = (ROOT / "workflow" / "rules" / "common.smk").read_text()
    local = re.search(r"^localrules:\n((?: +\w+,\n)+)", common, re.M)[1].split()
    local = [name.rstrip(",") for name in local]
    assert set(local) - {"all"} <= set(_rules()), set(local) - set(_rules())
    assert len(local) == len(set(local)) > 30


# --------------------------------------------------------------------------- validation
#: overlay -> message of bad configs: the key, schema and cross-key checks of common.smk
BAD_CONFIGS = {
    "misspelt-nested-key": (
        "fig03: {level: [1, 2]}\n",
        r"unknown key 'fig03.level' \(did you mean 'fig03.levels'\?\); known keys of fig03"),
    "misspelt-key": (
        "scalar_basis_sizes: 10\n",
        r"unknown key 'scalar_basis_sizes' \(did you mean 'scalar_basis_size'"),
    "wrong-type": (
        "scalar_basis_size: many\n", r"'many' is not of type 'integer'[\s\S]*scalar_basis_size"),
    "level-too-high": (
        "fig03: {levels: [1, 9]}\n", r"9 is greater than the maximum of 7[\s\S]*fig03"),
    "level-negative": (
        "fig04: {levels: [-1, 2]}\n", r"-1 is less than the minimum of 0[\s\S]*fig04"),
    "nf-too-big": (
        "fig04: {n_scalar: 500}\n", r"fig04.n_scalar \(500\) exceeds scalar_basis_size"),
    "fig06-nf-too-big": (
        "fig06: {n_scalar: 300}\n", r"fig06.n_scalar \(300\) exceeds scalar_basis_size"),
    "negative-lambda": (
        "fig08: {lams: [-1]}\n", r"-1 is less than the minimum of 0[\s\S]*lams"),
    "missing-mesh-file": (
        "fluids:\n  surfaces:\n    scan: {file: nothere.ply}\n",
        r"config: fluids.surfaces.scan.file: no such mesh file 'nothere.ply'"),
}


def _checked(overlay: str) -> str:
    """The error text of common.smk's config checks (unknown keys, schema, cross-key) on
    config.yaml with ``overlay`` merged in as snakemake merges --configfile, or ''."""
    import yaml
    from snakemake.utils import update_config

    from covder.tools.workflow.checks import check_config, load_yaml

    config = yaml.safe_load((ROOT / "config/config.yaml").read_text())
    update_config(config, yaml.safe_load(overlay))
    try:
        check_config(config, load_yaml(ROOT / "config/schemas/config.schema.yaml"))
    except ValueError as exc:
        return str(exc)
    return ""


@pytest.mark.parametrize("case", list(BAD_CONFIGS))
def test_a_bad_config_is_refused_with_a_message(case, monkeypatch):
    bad, expected = BAD_CONFIGS[case]
    monkeypatch.chdir(ROOT)  # a user's mesh file is looked up from the working directory
    text = _checked(bad)
    assert re.search(expected, text), text[-3000:]


# one case of each kind end to end: snakemake stops at the checks, before any job
@pytest.mark.parametrize("case", ["misspelt-nested-key", "wrong-type", "nf-too-big",
                                  "missing-mesh-file"])
def test_a_bad_config_fails_before_any_job(tmp_path, case):
    bad, expected = BAD_CONFIGS[case]
    wd = copy_workflow(tmp_path)
    (wd / "config/bad.yaml").write_text(bad)
    proc = _snakemake(wd, "-n", "--configfile", "config/bad.yaml", timeout=120)
    assert proc.returncode != 0
    assert re.search(expected, proc.stdout), proc.stdout[-3000:]
    assert "Job stats" not in proc.stdout and "rule make_mesh" not in proc.stdout


def test_a_mesh_file_that_fails_validation_stops_its_rule(tmp_path):
    """A user's scan (fluids.surfaces.scan.file) with a boundary: make_mesh fails with a
    non-zero exit, the MeshError text in its log and no output."""
    wd = copy_workflow(tmp_path)
    (wd / "open.ply").write_text(
        "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
        "property float z\nelement face 2\nproperty list uchar int vertex_indices\n"
        "end_header\n0 0 0\n1 0 0\n0 1 0\n1 1 0.2\n3 0 1 2\n3 1 3 2\n")
    (wd / "config/user.yaml").write_text("fluids:\n  surfaces:\n    scan: {file: open.ply}\n")
    target = f"{SMOKE_RESULTS}/meshes/scan_L0.ply"
    proc = _snakemake(wd, target, "--cores", "1", "--configfile", "config/smoke.yaml",
                      "config/user.yaml", timeout=300)
    assert proc.returncode != 0
    log = (wd / SMOKE_RESULTS / "logs/make_mesh/scan_L0.log").read_text()
    assert "MeshError" in log and "boundary" in log, log[-2000:]
    assert not (wd / target).exists()


@pytest.fixture(scope="module")
def full_config_plan(tmp_path_factory) -> subprocess.CompletedProcess:
    """The dry run of the whole workflow with the default config (config/config.yaml)."""
    wd = copy_workflow(tmp_path_factory.mktemp("full_plan"))
    return _snakemake(wd, "-n", timeout=120)


def test_the_default_configs_are_valid(tmp_path, full_config_plan):
    assert full_config_plan.returncode == 0, full_config_plan.stdout[-3000:]
    wd = copy_workflow(tmp_path)
    proc = _snakemake(wd, "-n", "--quiet", "rules", "--configfile", "config/smoke.yaml",
                      timeout=120)
    assert proc.returncode == 0, proc.stdout[-3000:]


# --------------------------------------------------------------------------- planning
def test_one_figure_plans_only_the_jobs_it_needs(tmp_path):
    wd = copy_workflow(tmp_path)
    # the target goes first: --configfile takes every argument after it
    proc = _snakemake(wd, f"{SMOKE_RESULTS}/figures/fig03_sphere_convergence.png", "-n",
                      "--configfile", "config/smoke.yaml", timeout=120)
    assert proc.returncode == 0, proc.stdout[-3000:]
    assert _job_stats(proc.stdout) == {
        "make_mesh": 3, "compute_scalar_basis": 3, "run_sphere_convergence": 3,
        "make_fig03_table": 1, "plot_fig03_sphere_convergence": 1, "total": 11,
    }
    assert "ellipsoid" not in proc.stdout and "fig04" not in proc.stdout


def test_fig06_and_the_lemma_checks_share_one_basis(tmp_path):
    wd = copy_workflow(tmp_path)
    proc = _snakemake(wd, f"{SMOKE_RESULTS}/figures/fig06_parallel_transport.png",
                      f"{SMOKE_RESULTS}/tables/lemma_checks.csv", "-n",
                      "--configfile", "config/smoke.yaml", timeout=120)
    assert proc.returncode == 0, proc.stdout[-3000:]
    assert _job_stats(proc.stdout) == {
        "make_mesh": 1, "compute_scalar_basis": 1, "compute_vector_basis": 1,
        "run_lemma_checks": 1, "run_sphere_transport": 1, "plot_fig06_parallel_transport": 1,
        "total": 6,
    }
    assert f"{SMOKE_RESULTS}/bases/sphere_L3/vector_60_nf50.npz" in proc.stdout


def test_the_full_config_plans_the_paper_series(full_config_plan):
    proc = full_config_plan
    assert proc.returncode == 0, proc.stdout[-3000:]
    stats = _job_stats(proc.stdout)
    # the Figure 3 / 4 series and the vase (Fig. 2); Figures 6 and 8 reuse sphere_L5
    # and ellipsoid_L4, Figure 7 the design cow (its shared scalar_200 and a
    # vector_300_nf100)
    # design (Figures 5, 9-12): the torus, the cow, the spheroid and the Oloid; scalar
    # bases of their own N_f (sphere L3-5 scalar_400, spheroid, torus, cow 200 (shared:
    # the Bochner energies need no N_f of their own), Oloid 300 + 200; the ellipsoid's
    # scalar_200 is Figure 4's) and the N_D = 100 vector bases (sphere L3-5, ellipsoid,
    # spheroid, torus, cow, Oloid)
    # beyond the paper: the shape operator's torus series (levels 1-4; level 2 is the
    # design torus) adds 3 meshes and their scalar_200 bases (torus L2's is new too)
    # fluids: the scan (scan_L0) with its scalar_1200 and vector_300_nf1200; the torus
    # is the shape operator's torus_L4 (mesh and scalar_200 shared), with its own
    # vector_300_nf200
    assert stats["make_mesh"] == 5 + 4 + 1 + 2 + 3 + 2 + 1
    assert stats["run_ellipsoid_properties"] == 4
    assert stats["compute_vector_basis"] == 4 + 3 + 8 + 2
    # Figure 2 runs at full resolution
    assert stats["compute_scalar_basis"] == 5 + 4 + 1 + 7 + 3 + 1
    assert stats["run_design_sphere"] == 3 and stats["run_design_killing"] == 4
    assert stats["run_design_smoothest"] == 2
    for rule in ("run_design_oloid", "run_design_symmetry", "make_fig05_table",
                 "make_fig11_table", "make_fig12_table", "plot_fig05_killing",
                 "plot_fig09_oloid", "plot_fig10_symmetry", "plot_fig11_smoothest",
                 "plot_fig12_sphere"):
        assert stats[rule] == 1, rule
    # fluids (Figures 13-16): steady states on sphere L3-6 and the periodic flow on
    # sphere_L5 with Figure 6's vector_300_nf200 reuse the shared meshes and bases (no
    # extra make_mesh / compute_*_basis jobs); one job draws Figures 14-16
    for rule, count in {"run_fluid_steady_states": 4,
                        "make_fluid_steady_table": 1, "plot_fluid_steady_states": 1,
                        "run_fluid_periodic": 1, "make_fig13_table": 1,
                        "plot_fig13_periodic": 1, "animate_fig13_periodic": 1,
                        "run_fluid_vortices_torus": 1, "run_fluid_vortices_scan": 1,
                        "run_fluid_vortices_sphere": 1, "make_fluid_vortex_table": 1,
                        "plot_fig14_16_vortices": 1, "animate_fluid_vortices": 7}.items():
        assert stats[rule] == count, rule
    assert stats["make_paper_table"] == 1 and stats["report_tables"] == 1
    # beyond the paper: the shape operator on 4 + 4 + 4 levels (sphere, ellipsoid,
    # torus; + 3 torus meshes and scalar bases counted above), full-resolution transport
    # on 4 levels, the viscosity runs
    for rule, count in {"run_curvature_mesh": 12, "make_curvature_tables": 1,
                        "run_connection_spectrum": 1, "plot_beyond_shape_operator": 1,
                        "plot_beyond_connection_laplacian": 1, "run_fullres_sphere": 4,
                        "run_fullres_basis": 1, "run_fullres_singularities": 1,
                        "make_fullres_table": 1, "plot_fullres_transport": 1,
                        "run_fluid_viscosity": 1, "make_viscosity_table": 1,
                        "plot_beyond_viscosity": 1}.items():
        assert stats[rule] == count, rule
    # rough meshes (issue 12): one run per mesh, the table, the figure
    for rule, count in {"run_rough_mesh": 9, "make_rough_table": 1,
                        "plot_rough_meshes": 1}.items():
        assert stats[rule] == count, rule
    # open surfaces (issue 15): one run per surface, the table, the figure
    for rule, count in {"run_open_surface": 5, "make_open_table": 1,
                        "plot_open_surfaces": 1}.items():
        assert stats[rule] == count, rule
    # Section 5.1's invariance (issue 24): two runs (the rigid one on Figure 8's
    # ellipsoid_L4), the table, the figure
    for rule in ("run_invariance_rigid", "run_invariance_cylinder", "make_invariance_table",
                 "plot_invariance"):
        assert stats[rule] == 1, rule
    # open surfaces (+7); the earlier Figure 16 triangle's GIF (+1); one vortex job per
    # surface (-2); Figure 7 on the cow (no irregular-sphere mesh and scalar basis, -2);
    # the cow's design scalar basis is the shared one (-1); the fluid torus's mesh and
    # scalar basis are the shape operator's (-2); one job for Figures 14-16 (-2); the
    # four interactive views (+4); issue 24: the sphere's vortex job (its bases are
    # Figure 6's) and two GIFs (+3), the invariance rules (+4)
    assert stats["total"] == (91 + 28 + 1 + (16 + 3 + 3) + 8 + 3 + 11 + 7 + 1 + 1 - 5 - 4
                              + 4 + 3 + 4)
    for basis in ("torus_L4/vector_300_nf200", "scan_L0/vector_300_nf1200",
                  "scan_L0/scalar_1200", "torus_L4/scalar_200"):
        assert f"results/bases/{basis}.npz" in proc.stdout
    # the cow's shared scalar basis is not capped by the level-0 icosphere's 20 faces
    assert "results/bases/cow_L0/vector_100_nf200.npz" in proc.stdout
    assert "results/bases/cow_L0/scalar_200.npz" in proc.stdout
    assert "results/bases/sphere_L6/scalar_200.npz" in proc.stdout
    assert "results/bases/sphere_L2/scalar_200.npz" in proc.stdout  # 320 faces: not capped
    for basis in ("ellipsoid_L6/vector_8_nf200", "sphere_L5/vector_300_nf200",
                  "cow_L0/vector_300_nf100", "ellipsoid_L4/vector_80_nf100"):
        assert f"results/bases/{basis}.npz" in proc.stdout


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


def test_write_table_writes_the_csv_and_its_sidecar(tmp_path):
    """The bytes of DataFrame.to_csv(index=False), atomically, then the sidecar."""
    df = pd.DataFrame({"level": [1, 2], "rmse": [0.1, 1 / 3], "name": ["a", "b"]})
    out = tmp_path / "t.csv"
    sidecar = provenance.write_table(df, out, config={"fig03": {"levels": [1, 2]}},
                                     inputs=[], directory=tmp_path)
    assert out.read_text() == df.to_csv(index=False)
    assert sidecar == tmp_path / "t.provenance.json"
    record = json.loads(sidecar.read_text())
    assert record["config"] == {"fig03": {"levels": [1, 2]}} and record["inputs"] == []
    assert sorted(p.name for p in tmp_path.iterdir()) == ["t.csv", "t.provenance.json"]
    plain = provenance.write_csv(df, tmp_path / "rows.csv")
    assert plain.read_bytes() == out.read_bytes()
    assert not (tmp_path / "rows.provenance.json").exists()
