"""``covder.basis``: the public path of :mod:`covder.reduced.basis` (README, Public API).
Reduced eigenbases (Section 5.1): scalar face functions and tangent face fields.

The code lives in the layered package; this module re-exports its public names with
plain imports (no import hook)."""

from __future__ import annotations

from covder.reduced.basis import (
    CLUSTER_RTOL,
    COEXACT,
    COEXACT_ORDER_PENALTY,
    CONSTRUCTIONS,
    DEFAULT_N_SCALAR,
    EXACT,
    HARMONIC,
    KIND_NAMES,
    SCALAR_BOUNDARIES,
    SOLVERS,
    VECTOR_BOUNDARIES,
    ScalarBasis,
    VectorBasis,
    as_scalar_basis,
    check_vector_basis,
    count_eigenvalues_below,
    resolve_construction,
    smallest_eigenpairs,
)

__all__ = [
    "ScalarBasis",
    "VectorBasis",
    "CONSTRUCTIONS",
    "resolve_construction",
    "SCALAR_BOUNDARIES",
    "VECTOR_BOUNDARIES",
    "smallest_eigenpairs",
    "count_eigenvalues_below",
    "KIND_NAMES",
    "CLUSTER_RTOL",
    "SOLVERS",
    "DEFAULT_N_SCALAR",
    "EXACT",
    "COEXACT",
    "HARMONIC",
    "COEXACT_ORDER_PENALTY",
    "check_vector_basis",
    "as_scalar_basis",
]
