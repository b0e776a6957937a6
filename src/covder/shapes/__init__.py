"""Test surfaces and their analytic references.

Generators (:mod:`~covder.shapes.generated`: icosphere, ellipsoid, torus, pymeshlab's
scans), badly shaped triangulations of the sphere and the ellipsoid
(:mod:`~covder.shapes.rough`), open surfaces (:mod:`~covder.shapes.open`), meshes of
several components (:mod:`~covder.shapes.multi`), the defects a repair fixes
(:mod:`~covder.shapes.defects`: arrays, not meshes), surfaces of
revolution and the oloid, one registry of named shapes (:func:`make`), and the exact
quantities on the analytic ones (:mod:`covder.analytic`, i.e.
:mod:`covder.shapes.analytic`).
"""

from __future__ import annotations

from covder.core.dec import triangulation_quality
from covder.shapes import defects
from covder.shapes.generated import (
    OPEN_SCANS,
    SCANS,
    ellipsoid,
    icosphere,
    remeshed,
    sample_open_scan,
    sample_scan,
    torus,
    torus_grid,
)
from covder.shapes.multi import SPECK_CENTER, disjoint_union, sphere_with_speck, two_spheres
from covder.shapes.open import annulus, disk, hemisphere, octasphere, submesh
from covder.shapes.registry import (
    ELLIPSOID_AXES,
    OPEN_SHAPES,
    SHAPES,
    SURFACE_OF,
    face_count,
    make,
)
from covder.shapes.revolution import Profile, surface_of_revolution, wavy_profile, wavy_vase
from covder.shapes.rough import (
    ROUGH_SPHERES,
    face_angles_ok,
    flipped_ellipsoid,
    flipped_sphere,
    graded_sphere,
    irregular_sphere,
    jittered_ellipsoid,
    jittered_sphere,
    uv_ellipsoid,
    uv_sphere,
)

__all__ = [
    "icosphere", "ellipsoid", "torus", "torus_grid", "face_count", "sample_scan", "remeshed",
    "wavy_vase", "make",
    "SHAPES", "SURFACE_OF", "OPEN_SHAPES", "ELLIPSOID_AXES", "SCANS", "triangulation_quality",
    "jittered_sphere", "flipped_sphere", "uv_sphere", "graded_sphere", "jittered_ellipsoid",
    "flipped_ellipsoid", "uv_ellipsoid", "ROUGH_SPHERES", "irregular_sphere", "face_angles_ok",
    "submesh", "sample_open_scan", "OPEN_SCANS", "octasphere", "hemisphere", "disk", "annulus",
    "Profile", "wavy_profile", "surface_of_revolution",
    "disjoint_union", "two_spheres", "sphere_with_speck", "SPECK_CENTER", "defects",
]
