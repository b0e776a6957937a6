"""Section 5.1's limitations measured (covder.experiments.invariance): the change of
∇̃_U V and of the transport under a rigid motion (none beyond round-off: the bases are
intrinsic and the component projection linear) and under an exact isometric bending
of a strip onto a cylinder (an O(h) error at full resolution, decreasing with N_f)."""

from __future__ import annotations

import numpy as np
import pytest

import covder
from covder.experiments import invariance as inv


def _edge_lengths(mesh: covder.Mesh) -> np.ndarray:
    e = mesh.edges
    return np.linalg.norm(mesh.vertices[e[:, 1]] - mesh.vertices[e[:, 0]], axis=1)


def test_the_rolled_strip_is_exactly_isometric():
    flat, bent = inv.flat_strip(12), inv.rolled_strip(12)
    assert flat.n_faces == bent.n_faces == 2 * 12 * 6
    np.testing.assert_allclose(_edge_lengths(bent), _edge_lengths(flat), atol=1e-15)
    assert np.ptp(flat.vertices[:, 2]) == 0.0 and np.ptp(bent.vertices[:, 2]) > 0.4
    # the differential maps each flat face onto its bent image
    T = inv.face_rotations(flat, bent)
    np.testing.assert_allclose(np.einsum("fij,fkj->fik", T, T), np.broadcast_to(
        np.eye(3), T.shape), atol=1e-14)
    np.testing.assert_allclose(np.einsum("fij,fj->fi", T, flat.face_normals),
                               bent.face_normals, atol=1e-14)
    U, V = inv.strip_fields(flat)
    for X in (U, V):
        flat.check_face_field(X)
        bent.check_face_field(np.einsum("fij,fj->fi", T, X))
    with pytest.raises(ValueError, match="at least 2 columns"):
        inv.flat_strip(1)


def test_a_rigid_motion_changes_nothing_beyond_round_off():
    """Measured on the level-4 ellipsoid: 1e-13 to 1e-11 at every N_f, 4e-15 at full
    resolution; here (level 2) up to 1.2e-14."""
    mesh = covder.shapes.ellipsoid(2)
    b = mesh.barycenters
    U = mesh.project_to_faces(np.cross(b, [0.2, 0.3, 1.0]))
    V = mesh.project_to_faces(np.stack([b[:, 1] * b[:, 2], b[:, 0] ** 2, b[:, 1]], 1))
    df = inv.rigid_motion_experiment(mesh, U, V, n_scalars=(16, 25), n_vector=20)
    assert set(df["construction"]) == {"hodge", "p1"}
    assert set(df["gradient"]) == {"face", "p1", "vertex"}  # vertex: full-res transport
    assert sorted(set(df["n_scalar"])) == [0, 16, 25]
    assert (df["change"] < 1e-10).all(), df
    assert (df["magnitude"] > 0.5).all()  # the fields compared are not small


def test_an_isometric_bending_changes_the_operator_by_order_h():
    """The averaging A mixes faces that turn differently: an error at full resolution
    (measured 0.167 / 0.082 at 8 / 16 columns, slope 1.0; 0.041 / 0.021 at 32 / 64),
    and with a truncated basis one that falls with N_f."""
    df = inv.isometric_bending_experiment((8, 16), n_scalars=(16,), n_vector=20)
    dv = df[df["quantity"] == "covariant_derivative"].set_index(["level", "gradient",
                                                                 "n_scalar"])["change"]
    full = dv.xs(0, level="n_scalar").xs("face", level="gradient")
    assert full[8] > 0.1 and full[16] > 0.05  # not invariant: 0.167, 0.082
    assert full[16] == pytest.approx(full[8] / 2, rel=0.1)  # first order in h
    assert set(df["gradient"]) == {"face", "p1", "vertex"}
    assert (df["change"] > 1e-3).all()
