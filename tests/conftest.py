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
import threading  # noqa: E402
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


# One interpreter with snakemake imported (and its plugin registries loaded) forks a
# child per snakemake call of the tests: a call then costs its own work only, not the
# interpreter's start and snakemake's imports (measured: a dry run 1.4 CPU-s forked
# against 3.2 in a fresh process). Each child is a new process (own session, cwd,
# argv, output file), so no state passes between calls.
_FORK_SERVER = r"""
import json, os, sys, traceback
import snakemake.cli
snakemake.cli.get_argument_parser()  # loads the plugin registries once
out = sys.stdout
for line in sys.stdin:
    req = json.loads(line)
    pid = os.fork()
    if pid == 0:
        code = 1
        try:
            os.setsid()
            fd = os.open(req["log"], os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
            os.dup2(fd, 1)
            os.dup2(fd, 2)
            os.chdir(req["cwd"])
            sys.argv = ["snakemake", *req["args"]]
            snakemake.cli.main()
            code = 0
        except SystemExit as e:
            code = e.code if isinstance(e.code, int) else (0 if e.code is None else 1)
        except BaseException:
            traceback.print_exc()
        finally:
            sys.stdout.flush()
            sys.stderr.flush()
            os._exit(code)
    out.write(json.dumps({"pid": pid}) + "\n")
    out.flush()
    _, status = os.waitpid(pid, 0)
    out.write(json.dumps({"code": os.waitstatus_to_exitcode(status)}) + "\n")
    out.flush()
"""


class SnakemakeServer:
    """Runs ``snakemake ARGS`` in a directory like a fresh ``snakemake`` process would,
    forked from one long-lived interpreter (:data:`_FORK_SERVER`); one call at a time."""

    _instance: SnakemakeServer | None = None

    def __init__(self):
        self.proc = subprocess.Popen([sys.executable, "-c", _FORK_SERVER],
                                     stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                     text=True, start_new_session=True)
        self.lock = threading.Lock()

    @classmethod
    def get(cls) -> SnakemakeServer:
        if cls._instance is None or cls._instance.proc.poll() is not None:
            cls._instance = cls()
        return cls._instance

    def _reply(self, deadline: float | None) -> dict:
        import json
        import select
        import time

        wait = None if deadline is None else max(deadline - time.monotonic(), 0.0)
        ready, _, _ = select.select([self.proc.stdout], [], [], wait)
        if not ready:
            raise TimeoutError
        line = self.proc.stdout.readline()
        if not line:
            raise RuntimeError("the snakemake fork server exited")
        return json.loads(line)

    def run(self, cwd: Path, *args: str, log: Path,
            timeout: float | None = None) -> subprocess.CompletedProcess:
        import json
        import time

        argv = [str(SNAKEMAKE), *args]
        with self.lock:
            deadline = None if timeout is None else time.monotonic() + timeout
            self.proc.stdin.write(json.dumps({"cwd": str(cwd), "args": list(args),
                                              "log": str(log)}) + "\n")
            self.proc.stdin.flush()
            pid = self._reply(deadline)["pid"]
            try:
                code = self._reply(deadline)["code"]
            except TimeoutError:
                try:
                    os.killpg(pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
                self._reply(None)
                raise subprocess.TimeoutExpired(
                    argv, timeout, output=Path(log).read_text(errors="replace")) from None
        return subprocess.CompletedProcess(argv, code,
                                           stdout=Path(log).read_text(errors="replace"))

    @classmethod
    def close(cls) -> None:
        if cls._instance is not None and cls._instance.proc.poll() is None:
            cls._instance.proc.stdin.close()
            cls._instance.proc.wait()
        cls._instance = None


def run_snakemake(cwd: Path, *args: str,
                  timeout: float | None = 600) -> subprocess.CompletedProcess:
    """``snakemake ARGS`` run in ``cwd`` to its end (through :class:`SnakemakeServer`);
    stdout and stderr merged into ``.stdout``; subprocess.TimeoutExpired past ``timeout``."""
    import tempfile

    fd, log = tempfile.mkstemp(prefix="snakemake-", suffix=".log")
    os.close(fd)
    try:
        return SnakemakeServer.get().run(Path(cwd), *args, log=Path(log), timeout=timeout)
    finally:
        os.unlink(log)


atexit.register(SnakemakeServer.close)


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


def _smoke_followups(wd: Path) -> dict[str, list[str]]:
    """The snakemake calls made on the finished smoke run (its work dir ``wd``) whose
    results tests/test_workflow.py checks, by name, in the order they run: the same run
    again (nothing to do), one experiment exported to VTK, the HTML report."""
    npz = sorted((wd / SMOKE_RESULTS / "experiments/fig06").glob("*.npz"))
    vtk = f"{SMOKE_RESULTS}/vtk/fig06/{npz[0].stem}.vtu" if npz else "no-fig06-npz"
    return {"again": [*SMOKE_ARGS],
            "vtk": [vtk, "--cores", "1", "--configfile", "config/smoke.yaml"],
            "report": ["--configfile", "config/smoke.yaml", "--report", "report.html"]}


class SmokeFollowups:
    """The calls of :func:`_smoke_followups`, run one after another in a background
    thread (through :func:`run_snakemake`), so they overlap the browser test instead of
    following it. ``result(name)`` waits for one:
    a CompletedProcess with the log as ``.stdout``; ``args[name]`` are its arguments."""

    def __init__(self, wd: Path):
        self.wd, self.args = wd, _smoke_followups(wd)
        self._done = {name: threading.Event() for name in self.args}
        self._results: dict[str, subprocess.CompletedProcess] = {}
        self._thread = threading.Thread(target=self._run_all, daemon=True)
        self._thread.start()

    def _run_all(self) -> None:
        for name, args in self.args.items():
            try:
                self._results[name] = run_snakemake(self.wd, *args, timeout=600)
            except subprocess.TimeoutExpired as e:
                self._results[name] = subprocess.CompletedProcess(
                    e.cmd, -9, stdout=f"{e.output}\n[killed: still running after 600 s]")
            self._done[name].set()

    def result(self, name: str) -> subprocess.CompletedProcess:
        if not self._done[name].wait(timeout=SMOKE_TIMEOUT):
            raise TimeoutError(f"smoke follow-up {name!r} did not finish")
        return self._results[name]


def _uses(request, fixture: str) -> bool:
    return any(fixture in getattr(item, "fixturenames", ()) for item in request.session.items)


@pytest.fixture(scope="session")
def smoke_run(request, smoke_background) -> tuple[Path, subprocess.CompletedProcess]:
    """(work dir, finished process) of the shared smoke workflow run. When it succeeded
    and a selected test checks the follow-up calls, they start now."""
    proc = smoke_background.wait()
    if proc.returncode == 0 and _uses(request, "smoke_followups"):
        request.getfixturevalue("smoke_followups")
    return smoke_background.wd, proc


@pytest.fixture(scope="session")
def smoke_followups(smoke_background) -> SmokeFollowups:
    """The follow-up snakemake calls on the finished smoke run (:class:`SmokeFollowups`)."""
    smoke_background.wait()
    return SmokeFollowups(smoke_background.wd)


def pytest_collection_modifyitems(config, items):
    # The tests that wait for the smoke run go last, after those that only use it at their
    # end (the killed-run test), so everything else runs while it works; those reading the
    # follow-up calls after all others, so the calls overlap the browser test. A stable
    # sort: the order within each group is kept.
    def group(item):
        names = getattr(item, "fixturenames", ())
        return (("smoke_background" in names) + ("smoke_run" in names)
                + ("smoke_followups" in names))

    items.sort(key=group)


@pytest.fixture(scope="session", autouse=True)
def _start_the_smoke_run_early(request):
    """Starts the shared smoke run at the first test if any selected test uses it."""
    if _uses(request, "smoke_background"):
        request.getfixturevalue("smoke_background")
    yield
    WorkflowRun.kill_all()
