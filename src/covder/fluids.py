"""``covder.fluids``: the public path of :mod:`covder.apps.fluids` (README, Public API).
Euler fluids in a reduced VectorBasis (Section 5.3; Figures 13–16), and viscosity.

The code lives in the layered package; this module re-exports its public names with
plain imports (no import hook)."""

from __future__ import annotations

from covder.apps.fluids import (
    METHODS,
    PROGRESS_EVERY,
    VORTEX_KINDS,
    CurlProjection,
    FluidModel,
    Simulation,
    SphereRotation,
    curl_projection,
    eigenvalue_group,
    harmonic_stream_field,
    killing_field,
    mean_norm,
    merge_events,
    method_tag,
    periodic_initial_state,
    place_vortices,
    point_vortex_state,
    simulate,
    steady_state_residual,
    tangent_frame,
    track_cores,
    viscous_rate_coefficient,
    vorticity_histogram_distance,
    vorticity_maxima,
)
from covder.apps.fluids import __getattr__ as __getattr__  # removed names

__all__ = [
    "CurlProjection",
    "curl_projection",
    "FluidModel",
    "Simulation",
    "simulate",
    "steady_state_residual",
    "killing_field",
    "harmonic_stream_field",
    "eigenvalue_group",
    "mean_norm",
    "periodic_initial_state",
    "SphereRotation",
    "vorticity_histogram_distance",
    "tangent_frame",
    "place_vortices",
    "point_vortex_state",
    "vorticity_maxima",
    "track_cores",
    "merge_events",
    "method_tag",
    "viscous_rate_coefficient",
    "METHODS",
    "VORTEX_KINDS",
    "PROGRESS_EVERY",
]
