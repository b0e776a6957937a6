"""covder.tools.mutation (make mutation): the module map, a whole run on a tiny package
in a scratch git tree (sessions, the forked test processes, resuming, survivors rerun
when the tests change) and the report with its annotations."""

from __future__ import annotations

import csv
import importlib.util
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

pytest.importorskip("cosmic_ray")

from covder.tools import mutation  # noqa: E402
from covder.tools.mutation import report  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]

TINY = '''\
def area(a, b):
    return a * b / 2


def clamp(x):
    if x > 1:
        return 1
    return x
'''

TINY_TEST = '''\
from covder.core.tiny import area


def test_area():
    assert area(3.0, 4.0) == 6.0
'''

def _config(module: str, operators: list[str], factor: float, floor: float) -> str:
    """A modules.toml for a one-module scratch repository."""
    name = module.removeprefix("core/").removesuffix(".py")
    return textwrap.dedent(f'''\
        [targets]
        core = 0.9

        [run]
        pytest_args = ["-x", "-q", "-p", "no:cacheprovider", "-p", "no:hypothesispytest",
                       "-o", "addopts="]
        timeout_factor = {factor}
        timeout_floor = {floor}
        preload = ["pytest"]

        [operators]
        use = {operators!r}

        [modules.core]
        "{module}" = ["tests/test_{name}.py"]
        ''').replace("'", '"')


CONFIG = _config("core/tiny.py", [
    "core/ReplaceBinaryOperator_Mul_Div", "core/ReplaceBinaryOperator_Div_Mul",
    "core/ReplaceComparisonOperator_Gt_GtE", "core/NumberReplacer"], 3.0, 20.0)


TOY = '''\
import functools
import os
import signal

LIMIT = 5 * 2


def count_up(x):
    while x < LIMIT:
        x = x + 1
    return x


def checked(x):
    if x > 0:
        return x
    os.kill(os.getpid(), signal.SIGSEGV)


@functools.cache
def table():
    return [i * 3 for i in range(3)]


def fresh_table():
    return table.__wrapped__()  # the uncached function


class Box:
    def __init__(self, w):
        self.w = w

    @functools.cached_property
    def doubled(self):
        return self.w * 2


def unused(x):
    return x * 2
'''

TOY_TEST = '''\
import pytest

from covder.core.toy import Box, checked, count_up, fresh_table, table


@pytest.fixture(scope="module")
def box():
    return Box(3)


def test_count_up():
    assert count_up(0) == 10


def test_checked():
    assert checked(2) == 2


def test_table_has_three_rows():  # the first to call table(): its length only
    assert len(table()) == 3


def test_table_values():  # a cache hit: the values computed for the test above
    assert table() == [0, 3, 6]
    assert fresh_table() is not table()


def test_box_is_positive(box):  # computes the cached property
    assert box.doubled > 0


def test_box_doubled(box):  # reads it
    assert box.doubled == 6
'''

TOY_CONFIG = _config("core/toy.py", [
    "core/ReplaceBinaryOperator_Mul_Div", "core/ReplaceBinaryOperator_Add_Sub",
    "core/AddNot"], 10.0, 5.0)


def test_the_repository_map_names_existing_modules_and_tests():
    config = mutation.load_config(ROOT)
    assert {"core", "reduced", "apps"} <= set(config.targets)
    assert config.targets["core"] == config.targets["reduced"] == 0.9
    assert config.targets["apps"] == 0.8
    for t in config.modules:
        assert t.source.is_relative_to("src/covder") and (ROOT / t.source).is_file(), t
        for arg in t.tests:
            assert (ROOT / arg.split("::")[0]).is_file(), (t.module, arg)
    from cosmic_ray.plugins import operator_names

    assert set(config.operators) <= set(operator_names())
    # every module of the three layers is mapped (package __init__ files of aliases aside)
    mapped = {t.module for t in config.modules}
    for layer in ("core", "reduced", "apps"):
        for path in (ROOT / "src/covder" / layer).rglob("*.py"):
            rel = str(path.relative_to(ROOT / "src/covder"))
            if path.name != "__init__.py" or rel == "reduced/eigensolver/__init__.py":
                assert rel in mapped, rel


def test_select_by_layer_and_module():
    config = mutation.load_config(ROOT)
    core = config.select(["core"])
    assert core and {t.layer for t in core} == {"core"}
    assert [t.module for t in config.select(modules=["covder.core.dec"])] == ["core/dec.py"]
    assert [t.module for t in config.select(modules=["src/covder/core/dec.py"])] == [
        "core/dec.py"]
    assert {t.layer for t in config.select()} == set(config.targets)
    with pytest.raises(ValueError, match="core/nope.py"):
        config.select(modules=["core/nope.py"])
    with pytest.raises(ValueError, match="unknown layer"):
        config.select(["nope"])


def test_a_sample_is_seeded_stratified_and_self_weighting():
    from types import SimpleNamespace

    from covder.tools.mutation.run import sample_items, sample_sizes

    sizes = {"core/a.py": ("core", 100), "core/b.py": ("core", 33), "apps/c.py": ("apps", 7)}
    # a count per layer, shared by module size (largest remainder), never more than there is
    assert sample_sizes(sizes, 50) == {"core/a.py": 38, "core/b.py": 12, "apps/c.py": 7}
    # a fraction of every module
    assert sample_sizes(sizes, 0.1) == {"core/a.py": 10, "core/b.py": 3, "apps/c.py": 1}
    with pytest.raises(ValueError, match="fraction"):
        sample_sizes(sizes, 0)

    def item(line, op, occ):
        spec = SimpleNamespace(start_pos=(line, 0), operator_name=op, occurrence=occ)
        return SimpleNamespace(mutations=[spec], job_id=f"{line}-{op}-{occ}")

    items = [item(line, op, occ) for line in range(1, 41) for op in ("Add", "Not")
             for occ in range(2)]
    first = sample_items(items, 30, 0, "core/a.py")
    # the same mutants whatever order the session lists them in (job ids are random)
    assert [i.job_id for i in sample_items(items[::-1], 30, 0, "core/a.py")] == [
        i.job_id for i in first]
    assert len({i.job_id for i in first}) == 30
    other = sample_items(items, 30, 1, "core/a.py")
    assert {i.job_id for i in other} != {i.job_id for i in first}
    # random over lines and operators: not the first 30 in source order
    assert max(i.mutations[0].start_pos[0] for i in first) > 30
    assert {i.mutations[0].operator_name for i in first} == {"Add", "Not"}


ANNOTATED = """\
from __future__ import annotations


def f(x: int | None = None, *, y: tuple[int, 2] = (1,)) -> list[int | None]:
    z: dict[str, 3] = {}
    if x is None:
        return [y[0] + 1, z]
    return [x - 2]
"""


def test_mutants_in_type_annotations_are_not_made(tmp_path, monkeypatch):
    """cosmic-ray mutates annotations too (the 2 and 3, the |, ...): none is kept, every
    mutant of the code is (the default (1,), the body)."""
    from cosmic_ray.commands import init
    from cosmic_ray.work_db import WorkDB, use_db

    (tmp_path / "m.py").write_text(ANNOTATED)
    monkeypatch.chdir(tmp_path)
    config = mutation.load_config(ROOT)
    lines = ANNOTATED.splitlines()
    # the annotations' columns, found as text (not through the ast)
    spans = [(ln, lines[ln - 1].find(t), lines[ln - 1].find(t) + len(t)) for ln, t in (
        (4, "int | None"), (4, "tuple[int, 2]"), (4, "list[int | None]"),
        (5, "dict[str, 3]"))]
    with use_db(str(tmp_path / "s.sqlite"), WorkDB.Mode.create) as db:
        init([Path("m.py")], db, {})
        items = [it for it in db.work_items
                 if it.mutations[0].operator_name in config.operators]
        kept = {it.job_id for it in mutation.mutable_items(items, config, ANNOTATED)}

    def annotated(item) -> bool:
        line, col = item.mutations[0].start_pos
        return any(line == ln and a <= col < b for ln, a, b in spans)

    assert {it.job_id for it in items if not annotated(it)} == kept
    assert sum(map(annotated, items)) >= 4 and len(kept) >= 6
    # without the future import the annotations are evaluated: all kept
    plain = ANNOTATED.split("\n", 2)[2]
    assert mutation.annotation_spans(plain) == []


def test_the_standard_score_leaves_equivalent_mutants_out():
    cfg = mutation.load_config(ROOT)
    (target,) = cfg.select(modules=["core/dec.py"])

    def mutant(status, reason=""):
        return report.Mutant("core", "core/dec.py", 1, "op", status, "a", "b", "", "id",
                             reason=reason)

    s = report.ModuleSummary(target, [mutant("killed")] * 8 + [
        mutant("survived", "equivalent: the same bits"), mutant("survived", "open"),
        mutant("survived", "test added: tests/x.py::y")])
    row = report.scores([s])["core"]
    assert (row["killed"], row["survived"], row["equivalent"]) == (8, 3, 1)
    assert row["score"] == pytest.approx(8 / 11) and row["standard"] == pytest.approx(0.8)
    assert row["standard_ci"] == report.wilson_interval(8, 10)
    assert "| equivalent |" in report.markdown([s], cfg, ROOT)


def test_a_sample_per_layer_is_parsed():
    assert report.parse_sample("300") == 300.0
    assert report.parse_sample("core=300, apps=0.1") == {"core": 300.0, "apps": 0.1}
    assert report.parse_sample(None) is None
    assert report.parse_sample({"core": 3.0}) == {"core": 3.0}


def test_the_wilson_interval():
    lo, hi = report.wilson_interval(90, 100)
    assert (round(lo, 3), round(hi, 3)) == (0.826, 0.945)
    assert round(report.wilson_interval(10, 10)[1], 12) == 1.0
    assert report.wilson_interval(0, 0) is None


@pytest.fixture
def tiny_repo(tmp_path):
    root = tmp_path / "repo"
    for rel, text in {"src/covder/__init__.py": "", "src/covder/core/__init__.py": "",
                      "src/covder/core/tiny.py": TINY, "tests/test_tiny.py": TINY_TEST,
                      "tests/mutation/modules.toml": CONFIG}.items():
        (root / rel).parent.mkdir(parents=True, exist_ok=True)
        (root / rel).write_text(text)
    subprocess.run(["git", "init", "-q"], cwd=root, check=True)
    return root


def _run(root: Path, *args: str, check: bool = True) -> subprocess.CompletedProcess:
    """``python -m covder.tools.mutation ARGS`` on a scratch repository (its own process:
    the runner imports that repository's covder and collects its tests)."""
    out = subprocess.run([sys.executable, "-m", "covder.tools.mutation", "--root", str(root),
                          *args], capture_output=True, text=True, timeout=600)
    if check:
        assert out.returncode == 0, out.stdout + out.stderr
    return out


@pytest.mark.slow  # ~25 forked pytest runs: 5 s of CPU, 18-48 s on a loaded machine
def test_a_run_on_a_tiny_package(tiny_repo):
    root = tiny_repo
    config = mutation.load_config(root)
    _run(root, "run")
    # the whole own selection, imported afresh: the same verdicts
    _run(root, "run", "--full", "--results", str(root / "results/full"))
    same = _run(root, "compare", str(root / "results/mutation"), str(root / "results/full"))
    assert "| core/tiny.py | 9 | 4 | 4 | 0 |" in same.stdout
    plan = _run(root, "plan").stdout  # the rate measured by the first run
    assert "core/tiny.py" in plan and "(measured)" in plan
    assert (root / "src/covder/core/tiny.py").read_text() == TINY  # the checkout untouched
    summaries = report.write_report(config, root)
    (s,) = summaries
    got = {(m.line, m.operator, m.mutated): m.status for m in s.mutants}
    # area's * and / and the 2 are caught by test_area; clamp has no test: all survive
    assert got[(2, "ReplaceBinaryOperator_Mul_Div", "return a / b / 2")] == "killed"
    assert got[(2, "ReplaceBinaryOperator_Div_Mul", "return a * b * 2")] == "killed"
    assert got[(6, "ReplaceComparisonOperator_Gt_GtE", "if x >= 1:")] == "survived"
    assert {st for (line, _, _), st in got.items() if line >= 6} == {"survived"}
    assert {st for (line, _, _), st in got.items() if line == 2} == {"killed"}
    n_killed = sum(st == "killed" for st in got.values())
    assert report.scores(summaries)["core"]["score"] == pytest.approx(n_killed / len(got))
    rows = list(csv.DictReader((root / "results/mutation/report.csv").open()))
    assert len(rows) == len(got) and {r["module"] for r in rows} == {"core/tiny.py"}
    md = (root / "results/mutation/report.md").read_text()
    assert "src/covder/core/tiny.py:6" in md and "not covered by its module's tests" in md

    # annotations: rows for the survivors, a reason given to one of them
    path = root / mutation.ANNOTATIONS_PATH
    assert report.add_annotation_rows(summaries, path) == sum(
        st == "survived" for st in got.values())
    assert report.add_annotation_rows(summaries, path) == 0  # already listed
    text = path.read_text().replace(",if x >= 1:,,", ",if x >= 1:,equivalent: by hand,", 1)
    path.write_text(text)
    (s,) = report.write_report(config, root)
    reasons = {m.mutated: m.reason for m in s.mutants if m.line == 6}
    assert reasons["if x >= 1:"] == "equivalent: by hand"
    row = report.scores([s])["core"]
    assert row["equivalent"] == 1 and row["standard"] == pytest.approx(
        n_killed / (len(got) - 1))

    # a rerun finds nothing pending; a new test reruns only the survivors
    lines = _run(root, "run").stdout.splitlines()
    assert any("0 mutants to run" in ln for ln in lines)
    (root / "tests/test_tiny.py").write_text(TINY_TEST + textwrap.dedent('''
        from covder.core.tiny import clamp


        def test_clamp():
            assert clamp(1) == 1 and clamp(2) == 1 and clamp(0.5) == 0.5
        '''))
    lines = _run(root, "run").stdout.splitlines()
    n_survived = sum(st == "survived" for st in got.values())
    assert any(f"{n_survived} survivors run again" in ln for ln in lines)
    (s,) = report.collect(config, root)
    after = {(m.line, m.operator, m.mutated): m.status for m in s.mutants}
    assert after[(6, "ReplaceComparisonOperator_Gt_GtE", "if x >= 1:")] == "survived"
    assert after[(7, "NumberReplacer", "return 2")] == "killed"
    assert all(after[k] == "killed" for k, v in got.items() if v == "killed")


@pytest.fixture
def toy_repo(tmp_path):
    root = tmp_path / "toy"
    for rel, text in {"src/covder/__init__.py": "", "src/covder/core/__init__.py": "",
                      "src/covder/core/toy.py": TOY, "tests/test_toy.py": TOY_TEST,
                      "tests/mutation/modules.toml": TOY_CONFIG}.items():
        (root / rel).parent.mkdir(parents=True, exist_ok=True)
        (root / rel).write_text(text)
    subprocess.run(["git", "init", "-q"], cwd=root, check=True)
    return root


def _verdicts(root: Path, results: str = "results/mutation") -> dict[tuple, tuple[str, str]]:
    config = mutation.load_config(root)
    (s,) = report.collect(config, root, root / results)
    return {(m.line, m.operator, m.mutated): (m.status, m.detail) for m in s.mutants}


def test_verdicts_with_the_coverage_selection(toy_repo):
    out = _run(toy_repo, "run").stdout
    assert "6 tests green" in out and "(1 on lines no own test executes)" in out
    got = _verdicts(toy_repo)
    status = {k: v[0] for k, v in got.items()}
    assert len(got) == 7
    endless = got[(10, "ReplaceBinaryOperator_Add_Sub", "x = x - 1")]
    assert endless[0] == "timeout" and "in tests/test_toy.py::test_count_up" in endless[1]
    crash = got[(15, "AddNot", "if not x > 0:")]
    assert crash[0] == "crash" and "SIGSEGV" in crash[1]  # a segfault in the test process
    # computed by the test that checks only the length; caught by the cache hit after it
    assert got[(22, "ReplaceBinaryOperator_Mul_Div", "return [i / 3 for i in range(3)]")] == (
        "killed", "killed by tests/test_toy.py::test_table_values")
    assert got[(35, "ReplaceBinaryOperator_Mul_Div", "return self.w / 2")] == (
        "killed", "killed by tests/test_toy.py::test_box_doubled")  # the cached property
    assert status[(9, "AddNot", "while not x < LIMIT:")] == "killed"
    assert status[(5, "ReplaceBinaryOperator_Mul_Div", "LIMIT = 5 / 2")] == "killed"  # import
    assert got[(39, "ReplaceBinaryOperator_Mul_Div", "return x / 2")] == (
        "survived", "not covered by its module's tests")
    md = (toy_repo / "results/mutation/report.md").read_text()
    assert "not covered by its module's tests" in md
    assert report.scores(report.collect(mutation.load_config(toy_repo), toy_repo))[
        "core"]["killed"] == sum(v in report.KILLED for v in status.values())


def test_failing_tests_stop_the_run(tiny_repo):
    (tiny_repo / "tests/test_tiny.py").write_text(TINY_TEST.replace("6.0", "7.0"))
    out = _run(tiny_repo, "run", check=False)
    assert out.returncode == 1
    assert "the tests fail on the unmutated code, so no mutant" in out.stderr
    assert "tests/test_tiny.py::test_area" in out.stderr  # which test
    assert not (tiny_repo / "results/mutation/report.md").exists()  # nothing was mutated


def test_stock_cosmic_ray_config():
    from covder.tools.mutation.plan import cosmic_ray_config

    config = mutation.load_config(ROOT)
    (t,) = config.select(modules=["core/dec.py"])
    text = cosmic_ray_config(t, config)
    import tomllib

    data = tomllib.loads(text)
    assert data["cosmic-ray"]["module-path"] == "src/covder/core/dec.py"
    assert data["cosmic-ray"]["test-command"].endswith("tests/test_dec.py")
    excluded = data["cosmic-ray"]["filters"]["operators-filter"]["exclude-operators"]
    assert "^core/ReplaceBinaryOperator_Add_Sub$" not in excluded
    assert "^core/ReplaceBinaryOperator_Add_Mod$" in excluded


# ----------------------------------------------------------------------------- selection
def _map(lines, import_lines=None, spawns=()):
    from covder.tools.mutation.coverage_map import CoverageMap

    tests = [{"nodeid": f"tests/test_{f}.py::t{i}", "file": f"tests/test_{f}.py",
              "seconds": s, "budget_seconds": s, "spawns": i in spawns}
             for i, (f, s) in enumerate([("a", 3.0), ("a", 1.0), ("b", 2.0), ("a", 0.5)])]
    bits = {str(n): format(sum(1 << i for i in who), "x") for n, who in lines.items()}
    return CoverageMap({"tests": tests, "collect_seconds": 1.0,
                        "lines": {"core/m.py": bits},
                        "import_lines": {"core/m.py": import_lines or []}})


SOURCE = '''\
LIMIT = 3


def f(x):
    y = (x +
         LIMIT)
    return y


def g(x):
    return -x
'''


def test_the_selection_follows_the_lines_each_test_executes():
    from covder.tools.mutation.coverage_map import import_time_lines, mutant_lines

    assert import_time_lines(SOURCE) == {1, 2, 3, 4, 8, 9, 10}  # not the bodies
    assert mutant_lines(SOURCE, 6, 6) == (5, 6)  # a statement spans both lines
    m = _map({1: {0, 1, 2, 3}, 4: {0, 1, 2, 3}, 5: {0, 3, 2}, 7: {0, 3, 2}, 10: {0, 1, 2, 3}})
    s = m.select("core/m.py", SOURCE, 6, 6)
    # test 1 does not run f; fastest first within a file, files by their fastest test
    assert (s.why, s.tests, s.warm) == ("covered", [3, 0, 2], True)
    assert m.select("core/m.py", SOURCE, 11, 11).why == "not covered"  # g never runs
    assert m.select("core/m.py", SOURCE, 11, 11).tests == []
    s = m.select("core/m.py", SOURCE, 1, 1)  # a constant: every test, imported afresh
    assert (s.why, sorted(s.tests), s.warm) == ("import time", [0, 1, 2, 3], False)
    assert m.select("core/other.py", SOURCE, 5, 5).why == "not covered"  # never imported


def test_code_run_at_import_time_and_subprocess_tests_widen_the_selection():
    m = _map({5: {2}, 7: {2}}, import_lines=[5, 7])  # f was called while importing
    s = m.select("core/m.py", SOURCE, 5, 5)
    assert (s.why, sorted(s.tests), s.warm) == ("import time", [0, 1, 2, 3], False)
    m = _map({5: {2}, 7: {2}, 11: {2}}, import_lines=[7])
    s = m.select("core/m.py", SOURCE, 11, 11)  # g did not run at import: f did
    assert (s.why, s.tests, s.warm) == ("covered", [2], True)
    s = m.select("core/m.py", SOURCE, 5, 5)  # inside f, which ran at import
    assert s.why == "covered" and not s.warm
    m = _map({5: {2}}, spawns=(1,))  # test 1 starts a subprocess coverage cannot follow
    s = m.select("core/m.py", SOURCE, 5, 5)
    assert (sorted(s.tests), s.warm) == ([1, 2], False)
    assert m.select("core/m.py", SOURCE, 11, 11).tests == [1]


# ----------------------------------------------------------------------------- in place
PATCHABLE = '''\
import functools


def deco(fn):
    @functools.wraps(fn)
    def wrapper(*a):
        return fn(*a) + 10
    return wrapper


class Box:
    def __init__(self, w):
        self.w = w

    @functools.cached_property
    def area(self):
        return self.w * 2

    @staticmethod
    def half(x):
        return x / 2


@functools.lru_cache
def table(n):
    return [i * 2 for i in range(n)]


@deco
def shifted(x):
    return x - 1


def outer(x):
    def inner(y):
        return y * 3
    return inner(x)


K = 4
'''


@pytest.mark.parametrize("old, new, check", [
    ("self.w * 2", "self.w / 2", lambda m: m.Box(4).area == 2.0),
    ("x / 2", "x * 2", lambda m: m.Box.half(3) == 6),
    ("i * 2", "i / 2", lambda m: m.table(3) == [0.0, 0.5, 1.0]),
    ("x - 1", "x + 1", lambda m: m.shifted(1) == 12),
    ("y * 3", "y / 3", lambda m: m.outer(3) == 1.0),
    ("+ 10", "- 10", lambda m: m.shifted(1) == -10),
])
def test_a_mutant_is_applied_to_the_live_functions(tmp_path, old, new, check):
    from covder.tools.mutation.inplace import patch_module

    assert not check(_load(tmp_path))
    module = _load(tmp_path)  # a fresh one: the cache of table() is empty
    assert patch_module(module, PATCHABLE.replace(old, new, 1))
    assert check(module)


def _load(tmp_path):
    path = tmp_path / "patchable.py"
    path.write_text(PATCHABLE)
    spec = importlib.util.spec_from_file_location("patchable", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_a_module_level_mutant_is_not_applied_in_place(tmp_path):
    from covder.tools.mutation.inplace import patch_module

    module = _load(tmp_path)
    assert not patch_module(module, PATCHABLE.replace("K = 4", "K = 5"))
    assert not patch_module(module, PATCHABLE)  # nothing changed
    assert module.K == 4 and module.Box(4).area == 8
