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
from covder.core.repair import WELD_TOLERANCE, RepairReport, repair_mesh

__all__ = ["load_mesh", "save_mesh", "read_mesh_arrays", "atomic_path", "save_npz",
           "load_npz", "COMPONENTS"]

#: what ``load_mesh(components=...)`` keeps
COMPONENTS = ("all", "largest")

log = logging.getLogger(__name__)


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike, suffix: str | None = None) -> Iterator[str]:
    """Yield a temporary path next to ``path``; rename it onto ``path`` on success.

    The temporary keeps the destination's extension (writers such as pymeshlab and
    matplotlib choose the format from it) and gets ordinary file permissions. On error
    it is removed and ``path`` is left as it was: a killed process never leaves a
    half-written file under the final name.

    Parameters
    ----------
    path : str or os.PathLike
        The destination; its folder is created if missing.
    suffix : str, optional
        The temporary's extension (default: ``path``'s last suffix).

    Yields
    ------
    str
        The temporary path to write to.

    Examples
    --------
    >>> import os, tempfile
    >>> from covder.core.io import atomic_path
    >>> tmp_dir = tempfile.TemporaryDirectory()
    >>> folder = tmp_dir.name
    >>> target = os.path.join(folder, "out.txt")
    >>> with atomic_path(target) as tmp:
    ...     with open(tmp, "w") as fh:
    ...         _ = fh.write("done")
    ...     print(os.path.exists(target))
    False
    >>> from pathlib import Path
    >>> Path(target).read_text()
    'done'
    >>> tmp_dir.cleanup()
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
    """Write arrays to an ``.npz`` atomically (:func:`atomic_path`).

    Compressed unless told otherwise: large bases are faster to write and read raw.

    Parameters
    ----------
    path : str or os.PathLike
        The destination file.
    compress : bool, default True
        ``numpy.savez_compressed`` or ``numpy.savez``.
    **arrays : array_like
        The arrays, by name.

    Examples
    --------
    >>> import os, tempfile
    >>> import numpy as np
    >>> from covder.core.io import load_npz, save_npz
    >>> tmp_dir = tempfile.TemporaryDirectory()
    >>> path = os.path.join(tmp_dir.name, "a.npz")
    >>> save_npz(path, x=np.arange(3), level=2)
    >>> sorted(load_npz(path))
    ['level', 'x']
    >>> tmp_dir.cleanup()
    """
    with atomic_path(path, suffix=".npz") as tmp:
        (np.savez_compressed if compress else np.savez)(tmp, **arrays)


def load_npz(path: str | os.PathLike) -> dict[str, np.ndarray]:
    """Read every array of an ``.npz`` into a dict (0-d arrays become Python scalars).

    Parameters
    ----------
    path : str or os.PathLike
        The file (no pickled objects are read).

    Returns
    -------
    dict of str to numpy.ndarray or scalar
        Each array by name.

    Examples
    --------
    >>> import os, tempfile
    >>> import numpy as np
    >>> from covder.core.io import load_npz, save_npz
    >>> tmp_dir = tempfile.TemporaryDirectory()
    >>> path = os.path.join(tmp_dir.name, "a.npz")
    >>> save_npz(path, x=np.arange(3), level=2)
    >>> data = load_npz(path)
    >>> data["x"].tolist(), data["level"]
    ([0, 1, 2], 2)
    >>> tmp_dir.cleanup()
    """
    with np.load(path, allow_pickle=False) as z:
        return {k: (z[k].item() if z[k].ndim == 0 else z[k]) for k in z.files}


def read_mesh_arrays(path: str | os.PathLike) -> tuple[np.ndarray, np.ndarray, int]:
    """The arrays of a mesh file in any format pymeshlab reads, not validated.

    Unreferenced vertices are removed (logged).

    Parameters
    ----------
    path : str or os.PathLike
        The mesh file.

    Returns
    -------
    vertices : numpy.ndarray
        (n, 3) float64.
    faces : numpy.ndarray
        (m, 3) int64.
    removed : int
        The number of unreferenced vertices removed.

    Raises
    ------
    MeshError
        Missing, empty or unreadable file, or a file with no faces.

    Examples
    --------
    >>> import os, tempfile
    >>> from covder.core.io import read_mesh_arrays, save_mesh
    >>> from covder.shapes import icosphere
    >>> tmp_dir = tempfile.TemporaryDirectory()
    >>> path = os.path.join(tmp_dir.name, "s.ply")
    >>> save_mesh(icosphere(1), path)
    >>> v, f, removed = read_mesh_arrays(path)
    >>> v.shape, f.shape, removed
    ((42, 3), (80, 3), 0)
    >>> read_mesh_arrays(path + ".missing")
    Traceback (most recent call last):
    ...
    covder.core.validation.MeshError: ...: no such file
    >>> tmp_dir.cleanup()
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
    return (np.asarray(m.vertex_matrix(), dtype=np.float64),
            np.asarray(m.face_matrix(), dtype=np.int64), removed)


def load_mesh(
    path: str | os.PathLike, *, closed: bool = True, components: str = "all",
    repair: bool = False, weld_tolerance: float = WELD_TOLERANCE,
    min_component_faces: int = 0,
) -> Mesh:
    """Read a triangle mesh in any format pymeshlab reads and validate it.

    Unreferenced vertices (common in scans) are removed, and a log message says how
    many. Nothing else is changed unless asked: a mesh that needs repair is refused
    with a :class:`MeshError` naming the defect.

    Parameters
    ----------
    path : str or os.PathLike
        The mesh file (.ply, .obj, .off, .stl, ...).
    closed : bool, default True
        Require a closed surface (:class:`~covder.core.mesh.Mesh`).
    components : {"all", "largest"}, default "all"
        Keep every connected component, or only the one with the most faces (the
        others are dropped, and a log message says how many).
    repair : bool, default False
        Repair the mesh first (:func:`covder.core.repair.repair_mesh`: weld coincident
        vertices within ``weld_tolerance`` × the mean edge length, remove zero-area
        and duplicate faces, split or drop non-manifold edges and vertices, orient the
        faces coherently); a warning logs what changed, counted per kind.
    weld_tolerance : float, default WELD_TOLERANCE
        With ``repair``, the welding distance relative to the mean edge length.
    min_component_faces : int, default 0
        With ``repair``, drop the components of fewer faces (0: keep all).

    Returns
    -------
    Mesh
        The validated mesh.

    Raises
    ------
    MeshError
        Missing, empty or unreadable file, a file with no faces, or any failure of
        :class:`~covder.core.mesh.Mesh` validation (the message names the file).
    ValueError
        An unknown ``components``, or ``min_component_faces`` without ``repair``.

    Examples
    --------
    >>> import os, tempfile
    >>> from covder import load_mesh, save_mesh
    >>> from covder.shapes import sphere_with_speck
    >>> tmp_dir = tempfile.TemporaryDirectory()
    >>> path = os.path.join(tmp_dir.name, "scan.ply")
    >>> save_mesh(sphere_with_speck(1), path)
    >>> load_mesh(path).n_components
    2
    >>> load_mesh(path, components="largest")
    Mesh(n_vertices=42, n_faces=80, n_edges=120, genus=0)
    >>> tmp_dir.cleanup()
    """
    if components not in COMPONENTS:
        raise ValueError(f"components must be one of {COMPONENTS}; got {components!r}")
    if min_component_faces and not repair:
        raise ValueError("min_component_faces is a repair step: pass repair=True")
    path = Path(path)
    v, f, _ = read_mesh_arrays(path)
    report: RepairReport | None = None
    try:
        if repair:
            v, f, report = repair_mesh(v, f, weld_tolerance=weld_tolerance,
                                       min_component_faces=min_component_faces)
            log.warning("%s: repaired: %s", path, report)
        mesh = Mesh(v, f, closed=closed)
    except MeshError as exc:
        done = f" (after the repair: {report})" if report is not None else ""
        raise type(exc)(f"{path}: {exc}{done}") from None
    if components == "largest" and mesh.n_components > 1:
        kept = mesh.components[0]
        log.warning("%s: kept the largest of %d components (%d of %d faces)", path,
                    mesh.n_components, kept.n_faces, mesh.n_faces)
        mesh = mesh.component_mesh(0)
    return mesh


def save_mesh(mesh: Mesh, path: str | os.PathLike) -> None:
    """Write ``mesh`` in the format named by the extension (.ply, .obj, .off, ...).

    Atomically (:func:`atomic_path`), at double precision where the format allows
    (binary PLY).

    Parameters
    ----------
    mesh : Mesh
        The mesh.
    path : str or os.PathLike
        The destination; its extension picks the format.

    Examples
    --------
    >>> import os, tempfile
    >>> import numpy as np
    >>> from covder import load_mesh, save_mesh
    >>> from covder.shapes import icosphere
    >>> tmp_dir = tempfile.TemporaryDirectory()
    >>> path = os.path.join(tmp_dir.name, "s.ply")
    >>> mesh = icosphere(1)
    >>> save_mesh(mesh, path)
    >>> bool(np.array_equal(load_mesh(path).vertices, mesh.vertices))
    True
    >>> tmp_dir.cleanup()
    """

    pml = pymeshlab_module()
    ms = pml.MeshSet()
    ms.add_mesh(pml.Mesh(mesh.vertices, mesh.faces))
    with atomic_path(path) as tmp:
        kw = {"binary": True} if str(path).endswith(".ply") else {}
        ms.save_current_mesh(tmp, save_vertex_color=False, **kw)
