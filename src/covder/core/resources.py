"""Wall time and peak memory of a call (the benchmarks and the experiments that report cost)."""

from __future__ import annotations

import contextlib
import ctypes
import gc
import resource
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

#: a call faster than this is repeated and the best of ``REPEATS`` is kept
FAST_S = 1.0


REPEATS = 3


# =========================================================================== measuring
@dataclass
class Measurement:
    """One timed call: best wall time over ``runs`` calls, peak memory in MiB.

    Parameters
    ----------
    seconds : float
        The best wall time (s).
    runs : int
        How many calls were timed.
    peak_mb : float
        Peak resident memory above the start, MiB.
    children_peak_mb : float
        Peak resident memory of child processes above the start, MiB (0 if none).
    result : object, optional
        The last result (``measure(keep=True)``).

    Examples
    --------
    >>> from covder.core.resources import Measurement
    >>> Measurement(seconds=0.5, runs=3, peak_mb=12.0, children_peak_mb=0.0).runs
    3
    """

    seconds: float
    runs: int
    peak_mb: float
    children_peak_mb: float
    result: Any = None


def _proc_status_kib(field: str) -> int | None:
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith(field + ":"):
                    return int(line.split()[1])
    except OSError:
        pass
    return None


def return_free_heap() -> None:
    """Return the C allocator's free heap to the operating system (glibc's
    ``malloc_trim``; nothing elsewhere). Libraries that allocate in many small pieces
    (SuperLU's factors) otherwise leave their freed memory in the process's resident
    set.

    Examples
    --------
    >>> return_free_heap()
    """
    with contextlib.suppress(OSError, AttributeError):
        ctypes.CDLL("libc.so.6").malloc_trim(0)


def _reset_peak() -> bool:
    """Reset this process's RSS high-water mark to its current RSS (Linux >= 4.0)."""
    try:
        with open("/proc/self/clear_refs", "w") as fh:
            fh.write("5")
        return True
    except OSError:
        return False


def _self_peak_kib() -> int:
    hwm = _proc_status_kib("VmHWM")
    return hwm if hwm is not None else resource.getrusage(resource.RUSAGE_SELF).ru_maxrss


def process_peak_mib() -> float:
    """This process's resident-set high-water mark (``VmHWM``, else ``ru_maxrss``), MiB:
    everything it holds included, since it started or :func:`measure` last reset it.

    Returns
    -------
    float
        MiB.

    Examples
    --------
    >>> process_peak_mib() > 0
    True
    """
    return _self_peak_kib() / 1024.0


def measure(fn: Callable[[], Any], *, keep: bool = False, repeat: bool = True) -> Measurement:
    """Time ``fn()`` and record its peak memory above the current resident set.

    The first call's result is dropped before the next call, so repeats do not stack
    up memory. ``keep`` returns the last result in ``Measurement.result``; ``repeat``
    False forces a single run (for calls whose first run differs, e.g. cold caches).
    A call faster than ``FAST_S`` is run ``REPEATS`` times and the best time kept.

    Parameters
    ----------
    fn : callable
        The call, without arguments.
    keep : bool, default False
        Keep the last result.
    repeat : bool, default True
        Repeat fast calls.

    Returns
    -------
    Measurement
        Best time, number of runs, peak memory.

    Examples
    --------
    >>> from covder.core.resources import measure
    >>> m = measure(lambda: sum(range(1000)), keep=True)
    >>> m.runs, m.result, m.seconds >= 0.0
    (3, 499500, True)
    """
    gc.collect()
    return_free_heap()
    if _reset_peak():
        base = _proc_status_kib("VmRSS") or 0
    else:  # no reset: the setup's own peak is the floor (a lower bound on the task's)
        base = _self_peak_kib()
    times: list[float] = []
    result = None
    n = 1
    while len(times) < n:
        result = None
        t0 = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - t0)
        if len(times) == 1 and repeat and times[0] < FAST_S:
            n = REPEATS
    peak = max(0, _self_peak_kib() - base) / 1024.0
    child = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    child_mb = max(0, child - base) / 1024.0 if child else 0.0
    return Measurement(min(times), len(times), peak, child_mb, result if keep else None)
