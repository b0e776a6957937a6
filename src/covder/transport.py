"""``covder.transport``: the public path of :mod:`covder.apps.transport` (README, Public
API). Parallel transport along the flow of a vector field (Section 4.3, eq. 12).

The code lives in the layered package; this module re-exports its public names with
plain imports (no import hook)."""

from __future__ import annotations

from covder.apps.transport import (
    METHODS,
    face_variation,
    parallel_transport,
    scalar_derivative_matrix,
    transport_coefficients,
    transport_norm,
    transport_operator,
)

__all__ = [
    "METHODS",
    "transport_operator",
    "transport_coefficients",
    "parallel_transport",
    "scalar_derivative_matrix",
    "transport_norm",
    "face_variation",
]
