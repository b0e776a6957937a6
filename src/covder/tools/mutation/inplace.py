"""Apply a mutant to an imported module by replacing its functions' code objects.

The runner imports covder and collects the tests once ("warm"); a mutant inside a
function body then needs no fresh import: in the forked test process, the mutated
source is compiled and every function of the module whose code changed gets the new
code object (``f.__code__ = ...``). Every reference to the function (``from covder.core
.dec import f`` elsewhere, a class attribute, a cache wrapper) holds the same function
object, so all of them run the mutant. The runner uses this only where it is exact: the
mutated line is not executed at import or collection time (coverage_map says which
are), no selected test starts a subprocess, and every changed code object has a live
function to take it; otherwise the mutant runs in a fresh import as before.
"""

from __future__ import annotations

import functools
import types

__all__ = ["live_functions", "patch_module"]


def _codes(code: types.CodeType):
    yield code
    for c in code.co_consts:
        if isinstance(c, types.CodeType):
            yield from _codes(c)


def _unwrap(obj, seen: set[int], out: list[types.FunctionType], filename: str) -> None:
    if id(obj) in seen:
        return
    seen.add(id(obj))
    if isinstance(obj, types.FunctionType):
        if obj.__code__.co_filename == filename:
            out.append(obj)
        for cell in obj.__closure__ or ():
            try:
                _unwrap(cell.cell_contents, seen, out, filename)
            except ValueError:  # an empty cell
                pass
    for attr in ("__wrapped__", "__func__", "fget", "fset", "fdel", "func", "pyfunc"):
        inner = getattr(obj, attr, None) if not isinstance(obj, type) else None
        if inner is not None and (callable(inner) or isinstance(inner, property)):
            _unwrap(inner, seen, out, filename)
    if isinstance(obj, functools.partial):
        _unwrap(obj.func, seen, out, filename)


def live_functions(module: types.ModuleType) -> list[types.FunctionType]:
    """Every function object defined in ``module``'s file that the module reaches: its
    globals, its classes' attributes (methods, static/class methods, properties, cached
    properties), wrappers' ``__wrapped__`` and closures."""
    filename = module.__file__
    seen: set[int] = set()
    out: list[types.FunctionType] = []
    todo = list(vars(module).values())
    classes_seen: set[int] = set()
    while todo:
        obj = todo.pop()
        if isinstance(obj, type):
            if id(obj) in classes_seen or obj.__module__ != module.__name__:
                continue
            classes_seen.add(id(obj))
            todo.extend(vars(obj).values())
            continue
        _unwrap(obj, seen, out, filename)
    return out


def _own(code: types.CodeType) -> tuple:
    """What a code object does itself, its nested code objects named only (so that a
    mutant in a method changes the method, not the class and module bodies around it)."""
    consts = tuple(("code", c.co_qualname, c.co_firstlineno) if isinstance(c, types.CodeType)
                   else (type(c).__name__, repr(c)) for c in code.co_consts)
    return (code.co_code, consts, code.co_names, code.co_varnames, code.co_freevars,
            code.co_cellvars, code.co_flags, code.co_argcount, code.co_posonlyargcount,
            code.co_kwonlyargcount, code.co_exceptiontable)


def _keyed(code: types.CodeType) -> dict[tuple[str, int, int], types.CodeType]:
    """Every code object under ``code`` by (qualified name, first line, ordinal among
    those sharing both: two lambdas on a line)."""
    out: dict[tuple[str, int, int], types.CodeType] = {}
    for c in _codes(code):
        k = 0
        while (c.co_qualname, c.co_firstlineno, k) in out:
            k += 1
        out[(c.co_qualname, c.co_firstlineno, k)] = c
    return out


def patch_module(module: types.ModuleType, mutated_source: str) -> bool:
    """Give ``module``'s live functions the code of ``mutated_source``; True if every
    code object that differs from the module's own (the mutant) is, or is nested in,
    the code of a live function; False if the mutant cannot be applied this way
    (nothing is changed then). The caller makes sure no function enclosing the mutant
    ran at import time (a closure it made then would keep the old code)."""
    filename = module.__file__
    with open(filename, encoding="utf-8") as f:
        original_source = f.read()
    before = _keyed(compile(original_source, filename, "exec"))
    after = _keyed(compile(mutated_source, filename, "exec"))
    if set(before) != set(after):
        return False
    changed = {k for k in after if _own(after[k]) != _own(before[k])}
    if not changed or any(k[0] == "<module>" for k in changed):
        return False
    by_key: dict[tuple[str, int, int], list[types.FunctionType]] = {}
    for fn in live_functions(module):
        key = (fn.__code__.co_qualname, fn.__code__.co_firstlineno, 0)
        if key not in after or (key[0], key[1], 1) in after:
            return False  # not from this source, or ambiguous (two codes on one line)
        by_key.setdefault(key, []).append(fn)
    reached_ids = {id(c) for key in by_key for c in _codes(after[key])}
    if not all(id(after[k]) in reached_ids for k in changed):
        return False
    plan = []
    for key, fns in by_key.items():
        new = after[key]
        for fn in fns:
            if len(new.co_freevars) != len(fn.__code__.co_freevars):
                return False
            plan.append((fn, new))
    for fn, new in plan:
        fn.__code__ = new
    return True
