"""Checks of scalar arguments shared by the applications (clear errors, never a NaN)."""

from __future__ import annotations

import numpy as np

from covder.core.mesh import Mesh


def check_time(t: float) -> float:
    """``t`` as a finite float; a ``ValueError`` naming the value otherwise."""
    try:
        t = float(t)
    except (TypeError, ValueError):
        raise ValueError(f"t must be a real number; got {t!r}") from None
    if not np.isfinite(t):
        raise ValueError(f"t must be finite; got {t}")
    return t


def check_mesh(mesh: Mesh) -> Mesh:
    """``mesh`` itself if it is a :class:`Mesh`; a ``ValueError`` naming its type otherwise."""
    if not isinstance(mesh, Mesh):
        raise ValueError(f"mesh must be a covder.Mesh; got {type(mesh).__name__}")
    return mesh
