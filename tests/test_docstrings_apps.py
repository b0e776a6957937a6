"""The numpy-style docstrings of covder.reduced (basis operators, energies, forms,
components) and covder.apps (issue 25): every public function, class, method and
property has an ``Examples`` section with a doctest, a ``Parameters`` section naming
each of its parameters when it takes any, a ``Returns`` section when it returns
something, and a ``Raises`` section when its own code raises (or it refuses removed
keywords). The doctests themselves run in ``make test`` (pyproject's
``--doctest-modules``)."""

from __future__ import annotations

import importlib
import inspect
import re

import pytest

from covder.tools.docpages import numpy_sections

#: the modules whose docstrings this file checks (reduced/eigensolver, scalar_basis and
#: vector_basis are covered with their own; reduced/basis re-exports those)
MODULES = [
    "covder.reduced.components",
    "covder.reduced.energies",
    "covder.reduced.forms",
    "covder.reduced.operators",
    "covder.apps.connection",
    "covder.apps.curvature",
    "covder.apps.fullres",
    "covder.apps.parameterization",
    "covder.apps.transport",
    "covder.apps.design.curves",
    "covder.apps.design.fields",
    "covder.apps.design.symmetry",
    "covder.apps.fluids.diagnostics",
    "covder.apps.fluids.integrate",
    "covder.apps.fluids.model",
    "covder.apps.fluids.projection",
    "covder.apps.fluids.states",
]
#: re-exporting packages: every name they export must be one checked above
PACKAGES = ["covder.reduced.basis", "covder.apps.design", "covder.apps.fluids"]



def sections(doc: str) -> dict[str, str]:
    return numpy_sections(doc)


def documented_names(text: str) -> set[str]:
    """The names of a Parameters section: its unindented ``a, b : type`` lines."""
    names = set()
    for line in text.splitlines():
        if line and not line[0].isspace():
            names.update(n.strip().lstrip("*") for n in line.split(" : ")[0].split(","))
    return names


def public_objects() -> list[tuple[str, object, object]]:
    """(qualified name, the object as documented, the function behind it) for every
    public function, class, method and property defined in MODULES."""
    out = []
    for modname in MODULES:
        mod = importlib.import_module(modname)
        # __all__, and every other public function or class defined in the module
        names = [*getattr(mod, "__all__", []),
                 *(n for n in vars(mod) if not n.startswith("_")
                   and n not in getattr(mod, "__all__", []))]
        for name in names:
            obj = getattr(mod, name)
            if not (inspect.isfunction(obj) or inspect.isclass(obj)):
                continue  # constants
            if obj.__module__ != modname:
                continue  # imported from elsewhere
            out.append((f"{modname}.{name}", obj, obj))
            if inspect.isclass(obj):
                for attr, value in vars(obj).items():
                    if attr.startswith("_"):
                        continue
                    if isinstance(value, property):
                        out.append((f"{modname}.{name}.{attr}", value, value.fget))
                    elif isinstance(value, (classmethod, staticmethod)):
                        out.append((f"{modname}.{name}.{attr}", value, value.__func__))
                    elif inspect.isfunction(value):
                        out.append((f"{modname}.{name}.{attr}", value, value))
    return out


OBJECTS = public_objects()


def test_the_modules_have_about_the_objects_the_task_counts():
    # 140 at the time of writing; a new public name gets its docstring checked too
    assert len(OBJECTS) >= 130
    checked = {id(obj) for _, obj, _ in OBJECTS}
    for package in PACKAGES:
        mod = importlib.import_module(package)
        for name in mod.__all__:
            obj = getattr(mod, name)
            if (inspect.isfunction(obj) or inspect.isclass(obj)) and not obj.__module__.startswith(
                    ("covder.reduced.scalar_basis", "covder.reduced.vector_basis",
                     "covder.reduced.eigensolver")):
                assert id(obj) in checked, f"{package}.{name} is not checked here"


def _parameters(obj, func) -> list[str]:
    target = obj if inspect.isclass(obj) else inspect.unwrap(func)
    sig = inspect.signature(target)
    skip = {"self", "cls"}
    return [p.name for p in sig.parameters.values()
            if p.name not in skip and not p.name.startswith("_")
            and p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)]


def _returns_something(obj, func) -> bool:
    if inspect.isclass(obj):
        return False
    if isinstance(obj, property):
        return True
    ann = inspect.signature(inspect.unwrap(func)).return_annotation
    return ann not in ("None", None)


@pytest.mark.parametrize("name, obj, func", OBJECTS, ids=[o[0] for o in OBJECTS])
def test_docstring_sections(name, obj, func):
    doc = inspect.getdoc(func if not inspect.isclass(obj) else obj)
    assert doc, f"{name} has no docstring"
    summary = doc.splitlines()[0]
    assert summary.strip() and not summary.startswith((" ", "(")), name
    parts = sections(doc)
    assert ">>>" in parts.get("Examples", ""), f"{name}: no Examples section with a doctest"
    params = _parameters(obj, func)
    if params:
        assert "Parameters" in parts, f"{name}: no Parameters section"
        missing = set(params) - documented_names(parts["Parameters"])
        assert not missing, f"{name}: Parameters does not document {sorted(missing)}"
    if _returns_something(obj, func):
        assert "Returns" in parts, f"{name}: no Returns section"
    code = inspect.getsource(inspect.unwrap(func)) if not inspect.isclass(obj) else ""
    body = code.split('"""', 2)[-1]  # after the docstring
    refuses = inspect.unwrap(func) is not func
    if re.search(r"^\s+raise \w", body, re.MULTILINE) or refuses:
        assert "Raises" in parts, f"{name}: raises but has no Raises section"


def test_the_parser_finds_what_is_missing():
    doc = "Summary.\n\nParameters\n----------\na, b : int\n    Two.\nc\n    Three.\n"
    assert documented_names(sections(doc)["Parameters"]) == {"a", "b", "c"}
    assert "Examples" not in sections(doc)
