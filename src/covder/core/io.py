"""Reading and writing meshes and result files, atomically.

Every writer goes through :func:`atomic_path`: data is written to a temporary file
in the destination folder and renamed into place, so a killed process never leaves
a half-written file under the final name.
"""

from __future__ import annotations

import contextlib
import logging
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path

import numpy as np

from covder.core.mesh import Mesh, MeshError
from covder.core.meshlab import pymeshlab_module

__all__ = ["load_mesh", "save_mesh", "atomic_path", "save_npz", "load_npz"]

log = logging.getLogger(__name__)


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike, suffix: str | None = None) -> Iterator[str]:
    """Yield a temporary path next to ``path``; rename it onto ``path`` on success.

    The temporary keeps the destination's extension (writers such as pymeshlab and
    matplotlib choose the format from it). On error it is removed.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    ext = suffix if suffix is not None else "".join(path.suffixes[-1:])
    fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=ext, dir=path.parent)
    os.close(fd)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)  # mkstemp makes 0600; results are ordinary files
    try:
        yield tmp
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def save_npz(path: str | os.PathLike, *, compress: bool = True, **arrays) -> None:
    """Write arrays to an ``.npz`` atomically (compressed unless told otherwise:
    large bases are faster to write and read raw)."""
    with atomic_path(path, suffix=".npz") as tmp:
        (np.savez_compressed if compress else np.savez)(tmp, **arrays)


def load_npz(path: str | os.PathLike) -> dict[str, np.ndarray]:
    """Read every array of an ``.npz`` into a dict (0-d arrays become Python scalars)."""
    with np.load(path, allow_pickle=False) as z:
        return {k: (z[k].item() if z[k].ndim == 0 else z[k]) for k in z.files}


def load_mesh(path: str | os.PathLike, *, closed: bool = True) -> Mesh:
    """Read a triangle mesh in any format pymeshlab reads and validate it.

    Unreferenced vertices (common in scans) are removed, and a log message says how
    many. Duplicate vertices are *not* merged: a surface that needs merging to be
    closed is reported as open, so the user decides.

    Raises
    ------
    MeshError
        Missing, empty or unreadable file, a file with no faces, or any failure of
        :class:`~covder.mesh.Mesh` validation (the message names the file).
    """

    path = Path(path)
    if not path.exists():
        raise MeshError(f"{path}: no such file")
    if path.is_dir():
        raise MeshError(f"{path}: is a directory, not a mesh file")
    if path.stat().st_size == 0:
        raise MeshError(f"{path}: the file is empty")
    pml = pymeshlab_module()
    ms = pml.MeshSet()
    try:
        ms.load_new_mesh(str(path))
    except Exception as exc:  # pymeshlab raises its own PyMeshLabException
        raise MeshError(f"{path}: cannot be read as a mesh ({exc})") from None
    m = ms.current_mesh()
    if m.face_number() == 0:
        raise MeshError(f"{path}: the file has no faces ({m.vertex_number()} vertices)")
    n_before = m.vertex_number()
    ms.meshing_remove_unreferenced_vertices()
    m = ms.current_mesh()
    removed = n_before - m.vertex_number()
    if removed:
        log.warning("%s: removed %d unreferenced vertices", path, removed)
    try:
        return Mesh(np.asarray(m.vertex_matrix(), dtype=np.float64),
                    np.asarray(m.face_matrix(), dtype=np.int64), closed=closed)
    except MeshError as exc:
        raise type(exc)(f"{path}: {exc}") from None


def save_mesh(mesh: Mesh, path: str | os.PathLike) -> None:
    """Write ``mesh`` in the format named by the extension (.ply, .obj, .off, ...),
    atomically, at double precision where the format allows."""

    pml = pymeshlab_module()
    ms = pml.MeshSet()
    ms.add_mesh(pml.Mesh(mesh.vertices, mesh.faces))
    with atomic_path(path) as tmp:
        kw = {"binary": True} if str(path).endswith(".ply") else {}
        ms.save_current_mesh(tmp, save_vertex_color=False, **kw)
