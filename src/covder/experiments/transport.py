"""Parallel-transport experiments: the sphere against the exact transport (Figure 6),
the irregular sphere (Figure 7), the lemmas' checks, the scalar-basis study and the
smoothness of transported fields on scans."""

from __future__ import annotations

import time
from collections.abc import Sequence

import numpy as np
import pandas as pd
import scipy.linalg as sla
import scipy.sparse.linalg as spla
from numpy.typing import NDArray

from covder.apps.transport import (
    DEFAULT_NORM_THRESHOLD,
    face_variation,
    transport_coefficients,
    transport_norm,
)
from covder.core.checks import check_time
from covder.core.dec import barycentric_gradients
from covder.core.flowlines import seed_faces, trace, trace_both_ways
from covder.core.measures import angle_between, l2_norm, masked_mean
from covder.core.mesh import Mesh
from covder.core.progress import track
from covder.reduced.basis import ScalarBasis, VectorBasis, check_vector_basis
from covder.reduced.operators import lie_bracket_matrix, nabla_u_matrix
from covder.shapes.analytic import check_unit_sphere, sphere_transport_reference


def transport_sphere_experiment(
    basis: VectorBasis,
    sizes: Sequence[int] = (50, 100, 200, 300),
    t: float = 2 * np.pi,
    *,
    threshold: float = DEFAULT_NORM_THRESHOLD,
    scalar: ScalarBasis | None | str = "basis",
    n_lines: int = 250,
    n_frames: int = 25,
) -> tuple[pd.DataFrame, dict[str, NDArray]]:
    """Figure 6: ``Γ̃_{U,t}(U)`` on the unit sphere against the exact transport, for
    the first N_D fields of ``basis`` (N_D in ``sizes``; sizes above ``basis.size``
    are skipped), U = (0, z, -y). ``scalar``: the reduced scalar basis of the
    operator (``"basis"``: ``basis.scalar``; a ScalarBasis; None: full resolution).
    Measured at 20,480 faces, N_D = 300: N_f = 100 gives 0.021 rad, N_f >= 150
    0.0177 rad, the best-approximation floor (0.0176).

    Rows (one per N_D): ``n_d, faces, n_scalar`` (0 = full resolution), ``t``,
    ``angle_error`` (area-weighted mean angle in rad between ours and the exact
    answer over faces with ``|U| > threshold``), ``angle_error_max``,
    ``best_angle_error`` (the same for ``basis.project(exact)``: what the basis can
    represent), ``angle_error_transposed`` (exponentiating the paper-convention
    matrix Cᵀ: the transposition mistake), ``norm_ratio`` (‖Γ̃U‖ / ‖U‖, L²),
    ``norm_error_vector`` and ``norm_error_scalar`` (area-weighted mean of
    ``| |Γ̃U| - |U| |`` over the same faces, for the norm of the transported field and
    for the norm flown with D̃_U by :func:`transport_norm`), ``expm_multiply_rel``
    (relative difference of the two methods' coefficients), ``time_assemble``,
    ``time_expm``, ``time_expm_multiply`` (s).

    Arrays (for the largest N_D): ``vertices, faces, U, exact, ours, ours_norm``
    (scalar-flown norm), ``angle_error`` (m,), ``mask`` (the faces averaged),
    ``exact_wrong_sign`` (turned by +t x), and flow lines (NaN-joined, with
    ``*_faces``) ``lines_ours`` and ``lines_exact`` from ``n_lines`` seeds, and the
    transport at ``n_frames`` times evenly spaced in [0, t], ``frame_times`` (n,) and
    ``frames`` (n, m, 3) float32 (the interactive view's time slider).
    """
    check_vector_basis(basis)
    mesh = basis.mesh
    check_unit_sphere(mesh)
    t = check_time(t)
    if not (isinstance(scalar, str) and scalar == "basis"):
        basis = basis.with_scalar(scalar)
    U, exact = sphere_transport_reference(mesh, t)
    mask = np.linalg.norm(U, axis=1) > threshold
    normU = np.linalg.norm(U, axis=1)
    sizes = sorted({int(n) for n in sizes if int(n) <= basis.size})
    if not sizes:
        raise ValueError(f"no size in {sizes} fits the {basis.size}-field basis")
    rows, arrays = [], {}
    for nd in track(sizes, "Figure 6 N_D", info=lambda n: f"N_D = {n}"):
        b = basis.truncated(nd)
        t0 = time.perf_counter()
        C = nabla_u_matrix(b, U)
        t1 = time.perf_counter()
        a = b.coefficients(U)
        c_expm = sla.expm(t * C) @ a
        t2 = time.perf_counter()
        c_mult = spla.expm_multiply(t * C, a)
        t3 = time.perf_counter()
        ours = mesh.project_to_faces(b.field(c_expm))
        wrong = b.field(sla.expm(t * C.T) @ a)
        best = b.project(exact)
        ang = angle_between(ours, exact)
        norm_scalar = transport_norm(b, U, U, t)
        rows.append({
            "n_d": nd, "faces": mesh.n_faces,
            "n_scalar": 0 if b.n_scalar is None else int(b.n_scalar), "t": t,
            "angle_error": masked_mean(mesh, ang, mask),
            "angle_error_max": float(ang[mask].max()),
            "best_angle_error": masked_mean(mesh, angle_between(best, exact), mask),
            "angle_error_transposed": masked_mean(mesh, angle_between(wrong, exact), mask),
            "norm_ratio": l2_norm(mesh, ours) / l2_norm(mesh, U),
            "norm_error_vector": masked_mean(
                mesh, np.abs(np.linalg.norm(ours, axis=1) - normU), mask),
            "norm_error_scalar": masked_mean(mesh, np.abs(norm_scalar - normU), mask),
            "expm_multiply_rel": float(np.linalg.norm(c_mult - c_expm) / np.linalg.norm(c_expm)),
            "time_assemble": t1 - t0, "time_expm": t2 - t1, "time_expm_multiply": t3 - t2,
        })
        if nd == sizes[-1]:
            arrays = {"vertices": mesh.vertices, "faces": mesh.faces, "U": U,
                      "exact": exact, "ours": ours, "ours_norm": norm_scalar,
                      "angle_error": ang, "mask": mask,
                      "exact_wrong_sign": sphere_transport_reference(mesh, t, sign=-1.0)[1]}
            times = np.linspace(0.0, t, n_frames)
            coeffs = spla.expm_multiply(C, a, start=0.0, stop=t, num=n_frames, endpoint=True)
            arrays["frame_times"] = times
            arrays["frames"] = np.stack([mesh.project_to_faces(b.field(c))
                                         for c in coeffs]).astype(np.float32)
            seeds = seed_faces(mesh, n_lines, 0)
            for key, X in (("lines_ours", ours), ("lines_exact", exact)):
                arrays[key], arrays[key + "_faces"] = trace_both_ways(mesh, X, seeds, None, 150)
    return pd.DataFrame(rows), arrays


def scalar_basis_study(
    basis: VectorBasis,
    scalar: ScalarBasis,
    n_scalars: Sequence[int | None] = (50, 100, 200, None),
    t: float = 2 * np.pi,
    *,
    threshold: float = DEFAULT_NORM_THRESHOLD,
) -> pd.DataFrame:
    """Figure 6 at the full N_D of ``basis`` for several scalar-basis sizes N_f of
    the reduced operator (truncations of ``scalar``; None = full resolution). Rows:
    ``n_scalar`` (0 = full), ``angle_error``, ``norm_ratio``, ``skew_defect``
    (‖C + Cᵀ‖ / ‖C‖), ``max_real_eig`` (largest real part of C's eigenvalues)."""
    check_vector_basis(basis)
    mesh = basis.mesh
    U, exact = sphere_transport_reference(mesh, t)
    mask = np.linalg.norm(U, axis=1) > threshold
    rows = []
    for ns in n_scalars:
        if ns is not None and ns > scalar.size:
            continue
        b = basis.with_scalar(None if ns is None else scalar.truncated(int(ns)))
        C = nabla_u_matrix(b, U)
        ours = mesh.project_to_faces(b.field(sla.expm(t * C) @ b.coefficients(U)))
        rows.append({
            "n_d": basis.size, "n_scalar": 0 if ns is None else int(ns),
            "angle_error": masked_mean(mesh, angle_between(ours, exact), mask),
            "norm_ratio": l2_norm(mesh, ours) / l2_norm(mesh, U),
            "skew_defect": float(np.linalg.norm(C + C.T) / np.linalg.norm(C)),
            "max_real_eig": float(np.linalg.eigvals(C).real.max()),
        })
    return pd.DataFrame(rows)


# --------------------------------------------------------------------------- lemmas
def lemma_checks(
    basis: VectorBasis, U: NDArray[np.float64], *, null_rtol: float = 1e-2
) -> pd.DataFrame:
    """Lemma 4 and [U, U] = 0 in the basis, one row.

    * ``skew_defect`` = ‖C + Cᵀ‖_F / ‖C‖_F for C = ``nabla_u_matrix(basis, U)``:
      ≈ 0 when U is divergence-free (Lemma 4). ``max_real_eig``: the largest real
      part of C's eigenvalues relative to its spectral radius (≤ 0 for exact skew).
    * With B = ``lie_bracket_matrix(basis, U)`` and a = ``basis.coefficients(U)``:
      ``bracket_residual`` = ‖B a‖ / (σ_max ‖a‖) (0 when a is a singular vector of
      value 0), ``sigma_min_rel`` = σ_min / σ_max, ``alignment_min`` = |⟨v_min, â⟩|
      for the right singular vector v_min of σ_min, and — because a Killing field
      commutes with a whole family (f(x) U + g(x) ∇x on the sphere) — ``n_null``, the
      number of singular values below ``null_rtol`` σ_max, and ``alignment_null``,
      the norm of the projection of â on their right singular vectors (1 = a lies
      in the near-null space).
    """
    check_vector_basis(basis)
    U = basis.mesh.check_face_field(U, "U")
    C = nabla_u_matrix(basis, U)
    ev = np.linalg.eigvals(C)
    B = lie_bracket_matrix(basis, U)
    a = basis.coefficients(U)
    ahat = a / np.linalg.norm(a)
    _, s, Vt = np.linalg.svd(B)
    null = s < null_rtol * s[0]
    return pd.DataFrame([{
        "n_d": basis.size, "n_scalar": 0 if basis.n_scalar is None else int(basis.n_scalar),
        "skew_defect": float(np.linalg.norm(C + C.T) / np.linalg.norm(C)),
        "max_real_eig": float(ev.real.max() / np.abs(ev).max()),
        "bracket_residual": float(np.linalg.norm(B @ a) / (s[0] * np.linalg.norm(a))),
        "sigma_min_rel": float(s[-1] / s[0]),
        "alignment_min": float(abs(Vt[-1] @ ahat)),
        "n_null": int(null.sum()),
        "alignment_null": float(np.linalg.norm(Vt[null] @ ahat)),
    }])


# --------------------------------------------------------------------------- Figure 7
def principal_axis(mesh: Mesh) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """``(centroid (3,), unit axis (3,))``: the vertices' mean and the direction of
    their largest variance (the long axis of a scan)."""
    v = mesh.vertices
    c = v.mean(axis=0)
    _, vec = np.linalg.eigh(np.cov((v - c).T))
    return c, vec[:, -1]


def _unit_rms(mesh: Mesh, X: NDArray) -> NDArray[np.float64]:
    return X / np.sqrt(np.sum(mesh.face_areas * np.einsum("ij,ij->i", X, X)) / mesh.total_area)


def projected_rotation_field(mesh: Mesh, axis: Sequence[float] | None = None,
                             center: Sequence[float] | None = None) -> NDArray[np.float64]:
    """The rotation field ``(x - c) × axis`` at the barycenters projected onto the faces,
    scaled to unit RMS norm (default axis and center: :func:`principal_axis`). Not
    divergence-free on a general surface; its discrete flow lines merge at sinks.
    (m, 3)."""
    c0, a0 = principal_axis(mesh)
    c = c0 if center is None else np.asarray(center, dtype=np.float64)
    a = a0 if axis is None else np.asarray(axis, dtype=np.float64) / np.linalg.norm(axis)
    return _unit_rms(mesh, mesh.project_to_faces(np.cross(mesh.barycenters - c, a)))


def cogradient_field(mesh: Mesh, axis: Sequence[float] | None = None) -> NDArray[np.float64]:
    """``J ∇φ`` for the piecewise-linear height ``φ = ⟨x, axis⟩`` (default axis:
    :func:`principal_axis`): divergence-free, its flow lines are the level sets of
    φ (they never merge). Unit RMS norm, (m, 3)."""

    a = principal_axis(mesh)[1] if axis is None else np.asarray(axis, dtype=np.float64)
    phi = mesh.vertices @ a
    grad = np.einsum("fk,fkc->fc", phi[mesh.faces], barycentric_gradients(mesh))
    return _unit_rms(mesh, np.cross(mesh.face_normals, grad))


def transport_smoothness_experiment(
    basis: VectorBasis,
    U: NDArray[np.float64],
    t: float = 2 * np.pi,
    *,
    method: str = "expm",
    reference: NDArray[np.float64] | None = None,
    threshold: float = DEFAULT_NORM_THRESHOLD,
    n_lines: int = 150,
) -> tuple[pd.DataFrame, dict[str, NDArray]]:
    """Figure 7: ``Γ̃_{U,t}(U)`` on an irregular mesh and its smoothness.

    One row: ``faces, n_d, n_scalar, t``; :func:`face_variation` (intrinsic) of
    ``U``, of its projection ``U_proj`` on the basis, of the ``result``, and of the
    roughest field in the span (``basis_last``: the last basis field) as
    ``variation_*``; the ambient variations ``variation_U_ambient`` and
    ``variation_result_ambient``; ``norm_ratio`` (‖Γ̃U‖ / ‖U‖; not 1 when U is not
    divergence-free: the flow compresses area), ``skew_defect`` (‖C + Cᵀ‖ / ‖C‖),
    ``time`` (s). With an exact ``reference`` (m, 3) also ``variation_reference``
    and ``angle_error`` (area-weighted mean over faces with ``|U| > threshold ·
    max |U|``). Arrays: ``vertices, faces, U, result`` (and ``reference``), and
    ``n_lines`` flow lines of U and of the result, ``lines_U``, ``lines_result``
    (NaN-joined, with ``*_faces``). The row's ``sinks_U`` counts how many of U's
    ``half_lines`` (forward and backward from each seed) end in a sink: merging
    flow lines.
    """
    check_vector_basis(basis)
    mesh = basis.mesh
    U = mesh.check_face_field(U, "U")
    t = check_time(t)
    t0 = time.perf_counter()
    C = nabla_u_matrix(basis, U)
    result = mesh.project_to_faces(
        basis.field(transport_coefficients(C, basis.coefficients(U), t, method)))
    elapsed = time.perf_counter() - t0
    row = {
        "faces": mesh.n_faces, "n_d": basis.size,
        "n_scalar": 0 if basis.n_scalar is None else int(basis.n_scalar), "t": t,
        "variation_U": face_variation(mesh, U),
        "variation_U_proj": face_variation(mesh, basis.project(U)),
        "variation_result": face_variation(mesh, result),
        "variation_basis_last": face_variation(mesh, basis.fields[-1]),
        "variation_U_ambient": face_variation(mesh, U, intrinsic=False),
        "variation_result_ambient": face_variation(mesh, result, intrinsic=False),
        "norm_ratio": l2_norm(mesh, result) / l2_norm(mesh, U),
        "skew_defect": float(np.linalg.norm(C + C.T) / np.linalg.norm(C)),
        "time": elapsed,
    }
    arrays = {"vertices": mesh.vertices, "faces": mesh.faces, "U": U, "result": result}
    if reference is not None:
        reference = mesh.check_face_field(reference, "reference")
        nU = np.linalg.norm(U, axis=1)
        mask = nU > threshold * nU.max()
        row["variation_reference"] = face_variation(mesh, reference)
        row["angle_error"] = masked_mean(mesh, angle_between(result, reference), mask)
        arrays["reference"] = reference
    seeds = seed_faces(mesh, n_lines, 0)
    sinks = sum(r == "sink" for d in (1.0, -1.0)
                for r in trace(mesh, U, seeds, None, 300, direction=d).stops)
    row["sinks_U"] = int(sinks)
    row["half_lines"] = 2 * len(seeds)
    for key, X in (("lines_U", U), ("lines_result", result)):
        arrays[key], arrays[key + "_faces"] = trace_both_ways(mesh, X, seeds, None, 300)
    return pd.DataFrame([row]), arrays
