"""Meshes of several connected components (issue 22 item 5): what the Mesh reports, the
bases per component (one constant and 2gᵢ harmonic fields each), design, transport,
the operators' identities and the fluids on two disjoint unit spheres and on a sphere
with a floating 20-face speck, and load_mesh(components=...).

Every tolerance sits above a measured value quoted beside it; the one-sphere values
are the icosphere(3) numbers of test_design / test_transport / test_fluids."""

from __future__ import annotations

import functools

import numpy as np
import pytest

import covder
from covder import fluids, shapes
from covder.apps import design
from covder.apps import transport as tr
from covder.core import measures
from covder.shapes import analytic as an


@functools.cache
def _two() -> covder.Mesh:
    return shapes.two_spheres(3)


@functools.cache
def _two_basis() -> covder.VectorBasis:
    """VectorBasis(two_spheres(3), 120) with N_f = 200: twice the conftest sphere basis."""
    m = _two()
    return covder.VectorBasis(m, 120, scalar=covder.ScalarBasis(m, 200))


@functools.cache
def _speck() -> covder.Mesh:
    return shapes.sphere_with_speck(3)


def _area_norm(mesh, X, faces):
    a = mesh.face_areas[faces]
    return float(np.sqrt(np.sum(a[:, None] * X[faces] ** 2)))


def _centred_components(mesh):
    """Each component as a Mesh centred at the origin (the unit-sphere references)."""
    out = []
    for c in range(mesh.n_components):
        sub = mesh.component_mesh(c)
        out.append(covder.Mesh(sub.vertices - sub.vertices.mean(axis=0), sub.faces))
    return out


def _mean_angle(mesh, X, Y, U, faces):
    mask = np.zeros(mesh.n_faces, dtype=bool)
    mask[faces] = True
    mask &= np.linalg.norm(U, axis=1) > tr.DEFAULT_NORM_THRESHOLD
    a = mesh.face_areas * mask
    return float(np.sum(a * measures.angle_between(X, Y)) / a.sum())


# --------------------------------------------------------------------------- the mesh
def test_mesh_reports_each_component(icosphere):
    s, t = icosphere(2), shapes.torus(0)
    # the sphere given inside out: each component is oriented outward on its own
    m = shapes.disjoint_union([t, covder.Mesh(s.vertices, s.faces[:, ::-1],
                                              orient_outward=False)], [(0, 0, 0), (3, 0, 0)])
    assert m.n_components == 2 and m.genus == 1 and m.euler_characteristic == 2
    big, small = m.components  # largest first: the sphere's 320 faces, the torus's 256
    assert (big.n_faces, big.n_vertices, big.n_edges, big.genus, big.boundary_loops) == (
        320, 162, 480, 0, 0)
    assert (small.n_faces, small.genus, small.euler_characteristic) == (256, 1, 0)
    assert big.area == pytest.approx(s.total_area, rel=1e-14)
    np.testing.assert_array_equal(big.faces, np.arange(256, 576))
    assert np.array_equal(m.face_components, np.r_[np.ones(256), np.zeros(320)])
    assert np.array_equal(m.vertex_components[m.edges[:, 0]], m.edge_components)
    assert m.signed_volume == pytest.approx(s.signed_volume + t.signed_volume, rel=1e-12)
    centred = m.barycenters[big.faces] - [3.0, 0.0, 0.0]
    assert np.all(np.einsum("ij,ij->i", m.face_normals[big.faces], centred) > 0)
    sphere = m.component_mesh(0)
    np.testing.assert_array_equal(sphere.vertices, s.vertices + [3.0, 0.0, 0.0])
    np.testing.assert_array_equal(sphere.face_areas, m.face_areas[big.faces])
    assert sphere.n_components == 1 and sphere.genus == 0
    with pytest.raises(ValueError, match="component index"):
        m.component_mesh(2)
    assert "components=2" in repr(m)


def test_open_and_closed_components_and_their_boundary_loops(icosphere):
    m = shapes.disjoint_union([shapes.hemisphere(3), shapes.annulus(32, 0.5), icosphere(2)],
                              [(0, 0, 0), (3, 0, 0), (0, 3, 0)])
    assert [(c.n_faces, c.boundary_loops, c.genus) for c in m.components] == [
        (320, 2, 0), (320, 0, 0), (256, 1, 0)]  # annulus, sphere, hemisphere
    assert m.genus == 0 and len(m.boundary_loops) == 3
    sb = covder.ScalarBasis(m, 10, boundary="dirichlet")
    assert sb.n_constants == 1  # only the closed sphere keeps its constant
    np.testing.assert_allclose(sb.functions[m.face_components != 1, 0], 0.0, atol=0)
    vb = covder.VectorBasis(m, 40)  # tangential: one harmonic field, around the annulus
    assert np.sum(vb.kinds == 2) == 1
    h = vb.fields[vb.kinds == 2][0]
    assert _area_norm(m, h, m.face_components == 0) == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_allclose(vb.gram(), np.eye(40), atol=1e-13)  # measured 1.8e-15


# --------------------------------------------------------------------------- scalar bases
@pytest.mark.parametrize("construction", ["hodge", "p1"])
def test_scalar_basis_has_one_positive_constant_per_component(construction):
    m = _two()
    sb = covder.ScalarBasis(m, 20, construction=construction)
    comp = m.face_components
    assert sb.n_constants == 2
    for c, piece in enumerate(m.components):
        f = sb.functions[:, c]
        np.testing.assert_allclose(f[comp == c], 1 / np.sqrt(piece.area), rtol=1e-10)
        assert np.all(f[comp != c] == 0)
    assert np.abs(sb.eigenvalues[:2]).max() < 1e-12
    # every later function lives on one sphere, and the two spheres' spectra are one
    # spectrum twice: the 6 functions of ℓ = 1 are 3 on each sphere, in component order
    on = np.stack([np.abs(sb.functions[comp == c]).max(axis=0) > 0 for c in range(2)])
    assert np.all(on.sum(axis=0) == 1)
    assert on[0, 2:5].all() and on[1, 5:8].all()
    np.testing.assert_allclose(sb.eigenvalues[2:5], sb.eigenvalues[5:8], rtol=1e-10)
    np.testing.assert_allclose(sb.functions.T @ (m.face_areas[:, None] * sb.functions),
                               np.eye(20), atol=1e-12)
    again = covder.ScalarBasis(m, 20, construction=construction)
    np.testing.assert_array_equal(again.functions, sb.functions)


def test_speck_keeps_the_sphere_spectrum(icosphere):
    m, s = _speck(), icosphere(3)
    sb = covder.ScalarBasis(m, 30)
    one = covder.ScalarBasis(s, 29)
    # the speck (circumradius 0.05) adds its constant only: its next eigenvalue ~2/0.05²
    assert sb.n_constants == 2 and sb.eigenvalues[2] > 0
    np.testing.assert_allclose(sb.eigenvalues[2:], one.eigenvalues[1:], rtol=1e-10, atol=1e-10)
    speck = m.face_components == 1
    np.testing.assert_allclose(sb.functions[speck, 1], 1 / np.sqrt(m.components[1].area))


# --------------------------------------------------------------------------- vector bases
def test_smoothest_energies_on_two_spheres_are_one_six_per_sphere():
    b = _two_basis()
    m = b.mesh
    fields, w = design.smoothest_fields(b, 13)
    # measured 0.995565 x6 (gradients), 1.003662 x6 (Killing): the one-sphere values
    # of test_design, twice; then 4.9433 (the one sphere's ℓ = 2)
    assert np.all(np.abs(w[:12] - 1.0) < 0.006)
    assert np.ptp(w[:6]) < 1e-8 and np.ptp(w[6:12]) < 1e-8  # measured 3e-15
    assert abs(w[12] - 5.0) < 0.08
    # six per sphere: restricted to either sphere, the twelve fields' Gram matrix is a
    # projector of rank 6 (a degenerate cluster may mix the spheres' fields, its span
    # is still six fields on each)
    for c in range(2):
        a = (m.face_areas * (m.face_components == c))[None, :, None]
        G = np.einsum("ifc,jfc->ij", fields[:12] * a, fields[:12])
        lam = np.linalg.eigvalsh(G)
        np.testing.assert_allclose(lam, [0.0] * 6 + [1.0] * 6, atol=1e-9)


def test_torus_and_sphere_harmonic_fields_live_on_the_torus(icosphere):
    m = shapes.disjoint_union([shapes.torus(0), icosphere(1)], [(0, 0, 0), (3, 0, 0)])
    torus = m.face_components == 0  # the torus (256 faces) before the sphere (80)
    assert m.components[0].genus == 1
    for construction in ("hodge", "p1"):
        b = covder.VectorBasis(m, 24, n_scalar=40, construction=construction)
        h = b.fields[b.kinds == 2]
        assert h.shape[0] == 2  # 2 g over the components: 2 · 1 + 2 · 0
        for V in h:
            assert _area_norm(m, V, torus) == pytest.approx(1.0, abs=1e-12)
        np.testing.assert_allclose(b.gram(), np.eye(24), atol=1e-12)


def test_transport_is_right_on_both_spheres(sphere_vector_basis):
    # Γ_{U,π/2}(U) for U the rotation about x through each sphere's centre: the
    # one-sphere basis (60 fields, N_f = 100) against the analytic holonomy gives
    # 0.022533 rad (test_transport); each sphere of the two-sphere basis the same
    two = _two_basis()
    m = two.mesh
    t = np.pi / 2
    U = np.zeros((m.n_faces, 3))
    exact = np.zeros_like(U)
    for c, sub in enumerate(_centred_components(m)):
        U[m.face_components == c], exact[m.face_components == c] = (
            an.sphere_transport_reference(sub, t))
    ours = tr.parallel_transport(two, U, U, t)
    one = sphere_vector_basis
    U1, exact1 = an.sphere_transport_reference(one.mesh, t)
    ref = _mean_angle(one.mesh, tr.parallel_transport(one, U1, U1, t), exact1, U1,
                      np.arange(one.mesh.n_faces))
    assert ref < 0.03  # measured 0.022533
    for c in range(2):
        faces = np.flatnonzero(m.face_components == c)
        err = _mean_angle(m, ours, exact, U, faces)
        assert err == pytest.approx(ref, rel=1e-8)  # measured equal to 1e-12
        ratio = _area_norm(m, ours, faces) / _area_norm(m, U, faces)
        assert abs(ratio - 1) < 1e-5  # measured 4.6e-6, as on one sphere
    # a field on one sphere stays there
    U0 = U * (m.face_components == 0)[:, None]
    out = tr.parallel_transport(two, U0, U0, t)
    assert np.all(out[m.face_components == 1] == 0)


def test_transport_on_the_sphere_ignores_the_speck(sphere_vector_basis):
    m = _speck()
    b = covder.VectorBasis(m, 60, scalar=covder.ScalarBasis(m, 101))
    # the speck's fields have eigenvalues ~ 1 / 0.05²: none of them is in 60 fields
    assert np.all(np.abs(b.fields[:, m.face_components == 1]) == 0)
    t = np.pi / 2
    sphere = np.flatnonzero(m.face_components == 0)
    U = np.zeros((m.n_faces, 3))
    exact = np.zeros_like(U)
    U[sphere], exact[sphere] = an.sphere_transport_reference(m.component_mesh(0), t)
    one = sphere_vector_basis
    U1, exact1 = an.sphere_transport_reference(one.mesh, t)
    ours, ref = tr.parallel_transport(b, U, U, t), tr.parallel_transport(one, U1, U1, t)
    np.testing.assert_allclose(ours[sphere], ref, atol=1e-10 * np.abs(ref).max())  # 6.5e-12
    assert _mean_angle(m, ours, exact, U, sphere) < 0.03  # measured 0.022533


def _identities(basis, rng):
    a, c = rng.normal(size=basis.size), rng.normal(size=basis.size)
    U, V = basis.field(a), basis.field(c)
    NU, NV = covder.nabla_u_matrix(basis, U), covder.nabla_u_matrix(basis, V)
    LU, LV = covder.lie_bracket_matrix(basis, U), covder.lie_bracket_matrix(basis, V)
    return (np.linalg.norm(LU @ a) / np.linalg.norm(NU @ a),
            np.linalg.norm(LU @ c + LV @ a) / np.linalg.norm(LU @ c),
            np.linalg.norm(NU @ c - NV @ a - LU @ c) / np.linalg.norm(LU @ c))


def test_operator_identities_on_two_spheres_with_defaults(rng):
    # [U, U] = 0, [U, V] = -[V, U], ∇̃_U V - ∇̃_V U = [U, V]; measured 1.2e-15, 7.1e-16,
    # 5.4e-16 (construction "hodge", the icospheres' default; 60 fields)
    b = _two_basis()
    assert b.construction == "hodge"
    assert max(_identities(b, rng)) <= 1e-12


def test_operator_identities_on_a_p1_two_component_mesh_with_defaults(rng):
    # a jittered sphere (P1 by default) and a speck: measured 1.1e-15 / 1.0e-15 / 7.4e-16
    # (0.27 / 0.51 / 0.37 before issue 22, when nabla_v_matrix used the face gradient)
    speck = covder.Mesh(shapes.icosphere(0).vertices * 0.05, shapes.icosphere(0).faces)
    m = shapes.disjoint_union([shapes.jittered_sphere(3), speck], [(0, 0, 0), (0, 0, 1.5)])
    b = covder.VectorBasis(m, 60)
    assert b.construction == "p1"
    assert max(_identities(b, rng)) <= 1e-12


# --------------------------------------------------------------------------- fluids
def test_fluids_drop_every_components_constant():
    m = _two()
    sb = _two_basis().scalar.truncated(98)  # ℓ ≤ 6 on each sphere: 49 + 49
    U = np.zeros((m.n_faces, 3))
    for c, sub in enumerate(_centred_components(m)):
        U[m.face_components == c] = fluids.killing_field(sub, (0.3, 0.5, 0.8))
    P = fluids.CurlProjection(sb)
    # before: only function 0 was skipped and the Poisson matrix reached 1.3e23
    assert np.abs(P.poisson_matrix[:2]).max() == 0 and np.abs(P.poisson_matrix).max() < 10
    # measured 1.0328e-3, the one sphere's value at N_f = 49 (test_fluids)
    assert fluids.steady_state_residual(P, U) == pytest.approx(1.0328e-3, rel=1e-3)
    model = fluids.FluidModel.build(_two_basis(), scalar=98)
    r = model.subspace.shape[1]
    assert r == 50  # 2 x 25, the one sphere's subspace twice
    np.testing.assert_allclose(model.projection_eigenvalues[:r], 1.0, atol=1e-12)
    a0 = model.subspace @ np.random.default_rng(0).normal(size=r)
    run = fluids.simulate(model, a0, 1.0, 3, "exponential-skew")
    assert np.abs(run.diagnostics["energy_ratio"] - 1).max() < 1e-12  # measured 5.6e-16
    f0, f1 = model.velocity(a0), model.velocity(run.coefficients[-1])
    for c in range(2):  # no energy crosses between the spheres
        faces = m.face_components == c
        assert _area_norm(m, f1, faces) == pytest.approx(_area_norm(m, f0, faces), rel=1e-12)


# --------------------------------------------------------------------------- loading
def test_load_mesh_keeps_all_components_or_the_largest(tmp_path, caplog):
    path = tmp_path / "speck.ply"
    covder.save_mesh(_speck(), path)
    assert covder.load_mesh(path).n_components == 2
    big = covder.load_mesh(path, components="largest")
    assert big.n_components == 1 and big.n_faces == 1280
    assert "kept the largest of 2 components (1280 of 1300 faces)" in caplog.text
    with pytest.raises(ValueError, match="components must be one of"):
        covder.load_mesh(path, components="biggest")
