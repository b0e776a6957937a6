"""``covder.report``: the public path of :mod:`covder.tools.report` (README, Public API).
The tables page of the Snakemake report (``make report`` → ``results/report.html``).

The code lives in the layered package; this module re-exports its public names with
plain imports (no import hook)."""

from __future__ import annotations

from covder.tools.report import (
    TABLE_CAPTIONS,
    render_tables_html,
)

__all__ = [
    "TABLE_CAPTIONS",
    "render_tables_html",
]
