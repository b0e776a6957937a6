"""``covder.compare``: the public path of :mod:`covder.tools.compare` (README, Public API).
Compare two runs' result tables: the reproducibility check behind the robustness tests
and the SLURM-vs-local cluster test.

The code lives in the layered package; this module re-exports its public names
(``__all__``) with a plain import, no import hook."""

from __future__ import annotations

from covder.tools.compare import *  # noqa: F403  (its __all__)
from covder.tools.compare import __all__  # noqa: F401
