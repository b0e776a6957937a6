"""Checks of arguments shared by the layers above (clear errors, never a NaN), and the
message of a removed keyword."""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import Any, TypeVar

import numpy as np

from covder.core.mesh import Mesh

F = TypeVar("F", bound=Callable[..., Any])


def check_time(t: float) -> float:
    """``t`` as a finite float; a ``ValueError`` naming the value otherwise."""
    try:
        t = float(t)
    except (TypeError, ValueError):
        raise ValueError(f"t must be a real number; got {t!r}") from None
    if not np.isfinite(t):
        raise ValueError(f"t must be finite; got {t}")
    return t


def check_mesh(mesh: Mesh) -> Mesh:
    """``mesh`` itself if it is a :class:`Mesh`; a ``ValueError`` naming its type otherwise."""
    if not isinstance(mesh, Mesh):
        raise ValueError(f"mesh must be a covder.Mesh; got {type(mesh).__name__}")
    return mesh


def check_choice(value: str, allowed: tuple[str, ...], name: str) -> str:
    """``value`` if it is one of ``allowed``; a ``ValueError`` naming ``name`` and the
    choices otherwise (the one message of every selector keyword)."""
    if value not in allowed:
        raise ValueError(f"{name} must be one of {', '.join(map(repr, allowed))}; "
                         f"got {value!r}")
    return value


def removed_keywords(**replacements: str) -> Callable[[F], F]:
    """Decorate a function whose keywords ``replacements`` were removed: calling it with
    one of them raises a ``TypeError`` that says what replaces it (the text given),
    instead of Python's bare "unexpected keyword argument". The signature seen by
    :func:`inspect.signature` stays the function's own (``functools.wraps``)."""

    def decorate(func: F) -> F:
        @functools.wraps(func)
        def wrapper(*args: Any, **kwargs: Any) -> Any:
            for key in kwargs.keys() & replacements.keys():
                raise TypeError(f"{func.__qualname__}({key}=...) was removed: "
                                f"{replacements[key]}")
            return func(*args, **kwargs)

        return wrapper  # type: ignore[return-value]

    return decorate
