"""Euler fluids in a reduced VectorBasis (Section 5.3; Figures 13–16), and viscosity.

The model and its equations are described in :mod:`~covder.apps.fluids.model`; the
divergence-free projection is :mod:`~covder.apps.fluids.projection`, time integration
:mod:`~covder.apps.fluids.integrate`, initial states :mod:`~covder.apps.fluids.states`
and measures of a flow :mod:`~covder.apps.fluids.diagnostics`. The figures'
experiments are in :mod:`covder.experiments.fluids`.
"""

from __future__ import annotations

from covder.apps.fluids.diagnostics import (
    eigenvalue_group,
    mean_norm,
    merge_events,
    steady_state_residual,
    track_cores,
    track_vortices,
    viscous_rate_coefficient,
    vorticity_histogram_distance,
    vorticity_maxima,
)
from covder.apps.fluids.integrate import METHODS, Simulation, method_tag, simulate
from covder.apps.fluids.model import VISCOUS_OPERATORS, FluidModel, euler_rhs
from covder.apps.fluids.projection import CURLS, POISSON, CurlProjection, curl_projection
from covder.apps.fluids.states import (
    VORTEX_KINDS,
    SphereRotation,
    harmonic_stream_field,
    killing_field,
    periodic_initial_state,
    place_vortices,
    point_vortex_state,
    tangent_frame,
)

__all__ = [
    "CurlProjection", "curl_projection", "FluidModel", "Simulation", "euler_rhs", "simulate",
    "steady_state_residual", "killing_field", "harmonic_stream_field", "eigenvalue_group",
    "mean_norm", "periodic_initial_state", "SphereRotation", "vorticity_histogram_distance",
    "tangent_frame", "place_vortices", "point_vortex_state", "track_vortices",
    "vorticity_maxima", "track_cores", "merge_events", "method_tag",
    "viscous_rate_coefficient", "POISSON", "CURLS", "METHODS", "VORTEX_KINDS",
    "VISCOUS_OPERATORS",
]
