"""``covder.io``: the public path of :mod:`covder.core.io` (README, Public API). Reading
and writing meshes and result files, atomically.

The code lives in the layered package; this module re-exports its public names with
plain imports (no import hook)."""

from __future__ import annotations

from covder.core.io import (
    atomic_path,
    load_mesh,
    load_npz,
    save_mesh,
    save_npz,
)

__all__ = [
    "load_mesh",
    "save_mesh",
    "atomic_path",
    "save_npz",
    "load_npz",
]
