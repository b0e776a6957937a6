"""Package-level guarantees (issue 13): ``import covder`` is light, the import order of
covder, pymeshlab and adobe-lagrange does not matter, and the public names resolve.

The first two run in fresh interpreters: what a process has imported (and which TBB
it mapped first) cannot be undone inside the test process.
"""

from __future__ import annotations

import ast
import importlib.util
import subprocess
import sys
import textwrap

import pytest

import covder

#: the optional dependencies (extras plots, workflow, peers) the library must not load
OPTIONAL = ("pandas", "matplotlib", "snakemake", "yaml", "lagrange", "potpourri3d")

needs_lagrange = pytest.mark.skipif(importlib.util.find_spec("lagrange") is None,
                                    reason="adobe-lagrange (covder[peers]) not installed")


def run(code: str, cwd) -> subprocess.CompletedProcess:
    """Run ``code`` in a fresh interpreter in ``cwd``."""
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code)], cwd=cwd,
                          capture_output=True, text=True, timeout=300)


def ok(code: str, cwd) -> str:
    """Run ``code``; it must exit 0. Its stdout."""
    proc = run(code, cwd)
    assert proc.returncode == 0, f"exit {proc.returncode}\n{proc.stderr[-3000:]}"
    return proc.stdout


# --------------------------------------------------------------------------- light import
def test_import_covder_loads_no_optional_dependency(tmp_path):
    out = ok(f"""
        import sys
        optional = {OPTIONAL!r}
        import covder
        print("import", [m for m in optional if m in sys.modules])
        print("layers", sorted({{m.split(".")[1] for m in sys.modules
                                if m.startswith("covder.")}}))
        mesh = covder.shapes.icosphere(1)
        mesh = covder.Mesh(mesh.vertices, mesh.faces)
        basis = covder.VectorBasis(mesh, 8, n_scalar=20)
        C = covder.nabla_u_matrix(basis, basis.fields[0])
        assert basis.fields.shape == (8, 80, 3) and C.shape == (8, 8)
        print("use", [m for m in optional if m in sys.modules])
        """, tmp_path)
    lines = dict(line.split(" ", 1) for line in out.splitlines())
    assert lines["import"] == "[]"
    assert lines["layers"] == "['core']"  # the public names load on first use
    assert lines["use"] == "[]"


# --------------------------------------------------------------------------- workflow jobs
#: what a workflow job's imports must not load unless the job uses it: each job is a fresh
#: interpreter whose start-up these dominate (matplotlib only in plots, the peers and
#: pymeshlab where they run, scipy.spatial where a k-d tree is built)
HEAVY = ("matplotlib", "lagrange", "potpourri3d", "pymeshlab", "scipy.spatial", "yaml")


def loaded(code: str, names, cwd) -> list[str]:
    """The modules of ``names`` that a fresh interpreter has loaded after ``code``."""
    probe = f"import sys\nprint(sorted(m for m in {tuple(names)!r} if m in sys.modules))"
    return ast.literal_eval(ok(textwrap.dedent(code) + "\n" + probe, cwd).splitlines()[-1])


def test_table_and_mesh_jobs_load_neither_pandas_nor_the_library_they_do_not_use(tmp_path):
    # make_fig11_table, make_mesh: the helper package's other modules load on first use
    assert loaded("""
        import covder.tools.provenance
        from covder.tools.workflow import build_mesh
        """, [*HEAVY, "pandas", "covder.shapes", "covder.tools.workflow.scans",
              "covder.tools.workflow.plan", "importlib.metadata"], tmp_path) == []
    assert loaded("import covder.tools.workflow.stacking",
                  [*HEAVY, "covder.reduced", "covder.experiments"], tmp_path) == []


def test_experiment_and_plot_modules_load_no_unused_dependency(tmp_path):
    # every experiment module (a numerical job): no peer, plot or k-d tree at import
    assert loaded("""
        import importlib
        for name in ("convergence", "transport", "design", "curvature", "fullres",
                     "open_surfaces", "rough", "fluids", "invariance", "connection",
                     "parallels", "parameterization", "ablations", "peers"):
            importlib.import_module("covder.experiments." + name)
        """, HEAVY, tmp_path) == []
    # a fluid figure needs matplotlib, not the fluid model whose output it draws
    assert loaded("import covder.plots.fluids", ["matplotlib", "covder.apps.fluids"],
                  tmp_path) == ["matplotlib"]


def test_workflow_helpers_resolve_lazily():
    import covder.tools.workflow as wf
    from covder.tools.workflow import plan, scans

    assert all(getattr(wf, name) is not None for name in wf.__all__)
    assert wf.Plan is plan.Plan and wf.ScanPlan is scans.ScanPlan
    assert set(wf.__all__) <= set(dir(wf))
    with pytest.raises(AttributeError, match="'covder.tools.workflow' has no attribute 'nope'"):
        wf.nope  # noqa: B018


# --------------------------------------------------------------------------- import order
ROUND_TRIP = textwrap.dedent("""
    mesh = covder.shapes.icosphere(1)
    covder.save_mesh(mesh, "small.ply")
    back = covder.load_mesh("small.ply")
    assert back.n_faces == mesh.n_faces == 80, back.n_faces
    ms = pymeshlab.MeshSet()
    ms.load_new_mesh("small.ply")
    assert ms.current_mesh().face_number() == 80
    print("ok")
""")


@pytest.mark.parametrize("imports", ["import pymeshlab\nimport covder",
                                     "import covder\nimport pymeshlab"])
def test_covder_and_pymeshlab_in_either_order(tmp_path, imports):
    assert ok(imports + ROUND_TRIP, tmp_path).strip() == "ok"


LAGRANGE_PEER = textwrap.dedent("""
    from covder.experiments import peers
    field = peers.lagrange_smoothest(covder.shapes.icosphere(2))
    assert abs(field.eigenvalue - 1) < 0.05, field.eigenvalue  # the unit sphere's: 1
    sm = lagrange.SurfaceMesh()
    sm.add_vertices(mesh.vertices.copy(order="C"))
    assert sm.num_vertices == mesh.n_vertices
    print("ok")
""")


@needs_lagrange
@pytest.mark.parametrize("imports", ["import covder\nimport lagrange\nimport pymeshlab",
                                     "import covder\nimport pymeshlab\nimport lagrange",
                                     "import lagrange\nimport pymeshlab\nimport covder"])
def test_covder_pymeshlab_and_lagrange_together(tmp_path, imports):
    assert ok(imports + ROUND_TRIP.replace('print("ok")', "") + LAGRANGE_PEER,
              tmp_path).strip() == "ok"


@needs_lagrange
def test_pymeshlab_first_gives_a_clear_error_for_the_lagrange_peers(tmp_path):
    # pymeshlab's TBB mapped before lagrange's: no order of later imports can recover
    out = ok("""
        import pymeshlab
        import covder
        from covder.experiments import peers
        mesh = covder.shapes.icosphere(2)
        print("potpourri3d", round(peers.potpourri3d_smoothest(mesh).eigenvalue, 2))
        try:
            peers.lagrange_smoothest(mesh)
            print("loaded lagrange")
        except peers.PeerImportError as exc:
            assert isinstance(exc, ImportError)
            assert "undefined symbol" in str(exc.__cause__)
            print("error", exc)
        """, tmp_path)
    lines = dict(line.split(" ", 1) for line in out.splitlines())
    assert lines["potpourri3d"] == "1.0"  # the other peer is unaffected
    if "loaded" in lines:
        pytest.skip("these pymeshlab and adobe-lagrange wheels share a TBB: no clash")
    message = lines["error"]
    assert message.startswith("adobe-lagrange cannot be loaded in this process: pymeshlab "
                              "was imported before both covder and lagrange")
    assert "Fix: import covder (or lagrange) before pymeshlab" in message


# --------------------------------------------------------------------------- public names
def test_every_public_name_resolves():
    missing = [name for name in covder.__all__ if getattr(covder, name, None) is None]
    assert missing == []
    assert covder.__version__ == "0.1.0"
    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        covder.nope  # noqa: B018


def test_readme_module_paths():
    """The public modules ``covder.<name>`` are plain modules (no import hook) that
    re-export exactly the public names of their layered home: the same objects."""
    import importlib
    import sys

    import covder.fluids
    from covder.design import smoothest_fields

    assert not any(type(f).__module__.startswith("covder") for f in sys.meta_path)
    assert covder.fluids.__spec__.name == "covder.fluids"
    assert callable(covder.fluids.FluidModel.build)
    assert covder.fluids.simulate is covder.apps.fluids.simulate
    assert smoothest_fields is covder.apps.design.smoothest_fields
    mesh = covder.shapes.icosphere(1)
    star0 = covder.dec.star0(mesh)
    assert star0.shape == (mesh.n_vertices, mesh.n_vertices)
    assert star0.diagonal().sum() == pytest.approx(mesh.total_area)
    for name, target in covder.MODULES.items():
        public, home = getattr(covder, name), importlib.import_module(target)
        if public is home:  # covder.shapes is its own package
            continue
        assert public.__name__ == f"covder.{name}"
        assert set(home.__all__) <= set(public.__all__), name
        for item in public.__all__:
            assert getattr(public, item) is getattr(home, item, None) or name == "operators"
    assert covder.operators.averaging_matrix is covder.averaging_matrix  # face operators too


def test_removed_names_say_what_replaces_them():
    import covder.fluids

    with pytest.raises(AttributeError, match="FluidModel.rhs"):
        covder.fluids.euler_rhs  # noqa: B018
    with pytest.raises(AttributeError, match="track_cores"):
        covder.fluids.track_vortices  # noqa: B018
