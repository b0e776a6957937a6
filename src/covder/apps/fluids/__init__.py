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
    viscous_rate_coefficient,
    vorticity_histogram_distance,
    vorticity_maxima,
)
from covder.apps.fluids.integrate import (
    METHODS,
    PROGRESS_EVERY,
    Simulation,
    method_tag,
    simulate,
)
from covder.apps.fluids.model import FluidModel
from covder.apps.fluids.projection import CurlProjection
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
    "CurlProjection", "FluidModel", "Simulation", "simulate",
    "steady_state_residual", "killing_field", "harmonic_stream_field", "eigenvalue_group",
    "mean_norm", "periodic_initial_state", "SphereRotation", "vorticity_histogram_distance",
    "tangent_frame", "place_vortices", "point_vortex_state", "vorticity_maxima",
    "track_cores", "merge_events", "method_tag", "viscous_rate_coefficient", "METHODS",
    "VORTEX_KINDS", "PROGRESS_EVERY",
]

#: removed names -> what replaces them (the message of ``covder.fluids.<name>``)
REMOVED = {
    "euler_rhs": "the Euler right-hand side is FluidModel.rhs (in basis coefficients); "
                 "steady_state_residual measures it on the mesh for any field",
    "curl_projection": "CurlProjection(scalar) (a VectorBasis's: CurlProjection(basis.scalar))",
    "track_vortices": "track_cores follows the cores of every configuration (pairs too)",
    "VISCOUS_OPERATORS": "the viscous term is the deformation operator; the Hodge one is "
                         "covder.experiments.ablations.hodge_viscous_form",
    "POISSON": "the Poisson solve is the Galerkin one; the spectral one is "
               "covder.experiments.ablations.spectral_poisson_matrix",
    "CURLS": "the rotated gradients follow the scalar basis (CurlProjection.curl); the "
             "paper's J∇̃φ is covder.experiments.ablations.face_rotated_gradients",
}


def __getattr__(name: str) -> object:
    if name in REMOVED:
        raise AttributeError(f"covder.fluids.{name} was removed: {REMOVED[name]}")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
