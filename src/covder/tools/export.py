"""Exchange formats: meshes and their fields as files ParaView (or polyscope via meshio)
opens, so any figure's data can be inspected in 3-D.

Face fields become VTK *cell data*, vertex fields *point data*; a vector field keeps its
three ambient components (ParaView's "Glyph" filter draws it as arrows). Writing goes
through meshio, which picks the format from the extension (``.vtu``, ``.vtk``, ``.ply``,
``.obj``, ``.xdmf``, ...), and is atomic: a killed export leaves no half-written file.

    covder.export.save_fields("fig06.vtu", mesh, cell_data={"U": U, "ours": W})
    covder.export.npz_to_vtk("results/experiments/fig06/sphere_L5.npz", "fig06.vtu")

From the shell: ``covder export-vtk EXPERIMENT.npz OUT.vtu`` or, through the workflow,
``snakemake results/vtk/<experiment path>.vtu``.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from covder.core.io import atomic_path, load_mesh
from covder.core.mesh import Mesh

__all__ = ["save_fields", "npz_to_vtk", "fields_of_npz"]


def _as_data(name: str, value: ArrayLike, n: int, where: str) -> NDArray[np.float64]:
    a = np.asarray(value)
    if a.dtype == bool:
        a = a.astype(np.uint8)
    if a.ndim not in (1, 2) or a.shape[0] != n or (a.ndim == 2 and a.shape[1] not in (1, 2, 3)):
        raise ValueError(f"{where} field {name!r} has shape {a.shape}; expected ({n},) or "
                         f"({n}, 3)")
    if not np.issubdtype(a.dtype, np.number):
        raise ValueError(f"{where} field {name!r} is not numeric (dtype {a.dtype})")
    if a.ndim == 2 and a.shape[1] == 2:  # VTK vectors are 3-component: pad planar ones
        a = np.column_stack([a, np.zeros(n)])
    return a


def save_fields(
    path: str | os.PathLike,
    mesh: Mesh | tuple[ArrayLike, ArrayLike],
    cell_data: Mapping[str, ArrayLike] | None = None,
    point_data: Mapping[str, ArrayLike] | None = None,
) -> None:
    """Write a triangle mesh with face (cell) and vertex (point) fields to ``path``.

    A (k, 2) field is padded to 3 components. The format follows the extension (meshio).

    Parameters
    ----------
    path : str or os.PathLike
        The file written (``.vtu``, ``.vtk``, ``.xdmf``, …).
    mesh : Mesh or (vertices (n, 3), faces (m, 3))
    cell_data : mapping of str to array_like, optional
        Face fields, each (m,) or (m, 3).
    point_data : mapping of str to array_like, optional
        Vertex fields, each (n,) or (n, 3).

    Returns
    -------
    None

    Examples
    --------
    >>> import os, tempfile
    >>> import numpy as np
    >>> import covder
    >>> from covder.tools.export import save_fields
    >>> mesh = covder.shapes.icosphere(1)
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = os.path.join(tmp, "sphere.vtu")
    ...     save_fields(path, mesh, {"height": mesh.barycenters[:, 2]})
    ...     os.path.getsize(path) > 0
    True
    """
    import meshio  # imported here: only exporting needs it

    if isinstance(mesh, Mesh):
        vertices, faces = mesh.vertices, mesh.faces
    else:
        vertices, faces = (np.asarray(a) for a in mesh)
    vertices = np.asarray(vertices, dtype=np.float64)
    faces = np.asarray(faces, dtype=np.int64)
    if vertices.ndim != 2 or vertices.shape[1] != 3 or faces.ndim != 2 or faces.shape[1] != 3:
        raise ValueError(f"vertices must be (n, 3) and faces (m, 3); got {vertices.shape} "
                         f"and {faces.shape}")
    m, n = len(faces), len(vertices)
    cells = {k: [_as_data(k, v, m, "cell")] for k, v in (cell_data or {}).items()}
    points = {k: _as_data(k, v, n, "point") for k, v in (point_data or {}).items()}
    out = meshio.Mesh(vertices, [("triangle", faces)], point_data=points, cell_data=cells)
    path = Path(path)
    with atomic_path(path) as tmp:
        meshio.write(tmp, out)  # the temporary keeps the extension, which sets the format


def fields_of_npz(
    arrays: Mapping[str, NDArray], n_vertices: int, n_faces: int
) -> tuple[dict[str, NDArray], dict[str, NDArray]]:
    """Split an experiment's saved arrays into (cell_data, point_data).

    Arrays shaped (m,), (m, 3) are face fields and (n,), (n, 3) vertex fields; a stack
    (k, m[, 3]) — several fields or a time series — becomes ``name_0 … name_{k-1}``.
    Everything else (flow-line polylines, scalars, indices) is not mesh data and is
    skipped. When n == m a 1-D/(·, 3) array is taken as a face field.

    Parameters
    ----------
    arrays : mapping of str to ndarray
        The saved arrays.
    n_vertices, n_faces : int
        The mesh's n and m.

    Returns
    -------
    cell_data, point_data : dict of str to ndarray

    Examples
    --------
    >>> import numpy as np
    >>> from covder.tools.export import fields_of_npz
    >>> arrays = {"U": np.zeros((80, 3)), "f": np.zeros(42), "frames": np.zeros((2, 80, 3)),
    ...           "lines": np.zeros((5, 3))}
    >>> cells, points = fields_of_npz(arrays, 42, 80)
    >>> sorted(cells), sorted(points)
    (['U', 'frames_0', 'frames_1'], ['f'])
    """
    cell: dict[str, NDArray] = {}
    point: dict[str, NDArray] = {}
    for name, a in arrays.items():
        numeric = np.issubdtype(a.dtype, np.number) or a.dtype == bool
        if name in ("vertices", "faces") or not numeric:
            continue
        for size, target in ((n_faces, cell), (n_vertices, point)):
            if a.ndim in (1, 2) and a.shape[0] == size and (a.ndim == 1 or a.shape[1] == 3):
                target[name] = a
                break
            if a.ndim in (2, 3) and a.shape[1] == size and (a.ndim == 2 or a.shape[2] == 3):
                width = len(str(len(a) - 1))
                for i, ai in enumerate(a):
                    target[f"{name}_{i:0{width}d}"] = ai
                break
    return cell, point


def npz_to_vtk(npz: str | os.PathLike, out: str | os.PathLike,
               mesh: str | os.PathLike | Mesh | None = None) -> tuple[int, int]:
    """Export an experiment's ``.npz`` (``vertices``, ``faces`` and fields) to ``out``.

    Parameters
    ----------
    npz : str or os.PathLike
        The saved arrays (:func:`fields_of_npz` picks the fields).
    out : str or os.PathLike
        The mesh file written (meshio's format by extension).
    mesh : str, os.PathLike or Mesh, optional
        The mesh, when the ``.npz`` holds none.

    Returns
    -------
    (int, int)
        The numbers of cell and point fields written.

    Examples
    --------
    >>> import os, tempfile
    >>> import numpy as np
    >>> import covder
    >>> from covder.tools.export import npz_to_vtk
    >>> mesh = covder.shapes.icosphere(1)
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     npz = os.path.join(tmp, "run.npz")
    ...     np.savez(npz, vertices=mesh.vertices, faces=mesh.faces, U=np.zeros((80, 3)))
    ...     npz_to_vtk(npz, os.path.join(tmp, "run.vtu"))
    (1, 0)
    """
    with np.load(npz, allow_pickle=False) as z:
        arrays = {k: z[k] for k in z.files}
    if "vertices" in arrays and "faces" in arrays:
        vertices, faces = arrays["vertices"], arrays["faces"]
    elif mesh is not None:
        m = mesh if isinstance(mesh, Mesh) else load_mesh(mesh, closed=False)
        vertices, faces = m.vertices, m.faces
    else:
        raise ValueError(f"{npz} holds no 'vertices'/'faces'; pass the mesh it belongs to")
    cell, point = fields_of_npz(arrays, len(vertices), len(faces))
    save_fields(out, (vertices, faces), cell_data=cell, point_data=point)
    return len(cell), len(point)
