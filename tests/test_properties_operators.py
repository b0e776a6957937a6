"""Property-based tests (hypothesis, the bounded "covder" profile of conftest.py) of the
face operators' invariants on random small meshes and fields: D̃_U of a constant is
zero, D̃_U and ∇̃_U V are linear, and ∇̃_U V turns with a rigid motion of the mesh, at
full resolution and in a reduced scalar basis."""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

import covder
from conftest import examples
from covder import shapes
from covder.core.operators import directional_derivative
from covder.reduced.operators import covariant_derivative

_BASE = {level: shapes.icosphere(level) for level in (1, 2)}


@st.composite
def meshes(draw):
    """A closed genus-0 mesh: icosphere 1 or 2 (80 / 320 faces) with its vertices
    scaled radially and jittered (seeded), a valid surface with obtuse faces."""
    s = _BASE[draw(st.sampled_from([1, 2]))]
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    radial = draw(st.floats(0.0, 0.2))
    jitter = draw(st.floats(0.0, 0.03))
    v = s.vertices * (1.0 + radial * rng.uniform(-1, 1, (s.n_vertices, 1)))
    v = v + jitter * rng.normal(size=v.shape)
    return covder.Mesh(v, s.faces)


def _field(mesh, seed):
    rng = np.random.default_rng(seed)
    return mesh.project_to_faces(rng.normal(size=(mesh.n_faces, 3)))


seeds = st.integers(0, 2**32 - 1)
# no subnormals: a coefficient like 2.6e-229 makes a field whose tangency check (relative
# to its own RMS) is all round-off
scalars = st.floats(-3.0, 3.0, allow_nan=False, allow_subnormal=False).map(
    lambda x: 0.0 if abs(x) < 1e-6 else x)


def _random_rotation(seed):
    q, r = np.linalg.qr(np.random.default_rng(seed).normal(size=(3, 3)))
    q = q * np.sign(np.diag(r))
    return q if np.linalg.det(q) > 0 else -q


@examples(15)
@given(meshes(), seeds, st.floats(-5.0, 5.0))
def test_directional_derivative_of_a_constant_is_zero(mesh, seed, c):
    D = directional_derivative(mesh, _field(mesh, seed))
    scale = abs(D).max() * max(abs(c), 1.0)
    assert np.abs(D @ np.full(mesh.n_faces, c)).max() <= 1e-12 * scale


@examples(15)
@given(meshes(), seeds, scalars, scalars)
def test_directional_derivative_is_linear(mesh, seed, a, b):
    rng = np.random.default_rng(seed)
    U1, U2 = _field(mesh, rng.integers(2**32)), _field(mesh, rng.integers(2**32))
    f, g = rng.normal(size=(2, mesh.n_faces))
    D = directional_derivative(mesh, U1)
    ref = np.abs(D @ f).max() + np.abs(D @ g).max()
    np.testing.assert_allclose(D @ (a * f + b * g), a * (D @ f) + b * (D @ g),
                               atol=1e-12 * (abs(a) + abs(b) + 1) * ref)
    # linear in U too: D̃_{aU1 + bU2} = a D̃_{U1} + b D̃_{U2}
    lhs = directional_derivative(mesh, a * U1 + b * U2) @ f
    rhs = a * (D @ f) + b * (directional_derivative(mesh, U2) @ f)
    np.testing.assert_allclose(lhs, rhs, atol=1e-12 * (abs(a) + abs(b) + 1) * (ref + 1))


@examples(15)
@given(meshes(), seeds, scalars, scalars)
def test_covariant_derivative_is_linear(mesh, seed, a, b):
    rng = np.random.default_rng(seed)
    U, U2, V, W = (_field(mesh, s) for s in rng.integers(2**32, size=4))
    cd = covariant_derivative
    tol = 1e-11 * (abs(a) + abs(b) + 1) * (np.abs(cd(mesh, U, V, None)).max() + 1)
    # in V (over the reals) and in U (over the reals; face-function-linear in U holds
    # only at full resolution, tested in test_operators)
    np.testing.assert_allclose(cd(mesh, U, a * V + b * W, None),
                               a * cd(mesh, U, V, None) + b * cd(mesh, U, W, None), atol=tol)
    np.testing.assert_allclose(cd(mesh, a * U + b * U2, V, None),
                               a * cd(mesh, U, V, None) + b * cd(mesh, U2, V, None), atol=tol)


@examples(15)
@given(meshes(), seeds, seeds, st.sampled_from([None, 20]))
def test_covariant_derivative_turns_with_a_rigid_motion(mesh, seed, rot_seed, n_scalar):
    # rotating (and translating) the mesh and both fields turns ∇̃_U V the same way, at
    # full resolution and in a reduced scalar basis (measured: 1e-13 - 2e-12 relative at
    # N_f = 25 ... 400 on the icospheres, notes/numerics)
    R = _random_rotation(rot_seed)
    shift = np.random.default_rng(rot_seed).normal(size=3)
    moved = covder.Mesh(mesh.vertices @ R.T + shift, mesh.faces)
    U, V = _field(mesh, seed), _field(mesh, seed + 1)
    here = covariant_derivative(mesh, U, V, n_scalar)
    there = covariant_derivative(moved, moved.project_to_faces(U @ R.T),
                                 moved.project_to_faces(V @ R.T), n_scalar)
    np.testing.assert_allclose(there, here @ R.T, atol=1e-9 * np.abs(here).max())
