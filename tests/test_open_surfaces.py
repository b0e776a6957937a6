"""Open surfaces (issue 15, first part): boundary loops, ``covder check`` on a scan with
holes, and P1 bases with named boundary conditions, against analytic answers on the
hemisphere (the sphere's modes even / odd across the rim), a flat annulus (its harmonic
field) and a jittered hemisphere (30 % obtuse faces).

Tolerances are measured values (in comments) with a margin; the eigenvalue errors
converge at order 2 (octasphere hemisphere levels 5 -> 6: 3.5e-3 -> 8.7e-4)."""

import importlib.util
import os

import numpy as np
import pytest

import covder
from covder import shapes
from covder.core.mesh import Mesh, MeshError, OpenMeshError
from covder.tools.cli import main

# pymeshlab's open sample scan, located without importing pymeshlab (importing it
# before adobe-lagrange breaks lagrange's TBB symbols; covder imports them in order)
SCAN = os.path.join(importlib.util.find_spec("pymeshlab").submodule_search_locations[0],
                    "tests", "sample_meshes", "bunny10k_textured.obj")


@pytest.fixture(scope="module", params=[0.0, 0.3], ids=["octasphere", "jittered"])
def hemi(request):
    return shapes.hemisphere(5, jitter=request.param)


def _degree_list(degrees, multiplicity):
    return np.concatenate([[ell * (ell + 1)] * multiplicity(ell) for ell in degrees])


# --------------------------------------------------------------------------- topology
def test_boundary_loops_hemisphere_and_annulus():
    h = shapes.hemisphere(4)
    (loop,) = h.boundary_loops
    assert np.allclose(h.vertices[loop, 2], 0)  # the rim is the equator
    # the inscribed 64-gon: 64 * 2 sin(π/64) = 6.2807 (2π = 6.2832)
    assert loop.size == 64
    assert abs(h.boundary_loop_lengths()[0] - 128 * np.sin(np.pi / 64)) < 1e-12
    assert h.genus == 0 and h.euler_characteristic == 1
    # the surface is on the left: the faces run along the loop's direction
    a, b = loop[0], loop[1]
    runs = [(f[k], f[(k + 1) % 3]) for f in h.faces for k in range(3)]
    assert (a, b) in runs and (b, a) not in runs
    an = shapes.annulus(64, 0.5)
    outer, inner = an.boundary_loops  # longest first
    assert np.allclose(np.hypot(*an.vertices[outer, :2].T), 1)
    assert np.allclose(np.hypot(*an.vertices[inner, :2].T), 0.5)
    assert an.genus == 0 and np.all(an.face_normals[:, 2] > 0.999)
    assert shapes.icosphere(2).boundary_loops == ()
    assert not shapes.icosphere(2).boundary_vertex_mask.any()


def test_open_scan_loops_and_check(capsys):
    assert main(["check", SCAN]) == 0
    out = capsys.readouterr().out
    assert "open: 5 boundary loop(s)" in out and "genus 0" in out
    with pytest.raises(OpenMeshError, match="the surface is open"):
        covder.load_mesh(SCAN)
    m = covder.load_mesh(SCAN, closed=False)
    assert len(m.boundary_loops) == 5 and m.genus == 0
    assert m.boundary_loop_lengths()[0] == pytest.approx(10.89, abs=0.01)


# --------------------------------------------------------------------------- scalars
def test_neumann_and_dirichlet_spectra(hemi):
    """Neumann: Y_ℓm with ℓ + m even, ℓ(ℓ+1) with multiplicity ℓ + 1; Dirichlet: ℓ + m
    odd, multiplicity ℓ. Measured max relative error for ℓ <= 3 at 4,096 faces: 3.5e-3
    (octasphere), 3.8e-3 (jittered); at 16,384 faces 8.7e-4 / 9.3e-4."""
    sn = covder.ScalarBasis(hemi, 10)
    sd = covder.ScalarBasis(hemi, 9, boundary="dirichlet")
    assert sn.construction == "p1" and sn.boundary == "neumann"
    assert abs(sn.eigenvalues[0]) < 1e-10
    assert np.allclose(sn.functions[:, 0], sn.functions[0, 0])  # the constant
    ref_n = _degree_list(range(1, 4), lambda ell: ell + 1)
    ref_d = _degree_list(range(1, 4), lambda ell: ell)
    assert np.max(np.abs(sn.eigenvalues[1:10] - ref_n) / ref_n) < 5e-3
    assert np.max(np.abs(sd.eigenvalues[:6] - ref_d) / ref_d) < 5e-3
    for sb in (sn, sd):
        G = sb.functions.T @ (hemi.face_areas[:, None] * sb.functions)
        assert np.abs(G - np.eye(sb.size)).max() < 1e-12
    # Dirichlet functions vanish on the rim
    assert np.abs(sd.vertex_functions[hemi.boundary_vertex_mask]).max() == 0.0


def test_flat_disk_bessel_spectra():
    """Unit disk: Neumann eigenvalues j'_{m,k}², Dirichlet j_{m,k}² (Bessel zeros).
    Measured max relative error at 4,096 faces 1.7e-3 / 1.1e-3 (16,384: 4.1e-4)."""
    d = shapes.disk(5)
    assert len(d.boundary_loops) == 1 and np.allclose(d.vertices[:, 2], 0)
    neumann = np.array([1.84118378, 1.84118378, 3.05423693, 3.05423693, 3.83170597]) ** 2
    dirichlet = np.array([2.40482556, 3.83170597, 3.83170597]) ** 2
    sn = covder.ScalarBasis(d, 6)
    sd = covder.ScalarBasis(d, 3, boundary="dirichlet")
    assert np.max(np.abs(sn.eigenvalues[1:] - neumann) / neumann) < 2.5e-3
    assert np.max(np.abs(sd.eigenvalues - dirichlet) / dirichlet) < 1.6e-3


def test_save_load_and_truncate(tmp_path):
    h = shapes.hemisphere(3)
    sb = covder.ScalarBasis(h, 12, boundary="dirichlet")
    sb.save(tmp_path / "s.npz")
    back = covder.ScalarBasis.load(h, tmp_path / "s.npz")
    assert back.boundary == "dirichlet" and np.array_equal(back.functions, sb.functions)
    assert sb.truncated(5).boundary == "dirichlet"
    vb = covder.VectorBasis(h, 20, n_scalar=20, boundary="normal")
    vb.save(tmp_path / "v.npz")
    vback = covder.VectorBasis.load(h, tmp_path / "v.npz")
    assert vback.boundary == "normal" and np.array_equal(vback.fields, vb.fields)
    assert vb.truncated(7).boundary == "normal"


# --------------------------------------------------------------------------- vectors
@pytest.mark.parametrize("boundary", ["tangential", "normal"])
def test_vector_basis_orthonormal(hemi, boundary):
    vb = covder.VectorBasis(hemi, 120, n_scalar=60, boundary=boundary)
    # exact: Stokes' boundary terms vanish for the Dirichlet potentials (measured 9e-15)
    assert np.abs(vb.gram() - np.eye(120)).max() < 1e-12
    assert np.all(np.diff(vb.eigenvalues * np.where(vb.kinds == 1, 1.02, 1.0)) >= -1e-12)
    # the sphere's 1-form eigenvalue 2 (ℓ = 1) has three fields on the hemisphere,
    # two gradients and one rotated gradient (tangential) or the reverse (normal)
    first = vb.kinds[np.abs(vb.eigenvalues - 2) < 0.01]
    assert first.size == 3
    assert np.sum(first == 0) == (2 if boundary == "tangential" else 1)


def test_axial_rotation_is_tangential_field(hemi):
    """e_z × x = -J∇z, z a Dirichlet eigenfunction: in the span of the tangential basis;
    the normal one (fields ⟂ to the rim) reaches it only in L², away from the rim
    (measured represented fractions 0.99999 / 0.82 with 30 fields)."""
    U = hemi.project_to_faces(np.cross([0.0, 0.0, 1.0], hemi.barycenters))
    norm = np.sum(hemi.face_areas[:, None] * U**2)
    fractions = {}
    for bc in ("tangential", "normal"):
        a = covder.VectorBasis(hemi, 30, n_scalar=30, boundary=bc).coefficients(U)
        fractions[bc] = float(a @ a / norm)
    assert fractions["tangential"] > 0.9999
    assert fractions["normal"] < 0.9


def test_annulus_harmonic_field():
    """One harmonic field per boundary loop beyond the first: on the annulus the
    tangential one is e_θ / r (measured |correlation| 0.99990 at 256 around)."""
    an = shapes.annulus(128, 0.5)
    vb = covder.VectorBasis(an, 10, n_scalar=20)
    assert vb.kinds[0] == 2 and np.sum(vb.kinds == 2) == 1
    x = an.barycenters
    r2 = x[:, 0] ** 2 + x[:, 1] ** 2
    ref = np.stack([-x[:, 1], x[:, 0], 0 * r2], 1) / r2[:, None]
    ref /= np.sqrt(np.sum(an.face_areas * np.sum(ref**2, 1)))
    assert abs(np.sum(an.face_areas * np.sum(vb.fields[0] * ref, 1))) > 0.9995
    normal = covder.VectorBasis(an, 10, n_scalar=20, boundary="normal")
    radial = np.stack([x[:, 0], x[:, 1], 0 * r2], 1) / r2[:, None]  # ∇ log r
    radial /= np.sqrt(np.sum(an.face_areas * np.sum(radial**2, 1)))
    assert abs(np.sum(an.face_areas * np.sum(normal.fields[0] * radial, 1))) > 0.9995


# --------------------------------------------------------------------------- errors
def test_clear_errors():
    closed = shapes.icosphere(2)
    with pytest.raises(ValueError, match="needs an open mesh"):
        covder.ScalarBasis(closed, 5, boundary="dirichlet")
    with pytest.raises(ValueError, match="needs an open mesh"):
        covder.VectorBasis(closed, 5, boundary="normal")
    h = shapes.hemisphere(2)
    with pytest.raises(ValueError, match="boundary must be one of"):
        covder.ScalarBasis(h, 5, boundary="robin")
    with pytest.raises(ValueError, match="construction='hodge' needs a closed mesh"):
        covder.ScalarBasis(h, 5, construction="hodge")
    with pytest.raises(ValueError, match="interior"):
        covder.ScalarBasis(h, h.n_vertices, boundary="dirichlet")
    t = shapes.torus(0)
    holed = shapes.submesh(t, np.arange(1, t.n_faces))
    assert holed.genus == 1 and len(holed.boundary_loops) == 1
    with pytest.raises(ValueError, match="genus 1 is not supported yet"):
        covder.VectorBasis(holed, 5, n_scalar=5)
    with pytest.raises(MeshError, match="unreferenced"):
        Mesh(closed.vertices, closed.faces[~np.any(closed.faces == 0, axis=1)], closed=False)


# --------------------------------------------------------------------------- operators
def test_transport_of_axial_rotation(hemi):
    """Γ̃_{U,π/2}U of the rotation about the hemisphere's axis has the sphere's
    holonomy (turn by -t cos θ). Measured at 4,096 faces, N_D = 200, N_f = 100: angle
    error 0.0109 / 0.0124 rad (octasphere / jittered; the basis's best approximation
    the same), norm ratio 0.99999 / 0.99996; at 16,384 faces, N_D = 300, N_f = 200,
    t = 2π: 0.0196 / 0.0204 rad."""
    from covder.core.measures import angle_between
    from covder.shapes.analytic import sphere_transport_reference

    vb = covder.VectorBasis(hemi, 200, n_scalar=100)
    t = 0.5 * np.pi
    U, exact = sphere_transport_reference(hemi, t, axis=(0.0, 0.0, 1.0))
    ours = hemi.project_to_faces(covder.parallel_transport(vb, U, U, t))
    mask = np.linalg.norm(U, axis=1) > 0.1
    w = hemi.face_areas * mask
    err = float(np.sum(w * angle_between(ours, exact)) / w.sum())
    assert err < 0.015
    ratio = np.sqrt(np.sum(hemi.face_areas * np.sum(ours**2, 1))
                    / np.sum(hemi.face_areas * np.sum(U**2, 1)))
    assert abs(ratio - 1) < 1e-3


def test_killing_design_on_hemisphere(hemi):
    """The axial rotation is Killing: its energy relative to a random field's is
    measured 5.5e-6 / 1.1e-5 at 4,096 faces (octasphere / jittered; 6.8e-7 / 1.4e-6
    at 16,384), and it is the most Killing field of the tangential basis."""
    from covder.apps import design
    from covder.apps.fluids import killing_field

    vb = covder.VectorBasis(hemi, 60, n_scalar=200)
    E = design.energy_matrices(vb)
    a = vb.coefficients(killing_field(hemi, (0.0, 0.0, 1.0)))
    a /= np.linalg.norm(a)
    r = np.random.default_rng(0).normal(size=vb.size)
    r /= np.linalg.norm(r)
    assert (a @ E.killing @ a) < 1e-3 * (r @ E.killing @ r)
    F, _ = design.killing_fields(vb, 1, energies=E)
    c = vb.coefficients(F[0])
    assert abs(c @ a) / np.linalg.norm(c) > 0.9999
    with pytest.raises(ValueError, match="needs boundary='tangential'"):
        design.bochner_energy_matrices(covder.VectorBasis(hemi, 10, None, boundary="normal"))


def test_bochner_energy_with_boundary_term(hemi):
    """The Weitzenböck form with the boundary's turning angles (−∮κ_g|V|², zero for
    the equator in the limit): the hemisphere's tangential connection spectrum is the
    sphere's even fields', ℓ(ℓ+1) − 1 with multiplicity 2ℓ + 1. Measured at 4,096
    faces: 0.9992 (x3), 4.992-4.995 (x5), 10.957-10.980 (octasphere; jittered 0.9990,
    4.9915, 10.954); the pointwise Jacobian in a Neumann scalar basis (N_f = 200)
    gives 0.949 / 4.52 (the ambient components odd across the rim converge slowly)."""
    from covder.apps import design

    vb = covder.VectorBasis(hemi, 60, n_scalar=None)
    w = np.linalg.eigvalsh(design.bochner_energy_matrices(vb).dirichlet)
    ref = np.repeat([1.0, 5.0, 11.0], [3, 5, 7])
    assert np.max(np.abs(w[:15] - ref) / ref) < 5e-3
    # Gauss-Bonnet with the boundary term: Σ area κ = 2π χ = 2π
    assert abs(np.sum(hemi.face_areas * design.curvature_density(hemi)) - 2 * np.pi) < 1e-9
    F, val = design.smoothest_fields(vb, 3)  # a tangential open basis: the Bochner form
    assert np.allclose(val, 1.0, atol=2e-3)


def test_fluid_wall_and_energy(hemi):
    """P_curl with a Dirichlet stream basis: the flow never crosses the rim (normal
    component 1e-16 of |U|), the exponential-skew integrator keeps the energy to
    round-off, and the axial rotation is steady: residual at N_f = 49 below 2x the
    closed octasphere's (measured 1.9e-4 / 2.4e-4 (jittered) against 3.7e-4 at 4,096 /
    8,192 faces; 4.7e-5 against 9.2e-5 at 16,384 / 32,768)."""
    from covder.apps.fluids import (
        CurlProjection,
        FluidModel,
        killing_field,
        simulate,
        steady_state_residual,
    )

    vb = covder.VectorBasis(hemi, 100, n_scalar=49)
    model = FluidModel.build(vb)
    assert model.stream_basis.boundary == "dirichlet"
    Q = model.subspace
    a0 = Q @ np.random.default_rng(1).normal(size=Q.shape[1])
    sim = simulate(model, a0 / np.linalg.norm(a0), 1.0, 6, "exponential-skew",
                   time_step=0.02)
    e = sim.diagnostics["energy_ratio"].to_numpy()
    assert np.abs(e - 1).max() < 1e-12
    U = model.velocity(sim.coefficients[-1])
    rim = hemi.boundary_vertex_mask
    for f in np.flatnonzero(rim[hemi.faces].sum(1) == 2)[:200]:
        i, j = hemi.faces[f][rim[hemi.faces[f]]]
        nu = np.cross(hemi.face_normals[f], hemi.vertices[j] - hemi.vertices[i])
        assert abs(U[f] @ nu) < 1e-12 * np.linalg.norm(nu) * np.abs(U).max()
    closed = shapes.octasphere(5)
    res_open = steady_state_residual(CurlProjection(covder.ScalarBasis(hemi, 49)),
                                     killing_field(hemi, (0.0, 0.0, 1.0)))
    res_closed = steady_state_residual(CurlProjection(covder.ScalarBasis(closed, 49)),
                                       killing_field(closed, (0.0, 0.0, 1.0)))
    assert res_open < 2 * res_closed


# --------------------------------------------------------------------------- experiment
def test_open_surface_experiment_rows():
    from covder.core.measures import wall_flux
    from covder.experiments.open_surfaces import open_surface_experiment

    cfg = dict(level=3, jitter=0.3, annulus_around=48, seed=0, n_vector=60, n_scalar=40,
               transport_time=0.5 * np.pi, design_n_vector=30, design_n_scalar=60,
               fluid_n_vector=30, fluid_n_scalar=16, fluid_t_end=0.5, fluid_time_step=0.05,
               scan_transport_time=1.0, scan_alignment=10.0)
    hemi, arrays = open_surface_experiment("hemisphere", cfg, peers=False)
    r = hemi.iloc[0]
    assert r["loops"] == 1 and r["genus"] == 0 and r["faces"] == 256
    assert r["killing_alignment"] > 0.999 and r["energy_drift_skew"] < 1e-12
    assert r["connection_error_bochner"] < r["connection_error_pointwise"]
    assert np.isnan(arrays["loops"][:, 0]).sum() == 1
    assert arrays["transport_angle_error"].size == 256
    ann, _ = open_surface_experiment("annulus", cfg, peers=False)
    assert ann.iloc[0]["loops"] == 2 and ann.iloc[0]["harmonic_correlation"] > 0.99
    # a normal field has flux; a tangential one none
    m = shapes.disk(2)
    radial = m.project_to_faces(m.barycenters * np.array([1.0, 1.0, 0.0]))
    assert wall_flux(m, radial) > 0.5 and wall_flux(shapes.icosphere(1), radial[:80]) == 0.0
    with pytest.raises(ValueError, match="unknown open surface"):
        open_surface_experiment("cube", cfg)


def test_boundary_alignment_and_lie_bracket():
    """The alignment term turns the open scan's smoothest field along its holes' rims
    (measured ∮⟨V, ν⟩² 5.9e-3 -> 3.1e-4 at weight 10, energy 0.0465 -> 0.0559); on the
    hemisphere [U, ∇x] = -∇y for the axial rotation U (measured relative error 2.5e-3
    at 4,096 faces, N_D = 100, N_f = 200)."""
    from covder.apps import design
    from covder.apps.fluids import killing_field
    from covder.shapes import sample_open_scan as open_scan

    m = open_scan()
    vb = covder.VectorBasis(m, 60, n_scalar=200)
    E = design.energy_matrices(vb)
    B = design.boundary_alignment_matrix(vb)
    plain = vb.coefficients(design.smoothest_fields(vb, 1, energies=E)[0][0])
    aligned = vb.coefficients(design.smoothest_fields(vb, 1, energies=E, alignment=10.0)[0][0])
    assert aligned @ B @ aligned < 0.2 * (plain @ B @ plain)
    assert aligned @ E.dirichlet @ aligned > plain @ E.dirichlet @ plain
    with pytest.raises(ValueError, match="needs an open mesh"):
        design.boundary_alignment_matrix(covder.VectorBasis(shapes.icosphere(2), 10, 20))
    h = shapes.hemisphere(5)
    hb = covder.VectorBasis(h, 100, n_scalar=200)
    ex, ey = (h.project_to_faces(np.tile(e, (h.n_faces, 1))) for e in np.eye(3)[:2])
    L = covder.lie_bracket_matrix(hb, killing_field(h, (0.0, 0.0, 1.0)))
    got = hb.field(L @ hb.coefficients(ex))  # ex = ∇x on the unit sphere
    a = h.face_areas
    err = np.sqrt(np.sum(a * np.sum((got + ey) ** 2, 1)) / np.sum(a * np.sum(ey**2, 1)))
    assert err < 5e-3


def test_connection_laplacian_and_point_vortices_on_open_meshes():
    """connection_laplacian follows an open tangential basis: the Bochner form (measured
    0.9992 x3 at 4,096 faces; pointwise 0.93-1.0005); a point vortex's state has its
    vorticity in the Dirichlet stream basis and keeps off the wall."""
    from covder.apps.connection import connection_laplacian
    from covder.apps.fluids import FluidModel, point_vortex_state
    from covder.core.measures import wall_flux

    h = shapes.hemisphere(5)
    vb = covder.VectorBasis(h, 40, n_scalar=100)
    w = np.linalg.eigvalsh(connection_laplacian(vb))
    assert np.allclose(w[:3], 1.0, atol=2e-3)
    with pytest.raises(TypeError, match="follows the basis"):
        connection_laplacian(vb, energy="pointwise")
    model = FluidModel.build(covder.VectorBasis(h, 60, n_scalar=30))
    top = int(np.argmax(h.barycenters[:, 2]))
    a = point_vortex_state(model, [top], [1.0], smoothing=0.01)
    U = model.velocity(a)
    assert np.linalg.norm(a) > 0 and wall_flux(h, U) < 1e-12
    omega = model.vorticity(a)
    assert omega[top] > 0.5 * omega.max()  # the vortex is where it was put


def test_peers_neumann_spectra_match():
    """potpourri3d's and lagrange's cotan Laplacians on the open hemisphere (natural
    condition) give covder's Neumann eigenvalues (the same P1 pencil; measured equal to
    1e-10)."""
    from covder.experiments.peers import lagrange_laplace_spectrum, potpourri3d_laplace_spectrum

    h = shapes.hemisphere(4)
    ours = covder.ScalarBasis(h, 10).eigenvalues
    for fn in (potpourri3d_laplace_spectrum, lagrange_laplace_spectrum):
        assert np.allclose(fn(h, 10).eigenvalues, ours, rtol=1e-8, atol=1e-9)
