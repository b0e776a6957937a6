"""``covder.operators``: the public path of :mod:`covder.reduced.operators`,
:mod:`covder.core.operators` (README, Public API). The paper's operators in reduced
bases (Sections 4–5): D̃_U in a ScalarBasis, ∇̃_U V through it (eq. 10), and ∇̃_U, ∇̃V,
[U, ·] as k × k matrices in …

The code lives in the layered package; this module re-exports its public names
(``__all__``) with a plain import, no import hook."""

from __future__ import annotations

from covder.core.operators import *  # noqa: F403  (its __all__)
from covder.core.operators import __all__ as _second
from covder.reduced.operators import *  # noqa: F403  (its __all__)
from covder.reduced.operators import __all__ as _first

__all__ = [*_first, *_second]
