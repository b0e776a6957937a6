"""covder — discrete derivatives of vector fields on surfaces (Azencot et al. 2015).

The public API::

    import covder
    mesh = covder.shapes.icosphere(5)                 # or covder.load_mesh("scan.ply")
    basis = covder.VectorBasis(mesh, 300)             # eigen 1-forms as face fields
    W = covder.covariant_derivative(mesh, U, V)       # ∇̃_U V, (m, 3)
    G = covder.nabla_u_matrix(basis, U)               # ∇̃_U in the basis: a ↦ G a

Beyond the paper: ``covder.shape_operator`` (curvatures from ∇̃N),
``covder.connection_laplacian`` (∇*∇ in a VectorBasis) and ``covder.smooth_field``.

The package is layered; each layer imports only the ones below it (``make lint``
checks it):

- ``covder.core``: the mesh, DEC, the face operators (eqs. 9–10), flow lines, I/O;
- ``covder.shapes``: test surfaces, one registry of named shapes, analytic references;
- ``covder.reduced``: eigensolver, ScalarBasis / VectorBasis, operators as matrices,
  the design energies;
- ``covder.apps``: transport, full resolution, design, parameterization, curvature,
  connection Laplacian, fluids;
- ``covder.experiments``: the paper's experiments, one module per figure group;
- ``covder.plots``: the figures; ``covder.tools``: bench, report, tables, CLI.

``import covder`` is light: names load on first use, and it never imports pandas,
matplotlib, snakemake or the peers (adobe-lagrange, potpourri3d). The public modules
(``covder.fluids``, ``covder.design``, ``covder.dec``, …; :data:`MODULES`) are thin real
modules that re-export their layered home's public names.
"""

from __future__ import annotations

import importlib
from typing import Any

from covder.core.meshlab import preload_tbb

__version__ = "0.1.0"

# pymeshlab's TBB must not be the one mapped first (see covder.core.meshlab)
preload_tbb()

#: public name -> the module that defines it
_NAMES = {
    "Mesh": "covder.core.mesh",
    "MeshError": "covder.core.mesh",
    "OpenMeshError": "covder.core.mesh",
    "load_mesh": "covder.core.io",
    "save_mesh": "covder.core.io",
    "averaging_matrix": "covder.core.operators",
    "crouzeix_raviart_gradient": "covder.core.operators",
    "face_gradient": "covder.core.operators",
    "directional_derivative": "covder.core.operators",
    "ScalarBasis": "covder.reduced.basis",
    "VectorBasis": "covder.reduced.basis",
    "DEFAULT_N_SCALAR": "covder.reduced.operators",
    "covariant_derivative": "covder.reduced.operators",
    "nabla_u_matrix": "covder.reduced.operators",
    "nabla_v_matrix": "covder.reduced.operators",
    "lie_bracket_matrix": "covder.reduced.operators",
    "parallel_transport": "covder.apps.transport",
    "shape_operator": "covder.apps.curvature",
    "ShapeOperator": "covder.apps.curvature",
    "connection_laplacian": "covder.apps.connection",
    "smooth_field": "covder.apps.connection",
    "FullResolutionOperator": "covder.apps.fullres",
    "full_resolution_transport": "covder.apps.fullres",
    "full_resolution_advection": "covder.apps.fullres",
}

#: the public modules ``covder.<name>`` (README): real modules (``covder/<name>.py``, or
#: the ``covder.shapes`` package) that re-export their layered home's public names
MODULES = {
    "shapes": "covder.shapes",
    "analytic": "covder.shapes.analytic",
    "mesh": "covder.core.mesh",
    "io": "covder.core.io",
    "dec": "covder.core.dec",
    "flowlines": "covder.core.flowlines",
    "progress": "covder.core.progress",
    "eigensolver": "covder.reduced.eigensolver",
    "basis": "covder.reduced.basis",
    "operators": "covder.reduced.operators",
    "transport": "covder.apps.transport",
    "fullres": "covder.apps.fullres",
    "design": "covder.apps.design",
    "parameterization": "covder.apps.parameterization",
    "curvature": "covder.apps.curvature",
    "connection": "covder.apps.connection",
    "fluids": "covder.apps.fluids",
    "export": "covder.tools.export",
    "compare": "covder.tools.compare",
    "report": "covder.tools.report",
}

#: removed public names -> what replaces them (issue 22: one entry point per operator)
REMOVED = {
    "covariant_derivative_matrix": "∇̃_U at full resolution is covder.FullResolutionOperator"
                                   "(mesh, U) (the P1 Galerkin operator); the paper's face "
                                   "operator is covder.experiments.ablations."
                                   "full_resolution_variant(mesh, U, 'face', 'none', 'lumped')",
    "full_resolution_nabla_u": "use covder.FullResolutionOperator(mesh, U) (.matrix, .apply, "
                               ".transport); the paper's face operator is covder.experiments."
                               "ablations.full_resolution_variant(mesh, U, 'face', 'skew', "
                               "'lumped')",
}


def __getattr__(name: str) -> Any:
    if name in _NAMES:
        value = getattr(importlib.import_module(_NAMES[name]), name)
    elif name in MODULES:
        value = importlib.import_module(f"covder.{name}")
    elif name in REMOVED:
        raise AttributeError(f"covder.{name} was removed: {REMOVED[name]}")
    else:
        raise AttributeError(f"module 'covder' has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_NAMES) | set(MODULES))


__all__ = [*_NAMES, *MODULES, "__version__"]
