"""``covder.connection``: the public path of :mod:`covder.apps.connection` (README, Public
API). The connection (Bochner) Laplacian ∇*∇ from the discrete ∇ (beyond the paper,
issue 7).

The code lives in the layered package; this module re-exports its public names
(``__all__``) with a plain import, no import hook."""

from __future__ import annotations

from covder.apps.connection import *  # noqa: F403  (its __all__)
from covder.apps.connection import __all__  # noqa: F401
