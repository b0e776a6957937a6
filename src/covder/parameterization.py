"""``covder.parameterization``: the public path of :mod:`covder.apps.parameterization`
(README, Public API). Figure 8: local parameterization from commuting flows (Section
4.4).

The code lives in the layered package; this module re-exports its public names
(``__all__``) with a plain import, no import hook."""

from __future__ import annotations

from covder.apps.parameterization import *  # noqa: F403  (its __all__)
from covder.apps.parameterization import __all__  # noqa: F401
