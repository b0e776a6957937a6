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
    """``t`` as a finite float; a ``ValueError`` naming the value otherwise.

    Parameters
    ----------
    t : float
        A time (anything ``float()`` accepts).

    Returns
    -------
    float
        ``float(t)``.

    Raises
    ------
    ValueError
        If ``t`` is not a real number or not finite.

    Examples
    --------
    >>> from covder.core.checks import check_time
    >>> check_time("2.5")
    2.5
    >>> check_time(float("nan"))
    Traceback (most recent call last):
    ...
    ValueError: t must be finite; got nan
    """
    try:
        t = float(t)
    except (TypeError, ValueError):
        raise ValueError(f"t must be a real number; got {t!r}") from None
    if not np.isfinite(t):
        raise ValueError(f"t must be finite; got {t}")
    return t


def check_mesh(mesh: Mesh) -> Mesh:
    """``mesh`` itself if it is a :class:`Mesh`; a ``ValueError`` naming its type otherwise.

    Parameters
    ----------
    mesh : Mesh
        The argument to check.

    Returns
    -------
    Mesh
        ``mesh``.

    Raises
    ------
    ValueError
        If ``mesh`` is not a :class:`Mesh`.

    Examples
    --------
    >>> from covder.core.checks import check_mesh
    >>> from covder.shapes import icosphere
    >>> check_mesh(icosphere(0)).n_faces
    20
    >>> check_mesh("bunny.ply")
    Traceback (most recent call last):
    ...
    ValueError: mesh must be a covder.Mesh; got str
    """
    if not isinstance(mesh, Mesh):
        raise ValueError(f"mesh must be a covder.Mesh; got {type(mesh).__name__}")
    return mesh


def check_choice(value: str, allowed: tuple[str, ...], name: str) -> str:
    """``value`` if it is one of ``allowed``; a ``ValueError`` naming the choices otherwise.

    The one message of every selector keyword.

    Parameters
    ----------
    value : str
        The argument.
    allowed : tuple of str
        The choices.
    name : str
        The keyword's name, for the message.

    Returns
    -------
    str
        ``value``.

    Raises
    ------
    ValueError
        If ``value`` is not in ``allowed``.

    Examples
    --------
    >>> from covder.core.checks import check_choice
    >>> check_choice("p1", ("p1", "hodge"), "discretisation")
    'p1'
    >>> check_choice("fem", ("p1", "hodge"), "discretisation")
    Traceback (most recent call last):
    ...
    ValueError: discretisation must be one of 'p1', 'hodge'; got 'fem'
    """
    if value not in allowed:
        raise ValueError(f"{name} must be one of {', '.join(map(repr, allowed))}; "
                         f"got {value!r}")
    return value


def removed_keywords(**replacements: str) -> Callable[[F], F]:
    """Decorate a function whose keywords ``replacements`` were removed.

    Calling it with one of them raises a ``TypeError`` that says what replaces it (the
    text given), instead of Python's bare "unexpected keyword argument". The signature
    seen by :func:`inspect.signature` stays the function's own (``functools.wraps``).

    Parameters
    ----------
    **replacements : str
        Removed keyword -> what to use instead.

    Returns
    -------
    callable
        The decorator.

    Raises
    ------
    TypeError
        (from the decorated function) when called with a removed keyword.

    Examples
    --------
    >>> from covder.core.checks import removed_keywords
    >>> @removed_keywords(energy="the basis decides; pass energies= for another form")
    ... def design(mesh, energies=None):
    ...     return energies
    >>> design(None, energies="killing")
    'killing'
    >>> design(None, energy="killing")
    Traceback (most recent call last):
    ...
    TypeError: design(energy=...) was removed: the basis decides; pass energies= for another form
    """

    def decorate(func: F) -> F:
        @functools.wraps(func)
        def wrapper(*args: Any, **kwargs: Any) -> Any:
            for key in kwargs.keys() & replacements.keys():
                raise TypeError(f"{func.__qualname__}({key}=...) was removed: "
                                f"{replacements[key]}")
            return func(*args, **kwargs)

        return wrapper  # type: ignore[return-value]

    return decorate
