"""``covder.compare``: the public path of :mod:`covder.tools.compare` (README, Public API).
Compare two runs' result tables: the reproducibility check behind the robustness tests
and the SLURM-vs-local cluster test.

The code lives in the layered package; this module re-exports its public names with
plain imports (no import hook)."""

from __future__ import annotations

from covder.tools.compare import (
    TIMING_COLUMNS,
    compare_table_dirs,
    compare_tables,
    is_timing_column,
)

__all__ = [
    "TIMING_COLUMNS",
    "is_timing_column",
    "compare_tables",
    "compare_table_dirs",
]
