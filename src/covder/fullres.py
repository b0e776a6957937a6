"""``covder.fullres``: the public path of :mod:`covder.apps.fullres` (README, Public API).
Full-resolution ("hat basis") covariant derivative, parallel transport and advection.

The code lives in the layered package; this module re-exports its public names with
plain imports (no import hook)."""

from __future__ import annotations

from covder.apps.fullres import (
    TRANSPORT_METHODS,
    FullResolutionOperator,
    OperatorParts,
    corrected_inverse_mass,
    frame_blocks,
    full_resolution_advection,
    full_resolution_transport,
    lumped_inverse_mass,
    p1_advection_matrices,
    skew_part,
    vertex_frames,
)

__all__ = [
    "FullResolutionOperator",
    "OperatorParts",
    "full_resolution_transport",
    "full_resolution_advection",
    "vertex_frames",
    "skew_part",
    "frame_blocks",
    "p1_advection_matrices",
    "lumped_inverse_mass",
    "corrected_inverse_mass",
    "TRANSPORT_METHODS",
]
