"""Property-based tests of the mesh validation (issue 23 items 3 and 6), with hypothesis:
random small meshes are accepted with finite geometry, and every corruption of one —
flipped faces, out-of-range indices, NaN / inf coordinates, degenerate and duplicated
faces, non-manifold edges and vertices, holes, unreferenced vertices, wrong shapes and
dtypes — gives a MeshError naming the defect (never another exception, never a silent
NaN); repair_mesh either fixes it or refuses with a MeshError.

The examples are derandomised and bounded (tests/conftest.py's ``covder`` profile);
``HYPOTHESIS_PROFILE=thorough`` runs twenty times as many, freshly drawn."""

from __future__ import annotations

import functools

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

import covder
from conftest import examples
from covder.core.repair import repair_mesh
from covder.shapes import disjoint_union, icosphere, torus

MeshError = covder.MeshError


@functools.cache
def _bases() -> tuple[covder.Mesh, ...]:
    """Small closed meshes: the icosahedron, icosphere(1), a 256-face torus."""
    return icosphere(0), icosphere(1), torus(0)


def _rotation(q: np.ndarray) -> np.ndarray:
    w, x, y, z = q / np.linalg.norm(q)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


@st.composite
def closed_meshes(draw) -> tuple[np.ndarray, np.ndarray]:
    """A base mesh moved rigidly, scaled, its vertices pushed along their radii by up
    to 15 % (star-shaped: still a valid surface), vertices and faces relabelled,
    corners rotated, and possibly every face reversed."""
    base = _bases()[draw(st.integers(0, len(_bases()) - 1))]
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    scale = draw(st.sampled_from([1e-3, 1.0, 1e3]))
    v = base.vertices
    if base.genus == 0:
        v = v * rng.uniform(0.85, 1.15, size=(v.shape[0], 1))
    q = rng.normal(size=4)
    v = scale * v @ _rotation(q).T + scale * rng.normal(size=3)
    perm = rng.permutation(v.shape[0])
    inv = np.argsort(perm)
    f = inv[base.faces][rng.permutation(base.n_faces)]
    f = np.array([np.roll(face, int(r)) for face, r in zip(f, rng.integers(0, 3, len(f)),
                                                            strict=True)])
    if draw(st.booleans()):
        f = f[:, ::-1]
    return v[perm], f


@st.composite
def meshes(draw) -> tuple[np.ndarray, np.ndarray, bool]:
    """(vertices, faces, closed): a closed mesh, an open one (the star of a vertex cut
    out), or two of them side by side."""
    v, f = draw(closed_meshes())
    kind = draw(st.sampled_from(["closed", "open", "two"]))
    if kind == "open":
        star = np.any(f == draw(st.integers(0, v.shape[0] - 1)), axis=1)
        f = f[~star]
        used = np.unique(f)
        remap = np.full(v.shape[0], -1)
        remap[used] = np.arange(used.size)
        return v[used], remap[f], False
    if kind == "two":
        v2, f2 = draw(closed_meshes())
        shift = 10 * (np.ptp(v, axis=0).max() + np.ptp(v2, axis=0).max())
        return np.vstack([v, v2 + shift]), np.vstack([f, f2 + v.shape[0]]), True
    return v, f, True


def _check_finite(mesh: covder.Mesh) -> None:
    for name in ("face_areas", "face_normals", "edge_lengths", "cotangents", "barycenters"):
        assert np.isfinite(getattr(mesh, name)).all(), name
    assert (mesh.face_areas > 0).all() and (mesh.edge_lengths > 0).all()
    np.testing.assert_allclose(np.linalg.norm(mesh.face_normals, axis=1), 1.0, rtol=1e-12)


# --------------------------------------------------------------------------- valid input
@examples(40)
@given(meshes())
def test_valid_meshes_are_accepted_with_finite_geometry(case):
    v, f, closed = case
    mesh = covder.Mesh(v, f, closed=closed)
    _check_finite(mesh)
    assert mesh.n_faces == f.shape[0] and mesh.n_vertices == v.shape[0]
    # the Euler characteristic and the genus are per component
    chi = sum(c.euler_characteristic for c in mesh.components)
    assert chi == mesh.euler_characteristic
    assert all(c.euler_characteristic == 2 - 2 * c.genus - c.boundary_loops
               for c in mesh.components)
    assert mesh.genus == sum(c.genus for c in mesh.components) >= 0
    if closed:  # every component outward: its volume is positive
        vol = np.bincount(mesh.face_components, weights=np.einsum(
            "ij,ij->i", mesh.vertices[mesh.faces[:, 0]],
            np.cross(mesh.vertices[mesh.faces[:, 1]], mesh.vertices[mesh.faces[:, 2]])))
        assert (vol > 0).all()


# --------------------------------------------------------------------------- corruptions
def _flip_face(v, f, rng):
    f = f.copy()
    i = rng.integers(len(f))
    f[i] = f[i, ::-1]
    return v, f, "inconsistent orientation"


def _out_of_range(v, f, rng):
    f = f.copy()
    f[rng.integers(len(f)), rng.integers(3)] = rng.choice([-1, -7, len(v), len(v) + 5, 2**40])
    return v, f, "outside"


def _non_finite(v, f, rng):
    v = np.array(v)
    v[rng.integers(len(v)), rng.integers(3)] = rng.choice([np.nan, np.inf, -np.inf])
    return v, f, "non-finite"


def _repeated_corner(v, f, rng):
    f = f.copy()
    i = rng.integers(len(f))
    f[i, 2] = f[i, rng.integers(2)]
    return v, f, "repeat a vertex"


def _collapsed_face(v, f, rng):
    # a face's corner moved onto the middle of its opposite edge: zero area
    v = np.array(v)
    a, b, c = f[rng.integers(len(f))]
    v[c] = 0.5 * (v[a] + v[b])
    return v, f, "degenerate faces"


def _duplicate_face(v, f, rng):
    g = f[rng.integers(len(f))]
    return v, np.vstack([f, g[::-1] if rng.integers(2) else np.roll(g, 1)]), "duplicate faces"


def _fin(v, f, rng):
    # a third face on an edge, sticking out of the surface by a random height
    a, b, c = f[rng.integers(len(f))]
    n = np.cross(v[b] - v[a], v[c] - v[a])
    height = rng.choice([0.1, 1.0, 10.0]) * np.linalg.norm(v[b] - v[a])
    tip = 0.5 * (v[a] + v[b]) + height * n / np.linalg.norm(n)
    return np.vstack([v, tip]), np.vstack([f, [[a, b, len(v)]]]), "non-manifold edges"


def _bow_tie(v, f, rng):
    # the mesh's point reflection through one of its vertices, glued there: that
    # vertex's faces form two fans
    n = len(v)
    k = int(rng.integers(n))
    keep = np.flatnonzero(np.arange(n) != k)
    remap = np.empty(n, dtype=np.int64)
    remap[keep] = n + np.arange(keep.size)
    remap[k] = k
    v2 = 2 * v[k] - v[keep]
    return np.vstack([v, v2]), np.vstack([f, remap[f][:, ::-1]]), "non-manifold vertices"


def _hole(v, f, rng):
    return v, np.delete(f, rng.integers(len(f)), axis=0), "the surface is open"


def _unreferenced(v, f, rng):
    return np.vstack([v, v.mean(axis=0)]), f, "unreferenced vertices"


def _unwelded(v, f, rng):
    return v[f.ravel()], np.arange(3 * len(f)).reshape(-1, 3), "vertices coincide"


CORRUPTIONS = {fn.__name__[1:]: fn for fn in (
    _flip_face, _out_of_range, _non_finite, _repeated_corner, _collapsed_face,
    _duplicate_face, _fin, _bow_tie, _hole, _unreferenced, _unwelded)}
#: the corruptions whose MeshError says the repair fixes them
REPAIRABLE = {"flip_face", "repeated_corner", "collapsed_face", "duplicate_face", "fin",
              "bow_tie", "unwelded"}
#: ... and after which the repaired mesh is closed again (removing a zero-area face
#: that replaced a real one leaves its hole)
CLOSED_AGAIN = {"flip_face", "duplicate_face", "fin", "bow_tie", "unwelded", "unreferenced"}


@examples(60)
@given(closed_meshes(), st.sampled_from(sorted(CORRUPTIONS)), st.integers(0, 2**32 - 1))
def test_corruptions_give_a_mesh_error_naming_the_defect(case, kind, seed):
    v, f = case
    v, f, named = CORRUPTIONS[kind](v, f, np.random.default_rng(seed))
    try:
        covder.Mesh(v, f)
    except MeshError as exc:
        message = str(exc)
    else:
        raise AssertionError(f"{kind}: accepted")
    assert named in message, (kind, message)
    if kind in REPAIRABLE:
        assert "repair=True" in message and "--repair OUT" in message


@examples(30)
@given(closed_meshes(), st.sampled_from(sorted(CORRUPTIONS)), st.integers(0, 2**32 - 1))
def test_repair_fixes_or_refuses_clearly(case, kind, seed):
    v, f = case
    n_faces = len(f)
    v, f, _ = CORRUPTIONS[kind](v, f, np.random.default_rng(seed))
    try:
        v2, f2, report = repair_mesh(v, f)
    except MeshError:
        assert kind in ("out_of_range", "non_finite")  # nothing to read
        return
    assert kind not in ("out_of_range", "non_finite")
    mesh = covder.Mesh(v2, f2, closed=kind in CLOSED_AGAIN)
    _check_finite(mesh)
    assert report.changed == (kind != "hole")
    if kind in ("flip_face", "duplicate_face", "fin", "unwelded", "unreferenced"):
        assert mesh.n_faces == n_faces
    elif kind == "bow_tie":  # split into the mesh and its reflection
        assert mesh.n_components == 2 and mesh.n_faces == 2 * n_faces
    else:  # the corrupted face is gone
        assert mesh.n_faces == n_faces - 1


# --------------------------------------------------------------------------- bad arrays
_BAD_ARRAYS = st.one_of(
    st.just(np.zeros((4, 2))), st.just(np.zeros((4, 4))), st.just(np.zeros(12)),
    st.just(np.zeros((4, 3, 1))), st.just(np.zeros((0, 3))), st.just(np.float64(1.0)),
    st.just("vertices"), st.just([[0.0, 0.0, 0.0], [1.0, 0.0]]), st.just(None),
    st.just(np.zeros((4, 3), dtype=complex)), st.just(np.array([["a", "b", "c"]] * 4)),
    st.just(np.zeros((4, 3), dtype=bool)), st.just(np.array([[0, 0, 0]] * 4, dtype=object)),
)
_BAD_FACES = st.one_of(
    st.just(np.zeros((2, 4), dtype=int)), st.just(np.zeros((2, 2), dtype=int)),
    st.just(np.arange(6)), st.just(np.zeros((0, 3), dtype=int)), st.just([[0, 1, 2.5]]),
    st.just([[0, 1, np.nan]]), st.just(np.array([[0, 1, 2]], dtype=complex)),
    st.just([[True, False, True]]), st.just([["0", "1", "2"]]), st.just([[0, 1]]),
    st.just([[0, 1, 2], [0, 1]]), st.just([[0, 1, None]]), st.just(np.float64(3.0)),
)
_TETRA = (np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]),
          np.array([[0, 2, 1], [0, 1, 3], [1, 2, 3], [2, 0, 3]]))


@examples(40)
@given(st.one_of(st.tuples(_BAD_ARRAYS, st.just(_TETRA[1])),
                 st.tuples(st.just(_TETRA[0]), _BAD_FACES)), st.booleans())
def test_wrong_shapes_and_dtypes_give_a_mesh_error(arrays, closed):
    try:
        covder.Mesh(*arrays, closed=closed)
    except MeshError as exc:
        assert str(exc)
    else:
        raise AssertionError(f"accepted {arrays!r}")


@examples(20)
@given(st.sampled_from([-1.0, np.nan, np.inf, "0", None]), st.booleans())
def test_bad_parameters_give_a_mesh_error(ratio, closed):
    try:
        covder.Mesh(*_TETRA, closed=closed, min_area_ratio=ratio)
    except MeshError as exc:
        assert "min_area_ratio" in str(exc)
    else:
        raise AssertionError(f"accepted min_area_ratio={ratio!r}")


def test_the_tetrahedron_itself_is_valid():
    # the reference of the bad-array tests is accepted as given, and as two copies
    m = covder.Mesh(*_TETRA)
    _check_finite(m)
    assert disjoint_union([m, m], [(0, 0, 0), (3, 0, 0)]).n_components == 2
