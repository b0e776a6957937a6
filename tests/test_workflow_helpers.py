"""covder.tools.workflow: the workflow's one list of targets (and README's copy of it),
its config checks, the paths and basis sizes of :class:`Plan`, the resource estimates
and the mesh builder of rule make_mesh. No snakemake run: these are the functions the
rule files call."""

from __future__ import annotations

import copy
import re
from pathlib import Path
from types import SimpleNamespace as Wildcards

import numpy as np
import pytest
import yaml

import covder
from covder import shapes
from covder.tools.workflow import (
    FLUID_CHAIN_PRIORITY,
    OLOID_CHAIN_PRIORITY,
    PRODUCTS,
    VORTEX_RUNS,
    Estimates,
    Plan,
    all_targets,
    build_mesh,
    check_keys,
    check_values,
    choice_pattern,
    covder_source,
    mesh_shapes,
    n_faces,
    paper_table_inputs,
    products,
    readme_targets,
    unknown_keys,
)

ROOT = Path(__file__).resolve().parents[1]
SCHEMA = yaml.safe_load((ROOT / "config/schemas/config.schema.yaml").read_text())


def _merge(base: dict, over: dict) -> dict:
    """``over`` merged into a copy of ``base`` as snakemake merges a --configfile."""
    out = copy.deepcopy(base)
    for key, value in over.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = _merge(out[key], value)
        else:
            out[key] = value
    return out


def _config(*overlays: str) -> dict:
    """config/config.yaml with ``overlays`` (file names under config/), validated against
    the schema with its defaults filled in, as common.smk sees it."""
    from snakemake.utils import validate

    cfg = yaml.safe_load((ROOT / "config/config.yaml").read_text())
    for name in overlays:
        cfg = _merge(cfg, yaml.safe_load((ROOT / "config" / name).read_text()))
    validate(cfg, str(ROOT / "config/schemas/config.schema.yaml"))
    return cfg


@pytest.fixture(scope="module")
def full() -> Plan:
    return Plan(_config())


@pytest.fixture(scope="module")
def smoke() -> Plan:
    return Plan(_config("smoke.yaml"))


# --------------------------------------------------------------------------- targets
def test_the_targets_are_the_products_and_every_tables_sidecar():
    targets = all_targets("results/smoke")
    assert len(targets) == len(set(targets))
    assert all(t.startswith("results/smoke/") for t in targets)
    tables = [p for p in products() if p.endswith(".csv")]
    assert len(tables) == 33  # issue 24 added invariance.csv
    for table in tables:
        assert f"results/smoke/{table[:-4]}.provenance.json" in targets, table
    assert len([p for p in products() if p.startswith("figures/")]) == 23
    assert [p for p in products() if p.startswith("animations/")] == [
        "animations/fig13_periodic.gif", *(f"animations/{r}.gif" for r in VORTEX_RUNS)]
    assert products("Figure 3") == ["figures/fig03_sphere_convergence.png",
                                    "tables/fig03_sphere_convergence.csv",
                                    "tables/fig03_slopes.csv"]
    with pytest.raises(KeyError, match="Figure 1"):
        products("Figure 1")


def test_the_paper_table_reads_every_table_but_its_own():
    inputs = paper_table_inputs("out")
    assert len(inputs) == 32 and "out/tables/paper_vs_ours.csv" not in inputs
    assert "out/tables/invariance.csv" in inputs
    assert "out/tables/fig03_slopes.csv" in inputs and "out/tables/open_surfaces.csv" in inputs
    assert all(p.endswith(".csv") for p in inputs)


def test_readme_lists_every_product():
    """README's table of targets names every product of PRODUCTS as a full backticked
    path (`results/figures/...`, `results/tables/...`, ...), and nothing else of those
    folders."""
    named = readme_targets((ROOT / "README.md").read_text())
    expected = {f"results/{p}" for p in products()}
    assert not expected - named, f"README does not name: {sorted(expected - named)}"
    assert not named - expected, f"README names what the workflow does not build: " \
                                 f"{sorted(named - expected)}"


def test_readme_targets_reads_full_paths_only():
    text = ("| `results/figures/fig02_geodesic_parallels.png` | `plot_x` |\n"
            "`results/tables/a.csv`, `b.csv`, `results/animations/fig1{4,5}_*.gif`, "
            "`results/vtk/<experiment>.vtu`, `results/report/tables.html`, "
            "`results/report.html`, `results/tables/*.csv`, results/tables/c.csv")
    assert readme_targets(text) == {"results/figures/fig02_geodesic_parallels.png",
                                    "results/tables/a.csv", "results/report/tables.html"}


# --------------------------------------------------------------------------- checks
def test_both_configs_pass_the_checks():
    for cfg in (_config(), _config("smoke.yaml"), _config("timing_b753334.yaml")):
        check_keys(cfg, SCHEMA)
        check_values(cfg)


def test_an_unknown_key_is_named_with_the_closest_known_one():
    cfg = _config()
    assert unknown_keys(cfg, SCHEMA) == []
    with pytest.raises(ValueError, match=r"unknown key 'fig03\.level' \(did you mean "
                                         r"'fig03\.levels'\?\); known keys of fig03: levels"):
        check_keys({**cfg, "fig03": {"level": [1, 2]}}, SCHEMA)
    with pytest.raises(ValueError, match=r"unknown key 'scalar_basis_sizes' \(did you "
                                         r"mean 'scalar_basis_size'\?\); known keys: results"):
        check_keys({**cfg, "scalar_basis_sizes": 10}, SCHEMA)
    # an overlay written for the flat keys of Figures 2-8 is told where they went
    with pytest.raises(ValueError, match=r"unknown key 'sphere_levels' \(now 'fig03.levels'\), "
                                         r"'fig06_level' \(now 'fig06.level'\)"):
        check_keys({**cfg, "sphere_levels": [1, 2], "fig06_level": 3}, SCHEMA)
    bad = _merge(cfg, {"design": {"shapes": {"sphere": {"level": 1}}},
                       "fluids": {"surfaces": {"scan": {"nmae": "cow"}}}})
    assert [k for k, _ in unknown_keys(bad, SCHEMA)] == ["design.shapes.sphere",
                                                         "fluids.surfaces.scan.nmae"]
    with pytest.raises(ValueError, match=r"'fluids\.surfaces\.scan\.nmae' \(did you mean "
                                         r"'fluids\.surfaces\.scan\.name'\?\)"):
        check_keys(bad, SCHEMA)


@pytest.mark.parametrize(("over", "message"), [
    ({"fig04": {"n_scalar": 500}}, r"fig04\.n_scalar \(500\) exceeds scalar_basis_size \(200\)"),
    ({"fig02": {"n_scalar": 201}}, r"fig02\.n_scalar \(201\) exceeds"),
    ({"fig03": {"n_scalars": [25, 300]}}, r"fig03\.n_scalars \[300\] exceed"),
    ({"fluids": {"periodic": {"n_scalar": 300}}}, r"fluids\.periodic\.n_scalar \(300\)"),
    ({"fluids": {"surfaces": {"scan": {"file": "nothere.ply"}}}}, r"no such mesh file"),
    ({"curvature": {"drawn_level": 2}}, r"curvature\.drawn_level 2 is not one of"),
    ({"fullres": {"figure_level": 2}}, r"fullres\.figure_level \(2\) is not one of"),
])
def test_cross_key_checks(over, message):
    with pytest.raises(ValueError, match=message):
        check_values(_merge(_config(), over))


# --------------------------------------------------------------------------- plan
def test_paths_are_under_the_configured_results_folder(full, smoke):
    assert full.res("tables/x.csv") == "results/tables/x.csv"
    assert smoke.res("tables/x.csv") == "results/smoke/tables/x.csv"
    assert smoke.targets() == all_targets("results/smoke")
    assert full.mesh("sphere", 3) == "results/meshes/sphere_L3.ply"
    assert full.experiment_paths("fig03", "sphere", [2, 3], ".csv") == [
        "results/experiments/fig03/sphere_L2.csv", "results/experiments/fig03/sphere_L3.csv"]
    assert full.densest("fig03", "sphere", "_fields.npz") == \
        "results/experiments/fig03/sphere_L6_fields.npz"


def test_shared_basis_sizes(full, smoke):
    # capped at faces - 2 on small meshes; the scans by their real face count
    assert full.scalar_size(1) == 78 and smoke.scalar_size(1) == 50
    assert full.scalar_size(0, "cow") == 200 and full.scalar_size(0) == 18
    assert full.scalar_basis("cow", 0) == "results/bases/cow_L0/scalar_200.npz"
    assert full.vector_basis("sphere", 5, 300) == "results/bases/sphere_L5/vector_300_nf200.npz"
    assert full.vector_basis("cow", 0, 300, 100) == "results/bases/cow_L0/vector_300_nf100.npz"
    assert n_faces(2, "torus") == 3328 and n_faces(4, "torus") == 52224
    assert full.fig07_mesh() == ("cow", 0)
    assert smoke.fig07_mesh() == ("irregular_sphere", 3)


def test_vector_bases_of_the_fluid_surfaces_start_from_their_own_scalar_basis(smoke, full):
    # smoke: the fluid torus (level 1, N_f 30) is the design torus's mesh
    assert smoke.fluid_mesh("torus") == ("torus", 1) and smoke.fluid_mesh("scan") == ("scan", 0)
    assert smoke.fluid_inputs("torus") == {
        "mesh": "results/smoke/meshes/torus_L1.ply",
        "scalar": "results/smoke/bases/torus_L1/scalar_30.npz",
        "vector": "results/smoke/bases/torus_L1/vector_40_nf30.npz"}
    fluid = Wildcards(shape="torus", level="1", size="40", n_scalar="30")
    design = Wildcards(shape="torus", level="1", size="30", n_scalar="50")
    assert smoke.vector_basis_scalar(fluid) == "results/smoke/bases/torus_L1/scalar_30.npz"
    assert smoke.vector_basis_scalar(design) == "results/smoke/bases/torus_L1/scalar_50.npz"
    scan = Wildcards(shape="scan", level="0", size="300", n_scalar="1200")
    assert full.vector_basis_scalar(scan) == "results/bases/scan_L0/scalar_1200.npz"
    # Figure 7's cow: N_f 100 from the shared scalar_200
    cow = Wildcards(shape="cow", level="0", size="300", n_scalar="100")
    assert full.vector_basis_scalar(cow) == "results/bases/cow_L0/scalar_200.npz"
    # the fluid chain goes first
    assert full.chain_priority(Wildcards(shape="torus", level="4")) == FLUID_CHAIN_PRIORITY
    assert full.chain_priority(Wildcards(shape="scan", level="0")) == FLUID_CHAIN_PRIORITY
    assert full.chain_priority(Wildcards(shape="torus", level="2")) == 0
    assert full.chain_priority(Wildcards(shape="sphere", level="5")) == 0
    # then Figure 9's Oloid (its design level only)
    assert full.chain_priority(Wildcards(shape="oloid", level="4")) == OLOID_CHAIN_PRIORITY
    assert full.chain_priority(Wildcards(shape="oloid", level="3")) == 0
    assert 0 < OLOID_CHAIN_PRIORITY < FLUID_CHAIN_PRIORITY


def test_mesh_params_and_the_users_file(full):
    cfg = _merge(full.config, {"fluids": {"surfaces": {"scan": {"file": "my.ply"}}}})
    plan = Plan(cfg)
    assert plan.user_mesh_file(Wildcards(shape="scan", level="0")) == ["my.ply"]
    assert full.user_mesh_file(Wildcards(shape="scan", level="0")) == []
    assert plan.user_mesh_file(Wildcards(shape="cow", level="0")) == []
    assert full.mesh_spec(Wildcards(shape="ellipsoid")) == {"axes": [1.0, 0.85, 0.7]}
    assert full.mesh_spec(Wildcards(shape="scan"))["name"] == "bunny"
    assert full.mesh_spec(Wildcards(shape="oloid")) == {}


def test_design_and_fluid_inputs(full):
    assert full.design_inputs("oloid") == {
        "mesh": "results/meshes/oloid_L4.ply",
        "scalar": "results/bases/oloid_L4/scalar_300.npz",
        "vector": "results/bases/oloid_L4/vector_200_nf200.npz"}
    sphere = full.design_sphere_inputs(Wildcards(level="3"))
    assert sphere["scalar"] == "results/bases/sphere_L3/scalar_400.npz"
    assert sphere["vector"] == "results/bases/sphere_L3/vector_100_nf200.npz"
    assert full.design_shape(Wildcards(shape="torus"))["energy"] == "pointwise"
    assert full.design_shape(Wildcards(shape="cow"))["energy"] == "bochner"
    assert full.vortex_runs("torus") == ["fig14_torus_pair"]
    assert full.vortex_runs("scan") == [r for r in VORTEX_RUNS[1:] if not r.endswith("sphere")]
    assert full.vortex_runs("sphere") == ["fig16_colliding_pairs_sphere"]
    assert full.fluid_mesh("sphere") == ("sphere", 5)
    assert full.fluid_inputs("sphere")["vector"] == "results/bases/sphere_L5/vector_300_nf200.npz"
    outputs = full.vortex_outputs("torus")
    assert outputs["fig14_torus_pair_fields"] == \
        "results/experiments/fluids_vortices/fig14_torus_pair_fields.npz"
    assert len(outputs) == 3
    assert full.periodic_key() == "vorticity_exponential_skew"
    assert full.viscosity_n_scalar() == 100
    assert full.fullres_methods(Wildcards(level="6")) == ["face-skew", "vertex-skew",
                                                          "vertex-skew-lumped"]
    assert np.isclose(full.fullres_time(), 2 * np.pi)
    with pytest.raises(ValueError, match="fluids.viscosity.n_scalar"):
        Plan(_merge(full.config, {"fluids": {"viscosity": {"n_scalar": 20}}})).viscosity_n_scalar()


def test_mesh_wildcard_and_drawing_code():
    names = mesh_shapes()
    assert set(shapes.SHAPES) < set(names) and "scan" in names
    pattern = re.compile(rf"meshes/(?P<shape>{choice_pattern(names)})_L(?P<level>\d+)\.ply")
    m = pattern.fullmatch("meshes/jittered_sphere_L3.ply")
    assert m and m["shape"] == "jittered_sphere"
    assert pattern.fullmatch("meshes/fluids_L3.ply") is None
    assert covder_source("covder.plots.transport").endswith("covder/plots/transport.py")
    assert covder_source("covder.apps.fluids").endswith("covder/apps/fluids/__init__.py")
    with pytest.raises(FileNotFoundError):
        covder_source("covder.transport_plots")  # moved: a stale name fails loudly


# --------------------------------------------------------------------------- resources
def test_resource_estimates(full):
    est = Estimates(full)
    small = est.scalar_basis_mem(Wildcards(shape="sphere", level="3", size="200"))
    large = est.scalar_basis_mem(Wildcards(shape="sphere", level="6", size="200"))
    assert 500 < small < large
    assert est.scalar_basis_mem(Wildcards(shape="sphere", level="6", size="400")) > large
    # the fluid scan (60,000 faces estimated, N_f 1200) keeps its measured estimate
    scan = Wildcards(shape="scan", level="0", size="1200", n_scalar="1200")
    assert est.scalar_basis_mem(scan) == int(600 + 40 * 60_000 * 1200 / 1e6)
    assert est.scalar_basis_runtime(scan) == 30 and est.vector_basis_runtime(scan) == 60
    vector = Wildcards(shape="sphere", level="5", size="300", n_scalar="200")
    assert est.vector_basis_mem(vector) == est.mem_mb(5, arrays=10) + \
        est.mem_mb(5, base=0, arrays=6, columns=900)
    assert est.mem(arrays=2)(Wildcards(level="4", shape="torus")) == est.mem_mb(4, arrays=2,
                                                                                shape="torus")
    assert est.runtime(factor=2)(Wildcards(level="5")) == 2 * est.runtime_min(5)
    assert est.design_mem(Wildcards(shape="cow")) > 500
    assert est.vortex_mem("scan") > est.vortex_mem("torus") > 600
    assert est.vortex_runtime("scan") >= 10 * len(full.vortex_runs("scan"))


# --------------------------------------------------------------------------- meshes
def test_build_mesh_is_the_registry_or_the_configured_scan(tmp_path):
    spheroid = build_mesh("spheroid", 2)
    np.testing.assert_array_equal(spheroid.vertices, shapes.make("spheroid", 2).vertices)
    ellipsoid = build_mesh("ellipsoid", 2, {"axes": [1.0, 0.85, 0.7]})
    np.testing.assert_array_equal(ellipsoid.vertices,
                                  shapes.ellipsoid(2, axes=(1.0, 0.85, 0.7)).vertices)
    path = tmp_path / "mine.ply"
    covder.save_mesh(shapes.icosphere(2), path)
    mine = build_mesh("scan", 0, {"name": "bunny", "file": str(path), "target_edge_length": 0})
    assert mine.n_faces == 320
    remeshed = build_mesh("scan", 0, {"file": str(path), "target_edge_length": 0.35})
    assert remeshed.n_faces != 320 and remeshed.closed


def test_every_product_group_is_listed_once():
    seen = [p for group in PRODUCTS.values() for p in group]
    assert len(seen) == len(set(seen))


def test_validate_config_fills_what_snakemake_validate_fills():
    """common.smk validates with covder's validate_config (the schema parsed once by
    libyaml); it must leave the config exactly as snakemake.utils.validate(config, path)
    does: the same defaults filled in, for the paper's config and the smoke overlay, and
    the same violation refused."""
    import copy

    import yaml
    from snakemake.utils import update_config, validate

    from covder.tools.workflow.checks import load_yaml, validate_config

    schema_path = ROOT / "config/schemas/config.schema.yaml"
    schema = load_yaml(schema_path)
    assert schema == yaml.safe_load(schema_path.read_text())
    paper = yaml.safe_load((ROOT / "config/config.yaml").read_text())
    smoke = copy.deepcopy(paper)
    update_config(smoke, yaml.safe_load((ROOT / "config/smoke.yaml").read_text()))
    for cfg in (paper, smoke, {}):
        ours, theirs = copy.deepcopy(cfg), copy.deepcopy(cfg)
        validate_config(ours, schema)
        validate(theirs, str(schema_path))
        assert ours == theirs
    assert ours != {}  # the empty config got the schema's defaults
    with pytest.raises(ValueError, match=r"config: fig03.levels.1: 9 is greater than"):
        validate_config({**copy.deepcopy(paper), "fig03": {"levels": [1, 9]}}, schema)


def test_the_scheduler_patch_fits_the_pinned_snakemake():
    """common.smk calls single_wakeup(): the pinned snakemake's JobScheduler must still
    have the timer method it replaces (a renamed method leaves the spin in place: this
    fails so the work-around is looked at again on an upgrade)."""
    import threading
    import time

    from snakemake.scheduling.job_scheduler import JobScheduler

    from covder.tools.workflow.scheduler import single_wakeup

    sub = type("Scheduler", (JobScheduler,), {})  # patch a subclass, not snakemake's own
    assert single_wakeup(sub) is True
    loop = sub.__new__(sub)
    loop._open_jobs = threading.Semaphore(0)
    for delay in (0.2, 0.2, 0.2, 0.05):  # the last asks for an earlier wake-up: served
        loop._schedule_reevalutation(delay)
    time.sleep(0.1)
    assert loop._open_jobs.acquire(blocking=False)  # the early one fired
    time.sleep(0.3)
    assert loop._open_jobs.acquire(blocking=False)  # and the pending 0.2 s one, once
    assert not loop._open_jobs.acquire(blocking=False)
    assert single_wakeup(type("Other", (), {})) is False  # nothing to patch: left alone
