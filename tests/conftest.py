"""Shared fixtures: meshes built in code, the few bases several test files reuse, and
the smoke workflow run that the end-to-end tests share.

Expensive objects (icospheres, eigenbases) are session-scoped and cached so the unit
tests stay well under a minute on two cores. The smoke workflow (config/smoke.yaml,
~120 jobs, into its own folder SMOKE_RESULTS) is the one long thing: when a selected
test needs it, it starts in the
background at the first test, and the tests that read its results are moved to the end
of the session, so the unit tests and the dry-run tests run while it works.
"""

from __future__ import annotations

import os

# Single-threaded BLAS for the test process, set before numpy is imported. The
# dense work here is small (k <= 100 Lanczos vectors); with several threads on a
# loaded two-core machine OpenBLAS oversubscribes and ScalarBasis(icosphere(4), 100)
# went from 0.4-3 s to 17-39 s (measured). One thread also makes round-off, and so
# the determinism tests, independent of the machine's load.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import atexit  # noqa: E402
import functools  # noqa: E402
import shutil  # noqa: E402
import signal  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402
import pytest  # noqa: E402
import yaml  # noqa: E402
from hypothesis import HealthCheck, settings  # noqa: E402

import covder  # noqa: E402
from covder import shapes  # noqa: E402

# --------------------------------------------------------------------------- hypothesis
# Property-based tests (tests/test_mesh_properties.py; the operators' invariants may
# reuse these profiles): derandomised, so a run is reproducible and CI never meets an
# example the developer did not; no example database on disk; no deadline (a loaded
# two-core machine makes timings meaningless). "covder" (the default) keeps the
# default suite fast: a test asks for a number of examples with ``examples(n)``,
# which the profile scales; HYPOTHESIS_PROFILE=thorough runs 20 times as many, with
# fresh random examples, for a fuzzing session.
settings.register_profile(
    "covder", max_examples=50, derandomize=True, database=None, deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
settings.register_profile("thorough", parent=settings.get_profile("covder"),
                          max_examples=1000, derandomize=False)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "covder"))
#: examples(n) multiplies n by this (1 by default, 20 with the thorough profile)
HYPOTHESIS_SCALE = 20 if os.environ.get("HYPOTHESIS_PROFILE") == "thorough" else 1


def examples(n: int) -> settings:
    """``@examples(n)``: a test's hypothesis settings with n examples (times the
    profile's scale), everything else from the loaded profile."""
    return settings(max_examples=n * HYPOTHESIS_SCALE)


@functools.cache
def _icosphere(level: int) -> covder.Mesh:
    return shapes.icosphere(level)


@functools.cache
def _scalar_basis(level: int, size: int) -> covder.ScalarBasis:
    return covder.ScalarBasis(_icosphere(level), size)


@pytest.fixture(scope="session")
def icosphere():
    """``icosphere(level)``: the cached unit icosphere of that level."""
    return _icosphere


@pytest.fixture(scope="session")
def sphere_scalar_basis():
    """``sphere_scalar_basis(level, size)``: a cached ScalarBasis on the icosphere."""
    return _scalar_basis


@pytest.fixture(scope="session")
def sphere_vector_basis() -> covder.VectorBasis:
    """VectorBasis(icosphere(3), 60) with the default reduced scalar basis (N_f = 100),
    which is the cached ScalarBasis(icosphere(3), 100)."""
    return covder.VectorBasis(_icosphere(3), 60, scalar=_scalar_basis(3, 100))


def _perturbed_sphere(level: int = 2, seed: int = 1, radial: float = 0.15,
                     jitter: float = 0.03) -> covder.Mesh:
    """A seeded random perturbation of the icosphere (radial scaling plus Gaussian
    jitter). With the defaults at level 2: 7 obtuse corners and one edge with a
    negative cotan weight (measured), still a valid closed genus-0 mesh."""
    rng = np.random.default_rng(seed)
    s = _icosphere(level)
    v = s.vertices * (1.0 + radial * rng.uniform(-1.0, 1.0, (s.n_vertices, 1)))
    v = v + jitter * rng.normal(size=v.shape)
    return covder.Mesh(v, s.faces)


@pytest.fixture(scope="session")
def perturbed_sphere():
    """``perturbed_sphere(level=2, seed=1, radial=0.15, jitter=0.03)`` builder."""
    return _perturbed_sphere


@pytest.fixture(scope="session")
def random_sphere() -> covder.Mesh:
    """The default perturbed sphere (level 2, seed 1)."""
    return _perturbed_sphere()


def _two_triangles(apex_b=(0.3, -2.0, 0.0)) -> covder.Mesh:
    """Open mesh of two triangles sharing the edge (0, 1) in the z = 0 plane: face 0 =
    (0, 1, 2) with area 1/2, face 1 = (1, 0, 3) with area |apex_b_y| / 2."""
    v = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], apex_b])
    return covder.Mesh(v, np.array([[0, 1, 2], [1, 0, 3]]), closed=False)


@pytest.fixture(scope="session")
def two_triangles():
    """``two_triangles(apex_b=(0.3, -2, 0))`` builder of the open two-face mesh."""
    return _two_triangles


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20150101)


# --------------------------------------------------------------------------- workflow runs
ROOT = Path(__file__).resolve().parents[1]
SNAKEMAKE = Path(sys.executable).with_name("snakemake")
WORKFLOW_FILES = ("Snakefile", "workflow", "config", "profiles")
SMOKE_ARGS = ("--cores", "2", "--configfile", "config/smoke.yaml")
# The smoke workflow's results folder (config/smoke.yaml's `results`), relative to its
# working directory: a smoke run never writes into the paper's results/.
SMOKE_RESULTS = yaml.safe_load((ROOT / "config" / "smoke.yaml").read_text())["results"]
# A guard against a hung run, not a performance limit: the smoke workflow took 362 s
# under load 5-8 on two cores (sharing them with the unit tests: longer).
SMOKE_TIMEOUT = 1800


def copy_workflow(dest: Path) -> Path:
    """The workflow's files (Snakefile, workflow/, config/, profiles/) copied into
    ``dest``, so a run there never touches the repository's results/."""
    for name in WORKFLOW_FILES:
        src = ROOT / name
        if src.is_dir():
            shutil.copytree(src, dest / name, ignore=shutil.ignore_patterns("__pycache__"))
        else:
            shutil.copy2(src, dest / name)
    return dest


class WorkflowRun:
    """snakemake (the one next to this interpreter) started in ``wd`` in a process group
    of its own, output to ``log``; :meth:`wait` gives a CompletedProcess with the log as
    ``.stdout``, :meth:`kill` SIGKILLs the group (snakemake and its jobs)."""

    _running: list[WorkflowRun] = []

    def __init__(self, wd: Path, *args: str, log: Path):
        self.wd, self.log = Path(wd), Path(log)
        self.args = [str(SNAKEMAKE), *args]
        with self.log.open("w") as out:
            self.proc = subprocess.Popen(self.args, cwd=self.wd, stdout=out,
                                         stderr=subprocess.STDOUT, start_new_session=True)
        self._result: subprocess.CompletedProcess | None = None
        WorkflowRun._running.append(self)

    def poll(self) -> int | None:
        return self.proc.poll()

    def kill(self) -> None:
        if self.proc.poll() is None:
            try:
                os.killpg(self.proc.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        self.proc.wait()

    def wait(self, timeout: float = SMOKE_TIMEOUT) -> subprocess.CompletedProcess:
        if self._result is None:
            note = ""
            try:
                self.proc.wait(timeout)
            except subprocess.TimeoutExpired:
                self.kill()
                note = f"\n[killed: still running after {timeout:.0f} s]"
            self._result = subprocess.CompletedProcess(
                self.args, self.proc.returncode,
                stdout=self.log.read_text(errors="replace") + note)
            if self in WorkflowRun._running:
                WorkflowRun._running.remove(self)
        return self._result

    @classmethod
    def kill_all(cls) -> None:
        for run in list(cls._running):
            run.kill()
            if run in cls._running:
                cls._running.remove(run)


# A run still going when the session ends (a failure, -x, Ctrl-C) must not outlive it:
# it is in its own process group, so no terminal signal reaches it.
atexit.register(WorkflowRun.kill_all)


@pytest.fixture(scope="session")
def smoke_background(tmp_path_factory) -> WorkflowRun:
    """The smoke workflow (config/smoke.yaml) started once, from an empty results/ in a
    fresh copy of the workflow, and not waited for."""
    wd = copy_workflow(tmp_path_factory.mktemp("smoke"))
    return WorkflowRun(wd, *SMOKE_ARGS, log=wd / "smoke.log")


@pytest.fixture(scope="session")
def smoke_run(smoke_background) -> tuple[Path, subprocess.CompletedProcess]:
    """(work dir, finished process) of the shared smoke workflow run."""
    return smoke_background.wd, smoke_background.wait()


def pytest_collection_modifyitems(config, items):
    # The tests that wait for the smoke run go last, after those that only use it at their
    # end (the killed-run test), so everything else runs while it works. A stable sort:
    # the order within each group is kept.
    def group(item):
        names = getattr(item, "fixturenames", ())
        return ("smoke_background" in names) + ("smoke_run" in names)

    items.sort(key=group)


@pytest.fixture(scope="session", autouse=True)
def _start_the_smoke_run_early(request):
    """Starts the shared smoke run at the first test if any selected test uses it."""
    if any("smoke_background" in getattr(item, "fixturenames", ())
           for item in request.session.items):
        request.getfixturevalue("smoke_background")
    yield
    WorkflowRun.kill_all()
