"""covder.Mesh validation, derived topology and geometry, shapes and mesh I/O."""

from __future__ import annotations

import logging
import re
from pathlib import Path

import numpy as np
import pytest

import covder
from covder import Mesh, MeshError, load_mesh, save_mesh, shapes


# --------------------------------------------------------------------------- helpers
def _tetrahedron():
    """The outward-oriented tetrahedron (0, e_x, e_y, e_z)."""
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float)
    f = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    return v, f


def _edge_weights(mesh: Mesh) -> np.ndarray:
    """Cotan edge weights 0.5 * (cot α + cot β), summed by hand over faces."""
    w = np.zeros(mesh.n_edges)
    for f in range(mesh.n_faces):
        for k in range(3):
            w[mesh.face_edges[f, k]] += 0.5 * mesh.cotangents[f, k]
    return w


@pytest.fixture(scope="module")
def ico1(icosphere):
    return icosphere(1)


# --------------------------------------------------------------------------- validation
def test_mesh_error_is_a_value_error():
    assert issubclass(MeshError, ValueError)


@pytest.mark.parametrize(
    "vertices",
    [np.zeros((4, 2)), np.zeros(12), np.zeros((4, 3, 1))],
    ids=["n-by-2", "flat", "3d"],
)
def test_wrong_vertex_shape_is_rejected(vertices):
    with pytest.raises(MeshError, match=r"vertices must have shape \(n, 3\); got"):
        Mesh(vertices, np.array([[0, 1, 2]]))


@pytest.mark.parametrize(
    "faces", [np.array([[0, 1, 2, 3]]), np.array([0, 1, 2]), np.zeros((1, 2), int)],
    ids=["quad", "flat", "edge"],
)
def test_wrong_face_shape_is_rejected(faces):
    v, _ = _tetrahedron()
    with pytest.raises(MeshError, match=r"faces must have shape \(m, 3\) \(triangles only\)"):
        Mesh(v, faces)


def test_too_few_vertices_and_no_faces_are_rejected():
    with pytest.raises(MeshError, match="at least 3 vertices; got 2"):
        Mesh(np.zeros((2, 3)), np.array([[0, 1, 1]]))
    with pytest.raises(MeshError, match="no faces"):
        Mesh(np.eye(3), np.zeros((0, 3), int))


def test_non_integer_faces_are_rejected_but_integral_floats_accepted():
    v, f = _tetrahedron()
    with pytest.raises(MeshError, match="integer vertex indices"):
        Mesh(v, f + 0.5)
    assert np.array_equal(Mesh(v, f.astype(float)).faces, f)


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_coordinates_name_the_vertex(ico1, bad):
    v = ico1.vertices.copy()
    v[7, 1] = bad
    with pytest.raises(MeshError, match=r"non-finite \(NaN or inf\) coordinates at vertices 7$"):
        Mesh(v, ico1.faces)


@pytest.mark.parametrize("index", [42, 1000, -1])
def test_index_out_of_range_names_the_face(ico1, index):
    f = ico1.faces.copy()
    f[13, 2] = index
    with pytest.raises(MeshError, match=r"faces 13 index vertices outside 0\.\.41"):
        Mesh(ico1.vertices, f)


def test_face_repeating_a_vertex_names_the_face(ico1):
    f = ico1.faces.copy()
    f[5, 2] = f[5, 0]
    with pytest.raises(MeshError, match=r"faces 5 repeat a vertex \(e\.g\. face 5 = "):
        Mesh(ico1.vertices, f)


def test_zero_area_face_names_the_face():
    # face 1 is the collinear triple (0, 1, 3); face 0 is fine
    v = np.array([[0, 0, 0], [1, 0, 0], [0.5, 1, 0], [2, 0, 0]], float)
    with pytest.raises(MeshError, match=r"degenerate faces .*: 1; e\.g\. face 1 has area 0"):
        Mesh(v, [[0, 1, 2], [1, 0, 3]], closed=False)


def test_near_zero_area_face_names_the_face():
    def sliver(height):  # face 1 = (1, 0, 3) has area height / 2
        return np.array([[0, 0, 0], [1, 0, 0], [0.5, 1, 0], [0.5, -height, 0]], float)

    faces = [[0, 1, 2], [1, 0, 3]]
    # area 5e-14 <= 1e-12 * mean_edge_length**2 (= 7.18e-13 here)
    with pytest.raises(MeshError, match=r"degenerate faces \(area <= 7.18e-13\): 1; e\.g\. face "
                                        r"1 has area 5e-14"):
        Mesh(sliver(1e-13), faces, closed=False)
    # the same sliver passes once it is above the threshold ...
    assert Mesh(sliver(1e-9), faces, closed=False).face_areas[1] == pytest.approx(5e-10)
    # ... or with a smaller min_area_ratio
    Mesh(sliver(1e-13), faces, closed=False, min_area_ratio=1e-14)


def test_mesh_copies_its_input_arrays():
    v, f = _tetrahedron()
    alias = v.view()
    m = Mesh(v, f)
    area = m.total_area
    # the caller's arrays are left as they were ...
    assert v.flags.writeable and f.flags.writeable
    # ... and writing through another view of them cannot change the validated mesh
    alias[3] = np.nan
    assert np.all(np.isfinite(m.vertices))
    assert m.total_area == area


def test_non_manifold_edge_names_the_edge():
    # three faces on edge (0, 1)
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1]], float)
    with pytest.raises(MeshError, match=r"non-manifold edges 0 .*edge 0 between vertices 0 and 1 "
                                        r"is in 3 faces"):
        Mesh(v, [[0, 1, 2], [1, 0, 3], [0, 1, 4]], closed=False)


def test_bow_tie_vertex_of_two_tetrahedra_is_rejected():
    v1, f1 = _tetrahedron()
    # the point reflection of the first tetrahedron through vertex 0 (the origin)
    v2 = -v1[1:]
    f2 = np.where(f1 > 0, f1 + 3, 0)[:, ::-1]  # reflected, so reversed to stay outward
    assert Mesh(v1, f1).genus == 0  # each tetrahedron alone is a valid closed surface
    alone = Mesh(np.vstack([v1[:1], v2]), np.where(f2 > 0, f2 - 3, 0), orient_outward=False)
    assert alone.signed_volume > 0
    with pytest.raises(MeshError, match=r"non-manifold vertices 0: .*vertex 0 joins 2 separate "
                                        r"fans"):
        Mesh(np.vstack([v1, v2]), np.vstack([f1, f2]))


def test_bow_tie_vertex_on_an_open_mesh_is_rejected():
    # two triangles touching only at vertex 0: every edge is a boundary edge, the
    # orientation is consistent, but vertex 0 is non-manifold.
    v = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [-1, 0, 0], [-1, -1, 0]], float)
    with pytest.raises(MeshError, match="non-manifold vertices 0"):
        Mesh(v, [[0, 1, 2], [0, 3, 4]], closed=False)


def _capless(mesh: Mesh, vertex: int):
    """The mesh without the faces around ``vertex`` (a hole), vertices renumbered."""
    keep = ~np.any(mesh.faces == vertex, axis=1)
    used = np.unique(mesh.faces[keep])
    remap = np.full(mesh.n_vertices, -1)
    remap[used] = np.arange(used.size)
    ring = remap[np.setdiff1d(np.unique(mesh.faces[~keep]), [vertex])]
    return mesh.vertices[used], remap[mesh.faces[keep]], ring


def test_vertex_joining_three_closed_fans_is_rejected():
    # three tetrahedra sharing only vertex 0: every edge has two faces, the
    # orientation is consistent, but vertex 0 has three fans
    v1, f1 = _tetrahedron()
    v = np.vstack([v1, v1[1:] + [3.0, 0, 0], v1[1:] + [0, 3.0, 0]])
    f = np.vstack([f1, np.where(f1 > 0, f1 + 3, 0), np.where(f1 > 0, f1 + 6, 0)])
    with pytest.raises(MeshError, match=r"non-manifold vertices 0: .*vertex 0 joins 3 separate "
                                        r"fans"):
        Mesh(v, f)


def test_closed_fan_touching_an_open_fan_is_rejected():
    # a tetrahedron (a closed fan at vertex 0) and a single triangle at vertex 0 (an
    # open fan): one boundary half-edge leaves vertex 0, yet it has two fans
    v1, f1 = _tetrahedron()
    v = np.vstack([v1, [[-1.0, 0, 0], [0, -1.0, 0]]])
    f = np.vstack([f1, [[0, 4, 5]]])
    with pytest.raises(MeshError, match=r"non-manifold vertices 0: .*vertex 0 joins 2 separate "
                                        r"fans"):
        Mesh(v, f, closed=False)


def test_pinched_boundary_vertex_of_an_open_mesh_is_rejected(icosphere):
    # cut a hole around a vertex of degree 6, then identify two opposite vertices of
    # the hole's rim (no edge and no neighbour in common): the merged vertex joins two
    # open fans while every edge stays manifold
    s = icosphere(2)
    centre = int(np.flatnonzero(np.bincount(s.faces.ravel()) == 6)[0])
    v, f, ring = _capless(s, centre)
    holed = Mesh(v, f, closed=False)  # the holed sphere is fine
    nbrs = [set(holed.edges[np.any(holed.edges == r, axis=1)].ravel()) - {r} for r in ring]
    a, b = next((ring[i], ring[j]) for i in range(6) for j in range(i + 1, 6)
                if ring[j] not in nbrs[i] and not nbrs[i] & nbrs[j])
    keep = np.setdiff1d(np.arange(v.shape[0]), [a])
    remap = np.full(v.shape[0], -1)
    remap[keep] = np.arange(keep.size)
    pinched = remap[np.where(f == a, b, f)]
    with pytest.raises(MeshError, match=rf"non-manifold vertices {remap[b]}: .*joins 2 separate "
                                        r"fans"):
        Mesh(v[keep], pinched, closed=False)


def test_non_manifold_vertices_are_all_listed():
    # a chain of seven tetrahedra, tetrahedron i on vertices 3i..3i+3, so consecutive
    # ones share one vertex: six bow-tie vertices, listed with their count
    _, f1 = _tetrahedron()
    f = np.vstack([f1 + 3 * i for i in range(7)])
    v = np.random.default_rng(2).normal(size=(f.max() + 1, 3))
    with pytest.raises(MeshError, match=r"non-manifold vertices 3, 6, 9, 12, 15, \.\.\. \(6 in "
                                        r"all\): .*vertex 3 joins 2 separate fans"):
        Mesh(v, f)


def test_closed_mesh_checked_as_open_has_the_same_tables(icosphere):
    # the closed fast path and the general path (taken here because one face is
    # missing) agree on the edges they share
    s = icosphere(2)
    m = Mesh(s.vertices, s.faces[1:], closed=False)
    np.testing.assert_array_equal(m.faces, s.faces[1:])
    assert m.n_edges == s.n_edges  # removing a face removes no edge
    np.testing.assert_array_equal(m.edges, s.edges)
    np.testing.assert_array_equal(m.face_edges, s.face_edges[1:])
    np.testing.assert_array_equal(m.face_edge_signs, s.face_edge_signs[1:])
    expected = s.edge_faces - 1
    expected[expected < 0] = -1
    np.testing.assert_array_equal(m.edge_faces, expected)


@pytest.mark.parametrize("kind", ["closed", "open", "shuffled", "reversed"])
def test_face_neighbors_match_edge_faces(icosphere, kind):
    s = icosphere(2)
    f = {"closed": s.faces, "open": s.faces[3:], "reversed": s.faces[:, ::-1],
         "shuffled": s.faces[np.random.default_rng(3).permutation(s.n_faces)]}[kind]
    m = Mesh(s.vertices, f, closed=kind != "open")
    ef = m.edge_faces[m.face_edges]  # (m, 3, 2)
    own = np.arange(m.n_faces)[:, None]
    expected = np.where(ef.min(axis=2) < 0, -1, ef[:, :, 0] + ef[:, :, 1] - own)
    np.testing.assert_array_equal(m.face_neighbors, expected)
    assert (m.face_neighbors < 0).sum() == (m.edge_faces < 0).sum()
    assert ((m.face_neighbors < 0).sum() > 0) == (kind == "open")


def _bits(x):
    return np.asarray(x, dtype=np.float64).view(np.int64)


@pytest.mark.parametrize("kind", ["as_given", "reversed", "shuffled"])
def test_cached_geometry_has_the_bits_of_the_textbook_formulas(random_sphere, kind):
    # areas, normals, edge lengths and volume are computed from contiguous coordinate
    # columns; they must be bit for bit the np.cross / np.linalg.norm / einsum values
    rng = np.random.default_rng(5)
    f = {"as_given": random_sphere.faces, "reversed": random_sphere.faces[:, ::-1],
         "shuffled": np.roll(random_sphere.faces[rng.permutation(random_sphere.n_faces)], 1,
                             axis=1)}[kind]
    m = Mesh(random_sphere.vertices, f)
    p = m.vertices[m.faces]
    c = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    assert np.array_equal(_bits(m.face_areas), _bits(0.5 * np.linalg.norm(c, axis=1)))
    assert np.array_equal(_bits(m.face_normals),
                          _bits(c / np.linalg.norm(c, axis=1, keepdims=True)))
    e = m.edges
    assert np.array_equal(_bits(m.edge_lengths),
                          _bits(np.linalg.norm(m.vertices[e[:, 1]] - m.vertices[e[:, 0]], axis=1)))
    vol = float(np.einsum("ij,ij->i", p[:, 0], np.cross(p[:, 1], p[:, 2])).sum() / 6.0)
    assert m.signed_volume == vol > 0
    # the lazily computed volume (no orientation fix asked for) is the same number
    assert Mesh(m.vertices, m.faces, orient_outward=False).signed_volume == vol


def test_reoriented_mesh_equals_the_mesh_built_from_its_faces(icosphere):
    # the orientation fix permutes the tables instead of rebuilding them: the result
    # must be what building from the fixed faces gives
    s = icosphere(3)
    flipped = Mesh(s.vertices, s.faces[:, ::-1])
    direct = Mesh(s.vertices, flipped.faces)
    for name in ("faces", "edges", "face_edges", "face_edge_signs", "edge_faces",
                 "face_neighbors"):
        np.testing.assert_array_equal(getattr(flipped, name), getattr(direct, name), name)
    for name in ("face_areas", "face_normals", "edge_lengths", "cotangents"):
        assert np.array_equal(_bits(getattr(flipped, name)), _bits(getattr(direct, name))), name
    assert flipped.signed_volume == direct.signed_volume


def test_half_edge_sort_falls_back_to_argsort_for_huge_keys():
    from covder.core.mesh import _sorted_half_edges

    rng = np.random.default_rng(0)
    tail = rng.integers(0, 50, 300)
    head = rng.integers(0, 50, 300)
    for n in (50, 2**31):  # packed sort / too big to pack with the index
        order, key = _sorted_half_edges(tail, head, n)
        ref = np.minimum(tail, head) * n + np.maximum(tail, head)
        np.testing.assert_array_equal(order, np.argsort(ref, kind="stable"))
        np.testing.assert_array_equal(key, ref[order])


def test_inconsistent_orientation_names_the_flipped_face(ico1):
    f = ico1.faces.copy()
    f[11] = f[11, [0, 2, 1]]
    with pytest.raises(MeshError, match=r"inconsistent orientation at edges .*: e\.g\. faces "
                                        r"\d+ and \d+ traverse edge") as info:
        Mesh(ico1.vertices, f)
    named = [int(s) for s in info.value.args[0].split("faces ")[1].split(" traverse")[0]
             .split(" and ")]
    assert 11 in named
    # the three edges listed are exactly those of the flipped face
    edges = info.value.args[0].split("at edges ")[1].split(":")[0]
    assert sorted(int(e) for e in edges.split(", ")) == sorted(ico1.face_edges[11].tolist())


def test_open_mesh_rejected_when_closed_and_accepted_otherwise(ico1):
    f = ico1.faces[1:]
    with pytest.raises(MeshError, match=r"the surface is open: 3 boundary edges \(e\.g\. edge \d+ "
                                        r"between vertices \d+ and \d+\)"):
        Mesh(ico1.vertices, f)
    m = Mesh(ico1.vertices, f, closed=False)
    assert not m.closed
    missing = np.flatnonzero((m.edge_faces == -1).any(axis=1))
    assert sorted(missing.tolist()) == sorted(ico1.face_edges[0].tolist())
    # each boundary edge keeps exactly one of its two faces
    assert np.all((m.edge_faces[missing] == -1).sum(axis=1) == 1)


def test_unreferenced_vertex_names_the_vertex(ico1):
    v = np.vstack([ico1.vertices, [[5.0, 5.0, 5.0]]])
    with pytest.raises(MeshError, match=r"unreferenced vertices 42 "):
        Mesh(v, ico1.faces)


def test_arrays_are_read_only(ico1):
    with pytest.raises(ValueError):
        ico1.vertices[0, 0] = 1.0
    with pytest.raises(ValueError):
        ico1.faces[0, 0] = 1


# --------------------------------------------------------------------------- valid meshes
@pytest.mark.parametrize("level", [0, 1, 2, 3])
def test_icosphere_topology(icosphere, level):
    m = icosphere(level)
    assert m.n_faces == 20 * 4**level
    assert m.n_edges == 30 * 4**level
    assert m.euler_characteristic == 2
    assert m.genus == 0
    assert m.closed


@pytest.mark.parametrize("level", [0, 1, 2, 3])
def test_icosphere_normals_point_outward(icosphere, level):
    m = icosphere(level)
    assert np.all(np.einsum("ij,ij->i", m.face_normals, m.barycenters) > 0)
    assert m.signed_volume > 0
    np.testing.assert_allclose(np.linalg.norm(m.vertices, axis=1), 1.0, rtol=0, atol=1e-15)


def test_icosphere_area_converges_to_4pi_at_second_order(icosphere):
    err = np.array([4 * np.pi - icosphere(L).total_area for L in range(4)])
    assert np.all(err > 0)  # inscribed: always smaller than the sphere
    # measured 2.9918, 0.90044, 0.23652, 0.059878
    np.testing.assert_allclose(err, [2.9918, 0.90044, 0.23652, 0.059878], rtol=1e-4)
    # measured ratios 3.32, 3.81, 3.95 (-> 4: second order in h)
    assert np.all(err[1:] / err[:-1] < 1 / 3.3)
    assert err[3] / 4 / np.pi < 4.8e-3  # measured 4.765e-3 relative


@pytest.mark.parametrize("level", [0, 2])
def test_edge_face_incidence_is_consistent(icosphere, level):
    m = icosphere(level)
    f, fe, sg, ef, e = m.faces, m.face_edges, m.face_edge_signs, m.edge_faces, m.edges
    assert np.all(e[:, 0] < e[:, 1])
    assert len({tuple(x) for x in e.tolist()}) == m.n_edges
    for k in range(3):
        a, b = f[:, (k + 1) % 3], f[:, (k + 2) % 3]
        # face_edges[f, k] is the edge opposite corner k
        np.testing.assert_array_equal(e[fe[:, k]], np.sort(np.stack([a, b], 1), axis=1))
        np.testing.assert_array_equal(sg[:, k], np.where(a < b, 1, -1))
    # every edge of a closed mesh has two faces; column 0 runs a -> b, column 1 b -> a
    assert np.all(ef >= 0)
    for col, sign in ((0, 1), (1, -1)):
        faces = ef[:, col]
        k = np.argmax(fe[faces] == np.arange(m.n_edges)[:, None], axis=1)
        np.testing.assert_array_equal(fe[faces, k], np.arange(m.n_edges))
        np.testing.assert_array_equal(sg[faces, k], sign)
    # each (face, corner) pair appears exactly once in edge_faces
    assert np.array_equal(np.sort(ef.ravel()), np.repeat(np.arange(m.n_faces), 3))


def test_reversed_faces_are_reoriented_outward(icosphere):
    s = icosphere(2)
    m = Mesh(s.vertices, s.faces[:, ::-1])
    assert m.signed_volume == pytest.approx(s.signed_volume, rel=1e-14)
    assert np.all(np.einsum("ij,ij->i", m.face_normals, m.barycenters) > 0)
    np.testing.assert_allclose(m.face_normals, s.face_normals, atol=1e-15)
    # the fix is a per-face cyclic rotation of the original vertex order
    for face, orig in zip(m.faces, s.faces, strict=True):
        assert any(np.array_equal(face, np.roll(orig, r)) for r in range(3))
    # ... unless the caller asks to keep the given orientation
    inward = Mesh(s.vertices, s.faces[:, ::-1], orient_outward=False)
    assert inward.signed_volume < 0
    assert np.all(np.einsum("ij,ij->i", inward.face_normals, inward.barycenters) < 0)


def test_cotangents_match_the_corner_angles(random_sphere):
    m = random_sphere
    p = m.vertices[m.faces]
    for k in range(3):
        u = p[:, (k + 1) % 3] - p[:, k]
        w = p[:, (k + 2) % 3] - p[:, k]
        cos = np.einsum("ij,ij->i", u, w) / np.linalg.norm(u, axis=1) / np.linalg.norm(w, axis=1)
        np.testing.assert_allclose(m.cotangents[:, k], 1 / np.tan(np.arccos(cos)), rtol=1e-9,
                                   atol=1e-12)
    # angles of each triangle sum to pi
    ang = np.arctan2(1.0, m.cotangents)
    np.testing.assert_allclose(ang.sum(axis=1), np.pi, rtol=1e-13)


def test_torus_has_genus_one():
    t = shapes.torus(1)
    assert t.euler_characteristic == 0
    assert t.genus == 1
    assert t.signed_volume > 0
    # the inscribed mesh of the torus of revolution (R=1, r=0.4, 32 x 13 grid) has a bit
    # less than its volume 2 pi^2 R r^2: measured -4.37%
    assert t.signed_volume == pytest.approx(2 * np.pi**2 * 0.16, rel=0.045)
    assert t.signed_volume < 2 * np.pi**2 * 0.16


@pytest.mark.parametrize("level", [0, 1, 2, 3, 4])
def test_default_ellipsoid_is_acute(level):
    m = shapes.ellipsoid(level)
    assert np.all(m.cotangents > 0)
    assert m.genus == 0


def test_flat_ellipsoid_gets_negative_cotan_weights_from_level_3():
    counts = []
    for level in range(5):
        m = shapes.ellipsoid(level, (1.0, 0.8, 0.6))
        counts.append((int(np.sum(m.cotangents <= 0)), int(np.sum(_edge_weights(m) <= 0))))
    # measured: obtuse corners appear at level 2 (4 corners) but every edge weight is still
    # positive; level 3 has 4 and level 4 has 24 edges with non-positive cotan weight
    assert counts == [(0, 0), (0, 0), (4, 0), (16, 4), (64, 24)]


def test_ellipsoid_axes_are_validated():
    with pytest.raises(ValueError, match="three positive numbers"):
        shapes.ellipsoid(1, (1.0, -1.0, 1.0))
    with pytest.raises(ValueError, match="level must be in 0..8"):
        shapes.icosphere(9)


def test_sample_scan_cow_is_a_closed_genus_zero_mesh():
    cow = shapes.sample_scan("cow")
    assert cow.closed
    assert cow.n_faces == 5804
    assert cow.euler_characteristic == 2
    assert cow.genus == 0
    assert cow.signed_volume > 0
    with pytest.raises(ValueError, match="unknown scan 'horse'"):
        shapes.sample_scan("horse")


# --------------------------------------------------------------------------- face fields
def test_check_face_field_accepts_tangent_fields(icosphere, rng):
    m = icosphere(2)
    X = m.project_to_faces(rng.normal(size=(m.n_faces, 3)))
    out = m.check_face_field(X)
    assert out.dtype == np.float64
    np.testing.assert_array_equal(out, X)


def test_check_face_field_rejects_wrong_shape(icosphere):
    m = icosphere(1)
    with pytest.raises(ValueError,
                       match=r"U must be a face field of shape \(80, 3\); got \(80, 2\)"):
        m.check_face_field(np.zeros((80, 2)), "U")
    with pytest.raises(ValueError, match=r"shape \(80, 3\); got \(79, 3\)"):
        m.check_face_field(np.zeros((79, 3)))


def test_check_face_field_rejects_nan(icosphere, rng):
    m = icosphere(1)
    X = m.project_to_faces(rng.normal(size=(m.n_faces, 3)))
    X[17, 0] = np.nan
    with pytest.raises(ValueError, match="V has non-finite values at faces 17$"):
        m.check_face_field(X, "V")


def test_check_face_field_rejects_non_tangent(icosphere, rng):
    m = icosphere(1)
    X = m.project_to_faces(rng.normal(size=(m.n_faces, 3)))
    X[3] += 1e-3 * m.face_normals[3]
    with pytest.raises(ValueError, match=r"V is not tangent to the faces: .* at faces 3; project"):
        m.check_face_field(X, "V")
    # the raw ambient field is rejected outright
    with pytest.raises(ValueError, match="not tangent"):
        m.check_face_field(rng.normal(size=(m.n_faces, 3)))


# --------------------------------------------------------------------------- I/O
def test_load_missing_file(tmp_path):
    p = tmp_path / "nope.ply"
    with pytest.raises(MeshError, match=f"{p}: no such file"):
        load_mesh(p)


def test_load_empty_file(tmp_path):
    p = tmp_path / "empty.obj"
    p.write_bytes(b"")
    with pytest.raises(MeshError, match=f"{p}: the file is empty"):
        load_mesh(p)


def test_load_directory(tmp_path):
    p = tmp_path / "mesh.ply"
    p.mkdir()
    with pytest.raises(MeshError, match=f"{p}: is a directory"):
        load_mesh(p)


@pytest.mark.parametrize("ext", [".ply", ".obj"])
def test_load_corrupt_file(tmp_path, ext):
    p = tmp_path / f"garbage{ext}"
    p.write_bytes(np.random.default_rng(0).bytes(500))
    with pytest.raises(MeshError, match=f"{p}: cannot be read as a mesh"):
        load_mesh(p)


def test_load_obj_without_faces(tmp_path):
    p = tmp_path / "points.obj"
    p.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\n")
    with pytest.raises(MeshError, match=rf"{p}: the file has no faces \(3 vertices\)"):
        load_mesh(p)


def test_load_names_the_file_on_validation_errors(tmp_path, icosphere):
    s = icosphere(1)
    p = tmp_path / "open.ply"
    save_mesh(Mesh(s.vertices, s.faces[1:], closed=False), p)
    with pytest.raises(MeshError, match=f"{p}: the surface is open"):
        load_mesh(p)
    assert load_mesh(p, closed=False).n_faces == 79


# PLY is written in binary doubles (exact); OBJ with 16 decimals (measured max error
# 5.6e-17 on the unit sphere)
@pytest.mark.parametrize(("ext", "atol"), [(".ply", 0.0), (".obj", 1e-15)])
def test_save_load_round_trip(tmp_path, icosphere, ext, atol):
    s = icosphere(2)
    p = tmp_path / f"ico{ext}"
    save_mesh(s, p)
    m = load_mesh(p)
    np.testing.assert_allclose(m.vertices, s.vertices, rtol=0, atol=atol)
    np.testing.assert_array_equal(m.faces, s.faces)
    # atomic write: nothing but the destination is left in the folder
    assert [q.name for q in tmp_path.iterdir()] == [p.name]


@pytest.mark.parametrize("where", ["first", "last"])
def test_load_removes_unreferenced_vertices(tmp_path, icosphere, caplog, where):
    s = icosphere(1)
    lines = [f"v {x:.17g} {y:.17g} {z:.17g}" for x, y, z in s.vertices]
    shift = 1
    if where == "first":
        lines.insert(0, "v 9 9 9")
        shift = 2
    else:
        lines.append("v 9 9 9")
    lines += [f"f {a + shift} {b + shift} {c + shift}" for a, b, c in s.faces]
    p = tmp_path / "extra.obj"
    p.write_text("\n".join(lines) + "\n")
    with pytest.raises(MeshError, match="unreferenced vertices"):
        Mesh(np.vstack([s.vertices, [[9.0, 9, 9]]]), s.faces)  # Mesh itself refuses them
    with caplog.at_level(logging.WARNING, logger="covder.core.io"):
        m = load_mesh(p)
    assert "removed 1 unreferenced vertices" in caplog.text
    assert m.n_vertices == s.n_vertices
    np.testing.assert_allclose(m.vertices, s.vertices, rtol=0, atol=1e-16)
    np.testing.assert_array_equal(m.faces, s.faces)


def test_make_dispatches_named_shapes(icosphere):
    np.testing.assert_array_equal(shapes.make("sphere", 1).vertices, icosphere(1).vertices)
    assert shapes.make("torus", 0).genus == 1
    with pytest.raises(MeshError, match="unknown shape 'cube'"):
        shapes.make("cube")
    assert isinstance(covder.shapes.make("ellipsoid", 0), Mesh)


# --------------------------------------------------------------------------- mutation survivors
# Tests that make test_mesh.py itself catch the mutants of core/mesh.py that other files'
# tests caught (issue 23; tests/mutation/annotations.csv lists them).
def test_cross_rows_is_np_cross_bit_for_bit(rng):
    from covder.core.mesh import cross_rows

    a, b = rng.standard_normal((2, 50, 3))
    assert np.array_equal(cross_rows(a, b), np.cross(a, b))


def test_faces_are_read_only_also_after_reorientation(icosphere):
    s = icosphere(1)
    for m in (s, Mesh(s.vertices, s.faces[:, ::-1])):
        with pytest.raises(ValueError, match="read-only"):
            m.faces[0, 0] = 1


def test_a_zero_area_face_is_refused_even_with_a_zero_area_ratio():
    # area 0 is not above a tolerance of 0
    tri = np.array([[0, 0, 0], [1, 0, 0], [2, 0, 0]], float)
    with pytest.raises(MeshError, match="degenerate faces"):
        Mesh(tri, np.array([[0, 1, 2]]), closed=False, min_area_ratio=0.0)


def test_a_closed_oriented_manifold_takes_the_paired_fast_path(icosphere, monkeypatch):
    import covder.core.mesh as mesh_mod

    s = icosphere(2)

    def fail(*args, **kwargs):
        raise AssertionError("the general topology path ran on a closed oriented manifold")

    monkeypatch.setattr(mesh_mod, "general_topology", fail)
    m = Mesh(s.vertices, s.faces)
    np.testing.assert_array_equal(m.edge_faces, s.edge_faces)


def test_two_components_are_labelled_and_reoriented_separately(icosphere):
    s = icosphere(1)
    # the second sphere inside out: only its faces are flipped back
    v = np.vstack([s.vertices, s.vertices + [3.0, 0, 0]])
    f = np.vstack([s.faces, s.faces[:, ::-1] + s.n_vertices])
    m = Mesh(v, f)
    assert m.n_components == 2
    np.testing.assert_array_equal(m.face_components, np.repeat([0, 1], s.n_faces))
    np.testing.assert_array_equal(m.faces[:s.n_faces], s.faces)
    inner = Mesh(s.vertices, m.faces[s.n_faces:] - s.n_vertices, orient_outward=False)
    assert inner.signed_volume > 0
    direct = Mesh(v, m.faces)
    for name in ("edges", "face_edges", "face_edge_signs", "edge_faces", "face_neighbors"):
        np.testing.assert_array_equal(getattr(m, name), getattr(direct, name), name)


def _annulus(n: int = 12, r_in: float = 0.5):
    """A flat annulus in z = 0 (normal +z): n vertices on each of radii r_in and 1."""
    t = 2 * np.pi * np.arange(n) / n
    ring = np.stack([np.cos(t), np.sin(t), 0 * t], axis=1)
    v = np.vstack([ring, r_in * ring])  # outer 0..n-1, inner n..2n-1
    i, j = np.arange(n), (np.arange(n) + 1) % n
    f = np.vstack([np.stack([i, j, n + i], 1), np.stack([j, n + j, n + i], 1)])
    return Mesh(v, f, closed=False)


def test_boundary_loops_of_an_annulus_run_with_the_surface_on_their_left():
    n = 12
    m = _annulus(n)
    outer, inner = m.boundary_loops  # the longer first
    np.testing.assert_array_equal(outer, np.arange(n))  # counter-clockwise, from vertex 0
    np.testing.assert_array_equal(inner, n + np.r_[0, np.arange(n - 1, 0, -1)])  # clockwise
    side = 2 * np.sin(np.pi / n)
    np.testing.assert_allclose(m.boundary_loop_lengths(), [n * side, n * side / 2],
                               rtol=1e-14)
    assert m.boundary_vertex_mask.all()
    f, nu = m.boundary_edge_normals()
    e = m.edges[m.boundary_edges]
    d = m.vertices[e[:, 1]] - m.vertices[e[:, 0]]
    np.testing.assert_allclose(np.linalg.norm(nu, axis=1), 1.0, rtol=1e-14)
    np.testing.assert_allclose(np.einsum("ij,ij->i", nu, d), 0.0, atol=1e-14)
    np.testing.assert_allclose(nu[:, 2], 0.0, atol=1e-14)  # in the face plane
    assert np.all(np.isin(m.boundary_edges, m.face_edges[f]))


def test_component_mesh_is_the_component_on_its_own():
    s = shapes.icosphere(1)
    two = shapes.two_spheres(1)
    second = two.component_mesh(1)
    np.testing.assert_array_equal(second.faces, s.faces)
    np.testing.assert_allclose(second.vertices, s.vertices + [3.0, 0, 0])
    with pytest.raises(ValueError, match=r"0\.\.1; got 2"):
        two.component_mesh(2)


def test_edge_midpoints_and_lengths_by_hand():
    v, f = _tetrahedron()
    m = Mesh(v, f)
    for (a, b), mid, length in zip(m.edges, m.edge_midpoints, m.edge_lengths, strict=True):
        np.testing.assert_allclose(mid, (v[a] + v[b]) / 2, rtol=0, atol=1e-15)
        assert length == pytest.approx(np.linalg.norm(v[b] - v[a]), rel=1e-15)


def test_face_field_and_function_checks(ico1):
    m = ico1
    np.testing.assert_array_equal(m.check_face_field(np.zeros((m.n_faces, 3))), 0.0)
    with pytest.raises(ValueError, match="not tangent"):
        m.check_face_field(m.face_normals)
    with pytest.raises(ValueError, match=r"shape \(80,\)"):
        m.check_face_function(np.zeros(79))
    with pytest.raises(ValueError, match="non-finite"):
        m.check_face_function(np.full(80, np.nan))
    assert m.check_face_function(np.arange(80)).dtype == np.float64


def test_error_messages_name_the_offending_edge_and_faces(icosphere):
    s = icosphere(1)
    # open, with closed=True: the first boundary edge and its two vertices
    open_f = s.faces[1:]
    with pytest.raises(MeshError) as err:
        Mesh(s.vertices, open_f)
    a, b = Mesh(s.vertices, open_f, closed=False).edges[
        Mesh(s.vertices, open_f, closed=False).boundary_edges[0]]
    assert f"between vertices {a} and {b}" in str(err.value)
    # one face flipped: the message names it and one neighbour across a shared edge
    f = s.faces.copy()
    f[5] = f[5, ::-1]
    with pytest.raises(MeshError, match="inconsistent orientation") as err:
        Mesh(s.vertices, f)
    msg = str(err.value)
    named = {int(x) for x in msg.split("e.g. faces ")[1].split(" traverse")[0]
             .split(" and ")}
    assert 5 in named and len(named) == 2
    # the two faces named share the edge named (edges numbered in sorted order)
    edge = int(msg.split("traverse edge ")[1].split()[0])
    a, b = np.unique(np.sort(f[:, [[1, 2], [2, 0], [0, 1]]].reshape(-1, 2), axis=1),
                     axis=0)[edge]
    for face in named:
        assert {a, b} <= set(f[face].tolist()), (face, a, b)
    # duplicate faces: the first duplicate is the example
    f = np.vstack([s.faces, s.faces[[7, 3]]])
    with pytest.raises(MeshError, match=rf"e\.g\. face {s.n_faces} has the vertices of face 7"):
        Mesh(s.vertices, f)


def test_open_mesh_edge_faces_put_the_face_running_a_to_b_first():
    m = _annulus(8)
    ef, sg, fe = m.edge_faces, m.face_edge_signs, m.face_edges
    for col, sign in ((0, 1), (1, -1)):
        has = np.flatnonzero(ef[:, col] >= 0)
        faces = ef[has, col]
        k = np.argmax(fe[faces] == has[:, None], axis=1)
        np.testing.assert_array_equal(sg[faces, k], sign)
    assert (ef < 0).sum() == m.boundary_edges.size == 16


def test_manifold_fans_are_confirmed_without_the_graph_search(icosphere, monkeypatch):
    import scipy.sparse

    s = icosphere(2)

    def fail(*args, **kwargs):
        raise AssertionError("the exact fan count ran on a manifold mesh")

    monkeypatch.setattr(scipy.sparse, "coo_matrix", fail)
    for v, f, closed in ((s.vertices, s.faces, True),
                         (_annulus(8).vertices, _annulus(8).faces, False)):
        Mesh(v, f, closed=closed)


def test_coincident_vertices_count_relative_to_the_mean_edge_length():
    from covder.core.validation import coincident_vertices

    # an icosphere with radii jittered by up to 20 % (seed 1): its three face-edge
    # columns have means 0.7 % apart, so the window below tells them apart
    s = shapes.icosphere(2)
    v = s.vertices * (1 + 0.2 * np.random.default_rng(1).random((s.n_vertices, 1)))
    f = s.faces
    h = np.linalg.norm(v[f[:, [1, 2, 0]]] - v[f], axis=2).mean()
    for d, count in ((0.0997, 1), (0.1003, 0)):
        near = np.vstack([v, v[3] + [d * h, 0, 0]])
        assert coincident_vertices(near, f, tolerance=0.1) == count, d


def test_atomic_writes_leave_nothing_on_error_and_npz_compresses_on_request(tmp_path):
    import zipfile

    from covder.core.io import atomic_path, load_npz, save_npz

    with pytest.raises(RuntimeError), atomic_path(tmp_path / "x.txt") as tmp:
        Path(tmp).write_text("half")
        raise RuntimeError("boom")
    assert list(tmp_path.iterdir()) == []
    for compress, kind in ((True, zipfile.ZIP_DEFLATED), (False, zipfile.ZIP_STORED)):
        path = tmp_path / f"a{compress}.npz"
        save_npz(path, compress=compress, a=np.zeros(100))
        with zipfile.ZipFile(path) as z:
            assert {i.compress_type for i in z.infolist()} == {kind}
        assert np.array_equal(load_npz(path)["a"], np.zeros(100))


def test_load_mesh_repairs_on_request_and_keeps_the_largest_component(tmp_path, icosphere):
    from covder.shapes import defects

    s = icosphere(1)
    v, f = defects.unwelded(s)
    path = tmp_path / "unwelded.obj"
    path.write_text("".join(f"v {x:.17g} {y:.17g} {z:.17g}\n" for x, y, z in v)
                    + "".join(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in f))
    with pytest.raises(MeshError, match="repair=True"):
        load_mesh(path)
    m = load_mesh(path, repair=True)
    assert (m.n_vertices, m.n_faces, m.n_components) == (s.n_vertices, s.n_faces, 1)
    save_mesh(shapes.two_spheres(1), tmp_path / "two.ply")
    assert load_mesh(tmp_path / "two.ply").n_components == 2
    assert load_mesh(tmp_path / "two.ply", components="largest").n_faces == s.n_faces


def test_check_mesh_and_the_tbb_path_of_lagrange(ico1):
    import importlib.util

    from covder.core.checks import check_mesh
    from covder.core.meshlab import _lagrange_tbb

    assert check_mesh(ico1) is ico1
    with pytest.raises(ValueError, match="got tuple"):
        check_mesh((ico1.vertices, ico1.faces))
    spec = importlib.util.find_spec("lagrange")
    if spec is None:
        assert _lagrange_tbb() is None
    else:  # the wheel ships its TBB beside the package
        assert Path(_lagrange_tbb()) == Path(spec.submodule_search_locations[0],
                                             "libtbb.so.12")


# --------------------------------------------------------------------------- fresh checks
# direct checks of argument and mesh validation the other tests pass through (issue 23)
def test_min_area_ratio_must_be_finite_and_non_negative(ico1):
    for bad in (np.inf, -1e-12, np.nan, "1e-12", None):
        with pytest.raises(MeshError, match="min_area_ratio must be a non-negative number"):
            Mesh(ico1.vertices, ico1.faces, min_area_ratio=bad)
    for ok in (0, 0.0, np.float32(1e-9), np.int64(0)):
        assert Mesh(ico1.vertices, ico1.faces, min_area_ratio=ok).n_faces == 80


def test_vertices_must_be_real_numbers():
    v, f = _tetrahedron()
    for bad in (v.astype(complex), v.astype(str), np.array(v, dtype=object).astype("U8")):
        with pytest.raises(MeshError, match="vertices must be real numbers"):
            Mesh(bad, f)
    with pytest.raises(MeshError, match="vertices and faces must be arrays"):
        Mesh([[0, 0, 0], [1, 0], [0, 1, 0]], [[0, 1, 2]], closed=False)
    with pytest.raises(MeshError, match="the mesh has no faces"):
        Mesh(v, np.zeros((0, 3), dtype=np.int64))


@pytest.mark.parametrize("face", [[0, 0, 1], [0, 1, 1], [1, 0, 1], [2, 2, 2]])
def test_a_face_repeating_a_vertex_is_refused_whichever_corners(face):
    v, f = _tetrahedron()
    f = np.vstack([f[1:], face])
    with pytest.raises(MeshError, match="repeat a vertex|degenerate|repeated"):
        Mesh(v, f, closed=False)


def test_a_pillow_is_one_face_twice():
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0.0]])
    with pytest.raises(MeshError, match=r"duplicate faces 1: e\.g\. face 1 has the vertices "
                                        r"of face 0"):
        Mesh(v, [[0, 1, 2], [0, 2, 1]])


def test_the_open_surface_message_names_the_first_boundary_edge(ico1):
    f = ico1.faces[3:]
    opened = Mesh(ico1.vertices[np.unique(f)], np.searchsorted(np.unique(f), f),
                  closed=False)
    first = opened.boundary_edges[0]
    assert opened.boundary_edges[1] != first
    with pytest.raises(MeshError, match=rf"e\.g\. edge {first} between vertices "
                                        rf"{opened.edges[first, 0]} and "
                                        rf"{opened.edges[first, 1]}\)"):
        Mesh(opened.vertices, opened.faces)


def test_tangency_is_relative_to_the_field_even_when_it_is_tiny(ico1):
    # |X| ~ 1e-4 with a normal part of 1e-7: 1e-3 of |X|, above rtol = 1e-6 of |X|
    X = 1e-4 * np.cross(ico1.face_normals, [0.0, 0.0, 1.0])
    ico1.check_face_field(X)
    with pytest.raises(ValueError, match="not tangent"):
        ico1.check_face_field(X + 1e-7 * ico1.face_normals)


def test_repr_lists_components_only_when_there_are_several(ico1):
    assert repr(ico1) == "Mesh(n_vertices=42, n_faces=80, n_edges=120, genus=0)"
    two = shapes.two_spheres(1)
    assert repr(two).endswith("genus=0, components=2)")


def test_save_mesh_writes_an_ordinary_file_with_a_dotted_name(tmp_path, ico1):
    import os
    import stat

    path = tmp_path / "scan.v2.ply"
    save_mesh(ico1, path)
    umask = os.umask(0)
    os.umask(umask)
    assert stat.S_IMODE(path.stat().st_mode) == 0o666 & ~umask
    assert [p.name for p in tmp_path.iterdir()] == ["scan.v2.ply"]
    back = load_mesh(path)
    np.testing.assert_allclose(back.vertices, ico1.vertices)


def test_three_components_each_get_their_own_faces(icosphere):
    parts = [(icosphere(1), 0.0), (icosphere(0), 5.0), (icosphere(0), -5.0)]
    v = np.vstack([m.vertices + [x, 0, 0] for m, x in parts])
    offs = np.cumsum([0] + [m.n_vertices for m, _ in parts])
    f = np.vstack([m.faces + o for (m, _), o in zip(parts, offs[:-1], strict=True)])
    mesh = Mesh(v, f)
    comps = mesh.components
    assert [c.n_faces for c in comps] == [80, 20, 20]
    for i, c in enumerate(comps):
        np.testing.assert_array_equal(c.faces, np.flatnonzero(mesh.face_components == i))
        assert type(c.genus) is int and c.genus == 0
    np.testing.assert_array_equal(comps[1].faces, np.arange(80, 100))
    np.testing.assert_array_equal(comps[2].faces, np.arange(100, 120))


def test_load_npz_never_unpickles(tmp_path):
    from covder.core.io import load_npz

    np.savez(tmp_path / "obj.npz", x=np.array([{"a": 1}], dtype=object))
    with pytest.raises(ValueError, match="allow_pickle"):
        load_npz(tmp_path / "obj.npz")


def test_a_bow_tie_names_only_its_own_vertex_beside_an_open_fan():
    # vertex 3 joins two fans; vertex 1's fan (faces 0 and 1) is a path ending at the
    # first half-edge, which the fan count must still see as one fan
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0], [2, 1, 0], [1, 2, 0.0]])
    with pytest.raises(MeshError, match=r"^non-manifold vertices 3: .* \(e\.g\. vertex 3 "
                                        r"joins 2 separate fans\)"):
        Mesh(v, [[0, 1, 2], [2, 1, 3], [3, 4, 5]], closed=False)


# --------------------------------------------------------------------------- seed-1 survivors
# tests written from the survivors of the fresh core sample (seed 1, issue 23)
def test_half_edge_sort_with_vertex_ids_too_large_to_pack():
    from covder.core.mesh import _sorted_half_edges

    rng = np.random.default_rng(4)
    for n in (50, 2**31):  # packed sort, and n * n too large for key << shift: argsort
        tail = rng.integers(0, n, 60, dtype=np.int64)
        head = rng.integers(0, n, 60, dtype=np.int64)
        key = np.minimum(tail, head) * n + np.maximum(tail, head)
        order, skey = _sorted_half_edges(tail.copy(), head.copy(), n)
        np.testing.assert_array_equal(order, np.argsort(key, kind="stable"))
        np.testing.assert_array_equal(skey, key[order])


def test_a_torus_component_has_genus_one():
    mesh = shapes.disjoint_union([shapes.torus(0), shapes.icosphere(0)])
    assert [(c.genus, c.euler_characteristic) for c in mesh.components] == [(1, 0), (0, 2)]


def test_the_non_manifold_edge_message_gives_the_first_edge_s_vertices(ico1):
    h = ico1.mean_edge_length
    v, f = ico1.vertices, ico1.faces
    tips, extra = [], []
    for e in (7, 60):  # two fins, on two edges
        a, b = ico1.edges[e]
        tips.append((v[a] + v[b]) / 2 * (1 + h))  # a tip outside the sphere
        extra.append([a, b, ico1.n_vertices + len(tips) - 1])
    with pytest.raises(MeshError) as err:
        Mesh(np.vstack([v, tips]), np.vstack([f, extra]))
    msg = str(err.value)
    first = min(tuple(sorted(ico1.edges[e])) for e in (7, 60))
    assert msg.startswith("non-manifold edges ")
    assert f"between vertices {first[0]} and {first[1]} is in 3 faces" in msg


def test_load_mesh_says_after_the_repair_only_when_it_repaired(tmp_path, ico1):
    path = tmp_path / "open.obj"
    f = ico1.faces[:-1]
    path.write_text("".join(f"v {x:.17g} {y:.17g} {z:.17g}\n" for x, y, z in ico1.vertices)
                    + "".join(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in f))
    with pytest.raises(MeshError) as err:
        load_mesh(path)
    assert "the surface is open" in str(err.value) and "after the repair" not in str(err.value)
    with pytest.raises(MeshError, match=r"\(after the repair: 42 -> 42 vertices, 79 -> 79 "
                                        r"faces: nothing to repair\)$"):
        load_mesh(path, repair=True)


def test_largest_of_one_component_is_the_mesh_itself_and_says_nothing(tmp_path, ico1, caplog):
    save_mesh(ico1, tmp_path / "one.ply")
    with caplog.at_level(logging.WARNING, logger="covder.core.io"):
        m = load_mesh(tmp_path / "one.ply", components="largest")
    assert caplog.records == []
    assert (m.n_vertices, m.n_faces) == (42, 80)


# --------------------------------------------------------------------------- exploratory sample
# (seed 102, not scored)
def test_components_with_boundaries_have_their_genus():
    for mesh, loops in ((shapes.disk(2), 1), (shapes.annulus(8), 2)):
        (c,) = mesh.components
        assert (c.genus, c.boundary_loops, c.euler_characteristic) == (0, loops, 2 - loops)


def test_save_npz_compresses_by_default(tmp_path):
    import zipfile

    from covder.core.io import load_npz, save_npz

    save_npz(tmp_path / "z.npz", x=np.zeros(1000))
    save_npz(tmp_path / "raw.npz", compress=False, x=np.zeros(1000))
    with zipfile.ZipFile(tmp_path / "z.npz") as z:
        assert {i.compress_type for i in z.infolist()} == {zipfile.ZIP_DEFLATED}
    with zipfile.ZipFile(tmp_path / "raw.npz") as z:
        assert {i.compress_type for i in z.infolist()} == {zipfile.ZIP_STORED}
    np.testing.assert_array_equal(load_npz(tmp_path / "z.npz")["x"], np.zeros(1000))


def test_the_duplicate_face_message_shows_the_repeated_face(icosphere):
    s = icosphere(1)
    f = np.vstack([s.faces, s.faces[[7, 3]]])
    with pytest.raises(MeshError, match=re.escape(f"face 80 has the vertices of face 7 "
                                                  f"({s.faces[7].tolist()})")):
        Mesh(s.vertices, f)


# --------------------------------------------------------------------------- seed-2 survivors
def test_mesh_takes_its_arrays_by_keyword_and_its_options_only_by_keyword():
    v, f = _tetrahedron()
    assert Mesh(vertices=v, faces=f).n_faces == 4
    with pytest.raises(TypeError):
        Mesh(v, f, False)


def test_an_object_numpy_cannot_convert_is_a_mesh_error():
    class Unconvertible:
        def __array__(self, dtype=None, copy=None):
            raise TypeError("not an array")

    v, f = _tetrahedron()
    with pytest.raises(MeshError, match="vertices and faces must be arrays .*not an array"):
        Mesh(Unconvertible(), f)


def test_save_mesh_makes_the_folders_it_writes_into(tmp_path, ico1):
    path = tmp_path / "a" / "b" / "mesh.ply"
    save_mesh(ico1, path)
    assert load_mesh(path).n_faces == 80


def test_largest_component_is_logged_with_its_share(tmp_path, caplog):
    save_mesh(shapes.sphere_with_speck(1), tmp_path / "speck.ply")
    with caplog.at_level(logging.WARNING, logger="covder.core.io"):
        m = load_mesh(tmp_path / "speck.ply", components="largest")
    assert m.n_faces == 80
    assert "kept the largest of 2 components (80 of 100 faces)" in caplog.text
