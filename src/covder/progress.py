"""``covder.progress``: the public path of :mod:`covder.core.progress` (README, Public
API). Progress of long loops: a log line per step (level, field, simulated time …) and,
when enabled and stderr is a terminal, a one-line progress bar.

The code lives in the layered package; this module re-exports its public names with
plain imports (no import hook)."""

from __future__ import annotations

from covder.core.progress import (
    Bar,
    bars_enabled,
    enable_bars,
    track,
)

__all__ = [
    "track",
    "enable_bars",
    "bars_enabled",
    "Bar",
]
