"""Every public object of covder.experiments, covder.plots and covder.tools (but
tools/bench, tools/mutation and tools/docpages, documented by their owners) has a
numpy-style docstring: a ``Parameters`` section when it takes any, a ``Returns`` (or
``Yields``) section when it returns a value, and an ``Examples`` section with a doctest
(which pytest runs with ``--doctest-modules``).

The objects: the names of each module's ``__all__`` (its public functions and classes
when it has none) defined in that module, and the public methods and properties of those
classes. The modules are listed from the source tree, never walked by import: importing
a ``__main__`` module would run it.
"""

from __future__ import annotations

import ast
import importlib
import inspect
import textwrap
from pathlib import Path

import pytest

from covder.tools.docpages import numpy_sections

SRC = Path(__file__).resolve().parents[1] / "src"
PACKAGES = ("covder/experiments", "covder/plots", "covder/tools", "covder/tools/workflow")
EXCLUDED = {"covder.tools.docpages"}


def _modules() -> list[str]:
    out = []
    for package in PACKAGES:
        for path in sorted((SRC / package).glob("*.py")):
            if path.name == "__main__.py":
                continue
            parts = path.relative_to(SRC).with_suffix("").parts
            name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
            if name not in EXCLUDED:
                out.append(name)
    return out


def _public(module) -> list[tuple[str, object]]:
    names = getattr(module, "__all__", None)
    if names is None:
        names = [n for n in vars(module) if not n.startswith("_")]
    out = []
    for name in names:
        obj = getattr(module, name)
        if not (inspect.isfunction(obj) or inspect.isclass(obj)):
            continue  # constants are documented by their #: comments
        if obj.__module__ != module.__name__:
            continue  # a re-export: checked at its home
        out.append((f"{module.__name__}.{name}", obj))
        if inspect.isclass(obj):
            for attr, value in vars(obj).items():
                if attr.startswith("_"):
                    continue
                func = value.fget if isinstance(value, property) else getattr(
                    value, "__func__", value)
                if inspect.isfunction(func):
                    out.append((f"{module.__name__}.{name}.{attr}", func))
    return out


OBJECTS = [item for m in _modules() for item in _public(importlib.import_module(m))]


def _takes_parameters(obj) -> bool:
    target = obj.__init__ if inspect.isclass(obj) else obj
    if not inspect.isfunction(target):
        return False  # a class without an __init__ of its own (an exception)
    params = list(inspect.signature(target).parameters.values())
    if params and params[0].name in ("self", "cls"):
        params = params[1:]
    return bool(params)


def _returns_value(func) -> bool:
    """Whether the function's own body has a ``return <value>`` (nested functions
    not counted)."""
    tree = ast.parse(textwrap.dedent(inspect.getsource(func)))
    node = tree.body[0]
    stack, found = list(node.body), False
    while stack:
        n = stack.pop()
        if isinstance(n, ast.Return) and n.value is not None:
            if not (isinstance(n.value, ast.Constant) and n.value.value is None):
                found = True
        if not isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda,
                              ast.ClassDef)):
            stack.extend(ast.iter_child_nodes(n))
    return found


def test_objects_listed():
    # the modules are found and each contributes objects (a wrong path lists nothing)
    modules = {name.rsplit(".", 2)[0] for name, _ in OBJECTS}
    assert len(OBJECTS) > 200
    assert "covder.experiments.fluids.PeriodicFlow.rotation" in dict(OBJECTS)
    assert not any(n.startswith(("covder.tools.bench", "covder.tools.mutation",
                                 "covder.tools.docpages")) for n, _ in OBJECTS)
    assert modules


@pytest.mark.parametrize("name,obj", OBJECTS, ids=[n for n, _ in OBJECTS])
def test_numpy_docstring(name, obj):
    doc = inspect.getdoc(obj) or ""
    assert doc, f"{name} has no docstring"
    sections = numpy_sections(doc)
    missing = []
    if _takes_parameters(obj) and "Parameters" not in sections:
        missing.append("Parameters")
    if (not inspect.isclass(obj) and _returns_value(obj)
            and not {"Returns", "Yields"} & set(sections)):
        missing.append("Returns")
    if "Examples" not in sections:
        missing.append("Examples")
    elif ">>>" not in sections["Examples"]:
        missing.append("a doctest in Examples")
    assert not missing, f"{name}: no {', '.join(missing)} section"
