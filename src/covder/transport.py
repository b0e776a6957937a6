"""``covder.transport``: the public path of :mod:`covder.apps.transport` (README, Public
API). Parallel transport along the flow of a vector field (Section 4.3, eq. 12).

The code lives in the layered package; this module re-exports its public names
(``__all__``) with a plain import, no import hook."""

from __future__ import annotations

from covder.apps.transport import *  # noqa: F403  (its __all__)
from covder.apps.transport import __all__  # noqa: F401
