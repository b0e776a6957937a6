"""``covder.progress``: the public path of :mod:`covder.core.progress` (README, Public
API). Progress of long loops: a log line per step (level, field, simulated time …) and,
when enabled and stderr is a terminal, a one-line progress bar.

The code lives in the layered package; this module re-exports its public names
(``__all__``) with a plain import, no import hook."""

from __future__ import annotations

from covder.core.progress import *  # noqa: F403  (its __all__)
from covder.core.progress import __all__  # noqa: F401
