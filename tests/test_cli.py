"""The ``covder`` command line: clear one-line errors, non-zero exit, no traceback."""

from __future__ import annotations

import subprocess
import sys

import covder
from covder.cli import main


def test_check_valid_mesh(tmp_path, capsys):
    path = tmp_path / "sphere.ply"
    covder.save_mesh(covder.shapes.icosphere(2), path)
    assert main(["check", str(path)]) == 0
    out = capsys.readouterr().out
    assert "faces 320" in out and "genus 0" in out


def test_check_open_mesh_fails_cleanly(tmp_path, capsys):
    m = covder.shapes.icosphere(1)
    path = tmp_path / "open.obj"
    with open(path, "w") as fh:
        for v in m.vertices:
            fh.write(f"v {v[0]} {v[1]} {v[2]}\n")
        for f in m.faces[1:]:
            fh.write(f"f {f[0] + 1} {f[1] + 1} {f[2] + 1}\n")
    assert main(["check", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("covder: error:") and "open" in err and "boundary edges" in err
    assert main(["check", "--open", str(path)]) == 0


def test_missing_file_subprocess_has_no_traceback(tmp_path):
    proc = subprocess.run(
        [sys.executable, "-m", "covder.cli", "check", str(tmp_path / "nope.ply")],
        capture_output=True, text=True,
    )
    assert proc.returncode == 2
    assert "no such file" in proc.stderr
    assert "Traceback" not in proc.stderr
