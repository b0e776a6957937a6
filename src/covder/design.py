"""``covder.design``: the public path of :mod:`covder.apps.design` (README, Public API).
Vector-field design (Sections 4.2 and 5.2; Figures 5, 9, 10, 11 and 12).

The code lives in the layered package; this module re-exports its public names
(``__all__``) with a plain import, no import hook."""

from __future__ import annotations

from covder.apps.design import *  # noqa: F403  (its __all__)
from covder.apps.design import __all__  # noqa: F401
