"""Helpers of the Snakemake workflow (Snakefile, ``workflow/rules/*.smk``), in plain Python so
that they are tested (tests/test_workflow_helpers.py) and the rule files hold rules only.

* :mod:`~covder.tools.workflow.targets`: the one list of the workflow's products
  (:data:`PRODUCTS`, :func:`all_targets`), read by rule all, the tests and README's check.
* :mod:`~covder.tools.workflow.checks`: the config checks the schema cannot make.
* :mod:`~covder.tools.workflow.plan`: :class:`Plan`, the paths under the results folder,
  the basis sizes and the rules' input / params functions.
* :mod:`~covder.tools.workflow.resources`: :class:`Estimates`, memory and time per job.
* :mod:`~covder.tools.workflow.scans`: your own scans through the figures (config
  ``scans``): :class:`ScanPlan`, :func:`check_scans`, :func:`scan_targets`.
* :func:`build_mesh`: the one mesh builder of rule make_mesh.

Import names from here, not the module itself: ``workflow`` is Snakemake's own global
in a Snakefile.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

from covder.tools.lazy import lazy_exports

if TYPE_CHECKING:
    from covder.core.mesh import Mesh

#: exported name -> the module that defines it; loaded on first use, so that a job
#: importing one helper module (stacking, say) does not load the others' pandas,
#: shapes registry and scipy (a module ``__getattr__``, not an import hook)
_NAMES = {
    **dict.fromkeys(("check_keys", "check_values", "unknown_keys"),
                    "covder.tools.workflow.checks"),
    **dict.fromkeys(("FLUID_CHAIN_PRIORITY", "OLOID_CHAIN_PRIORITY", "FLUID_SURFACES",
                     "SCAN_FACES", "Plan",
                     "choice_pattern", "covder_source", "mesh_shapes", "n_faces"),
                    "covder.tools.workflow.plan"),
    "Estimates": "covder.tools.workflow.resources",
    **dict.fromkeys(("ScanPlan", "check_scans", "scan_targets"), "covder.tools.workflow.scans"),
    **dict.fromkeys(("PRODUCTS", "VORTEX_RUNS", "all_targets", "paper_table_inputs",
                     "products", "readme_targets", "sidecar"),
                    "covder.tools.workflow.targets"),
}

__all__ = ["PRODUCTS", "VORTEX_RUNS", "FLUID_SURFACES", "FLUID_CHAIN_PRIORITY",
           "OLOID_CHAIN_PRIORITY", "SCAN_FACES",
           "Plan", "ScanPlan", "Estimates", "all_targets", "build_mesh", "check_keys",
           "check_scans", "check_values",
           "choice_pattern", "covder_source", "mesh_shapes", "n_faces", "paper_table_inputs",
           "products", "readme_targets", "scan_targets", "sidecar", "unknown_keys"]


__getattr__, __dir__ = lazy_exports(__name__, _NAMES)


def build_mesh(shape: str, level: int, spec: Mapping[str, Any] | None = None) -> Mesh:
    """The mesh ``meshes/{shape}_L{level}.ply`` of rule make_mesh.

    :func:`covder.shapes.make` with the keyword arguments ``spec`` (``axes`` of the
    ellipsoid), or for ``shape == "scan"`` the fluid experiments' scan, ``spec`` being
    config ``fluids.surfaces.scan``: the user's ``file`` (validated by covder.load_mesh)
    or the pymeshlab sample ``name``, remeshed when ``target_edge_length`` > 0.

    Parameters
    ----------
    shape : str
        A name of :data:`covder.shapes.SHAPES` or "scan".
    level : int
        The level (ignored by the scan).
    spec : mapping, optional
        The shape's keyword arguments, or the scan's config.

    Returns
    -------
    Mesh

    Raises
    ------
    covder.MeshError
        If the user's scan file is not a usable mesh (the message names what is wrong).
    ValueError
        If ``shape`` is unknown.

    Examples
    --------
    >>> from covder.tools.workflow import build_mesh
    >>> build_mesh("ellipsoid", 1, {"axes": [1.0, 0.8, 0.6]}).vertices.max(axis=0).round(3)
    array([1. , 0.8, 0.6])
    """
    from covder import shapes
    from covder.core.io import load_mesh

    spec = dict(spec or {})
    if shape != "scan":
        if "axes" in spec:
            spec["axes"] = tuple(spec["axes"])
        return shapes.make(shape, int(level), **spec)
    mesh = load_mesh(spec["file"]) if spec.get("file") else shapes.sample_scan(spec["name"])
    if float(spec.get("target_edge_length", 0)) > 0:
        mesh = shapes.remeshed(mesh, float(spec["target_edge_length"]))
    return mesh
