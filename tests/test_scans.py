"""Your own scans through the paper's figures (config ``scans``; workflow/rules/scans.smk,
covder.tools.workflow.scans, docs/scans.rst): the helpers, the config checks that stop a
bad path or an unusable mesh before any job, the plan of two scans, and one small scan
run end to end with the smoke sizes.

The end-to-end run starts in the background at the first test of this module (the other
tests run while it works); the worked example (pymeshlab's airplane with the default
sizes) is marked slow.
"""

from __future__ import annotations

import json
import math
import re
import subprocess
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

import covder
from conftest import ROOT, SMOKE_RESULTS, WorkflowRun, copy_workflow, run_snakemake
from covder import shapes
from covder.tools.workflow import check_values
from covder.tools.workflow.scans import (
    SCAN_RUNS,
    ScanPlan,
    check_scans,
    flattest_face,
    load_scan,
    scan_energy,
    scan_file,
    scan_products,
    scan_specs,
    scan_vortex_specs,
)

# the smoke sizes of every scan (config/smoke.yaml's scan_defaults)
SMOKE = yaml.safe_load((ROOT / "config/smoke.yaml").read_text())
DEFAULTS = {**yaml.safe_load((ROOT / "config/config.yaml").read_text())["scan_defaults"],
            **SMOKE["scan_defaults"]}

# a vertex shared by two tetrahedra: non-manifold (two separate fans), repairable
BOWTIE_PLY = """ply
format ascii 1.0
element vertex 7
property float x
property float y
property float z
element face 8
property list uchar int vertex_indices
end_header
0 0 0
1 0 0
0 1 0
0 0 1
-1 0 0
0 -1 0
0 0 -1
3 0 2 1
3 0 1 3
3 0 3 2
3 1 2 3
3 0 5 4
3 0 4 6
3 0 6 5
3 4 5 6
"""


def _config(scans: dict, **defaults) -> dict:
    return {"results": "results", "scans": scans, "scan_defaults": {**DEFAULTS, **defaults}}


def _snakemake(cwd: Path, *args: str, timeout: float = 300) -> subprocess.CompletedProcess:
    return run_snakemake(cwd, *args, timeout=timeout)


def _job_stats(output: str) -> dict[str, int]:
    table = output.split("Job stats:")[1].split("total")[0]
    return {m[1]: int(m[2]) for m in re.finditer(r"^(\w+)\s+(\d+)$", table, re.M)}


@pytest.fixture(scope="module")
def meshes(tmp_path_factory) -> Path:
    """A folder with a closed scan-like mesh (a perturbed icosphere of level 2: 320
    faces), an open one (a hemisphere), a bowtie (non-manifold) and two spheres."""
    d = tmp_path_factory.mktemp("meshes")
    rng = np.random.default_rng(3)
    s = shapes.icosphere(2)
    v = s.vertices * (1 + 0.1 * rng.uniform(-1, 1, (s.n_vertices, 1)))
    covder.save_mesh(covder.Mesh(v, s.faces), d / "blob.ply")
    covder.save_mesh(shapes.make("hemisphere", 3), d / "cap.ply")
    (d / "bowtie.ply").write_text(BOWTIE_PLY)
    a, b = shapes.icosphere(2), shapes.icosphere(2)
    two = covder.Mesh(np.vstack([a.vertices, b.vertices + 3]),
                      np.vstack([a.faces, b.faces + a.n_vertices]))
    covder.save_mesh(two, d / "two.ply")
    return d


@pytest.fixture(scope="module")
def scan_run(meshes, tmp_path_factory) -> WorkflowRun:
    """`snakemake scans` of one small closed scan (blob.ply) with the smoke sizes, started
    at once and not waited for."""
    wd = copy_workflow(tmp_path_factory.mktemp("scan_run"))
    (wd / "config/user.yaml").write_text(f"scans:\n  blob: {meshes / 'blob.ply'}\n")
    return WorkflowRun(wd, "scans", "--cores", "2", "--configfile", "config/smoke.yaml",
                       "config/user.yaml", log=wd / "scans.log")


@pytest.fixture(scope="module", autouse=True)
def _start_the_scan_run_early(request):
    if any("scan_run" in getattr(item, "fixturenames", ()) for item in request.session.items
           if item.module is request.module):
        request.getfixturevalue("scan_run")


# --------------------------------------------------------------------------- helpers
def test_scan_specs_merge_an_entry_over_the_defaults():
    specs = scan_specs(_config({"a": "a.ply", "b": {"file": "b.ply", "repair": True,
                                                    "n_fields": 30}}))
    assert specs["a"] == {**DEFAULTS, "file": "a.ply"}
    assert specs["b"]["repair"] is True and specs["b"]["n_fields"] == 30
    assert specs["b"]["n_scalar"] == DEFAULTS["n_scalar"]


def test_a_pymeshlab_sample_resolves_to_the_installed_file():
    path = Path(scan_file("pymeshlab:airplane.obj"))
    assert path.is_file() and path.parent.name == "sample_meshes"
    assert scan_file("data/x.ply") == "data/x.ply"


def test_the_example_config_lists_a_mesh_no_figure_uses():
    example = yaml.safe_load((ROOT / "config/scan_example.yaml").read_text())["scans"]
    assert example == {"airplane": "pymeshlab:airplane.obj"}
    text = (ROOT / "config/config.yaml").read_text()
    assert "airplane" not in text.split("# ----------------------------------------------"
                                        "------------------ your own scans")[0]


def test_load_scan_reads_closed_and_open_meshes(meshes):
    closed = load_scan({"file": str(meshes / "blob.ply")})
    cap = load_scan({"file": str(meshes / "cap.ply")})
    assert closed.closed and not closed.boundary_loops and closed.n_faces == 320
    assert not cap.closed and len(cap.boundary_loops) == 1
    assert ScanPlan(_config({"blob": str(meshes / "blob.ply"),
                             "cap": str(meshes / "cap.ply")})).open_names(True) == ["cap"]


def test_scan_products_follow_the_boundary():
    closed, open_ = set(scan_products(False)), set(scan_products(True))
    common = {"figures/fig05_killing.png", "figures/fig07_transport.png",
              "figures/fig10_symmetry.png", "figures/fig11_smoothest.png"}
    assert common <= closed & open_
    assert "figures/fig15_pair.png" in closed - open_
    assert "figures/open_surface.png" in open_ - closed


def test_scan_energy_is_bochner_on_p1_bases_of_a_closed_sphere(random_sphere, icosphere):
    p1 = covder.VectorBasis(random_sphere, 8, construction="p1")
    hodge = covder.VectorBasis(icosphere(2), 8, construction="hodge")
    assert scan_energy(p1) == "bochner" and scan_energy(hodge) == "pointwise"
    assert scan_energy(p1, "pointwise") == "pointwise"


def test_flattest_face_finds_the_flat_pole_of_a_squashed_sphere(icosphere):
    s = icosphere(3)
    mesh = covder.Mesh(s.vertices * [1.0, 1.0, 0.3], s.faces)
    f = flattest_face(mesh, 0.3)
    # the flat caps are at the poles: the face normal there is about ±z
    assert abs(mesh.face_normals[f][2]) > 0.99


def test_vortex_specs_scale_with_the_mesh(icosphere):
    mesh = icosphere(2)
    spec = {**DEFAULTS, "vortex_center": [0.0, 0.0, 1.0], "vortex_direction": [1.0, 0, 0]}
    runs = scan_vortex_specs(mesh, spec)
    assert list(runs) == list(SCAN_RUNS)
    d = spec["vortex_separation"] * math.sqrt(mesh.total_area)
    r = runs["fig15_pair"]
    assert r["kind"] == "counter-rotating pair" and r["center"] == [0.0, 0.0, 1.0]
    assert r["separation"] == pytest.approx(d)
    assert r["t_end"] == pytest.approx(spec["vortex_travel"] * 2 * math.pi * d**2)
    assert r["smoothing"] == pytest.approx(spec["vortex_smoothing"] * d**2)


# --------------------------------------------------------------------------- config checks
def _refusal(config: dict) -> str:
    with pytest.raises(ValueError) as err:
        check_scans(config)
    text = str(err.value)
    assert "\n" not in text  # one line
    return text


def test_a_bad_path_is_refused(meshes):
    text = _refusal(_config({"mine": str(meshes / "nothere.ply")}))
    assert text.startswith("config: scans.mine.file: no such mesh file") and "nothere" in text


def test_a_non_manifold_mesh_is_refused_unless_repaired(meshes):
    text = _refusal(_config({"bow": str(meshes / "bowtie.ply")}))
    assert text.startswith("config: scans.bow: ") and "non-manifold" in text
    assert "scans.bow.repair: true" in text
    # repaired it is two tetrahedra (the vertex split): two components, then 4 faces
    text = _refusal(_config({"bow": {"file": str(meshes / "bowtie.ply"), "repair": True}}))
    assert "scans.bow: 2 connected components" in text
    text = _refusal(_config({"bow": {"file": str(meshes / "bowtie.ply"), "repair": True,
                                     "components": "largest"}}))
    assert "scans.bow: 4 faces, too few for its bases" in text


def test_too_few_faces_several_components_and_unknown_keys_are_refused(meshes):
    text = _refusal(_config({"blob": str(meshes / "blob.ply")}, fluid_n_fields=200))
    assert "scans.blob: 320 faces, too few" in text and "at least 600 faces" in text
    text = _refusal(_config({"two": str(meshes / "two.ply")}))
    assert "scans.two: 2 connected components" in text and "components: largest" in text
    check_scans(_config({"two": {"file": str(meshes / "two.ply"), "components": "largest"}}))
    text = _refusal(_config({"blob": {"file": str(meshes / "blob.ply"), "repiar": True}}))
    assert "unknown key 'scans.blob.repiar' (did you mean 'repair'?)" in text
    text = _refusal(_config({"blob": {"file": str(meshes / "blob.ply"), "n_fields": "many"}}))
    assert "scans.blob.n_fields must be like scan_defaults.n_fields (20); got 'many'" in text
    text = _refusal(_config({"blob": {"file": str(meshes / "blob.ply"), "repair": "yes"}}))
    assert "scans.blob.repair must be true or false; got 'yes'" in text


def test_no_scans_is_the_default_and_passes_the_checks():
    config = yaml.safe_load((ROOT / "config/config.yaml").read_text())
    assert config["scans"] == {} and SMOKE["scans"] == {}
    check_scans(config)
    assert check_values.__module__ == "covder.tools.workflow.checks"


@pytest.mark.workflow
@pytest.mark.parametrize("case", ["bad-path", "non-manifold"])
def test_a_bad_scan_stops_the_workflow_before_any_job(meshes, tmp_path, case):
    wd = copy_workflow(tmp_path)
    path = {"bad-path": meshes / "nothere.ply", "non-manifold": meshes / "bowtie.ply"}[case]
    (wd / "config/bad.yaml").write_text(f"scans:\n  mine: {path}\n")
    proc = _snakemake(wd, "scans", "-n", "--configfile", "config/smoke.yaml",
                      "config/bad.yaml", timeout=120)
    assert proc.returncode != 0
    line = {"bad-path": r"config: scans.mine.file: no such mesh file '[^']*nothere.ply'",
            "non-manifold": r"config: scans.mine: [^\n]*non-manifold vertices[^\n]*"
                            r"repair: true\)"}[case]
    assert re.search(line, proc.stdout), proc.stdout[-3000:]
    assert "Job stats" not in proc.stdout and "rule scan_mesh" not in proc.stdout


@pytest.mark.workflow
def test_the_plan_of_two_scans(meshes, tmp_path):
    """One closed and one open scan: every experiment once per scan, the vortex runs on
    the closed one, the open-surface panels on the open one; rule all plans none."""
    wd = copy_workflow(tmp_path)
    (wd / "config/two.yaml").write_text(
        f"scans:\n  blob: {meshes / 'blob.ply'}\n  cap: {{file: {meshes / 'cap.ply'}}}\n")
    proc = _snakemake(wd, "scans", "-n", "--configfile", "config/smoke.yaml",
                      "config/two.yaml", timeout=120)
    assert proc.returncode == 0, proc.stdout[-3000:]
    assert _job_stats(proc.stdout) == {
        "scan_mesh": 2, "scan_bases": 2, "run_scan_design": 2, "run_scan_transport": 2,
        "plot_scan_figures": 2, "run_scan_vortices": 1, "plot_scan_vortices": 1,
        "run_scan_open_surface": 1, "plot_scan_open_surface": 1, "scans": 1}
    for product in scan_products(False):
        assert f"{SMOKE_RESULTS}/scans/blob/{product}" in proc.stdout
    assert f"{SMOKE_RESULTS}/scans/cap/figures/open_surface.png" in proc.stdout


# --------------------------------------------------------------------------- end to end
@pytest.mark.workflow
def test_a_small_scan_runs_through_every_figure(scan_run):
    """blob.ply (320 faces, N_D 20, N_f 40) through Figures 5, 7, 10, 11 and 15-16: every
    product written, each table finite with its provenance, each job logged, and the
    `covder check` report saved."""
    proc = scan_run.wait(600)
    assert proc.returncode == 0, proc.stdout[-4000:]
    root = scan_run.wd / SMOKE_RESULTS / "scans" / "blob"
    for product in scan_products(False):
        assert (root / product).is_file() and (root / product).stat().st_size > 0, product
    check = (root / "check.txt").read_text()
    assert "mesh.ply: OK" in check and "faces 320" in check and "closed" in check
    for table in (root / "tables").glob("*.csv"):
        df = pd.read_csv(table)
        assert len(df) > 0, table
        record = json.loads(table.with_suffix(".provenance.json").read_text())
        assert list(record["config"]["scans"]) == ["blob"], table
    killing = pd.read_csv(root / "tables/fig05_killing.csv")
    assert list(killing["rank"]) == [0, 1] and (killing["n_fields"] == 20).all()
    assert np.isfinite(killing["energy"]).all() and (np.diff(killing["energy"]) >= 0).all()
    smooth = pd.read_csv(root / "tables/fig11_smoothest.csv")
    assert (smooth["energy"] > 0).all() and (smooth["faces"] == 320).all()
    sym = pd.read_csv(root / "tables/fig10_symmetry.csv")
    assert list(sym["weight"]) == DEFAULTS["symmetry_weights"]
    # a larger symmetry weight never makes the field less symmetric
    assert (np.diff(sym["asymmetry"]) <= 1e-9).all(), sym["asymmetry"]
    transport = pd.read_csv(root / "tables/fig07_transport.csv")
    assert list(transport["n_d"]) == [10, 20] and (transport["mesh"] == "blob").all()
    vortices = pd.read_csv(root / "tables/fig15_16_vortices.csv")
    assert list(vortices["run"]) == list(SCAN_RUNS)
    # exponential-skew keeps the kinetic energy to round-off
    assert (abs(vortices["energy_ratio_max"] - 1) < 1e-8).all()
    logs = scan_run.wd / SMOKE_RESULTS / "logs"
    for rule in ("scan_mesh", "scan_bases", "run_scan_design", "run_scan_transport",
                 "run_scan_vortices", "plot_scan_figures", "plot_scan_vortices"):
        assert (logs / rule / "blob.log").is_file(), rule


@pytest.mark.slow
@pytest.mark.workflow
def test_the_worked_example_runs(tmp_path):
    """config/scan_example.yaml (pymeshlab's airplane, 10,796 faces, default sizes)."""
    wd = copy_workflow(tmp_path)
    proc = _snakemake(wd, "scans", "--cores", "2", "--configfile",
                      "config/scan_example.yaml", timeout=3600)
    assert proc.returncode == 0, proc.stdout[-4000:]
    root = wd / "results/scans/airplane"
    for product in scan_products(False):
        assert (root / product).is_file(), product
