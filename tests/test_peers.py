"""covder.peers: potpourri3d and adobe-lagrange smoothest fields as face fields.

Tolerances are measured values with a margin (noted beside each)."""

from __future__ import annotations

import numpy as np
import pytest

from covder import shapes
from covder.apps import design
from covder.core.operators import rotate_90
from covder.experiments import peers
from covder.shapes import analytic as an

S2 = an.UNIT_SPHERE


def _l2(mesh, V):
    return float(np.sum(mesh.face_areas[:, None] * V * V))


def test_vertex_to_face_field_of_a_smooth_field(icosphere):
    mesh = icosphere(3)
    a = an.rotation_field((0.3, 0.5, 0.8))
    X = S2.project(mesh.vertices, a(mesh.vertices))
    V = peers.vertex_to_face_field(mesh, X)
    mesh.check_face_field(V)
    ref = an.sample_face_field(mesh, S2, a)
    # corner average vs the field at the barycenter's surface point: O(h²), measured
    # 4.1e-3 (level 3) and 1.0e-3 (level 4) relative to the field's maximum
    assert np.abs(V - ref).max() < 8e-3 * np.abs(ref).max()


def test_vertex_to_face_field_validates(icosphere):
    mesh = icosphere(1)
    with pytest.raises(ValueError, match="shape"):
        peers.vertex_to_face_field(mesh, np.zeros((3, 3)))
    bad = np.zeros((mesh.n_vertices, 3))
    bad[0, 0] = np.nan
    with pytest.raises(ValueError, match="non-finite"):
        peers.vertex_to_face_field(mesh, bad)


@pytest.mark.parametrize(("name", "own_tol"), [("potpourri3d", 1e-4), ("lagrange", 3e-3)])
def test_peer_smoothest_field_on_the_sphere(icosphere, sphere_scalar_basis, name, own_tol):
    mesh = icosphere(3)
    fn = {"potpourri3d": peers.potpourri3d_smoothest, "lagrange": peers.lagrange_smoothest}
    p = fn[name](mesh)
    # own eigenvalue at level 3: potpourri3d 1.000004, lagrange 1.00105 (analytic 1)
    assert abs(p.eigenvalue - 1.0) < own_tol
    assert p.vertex_field.shape == (mesh.n_vertices, 3)
    mesh.check_face_field(p.face_field)
    assert abs(_l2(mesh, p.face_field) - 1.0) < 1e-12
    sb = sphere_scalar_basis(3, 100)
    e1 = design.field_energies(mesh, p.face_field, sb)
    e2 = design.field_energies(mesh, rotate_90(mesh, p.face_field), sb)
    # our energy of the converted field, phase-averaged: measured 0.99959 (both peers),
    # against our own minimum 0.99557 and analytic 1
    assert abs(0.5 * (e1["dirichlet"] + e2["dirichlet"]) - 1.0) < 2e-3
    assert e1["represented"] > 0.9999  # measured 0.999976


def test_lagrange_direction_field_is_the_normalised_eigenvector():
    mesh = shapes.ellipsoid(3)  # tri-axial: a simple (complex) smallest eigenvalue
    p = peers.lagrange_smoothest(mesh)
    X = peers.lagrange_direction_field(mesh)
    assert np.allclose(np.linalg.norm(X, axis=1), 1.0)
    r = np.linalg.norm(p.vertex_field, axis=1)
    E = p.vertex_field / np.maximum(r, 1e-300)[:, None]
    # the eigenvector is defined up to a complex phase: a constant rotation in every
    # tangent plane, so the angle between the two is the same at every vertex except
    # the field's zeros (two vertices on the x axis, |E| ~ 1e-15, direction undefined)
    n = np.cross(E, X)
    sgn = np.sign(np.einsum("ij,ij->i", n, mesh.vertices))  # outward on this convex mesh
    ang = np.arctan2(np.linalg.norm(n, axis=1) * sgn, np.einsum("ij,ij->i", E, X))
    ok = r > 1e-6 * r.max()
    assert ok.sum() >= mesh.n_vertices - 2
    spread = np.abs(np.angle(np.exp(1j * (ang[ok] - ang[ok][0])))).max()
    assert spread < 1e-6  # measured 1.3e-9 rad
