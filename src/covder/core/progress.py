"""Progress of long loops: a log line per step (level, field, simulated time …) and,
when enabled and stderr is a terminal, a one-line progress bar.

Library loops wrap their iterable in :func:`track`; the log lines go to the
``covder.progress`` logger, which the workflow routes to each rule's log file
(:func:`covder.tools.provenance.log_to` also turns the bar on when the run is interactive).
Bars are off by default so that library use in scripts and notebooks stays quiet.

    for level in track(levels, "sphere levels", info=lambda L: f"level {L}"):
        ...
"""

from __future__ import annotations

import logging
import sys
import time
from collections.abc import Callable, Iterable, Iterator
from typing import TypeVar

__all__ = ["track", "enable_bars", "bars_enabled", "Bar"]

T = TypeVar("T")
log = logging.getLogger(__name__)
_BARS = False


def enable_bars(on: bool = True) -> None:
    """Draw progress bars on stderr (only when it is a terminal).

    Parameters
    ----------
    on : bool, default True
        Turn the bars on or off (off by default).

    Examples
    --------
    >>> from covder.core.progress import bars_enabled, enable_bars
    >>> enable_bars(False)
    >>> bars_enabled()
    False
    """
    global _BARS
    _BARS = bool(on)


def bars_enabled() -> bool:
    """Whether :class:`Bar` draws: bars enabled and stderr a terminal.

    Returns
    -------
    bool
        True only when :func:`enable_bars` turned them on and stderr is a TTY.

    Examples
    --------
    >>> from covder.core.progress import bars_enabled, enable_bars
    >>> enable_bars(True)
    >>> bars_enabled()  # doctest output is no terminal
    False
    >>> enable_bars(False)
    """
    return _BARS and hasattr(sys.stderr, "isatty") and sys.stderr.isatty()


class Bar:
    """A text progress bar on stderr, redrawn at most every ``every`` seconds.

    Inactive (drawing nothing) unless :func:`bars_enabled` when it is made.

    Parameters
    ----------
    desc : str
        The label before the bar.
    total : float
        The amount of work that fills the bar.
    width : int, default 28
        The bar's width in characters.
    every : float, default 0.2
        The shortest time between redraws (seconds).

    Examples
    --------
    >>> from covder.core.progress import Bar
    >>> bar = Bar("levels", total=3)
    >>> bar.active  # bars are off by default
    False
    >>> bar.draw(1, "level 1")
    >>> bar.close()
    """

    def __init__(self, desc: str, total: float, width: int = 28, every: float = 0.2) -> None:
        self.desc, self.total, self.width, self.every = desc, float(total), width, every
        self.t0 = self.last = time.perf_counter()
        self.active = bars_enabled()

    def draw(self, done: float, note: str = "", force: bool = False) -> None:
        """Redraw the bar at ``done`` of ``total`` with a note, if active and due.

        Parameters
        ----------
        done : float
            The work done so far.
        note : str, default ""
            Shown after the bar (up to 40 characters).
        force : bool, default False
            Redraw even if the last redraw was less than ``every`` seconds ago.

        Examples
        --------
        >>> from covder.core.progress import Bar
        >>> Bar("fields", total=10).draw(5, "field 5", force=True)  # inactive: draws nothing
        """
        if not self.active:
            return
        now = time.perf_counter()
        if not force and now - self.last < self.every:
            return
        self.last = now
        frac = min(max(done / self.total, 0.0), 1.0) if self.total > 0 else 1.0
        fill = int(round(frac * self.width))
        sys.stderr.write(f"\r{self.desc} [{'#' * fill}{'.' * (self.width - fill)}] "
                         f"{frac:6.1%} {now - self.t0:6.1f} s {note[:40]:<40}")
        sys.stderr.flush()

    def close(self) -> None:
        """Draw the full bar and end its line (if active).

        Examples
        --------
        >>> from covder.core.progress import Bar
        >>> Bar("fields", total=10).close()
        """
        if self.active:
            self.draw(self.total, force=True)
            sys.stderr.write("\n")
            sys.stderr.flush()


def track(iterable: Iterable[T], desc: str, total: int | None = None,
          info: Callable[[T], str] | None = None) -> Iterator[T]:
    """Yield from ``iterable``, logging each item's start and the loop's elapsed time.

    Logs ``desc: i/total (info(item))`` to the ``covder.progress`` logger as each item
    starts and ``desc: done in ... s`` at the end, with a :class:`Bar` when enabled.

    Parameters
    ----------
    iterable : iterable
        The items.
    desc : str
        The loop's label.
    total : int, optional
        The number of items (default: ``len(list(iterable))``).
    info : callable, optional
        ``info(item) -> str``, the note logged with each item.

    Yields
    ------
    object
        The items of ``iterable``, in order.

    Examples
    --------
    >>> from covder.core.progress import track
    >>> [L * L for L in track([1, 2, 3], "levels", info=lambda L: f"level {L}")]
    [1, 4, 9]
    """
    items = iterable if total is not None else list(iterable)
    n = total if total is not None else len(items)  # type: ignore[arg-type]
    bar = Bar(desc, n)
    t0 = time.perf_counter()
    try:
        for i, item in enumerate(items, 1):
            note = info(item) if info is not None else ""
            log.info("%s: %d/%d%s", desc, i, n, f" ({note})" if note else "")
            bar.draw(i - 1, note, force=True)
            yield item
        log.info("%s: done in %.2f s", desc, time.perf_counter() - t0)
    finally:
        bar.close()
