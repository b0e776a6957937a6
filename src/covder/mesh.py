"""``covder.mesh``: the public path of :mod:`covder.core.mesh` (README, Public API).
Triangle meshes: validation at the door and cached derived quantities.

The code lives in the layered package; this module re-exports its public names with
plain imports (no import hook)."""

from __future__ import annotations

from covder.core.mesh import (
    Mesh,
    MeshError,
    OpenMeshError,
    cross_rows,
)

__all__ = [
    "Mesh",
    "MeshError",
    "OpenMeshError",
    "cross_rows",
]
