"""``covder.curvature``: the public path of :mod:`covder.apps.curvature` (README, Public
API). The shape operator from the covariant-derivative machinery (beyond the paper,
issue 7).

The code lives in the layered package; this module re-exports its public names
(``__all__``) with a plain import, no import hook."""

from __future__ import annotations

from covder.apps.curvature import *  # noqa: F403  (its __all__)
from covder.apps.curvature import __all__  # noqa: F401
