"""``covder.analytic``: the public path of :mod:`covder.shapes.analytic` (README, Public
API). Analytic references on smooth implicit surfaces (unit sphere, ellipsoids).

The code lives in the layered package; this module re-exports its public names with
plain imports (no import hook)."""

from __future__ import annotations

from covder.shapes.analytic import (
    UNIT_SPHERE,
    AmbientField,
    Ellipsoid,
    Torus,
    covariant_derivative_reference,
    ellipsoid_principal_curvatures,
    face_points,
    linear_gradient_field,
    principal_curvatures_reference,
    quadratic_field,
    rotation_field,
    rotation_transport_reference,
    sample_face_field,
    sphere_connection_spectrum,
    sphere_transport_reference,
)

__all__ = [
    "Ellipsoid",
    "UNIT_SPHERE",
    "AmbientField",
    "rotation_field",
    "linear_gradient_field",
    "quadratic_field",
    "sample_face_field",
    "covariant_derivative_reference",
    "face_points",
    "Torus",
    "ellipsoid_principal_curvatures",
    "principal_curvatures_reference",
    "sphere_transport_reference",
    "rotation_transport_reference",
    "sphere_connection_spectrum",
]
