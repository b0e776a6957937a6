"""``covder.flowlines``: the public path of :mod:`covder.core.flowlines` (README, Public
API). Flow lines of piecewise-constant face vector fields.

The code lives in the layered package; this module re-exports its public names with
plain imports (no import hook)."""

from __future__ import annotations

from covder.core.flowlines import (
    STOP_REASONS,
    FlowLines,
    barycentric_coordinates,
    join_polylines,
    seed_faces,
    seed_points,
    trace,
    trace_both_ways,
)

__all__ = [
    "FlowLines",
    "trace",
    "trace_both_ways",
    "seed_faces",
    "seed_points",
    "barycentric_coordinates",
    "join_polylines",
    "STOP_REASONS",
]
