"""Mutation testing of covder's numerical layers (issue 23): ``make mutation``.

cosmic-ray (pinned in constraints.txt) makes the mutants and keeps one session database
per module (``results/mutation/sessions/<module>.sqlite``, readable by ``cr-report``);
this package chooses what is mutated and runs the tests:

- ``tests/mutation/modules.toml`` maps each module of ``core``, ``reduced`` and
  ``apps`` to ITS OWN test files, and lists the operators used. A mutant of a module is
  run against that module's tests only, so the score measures whether each module's
  tests catch a bug in it.
- :mod:`covder.tools.mutation.coverage_map` runs each module's own tests once under
  coverage with a context per test and maps every line to the own tests that can see
  it (executing it, or using a shared fixture, cached call or cached property that
  did); a mutant runs against those only, fastest first.
- :mod:`covder.tools.mutation.run` runs each mutant in a process forked from one that
  has already imported numpy, scipy, pymeshlab and pytest, with per-test time limits;
  :mod:`covder.tools.mutation.inplace` applies a mutant inside a function body to a
  warm import of covder and the tests, others go to a scratch copy of the tree
  (never the checkout) imported afresh. ``cosmic-ray exec`` (one interpreter and the
  whole test command per mutant) still runs with the configuration ``config`` writes.
- :mod:`covder.tools.mutation.report` writes ``results/mutation/report.csv`` and
  ``report.md``: the score per layer and module, and every surviving mutant with its
  file:line, diff and the reason a maintainer gave in ``tests/mutation/annotations.csv``
  ("equivalent: ..." or "test added: tests/...::name"), matched by the module, the
  operator and the original and mutated source line, so reasons survive reruns.

Mutants inside type annotations are not made: in a module with ``from __future__ import
annotations`` (every covder module) an annotation is never evaluated, so such a mutant
cannot change a result (:func:`annotation_spans`; cosmic-ray has no filter for it). The
report gives the raw score killed / (killed + survived) and the standard mutation score
killed / (killed + survived − equivalent), the survivors whose annotation reason starts
``equivalent:`` left out of the denominator (Offutt's definition: an equivalent mutant
computes what the original does, so no test can kill it).

The tooling lives in covder.tools rather than a script beside the tree so that ruff,
the layer contracts and the test suite cover it like every other tool; it imports
cosmic-ray only when it runs.
"""

from __future__ import annotations

import ast
import tomllib
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

__all__ = ["MutationConfig", "ModuleTarget", "load_config", "CONFIG_PATH", "annotation_spans",
           "mutable_items"]

# relative to the repository root
CONFIG_PATH = Path("tests/mutation/modules.toml")
ANNOTATIONS_PATH = Path("tests/mutation/annotations.csv")
RESULTS_PATH = Path("results/mutation")
PACKAGE_PATH = Path("src/covder")


@dataclass(frozen=True)
class ModuleTarget:
    """One module to mutate: its layer, its path under src/covder/ and its tests."""

    layer: str
    module: str
    tests: tuple[str, ...]

    @property
    def source(self) -> Path:
        """The module's path relative to the repository root."""
        return PACKAGE_PATH / self.module

    @property
    def slug(self) -> str:
        """A file-name-safe name for its session files (``core/dec.py`` -> ``core.dec``)."""
        return self.module.removesuffix(".py").replace("/", ".")


@dataclass(frozen=True)
class MutationConfig:
    """The parsed ``tests/mutation/modules.toml``."""

    targets: dict[str, float]
    modules: tuple[ModuleTarget, ...]
    operators: tuple[str, ...]
    pytest_args: tuple[str, ...]
    timeout_factor: float
    timeout_floor: float
    preload: tuple[str, ...]
    memory_gb: float = 0.0

    def select(self, layers: list[str] | None = None,
               modules: list[str] | None = None) -> list[ModuleTarget]:
        """The modules of the given layers and/or named modules (``core/dec.py`` or
        ``covder.core.dec``); all scored layers when neither is given."""
        if not layers and not modules:
            layers = list(self.targets)
        wanted = {_module_path(m) for m in modules or ()}
        known = {t.module for t in self.modules}
        unknown = sorted(wanted - known)
        if unknown:
            raise ValueError(f"not in {CONFIG_PATH}: {', '.join(unknown)} "
                             f"(known: {', '.join(sorted(known))})")
        bad_layers = sorted(set(layers or ()) - {t.layer for t in self.modules})
        if bad_layers:
            raise ValueError(f"unknown layer {', '.join(bad_layers)}; layers: "
                             f"{', '.join(sorted({t.layer for t in self.modules}))}")
        return [t for t in self.modules if t.layer in (layers or ()) or t.module in wanted]


def _module_path(name: str) -> str:
    """``covder.core.dec`` or ``src/covder/core/dec.py`` or ``core/dec.py`` ->
    ``core/dec.py``."""
    name = name.removeprefix("src/").removeprefix("covder/")
    if not name.endswith(".py"):
        name = name.removeprefix("covder.").replace(".", "/") + ".py"
    return name


def load_config(root: Path | str = ".") -> MutationConfig:
    """Read ``tests/mutation/modules.toml`` under ``root`` (the repository)."""
    data = tomllib.loads((Path(root) / CONFIG_PATH).read_text())
    run = data.get("run", {})
    modules = tuple(ModuleTarget(layer, module, tuple(tests))
                    for layer, entries in data["modules"].items()
                    for module, tests in entries.items())
    return MutationConfig(
        targets={k: float(v) for k, v in data["targets"].items()},
        modules=modules,
        operators=tuple(data["operators"]["use"]),
        pytest_args=tuple(run.get("pytest_args", ())),
        timeout_factor=float(run.get("timeout_factor", 10.0)),
        timeout_floor=float(run.get("timeout_floor", 10.0)),
        preload=tuple(run.get("preload", ())),
        memory_gb=float(run.get("memory_gb", 0.0)),
    )


Position = tuple[int, int]  # (line from 1, column in characters from 0), as cosmic-ray's


def annotation_spans(source: str) -> list[tuple[Position, Position]]:
    r"""The (start, end) positions of every type annotation in ``source`` (of arguments,
    returns and annotated assignments) when the module has ``from __future__ import
    annotations``, so that none is evaluated; else none (an evaluated annotation can
    fail, and a mutant of it is then killed).

    Examples
    --------
    >>> src = "from __future__ import annotations\ndef f(x: int | None = 1) -> list[int]:\n"
    >>> annotation_spans(src + "    y: tuple[int, 2] = (x, 2)\n")
    [((2, 9), (2, 19)), ((2, 28), (2, 37)), ((3, 7), (3, 20))]
    >>> annotation_spans("def f(x: int): pass\n")
    []
    """
    tree = ast.parse(source)
    future = any(isinstance(n, ast.ImportFrom) and n.module == "__future__"
                 and any(a.name == "annotations" for a in n.names) for n in tree.body)
    if not future:
        return []
    lines = source.splitlines()

    def chars(line: int, col: int) -> int:  # ast's columns count UTF-8 bytes
        return len(lines[line - 1].encode()[:col].decode(errors="ignore"))

    nodes: list[ast.expr] = []
    for node in ast.walk(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            a = node.args
            args = [*a.posonlyargs, *a.args, *a.kwonlyargs, *filter(None, (a.vararg,
                                                                             a.kwarg))]
            nodes += [x.annotation for x in args if x.annotation is not None]
            if node.returns is not None:
                nodes.append(node.returns)
        elif isinstance(node, ast.AnnAssign):
            nodes.append(node.annotation)
    return sorted(((n.lineno, chars(n.lineno, n.col_offset)),
                   (n.end_lineno, chars(n.end_lineno, n.end_col_offset))) for n in nodes)


def mutable_items(items: Iterable, config: MutationConfig, source: str) -> list:
    """The work items of a cosmic-ray session that are mutants of this project: of a
    configured operator, and not inside a type annotation (:func:`annotation_spans`)."""
    used = set(config.operators)
    spans = annotation_spans(source)

    def annotated(pos: Position) -> bool:
        return any(start <= pos < end for start, end in spans)

    return [it for it in items if it.mutations[0].operator_name in used
            and not annotated(tuple(it.mutations[0].start_pos))]
