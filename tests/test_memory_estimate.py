"""Memory before the work (issue 23, item 5): the bases estimate their peak from the
mesh's size and N and refuse at once where it exceeds the memory available; the
estimate agrees with the measured peaks of ``covder bench --tasks scale``."""

import numpy as np
import pytest

import covder
from covder.reduced import scalar_basis, vector_basis
from covder.reduced.basis import ScalarBasis, VectorBasis
from covder.reduced.eigensolver import memory
from covder.tools.bench.scale import icosphere_sizes
from covder.tools.cli import main

MIB = 2**20


def _no_work(*args, **kwargs):
    raise AssertionError("the eigensolver ran although the basis should be refused")


@pytest.mark.parametrize("kind", ["scalar", "vector"])
def test_a_basis_too_large_is_refused_before_any_work(monkeypatch, kind):
    mesh = covder.shapes.icosphere(3)
    cls, size, module = ((ScalarBasis, 200, scalar_basis) if kind == "scalar"
                         else (VectorBasis, 300, vector_basis))
    estimate = memory.scalar_basis_bytes if kind == "scalar" else memory.vector_basis_bytes
    need = estimate(mesh, size, "hodge")
    have = 0.5 * (need + estimate(mesh, 1, "hodge"))  # more than one field needs, less than N
    monkeypatch.setattr(memory, "available_bytes", lambda: have)
    monkeypatch.setattr(module, "component_eigenpairs", _no_work)
    with pytest.raises(memory.BasisMemoryError) as err:
        cls(mesh, size, **({} if kind == "scalar" else {"n_scalar": None}))
    e = err.value
    assert isinstance(e, MemoryError)
    assert e.need == pytest.approx(need) and e.available == have
    # the largest size that fits is named, and is the largest
    assert 0 < e.fits < size
    assert estimate(mesh, e.fits, "hodge") <= have < estimate(mesh, e.fits + 1, "hodge")
    msg = str(e)
    assert f"largest size that fits is {e.fits}" in msg
    assert f"{need / 2**30:.1f} GiB" in msg and f"{cls.__name__}({size})" in msg


def test_no_size_fits_says_so(monkeypatch):
    monkeypatch.setattr(memory, "available_bytes", lambda: 1.0)
    with pytest.raises(memory.BasisMemoryError, match="no size fits") as err:
        ScalarBasis(covder.shapes.icosphere(2), 10)
    assert err.value.fits == 0


def test_a_basis_that_fits_is_built_and_the_environment_overrides(monkeypatch):
    mesh = covder.shapes.icosphere(2)
    need = memory.scalar_basis_bytes(mesh, 20, "hodge")
    monkeypatch.setenv("COVDER_MEMORY_BYTES", str(1.01 * need))
    assert memory.available_bytes() == pytest.approx(1.01 * need)
    assert ScalarBasis(mesh, 20).functions.shape == (mesh.n_faces, 20)
    monkeypatch.setenv("COVDER_MEMORY_BYTES", str(0.99 * need))
    with pytest.raises(memory.BasisMemoryError):
        ScalarBasis(mesh, 20)


def test_the_estimate_grows_with_the_size_and_the_mesh_and_switches_to_the_spill():
    s = [memory.scalar_basis_bytes(icosphere_sizes(L), 200, "hodge") for L in (5, 6, 7, 8)]
    assert np.all(np.diff(s) > 0)
    # at 1.3 M unknowns the solver spills: the estimate is then near the result's bytes
    result = 8.0 * 20 * 4**8 * 200
    assert result < s[-1] < 2 * result
    # a P1 basis also holds its face functions beside the vertex eigensolve
    rough = covder.shapes.jittered_sphere(3)
    assert memory.scalar_basis_bytes(rough, 50, "p1") > memory.eigensolve_bytes(
        rough.n_vertices, 50)


def test_covder_check_prints_the_estimate(tmp_path, capsys, monkeypatch):
    path = tmp_path / "sphere.ply"
    mesh = covder.shapes.icosphere(3)
    covder.save_mesh(mesh, path)
    monkeypatch.setenv("COVDER_MEMORY_BYTES", str(8 * 2**30))
    assert main(["check", str(path)]) == 0
    out = capsys.readouterr().out
    est = memory.scalar_basis_bytes(mesh, scalar_basis.DEFAULT_N_SCALAR, "hodge") / MIB
    assert f"ScalarBasis({scalar_basis.DEFAULT_N_SCALAR}) {est:.0f} MiB" in out
    assert "VectorBasis(300)" in out and "8.0 GiB available" in out


#: measured rows of ``covder bench --tasks scale --scale-levels 5 6 7 8`` (peak RSS
#: above the mesh's set-up, MiB; one fresh process each, load 12-23, 2026-12-23,
#: branch eigen2 at 3168c3e; the level-8 scalar row spilled to disk; the level-8
#: VectorBasis, estimated at 17.3 GiB, was beyond the measuring session's 16 GiB).
#: The model's coefficients were fitted to these rows (errors -3 % to +4 %); rerun
#: the bench to refresh them: its estimate_over_peak column is this check.
MEASURED = [
    ("scalar", 5, 200, 212.2),
    ("scalar", 6, 200, 675.5),
    ("scalar", 7, 200, 2482.1),
    ("scalar", 8, 200, 2894.6),
    ("vector", 5, 300, 533.6),
    ("vector", 6, 300, 1399.7),
    ("vector", 7, 300, 4545.2),
]


#: the P1 constructions on ``covder.shapes.jittered_sphere(level)`` (the same
#: measurement, one fresh process each; ``construction="auto"`` picks P1 there)
MEASURED_P1 = [
    ("scalar", 5, 200, 200.7),
    ("scalar", 6, 200, 526.6),
    ("vector", 5, 300, 460.3),
    ("vector", 6, 300, 1785.7),
]


#: VectorBasis(300) with frame storage forced (``ambient_budget=0``), one fresh process
#: each through the bench's worker (``covder.tools.bench.scale._w_scale``; peak RSS
#: above the mesh's set-up, MiB; load 4.5-7, 2026-12-24, branch vstore). The model
#: has no fitted coefficient for this path: the eigensolves' estimate, or the
#: eigenvectors beside the frame coefficients.
MEASURED_FRAMES = [
    (5, 300, 381.5),
    (6, 300, 870.0),
    (7, 300, 2549.3),  # the model's eigensolves (3,098 MiB) lead at this level: 1.22x
]


@pytest.mark.parametrize("level, size, peak_mb", MEASURED_FRAMES)
def test_the_frame_storage_estimate_is_within_30_percent_of_the_measured_peaks(level, size,
                                                                               peak_mb):
    ratio = memory.vector_basis_bytes(icosphere_sizes(level), size, "hodge",
                                      ambient_budget=0) / MIB / peak_mb
    assert 0.7 <= ratio <= 1.3, ratio


@pytest.mark.parametrize("kind, level, size, peak_mb", MEASURED)
def test_the_estimate_is_within_30_percent_of_the_measured_peaks(kind, level, size, peak_mb):
    estimate = memory.scalar_basis_bytes if kind == "scalar" else memory.vector_basis_bytes
    ratio = estimate(icosphere_sizes(level), size, "hodge") / MIB / peak_mb
    assert 0.7 <= ratio <= 1.3, ratio


@pytest.mark.parametrize("kind, level, size, peak_mb", MEASURED_P1)
def test_the_p1_estimate_is_within_30_percent_of_the_measured_peaks(kind, level, size,
                                                                    peak_mb):
    estimate = memory.scalar_basis_bytes if kind == "scalar" else memory.vector_basis_bytes
    # the jittered sphere has the icosphere's counts (its vertices are moved only)
    ratio = estimate(icosphere_sizes(level), size, "p1") / MIB / peak_mb
    assert 0.7 <= ratio <= 1.3, ratio


#: P1 VectorBasis(300) in frames (``ambient_budget=0``) on
#: ``covder.shapes.jittered_sphere(level)`` (``auto`` picks P1), one fresh process each
#: (``covder.core.resources.measure``: peak RSS above the mesh; load 1.5-2.2,
#: 2026-12-24, branch p1frames). Level 7 was run once, just before the potentials
#: became a view of the eigenvectors (6 columns, 7.5 MiB, more held at its peak).
MEASURED_P1_FRAMES = [
    (5, 300, 208.8),
    (6, 300, 605.5),
    (7, 300, 2029.5),
]


@pytest.mark.parametrize("level, size, peak_mb", MEASURED_P1_FRAMES)
def test_the_p1_frames_estimate_is_within_30_percent_of_the_measured_peaks(level, size,
                                                                           peak_mb):
    mesh = icosphere_sizes(level)  # the jittered sphere's counts
    assert memory.vector_storage(mesh, size, "p1", ambient_budget=0) == "frames"
    ratio = memory.vector_basis_bytes(mesh, size, "p1", ambient_budget=0) / MIB / peak_mb
    assert 0.7 <= ratio <= 1.3, ratio  # measured 0.94, 0.98, 1.07


def test_a_p1_vector_basis_in_frames_fits_beside_the_million_scalar_basis():
    """Issue 26 item 3 at 1,310,720 faces: P1 frames by default, and its estimate
    beside what a P1 ScalarBasis(400) holds (vertex eigenvectors and face functions)
    stays below the task's 18 GiB, where the ambient path's did not."""
    s8 = icosphere_sizes(8)
    assert memory.vector_storage(s8, 300, "p1") == "frames"
    frames = memory.vector_basis_bytes(s8, 300, "p1")
    ambient = memory.vector_basis_bytes(s8, 300, "p1", ambient_budget=float("inf"))
    scalar_held = 8.0 * 400 * (s8.n_vertices + s8.n_faces)
    assert scalar_held + frames < 18 * 2**30 < scalar_held + ambient
    assert frames < 0.35 * ambient
