"""The Oloid's point location and development: the invariants of the vectorised code."""

from __future__ import annotations

import numpy as np

from covder.apps.design.fields import constant_norm_fields
from covder.reduced.vector_basis import VectorBasis
from covder.shapes import make
from covder.shapes.oloid import PATCHES, _locate, development, ruling_angles, ruling_points


def _surface_frame(v, u):
    # point, unit normal of patch (+, +) at (v, u): the tangent plane is constant along
    # a ruling, spanned by the ruling and the tangent of C2 (C1's at v = 1)
    s, t = ruling_angles(v)
    p1, p2 = ruling_points(v)
    x = (1 - u)[:, None] * p1 + u[:, None] * p2
    c2 = np.stack([-np.sin(t), np.zeros_like(t), np.cos(t)], axis=1)
    c1 = np.stack([-np.sin(s), np.cos(s), np.zeros_like(s)], axis=1)
    n = np.cross(p2 - p1, np.where((v > 0.5)[:, None], c1, c2))
    n *= np.sign(np.einsum("ij,ij->i", n, x))[:, None]
    return x, n / np.linalg.norm(n, axis=1, keepdims=True)


def test_off_surface_points_are_located_at_their_foot_in_every_patch():
    rng = np.random.default_rng(5)
    # interior rulings and the ill-conditioned corners near the arc ends (rulings fan out)
    v = np.concatenate([rng.uniform(0.02, 0.98, 600), rng.uniform(2e-3, 0.02, 100),
                        1 - rng.uniform(2e-3, 0.02, 100)])
    u = np.concatenate([rng.uniform(0.02, 0.98, 600), rng.uniform(0.01, 0.05, 200)])
    x, n = _surface_frame(v, u)
    # the mesh's vertices and flow lines sit O(h²) inside or outside the surface
    q = x + rng.choice([-1e-3, 1e-3], v.size)[:, None] * n
    for k, (sy, sz) in enumerate(PATCHES):
        patch, vl, ul = _locate(q * np.array([1.0, sy, sz]))
        assert np.all(patch == k)
        assert np.abs(vl - v).max() < 1e-13 and np.abs(ul - u).max() < 1e-13


def test_the_development_keeps_every_strip_edge_length_and_glues_the_patches():
    dev = development(2001)
    p1, p2 = ruling_points(dev.v)
    for k, (sy, sz) in enumerate(PATCHES):
        d1, d2 = dev.ends[k, :, 0], dev.ends[k, :, 1]
        q1, q2 = p1 * np.array([1, sy, 1]), p2 * np.array([1, 1, sz])
        # rulings, both arcs and the strips' diagonals (the needle triangles near the arc
        # ends, where the law of cosines lost 4e-11 here)
        for a, b, x, y in ((d1, d2, q1, q2), (d1[1:], d1[:-1], q1[1:], q1[:-1]),
                           (d2[1:], d2[:-1], q2[1:], q2[:-1]), (d1[1:], d2[:-1], q1[1:], q2[:-1])):
            err = np.linalg.norm(a - b, axis=1) - np.linalg.norm(x - y, axis=1)
            assert np.abs(err).max() < 1e-14
    # consecutive patches share their glued end ruling
    for k, shared in ((1, -1), (2, 0), (3, -1)):
        assert np.abs(dev.ends[k, shared] - dev.ends[k - 1, shared]).max() < 1e-14


def test_constant_norm_iteration_in_face_frames_is_storage_independent():
    # the alternation runs on the fields' face-frame coefficients: the same result (to
    # round-off) whether the basis stores them ambient or in frames
    mesh = make("oloid", 1)
    ambient = VectorBasis(mesh, 8, n_scalar=20)
    frames = VectorBasis(mesh, 8, n_scalar=20, ambient_budget=0)
    assert (ambient.storage, frames.storage) == ("ambient", "frames")
    start = ambient.coefficients(ambient.fields[0] + 0.5 * ambient.fields[3])
    r1, r2 = (constant_norm_fields(b, tol=1e-8, start=start) for b in (ambient, frames))
    assert r1.iterations == r2.iterations > 10
    assert np.abs(r1.field - r2.field).max() < 1e-12
    assert np.abs(r1.objective - r2.objective).max() < 1e-14
    assert np.all(np.diff(r1.objective) <= 1e-15)


def test_points_at_the_arc_ends_do_not_jump_to_another_ruling():
    # within 1e-3 (in u) of the four arc ends the rulings fan out and the Gauss-Newton
    # system is nearly singular: an uncapped step left for a ruling ~1 away
    rng = np.random.default_rng(11)
    v = np.concatenate([rng.uniform(0, 0.03, 2000), 1 - rng.uniform(0, 0.03, 2000)])
    u = np.concatenate([rng.uniform(0, 1e-3, 2000), 1 - rng.uniform(0, 1e-3, 2000)])
    x, _ = _surface_frame(v, u)
    _, vl, ul = _locate(x)
    p1, p2 = ruling_points(vl)
    assert np.linalg.norm((1 - ul)[:, None] * p1 + ul[:, None] * p2 - x, axis=1).max() < 1e-12
