"""The vectorised design kernels against their per-item references (issue 26 item 4):
geodesic_curvature of many lines at once, field_energies' direct Jacobian route and
VectorBasis.face_frame_coefficients' batched product."""

import numpy as np
import pytest

import covder
from covder.design import energy_matrices, field_energies, geodesic_curvature, turning_angles

pd = pytest.importorskip("pandas")


def _per_line_table(mesh, lines, exclude, window):
    # the reference: one line and one run at a time, np.searchsorted per run
    rows = []
    for i in range(len(lines)):
        ang, ln, fc = turning_angles(mesh, lines.lines[i], lines.faces[i])
        keep = np.ones(ang.size, bool) if exclude is None else ~exclude[fc]
        edges = np.flatnonzero(np.diff(np.r_[0, keep.astype(np.int8), 0]))
        for r0, r1 in zip(edges[::2], edges[1::2], strict=True):
            th, L = ang[r0:r1], ln[r0:r1]
            length = float(L.sum())
            if length < window:
                continue
            s_pos, theta = np.cumsum(L) - 0.5 * L, np.cumsum(th)
            starts = np.arange(0.0, length - window + 1e-12, 0.5 * window)

            def cum(x, s_pos=s_pos, theta=theta):
                j = np.searchsorted(s_pos, x, side="right")
                return np.where(j > 0, theta[np.maximum(j - 1, 0)], 0.0)

            kw = np.abs(cum(starts + window) - cum(starts)) / window
            rows.append([i, length, th.size, np.abs(th).sum() / length,
                         abs(th.sum()) / length, kw.mean()])
    return np.array(rows).reshape(-1, 6)


@pytest.mark.parametrize("window", [0.05, 0.3])
def test_geodesic_curvature_matches_the_per_line_reference(window):
    mesh = covder.shapes.icosphere(3)
    U = mesh.project_to_faces(np.cross(mesh.barycenters, [0.3, 0.2, 1.0]))
    U += 0.3 * mesh.project_to_faces(np.sin(3 * mesh.barycenters[:, [1, 2, 0]]))
    lines = covder.flowlines.trace(mesh, U, np.arange(0, mesh.n_faces, 23), max_steps=300)
    exclude = mesh.barycenters[:, 0] > 0.6  # splits lines into several runs
    for ex in (exclude, None):
        ref = _per_line_table(mesh, lines, ex, window)
        got = geodesic_curvature(mesh, lines, exclude=ex, window=window)
        assert len(got) == len(ref) > len(lines) // 2
        np.testing.assert_array_equal(got.line.to_numpy(), ref[:, 0])
        np.testing.assert_array_equal(got.turns.to_numpy(), ref[:, 2])
        for j, col in ((1, "length"), (3, "mean_abs_curvature"), (5, "window_curvature")):
            np.testing.assert_allclose(got[col].to_numpy(), ref[:, j], rtol=1e-12, atol=0)
        np.testing.assert_allclose(got.net_curvature.to_numpy(), ref[:, 4], rtol=0,
                                   atol=1e-12)


def test_geodesic_curvature_of_no_long_run_is_an_empty_table():
    mesh = covder.shapes.icosphere(2)
    U = mesh.project_to_faces(np.cross(mesh.barycenters, [0.0, 0.0, 1.0]))
    lines = covder.flowlines.trace(mesh, U, [3, 50], max_steps=2)
    got = geodesic_curvature(mesh, lines, window=10.0)
    assert got.empty and list(got.columns)[0] == "line"


def test_field_energies_direct_route_is_the_rayleigh_quotient():
    basis = covder.VectorBasis(covder.shapes.icosphere(2), 8, n_scalar=40)
    E = energy_matrices(basis)
    a = np.linspace(1.0, -0.5, 8)
    e = field_energies(basis.mesh, basis.field(a), basis.scalar)
    aa = a @ a
    for name in ("dirichlet", "killing", "antisymmetric"):
        assert e[name] == pytest.approx(a @ E.energy(name) @ a / aa, rel=1e-9)
    assert e["represented"] == pytest.approx(a @ E.represented @ a / aa, rel=1e-9)


def test_face_frame_coefficients_ambient_matches_the_projection():
    basis = covder.VectorBasis(covder.shapes.icosphere(2), 6, n_scalar=None)
    assert basis.storage == "ambient"
    sl = slice(5, 250)
    P = basis.face_frame_coefficients(sl)
    ref = np.einsum("kfc,fac->kfa", basis.fields[:, sl], basis.face_frames[sl])
    assert P.shape == (6, 245, 2)
    np.testing.assert_allclose(P, ref, rtol=0, atol=1e-15)
