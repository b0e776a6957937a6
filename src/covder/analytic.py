"""``covder.analytic``: the public path of :mod:`covder.shapes.analytic` (README, Public
API). Analytic references on smooth implicit surfaces (unit sphere, ellipsoids).

The code lives in the layered package; this module re-exports its public names
(``__all__``) with a plain import, no import hook."""

from __future__ import annotations

from covder.shapes.analytic import *  # noqa: F403  (its __all__)
from covder.shapes.analytic import __all__  # noqa: F401
