"""``covder.flowlines``: the public path of :mod:`covder.core.flowlines` (README, Public
API). Flow lines of piecewise-constant face vector fields.

The code lives in the layered package; this module re-exports its public names
(``__all__``) with a plain import, no import hook."""

from __future__ import annotations

from covder.core.flowlines import *  # noqa: F403  (its __all__)
from covder.core.flowlines import __all__  # noqa: F401
