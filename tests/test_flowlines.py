"""The flow-line tracer of piecewise-constant face fields.

Hand-computed lines on two triangles and a flat grid, and properties on the unit
icosphere with the rotation field U = (0, z, -y), whose flow lines are the circles
x = const. Tolerances sit above the measured values quoted beside them.
"""

from __future__ import annotations

import time
from collections import Counter

import numpy as np
import pytest

import covder
from covder.core import flowlines as fl
from covder.shapes import analytic as an


def _grid(n: int = 4) -> covder.Mesh:
    """Flat open n x n grid of unit squares in z = 0, each split along its (1, -1)
    diagonal, so lines along (1, 1) cross squares and pass through vertices."""
    i, j = np.meshgrid(np.arange(n + 1), np.arange(n + 1), indexing="ij")
    v = np.stack([i.ravel(), j.ravel(), np.zeros(i.size)], axis=1).astype(float)
    idx = np.arange((n + 1) ** 2).reshape(n + 1, n + 1)
    a, b, c, d = idx[:-1, :-1], idx[1:, :-1], idx[:-1, 1:], idx[1:, 1:]
    faces = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3),
                            np.stack([b, d, c], -1).reshape(-1, 3)])
    return covder.Mesh(v, faces, closed=False)


# --------------------------------------------------------------------------- by hand
def test_line_across_two_triangles(two_triangles):
    # face 0 = (0,0,0), (1,0,0), (0,1,0); face 1 = (1,0,0), (0,0,0), (0.3,-2,0).
    # X = (0, -1, 0) from the barycenter (1/3, 1/3): crosses y = 0 at x = 1/3 after
    # time 1/3, then meets the boundary edge (1,0)-(0.3,-2) at y = -2 (1 - 1/3) / 0.7.
    mesh = two_triangles()
    X = np.array([[0.0, -1.0, 0.0], [0.0, -1.0, 0.0]])
    res = fl.trace(mesh, X, [0])
    y_exit = -2 * (2 / 3) / 0.7
    np.testing.assert_allclose(res.lines[0], [[1 / 3, 1 / 3, 0], [1 / 3, 0, 0],
                                              [1 / 3, y_exit, 0]], atol=1e-15)
    np.testing.assert_array_equal(res.faces[0], [0, 1])
    np.testing.assert_allclose(res.times[0], [0, 1 / 3, 1 / 3 - y_exit], atol=1e-15)
    np.testing.assert_allclose(res.lengths[0], res.times[0])  # |X| = 1
    assert res.stops == ["boundary"]
    # twice as fast: same points, half the times
    res2 = fl.trace(mesh, 2 * X, [0])
    np.testing.assert_allclose(res2.lines[0], res.lines[0], atol=1e-15)
    np.testing.assert_allclose(res2.times[0], res.times[0] / 2, atol=1e-15)


def test_sink_singular_and_limits(two_triangles):
    mesh = two_triangles()
    # the faces push against their shared edge: a sink on it
    sink = fl.trace(mesh, np.array([[0.0, -1.0, 0.0], [0.0, 1.0, 0.0]]), [0])
    assert sink.stops == ["sink"]
    np.testing.assert_allclose(sink.lines[0][-1], [1 / 3, 0, 0], atol=1e-15)
    # a zero vector is singular: the line stops at its seed
    zero = fl.trace(mesh, np.array([[0.0, 0.0, 0.0], [0.0, 1.0, 0.0]]), [0, 1])
    assert zero.stops[0] == "singular" and len(zero.lines[0]) == 1
    assert zero.stops[1] == "sink"  # face 1 flows up into face 0, which has no field
    X = np.array([[0.0, -1.0, 0.0], [0.0, -1.0, 0.0]])
    short = fl.trace(mesh, X, [0], max_length=0.5)
    assert short.stops == ["length"] and short.lengths[0][-1] == pytest.approx(0.5)
    np.testing.assert_allclose(short.lines[0][-1], [1 / 3, 1 / 3 - 0.5, 0], atol=1e-15)
    timed = fl.trace(mesh, 4 * X, [0], max_time=0.25)
    assert timed.stops == ["time"] and timed.lengths[0][-1] == pytest.approx(1.0)
    steps = fl.trace(mesh, X, [0], step_length=0.1)
    assert np.all(np.diff(steps.lengths[0]) <= 0.1 + 1e-15)
    np.testing.assert_allclose(steps.lines[0][-1], [1 / 3, -2 * (2 / 3) / 0.7, 0], atol=1e-12)
    capped = fl.trace(mesh, X, [0], step_length=0.1, max_steps=3)
    assert capped.stops == ["steps"] and len(capped.lines[0]) == 4
    back = fl.trace(mesh, X, [1], direction=-1)
    assert back.times[0][-1] < 0 and back.stops == ["boundary"]
    # from face 1's barycenter (1.3/3, -2/3) up through face 0 to its edge x + y = 1
    np.testing.assert_allclose(back.lines[0][-1], [1.3 / 3, 1 - 1.3 / 3, 0], atol=1e-15)


def test_line_through_vertices_of_a_grid():
    mesh = _grid(4)
    X = np.tile([1.0, 1.0, 0.0], (mesh.n_faces, 1))
    f0 = int(np.argmin(np.linalg.norm(mesh.barycenters - [1 / 3, 1 / 3, 0], axis=1)))
    res = fl.trace(mesh, X, (np.array([f0]), np.array([[0.25, 0.25, 0.0]])))
    p = res.lines[0]
    assert res.stops == ["boundary"]
    np.testing.assert_allclose(p[:, 0], p[:, 1], atol=1e-14)  # stays on the diagonal
    assert p[-1, 0] == pytest.approx(4.0)  # ... through the vertices (1,1), (2,2), (3,3)
    for k in (1.0, 2.0, 3.0):
        assert np.min(np.linalg.norm(p[:, :2] - k, axis=1)) < 1e-14


def test_seed_validation(two_triangles):
    mesh = two_triangles()
    X = np.array([[0.0, -1.0, 0.0], [0.0, -1.0, 0.0]])
    with pytest.raises(ValueError, match="out of range"):
        fl.trace(mesh, X, [2])
    with pytest.raises(ValueError, match="not on its face"):
        fl.trace(mesh, X, (np.array([0]), np.array([[2.0, 2.0, 0.0]])))
    with pytest.raises(ValueError, match="integers"):
        fl.trace(mesh, X, np.array([0.5]))
    with pytest.raises(ValueError, match="direction"):
        fl.trace(mesh, X, [0], direction=2)
    with pytest.raises(ValueError, match="not tangent"):
        fl.trace(mesh, X + [0, 0, 1], [0])


def test_seed_faces_are_area_weighted(two_triangles):
    mesh = two_triangles()  # areas 1/2 and 1
    f = fl.seed_faces(mesh, 6000, 1)
    assert abs(np.mean(f == 0) - 1 / 3) < 0.02  # binomial sd 0.006
    faces, pts = fl.seed_points(mesh, 200, 2)
    lam = fl.barycentric_coordinates(mesh, faces, pts)
    assert lam.min() >= -1e-12 and np.allclose(lam.sum(axis=1), 1)


def test_sample_along_a_line(two_triangles):
    mesh = two_triangles()
    X = np.array([[0.0, -1.0, 0.0], [0.0, -1.0, 0.0]])
    res = fl.trace(mesh, X, [0])
    faces, pts = res.sample(0, [0.0, 0.2, 1 / 3, 1.0])
    np.testing.assert_array_equal(faces[[0, 1, 3]], [0, 0, 1])
    assert faces[2] in (0, 1)  # the crossing point lies on the edge of both
    np.testing.assert_allclose(pts[:, 1], [1 / 3, 1 / 3 - 0.2, 0.0, 1 / 3 - 1.0], atol=1e-15)
    with pytest.raises(ValueError, match="outside"):
        res.sample(0, [10.0])


# --------------------------------------------------------------------------- sphere
@pytest.fixture(scope="module")
def sphere_lines(icosphere):
    mesh = icosphere(4)
    U = an.sample_face_field(mesh, an.UNIT_SPHERE, an.rotation_field((1.0, 0.0, 0.0)))
    seeds = fl.seed_faces(mesh, 200, 3)
    return mesh, U, fl.trace(mesh, U, seeds, max_steps=3000, stop_on_return=True)


def test_rotation_flow_lines_follow_latitudes_and_close(sphere_lines):
    mesh, U, res = sphere_lines
    stops = Counter(res.stops)
    # measured 196 closed; the 4 others start on faces cut in half by the great circle
    # x = 0, run along its edges (the mesh is symmetric about it) and end in a sink at
    # an icosahedron vertex, where the faces on both sides push into the circle
    assert stops["closed"] >= 190 and set(stops) <= {"closed", "sink"}
    for line, stop in zip(res.lines, res.stops, strict=True):
        if stop != "closed":
            assert np.abs(line[:, 0]).max() <= 1e-12
            continue
        assert np.ptp(line[:, 0]) <= 2e-3  # |x| nearly constant: measured max 1.0e-3
        # one turn about x: the line ends within one face of its seed
        assert np.linalg.norm(line[-1] - line[0]) <= mesh.mean_edge_length  # measured 0.62 h
        ang = np.unwrap(np.arctan2(line[:, 2], line[:, 1]))
        # ... having turned once about x: the missing arc is shorter than an edge too
        r = np.sqrt(1 - line[0, 0] ** 2)
        assert abs(abs(ang[-1] - ang[0]) - 2 * np.pi) * r <= mesh.mean_edge_length


def test_flow_lines_stay_on_the_surface_and_cross_on_edges(sphere_lines):
    mesh, _, res = sphere_lines
    worst_plane, worst_bary = 0.0, 0.0
    for line, faces, stop in zip(res.lines, res.faces, res.stops, strict=True):
        n, c = mesh.face_normals[faces], mesh.barycenters[faces]
        for pts in (line[:-1], line[1:]):  # both ends of every segment on its face
            worst_plane = max(worst_plane, np.abs(np.einsum("ij,ij->i", pts - c, n)).max())
            lam = fl.barycentric_coordinates(mesh, faces, pts)
            assert lam.min() >= -1e-12
        # every segment end but a limit stop's last lies on an edge: a coordinate is 0
        ends = line[1:] if stop == "closed" else line[1:-1]
        lam = fl.barycentric_coordinates(mesh, faces[: len(ends)], ends)
        worst_bary = max(worst_bary, np.abs(lam.min(axis=1)).max())
        # consecutive faces share the crossing edge
        shared = [len(set(mesh.faces[a]) & set(mesh.faces[b])) for a, b in
                  zip(faces[:-1], faces[1:], strict=True)]
        assert min(shared, default=2) >= 1
    assert worst_plane <= 1e-12  # measured 3.9e-16
    assert worst_bary <= 1e-12  # measured 8.1e-15


def test_trace_both_ways_joins_halves(sphere_lines):
    mesh, U, _ = sphere_lines
    pts, faces = fl.trace_both_ways(mesh, U, [0, 5, 9], None, 20)
    assert pts.shape == (faces.size, 3)
    sep = np.isnan(pts[:, 0])
    assert sep.sum() == 2 and np.all(faces[sep] == -1) and np.all(faces[~sep] >= 0)


@pytest.mark.slow
def test_tracer_speed_at_level5():
    mesh = covder.shapes.icosphere(5)
    U = an.sample_face_field(mesh, an.UNIT_SPHERE, an.rotation_field((1.0, 0.0, 0.0)))
    seeds = fl.seed_faces(mesh, 300, 1)
    t = time.perf_counter()
    fl.trace(mesh, U, seeds, max_steps=200)
    assert time.perf_counter() - t < 2.0  # measured 0.08-0.2 s for 300 lines x 200 steps


# --------------------------------------------------------------------------- mutation survivors
# direct checks of what only other modules' tests (or no test) caught (issue 23)
def test_sample_a_backward_line_and_a_one_point_line():
    mesh = _grid(4)
    X = np.tile([1.0, 0.3, 0.0], (mesh.n_faces, 1))
    back = fl.trace(mesh, X, (np.array([10]), np.array([[2.2, 2.3, 0.0]])), direction=-1)
    tt = back.times[0]
    assert tt[-1] < tt[0] == 0.0
    f, p = back.sample(0, [0.0, tt[-1] / 2, tt[-1]])
    np.testing.assert_allclose(p[0], back.lines[0][0], atol=1e-14)
    np.testing.assert_allclose(p[2], back.lines[0][-1], atol=1e-14)
    np.testing.assert_allclose(p[1], [2.2, 2.3, 0] + tt[-1] / 2 * np.array([1.0, 0.3, 0]),
                               atol=1e-12)
    with pytest.raises(ValueError, match=rf"\[0, {tt[-1]:.4g}\]"):
        back.sample(0, [tt[-1] - 1.0])
    one = fl.FlowLines([np.array([[0.5, 0.5, 0.0]])], [np.zeros(0, np.int64)],
                       [np.zeros(1)], [np.zeros(1)], ["steps"], np.array([3]))
    f, p = one.sample(0, [0.0, 0.0])
    np.testing.assert_array_equal(f, [-1, -1])
    np.testing.assert_array_equal(p, [[0.5, 0.5, 0.0]] * 2)


def test_argument_checks_and_their_boundaries():
    mesh = _grid(2)
    X = np.tile([1.0, 0.0, 0.0], (mesh.n_faces, 1))
    pts, fcs = fl.join_polylines([])
    assert pts.shape == (0, 3) and fcs.shape == (0,)
    assert fl.seed_faces(mesh, 0).shape == (0,)
    with pytest.raises(ValueError, match="non-negative"):
        fl.seed_faces(mesh, -1)
    with pytest.raises(ValueError, match=rf"out of range 0\.\.{mesh.n_faces - 1}"):
        fl.trace(mesh, X, [-1])
    zero = fl.trace(mesh, X, [0], max_steps=0)  # allowed: the seeds alone
    assert zero.stops == ["steps"] and len(zero.lines[0]) == 1
    with pytest.raises(ValueError, match="must be positive"):
        fl.trace(mesh, X, [0], max_length=0.0)
    # seed points a round-off outside their face: barycentric coordinates clipped and
    # renormalised to sum to one
    p = mesh.vertices[mesh.faces[0]]
    point = (p[0] + p[1]) / 2 + 4e-7 * (p[1] - p[2])
    f, lam = fl._parse_seeds(mesh, (np.array([0]), point[None]))
    assert lam.min() >= 0 and abs(lam.sum() - 1) < 1e-15


@pytest.mark.parametrize("limit, value, reason", [("max_length", 0.3, "length"),
                                                  ("max_time", 0.3, "time"),
                                                  ("max_steps", 2, "steps")])
def test_a_line_stopped_by_a_limit_says_which(limit, value, reason):
    mesh = _grid(4)
    X = np.tile([0.5, 0.2, 0.0], (mesh.n_faces, 1))  # |X| < 1: time and length differ
    res = fl.trace(mesh, X, [0, 5, 9], **{limit: value})
    assert res.stops == [reason] * 3


def test_a_line_through_vertices_stays_on_its_straight_path():
    # y = x from (0.25, 0.25) passes through the grid vertices (1, 1), (2, 2), (3, 3)
    mesh = _grid(4)
    X = np.tile([1.0, 1.0, 0.0], (mesh.n_faces, 1))
    res = fl.trace(mesh, X, (np.array([0]), np.array([[0.25, 0.25, 0.0]])))
    p = res.lines[0]
    np.testing.assert_allclose(p[:, 0], p[:, 1], atol=1e-12)
    np.testing.assert_allclose(p[-1], [4.0, 4.0, 0.0], atol=1e-12)
    assert res.stops == ["boundary"]


def test_both_ways_puts_every_point_in_its_face():
    mesh = _grid(4)
    X = np.tile([1.0, 0.3, 0.0], (mesh.n_faces, 1))
    pts, fcs = fl.trace_both_ways(mesh, X, (np.array([10]), np.array([[2.2, 2.3, 0.0]])))
    ok = fcs >= 0
    lam = fl.barycentric_coordinates(mesh, fcs[ok], pts[ok])
    assert lam.min() > -1e-12
    assert np.all(np.diff(pts[ok, 0]) > 0)  # one line, from its backward end forwards


def test_seed_shapes_and_limits_are_checked_with_their_values():
    mesh = _grid(2)
    X = np.tile([1.0, 0.0, 0.0], (mesh.n_faces, 1))
    with pytest.raises(ValueError, match=r"shapes \(s,\) and \(s, 3\); got \(2,\) and \(1, 3\)"):
        fl.trace(mesh, X, (np.array([0, 1]), np.array([[0.2, 0.1, 0.0]])))
    with pytest.raises(ValueError, match=r"got an array of shape \(1, 2\)"):
        fl.trace(mesh, X, np.array([[0, 1]]))
    with pytest.raises(ValueError, match="step_length must be positive or None; got 0.0"):
        fl.trace(mesh, X, [0], step_length=0.0)
    with pytest.raises(ValueError, match="max_steps must be non-negative; got -1"):
        fl.trace(mesh, X, [0], max_steps=-1)
    with pytest.raises(ValueError, match="must be positive; got inf, -1.0"):
        fl.trace(mesh, X, [0], max_time=-1.0)
    # a seed on a singular face: one point, its face from seed_faces
    zero = fl.trace(mesh, np.zeros_like(X), [3])
    assert zero.stops == ["singular"]
    np.testing.assert_array_equal(zero.point_faces(0), [3])
    assert zero.joined()[0].shape == (0, 3)  # shorter than two points: left out
    assert zero.joined(min_points=1)[0].shape == (1, 3)


def test_joined_and_both_ways_drop_lines_of_one_point_only():
    mesh = _grid(2)
    X = np.tile([1.0, 0.0, 0.0], (mesh.n_faces, 1))
    X[3] = 0.0
    one = fl.trace(mesh, X, [0, 3], max_steps=1)  # two points, and a singular seed
    assert [len(p) for p in one.lines] == [2, 1]
    pts, fcs = one.joined()
    np.testing.assert_array_equal(pts, one.lines[0])
    np.testing.assert_array_equal(fcs, [0, 0])
    pts, fcs = fl.trace_both_ways(mesh, X, [3])
    assert pts.shape == (0, 3) and fcs.shape == (0,)


def test_a_time_a_round_off_before_the_start_samples_the_seed_itself(two_triangles):
    mesh = two_triangles()
    X = np.array([[0.0, -1.0, 0.0], [0.0, -1.0, 0.0]])
    res = fl.trace(mesh, X, [0])
    f, p = res.sample(0, [-1e-13, res.times[0][-1] + 1e-13])
    np.testing.assert_array_equal(p, res.lines[0][[0, -1]])


def test_a_line_through_a_vertex_into_a_zero_face_is_singular():
    # y = x reaches the vertex (1, 1); the only face of its fan the flow enters is
    # the lower face of the square [1, 2]^2, given a zero vector: the line stops there
    mesh = _grid(4)
    X = np.tile([1.0, 1.0, 0.0], (mesh.n_faces, 1))
    enter = int(np.argmin(np.linalg.norm(mesh.barycenters - [4 / 3, 4 / 3, 0], axis=1)))
    X[enter] = 0.0
    res = fl.trace(mesh, X, (np.array([0]), np.array([[0.25, 0.25, 0.0]])))
    assert res.stops == ["singular"]
    np.testing.assert_allclose(res.lines[0][-1], [1.0, 1.0, 0.0], atol=1e-12)


def test_a_line_around_a_valence_3_vertex_closes_after_three_faces():
    # a triangle fanned around its centre, with the rotation about the centre: the line
    # from face 0 runs through faces 1 and 2 and re-enters face 0 (stop_on_return)
    r = 10.0
    ang = 2 * np.pi * np.arange(3) / 3
    v = np.vstack([np.stack([r * np.cos(ang), r * np.sin(ang), np.zeros(3)], 1), [0, 0, 0]])
    mesh = covder.Mesh(v, [[0, 1, 3], [1, 2, 3], [2, 0, 3]], closed=False)
    X = np.cross([0.0, 0.0, 1.0], mesh.barycenters)
    res = fl.trace(mesh, X, [0], stop_on_return=True)
    assert res.stops == ["closed"]
    np.testing.assert_array_equal(res.faces[0], [0, 1, 2])
    assert fl.trace(mesh, X, [0], max_steps=7).faces[0].tolist() == [0, 1, 2, 0, 1, 2, 0]


def test_seeds_on_a_curved_mesh_are_on_their_faces_and_bad_ones_are_listed(icosphere):
    mesh = icosphere(1)
    X = np.cross(mesh.face_normals, [0.0, 0.0, 1.0])
    faces, pts = fl.seed_points(mesh, 5, rng=1)
    res = fl.trace(mesh, X, (faces, pts), max_steps=2)
    np.testing.assert_allclose(np.stack([p[0] for p in res.lines]), pts, atol=1e-15)
    with pytest.raises(ValueError, match="not on its face"):
        fl.trace(mesh, X, (faces, pts + 1e-3 * mesh.face_normals[faces]))
    with pytest.raises(ValueError, match=r"seeds \[0, 1, 2, 3, 4\]$"):
        fl.trace(mesh, X, [80, 81, 82, 83, 84, 85])
    for d in (0, 0.0, 2.0):
        with pytest.raises(ValueError, match="direction must be"):
            fl.trace(mesh, X, [0], direction=d)


def test_a_face_with_speed_at_min_norm_is_singular(two_triangles):
    # |X| <= min_norm is singular (module docstring): the line stops entering face 1
    mesh = two_triangles()
    X = np.array([[0.0, -1.0, 0.0], [0.0, -0.5, 0.0]])
    res = fl.trace(mesh, X, [0], min_norm=0.5)
    assert res.stops == ["singular"] and res.faces[0].tolist() == [0]
    assert fl.trace(mesh, X, [0], min_norm=0.4999).stops == ["boundary"]


# --------------------------------------------------------------------------- seed-1 survivors
def _fan3():
    r = 10.0
    ang = 2 * np.pi * np.arange(3) / 3
    v = np.vstack([np.stack([r * np.cos(ang), r * np.sin(ang), np.zeros(3)], 1), [0, 0, 0]])
    mesh = covder.Mesh(v, [[0, 1, 3], [1, 2, 3], [2, 0, 3]], closed=False)
    return mesh, np.cross([0.0, 0.0, 1.0], mesh.barycenters)


def test_flow_lines_made_empty_have_no_seeds():
    empty = fl.FlowLines([], [], [], [])
    assert (len(empty), empty.stops, empty.seed_faces.shape) == (0, [], (0,))
    assert empty.joined()[0].shape == (0, 3)


def test_both_ways_runs_200_steps_each_way_by_default():
    mesh, X = _fan3()  # a line circling the centre never stops
    pts, fcs = fl.trace_both_ways(mesh, X, [0])
    assert pts.shape == (401, 3)


def test_sample_within_the_round_off_slack_of_both_ends():
    mesh = _grid(4)
    X = np.tile([1.0, 0.3, 0.0], (mesh.n_faces, 1))
    for d in (1, -1):
        res = fl.trace(mesh, X, (np.array([10]), np.array([[2.2, 2.3, 0.0]])), direction=d)
        tt = res.times[0]
        slack = 0.9e-12 * d  # accepted: within 1e-12 of the traced range
        f, p = res.sample(0, [tt[0] - slack, tt[-1] + slack])
        np.testing.assert_array_equal(p, res.lines[0][[0, -1]])
        with pytest.raises(ValueError, match="outside"):
            res.sample(0, [tt[-1] + 3 * slack])


def test_sample_a_line_of_one_segment():
    mesh = _grid(2)
    X = np.tile([1.0, 0.0, 0.0], (mesh.n_faces, 1))
    res = fl.trace(mesh, X, [0], max_steps=1)
    assert len(res.lines[0]) == 2
    f, p = res.sample(0, [res.times[0][-1] / 2, res.times[0][-1]])
    np.testing.assert_array_equal(f, [0, 0])
    np.testing.assert_allclose(p, [res.lines[0].mean(axis=0), res.lines[0][-1]], atol=1e-15)


def test_a_vertex_passage_into_face_0():
    # the grid's faces renumbered so that the face y = x enters at the vertex (1, 1)
    # (the lower face of the square [1, 2]^2) is face 0
    grid = _grid(4)
    into = int(np.argmin(np.linalg.norm(grid.barycenters - [4 / 3, 4 / 3, 0], axis=1)))
    perm = np.arange(grid.n_faces)
    perm[[0, into]] = perm[[into, 0]]
    mesh = covder.Mesh(grid.vertices, grid.faces[perm], closed=False)
    X = np.tile([1.0, 1.0, 0.0], (mesh.n_faces, 1))
    seed = int(np.flatnonzero(perm == 0)[0])
    res = fl.trace(mesh, X, (np.array([seed]), np.array([[0.25, 0.25, 0.0]])))
    assert res.stops == ["boundary"] and 0 in res.faces[0]
    np.testing.assert_allclose(res.lines[0][-1], [4.0, 4.0, 0.0], atol=1e-12)


def test_a_weak_field_flowing_into_a_vertex_stops_there_as_a_sink():
    # y = x reaches the vertex (1, 1), where every face's vector points back at it:
    # no face of the fan is entered, whatever the field's size (the entering test is
    # relative to it)
    mesh = _grid(4)
    b = mesh.barycenters
    for scale in (1.0, 1e-6):
        X = np.where(((b[:, 0] < 1) & (b[:, 1] < 1))[:, None], 1.0, -1.0) * [1.0, 1.0, 0.0]
        res = fl.trace(mesh, scale * X, (np.array([0]), np.array([[0.25, 0.25, 0.0]])))
        assert res.stops == ["sink"]
        np.testing.assert_allclose(res.lines[0], [[0.25, 0.25, 0], [0.5, 0.5, 0], [1, 1, 0]],
                                   atol=1e-14)


# --------------------------------------------------------------------------- exploratory sample
# (seed 102, not scored) and the zero-hop counter left open since seed 0
def test_a_line_caught_between_two_faces_at_a_vertex_stops_after_12_zero_hops():
    # at the vertex (1, 1) the two faces on the edge to (2, 1) both carry the flow
    # along that edge, each tipped a round-off into the other: the line hops between
    # them through the vertex without moving, and stops as "vertex" after
    # _MAX_ZERO_HOPS + 1 zero-length hops
    mesh = _grid(4)
    b = mesh.barycenters
    X = np.tile([1.0, 1.0, 0.0], (mesh.n_faces, 1))
    above = int(np.argmin(np.linalg.norm(b - [4 / 3, 4 / 3, 0], axis=1)))
    below = int(np.argmin(np.linalg.norm(b - [5 / 3, 2 / 3, 0], axis=1)))
    X[above], X[below] = [1.0, -1e-12, 0.0], [1.0, 1e-12, 0.0]
    res = fl.trace(mesh, X, (np.array([0]), np.array([[0.25, 0.25, 0.0]])))
    assert res.stops == ["vertex"]
    hops = fl._MAX_ZERO_HOPS + 1
    assert res.lines[0].shape == (3 + hops, 3)
    np.testing.assert_allclose(res.lines[0][2:], [[1.0, 1.0, 0.0]] * (1 + hops), atol=1e-14)
    np.testing.assert_array_equal(res.faces[0][2:], [above, below] * (hops // 2) + [above])


def test_a_tuple_of_face_indices_is_seeds_not_a_face_point_pair():
    mesh = _grid(2)
    X = np.tile([1.0, 0.0, 0.0], (mesh.n_faces, 1))
    res = fl.trace(mesh, X, (0, 5))
    np.testing.assert_array_equal(res.seed_faces, [0, 5])
    assert res.stops == ["boundary", "boundary"]


def test_the_plane_tolerance_of_seed_points_is_relative_to_the_mesh_size(icosphere):
    s = icosphere(1)
    for scale, ok, bad in ((1e3, 1e-5, 1e-2), (1e-3, 1e-12, 1e-8)):
        mesh = covder.Mesh(scale * s.vertices, s.faces)
        X = np.cross(mesh.face_normals, [0.0, 0.0, 1.0])
        f = np.array([3])
        p = mesh.barycenters[f]
        fl.trace(mesh, X, (f, p + ok * mesh.face_normals[f]), max_steps=1)
        with pytest.raises(ValueError, match="not on its face"):
            fl.trace(mesh, X, (f, p + bad * mesh.face_normals[f]), max_steps=1)


def test_an_off_face_seed_is_named_with_its_coordinates(two_triangles):
    mesh = two_triangles()
    X = np.array([[0.0, -1.0, 0.0], [0.0, -1.0, 0.0]])
    pts = np.array([[0.2, 0.2, 0.0], [0.123456789, 0.2, 0.001234567], [2.0, 2.0, 0.0]])
    with pytest.raises(ValueError) as err:
        fl.trace(mesh, X, (np.array([0, 0, 0]), pts))
    lam = np.round(fl.barycentric_coordinates(mesh, np.array([0]), pts[1:2])[0], 6)
    assert str(err.value) == (f"seed point 1 is not on its face 0 (barycentric "
                              f"{lam.tolist()}, distance to the plane 0.0012)")


def test_a_vertex_passage_through_the_last_vertex():
    # the grid's vertices renumbered so that (1, 1), which y = x passes, is the last
    grid = _grid(4)
    mid = int(np.flatnonzero(np.all(grid.vertices == [1.0, 1.0, 0.0], axis=1))[0])
    last = grid.n_vertices - 1
    perm = np.arange(grid.n_vertices)
    perm[[mid, last]] = perm[[last, mid]]
    mesh = covder.Mesh(grid.vertices[perm], np.argsort(perm)[grid.faces], closed=False)
    X = np.tile([1.0, 1.0, 0.0], (mesh.n_faces, 1))
    res = fl.trace(mesh, X, (np.array([0]), np.array([[0.25, 0.25, 0.0]])))
    assert res.stops == ["boundary"]
    np.testing.assert_allclose(res.lines[0][-1], [4.0, 4.0, 0.0], atol=1e-12)


def test_step_length_caps_the_length_not_the_time():
    mesh = _grid(2)
    X = np.tile([2.0, 0.0, 0.0], (mesh.n_faces, 1))  # speed 2
    res = fl.trace(mesh, X, (np.array([0]), np.array([[0.1, 0.2, 0.0]])), step_length=0.3)
    seg = np.diff(res.lengths[0])
    assert seg.max() <= 0.3 + 1e-12 and seg.max() > 0.29
    np.testing.assert_allclose(res.lengths[0], 2 * res.times[0], atol=1e-14)
    np.testing.assert_allclose(res.lines[0][-1], [2.0, 0.2, 0.0], atol=1e-12)


def test_a_line_reaching_both_limits_at_once_says_length():
    # the first limit of STOP_REASONS wins a tie (|X| = 1: length and time are equal)
    mesh = _grid(4)
    X = np.tile([1.0, 0.0, 0.0], (mesh.n_faces, 1))
    res = fl.trace(mesh, X, [0, 5], max_length=0.3, max_time=0.3)
    assert res.stops == ["length", "length"]


def test_lines_traced_together_are_the_lines_traced_alone():
    # line 0 ends in a sink at the vertex (1, 1) in the same step as line 1 passes the
    # vertex (3, 1): the second passage is still made
    mesh = _grid(4)
    b = mesh.barycenters
    near = (b[:, 0] > 1) & (b[:, 0] < 2) & (b[:, 1] < 2) | (b[:, 1] > 1) & (b[:, 1] < 2) & (
        b[:, 0] < 2)  # the squares [1, 2] x [0, 2] and [0, 2] x [1, 2] but [0, 1]^2
    X = np.where(near[:, None], -1.0, 1.0) * [1.0, 1.0, 0.0]
    seeds = (np.array([0, 0]), np.array([[0.25, 0.25, 0.0], [2.25, 0.25, 0.0]]))
    seeds[0][1] = int(np.argmin(np.linalg.norm(b - [7 / 3, 1 / 3, 0], axis=1)))
    both = fl.trace(mesh, X, seeds)
    assert both.stops[0] == "sink"
    np.testing.assert_allclose(both.lines[0][-1], [1.0, 1.0, 0.0], atol=1e-14)
    alone = fl.trace(mesh, X, (seeds[0][1:], seeds[1][1:]))
    np.testing.assert_array_equal(both.lines[1], alone.lines[0])
    np.testing.assert_array_equal(both.faces[1], alone.faces[0])
    np.testing.assert_allclose(alone.lines[0][2], [3.0, 1.0, 0.0], atol=1e-14)


# --------------------------------------------------------------------------- seed-2 survivors
def test_time_and_length_through_vertices_are_those_of_the_straight_path():
    mesh = _grid(4)
    X = np.tile([2.0, 2.0, 0.0], (mesh.n_faces, 1))  # speed 2 sqrt 2
    res = fl.trace(mesh, X, (np.array([0]), np.array([[0.25, 0.25, 0.0]])))
    dist = np.linalg.norm(res.lines[0] - res.lines[0][0], axis=1)
    np.testing.assert_allclose(res.lengths[0], dist, atol=1e-12)
    np.testing.assert_allclose(res.times[0], dist / np.sqrt(8), atol=1e-12)
    assert res.lengths[0][-1] == pytest.approx(3.75 * np.sqrt(2), rel=1e-13)
