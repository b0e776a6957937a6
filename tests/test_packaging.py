"""Packaging (issue 25): ``python -m build`` makes an sdist and a wheel that ``twine
check`` accepts; the wheel carries the library only (no tests, no results); installed
into a fresh virtual environment with no extras it runs ``covder check`` and an example.

Slow (a fresh environment installs numpy, scipy, pymeshlab, ... from the package index:
about a minute with pip's cache): deselected by default, run by ``make package-test``
(CI) and ``make test-all``.
"""

from __future__ import annotations

import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

import covder

ROOT = Path(__file__).resolve().parents[1]
pytestmark = [pytest.mark.slow, pytest.mark.packaging]


def run(*args, cwd=None, timeout=900) -> str:
    proc = subprocess.run([str(a) for a in args], cwd=cwd, capture_output=True, text=True,
                          timeout=timeout)
    assert proc.returncode == 0, f"{args} exited {proc.returncode}\n{proc.stdout[-2000:]}" \
                                 f"\n{proc.stderr[-3000:]}"
    return proc.stdout


@pytest.fixture(scope="module")
def dist(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("dist")
    run(sys.executable, "-m", "build", "--outdir", out, ROOT)
    return out


def test_sdist_and_wheel_pass_twine_check(dist):
    files = sorted(dist.iterdir())
    assert sorted(f.suffix for f in files) == [".gz", ".whl"], files
    out = run(sys.executable, "-m", "twine", "check", "--strict", *files)
    assert out.count("PASSED") == 2, out


def test_wheel_carries_the_library_only(dist):
    wheel = next(dist.glob("*.whl"))
    names = zipfile.ZipFile(wheel).namelist()
    tops = {n.split("/")[0] for n in names}
    assert tops == {"covder", f"covder-{covder.__version__}.dist-info"}, tops
    assert not [n for n in names if "/tests/" in n or n.startswith(("tests/", "results/"))]
    assert f"covder-{covder.__version__}.dist-info/licenses/LICENSE" in names
    assert "covder/__init__.py" in names and "covder/tools/cli.py" in names
    assert "covder/tools/paper_values.yaml" in names  # the paper's numbers (package data)
    meta = zipfile.ZipFile(wheel).read(f"covder-{covder.__version__}.dist-info/METADATA")
    assert b"License-Expression: MIT" in meta
    sdist = next(dist.glob("*.tar.gz"))
    listing = run("tar", "tzf", sdist)
    assert "CITATION.cff" in listing and "CHANGELOG.md" in listing


def test_wheel_in_a_fresh_venv_without_extras(dist, tmp_path):
    venv = tmp_path / "venv"
    run(sys.executable, "-m", "venv", venv)
    py = venv / "bin" / "python"
    wheel = next(dist.glob("*.whl"))
    # no bytecode compilation: 2.4x faster here (36 s against 88 s), and not what is tested
    run(py, "-m", "pip", "install", "-q", "--no-compile", "--disable-pip-version-check", "-c",
        ROOT / "constraints.txt", wheel)
    installed = run(py, "-m", "pip", "list", "--format=freeze").lower()
    for extra in ("matplotlib", "snakemake", "plotly", "potpourri3d", "sphinx", "pytest"):
        assert f"{extra}==" not in installed, extra
    where = run(py, "-c", "import covder; print(covder.__file__)", cwd=tmp_path)
    assert str(venv) in where  # the installed wheel, not the source tree
    mesh = tmp_path / "sphere.ply"
    covder.save_mesh(covder.shapes.icosphere(2), mesh)
    out = run(venv / "bin" / "covder", "check", mesh, cwd=tmp_path)
    assert "320 faces" in out or "320" in out, out
    out = run(py, ROOT / "examples" / "small_fluid.py", "--out", tmp_path / "out",
              "--level", "2", "--size", "20", "--t-end", "0.5", cwd=tmp_path)
    assert "exponential-skew" in out and (tmp_path / "out" / "fluid_RK45.csv").is_file()
