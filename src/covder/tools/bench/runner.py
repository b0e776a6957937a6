"""How the benchmarks run: worker processes (:class:`Runner`), progress lines, and the
set-up every task shares (the unit sphere with its two test fields, the load average).

Workers are module-level functions of the task modules, so that a spawned process can
import them by name; each returns plain data (numbers, arrays, :class:`Measurement`).
"""

from __future__ import annotations

import multiprocessing as mp
import os
import sys
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from typing import TYPE_CHECKING

from covder.core.resources import Measurement

if TYPE_CHECKING:
    import numpy as np

    from covder.core.mesh import Mesh

__all__ = ["MEMORY_METHOD", "NAN", "Runner", "progress", "safe_run", "sphere_fields",
           "loadavg"]

MEMORY_METHOD = (
    "peak RSS above the post-setup baseline in a fresh spawned process "
    "(/proc/self/clear_refs reset, VmHWM = ru_maxrss), MiB"
)

#: the value of a measurement that failed (its worker raised or was killed)
NAN = float("nan")


class Runner:
    """Runs worker functions: ``"fresh"`` (a new spawned process per call, the
    default), ``"reuse"`` (one spawned worker for all calls; the peak reset keeps the
    memory numbers meaningful) or ``"inline"`` (this process; for tests)."""

    MODES = ("fresh", "reuse", "inline")

    def __init__(self, mode: str = "fresh") -> None:
        if mode not in self.MODES:
            raise ValueError(f"Runner mode must be one of {self.MODES}; got {mode!r}")
        self.mode = mode
        self._pool: ProcessPoolExecutor | None = None

    def _new_pool(self) -> ProcessPoolExecutor:
        return ProcessPoolExecutor(1, mp_context=mp.get_context("spawn"))

    def __call__(self, fn: Callable[..., dict], /, **kwargs) -> dict:
        if self.mode == "inline":
            return fn(**kwargs)
        if self.mode == "fresh":
            with self._new_pool() as pool:
                return pool.submit(fn, **kwargs).result()
        if self._pool is None:
            self._pool = self._new_pool()
        try:
            return self._pool.submit(fn, **kwargs).result()
        except BrokenProcessPool:
            self._pool = None
            raise

    def close(self) -> None:
        """Shut the reused worker down (a no-op for the other modes)."""
        if self._pool is not None:
            self._pool.shutdown()
            self._pool = None

    def __enter__(self) -> Runner:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def progress(task: str, level: int, m: Measurement | float | None, extra: str = "") -> None:
    """Print one ``[bench]`` line on stderr: a measurement (seconds, peak MiB, runs), a
    bare time in seconds, or ``failed`` for None."""
    if m is None:
        txt = "      failed"
    elif isinstance(m, Measurement):
        txt = f"{m.seconds:10.4f} s  peak {m.peak_mb:8.1f} MiB  ({m.runs} run{'s' * (m.runs > 1)})"
    else:
        txt = f"{m:10.4f} s"
    print(f"[bench] {task:34s} level {level}  {txt} {extra}", file=sys.stderr, flush=True)


def safe_run(runner: Runner, label: str, level: int, fn: Callable[..., dict], /,
             **kwargs) -> dict | None:
    """Run a worker; on failure print the error and return None (the row gets NaN)."""
    try:
        return runner(fn, **kwargs)
    except Exception as exc:  # a peer may be missing, a worker may be killed
        print(f"[bench] {label} level {level} FAILED: {type(exc).__name__}: {exc}",
              file=sys.stderr, flush=True)
        return None


def sphere_fields(level: int) -> tuple[Mesh, np.ndarray, np.ndarray]:
    """The icosphere of ``level`` with U (rotation field about x) and V (tangent
    gradient of z), both (F, 3), sampled at face points of the unit sphere."""
    from covder.shapes import analytic as an
    from covder.shapes import icosphere

    mesh = icosphere(level)
    U = an.sample_face_field(mesh, an.UNIT_SPHERE, an.rotation_field())
    V = an.sample_face_field(mesh, an.UNIT_SPHERE, an.linear_gradient_field())
    return mesh, U, V


def loadavg() -> float:
    """The 1-minute load average (rounded to 0.01; NaN where the OS has none)."""
    try:
        return round(os.getloadavg()[0], 2)
    except OSError:
        return float("nan")
