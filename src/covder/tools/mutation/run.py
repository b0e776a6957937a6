"""Run the mutants of the selected modules against each module's own tests.

For every module: a cosmic-ray session (created once, reused while the module, its
tests and the operator list are unchanged; only the survivors are run again when just
the tests changed), a run of its tests on the unmutated code (it must pass: it sets
the time limit), then every pending mutant. Each mutant is written into a scratch copy
of the tree and its tests run in a forked process that imports the mutated covder
afresh; the checkout itself is never modified.
"""

from __future__ import annotations

import difflib
import hashlib
import importlib
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from covder.tools.mutation import (
    RESULTS_PATH,
    ModuleTarget,
    MutationConfig,
)

__all__ = ["scratch_copy", "run_modules", "session_paths", "fingerprint"]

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
    return dest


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
                used = set(config.operators)
                skipped = [item.job_id for item in db.pending_work_items
                           if item.mutations[0].operator_name not in used]
                db.set_multiple_results(skipped, WorkResult(
                    output="operator not used", worker_outcome=WorkerOutcome.SKIPPED))
                n = db.num_work_items - len(skipped)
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
@dataclass
class _Slot:
    """One scratch copy of the tree and the test process running in it, if any."""

    root: Path
    pid: int = 0
    started: float = 0.0
    timeout: float = 0.0
    log: Path | None = None
    restore: tuple[Path, str] | None = None
    job: tuple | None = None

    def start(self, pytest_args: list[str], timeout: float) -> None:
        fd, name = tempfile.mkstemp(prefix="mutant-", suffix=".log")
        self.log = Path(name)
        self.timeout, self.started = timeout, time.monotonic()
        pid = os.fork()
        if pid == 0:  # the test process
            code = 3
            try:
                os.setpgid(0, 0)
                os.dup2(fd, 1)
                os.dup2(fd, 2)
                code = _child(self.root, pytest_args)
            finally:
                os._exit(code)
        os.close(fd)
        self.pid = pid

    def poll(self) -> tuple[int | None, float]:
        """(exit code or None while running, seconds); a run past its time kills the
        process group and counts as exit code -9."""
        elapsed = time.monotonic() - self.started
        pid, status = os.waitpid(self.pid, os.WNOHANG)
        if pid == 0:
            if elapsed <= self.timeout:
                return None, elapsed
            try:
                os.killpg(self.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            os.waitpid(self.pid, 0)
            return -9, elapsed
        return os.waitstatus_to_exitcode(status), elapsed

    def output(self) -> str:
        text = self.log.read_text(errors="replace") if self.log else ""
        if self.log:
            self.log.unlink(missing_ok=True)
        return text[-_OUTPUT_CHARS:]


def _child(root: Path, pytest_args: list[str]) -> int:
    """In the forked process: forget the runner's covder, import the scratch copy's."""
    import pytest

    os.chdir(root)
    sys.dont_write_bytecode = True
    os.environ["PYTHONDONTWRITEBYTECODE"] = "1"
    src = str(root / "src")
    os.environ["PYTHONPATH"] = src  # subprocesses (the CLI tests) import the copy too
    sys.path.insert(0, src)
    for name in [m for m in sys.modules if m == "covder" or m.startswith("covder.")]:
        del sys.modules[name]
    importlib.invalidate_caches()
    try:
        code = int(pytest.main(pytest_args))
        loaded = getattr(sys.modules.get("covder"), "__file__", None) or ""
        if not loaded.startswith(src):
            print(f"covder was imported from {loaded!r}, not from the scratch copy {src}")
            return 4
        return code
    finally:
        sys.stdout.flush()
        sys.stderr.flush()


def _baseline(slot: _Slot, args: list[str], target: ModuleTarget) -> float:
    slot.start(args, timeout=3600.0)
    while (result := slot.poll())[0] is None:
        time.sleep(_POLL_S)
    code, seconds = result
    slot.pid = 0
    out = slot.output()
    if code != 0:
        raise RuntimeError(f"{target.module}: its tests fail on the unmutated code "
                           f"(exit {code}); fix them first:\n{out}")
    return seconds


def _diff(path: str, before: str, after: str) -> str:
    return "".join(difflib.unified_diff(before.splitlines(True), after.splitlines(True),
                                        fromfile=path, tofile=path, n=0))


def run_modules(targets: list[ModuleTarget], config: MutationConfig, root: Path,
                results: Path | None = None, jobs: int = 1, max_mutants: int | None = None,
                log: Callable[[str], None] = print) -> None:
    """Run every pending mutant of ``targets``, ``jobs`` test processes at a time, each in
    its own scratch copy; ``max_mutants`` bounds the mutants run per module (a pilot)."""
    import cosmic_ray.plugins
    from cosmic_ray.mutating import mutate_code
    from cosmic_ray.work_db import WorkDB, use_db
    from cosmic_ray.work_item import TestOutcome, WorkerOutcome, WorkResult
    from threadpoolctl import threadpool_limits

    root = Path(root).resolve()
    results = (root / RESULTS_PATH) if results is None else Path(results)
    threadpool_limits(1)  # a forked process inherits no BLAS worker threads
    for name in config.preload:
        try:
            importlib.import_module(name)
        except ImportError:
            pass
    tmp = Path(tempfile.mkdtemp(prefix="covder-mutation-"))
    slots = [_Slot(scratch_copy(root, tmp / f"tree{i}")) for i in range(max(1, jobs))]
    try:
        for target in targets:
            db_path = _prepare_session(target, root, config, results, log)
            args = [*config.pytest_args, *target.tests]
            base = _baseline(slots[0], args, target)
            timeout = config.timeout_factor * base + config.timeout_floor
            with use_db(str(db_path), WorkDB.Mode.open) as db:
                pending = list(db.pending_work_items)
            pending.sort(key=lambda item: (item.mutations[0].start_pos, item.job_id))
            if max_mutants is not None:
                pending = pending[:max_mutants]
            log(f"{target.module}: tests {base:.1f} s unmutated, {len(pending)} mutants to "
                f"run (limit {timeout:.0f} s each)")
            t0, counts = time.monotonic(), {"killed": 0, "survived": 0}
            done = 0
            queue = list(pending)
            with use_db(str(db_path), WorkDB.Mode.open) as db:
                while queue or any(s.pid for s in slots):
                    for slot in slots:
                        if slot.pid:
                            code, seconds = slot.poll()
                            if code is None:
                                continue
                            path, original = slot.restore
                            path.write_text(original)
                            item, diff = slot.job
                            out = slot.output()
                            outcome = TestOutcome.SURVIVED if code == 0 else TestOutcome.KILLED
                            note = "timeout" if code == -9 else f"exit {code}"
                            db.set_result(item.job_id, WorkResult(
                                worker_outcome=WorkerOutcome.NORMAL, test_outcome=outcome,
                                diff=diff, output=f"[{note}, {seconds:.1f} s]\n{out}"))
                            counts["survived" if code == 0 else "killed"] += 1
                            slot.pid, slot.restore, slot.job = 0, None, None
                            done += 1
                            if done % 25 == 0 or not queue:
                                log(f"  {target.module}: {done}/{len(pending)} "
                                    f"({counts['killed']} killed, {counts['survived']} "
                                    f"survived, {time.monotonic() - t0:.0f} s)")
                        while not slot.pid and queue:
                            item = queue.pop(0)
                            spec = item.mutations[0]
                            operator = cosmic_ray.plugins.get_operator(spec.operator_name)(
                                **(spec.operator_args or {}))
                            path = slot.root / spec.module_path
                            original = path.read_text()
                            mutated = mutate_code(original, operator, spec.occurrence)
                            if mutated is None:
                                db.set_result(item.job_id, WorkResult(
                                    worker_outcome=WorkerOutcome.NO_TEST))
                                continue
                            path.write_text(mutated)
                            slot.restore = (path, original)
                            slot.job = (item, _diff(str(spec.module_path), original, mutated))
                            slot.start(args, timeout)
                    time.sleep(_POLL_S)
            elapsed = time.monotonic() - t0
            _, meta_path = session_paths(target, results)
            meta = json.loads(meta_path.read_text())
            timing = meta.get("timing", {})
            meta["timing"] = {
                "baseline_s": round(base, 2),
                "mutants_run": timing.get("mutants_run", 0) + done,
                "seconds": round(timing.get("seconds", 0.0) + elapsed, 1),
                "jobs": len(slots),
            }
            meta_path.write_text(json.dumps(meta, indent=1))
            if done:
                log(f"{target.module}: {done} mutants in {elapsed:.0f} s "
                    f"({elapsed / done:.1f} s each with {len(slots)} job(s))")
    finally:
        for slot in slots:
            if slot.pid:
                try:
                    os.killpg(slot.pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
                os.waitpid(slot.pid, 0)
                slot.output()
            if slot.restore:
                slot.restore[0].write_text(slot.restore[1])
        shutil.rmtree(tmp, ignore_errors=True)
