"""``covder.fluids``: the public path of :mod:`covder.apps.fluids` (README, Public API).
Euler fluids in a reduced VectorBasis (Section 5.3; Figures 13–16), and viscosity.

The code lives in the layered package; this module re-exports its public names
(``__all__``) with a plain import, no import hook."""

from __future__ import annotations

from covder.apps.fluids import *  # noqa: F403  (its __all__)
from covder.apps.fluids import __all__, __getattr__  # noqa: F401  (removed names)
