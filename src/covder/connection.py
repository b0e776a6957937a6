"""``covder.connection``: the public path of :mod:`covder.apps.connection` (README, Public
API). The connection (Bochner) Laplacian ∇*∇ from the discrete ∇ (beyond the paper,
issue 7).

The code lives in the layered package; this module re-exports its public names with
plain imports (no import hook)."""

from __future__ import annotations

from covder.apps.connection import (
    SMOOTHING_METHODS,
    connection_laplacian,
    connection_spectrum,
    smooth_field,
)

__all__ = [
    "connection_laplacian",
    "connection_spectrum",
    "smooth_field",
    "SMOOTHING_METHODS",
]
