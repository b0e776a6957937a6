"""Rules of the public library API that introspection can enforce (issue 22): at most six
selector keywords, one spelling for one idea, and no function over 80 lines in the
library layers.

A *selector keyword* is a parameter, annotated ``str``, whose default is a string: a
choice among named options (``construction="auto"``). Parameters that label rather than
choose (:data:`LABELS`) do not count, nor do the generated ``__init__`` of dataclasses
(their fields are state that a builder fills). The public API is every public function,
class and public method defined in a public module of ``covder.core``, ``covder.shapes``,
``covder.reduced`` and ``covder.apps``, and the tools modules README's API table names.
The same rule run on main at 4d10f87 finds the issue's 16 keywords in 68 signatures.
"""

from __future__ import annotations

import ast
import dataclasses
import importlib
import inspect
import pkgutil
from collections import Counter
from pathlib import Path

import covder

LAYERS = ("covder.core", "covder.shapes", "covder.reduced", "covder.apps")
#: tools modules in README's API table
README_TOOLS = ("covder.tools.export", "covder.tools.compare")
#: parameters that name an output rather than select a behaviour
LABELS = {"name", "note", "prefix"}
#: the selector keywords the library keeps, and the idea each names (README, API)
SELECTORS = {"construction", "boundary", "dual", "solver", "method", "components"}


def public_modules() -> list:
    mods = []
    for pkg in LAYERS:
        root = importlib.import_module(pkg)
        mods.append(root)
        for info in pkgutil.walk_packages(root.__path__, pkg + "."):
            if not any(part.startswith("_") for part in info.name.split(".")):
                mods.append(importlib.import_module(info.name))
    return mods + [importlib.import_module(m) for m in README_TOOLS]


def _callables(module):
    for name, obj in vars(module).items():
        if name.startswith("_") or getattr(obj, "__module__", None) != module.__name__:
            continue
        if inspect.isfunction(obj):
            yield f"{module.__name__}.{name}", obj
        elif inspect.isclass(obj):
            if not dataclasses.is_dataclass(obj):
                yield f"{module.__name__}.{name}", obj
            for attr, member in vars(obj).items():
                func = getattr(member, "__func__", member)
                if not attr.startswith("_") and inspect.isfunction(func):
                    yield f"{module.__name__}.{name}.{attr}", func


def _selectors():
    """(qualified name, [selector parameters]) over the public API (module docstring)."""
    for module in public_modules():
        for qual, obj in _callables(module):
            try:
                params = inspect.signature(obj).parameters.values()
            except (TypeError, ValueError):
                continue
            yield qual, [p for p in params if isinstance(p.default, str)
                         and p.annotation in ("str", str) and p.name not in LABELS]


def selector_keywords() -> dict[str, set[str]]:
    """Qualified name -> its selector keywords."""
    return {qual: {p.name for p in params} for qual, params in _selectors() if params}


def test_at_most_six_selector_keywords():
    found = selector_keywords()
    counts = Counter(k for keys in found.values() for k in keys)
    # measured: dual 10, method 6, solver 5, boundary 4, construction 3, components 1 (29
    # signatures; main at 4d10f87: 16 keywords in 68)
    assert set(counts) <= SELECTORS, {k: [q for q, v in found.items() if k in v]
                                      for k in set(counts) - SELECTORS}
    assert len(counts) <= 6


def test_one_default_per_selector():
    """One spelling for one idea: a selector has the same default in every signature
    (``method`` names the integrator of different tools and is exempt)."""
    defaults: dict[str, set[str]] = {}
    for _, params in _selectors():
        for p in params:
            defaults.setdefault(p.name, set()).add(p.default)
    mixed = {k: v for k, v in defaults.items() if len(v) > 1 and k not in {"method", "boundary"}}
    assert mixed == {}
    # boundary: "neumann" for scalar functions, "tangential" for vector fields
    assert defaults["boundary"] <= {"neumann", "tangential"}


MAX_LINES = 80


def long_functions() -> list[tuple[str, str, int]]:
    """(file, function, lines) of every function over MAX_LINES lines (def line to last
    line, its docstring not counted: the numpy-style sections and doctests issue 25 asks
    of every public function are documentation, not code) in core, shapes, reduced and
    apps."""
    root = Path(covder.__file__).parent
    out = []
    for layer in ("core", "shapes", "reduced", "apps"):
        for path in sorted((root / layer).rglob("*.py")):
            rel = path.relative_to(root).as_posix()
            for node in ast.walk(ast.parse(path.read_text())):
                if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                    n = node.end_lineno - node.lineno + 1
                    doc = node.body[0]
                    if (isinstance(doc, ast.Expr) and isinstance(doc.value, ast.Constant)
                            and isinstance(doc.value.value, str)):
                        n -= doc.end_lineno - doc.lineno + 1
                    if n > MAX_LINES:
                        out.append((rel, node.name, n))
    return out


def test_no_library_function_over_80_lines():
    assert long_functions() == []
