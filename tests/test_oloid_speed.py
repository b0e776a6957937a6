"""The Oloid's point location and development: the invariants of the vectorised code."""

from __future__ import annotations

import numpy as np

from covder.shapes.oloid import PATCHES, _locate, ruling_angles, ruling_points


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
