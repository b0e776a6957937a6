"""``covder.operators``: the public path of :mod:`covder.reduced.operators` and
:mod:`covder.core.operators` (README, Public API). The paper's operators in reduced
bases (Sections 4–5): D̃_U in a ScalarBasis, ∇̃_U V through it (eq. 10), and ∇̃_U, ∇̃V,
[U, ·] as k × k matrices in …

The code lives in the layered package; this module re-exports its public names with
plain imports (no import hook)."""

from __future__ import annotations

from covder.core.operators import (
    averaging_matrix,
    crouzeix_raviart_gradient,
    directional_derivative,
    face_frames,
    face_gradient,
    rotate_90,
)
from covder.reduced.operators import (
    DEFAULT_N_SCALAR,
    covariant_derivative,
    lie_bracket_matrix,
    nabla_u_matrix,
    nabla_v_matrix,
    reduced_directional_matrix,
    scalar_gradients,
)

__all__ = [
    "covariant_derivative",
    "scalar_gradients",
    "reduced_directional_matrix",
    "nabla_u_matrix",
    "nabla_v_matrix",
    "lie_bracket_matrix",
    "DEFAULT_N_SCALAR",
    "averaging_matrix",
    "crouzeix_raviart_gradient",
    "face_gradient",
    "directional_derivative",
    "rotate_90",
    "face_frames",
]
