"""``covder.parameterization``: the public path of :mod:`covder.apps.parameterization`
(README, Public API). Figure 8: local parameterization from commuting flows (Section
4.4).

The code lives in the layered package; this module re-exports its public names with
plain imports (no import hook)."""

from __future__ import annotations

from covder.apps.parameterization import (
    CommutingField,
    bracket_energy,
    commuting_field,
    grid_lines,
    inner_product_matrix,
)

__all__ = [
    "CommutingField",
    "commuting_field",
    "inner_product_matrix",
    "bracket_energy",
    "grid_lines",
]
