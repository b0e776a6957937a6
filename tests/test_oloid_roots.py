"""The Oloid's ruling angles: the bracketed bisection is the plain bisection to the bit."""

from __future__ import annotations

import numpy as np

from covder.shapes.oloid import _t_of_s, ruling_angles


def _plain_bisection(v):
    # the 60 halvings of [π/3, π] with every midpoint evaluated (the code before the
    # Newton bracket): the reference the faster loop must reproduce exactly
    target = np.pi / 3 + 4 * np.pi / 3 * v
    lo, hi = np.full(v.shape, np.pi / 3), np.full(v.shape, np.pi)
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        below = mid + _t_of_s(mid) < target
        lo, hi = np.where(below, mid, lo), np.where(below, hi, mid)
    s = 0.5 * (lo + hi)
    return s, np.clip(target - s, 0.0, 2 * np.pi / 3)


def test_ruling_angles_bit_identical_to_plain_bisection():
    rng = np.random.default_rng(3)
    # random rulings, both arc ends (t' infinite at v = 0) and a fine sweep
    v = np.concatenate([rng.random(4000), rng.random(200) * 1e-10, 1 - rng.random(200) * 1e-10,
                        np.linspace(0.0, 1.0, 2001), [0.0, 1.0, 5e-324]])
    s, t = ruling_angles(v)
    s0, t0 = _plain_bisection(v)
    assert np.array_equal(s, s0) and np.array_equal(t, t0)
    assert np.abs(s + t - (np.pi / 3 + 4 * np.pi / 3 * v)).max() < 1e-14
    assert ruling_angles(np.zeros((2, 3)))[0].shape == (2, 3)
