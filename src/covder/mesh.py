"""``covder.mesh``: the public path of :mod:`covder.core.mesh` (README, Public API).
Triangle meshes: validation at the door and cached derived quantities.

The code lives in the layered package; this module re-exports its public names
(``__all__``) with a plain import, no import hook."""

from __future__ import annotations

from covder.core.mesh import *  # noqa: F403  (its __all__)
from covder.core.mesh import __all__  # noqa: F401
