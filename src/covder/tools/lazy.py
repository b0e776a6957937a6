"""Names of a package that load on first use (a module ``__getattr__``, not an import hook).

A package re-exporting its modules' names imports all of them, and their dependencies, as
soon as any one is imported; :func:`lazy_exports` gives it the ``__getattr__`` and
``__dir__`` that import a name's module only when the name is first asked for, so that a
workflow job or the command line's ``--help`` loads only what it uses.
"""

from __future__ import annotations

import importlib
import sys
from collections.abc import Callable, Mapping
from typing import Any

__all__ = ["lazy_exports"]


def lazy_exports(module: str, names: Mapping[str, str]
                 ) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """A module's ``__getattr__`` and ``__dir__`` for the names ``names`` defines elsewhere.

    The first access of a name imports the module defining it and stores the object in
    ``module``'s namespace (later accesses are plain lookups); any other name raises
    :class:`AttributeError` as a missing attribute does.

    Parameters
    ----------
    module : str
        The module's own name (``__name__``), already in :data:`sys.modules`.
    names : mapping of str to str
        Exported name -> the module that defines it.

    Returns
    -------
    tuple of (callable, callable)
        ``(__getattr__, __dir__)``, to assign at the module's top level.

    Examples
    --------
    >>> import sys, types
    >>> from covder.tools.lazy import lazy_exports
    >>> demo = types.ModuleType("demo")
    >>> sys.modules["demo"] = demo
    >>> demo.__getattr__, demo.__dir__ = lazy_exports("demo", {"sqrt": "math"})
    >>> demo.sqrt(4.0), "sqrt" in vars(demo), "sqrt" in dir(demo)
    (2.0, True, True)
    >>> demo.nope
    Traceback (most recent call last):
    ...
    AttributeError: module 'demo' has no attribute 'nope'
    >>> del sys.modules["demo"]
    """
    def __getattr__(name: str) -> Any:
        if name not in names:
            raise AttributeError(f"module {module!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(names[name]), name)
        setattr(sys.modules[module], name, value)
        return value

    def __dir__() -> list[str]:
        return sorted(set(vars(sys.modules[module])) | set(names))

    return __getattr__, __dir__
