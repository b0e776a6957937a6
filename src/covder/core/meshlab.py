"""pymeshlab, loaded so that its TBB and adobe-lagrange's never clash.

pymeshlab and adobe-lagrange each bundle a ``libtbb.so.12``; lagrange's is the newer one
and serves both, pymeshlab's lacks symbols lagrange needs. Whichever library is loaded
first wins, so :func:`preload_tbb` (called by ``import covder``) maps lagrange's TBB
before anything else can, without importing lagrange itself.
"""

from __future__ import annotations

import ctypes
import importlib.util
import os
import sys
from types import ModuleType

import numpy as np

from covder.core.mesh import Mesh

__all__ = ["preload_tbb", "pymeshlab_module", "mesh_from_meshset"]


def _lagrange_tbb() -> str | None:
    spec = importlib.util.find_spec("lagrange")
    if spec is None or not spec.submodule_search_locations:
        return None
    for folder in spec.submodule_search_locations:
        path = os.path.join(folder, "libtbb.so.12")
        if os.path.exists(path):
            return path
    return None


def preload_tbb() -> None:
    """Map adobe-lagrange's TBB globally if lagrange is installed and pymeshlab not loaded.

    A no-op when pymeshlab is already imported (its TBB is then resident) or lagrange
    is absent; it never imports either package. Safe to call any number of times.

    Examples
    --------
    >>> from covder.core.meshlab import preload_tbb
    >>> preload_tbb()  # returns None whatever is installed
    """
    if "pymeshlab" in sys.modules or "lagrange" in sys.modules:
        return
    path = _lagrange_tbb()
    if path is not None:
        try:
            ctypes.CDLL(path, mode=ctypes.RTLD_GLOBAL)
        except OSError:
            pass


def pymeshlab_module() -> ModuleType:
    """The ``pymeshlab`` module, imported after :func:`preload_tbb`.

    Returns
    -------
    types.ModuleType
        ``pymeshlab``.

    Examples
    --------
    >>> from covder.core.meshlab import pymeshlab_module
    >>> pml = pymeshlab_module()
    >>> pml.__name__, hasattr(pml, "MeshSet")
    ('pymeshlab', True)
    """
    preload_tbb()
    import pymeshlab

    return pymeshlab


def mesh_from_meshset(ms) -> Mesh:
    """The current mesh of a ``pymeshlab.MeshSet`` as a validated :class:`Mesh`.

    Parameters
    ----------
    ms : pymeshlab.MeshSet
        A mesh set with a current mesh (closed: the Mesh's default validation).

    Returns
    -------
    Mesh
        Its vertices (float64) and faces (int64), validated and oriented outward.

    Raises
    ------
    MeshError
        If the current mesh fails :class:`Mesh` validation.

    Examples
    --------
    >>> from covder.core.meshlab import mesh_from_meshset, pymeshlab_module
    >>> ms = pymeshlab_module().MeshSet()
    >>> ms.create_sphere(subdiv=1)
    >>> mesh_from_meshset(ms)
    Mesh(n_vertices=42, n_faces=80, n_edges=120, genus=0)
    """
    m = ms.current_mesh()
    return Mesh(np.asarray(m.vertex_matrix(), dtype=np.float64),
                np.asarray(m.face_matrix(), dtype=np.int64))
