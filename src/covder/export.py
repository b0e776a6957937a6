"""``covder.export``: the public path of :mod:`covder.tools.export` (README, Public API).
Exchange formats: meshes and their fields as files ParaView (or polyscope via meshio)
opens, so any figure's data can be inspected in 3-D.

The code lives in the layered package; this module re-exports its public names with
plain imports (no import hook)."""

from __future__ import annotations

from covder.tools.export import (
    fields_of_npz,
    npz_to_vtk,
    save_fields,
)

__all__ = [
    "save_fields",
    "npz_to_vtk",
    "fields_of_npz",
]
