"""Run the mutants of the selected modules against each module's own tests.

For every module: a cosmic-ray session (created once, reused while the module, its
tests and the operator list are unchanged; only the survivors are run again when just
the tests changed). For every distinct own test selection: a run of its tests on the
unmutated code under coverage (:mod:`.coverage_map`: it must pass, it maps each line to
the tests that can see it and times every test). Then every pending mutant, from one
queue over all modules, ``jobs`` at a time, each in a forked process:

- against the own tests that execute its line, fastest first, stopping at the first
  failure; a mutant on a line no own test executes survives without running;
- applied in place to a warm import of covder and the tests (:mod:`.inplace`) when
  that is exact, else written into a scratch copy of the tree and imported afresh (the
  checkout itself is never modified);
- killed when a test fails or the tests cannot be collected, "timeout" when a test
  runs past ``timeout_factor`` x its baseline time + ``timeout_floor`` (the process
  group is killed), "crash" when the process dies from a signal (a segfault).
"""

from __future__ import annotations

import contextlib
import difflib
import hashlib
import importlib
import importlib.util
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from covder.tools.mutation import (
    RESULTS_PATH,
    ModuleTarget,
    MutationConfig,
    mutable_items,
)
from covder.tools.mutation import coverage_map as cm
from covder.tools.mutation.inplace import patch_module

__all__ = ["scratch_copy", "run_modules", "session_paths", "fingerprint", "sample_sizes",
           "sample_items"]

_POLL_S = 0.02
# the tail of a test run's output kept in the session (the first failure is at the end)
_OUTPUT_CHARS = 4000


def session_paths(target: ModuleTarget, results: Path) -> tuple[Path, Path]:
    """(the cosmic-ray session database, its JSON sidecar) of one module."""
    folder = results / "sessions"
    return folder / f"{target.slug}.sqlite", folder / f"{target.slug}.json"


def _sha(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()[:16]


def _test_files(target: ModuleTarget, root: Path) -> list[Path]:
    files = {p for p in [root / "tests" / "conftest.py"] if p.exists()}
    for arg in target.tests:
        path = root / arg.split("::")[0]
        if path.exists():
            files.add(path)
    return sorted(files)


def fingerprint(target: ModuleTarget, root: Path, operators: tuple[str, ...]) -> dict:
    """What a session's results depend on: the module's source, its tests, the operators."""
    return {
        "module": target.module,
        "source": _sha(root / target.source),
        "tests": {str(p.relative_to(root)): _sha(p) for p in _test_files(target, root)},
        "test_args": list(target.tests),
        "operators": hashlib.sha256("\n".join(operators).encode()).hexdigest()[:16],
    }


def scratch_copy(root: Path, dest: Path) -> Path:
    """The working tree's files (tracked and untracked, not ignored) copied into ``dest``."""
    listed = subprocess.run(["git", "ls-files", "-co", "--exclude-standard", "-z"], cwd=root,
                            check=True, capture_output=True).stdout.decode().split("\0")
    for rel in filter(None, listed):
        src = root / rel
        if not src.is_file() or rel.startswith("results/"):
            continue
        out = dest / rel
        out.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(src, out)
    # Byte code checked against a hash of the source, not its time stamp: a mutant and
    # the restored original can have the same size and second, which a time-stamped .pyc
    # would take for unchanged. Python keeps the hash form when it recompiles a changed
    # file, so every test process may write byte code (and skip compiling the rest).
    import compileall
    import py_compile

    if (dest / "src").is_dir():
        compileall.compile_dir(dest / "src", quiet=2,
                               invalidation_mode=py_compile.PycInvalidationMode.CHECKED_HASH)
    return dest


# ----------------------------------------------------------------------------- samples
def sample_sizes(sizes: dict[str, tuple[str, int]], sample: float) -> dict[str, int]:
    """How many mutants a sample takes from each module (``sizes``: module -> (layer,
    mutants)): a fraction of every module for ``0 < sample < 1``, or ``sample`` mutants
    per layer for ``sample >= 1``, shared over the layer's modules in proportion to their
    sizes (largest remainder). Either way each layer's sample is stratified by module and
    self-weighting, so its pooled score estimates the layer's score without bias."""
    if not sample > 0:
        raise ValueError(f"a sample is a fraction in (0, 1) or a count >= 1, not {sample}")
    if sample < 1:
        return {m: min(n, round(sample * n)) for m, (_, n) in sizes.items()}
    out: dict[str, int] = {}
    layers = sorted({layer for layer, _ in sizes.values()})
    for layer in layers:
        mods = {m: n for m, (lay, n) in sizes.items() if lay == layer}
        total = sum(mods.values())
        want = min(total, int(sample))
        exact = {m: want * n / total if total else 0.0 for m, n in mods.items()}
        got = {m: int(x) for m, x in exact.items()}
        rest = sorted(mods, key=lambda m: (got[m] - exact[m], m))  # largest remainder first
        for m in rest[:want - sum(got.values())]:
            got[m] += 1
        out.update(got)
    return out


def _item_key(item) -> tuple:
    spec = item.mutations[0]
    return (spec.start_pos, spec.operator_name, spec.occurrence)


def sample_items(items: list, k: int, seed: int, module: str) -> list:
    """A seeded random sample of ``k`` of a module's mutants, uniform over its lines and
    operators: the same mutants in every session (cosmic-ray's job ids are random, so
    the items are ordered by position, operator and occurrence before drawing)."""
    import random

    ordered = sorted(items, key=_item_key)
    rng = random.Random(f"{seed}/{module}")
    return sorted(rng.sample(ordered, min(k, len(ordered))), key=_item_key)


# ----------------------------------------------------------------------------- sessions
def _prepare_session(target: ModuleTarget, root: Path, config: MutationConfig, results: Path,
                     log: Callable[[str], None]) -> Path:
    """The module's session, created or reset as its fingerprint requires."""
    from cosmic_ray.commands import init
    from cosmic_ray.work_db import WorkDB, use_db
    from cosmic_ray.work_item import TestOutcome, WorkerOutcome, WorkResult

    db_path, meta_path = session_paths(target, results)
    db_path.parent.mkdir(parents=True, exist_ok=True)
    new = fingerprint(target, root, config.operators)
    old = json.loads(meta_path.read_text()) if meta_path.exists() else {}
    fresh = not db_path.exists() or any(old.get(k) != new[k] for k in ("source", "operators"))
    if fresh:
        db_path.unlink(missing_ok=True)
        cwd = os.getcwd()
        os.chdir(root)  # the session stores the module path relative to the root
        try:
            with use_db(str(db_path), WorkDB.Mode.create) as db:
                init([target.source], db, {})
                keep = {it.job_id for it in mutable_items(
                    db.pending_work_items, config, (root / target.source).read_text())}
                skipped = [item.job_id for item in db.pending_work_items
                           if item.job_id not in keep]
                db.set_multiple_results(skipped, WorkResult(
                    output="operator not used, or in a type annotation",
                    worker_outcome=WorkerOutcome.SKIPPED))
                n = len(keep)
        finally:
            os.chdir(cwd)
        log(f"{target.module}: new session, {n} mutants")
        old = {}
    elif old.get("tests") != new["tests"] or old.get("test_args") != new["test_args"]:
        # the tests changed, the code did not: what was killed stays killed
        with use_db(str(db_path), WorkDB.Mode.open) as db:
            again = [item for item, result in db.completed_work_items
                     if result.test_outcome == TestOutcome.SURVIVED]
            _forget(db_path, [item.job_id for item in again])
        log(f"{target.module}: tests changed, {len(again)} survivors run again")
    meta = {**new, "timing": old.get("timing", {})}
    meta_path.write_text(json.dumps(meta, indent=1))
    return db_path


def _forget(db_path: Path, job_ids: list[str]) -> None:
    import sqlite3

    with sqlite3.connect(db_path) as con:
        con.executemany("DELETE FROM work_results WHERE job_id = ?", [(j,) for j in job_ids])


# ----------------------------------------------------------------------------- test runs
_EXIT_WRONG_COVDER = 70
_EXIT_NO_MUTANT = 71  # cosmic-ray made no mutant at this occurrence
_EXIT_NOT_WARM = 72  # the mutant cannot be applied to the warm import: run it fresh
_WARM_MARK = str(Path(tempfile.gettempdir()) / "covder-mutation-")


class _Events:
    """The mutant process's pytest plugin: keeps the selected tests in the given order
    (all of them, in pytest's order, if one is missing: the mutant changed what is
    collected) and reports each test's start and failures through a pipe."""

    def __init__(self, order: list[str] | None, fd: int) -> None:
        self.order = None if order is None else {n: i for i, n in enumerate(order)}
        self.fd = fd

    def _emit(self, kind: str, text: str = "") -> None:
        try:
            os.write(self.fd, f"{kind} {text}\n".encode())
        except OSError:
            pass

    def pytest_collection_modifyitems(self, session, config, items):
        if self.order is None:
            return
        if not set(self.order) <= {it.nodeid for it in items}:
            self._emit("M")
            return
        keep = sorted((it for it in items if it.nodeid in self.order),
                      key=lambda it: self.order[it.nodeid])
        config.hook.pytest_deselected(items=[it for it in items if it.nodeid not in self.order])
        items[:] = keep

    pytest_collection_modifyitems.trylast = True  # after conftest's and -m's

    def pytest_runtest_logstart(self, nodeid, location):
        self._emit("S", nodeid)

    def pytest_runtest_logreport(self, report):
        if report.failed:
            self._emit("F", report.nodeid)


def _child(root: Path, memory_gb: float, main: Callable[[], int],
           fresh: bool = True, forget: frozenset[str] = frozenset()) -> int:
    """In the forked process: with ``fresh``, forget the runner's covder (and the
    modules of the warm import, ``forget``) so that pytest imports the scratch copy's
    afresh; then ``main()`` (pytest)."""
    import builtins

    from cosmic_ray.exceptions import CosmicRayTestingException

    os.chdir(root)
    if memory_gb > 0:  # a mutant asking for a huge array fails instead of swapping the host
        import resource

        limit = int(memory_gb * 2**30)
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
    # what cosmic-ray's ExceptionReplacer writes in an except clause (so that a mutant
    # means "this handler never matches", not "a NameError when an exception comes")
    builtins.CosmicRayTestingException = CosmicRayTestingException
    sys.dont_write_bytecode = False  # hash-checked byte code: see scratch_copy
    os.environ["PYTHONDONTWRITEBYTECODE"] = "1"  # subprocesses: write nothing
    src = str(root / "src")
    os.environ["PYTHONPATH"] = src  # subprocesses (the CLI tests) import the copy too
    if fresh:
        sys.path[:] = [p for p in sys.path if not p.startswith(_WARM_MARK)]
        sys.path.insert(0, src)
        for name in [m for m in sys.modules
                     if m == "covder" or m.startswith("covder.") or m in forget]:
            del sys.modules[name]
        importlib.invalidate_caches()
    try:
        code = int(main())
        loaded = getattr(sys.modules.get("covder"), "__file__", None) or ""
        if not loaded.startswith(src):
            print(f"covder was imported from {loaded!r}, not from the scratch copy {src}")
            return _EXIT_WRONG_COVDER
        return code
    finally:
        sys.stdout.flush()
        sys.stderr.flush()


@dataclass
class _Job:
    """A mutant (or, with ``item`` None, a coverage run) and what its verdict needs."""

    target: ModuleTarget | None
    item: object = None
    diff: str = ""
    order: list[str] | None = None  # node ids, or None: the whole selection
    n_tests: int = 0
    timeouts: dict[str, float] = field(default_factory=dict)
    collect_timeout: float = 3600.0
    map_path: Path | None = None
    why: str = ""  # the selection: covered | import time | full
    test_args: tuple[str, ...] = ()
    warm: bool = False  # applied to the warm import (inplace) rather than a fresh one
    source: str = ""  # the module's unmutated source
    diff_path: Path | None = None


@dataclass
class _Slot:
    """One scratch copy of the tree and the test process running in it, if any."""

    root: Path
    pid: int = 0
    started: float = 0.0
    deadline: float = 0.0
    log: Path | None = None
    pipe: int = -1
    buffer: bytes = b""
    current: str = ""
    failed: str = ""
    fell_back: bool = False
    restore: tuple[Path, str] | None = None
    job: _Job | None = None
    cpu: float = 0.0  # CPU seconds of the last process (and the children it waited for)

    def start(self, job: _Job, target_fn) -> None:
        """Fork; the child runs ``target_fn(write_fd)`` and exits with its result."""
        fd, name = tempfile.mkstemp(prefix="mutant-", suffix=".log")
        self.log = Path(name)
        r, w = os.pipe()
        self.job, self.current, self.failed, self.fell_back, self.buffer = job, "", "", False, b""
        self.started = time.monotonic()
        self.deadline = self.started + job.collect_timeout
        pid = os.fork()
        if pid == 0:  # the test process
            code = 3
            try:
                os.setpgid(0, 0)
                os.close(r)
                os.dup2(fd, 1)
                os.dup2(fd, 2)
                code = target_fn(w)
            except BaseException:  # the runner's own failure, in the child: say what
                import traceback

                traceback.print_exc()
                sys.stderr.flush()
            finally:
                os._exit(code)
        os.close(fd)
        os.close(w)
        os.set_blocking(r, False)
        self.pid, self.pipe = pid, r

    def _read_events(self) -> None:
        while True:
            try:
                chunk = os.read(self.pipe, 65536)
            except BlockingIOError:
                return
            if not chunk:
                return
            self.buffer += chunk
            *lines, self.buffer = self.buffer.split(b"\n")
            for raw in lines:
                kind, _, text = raw.decode(errors="replace").partition(" ")
                if kind == "S":
                    self.current = text
                    limit = self.job.timeouts.get(text)
                    if limit is None:  # not in the map: the longest limit of any test
                        limit = max(self.job.timeouts.values(), default=self.job.collect_timeout)
                    self.deadline = time.monotonic() + limit
                elif kind == "F" and not self.failed:
                    self.failed = text
                elif kind == "M":
                    self.fell_back = True

    def poll(self) -> tuple[int | str | None, float]:
        """(exit code, "timeout", or None while running; seconds). A test past its time
        limit gets its process group killed."""
        self._read_events()
        elapsed = time.monotonic() - self.started
        pid, status, usage = os.wait4(self.pid, os.WNOHANG)
        if pid == 0:
            if time.monotonic() <= self.deadline:
                return None, elapsed
            self.kill()
            return "timeout", elapsed
        self._read_events()
        self._close()
        self.cpu = usage.ru_utime + usage.ru_stime
        return os.waitstatus_to_exitcode(status), elapsed

    def kill(self) -> None:
        try:
            os.killpg(self.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        _, _, usage = os.wait4(self.pid, 0)
        self.cpu = usage.ru_utime + usage.ru_stime
        self._close()

    def _close(self) -> None:
        if self.pipe >= 0:
            os.close(self.pipe)
            self.pipe = -1

    def output(self) -> str:
        text = self.log.read_text(errors="replace") if self.log else ""
        if self.log:
            self.log.unlink(missing_ok=True)
        return text[-_OUTPUT_CHARS:]


def _diff(path: str, before: str, after: str) -> str:
    return "".join(difflib.unified_diff(before.splitlines(True), after.splitlines(True),
                                        fromfile=path, tofile=path, n=0))


def _verdict(code: int | str, slot: _Slot, seconds: float):
    """(test outcome, worker outcome, the first line of the stored output)."""
    from cosmic_ray.work_item import TestOutcome, WorkerOutcome

    where = f" in {slot.current}" if slot.current else " before the first test"
    job = slot.job
    if code == "timeout":
        return (TestOutcome.KILLED, WorkerOutcome.NORMAL,
                f"[timeout{where}, {seconds:.1f} s]")
    if code < 0:
        name = signal.Signals(-code).name if -code in signal.Signals._value2member_map_ else code
        return TestOutcome.KILLED, WorkerOutcome.NORMAL, f"[crash {name}{where}, {seconds:.1f} s]"
    if code == 0:
        n = "all own" if job.order is None or slot.fell_back else str(job.n_tests)
        return (TestOutcome.SURVIVED, WorkerOutcome.NORMAL,
                f"[survived {n} tests ({job.why}), {seconds:.1f} s]")
    if code == 1:
        return (TestOutcome.KILLED, WorkerOutcome.NORMAL,
                f"[killed by {slot.failed or 'a failing test'}, {seconds:.1f} s]")
    if code == 2:  # the tests could not be collected: the mutant broke an import
        return (TestOutcome.KILLED, WorkerOutcome.NORMAL,
                f"[killed: collection error, {seconds:.1f} s]")
    return (TestOutcome.INCOMPETENT, WorkerOutcome.ABNORMAL,
            f"[error: pytest exit {code}, {seconds:.1f} s]")


def _map_path(test_args: tuple[str, ...], results: Path) -> Path:
    slug = hashlib.sha256("\n".join(test_args).encode()).hexdigest()[:12]
    name = "+".join(Path(a.split("::")[0]).stem for a in test_args)[:60]
    return results / "coverage" / f"{name}.{slug}.json"


def run_modules(targets: list[ModuleTarget], config: MutationConfig, root: Path,
                results: Path | None = None, jobs: int = 1, max_mutants: int | None = None,
                log: Callable[[str], None] = print, full: bool = False,
                warm: bool = True, sample: float | None = None, seed: int = 0) -> None:
    """Run every pending mutant of ``targets``, ``jobs`` test processes at a time, each in
    its own scratch copy; ``max_mutants`` bounds the mutants run per module (a pilot,
    spread evenly over the module); ``sample`` runs a seeded random sample instead
    (:func:`sample_sizes`: a fraction of each module, or a count per layer), the same
    mutants for the same ``seed`` in every session.

    By default a mutant runs against the tests of its module's own selection that
    execute its line (:mod:`covder.tools.mutation.coverage_map`), applied where it can
    be to a warm import of covder and the tests (:mod:`covder.tools.mutation.inplace`).
    ``full`` runs every mutant against the whole own selection in a fresh import (the
    slower way the selection is checked against); ``warm=False`` keeps the selection but
    imports every mutant afresh."""
    from threadpoolctl import threadpool_limits

    root = Path(root).resolve()
    results = (root / RESULTS_PATH) if results is None else Path(results)
    threadpool_limits(1)  # a forked process inherits no BLAS worker threads
    from importlib.metadata import entry_points

    # the pytest plugins too: every test process would import them again
    plugins = [e.value.split(":")[0] for e in entry_points(group="pytest11")]
    for name in [*config.preload, *plugins]:
        try:
            importlib.import_module(name)
        except ImportError:
            pass
    tmp = Path(tempfile.mkdtemp(prefix="covder-mutation-"))
    slots = [_Slot(scratch_copy(root, tmp / f"tree{i}")) for i in range(max(1, jobs))]
    try:
        with contextlib.ExitStack() as stack:
            sessions = {t.module: _prepare_session(t, root, config, results, log)
                        for t in targets}
            maps = _coverage_maps(targets, config, root, results, slots, log)
            hot = None
            if warm and not full:
                hot = stack.enter_context(_warm_import(targets, config, tmp / "warm", root,
                                                       log))
            _run_mutants(targets, config, results, slots, sessions, maps, stack,
                         max_mutants, full, hot, log, sample=sample, seed=seed)
    finally:
        for slot in slots:
            if slot.pid:
                slot.kill()
                slot.output()
            if slot.restore:
                slot.restore[0].write_text(slot.restore[1])
        shutil.rmtree(tmp, ignore_errors=True)


@dataclass
class _Warm:
    """The warm import: its tree, and the modules it added (a fresh test process
    forgets them)."""

    root: Path
    modules: frozenset[str]
    conftests: dict[str, object] = field(default_factory=dict)


class _Reuse:
    """A meta path finder giving back modules of the warm import that pytest would
    import again (it drops a top-level ``conftest`` from sys.modules before importing
    it, to tell one conftest.py from another): the same object, not executed again."""

    def __init__(self, modules: dict[str, object]) -> None:
        self.modules = modules

    def find_spec(self, fullname, path=None, target=None):
        module = self.modules.get(fullname)
        if module is None:
            return None
        return importlib.util.spec_from_loader(fullname, self, origin=module.__file__)

    def create_module(self, spec):
        return self.modules[spec.name]

    def exec_module(self, module):
        pass

    # as a pytest plugin: in front of pytest's assertion-rewriting finder, which pytest
    # puts first in sys.meta_path while it configures itself
    def pytest_load_initial_conftests(self, early_config, parser, args):
        sys.meta_path[:] = [self, *(f for f in sys.meta_path if f is not self)]

    pytest_load_initial_conftests.tryfirst = True


def _module_name(target: ModuleTarget) -> str:
    name = "covder." + target.module.removesuffix(".py").replace("/", ".")
    return name.removesuffix(".__init__")


@contextlib.contextmanager
def _warm_import(targets, config, dest: Path, root: Path, log):
    """In the runner: import covder from a scratch tree of its own and collect the
    selected modules' tests (pytest keeps the test modules imported), so that a mutant
    applied in place needs neither. Yields a :class:`_Warm`, or None if the collection
    fails (every mutant then runs fresh); restores the runner's modules afterwards."""
    import io

    import pytest

    warm_root = scratch_copy(root, dest)
    saved_modules, saved_path, cwd = dict(sys.modules), list(sys.path), os.getcwd()
    for name in [m for m in sys.modules if m == "covder" or m.startswith("covder.")]:
        del sys.modules[name]
    sys.path.insert(0, str(warm_root / "src"))
    importlib.invalidate_caches()
    files = sorted({a for t in targets for a in t.tests})
    buf = io.StringIO()
    t0 = time.monotonic()
    try:
        os.chdir(warm_root)
        with contextlib.redirect_stdout(buf), contextlib.redirect_stderr(buf):
            code = pytest.main([*config.pytest_args, "--collect-only", "-q", *files])
        for t in targets:
            importlib.import_module(_module_name(t))
        os.chdir(cwd)
        if code != 0:
            log(f"warm import: the collection failed (exit {code}); every mutant runs fresh"
                f"\n{buf.getvalue()[-1500:]}")
            yield None
        else:
            added = frozenset(n for n in sys.modules if n not in saved_modules
                              or sys.modules[n] is not saved_modules[n])
            log(f"warm import of covder and {len(files)} test file(s): "
                f"{time.monotonic() - t0:.1f} s")
            conftests = {n: sys.modules[n] for n in added
                         if n == "conftest" or n.endswith(".conftest")}
            yield _Warm(warm_root, added, conftests)
    finally:
        os.chdir(cwd)
        for name in [n for n in sys.modules if n not in saved_modules]:
            del sys.modules[name]
        sys.modules.update(saved_modules)
        sys.path[:] = saved_path
        importlib.invalidate_caches()


def _schedule(slots: list[_Slot], queue: list, launch, finish) -> None:
    """Run ``queue``'s jobs on the free slots: ``launch(slot, job)`` starts one (False:
    nothing to run), ``finish(slot, code, seconds)`` takes its result."""
    while queue or any(s.pid for s in slots):
        for slot in slots:
            if slot.pid:
                code, seconds = slot.poll()
                if code is None:
                    continue
                finish(slot, code, seconds)
                slot.pid, slot.job = 0, None
            while not slot.pid and queue:
                launch(slot, queue.pop(0))
        time.sleep(_POLL_S)


def _coverage_maps(targets, config, root, results, slots, log) -> dict:
    """The coverage map of every distinct own selection of ``targets``: reused while the
    sources and tests are unchanged, else recorded (the baseline run: it must pass)."""
    groups: dict[tuple[str, ...], list[ModuleTarget]] = {}
    for t in targets:
        groups.setdefault(t.tests, []).append(t)
    maps, todo = {}, []
    for test_args in groups:
        path = _map_path(test_args, results)
        key = cm.map_key(test_args, config.pytest_args, root)
        if path.exists():
            data = json.loads(path.read_text())
            if data.get("key") == key and data.get("exit_code") == 0:
                maps[test_args] = cm.CoverageMap(data)
                continue
        todo.append(_Job(None, map_path=path, test_args=test_args))
        todo[-1].diff = key  # carried to finish()
    failures = []

    def launch(slot, job):
        args = [*config.pytest_args, *job.test_args]
        job.map_path.parent.mkdir(parents=True, exist_ok=True)
        slot.start(job, lambda fd: _child(
            slot.root, config.memory_gb, lambda: cm.record(slot.root, args, job.map_path)))
        log(f"coverage of {' '.join(job.test_args)} (the unmutated baseline) ...")

    def finish(slot, code, seconds):
        job, out = slot.job, slot.output()
        names = ", ".join(t.module for t in groups[job.test_args])
        if code != 0 or not job.map_path.exists():
            failed = (json.loads(job.map_path.read_text()).get("failed", [])
                      if job.map_path.exists() else [])
            what = (f"{len(failed)} failing: {', '.join(failed)}" if failed
                    else f"pytest exit {code}")
            failures.append(f"{' '.join(job.test_args)} (the own tests of {names}): {what}"
                            f"\n{out[-1500:]}")
            job.map_path.unlink(missing_ok=True)
            return
        data = json.loads(job.map_path.read_text())
        data["key"], data["wall_seconds"] = job.diff, round(seconds, 1)
        job.map_path.write_text(json.dumps(data))
        maps[job.test_args] = cm.CoverageMap(data)
        log(f"  {' '.join(job.test_args)}: {len(data['tests'])} tests green, "
            f"{seconds:.0f} s under coverage")

    _schedule(slots, todo, launch, finish)
    if failures:
        raise RuntimeError("the tests fail on the unmutated code, so no mutant of these "
                           "modules is run (fix the tests, or leave the modules out with "
                           "LAYER= / MODULE=):\n" + "\n".join(failures))
    return maps


def _mutant_main(job: _Job, root: Path, fd: int, args: list[str],
                 reuse: dict | None = None) -> int:
    """In the test process: make the mutant, apply it (in place, or on disk for the
    fresh import), run the selected tests."""
    import cosmic_ray.plugins
    import pytest
    from cosmic_ray.mutating import mutate_code

    spec = job.item.mutations[0]
    operator = cosmic_ray.plugins.get_operator(spec.operator_name)(
        **(spec.operator_args or {}))
    mutated = mutate_code(job.source, operator, spec.occurrence)
    if mutated is None:
        return _EXIT_NO_MUTANT
    job.diff_path.write_text(_diff(str(spec.module_path), job.source, mutated))
    if job.warm:
        if not patch_module(sys.modules[_module_name(job.target)], mutated):
            return _EXIT_NOT_WARM
    else:
        (root / spec.module_path).write_text(mutated)
    plugins = [_Events(job.order, fd), *([_Reuse(reuse)] if job.warm and reuse else [])]
    return int(pytest.main(args, plugins=plugins))


def _run_mutants(targets, config, results, slots, sessions, maps, stack, max_mutants,
                 full, hot: _Warm | None, log, sample: float | None = None,
                 seed: int = 0) -> None:
    from cosmic_ray.work_db import WorkDB, use_db
    from cosmic_ray.work_item import TestOutcome, WorkerOutcome, WorkResult

    dbs = {m: stack.enter_context(use_db(str(p), WorkDB.Mode.open))
           for m, p in sessions.items()}
    stats = {t.module: {"run": 0, "not_covered": 0, "job_seconds": 0.0, "cpu_seconds": 0.0,
                        "killed": 0,
                        "survived": 0, "pending": 0, "warm": 0, "fresh": 0}
             for t in targets}
    queue: list[_Job] = []
    population = {t.module: mutable_items(dbs[t.module].work_items, config,
                                          (slots[0].root / t.source).read_text())
                  for t in targets}
    sizes = (sample_sizes({t.module: (t.layer, len(population[t.module])) for t in targets},
                          sample) if sample is not None else {})
    for target in targets:
        cmap = maps[target.tests]
        db = dbs[target.module]
        # in source order; cosmic-ray's job ids are random, so not them (a pilot's
        # sample is then the same in every session)
        mutable = {it.job_id for it in population[target.module]}
        pending = sorted((it for it in db.pending_work_items if it.job_id in mutable),
                         key=_item_key)
        if sample is not None:
            chosen = {it.job_id for it in sample_items(population[target.module],
                                                       sizes[target.module], seed,
                                                       target.module)}
            pending = [it for it in pending if it.job_id in chosen]
        if max_mutants is not None and max_mutants < len(pending):
            # a pilot: spread over the module (its first lines are imports and constants)
            step = len(pending) / max_mutants
            pending = [pending[int(i * step)] for i in range(max_mutants)]
        timeouts = {t["nodeid"]: config.timeout_factor * t["budget_seconds"]
                    + config.timeout_floor for t in cmap.tests}
        collect_timeout = config.timeout_factor * cmap.collect_seconds + config.timeout_floor
        source = (slots[0].root / target.source).read_text()
        st = stats[target.module]
        for item in pending:
            spec = item.mutations[0]
            if full:
                order, why, warm = None, "full", False
            else:
                sel = cmap.select(target.module, source, spec.start_pos[0], spec.end_pos[0])
                order, why = [cmap.tests[i]["nodeid"] for i in sel.tests], sel.why
                warm = sel.warm and hot is not None
                if not order:
                    db.set_result(item.job_id, WorkResult(
                        worker_outcome=WorkerOutcome.NORMAL,
                        test_outcome=TestOutcome.SURVIVED, diff=_mutant_diff(spec, source),
                        output="[not covered by its module's tests, 0.0 s]"))
                    st["not_covered"] += 1
                    st["survived"] += 1
                    continue
            queue.append(_Job(target, item, order=order, why=why, warm=warm, source=source,
                              n_tests=len(order) if order else len(cmap.tests),
                              timeouts=timeouts, collect_timeout=collect_timeout))
            st["pending"] += 1
        log(f"{target.module}: {len(pending)} mutants to run "
            f"({st['not_covered']} on lines no own test executes), own tests "
            f"{sum(t['seconds'] for t in cmap.tests):.1f} s under coverage")
    t0 = time.monotonic()

    def launch(slot, job):
        root = hot.root if job.warm else slot.root
        fd, name = tempfile.mkstemp(prefix="mutant-", suffix=".diff")
        os.close(fd)
        job.diff_path = Path(name)
        if not job.warm:
            slot.restore = (slot.root / job.item.mutations[0].module_path, job.source)
        args = [*config.pytest_args, *job.target.tests]
        forget = hot.modules if hot else frozenset()
        reuse = hot.conftests if hot else None
        slot.start(job, lambda fd: _child(root, config.memory_gb,
                                          lambda: _mutant_main(job, root, fd, args, reuse),
                                          fresh=not job.warm, forget=forget))

    def finish(slot, code, seconds):
        if slot.restore:
            path, original = slot.restore
            path.write_text(original)
            slot.restore = None
        job, out = slot.job, slot.output()
        diff = job.diff_path.read_text() if job.diff_path.exists() else ""
        job.diff_path.unlink(missing_ok=True)
        st = stats[job.target.module]
        if code == _EXIT_NOT_WARM:  # again, fresh
            job.warm = False
            queue.insert(0, job)
            return
        st["pending"] -= 1
        if code == _EXIT_NO_MUTANT:
            dbs[job.target.module].set_result(job.item.job_id, WorkResult(
                worker_outcome=WorkerOutcome.NO_TEST))
            return
        outcome, worker, head = _verdict(code, slot, seconds)
        dbs[job.target.module].set_result(job.item.job_id, WorkResult(
            worker_outcome=worker, test_outcome=outcome, diff=diff,
            output=f"{head}\n{out}"))
        st["run"] += 1
        st["warm" if job.warm else "fresh"] += 1
        st["job_seconds"] += seconds
        st["cpu_seconds"] += slot.cpu
        if worker == WorkerOutcome.NORMAL:
            st["killed" if outcome == TestOutcome.KILLED else "survived"] += 1
        done = st["run"]
        if done % 25 == 0 or not st["pending"]:
            log(f"  {job.target.module}: {done + st['not_covered']} done ({st['killed']} "
                f"killed, {st['survived']} survived, {time.monotonic() - t0:.0f} s)")

    _schedule(slots, queue, launch, finish)
    elapsed = time.monotonic() - t0
    for target in targets:
        st = stats[target.module]
        _, meta_path = session_paths(target, results)
        meta = json.loads(meta_path.read_text())
        timing = meta.get("timing", {})
        cmap = maps[target.tests]
        n = st["run"] + st["not_covered"]
        meta["timing"] = {
            "own_tests_s": round(sum(t["seconds"] for t in cmap.tests), 2),
            "mutants": timing.get("mutants", 0) + n,
            "mutants_run": timing.get("mutants_run", 0) + st["run"],
            "job_seconds": round(timing.get("job_seconds", 0.0) + st["job_seconds"], 1),
            # what a quiet machine would take (BLAS is single-threaded in the tests)
            "cpu_seconds": round(timing.get("cpu_seconds", 0.0) + st["cpu_seconds"], 1),
            "selection": "full" if full else "coverage",
        }
        meta_path.write_text(json.dumps(meta, indent=1))
        if n:
            log(f"{target.module}: {n} mutants, {st['run']} run ({st['warm']} in place, "
                f"{st['fresh']} fresh), {st['job_seconds']:.0f} job-seconds "
                f"({st['job_seconds'] / n:.2f} s a mutant; CPU {st['cpu_seconds'] / n:.2f} s)")
    log(f"all: {elapsed:.0f} s with {len(slots)} job(s)")


def _mutant_diff(spec, source: str) -> str:
    """The diff of a mutant that is not run (for the report)."""
    import cosmic_ray.plugins
    from cosmic_ray.mutating import mutate_code

    operator = cosmic_ray.plugins.get_operator(spec.operator_name)(**(spec.operator_args or {}))
    mutated = mutate_code(source, operator, spec.occurrence)
    return "" if mutated is None else _diff(str(spec.module_path), source, mutated)
