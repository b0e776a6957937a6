"""One pending wake-up for snakemake's job scheduler (a work-around, applied by
workflow/rules/common.smk in the snakemake process).

Snakemake's scheduler loop (``snakemake.scheduling.job_scheduler.JobScheduler``, 9.x)
ends every pass that leaves jobs waiting by starting a ``threading.Timer`` that wakes the
loop again after the rate limiter's timespan (``--max-jobs-per-timespan``, 1 s by
default). Every job that finishes also wakes the loop, and that pass starts a timer of its
own, so the timers multiply: with N jobs finished while others wait, the loop runs some N
times a second, each pass re-evaluating the resources and input sizes of every waiting job
(upstream: snakemake/snakemake#3744). On the smoke workflow's 129 jobs that spin took more
CPU than many of the jobs, on a machine whose two cores the jobs need.

:func:`single_wakeup` makes the scheduler keep at most one pending timer: a pass asking for
a wake-up while one no later is pending is already served by it, since the wake-up re-runs
the loop, which asks again if jobs still wait. The timer is a daemon thread, so the process does not
wait for it at exit. Nothing else in the scheduling changes.
"""

from __future__ import annotations

import threading
import time
from typing import Any

__all__ = ["single_wakeup"]

#: the scheduler's method that starts the timer (its spelling in snakemake 9)
_METHOD = "_schedule_reevalutation"


def _once(self: Any, delay: float) -> None:
    due = time.monotonic() + delay
    pending = getattr(self, "_covder_wakeup", None)
    if pending is not None and pending[0].is_alive() and pending[1] <= due:
        return  # a wake-up no later than the one asked for is pending
    timer = threading.Timer(delay, self._open_jobs.release)
    timer.daemon = True
    self._covder_wakeup = (timer, due)
    timer.start()


def single_wakeup(scheduler_class: type | None = None) -> bool:
    """Make snakemake's job scheduler keep at most one pending wake-up timer.

    Parameters
    ----------
    scheduler_class : type, optional
        The class to patch (default: snakemake's ``JobScheduler``).

    Returns
    -------
    bool
        True if the method was replaced (now or before); False if the class has no such
        method (another snakemake version), which is left as it is.

    Examples
    --------
    >>> import threading, time
    >>> from covder.tools.workflow.scheduler import single_wakeup
    >>> class Loop:  # the part of snakemake's JobScheduler the patch touches
    ...     def __init__(self):
    ...         self._open_jobs = threading.Semaphore(0)
    ...     def _schedule_reevalutation(self, delay):
    ...         threading.Timer(delay, self._open_jobs.release).start()
    >>> single_wakeup(Loop)
    True
    >>> loop = Loop()
    >>> for _ in range(5):  # five passes ask for a wake-up while one is pending
    ...     loop._schedule_reevalutation(0.05)
    >>> time.sleep(0.3)
    >>> sum(loop._open_jobs.acquire(blocking=False) for _ in range(5))  # one wake-up
    1
    """
    if scheduler_class is None:
        from snakemake.scheduling.job_scheduler import JobScheduler as scheduler_class
    if getattr(scheduler_class, _METHOD, None) is None:
        return False
    setattr(scheduler_class, _METHOD, _once)
    return True
