"""``covder.export``: the public path of :mod:`covder.tools.export` (README, Public API).
Exchange formats: meshes and their fields as files ParaView (or polyscope via meshio)
opens, so any figure's data can be inspected in 3-D.

The code lives in the layered package; this module re-exports its public names
(``__all__``) with a plain import, no import hook."""

from __future__ import annotations

from covder.tools.export import *  # noqa: F403  (its __all__)
from covder.tools.export import __all__  # noqa: F401
