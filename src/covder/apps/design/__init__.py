"""Vector-field design (Sections 4.2 and 5.2; Figures 5, 9, 10, 11 and 12).

Every design problem is a symmetric eigenproblem in the coefficients of a
:class:`~covder.VectorBasis`: the energies (:mod:`covder.reduced.energies`, re-exported
here), the smoothest / Killing / as-gradient / constant-norm fields
(:mod:`~covder.apps.design.fields`), reflective symmetry
(:mod:`~covder.apps.design.symmetry`) and the curves of traced flow lines
(:mod:`~covder.apps.design.curves`). The figures' experiments are in
:mod:`covder.experiments.design`.
"""

from __future__ import annotations

from covder.apps.design.curves import geodesic_curvature, turning_angles
from covder.apps.design.fields import (
    MIN_REPRESENTED,
    ConstantNormField,
    as_gradient_fields,
    boundary_alignment_matrix,
    constant_norm_fields,
    energies_of,
    killing_fields,
    norm_deviation,
    smoothest_fields,
)
from covder.apps.design.symmetry import (
    Reflection,
    reflect_field,
    reflection_plane,
    rotate_into,
    symmetry_matrix,
)
from covder.reduced.energies import (
    EnergyMatrices,
    bochner_energy_matrices,
    check_sizes,
    curvature_density,
    design_energies,
    energy_form,
    energy_matrices,
    field_energies,
    frame_dirichlet_matrix,
)

__all__ = [
    "smoothest_fields", "killing_fields", "as_gradient_fields", "boundary_alignment_matrix",
    "ConstantNormField", "constant_norm_fields", "norm_deviation", "energies_of",
    "MIN_REPRESENTED", "Reflection", "reflection_plane", "reflect_field", "symmetry_matrix",
    "rotate_into", "turning_angles", "geodesic_curvature", "EnergyMatrices", "energy_matrices",
    "frame_dirichlet_matrix", "curvature_density", "bochner_energy_matrices",
    "field_energies", "check_sizes", "design_energies", "energy_form",
]
