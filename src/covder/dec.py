"""``covder.dec``: the public path of :mod:`covder.core.dec` (README, Public API). Discrete
exterior calculus on a triangle mesh (Hirani 2003; Desbrun et al. 2005).

The code lives in the layered package; this module re-exports its public names
(``__all__``) with a plain import, no import hook."""

from __future__ import annotations

from covder.core.dec import *  # noqa: F403  (its __all__)
from covder.core.dec import __all__  # noqa: F401
