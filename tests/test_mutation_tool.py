"""covder.tools.mutation (make mutation): the module map, a whole run on a tiny package
in a scratch git tree (sessions, the forked test processes, resuming, survivors rerun
when the tests change) and the report with its annotations."""

from __future__ import annotations

import csv
import subprocess
import textwrap
from pathlib import Path

import pytest

pytest.importorskip("cosmic_ray")

from covder.tools import mutation  # noqa: E402
from covder.tools.mutation import report, run  # noqa: E402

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

CONFIG = '''\
[targets]
core = 0.9

[run]
pytest_args = ["-x", "-q", "-p", "no:cacheprovider", "-p", "no:hypothesispytest",
               "-o", "addopts="]
timeout_factor = 3.0
timeout_floor = 20.0
preload = ["pytest"]

[operators]
use = ["core/ReplaceBinaryOperator_Mul_Div", "core/ReplaceBinaryOperator_Div_Mul",
       "core/ReplaceComparisonOperator_Gt_GtE", "core/NumberReplacer"]

[modules.core]
"core/tiny.py" = ["tests/test_tiny.py"]
'''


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


@pytest.mark.slow  # ~25 forked pytest runs: 5 s of CPU, 18-48 s on a loaded machine
def test_a_run_on_a_tiny_package(tiny_repo):
    root = tiny_repo
    config = mutation.load_config(root)
    lines = []
    run.run_modules(config.select(), config, root, log=lines.append)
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
    assert "src/covder/core/tiny.py:6" in md and "no reason yet" in md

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

    # a rerun finds nothing pending; a new test reruns only the survivors
    lines.clear()
    run.run_modules(config.select(), config, root, log=lines.append)
    assert any("0 mutants to run" in ln for ln in lines)
    (root / "tests/test_tiny.py").write_text(TINY_TEST + textwrap.dedent('''
        from covder.core.tiny import clamp


        def test_clamp():
            assert clamp(1) == 1 and clamp(2) == 1 and clamp(0.5) == 0.5
        '''))
    lines.clear()
    run.run_modules(config.select(), config, root, log=lines.append)
    n_survived = sum(st == "survived" for st in got.values())
    assert any(f"{n_survived} survivors run again" in ln for ln in lines)
    (s,) = report.collect(config, root)
    after = {(m.line, m.operator, m.mutated): m.status for m in s.mutants}
    assert after[(6, "ReplaceComparisonOperator_Gt_GtE", "if x >= 1:")] == "survived"
    assert after[(7, "NumberReplacer", "return 2")] == "killed"
    assert all(after[k] == "killed" for k, v in got.items() if v == "killed")


def test_failing_tests_stop_the_run(tiny_repo):
    (tiny_repo / "tests/test_tiny.py").write_text(TINY_TEST.replace("6.0", "7.0"))
    config = mutation.load_config(tiny_repo)
    with pytest.raises(RuntimeError, match="fail on the unmutated code"):
        run.run_modules(config.select(), config, tiny_repo, log=lambda s: None)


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
