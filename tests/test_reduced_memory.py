"""covder.reduced.eigensolver.memory's reading of the memory available: MemAvailable
from /proc/meminfo (not the first line), capped by a cgroup v2 limit less its usage,
overridden by COVDER_MEMORY_BYTES."""

import io

import numpy as np
import pytest
import scipy.sparse as sp

from covder.reduced.eigensolver import memory

MEMINFO = "MemTotal:       24000000 kB\nMemFree:         1000000 kB\nMemAvailable:    8000000 kB\n"


def _files(files):
    def fake_open(path, *args, **kwargs):
        if path in files:
            return io.StringIO(files[path])
        raise OSError(path)

    return fake_open


@pytest.mark.parametrize("cgroup, want", [
    (None, 1024.0 * 8000000),  # no cgroup files: MemAvailable
    (("max", "5"), 1024.0 * 8000000),  # an unlimited cgroup
    ((str(2 * 1024**3), str(1024**3)), float(1024**3)),  # the cgroup's limit less its use
])
def test_available_bytes_reads_memavailable_and_the_cgroup(monkeypatch, cgroup, want):
    monkeypatch.delenv("COVDER_MEMORY_BYTES", raising=False)
    files = {"/proc/meminfo": MEMINFO}
    if cgroup is not None:
        files["/sys/fs/cgroup/memory.max"], files["/sys/fs/cgroup/memory.current"] = cgroup
    monkeypatch.setattr(memory, "open", _files(files), raising=False)
    assert memory.available_bytes() == want
    monkeypatch.setenv("COVDER_MEMORY_BYTES", "12345")
    assert memory.available_bytes() == 12345.0


def test_nothing_readable_means_no_limit(monkeypatch):
    monkeypatch.delenv("COVDER_MEMORY_BYTES", raising=False)
    monkeypatch.setattr(memory, "open", _files({}), raising=False)
    assert memory.available_bytes() == float("inf")


def test_largest_size_is_the_exact_bisection_of_a_growing_estimate():
    def est(mesh, s, per=10.0):
        return per * s

    for available in (0.0, 5.0, 10.0, 95.0, 1000.0, 1e9):
        want = max([s for s in range(0, 101) if 10.0 * s <= available])
        assert memory.largest_size(est, None, available, 100) == want
    assert memory.largest_size(est, None, 95.0, 100, per=20.0) == 4  # keywords passed on


def test_a_refusal_carries_the_estimate_and_the_largest_size(monkeypatch, icosphere):
    mesh = icosphere(2)
    need = memory.vector_basis_bytes(mesh, 40, "p1")
    assert need >= memory.P1_PEAK_PER_HELD * 24.0 * mesh.n_faces * 40  # its fields, held
    assert memory.vector_basis_bytes(mesh, 80, "p1") > need
    assert memory.scalar_basis_bytes(mesh, 40, "p1") > memory.scalar_basis_bytes(mesh, 20, "p1")
    monkeypatch.setenv("COVDER_MEMORY_BYTES", str(need - 1))
    with pytest.raises(memory.BasisMemoryError) as err:
        memory.check_memory("vector", mesh, 40, construction="p1")
    e = err.value
    assert e.need == need and e.available == need - 1 and 0 < e.fits < 40
    assert memory.vector_basis_bytes(mesh, e.fits, "p1") <= need - 1
    assert memory.vector_basis_bytes(mesh, e.fits + 1, "p1") > need - 1
    assert f"the largest size that fits is {e.fits}" in str(e) and "VectorBasis(40)" in str(e)
    monkeypatch.setenv("COVDER_MEMORY_BYTES", "1")
    with pytest.raises(memory.BasisMemoryError, match="ScalarBasis.*no size fits") as err:
        memory.check_memory("scalar", mesh, 10, construction="hodge")
    assert err.value.fits == 0
    monkeypatch.setenv("COVDER_MEMORY_BYTES", str(need))
    assert memory.check_memory("vector", mesh, 40, construction="p1") == need


def test_the_models_spill_rule_is_the_solvers():
    """memory._spills predicts slicing.spills_to_disk from the sizes alone: the two
    agree on both sides of the boundary (about 1.1e8 unknowns × pairs for a result
    below the workspace budget, the basis being VECTORS_PER_PAIR doubles a pair)."""
    from types import SimpleNamespace

    from covder.reduced.eigensolver import slicing

    k = 200
    for n in np.geomspace(1e5, 2e6, 41).astype(int):
        p = SimpleNamespace(n=int(n), k=k)
        assert memory._spills(int(n), k, 8.0 * n * k) == slicing.spills_to_disk(p, [p]), n
    assert not memory._spills(500_000, k, 8.0 * 500_000 * k)
    assert memory._spills(600_000, k, 8.0 * 600_000 * k)


def test_the_models_result_and_held_terms_are_the_arrays_built(icosphere):
    """The terms of the model that count arrays are those arrays' bytes: an
    eigensolve's result (n × k doubles), a P1 ScalarBasis's face functions and their
    orthonormalised copy, and the fields and 1-forms a VectorBasis holds (below the
    fixed parts of a small mesh's estimate, nothing else moves them)."""
    import covder
    from covder.reduced.eigensolver import smallest_eigenpairs

    n, k = 120, 9
    main = np.full(n, 2.0)
    main[[0, -1]] = 1.0
    K = sp.diags([-np.ones(n - 1), main, -np.ones(n - 1)], [-1, 0, 1]).tocsr()
    _, X = smallest_eigenpairs(K, sp.identity(n, format="dia"), k, scale=1e-3)
    assert X.shape == (n, k)
    grow = memory.eigensolve_bytes(n, k) - memory.eigensolve_bytes(n, 0)
    assert grow == pytest.approx(memory.IN_MEMORY_PER_RESULT * X.nbytes, rel=1e-12)

    mesh = icosphere(1)
    sb = covder.ScalarBasis(mesh, 12, construction="p1")
    base = memory.SOLVER_BASE + memory.eigensolve_bytes(mesh.n_vertices, 12)
    assert memory.scalar_basis_bytes(mesh, 12, "p1") - base == pytest.approx(
        2 * sb.functions.nbytes, rel=1e-12)
    vb = covder.VectorBasis(mesh, 10, n_scalar=None)
    held = vb.fields.nbytes + vb.one_forms.nbytes
    assert memory.vector_basis_bytes(mesh, 10, "hodge") == pytest.approx(
        memory.VECTOR_BASE + memory.VECTOR_PEAK_PER_HELD * held, rel=1e-12)


def test_the_vector_models_eigensolve_is_both_pencils_solved_together():
    """A VectorBasis solves its vertex and face pencils in one call: their results share
    the solver's workspace budget, which decides whether each spills to disk
    (slicing.spills_to_disk over both). At ten million faces and 20 fields the
    factors make the eigensolve the peak, and the vertex pencil spills only when
    judged alone."""
    from types import SimpleNamespace

    from covder.reduced.eigensolver import slicing

    F = 10_000_000
    mesh = SimpleNamespace(n_faces=F, n_vertices=F // 2 + 2, n_edges=3 * F // 2)
    size, k = 20, 20 // 2 + 13
    pv = SimpleNamespace(n=mesh.n_vertices, k=k)
    pf = SimpleNamespace(n=F, k=k)
    assert slicing.spills_to_disk(pv, [pv]) and not slicing.spills_to_disk(pv, [pv, pf])
    eig = memory.SOLVER_BASE
    for p in (pv, pf):
        per = (memory.SPILLED_PER_RESULT if slicing.spills_to_disk(p, [pv, pf])
               else memory.IN_MEMORY_PER_RESULT)
        eig += per * 8.0 * p.n * k + memory.eigensolve_bytes(p.n, 0)  # the factor alone
    ambient = 8.0 * size * (3 * F + mesh.n_edges)  # fields and 1-forms, the most it holds
    assert eig > memory.VECTOR_BASE + memory.VECTOR_PEAK_PER_HELD * ambient
    assert memory.vector_basis_bytes(mesh, size, "hodge") == pytest.approx(eig, rel=1e-12)


@pytest.mark.parametrize("construction, per_field", [("hodge", 3 * 100 + 150),
                                                     ("p1", 3 * 100)])
def test_the_default_storage_is_ambient_up_to_four_gib_of_fields_and_forms(construction,
                                                                           per_field):
    from types import SimpleNamespace

    # a mesh of 100 faces and 150 edges: 8 (3F + E) bytes a Hodge field, 8 (3F) a P1 one
    mesh = SimpleNamespace(n_faces=100, n_edges=150, n_vertices=52)
    fits = int(4 * 2**30 // (8 * per_field))  # the most fields whose arrays fit 4 GiB
    assert memory.ambient_bytes(mesh, fits, construction) == 8.0 * per_field * fits
    assert memory.vector_storage(mesh, fits, construction) == "ambient"
    assert memory.vector_storage(mesh, fits + 1, construction) == "frames"
    assert memory.vector_storage(mesh, fits + 1, construction, ambient_budget=np.inf) == (
        "ambient")
    assert memory.vector_storage(mesh, 1, construction, ambient_budget=0) == "frames"
