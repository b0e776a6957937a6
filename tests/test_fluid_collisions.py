"""Figure 16's colliding pairs measured (covder.experiments.fluids.colliding_pairs_measures)
on synthetic core paths with a known answer."""

from __future__ import annotations

import numpy as np
import pytest

from covder.experiments.fluids import colliding_pairs_measures


def _paths(turn_degrees: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Two pairs of half width 0.3 meeting head-on at t = 1 (speed 1), then each vortex
    pairs with the other pair's opposite sign: the upper pair leaves at ``turn_degrees``
    from pair A's direction, the lower pair opposite (90: along ±e2)."""
    t = np.linspace(0.0, 2.0, 81)
    a = np.radians(turn_degrees)
    s = np.clip(t - 1.0, 0.0, None)  # time since the collision
    x = -1.0 + np.minimum(t, 1.0) - 0.3  # pair A's vortices reach u = -0.3 at t = 1
    # the upper pair (0, 3) leaves along (cos a, sin a), the lower (1, 2) opposite
    c, d = s * np.cos(a), s * np.sin(a)
    u = np.stack([x + c, x - c, -x - c, -x + c], 1)
    v = np.stack([0.3 + d, -0.3 - d, -0.3 - d, 0.3 + d], 1)
    return t, u, v


def test_a_head_on_collision_turns_the_pairs_by_ninety_degrees():
    t, u, v = _paths(90.0)
    cols, m = colliding_pairs_measures(t, u, v)
    assert m["partners_end"] == "0-3 1-2"
    assert m["t_collision"] == pytest.approx(1.0, abs=0.03)
    assert m["direction_a_before"] == pytest.approx(0.0, abs=1e-9)
    assert m["direction_b_before"] == pytest.approx(180.0, abs=1e-9)
    assert m["direction_upper_after"] == pytest.approx(90.0, abs=1e-6)
    assert m["direction_lower_after"] == pytest.approx(-90.0, abs=1e-6)
    for j in range(4):
        assert m[f"turn_{j}"] == pytest.approx(90.0, abs=1e-6)
    assert m["axis_angle"] == pytest.approx(90.0, abs=1e-6)
    assert m["speed_before"] == pytest.approx(1.0) and m["speed_after"] == pytest.approx(1.0)
    np.testing.assert_allclose(cols["u_gap"][0], 2.6)


def test_pairs_that_pass_straight_on_are_not_reported_as_turned():
    t, u, v = _paths(30.0)
    _, m = colliding_pairs_measures(t, u, v)
    turns = [m[f"turn_{j}"] for j in range(4)]
    np.testing.assert_allclose(turns, [30.0, 150.0, 30.0, 150.0], atol=1e-6)


def test_no_collision_leaves_the_directions_undefined():
    t = np.linspace(0.0, 1.0, 21)
    u = np.stack([-1 - t, -1 - t, 1 + t, 1 + t], 1)  # the pairs move apart
    v = np.tile([0.3, -0.3, -0.3, 0.3], (t.size, 1))
    _, m = colliding_pairs_measures(t, u, v)
    assert np.isnan(m["t_collision"]) and np.isnan(m["turn_0"])
    assert m["partners_end"] == "0-1 2-3"
