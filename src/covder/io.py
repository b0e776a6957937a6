"""``covder.io``: the public path of :mod:`covder.core.io` (README, Public API). Reading
and writing meshes and result files, atomically.

The code lives in the layered package; this module re-exports its public names
(``__all__``) with a plain import, no import hook."""

from __future__ import annotations

from covder.core.io import *  # noqa: F403  (its __all__)
from covder.core.io import __all__  # noqa: F401
