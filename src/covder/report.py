"""``covder.report``: the public path of :mod:`covder.tools.report` (README, Public API).
The tables page of the Snakemake report (``make report`` → ``results/report.html``).

The code lives in the layered package; this module re-exports its public names
(``__all__``) with a plain import, no import hook."""

from __future__ import annotations

from covder.tools.report import *  # noqa: F403  (its __all__)
from covder.tools.report import __all__  # noqa: F401
