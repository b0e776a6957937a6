"""Every public object of covder.core and covder.shapes keeps a numpy-style docstring
(issue 25): the functions and classes of each module's ``__all__`` (or, without one, the
public names it defines) and the public methods and properties of those classes have
``Parameters`` (where they take parameters), ``Returns`` / ``Yields`` (where they return
something), ``Raises`` (where their own code raises) and an ``Examples`` section holding
a doctest (run by ``--doctest-modules``)."""

from __future__ import annotations

import importlib
import inspect
import pkgutil
import re
from functools import cached_property

import pytest

import covder.core
import covder.shapes
from covder.tools.docpages import numpy_sections

_RAISE = re.compile(r"^\s+raise\s+\w", re.MULTILINE)
PACKAGES = (covder.core, covder.shapes)


def _modules() -> list[str]:
    # the package folders only (no walk_packages: a __main__ module would run on import)
    names = []
    for pkg in PACKAGES:
        names.append(pkg.__name__)
        names += [f"{pkg.__name__}.{m.name}" for m in pkgutil.iter_modules(pkg.__path__)
                  if not m.name.startswith("_")]
    return names


def _members(cls: type) -> list[tuple[str, object]]:
    """The public methods and properties defined by ``cls`` itself (dataclass fields and
    inherited members excluded)."""
    out = []
    for name, value in vars(cls).items():
        if name.startswith("_"):
            continue
        if isinstance(value, (staticmethod, classmethod)):
            value = value.__func__
        if inspect.isfunction(value) or isinstance(value, (property, cached_property)):
            out.append((name, value))
    return out


def public_objects() -> dict[str, object]:
    """``"module.qualname"`` -> object for every function and class of the ``__all__`` of
    core's and shapes' modules (of a module without one: the public names it defines)
    that lives there (each once, by its defining module), and their public methods and
    properties."""
    out: dict[str, object] = {}
    for modname in _modules():
        mod = importlib.import_module(modname)
        names = getattr(mod, "__all__", None)
        if names is None:  # a module without __all__: the public names it defines
            names = [n for n, v in vars(mod).items() if not n.startswith("_")
                     and getattr(v, "__module__", None) == modname]
        for name in names:
            obj = getattr(mod, name)
            if not (inspect.isfunction(obj) or inspect.isclass(obj)):
                continue
            home = getattr(obj, "__module__", "")
            if not home.startswith(tuple(p.__name__ for p in PACKAGES)):
                continue
            key = f"{home}.{obj.__qualname__}"
            if key in out:
                continue
            out[key] = obj
            if inspect.isclass(obj):
                for member, value in _members(obj):
                    out[f"{key}.{member}"] = value
    return out


OBJECTS = public_objects()


def _function(obj: object):
    """The function whose signature and source describe ``obj``."""
    if isinstance(obj, property):
        return obj.fget
    if isinstance(obj, cached_property):
        return obj.func
    return obj


def _takes_parameters(obj: object) -> bool:
    if isinstance(obj, (property, cached_property)):
        return False
    try:
        sig = inspect.signature(obj)
    except (TypeError, ValueError):
        return False
    params = [p for p in sig.parameters.values() if p.name not in ("self", "cls")]
    return bool(params)


def _returns_something(obj: object) -> bool:
    if inspect.isclass(obj):
        return False
    ann = inspect.signature(_function(obj)).return_annotation
    return ann not in (None, "None")


def _raises(obj: object) -> bool:
    func = obj.__init__ if inspect.isclass(obj) else _function(obj)
    if inspect.isclass(obj) and "__init__" not in vars(obj):
        return False
    try:
        src = inspect.getsource(func)
    except (OSError, TypeError):
        return False
    return bool(_RAISE.search(src))


def sections(obj: object) -> dict[str, str]:
    return numpy_sections(inspect.getdoc(_function(obj)))


def test_the_walk_finds_the_api():
    # the walk must see the modules' names, not an empty list (a broken walk passes all)
    assert "covder.core.mesh.Mesh" in OBJECTS
    assert "covder.core.mesh.Mesh.face_areas" in OBJECTS
    assert "covder.shapes.generated.icosphere" in OBJECTS
    assert "covder.shapes.analytic.Ellipsoid.normal" in OBJECTS
    assert "covder.core.checks.check_choice" in OBJECTS  # a module without __all__
    assert len(OBJECTS) >= 170


@pytest.mark.parametrize("name", sorted(OBJECTS))
def test_numpy_docstring(name):
    obj = OBJECTS[name]
    doc = inspect.getdoc(_function(obj)) or ""
    assert doc, f"{name} has no docstring"
    assert doc.splitlines()[0].strip(), f"{name}: the docstring starts with a summary line"
    parts = sections(obj)
    missing = []
    if _takes_parameters(obj) and "Parameters" not in parts:
        missing.append("Parameters")
    if _returns_something(obj) and not ({"Returns", "Yields"} & parts.keys()):
        missing.append("Returns")
    if _raises(obj) and "Raises" not in parts:
        missing.append("Raises")
    if ">>>" not in parts.get("Examples", ""):
        missing.append("Examples (with a doctest)")
    assert not missing, f"{name}: its docstring lacks {', '.join(missing)}"
