"""``covder.eigensolver``: the public path of :mod:`covder.reduced.eigensolver` (README,
Public API). Smallest eigenpairs of the sparse symmetric pencils behind the reduced
bases.

The code lives in the layered package; this module re-exports its public names
(``__all__``) with a plain import, no import hook."""

from __future__ import annotations

from covder.reduced.eigensolver import *  # noqa: F403  (its __all__)
from covder.reduced.eigensolver import __all__  # noqa: F401
