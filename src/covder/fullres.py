"""``covder.fullres``: the public path of :mod:`covder.apps.fullres` (README, Public API).
Full-resolution ("hat basis") covariant derivative, parallel transport and advection.

The code lives in the layered package; this module re-exports its public names
(``__all__``) with a plain import, no import hook."""

from __future__ import annotations

from covder.apps.fullres import *  # noqa: F403  (its __all__)
from covder.apps.fullres import __all__  # noqa: F401
