"""``covder.dec``: the public path of :mod:`covder.core.dec` (README, Public API). Discrete
exterior calculus on a triangle mesh (Hirani 2003; Desbrun et al. 2005).

The code lives in the layered package; this module re-exports its public names with
plain imports (no import hook)."""

from __future__ import annotations

from covder.core.dec import (
    DUALS,
    barycentric_gradients,
    cotan_stiffness,
    d0,
    d1,
    face_averaging,
    hodge_laplacian,
    laplacian0_pencil,
    laplacian1_pencil,
    laplacian2_pencil,
    p1_gradient,
    p1_pencil,
    resolve_dual,
    star0,
    star1,
    star2,
    triangulation_quality,
    whitney_sharp,
    whitney_sharp_coefficients,
)

__all__ = [
    "d0",
    "d1",
    "star0",
    "star1",
    "star2",
    "resolve_dual",
    "laplacian0_pencil",
    "laplacian1_pencil",
    "laplacian2_pencil",
    "hodge_laplacian",
    "barycentric_gradients",
    "whitney_sharp",
    "whitney_sharp_coefficients",
    "cotan_stiffness",
    "p1_pencil",
    "p1_gradient",
    "face_averaging",
    "triangulation_quality",
    "DUALS",
]
