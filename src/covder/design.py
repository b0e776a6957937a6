"""``covder.design``: the public path of :mod:`covder.apps.design` (README, Public API).
Vector-field design (Sections 4.2 and 5.2; Figures 5, 9, 10, 11 and 12).

The code lives in the layered package; this module re-exports its public names with
plain imports (no import hook)."""

from __future__ import annotations

from covder.apps.design import (
    ENERGIES,
    MIN_REPRESENTED,
    ConstantNormField,
    EnergyMatrices,
    Reflection,
    as_gradient_fields,
    bochner_energy_matrices,
    boundary_alignment_matrix,
    check_sizes,
    constant_norm_fields,
    curvature_density,
    design_energies,
    energies_of,
    energy_matrices,
    field_energies,
    frame_dirichlet_matrix,
    geodesic_curvature,
    killing_fields,
    norm_deviation,
    reflect_field,
    reflection_plane,
    resolve_energy,
    rotate_into,
    smoothest_fields,
    symmetry_matrix,
    turning_angles,
)

__all__ = [
    "smoothest_fields",
    "killing_fields",
    "as_gradient_fields",
    "boundary_alignment_matrix",
    "ConstantNormField",
    "constant_norm_fields",
    "norm_deviation",
    "energies_of",
    "MIN_REPRESENTED",
    "Reflection",
    "reflection_plane",
    "reflect_field",
    "symmetry_matrix",
    "rotate_into",
    "turning_angles",
    "geodesic_curvature",
    "EnergyMatrices",
    "energy_matrices",
    "frame_dirichlet_matrix",
    "curvature_density",
    "bochner_energy_matrices",
    "field_energies",
    "check_sizes",
    "design_energies",
    "resolve_energy",
    "ENERGIES",
]
