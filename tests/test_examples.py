"""The scripts in examples/ run as a user would run them (``python examples/x.py --out
DIR``), write their files and print sane numbers."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import covder

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def run_example(name: str, *args: str, cwd: Path) -> str:
    """Run ``examples/<name>`` with ``args`` in a fresh interpreter; it must exit 0.
    Its stdout."""
    proc = subprocess.run([sys.executable, str(EXAMPLES / name), *args], cwd=cwd,
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, f"{name} exited {proc.returncode}\n{proc.stderr[-3000:]}"
    return proc.stdout


def number(pattern: str, text: str) -> float:
    """The number captured by ``pattern`` in ``text``."""
    match = re.search(pattern, text)
    assert match, f"{pattern!r} not in\n{text}"
    return float(match.group(1))


def is_png(path: Path) -> bool:
    return path.stat().st_size > 10_000 and path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_scan_transport_keeps_the_norm(tmp_path):
    pytest.importorskip("matplotlib")
    out = run_example("scan_transport.py", "--out", str(tmp_path / "out"), cwd=tmp_path)
    assert "mesh: 56172 faces, basis: p1" in out  # the bunny, a raw scan: a P1 basis
    # U = J∇h is divergence-free and the P1 basis' ∇̃_U skew: an isometry (measured
    # ratio 1.000000000 printed); the field moves, its norm does not
    assert number(r"ratio (\S+)", out) == pytest.approx(1.0, abs=1e-6)
    assert number(r"L2 norm of V: (\S+),", out) > 0.1
    assert is_png(tmp_path / "out" / "transport.png")


def test_smoothest_field_on_ones_own_mesh(tmp_path):
    pytest.importorskip("matplotlib")
    meshio = pytest.importorskip("meshio")
    mesh = covder.shapes.icosphere(3)
    covder.save_mesh(mesh, tmp_path / "sphere.ply")
    out = run_example("smoothest_field.py", "sphere.ply", "--out", "out", cwd=tmp_path)
    # the unit sphere's smoothest fields have energy 1 (six of them); measured 0.99551
    # with N_D = 40, N_f = 60 at level 3
    assert number(r"smoothest field energy: (\S+)", out) == pytest.approx(1.0, abs=0.01)
    assert is_png(tmp_path / "out" / "smoothest.png")
    vtu = meshio.read(tmp_path / "out" / "smoothest.vtu")
    assert vtu.points.shape == (mesh.n_vertices, 3)
    V = vtu.cell_data["smoothest"][0]
    assert V.shape == (mesh.n_faces, 3)
    assert np.sum(mesh.face_areas * np.sum(V * V, axis=1)) == pytest.approx(1.0)  # ∫|V|² = 1
    np.testing.assert_allclose(vtu.cell_data["norm"][0], np.linalg.norm(V, axis=1))


def test_smoothest_field_default_torus(tmp_path):
    pytest.importorskip("matplotlib")
    out = run_example("smoothest_field.py", "--out", "out", cwd=tmp_path)
    assert "genus 1" in out
    # a torus of revolution (R = 1, r = 0.4) has no parallel field: energy > 0
    # (measured 0.4715), well below the sphere-like first nonzero levels
    assert 0.2 < number(r"smoothest field energy: (\S+)", out) < 1.0
    assert (tmp_path / "out" / "smoothest.vtu").stat().st_size > 10_000


def test_small_fluid_conserves_energy(tmp_path):
    out = run_example("small_fluid.py", "--out", "out", cwd=tmp_path)
    drift = {m: number(rf"{m}: .* max \|E\(t\)/E\(0\) - 1\| (\S+)", out)
             for m in ("RK45", "exponential-skew")}
    assert drift["RK45"] < 1e-3  # to the integrator's tolerance (measured 9.9e-5)
    assert drift["exponential-skew"] < 1e-12  # orthogonal steps: round-off
    for method in ("RK45", "exponential-skew"):
        csv = (tmp_path / "out" / f"fluid_{method}.csv").read_text().splitlines()
        assert csv[0].startswith("time,energy,energy_ratio")
        assert len(csv) == 1 + 5  # header and five frames
        assert (tmp_path / "out" / f"fluid_{method}.vtu").stat().st_size > 10_000
