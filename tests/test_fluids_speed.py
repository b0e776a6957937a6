"""The fast paths of the fluid solver against the straightforward computations they
replace: the Taylor action of the step exponential against a Padé expm, the packed skew
generator against the skew part of the full one, and the candidate-pair test of the
vorticity maxima against a ball query of the whole mesh per candidate."""

import numpy as np
import pytest
import scipy.linalg as sla

import covder
from covder.apps.fluids.integrate import _expm_action
from covder.apps.fluids.model import _Reduced
from covder.fluids import vorticity_maxima


@pytest.mark.parametrize("scale", [1e-3, 0.7, 6.0])
@pytest.mark.parametrize("skew", [True, False])
def test_expm_action_is_the_pade_exponential_times_the_vector(scale, skew):
    rng = np.random.default_rng(3)
    A = rng.normal(size=(30, 30))
    if skew:
        A = A - A.T
    A *= scale / np.abs(A).sum(axis=0).max()  # ‖A‖₁ = scale: one factor, or 6 of them
    v = rng.normal(size=30)
    want = sla.expm(A) @ v
    got = _expm_action(A, v)
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-14 * np.abs(want).max())
    if skew:  # an orthogonal map: the norm is kept to round-off
        assert abs(np.linalg.norm(got) / np.linalg.norm(v) - 1) < 1e-14


def test_expm_action_of_zero_is_the_identity_and_rejects_nan():
    v = np.arange(4.0)
    np.testing.assert_array_equal(_expm_action(np.zeros((4, 4)), v), v)
    with pytest.raises(ValueError, match="non-finite"):
        _expm_action(np.full((4, 4), np.nan), v)


def test_skew_generator_is_the_skew_part_of_the_generator():
    rng = np.random.default_rng(5)
    r = 7
    R = _Reduced(Q=np.eye(r), T=rng.normal(size=(r, r, r)))  # no symmetry at all
    for _ in range(3):  # the packed skew part is made once, then reused
        b = rng.normal(size=r)
        G = np.tensordot(b, R.T, axes=1)
        np.testing.assert_array_equal(R.generator(b, False), G)
        np.testing.assert_allclose(R.generator(b, True), 0.5 * (G - G.T), rtol=0,
                                   atol=1e-14 * np.abs(G).max())
        assert np.array_equal(R.generator(b, True), -R.generator(b, True).T)


def _maxima_by_balls(mesh, vorticity, radius, threshold, sign):
    # the per-candidate ball query of the whole mesh that vorticity_maxima replaced
    from scipy.spatial import cKDTree

    w = float(np.sign(sign)) * np.asarray(vorticity, dtype=np.float64)
    top = w.max()
    if not top > 0:
        return np.zeros(0, dtype=np.int64)
    bary = mesh.barycenters
    cand = np.flatnonzero(w >= threshold * top)
    cand = cand[np.argsort(-w[cand], kind="stable")]
    tree = cKDTree(bary)
    keep: list[int] = []
    for f in cand:
        ball = np.asarray(tree.query_ball_point(bary[f], radius), dtype=np.int64)
        if w[ball].max() > w[f]:
            continue
        if keep and np.min(np.linalg.norm(bary[keep] - bary[f], axis=1)) <= radius:
            continue
        keep.append(int(f))
    return np.asarray(keep, dtype=np.int64)


def test_vorticity_maxima_are_the_ball_query_maxima():
    mesh = covder.shapes.icosphere(3)
    x = mesh.barycenters
    rng = np.random.default_rng(11)
    centers = rng.normal(size=(6, 3))
    centers /= np.linalg.norm(centers, axis=1, keepdims=True)
    amp = rng.choice([-1.0, 1.0], 6) * rng.uniform(0.5, 1.5, 6)
    w = (amp * np.exp(-np.sum((x[:, None] - centers[None]) ** 2, axis=2) / 0.05)).sum(1)
    w[:40] = np.round(w[:40], 1)  # some plateaus: ties count once
    found = 0
    for radius in (0.1, 0.3, 0.8):
        for threshold in (0.0, 0.3, 0.5):
            for sign in (1.0, -1.0):
                got = vorticity_maxima(mesh, w, radius, threshold, sign)
                np.testing.assert_array_equal(
                    got, _maxima_by_balls(mesh, w, radius, threshold, sign))
                found += got.size
    assert found > 18  # several maxima of each sign at the small radii


@pytest.mark.parametrize("construction", ["hodge", "p1"])
def test_steady_states_are_the_residuals_of_each_variant(construction):
    # the table shares one Z across N_f and one ∇̃_U U across the variants: each row is
    # still steady_state_residual of its own curl_projection_variant, bit for bit
    from covder.experiments.fluids import curl_projection_variant, steady_states
    from covder.fluids import (
        eigenvalue_group,
        harmonic_stream_field,
        killing_field,
        mean_norm,
        steady_state_residual,
    )

    scalar = covder.ScalarBasis(covder.shapes.icosphere(2), 30, construction=construction)
    own = "whitney" if construction == "hodge" else "p1"
    df = steady_states(scalar, n_scalars=(12, 20), degrees=(2,),
                       poisson=("galerkin", "spectral"), curls=("auto", "face_gradient"))
    mesh = scalar.mesh
    Z = curl_projection_variant(scalar).rotated_gradients[
        int(eigenvalue_group(scalar, 2)[0])]
    fields = {"killing": killing_field(mesh, (0.3, 0.5, 0.8)),
              "J grad Y": harmonic_stream_field(mesh, 2), "J grad phi": Z / mean_norm(mesh, Z)}
    assert len(df) == 2 * 2 * 2 * 3
    assert set(df["curl"]) == {own, "face_gradient"}
    for row in df.itertuples():
        P = curl_projection_variant(scalar.truncated(row.n_scalar),
                                    "auto" if row.curl == own else row.curl, row.poisson)
        assert row.residual == steady_state_residual(P, fields[row.field])


def test_best_angle_grid_is_the_cost_at_each_grid_angle():
    # the vectorised grid picks the same start as the cost evaluated angle by angle
    from covder.fluids import SphereRotation

    mesh = covder.shapes.icosphere(2)
    x = mesh.barycenters
    f = x[:, 0] * x[:, 1] + 0.3 * x[:, 2] ** 2 + 0.2 * x[:, 0]
    R = SphereRotation(mesh, f, (0.2, 0.3, 0.9), degree=3)
    rng = np.random.default_rng(2)
    for theta in (0.0, 1.3, 4.0, 2 * np.pi - 1e-3):
        g = R.rotated(theta) + 0.01 * rng.normal(size=mesh.n_faces)
        got, misfit = R.best_angle(g, n_grid=90)
        basis = np.concatenate([R.P, R.Q])
        a = R.area
        grid = np.linspace(0, 2 * np.pi, 90, endpoint=False)
        costs = [a @ (g - np.cos(R.m * t) @ R.P - np.sin(R.m * t) @ R.Q) ** 2 for t in grid]
        step = grid[1] - grid[0]
        assert abs((got - grid[int(np.argmin(costs))] + np.pi) % (2 * np.pi) - np.pi) <= step
        assert abs((got - theta + np.pi) % (2 * np.pi) - np.pi) < 0.02
        assert basis.shape[1] == mesh.n_faces and 0 <= misfit < 0.1


def test_hodge_skew_tensor_is_the_skew_part_of_the_full_tensor(monkeypatch):
    import covder.apps.fluids.model as fm

    monkeypatch.setattr(fm, "TENSOR_FACE_CHUNK", 37)  # 9 chunks of 320 faces, a partial last
    monkeypatch.setattr(fm, "TENSOR_BLOCKS", 2)  # uneven blocks of r = 9
    mesh = covder.shapes.icosphere(2)
    model = covder.fluids.FluidModel.build(covder.VectorBasis(mesh, 24, n_scalar=30))
    assert model.scalar.construction == "hodge"
    Q = model.subspace
    T = fm._advection_tensor(model, Q)
    S = fm._skew_advection_tensor(model, Q)
    skew = 0.5 * (T - T.transpose(0, 2, 1))
    assert np.linalg.norm(T + T.transpose(0, 2, 1)) > 1e-3 * np.linalg.norm(T)  # not skew
    np.testing.assert_allclose(S, skew, rtol=0, atol=1e-13 * np.abs(T).max())
    R = model.reduced()
    assert R._T is None  # only the skew parts so far
    b = np.linspace(-1.0, 1.0, Q.shape[1])
    Gs = R.generator(b, True)
    assert R._T is None
    np.testing.assert_allclose(Gs, np.tensordot(b, skew, axes=1), rtol=0,
                               atol=1e-13 * np.abs(Gs).max())
    np.testing.assert_allclose(R.generator(b, False), np.tensordot(b, T, axes=1), rtol=0,
                               atol=1e-13 * np.abs(T).max())  # the full T, made on demand
    assert R.T.shape == (Q.shape[1],) * 3
