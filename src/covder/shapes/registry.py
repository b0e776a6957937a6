"""The one registry of named shapes: every mesh the workflow builds by name.

``make(name, level, seed=...)`` builds any of :data:`SHAPES`; :data:`SURFACE_OF` says
which analytic surface a rough triangulation samples (``"sphere"`` / ``"ellipsoid"``),
:data:`OPEN_SHAPES` which ones have a boundary.
"""

from __future__ import annotations

from collections.abc import Callable

from covder.core.mesh import Mesh, MeshError
from covder.shapes import generated as gen
from covder.shapes import multi, rough
from covder.shapes.oloid import oloid
from covder.shapes.open import annulus, disk, hemisphere
from covder.shapes.revolution import wavy_vase

__all__ = ["SHAPES", "SURFACE_OF", "OPEN_SHAPES", "ELLIPSOID_AXES", "make", "face_count"]

#: The tri-axial ellipsoid of the ellipsoid figures and the rough-mesh study.
ELLIPSOID_AXES = (1.0, 0.85, 0.7)

Builder = Callable[..., Mesh]


def _rough(build: Callable[..., Mesh], **fixed) -> Builder:
    def shape(level: int, seed: int = 0, **kwargs) -> Mesh:
        return build(level, seed=seed, **fixed, **kwargs)
    return shape


def _levelled(build: Callable[..., Mesh], **fixed) -> Builder:
    def shape(level: int, seed: int = 0, **kwargs) -> Mesh:
        return build(level, **fixed, **kwargs)
    return shape


def _fixed(build: Callable[[], Mesh]) -> Builder:
    def shape(level: int = 0, seed: int = 0) -> Mesh:
        return build()
    return shape


#: name -> ``builder(level, seed=0, **kwargs)``. Scans ignore level and seed.
SHAPES: dict[str, Builder] = {
    "sphere": _levelled(gen.icosphere),
    "icosphere": _levelled(gen.icosphere),
    "ellipsoid": _levelled(gen.ellipsoid),
    "spheroid": _levelled(gen.ellipsoid, axes=(1.0, 1.0, 0.7)),
    "torus": _levelled(gen.torus),
    "oloid": _levelled(oloid),
    "irregular_sphere": _levelled(rough.irregular_sphere),
    "revolution": _levelled(wavy_vase),
    **{name: _fixed(lambda name=name: gen.sample_scan(name)) for name in gen.SCANS},
    # badly shaped triangulations of the sphere and the ellipsoid (vertices on the surface)
    "jittered_sphere": _rough(rough.jittered_sphere),
    "flipped_sphere": _rough(rough.flipped_sphere, fraction=0.1),
    "uv_sphere": _rough(rough.uv_sphere),
    "graded_sphere": _rough(rough.graded_sphere),
    "jittered_ellipsoid": _rough(rough.jittered_ellipsoid, axes=ELLIPSOID_AXES),
    "flipped_ellipsoid": _rough(rough.flipped_ellipsoid, axes=ELLIPSOID_AXES),
    "uv_ellipsoid": _rough(rough.uv_ellipsoid, axes=ELLIPSOID_AXES),
    # open surfaces
    "hemisphere": _levelled(hemisphere),
    "jittered_hemisphere": lambda level, seed=0, jitter=0.3: hemisphere(
        level, jitter=jitter, seed=seed),
    "disk": _levelled(disk),
    "annulus": lambda level=0, seed=0, around=256: annulus(around, 0.5),
    **{name: _fixed(lambda name=name: gen.sample_open_scan(name)) for name in gen.OPEN_SCANS},
    # several connected components (issue 22)
    "two_spheres": _levelled(multi.two_spheres),
    "sphere_speck": _levelled(multi.sphere_with_speck),
}

#: The analytic surface each sphere / ellipsoid triangulation samples.
SURFACE_OF = {
    **{n: "sphere" for n in ("sphere", "icosphere", "irregular_sphere", "jittered_sphere",
                             "flipped_sphere", "uv_sphere", "graded_sphere", "hemisphere",
                             "jittered_hemisphere")},
    **{n: "ellipsoid" for n in ("ellipsoid", "jittered_ellipsoid", "flipped_ellipsoid",
                                "uv_ellipsoid")},
}

OPEN_SHAPES = ("hemisphere", "jittered_hemisphere", "disk", "annulus", *gen.OPEN_SCANS)


def make(shape: str, level: int = 0, seed: int = 0, **kwargs) -> Mesh:
    """Build the named shape of :data:`SHAPES` at ``level``.

    The scans and the annulus ignore ``level``; ``seed`` drives the randomised
    triangulations; extra keyword arguments go to the generator.

    Parameters
    ----------
    shape : str
        A name of :data:`SHAPES`.
    level : int, default 0
        Subdivision level.
    seed : int, default 0
        Seed of the randomised triangulations (ignored by the others).
    **kwargs
        Passed to the generator (e.g. ``axes=`` of ``ellipsoid``).

    Returns
    -------
    Mesh
        The shape.

    Raises
    ------
    MeshError
        If ``shape`` is not a name of :data:`SHAPES`.

    Examples
    --------
    >>> from covder.shapes import make
    >>> make("torus", 0)
    Mesh(n_vertices=128, n_faces=256, n_edges=384, genus=1)
    >>> make("jittered_sphere", 1, seed=2).n_faces
    80
    """
    if shape not in SHAPES:
        raise MeshError(f"unknown shape {shape!r}; choose one of {', '.join(SHAPES)}")
    return SHAPES[shape](int(level), seed=int(seed), **kwargs)


#: shapes built by subdividing the icosahedron ``level`` times: 20 · 4^level faces
SUBDIVIDED = ("sphere", "icosphere", "ellipsoid", "spheroid", "jittered_sphere",
              "flipped_sphere", "uv_sphere", "graded_sphere", "jittered_ellipsoid",
              "flipped_ellipsoid", "uv_ellipsoid")


def face_count(shape: str, level: int) -> int | None:
    """The exact face count of ``make(shape, level)`` where it is known without building the mesh.

    Known for the subdivided spheres and ellipsoids, the torus and the multi-component
    spheres; None otherwise.

    Parameters
    ----------
    shape : str
        A name of :data:`SHAPES`.
    level : int
        Subdivision level.

    Returns
    -------
    int or None
        The face count, or None.

    Examples
    --------
    >>> from covder.shapes import face_count, make
    >>> face_count("sphere", 2), face_count("torus", 0), face_count("cow", 0)
    (320, 256, None)
    >>> face_count("sphere_speck", 1) == make("sphere_speck", 1).n_faces
    True
    """
    if shape in SUBDIVIDED:
        return 20 * 4 ** int(level)
    if shape == "torus":
        n, k = gen.torus_grid(level)
        return 2 * n * k
    if shape == "two_spheres":
        return 2 * 20 * 4 ** int(level)
    if shape == "sphere_speck":
        return 20 * 4 ** int(level) + 20
    return None
