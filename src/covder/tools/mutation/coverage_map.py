"""Which of a module's own tests can see a mutant: coverage per test, with shared state.

A module's own test selection is run once, unmutated, under coverage.py (pinned) with
one coverage context per test. That run is the baseline (it must pass), records each
test's duration and maps every executed line of ``src/covder`` to the tests that
execute it. A mutant then runs only against the tests that execute its line, fastest
first, and a mutant on a line no own test executes is a survivor without running.

Executing a line is not the only way a test sees it: a value computed once and shared
carries the line's effect to tests that never run it. So the run records, besides the
tests, *shared nodes*: a non-function-scoped fixture (by name), a ``functools.cache`` /
``lru_cache`` entry (by function and arguments) and a ``functools.cached_property``
value (by object). Lines executed while a node is computed belong to the node, and a
test sees a node if it uses it (a fixture it requests, a cached call or property read
even when the value was already there) or uses a node that used it. The tracking
versions of ``functools.cache`` / ``lru_cache`` / ``cached_property`` are installed
only in this coverage run (before covder and the test files are imported afresh);
the mutant runs use the real ones. Lines executed at import time (a module's or class's
body: constants, default arguments, decorators) and anything computed during collection
are seen by every test; a test that starts a subprocess (which coverage does not follow
here) is run for every mutant of the module.

Not tracked: state an object caches in itself by hand (``if self._x is None: ...``)
and then hands to a later test through a shared node: the later test does not see the
line that filled it. ``run --full`` runs the whole own selection for every mutant; the
pilots (README) found the same verdicts either way.
"""

from __future__ import annotations

import ast
import functools
import hashlib
import json
import os
import threading
import time
from collections import deque
from dataclasses import dataclass
from pathlib import Path

__all__ = ["CoverageMap", "Tracer", "mutant_lines", "import_time_lines", "COLLECT"]

# the context of everything before the first test (imports, collection)
COLLECT = "@collect"
_FORMAT = 2


def _bits(indices) -> str:
    n = 0
    for i in indices:
        n |= 1 << i
    return format(n, "x")


# ----------------------------------------------------------------------------- recording
class Tracer:
    """In the coverage run's process: switches coverage contexts between tests and
    shared nodes, and records which node uses which.

    Context names: ``T:<nodeid>`` a test, ``F:<name>`` a fixture broader than a
    function, ``C:<function>#<hash of the arguments>`` a cached call, ``P:<property>#<id
    of the object>`` a cached property; :data:`COLLECT` before the first test."""

    def __init__(self, cov) -> None:
        self.cov = cov
        self.stack: list[str] = [COLLECT]
        self.uses: dict[str, set[str]] = {}
        self.seconds: dict[str, float] = {}
        self.tests: dict[str, dict] = {}  # nodeid -> {file, seconds, fixtures}
        self.spawning: set[str] = set()
        self.first_test_at: float | None = None
        self._main = threading.main_thread().ident
        cov.switch_context(COLLECT)

    # -- the node stack
    def _enter(self, node: str) -> bool:
        if threading.get_ident() != self._main:
            return False
        self.uses.setdefault(self.stack[-1], set()).add(node)
        self.stack.append(node)
        self.cov.switch_context(node)
        return True

    def _leave(self, node: str, started: float) -> None:
        self.stack.pop()
        self.seconds[node] = self.seconds.get(node, 0.0) + time.perf_counter() - started
        self.cov.switch_context(self.stack[-1])

    def call(self, node: str, fn, *args, **kwargs):
        started = time.perf_counter()
        if not self._enter(node):
            return fn(*args, **kwargs)
        try:
            return fn(*args, **kwargs)
        finally:
            self._leave(node, started)

    # -- the pytest hooks (the tracer is registered as a plugin)
    def pytest_runtest_logstart(self, nodeid, location):
        if self.first_test_at is None:
            self.first_test_at = time.perf_counter()
        self.stack = [f"T:{nodeid}"]
        self.cov.switch_context(self.stack[0])

    def pytest_runtest_setup(self, item):
        names = getattr(item, "fixturenames", ())
        self.tests[item.nodeid] = {"file": str(item.path), "seconds": 0.0,
                                   "fixtures": list(names)}
        self.uses.setdefault(f"T:{item.nodeid}", set()).update(f"F:{n}" for n in names)

    def pytest_runtest_logreport(self, report):
        entry = self.tests.setdefault(report.nodeid, {"file": "", "seconds": 0.0,
                                                      "fixtures": []})
        entry["seconds"] += report.duration
        if report.failed:
            entry["failed"] = True

    def pytest_runtest_logfinish(self, nodeid, location):
        self.stack = ["@between"]
        self.cov.switch_context("@between")

    # -- what tests start subprocesses
    def spawned(self) -> None:
        top = next((n for n in reversed(self.stack) if n.startswith("T:")), None)
        if top:
            self.spawning.add(top[2:])


def _fixture_hooks(tracer: Tracer):
    """A plugin timing and attributing non-function fixtures' setup (a hook wrapper, so
    the fixture's own code runs inside the node)."""
    import pytest

    class _Fixtures:
        @pytest.hookimpl(wrapper=True)
        def pytest_fixture_setup(self, fixturedef, request):
            if fixturedef.scope == "function" or threading.get_ident() != tracer._main:
                return (yield)
            node = f"F:{fixturedef.argname}"
            started = time.perf_counter()
            tracer.stack.append(node)
            tracer.cov.switch_context(node)
            try:
                return (yield)
            finally:
                tracer._leave(node, started)

    return _Fixtures()


def install_tracking(tracer: Tracer) -> None:
    """Replace functools' caches with versions that report to ``tracer`` (in the
    coverage run's process only; covder and the tests are imported after this)."""
    import subprocess

    real_lru, real_cached_property = functools.lru_cache, functools.cached_property

    def _track(cached):
        qual = f"{cached.__module__}.{cached.__qualname__}"

        @functools.wraps(cached)
        def wrapper(*args, **kwargs):
            try:
                key = hash((args, tuple(sorted(kwargs.items()))))
            except TypeError:  # unhashable: the cache raises it
                return cached(*args, **kwargs)
            return tracer.call(f"C:{qual}#{key:x}", cached, *args, **kwargs)

        for name in ("cache_info", "cache_clear", "cache_parameters"):
            if hasattr(cached, name):
                setattr(wrapper, name, getattr(cached, name))
        wrapper.__wrapped__ = cached.__wrapped__  # the uncached function, as functools has it
        return wrapper

    def lru_cache(maxsize=128, typed=False):
        if callable(maxsize) and not isinstance(maxsize, bool):  # used bare
            return _track(real_lru(128, typed)(maxsize))
        return lambda fn: _track(real_lru(maxsize, typed)(fn))

    def cache(fn):
        return _track(real_lru(None)(fn))

    class cached_property(real_cached_property):  # noqa: N801 (functools' name)
        # a data descriptor, so that every read (not only the first) is seen
        def __get__(self, instance, owner=None):
            if instance is None:
                return self
            node = f"P:{self.func.__qualname__}#{id(instance):x}"
            return tracer.call(node, self._value, instance)

        def _value(self, instance):
            d = instance.__dict__
            if self.attrname not in d:
                d[self.attrname] = self.func(instance)
            return d[self.attrname]

        def __set__(self, instance, value):
            instance.__dict__[self.attrname] = value

        def __delete__(self, instance):
            instance.__dict__.pop(self.attrname, None)

    functools.lru_cache, functools.cache = lru_cache, cache
    functools.cached_property = cached_property
    # a fixture asked for by name (request.getfixturevalue), not only by argument
    from _pytest.fixtures import FixtureRequest

    real_getfixturevalue = FixtureRequest.getfixturevalue

    def getfixturevalue(self, argname):
        tracer.uses.setdefault(tracer.stack[-1], set()).add(f"F:{argname}")
        return real_getfixturevalue(self, argname)

    FixtureRequest.getfixturevalue = getfixturevalue
    # a covder module's body runs in the context "I:<module>", whichever test imports it
    import importlib.machinery

    loader = importlib.machinery.SourceFileLoader
    real_exec = loader.exec_module

    def exec_module(self, module):
        if module.__name__ == "covder" or module.__name__.startswith("covder."):
            return tracer.call(f"I:{module.__name__}", real_exec, self, module)
        return real_exec(self, module)

    loader.exec_module = exec_module
    real_init = subprocess.Popen.__init__

    def popen_init(self, *args, **kwargs):
        tracer.spawned()
        real_init(self, *args, **kwargs)

    subprocess.Popen.__init__ = popen_init


def record(root: Path, pytest_args: list[str], out: Path) -> int:
    """In a forked process: run the tests under coverage with per-test contexts and write
    the map to ``out``; returns pytest's exit code."""
    import coverage
    import pytest

    started = time.perf_counter()
    cov = coverage.Coverage(data_file=None, source=[str(root / "src" / "covder")],
                            branch=False, config_file=False)
    cov.start()
    tracer = Tracer(cov)
    install_tracking(tracer)
    try:
        code = int(pytest.main(pytest_args, plugins=[tracer, _fixture_hooks(tracer)]))
    finally:
        cov.stop()
    data = cov.get_data()
    prefix = str(root / "src" / "covder") + os.sep
    tests = sorted(tracer.tests)
    index = {t: i for i, t in enumerate(tests)}
    # every node a test reaches through the nodes it uses
    reach: dict[str, set[int]] = {}
    for t in tests:
        seen, todo = set(), deque([f"T:{t}"])
        while todo:
            n = todo.popleft()
            if n in seen:
                continue
            seen.add(n)
            todo.extend(tracer.uses.get(n, ()))
        for n in seen:
            reach.setdefault(n, set()).add(index[t])
    everyone = set(range(len(tests)))
    imports = [n for n in set(tracer.uses) | set(tracer.seconds) if n.startswith("I:")]
    collect_seen, todo = set(), deque([COLLECT, "", *imports])
    while todo:
        n = todo.popleft()
        if n not in collect_seen:
            collect_seen.add(n)
            todo.extend(tracer.uses.get(n, ()))
    lines: dict[str, dict[str, str]] = {}
    at_import: dict[str, list[int]] = {}
    for path in data.measured_files():
        if not path.startswith(prefix):
            continue
        per_line: dict[str, str] = {}
        early: list[int] = []
        for lineno, contexts in (data.contexts_by_lineno(path) or {}).items():
            who: set[int] = set()
            for c in contexts:
                if c in collect_seen:
                    who = everyone
                    early.append(lineno)
                    break
                who |= reach.get(c, set())
            per_line[str(lineno)] = _bits(who)
        rel = path[len(prefix):].replace(os.sep, "/")
        lines[rel] = per_line
        at_import[rel] = sorted(early)
    node_seconds = {}
    for t in tests:
        own = tracer.tests[t]["seconds"]
        seen, todo = set(), deque(tracer.uses.get(f"T:{t}", ()))
        while todo:
            n = todo.popleft()
            if n not in seen:
                seen.add(n)
                todo.extend(tracer.uses.get(n, ()))
        node_seconds[t] = own + sum(tracer.seconds.get(n, 0.0) for n in seen)
    first = tracer.first_test_at or time.perf_counter()
    result = {
        "format": _FORMAT,
        "exit_code": code,
        "failed": [t for t in tests if tracer.tests[t].get("failed")],
        "collect_seconds": round(first - started, 3),
        "tests": [{"nodeid": t, "file": _rel(tracer.tests[t]["file"], root),
                   "seconds": round(tracer.tests[t]["seconds"], 4),
                   "budget_seconds": round(node_seconds[t], 4),
                   "spawns": t in tracer.spawning} for t in tests],
        "lines": lines,
        "import_lines": at_import,
    }
    tmp = out.with_suffix(".tmp")
    tmp.write_text(json.dumps(result))
    tmp.replace(out)
    return code


def _rel(path: str, root: Path) -> str:
    try:
        return str(Path(path).relative_to(root))
    except ValueError:
        return path


# ----------------------------------------------------------------------------- using
@functools.lru_cache(maxsize=64)
def import_time_lines(source: str) -> frozenset[int]:
    """The lines of ``source`` that run when the module is imported: everything outside
    a function body (module and class bodies, ``def`` lines with their defaults and
    decorators)."""
    tree = ast.parse(source)
    n = len(source.splitlines())
    inside = [False] * (n + 2)
    for node in ast.walk(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)):
            body = node.body if isinstance(node.body, list) else [node.body]
            start = body[0].lineno
            if isinstance(node, ast.Lambda):
                # a lambda on a module-level line: that line runs at import as well
                continue
            for i in range(start, (node.end_lineno or start) + 1):
                inside[i] = True
    return frozenset(i for i in range(1, n + 1) if not inside[i])


@functools.lru_cache(maxsize=64)
def _statements(source: str) -> dict[int, tuple[int, ...]]:
    """line -> every raw line of the (possibly multi-line) statement it belongs to."""
    from coverage.parser import PythonParser

    parser = PythonParser(text=source)
    parser.parse_source()
    groups: dict[int, list[int]] = {}
    for line in range(1, len(source.splitlines()) + 1):
        groups.setdefault(parser.first_line(line), []).append(line)
    return {line: tuple(g) for g in groups.values() for line in g}


def mutant_lines(source: str, start: int, end: int) -> tuple[int, ...]:
    """The raw lines whose execution runs a mutant spanning lines ``start``..``end``."""
    stmts = _statements(source)
    out: set[int] = set()
    for line in range(start, end + 1):
        out.update(stmts.get(line, (line,)))
    return tuple(sorted(out))


@functools.lru_cache(maxsize=64)
def _function_bodies(source: str) -> list[tuple[int, int]]:
    """(first, last) line of every function body in ``source``."""
    out = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            out.append((node.body[0].lineno, node.end_lineno or node.body[0].lineno))
    return out


@dataclass
class Selection:
    """The tests a mutant runs against (indices into :attr:`CoverageMap.tests`), why,
    and whether it may be applied to the warm import (:mod:`.inplace`)."""

    tests: list[int]
    why: str  # "covered" | "import time" | "not covered"
    warm: bool = False


class CoverageMap:
    """The recorded map of one test selection (see :func:`record`)."""

    def __init__(self, data: dict) -> None:
        self.data = data
        self.tests: list[dict] = data["tests"]
        self.spawning = [i for i, t in enumerate(self.tests) if t["spawns"]]
        self._by_speed = sorted(range(len(self.tests)),
                                key=lambda i: (self.tests[i]["seconds"], i))

    @classmethod
    def load(cls, path: Path) -> CoverageMap:
        return cls(json.loads(Path(path).read_text()))

    @property
    def collect_seconds(self) -> float:
        return float(self.data["collect_seconds"])

    def select(self, module: str, source: str, start: int, end: int) -> Selection:
        """The own tests that can see a mutant of ``module`` (``core/dec.py``) spanning
        lines ``start``..``end`` of ``source``: ordered fastest first within each test
        file, files in the order of their fastest selected test (a module-scoped
        fixture is then set up once per file).

        A line executed at import or collection time (by coverage, or statically
        outside any function body) selects every test; so does a test that starts a
        subprocess. ``warm`` is set when no function enclosing the mutant ran at
        import time and no selected test starts a subprocess."""
        per_line = self.data["lines"].get(module)
        if per_line is None:  # the module is never even imported
            return Selection(self._order(set(self.spawning)), "not covered")
        lines = mutant_lines(source, start, end)
        executed = [n for n in lines if str(n) in per_line]
        early = set(self.data.get("import_lines", {}).get(module, ()))
        if executed and (set(lines) & (import_time_lines(source) | early)):
            return Selection(self._order(set(range(len(self.tests)))), "import time")
        mask = 0
        for n in lines:
            mask |= int(per_line.get(str(n), "0"), 16)
        who = {i for i in range(len(self.tests)) if mask >> i & 1}
        if not who:
            return Selection(self._order(set(self.spawning)), "not covered")
        enclosing = [(a, b) for a, b in _function_bodies(source) if a <= start <= b]
        ran_early = any(a <= n <= b for a, b in enclosing for n in early)
        return Selection(self._order(who | set(self.spawning)), "covered",
                         warm=not ran_early and not self.spawning)

    def _order(self, who: set[int]) -> list[int]:
        files: dict[str, list[int]] = {}
        for i in self._by_speed:
            if i in who:
                files.setdefault(self.tests[i]["file"], []).append(i)
        return [i for f in files.values() for i in f]


def map_key(test_args: tuple[str, ...], pytest_args: tuple[str, ...], root: Path) -> str:
    """What a recorded map depends on: every source file of covder, the test files of
    the selection and conftest, the pytest arguments and coverage's version."""
    import coverage

    h = hashlib.sha256()
    h.update(json.dumps([_FORMAT, coverage.__version__, list(test_args),
                         list(pytest_args)]).encode())
    files = sorted((root / "src" / "covder").rglob("*.py"))
    files += [root / "tests" / "conftest.py"]
    files += sorted({root / a.split("::")[0] for a in test_args})
    for f in files:
        if f.is_file():
            h.update(str(f.relative_to(root)).encode())
            h.update(f.read_bytes())
    return h.hexdigest()[:20]
