"""``covder.curvature``: the public path of :mod:`covder.apps.curvature` (README, Public
API). The shape operator from the covariant-derivative machinery (beyond the paper,
issue 7).

The code lives in the layered package; this module re-exports its public names with
plain imports (no import hook)."""

from __future__ import annotations

from covder.apps.curvature import (
    ShapeOperator,
    normal_jacobian,
    shape_operator,
    vertex_normals,
)

__all__ = [
    "ShapeOperator",
    "shape_operator",
    "vertex_normals",
    "normal_jacobian",
]
