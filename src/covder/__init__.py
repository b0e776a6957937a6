"""covder — discrete derivatives of vector fields on surfaces (Azencot et al. 2015).

The public API::

    import covder
    mesh = covder.shapes.icosphere(5)                 # or covder.load_mesh("scan.ply")
    basis = covder.VectorBasis(mesh, 300)             # eigen 1-forms as face fields
    W = covder.covariant_derivative(mesh, U, V)       # ∇̃_U V, (m, 3)
    G = covder.nabla_u_matrix(basis, U)               # ∇̃_U in the basis: a ↦ G a

Beyond the paper: ``covder.shape_operator`` (curvatures from ∇̃N),
``covder.connection_laplacian`` (∇*∇ in a VectorBasis) and ``covder.smooth_field``.
"""

from __future__ import annotations

from . import (
    analytic,
    connection,
    curvature,
    dec,
    design,
    export,
    fluids,
    fullres,
    shapes,
    transport,
)
from .basis import ScalarBasis, VectorBasis
from .connection import connection_laplacian, smooth_field
from .curvature import ShapeOperator, shape_operator
from .fullres import (
               FullResolutionOperator,
               full_resolution_advection,
               full_resolution_nabla_u,
               full_resolution_transport,
)
from .io import load_mesh, save_mesh
from .mesh import Mesh, MeshError, OpenMeshError
from .operators import (
               DEFAULT_N_SCALAR,
               averaging_matrix,
               covariant_derivative,
               covariant_derivative_matrix,
               crouzeix_raviart_gradient,
               directional_derivative,
               face_gradient,
               lie_bracket_matrix,
               nabla_u_matrix,
               nabla_v_matrix,
)
from .transport import parallel_transport

__version__ = "0.1.0"

__all__ = [
    "Mesh",
    "MeshError",
    "OpenMeshError",
    "load_mesh",
    "save_mesh",
    "shapes",
    "dec",
    "analytic",
    "transport",
    "design",
    "fluids",
    "ScalarBasis",
    "VectorBasis",
    "DEFAULT_N_SCALAR",
    "averaging_matrix",
    "crouzeix_raviart_gradient",
    "face_gradient",
    "directional_derivative",
    "covariant_derivative",
    "covariant_derivative_matrix",
    "nabla_u_matrix",
    "nabla_v_matrix",
    "lie_bracket_matrix",
    "parallel_transport",
    "curvature",
    "connection",
    "export",
    "shape_operator",
    "ShapeOperator",
    "connection_laplacian",
    "smooth_field",
    "fullres",
    "FullResolutionOperator",
    "full_resolution_nabla_u",
    "full_resolution_transport",
    "full_resolution_advection",
    "__version__",
]
