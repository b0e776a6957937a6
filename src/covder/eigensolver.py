"""``covder.eigensolver``: the public path of :mod:`covder.reduced.eigensolver` (README,
Public API). Smallest eigenpairs of the sparse symmetric pencils behind the reduced
bases.

The code lives in the layered package; this module re-exports its public names with
plain imports (no import hook)."""

from __future__ import annotations

from covder.reduced.eigensolver import (
    CLUSTER_RTOL,
    DENSE_MAX,
    SOLVERS,
    TOL_ARPACK,
    TOL_LANCZOS,
    EigenJob,
    count_eigenvalues_below,
    smallest_eigenpairs,
    smallest_eigenpairs_many,
)

__all__ = [
    "SOLVERS",
    "smallest_eigenpairs",
    "smallest_eigenpairs_many",
    "count_eigenvalues_below",
    "EigenJob",
    "CLUSTER_RTOL",
    "DENSE_MAX",
    "TOL_LANCZOS",
    "TOL_ARPACK",
]
