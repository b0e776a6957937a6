"""The fluid diagnostics' ∫|U| of all frames at once equals the frame-by-frame integral."""

from __future__ import annotations

import numpy as np
import pytest

import covder
from covder.apps.fluids import FluidModel
from covder.apps.fluids.integrate import _speed_integrals


@pytest.mark.parametrize("budget", [None, 0.0])  # ambient fields, frame coefficients
def test_speed_integrals_all_frames_equal_one_at_a_time(budget):
    mesh = covder.shapes.icosphere(2)
    basis = covder.VectorBasis(mesh, 12, n_scalar=24, ambient_budget=budget)
    assert basis.storage == ("ambient" if budget is None else "frames")
    model = FluidModel.build(basis)
    A = np.random.default_rng(0).standard_normal((5, basis.size))
    one = [mesh.face_areas @ np.linalg.norm(model.velocity(a), axis=1) for a in A]
    # measured ≤ 4e-16 relative: the same sums in another order
    np.testing.assert_allclose(_speed_integrals(model, A), one, rtol=1e-13)
