"""``covder.basis``: the public path of :mod:`covder.reduced.basis` (README, Public API).
Reduced eigenbases (Section 5.1): scalar face functions and tangent face fields.

The code lives in the layered package; this module re-exports its public names
(``__all__``) with a plain import, no import hook."""

from __future__ import annotations

from covder.reduced.basis import *  # noqa: F403  (its __all__)
from covder.reduced.basis import __all__  # noqa: F401
