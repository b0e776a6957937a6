"""The ``covder`` command line: clear one-line errors, non-zero exit, no traceback."""

from __future__ import annotations

import subprocess
import sys

import pytest

import covder
from covder.tools.cli import main


def test_check_valid_mesh(tmp_path, capsys):
    path = tmp_path / "sphere.ply"
    covder.save_mesh(covder.shapes.icosphere(2), path)
    assert main(["check", str(path)]) == 0
    out = capsys.readouterr().out
    assert "faces 320" in out and "genus 0" in out


def test_check_reports_quality_and_the_construction(tmp_path, capsys):
    path = tmp_path / "rough.ply"
    covder.save_mesh(covder.shapes.jittered_sphere(3), path)
    assert main(["check", str(path)]) == 0
    out = capsys.readouterr().out
    assert "obtuse faces" in out and "non-Delaunay edges" in out and "angles" in out
    assert "construction 'p1'" in out and "barycentric dual" in out
    covder.save_mesh(covder.shapes.icosphere(3), path)
    assert main(["check", str(path)]) == 0
    out = capsys.readouterr().out
    assert "0 non-Delaunay edges" in out and "construction 'hodge'" in out


def test_check_warns_about_slivers(tmp_path, capsys):
    import numpy as np

    # a tetrahedron whose apex sits just off the middle of an edge: face (0, 1, 3) has
    # an angle of about 175° at the apex
    A, B, C = np.array([0.0, 0, 0]), np.array([1.0, 0, 0]), np.array([0.5, 0.8, 0])
    D = 0.5 * (A + B) + np.array([0.0, -0.005, 0.02])
    V = np.array([A, B, C, D])
    F = np.array([[0, 2, 1], [0, 1, 3], [1, 2, 3], [2, 0, 3]])
    path = tmp_path / "sliver.ply"
    covder.save_mesh(covder.Mesh(V, F), path)
    assert main(["check", str(path)]) == 0
    assert "warning: angles up to" in capsys.readouterr().err


def test_check_open_mesh_reports_its_boundary(tmp_path, capsys):
    m = covder.shapes.icosphere(1)
    path = tmp_path / "open.obj"
    with open(path, "w") as fh:
        for v in m.vertices:
            fh.write(f"v {v[0]} {v[1]} {v[2]}\n")
        for f in m.faces[1:]:
            fh.write(f"f {f[0] + 1} {f[1] + 1} {f[2] + 1}\n")
    # an open mesh is reported (its boundary loops), not refused (issue 15)
    assert main(["check", str(path)]) == 0
    out = capsys.readouterr().out
    assert "open: 1 boundary loop(s) (3 edges" in out and "genus 0" in out
    assert main(["check", "--open", str(path)]) == 0
    # an operation that needs a closed mesh still says so
    with pytest.raises(covder.MeshError, match="the surface is open"):
        covder.load_mesh(path)
    assert main(["basis", str(path), "--size", "4", "--n-scalar", "10"]) == 2
    assert "--boundary tangential or normal" in capsys.readouterr().err
    assert main(["basis", str(path), "--size", "4", "--n-scalar", "10",
                 "--boundary", "normal"]) == 0
    assert "boundary='normal'" in capsys.readouterr().out


def test_missing_file_subprocess_has_no_traceback(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "covder.tools.cli", "check", str(tmp_path / "nope.ply")],
        capture_output=True, text=True,
    )
    assert proc.returncode == 2
    assert "no such file" in proc.stderr
    assert "Traceback" not in proc.stderr


def test_bench_help_lists_the_tasks(capsys):
    from covder.tools.bench.command import TASKS

    with pytest.raises(SystemExit) as exc:
        main(["bench", "--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    assert out.startswith("usage: covder bench")
    for task in TASKS:
        assert f"\n  {task} " in out, task
    with pytest.raises(SystemExit):
        main(["--help"])
    assert "bench" in capsys.readouterr().out


def test_bench_unknown_task_is_refused(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["bench", "--tasks", "bases", "no_such_task"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "invalid choice: 'no_such_task'" in err and "--tasks" in err


def test_bench_options_reach_the_runner(tmp_path, monkeypatch):
    from covder.tools.bench import command

    seen = []
    monkeypatch.setattr(command, "run", lambda args: seen.append(args) or 7)
    assert main(["bench", "--quick", "--tasks", "bases", "peers", "--out", str(tmp_path),
                 "--runner", "inline", "--blas-threads", "0"]) == 7
    (args,) = seen
    assert args.quick and args.tasks == ["bases", "peers"] and args.out == str(tmp_path)
    assert args.runner == "inline" and args.blas_threads == 0
    # python -m covder.tools.bench is the same command line
    proc = subprocess.run([sys.executable, "-m", "covder.tools.bench", "--tasks", "nope"],
                          capture_output=True, text=True)
    assert proc.returncode == 2 and "invalid choice: 'nope'" in proc.stderr
