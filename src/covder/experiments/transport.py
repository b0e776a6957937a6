"""Parallel-transport experiments: the sphere against the exact transport (Figure 6),
the irregular sphere (Figure 7), the lemmas' checks and the smoothness of transported
fields on scans."""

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
    """Figure 6: ``Γ̃_{U,t}(U)`` on the unit sphere against the exact transport.

    For the first N_D fields of ``basis`` (N_D in ``sizes``; sizes above ``basis.size``
    are skipped), U = (0, z, -y).

    Parameters
    ----------
    basis : VectorBasis
        A basis on a unit-sphere mesh.
    sizes : sequence of int, optional
        The N_D.
    t : float, optional
        The transport time (2π: one turn).
    threshold : float, optional
        Faces with ``|U|`` above it are averaged.
    scalar : ScalarBasis, None or "basis", optional
        The reduced scalar basis of the operator (``"basis"``: ``basis.scalar``; None:
        full resolution).
    n_lines : int, optional
        Flow lines drawn.
    n_frames : int, optional
        Times in [0, t] of the saved frames (the interactive view's time slider).

    Returns
    -------
    rows : pandas.DataFrame
        One per N_D: ``n_d, faces, n_scalar`` (0 = full resolution), ``t``,
        ``angle_error`` (area-weighted mean angle in rad between ours and the exact answer
        over faces with ``|U| > threshold``), ``angle_error_max``, ``best_angle_error``
        (the same for ``basis.project(exact)``: what the basis can represent),
        ``angle_error_transposed`` (exponentiating the paper-convention matrix Cᵀ: the
        transposition mistake), ``norm_ratio`` (‖Γ̃U‖ / ‖U‖, L²), ``norm_error_vector`` and
        ``norm_error_scalar`` (area-weighted mean of ``| |Γ̃U| - |U| |`` over the same
        faces, for the norm of the transported field and for the norm flown with D̃_U by
        :func:`transport_norm`), ``expm_multiply_rel`` (relative difference of the two
        methods' coefficients), ``time_assemble``, ``time_expm``, ``time_expm_multiply``
        (s).
    arrays : dict of str to ndarray
        For the largest N_D: ``vertices, faces, U, exact, ours, ours_norm`` (scalar-flown
        norm), ``angle_error`` (m,), ``mask`` (the faces averaged), ``exact_wrong_sign``
        (turned by +t x), flow lines (NaN-joined, with ``*_faces``) ``lines_ours`` and
        ``lines_exact`` from ``n_lines`` seeds, and the transport at ``n_frames`` times
        evenly spaced in [0, t], ``frame_times`` (n,) and ``frames`` (n, m, 3) float32.

    Raises
    ------
    ValueError
        If no size fits the basis.

    Examples
    --------
    >>> import covder
    >>> from covder.experiments.transport import transport_sphere_experiment
    >>> basis = covder.VectorBasis(covder.shapes.icosphere(1), 16, n_scalar=20)
    >>> rows, arrays = transport_sphere_experiment(basis, (10, 16), n_lines=5, n_frames=3)
    >>> rows[["n_d", "n_scalar"]].values.tolist(), arrays["frames"].shape
    ([[10, 20], [16, 20]], (3, 80, 3))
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
      value 0), ``sigma_min_rel`` = σ_min / σ_max, ``alignment_min`` = ``|⟨v_min, â⟩|``
      for the right singular vector v_min of σ_min, and — because a Killing field
      commutes with a whole family (f(x) U + g(x) ∇x on the sphere) — ``n_null``, the
      number of singular values below ``null_rtol`` σ_max, and ``alignment_null``,
      the norm of the projection of â on their right singular vectors (1 = a lies
      in the near-null space).

    Parameters
    ----------
    basis : VectorBasis
        A reduced basis (with a scalar basis).
    U : (F, 3) ndarray
        The field.
    null_rtol : float, optional
        The near-null threshold relative to σ_max.

    Returns
    -------
    pandas.DataFrame
        One row: n_d, n_scalar and the measures above.

    Examples
    --------
    >>> import covder
    >>> from covder.experiments.transport import lemma_checks, projected_rotation_field
    >>> mesh = covder.shapes.icosphere(1)
    >>> U = projected_rotation_field(mesh, axis=(1, 0, 0), center=(0, 0, 0))
    >>> row = lemma_checks(covder.VectorBasis(mesh, 16, n_scalar=20), U)
    >>> int(row.loc[0, "n_d"]), bool(row.loc[0, "skew_defect"] < 0.1)
    (16, True)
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
    """The vertices' mean and the direction of their largest variance (a scan's long axis).

    Parameters
    ----------
    mesh : Mesh
        The surface.

    Returns
    -------
    centroid : (3,) ndarray
    axis : (3,) ndarray
        A unit vector (its sign is the eigensolver's).

    Examples
    --------
    >>> import numpy as np
    >>> import covder
    >>> from covder.experiments.transport import principal_axis
    >>> centroid, axis = principal_axis(covder.shapes.make("ellipsoid", 1))
    >>> np.abs(axis).round(3)  # the ellipsoid's longest semi-axis is along x
    array([1., 0., 0.])
    """
    v = mesh.vertices
    c = v.mean(axis=0)
    _, vec = np.linalg.eigh(np.cov((v - c).T))
    return c, vec[:, -1]


def _unit_rms(mesh: Mesh, X: NDArray) -> NDArray[np.float64]:
    return X / np.sqrt(np.sum(mesh.face_areas * np.einsum("ij,ij->i", X, X)) / mesh.total_area)


def projected_rotation_field(mesh: Mesh, axis: Sequence[float] | None = None,
                             center: Sequence[float] | None = None) -> NDArray[np.float64]:
    """The rotation field ``(x - c) × axis`` at the barycenters projected onto the faces.

    Scaled to unit RMS norm. Not divergence-free on a general surface; its discrete flow
    lines merge at sinks.

    Parameters
    ----------
    mesh : Mesh
        The surface (m faces).
    axis : (3,) sequence of float, optional
        The rotation axis (default: :func:`principal_axis`).
    center : (3,) sequence of float, optional
        A point on it (default: the vertices' centroid).

    Returns
    -------
    (m, 3) ndarray
        A tangent face field.

    Examples
    --------
    >>> import numpy as np
    >>> import covder
    >>> from covder.experiments.transport import projected_rotation_field
    >>> mesh = covder.shapes.icosphere(1)
    >>> U = projected_rotation_field(mesh, axis=(0, 0, 1), center=(0, 0, 0))
    >>> U.shape, round(float(np.sqrt(np.sum(mesh.face_areas[:, None] * U**2) / mesh.total_area)), 6)
    ((80, 3), 1.0)
    """
    c0, a0 = principal_axis(mesh)
    c = c0 if center is None else np.asarray(center, dtype=np.float64)
    a = a0 if axis is None else np.asarray(axis, dtype=np.float64) / np.linalg.norm(axis)
    return _unit_rms(mesh, mesh.project_to_faces(np.cross(mesh.barycenters - c, a)))


def cogradient_field(mesh: Mesh, axis: Sequence[float] | None = None) -> NDArray[np.float64]:
    """``J ∇φ`` for the piecewise-linear height ``φ = ⟨x, axis⟩``.

    Divergence-free, its flow lines are the level sets of φ (they never merge). Unit RMS
    norm.

    Parameters
    ----------
    mesh : Mesh
        The surface (m faces).
    axis : (3,) sequence of float, optional
        The height's direction (default: :func:`principal_axis`).

    Returns
    -------
    (m, 3) ndarray
        A tangent face field.

    Examples
    --------
    >>> import numpy as np
    >>> import covder
    >>> from covder.experiments.transport import cogradient_field
    >>> mesh = covder.shapes.icosphere(1)
    >>> W = cogradient_field(mesh, axis=(0, 0, 1))
    >>> W.shape, bool(np.allclose(W[:, 2], 0))  # turning about z: horizontal
    ((80, 3), True)
    """

    a = principal_axis(mesh)[1] if axis is None else np.asarray(axis, dtype=np.float64)
    phi = mesh.vertices @ a
    grad = np.einsum("fk,fkc->fc", phi[mesh.faces], barycentric_gradients(mesh))
    return _unit_rms(mesh, np.cross(mesh.face_normals, grad))


def _hinge_angles(mesh: Mesh, frames: NDArray[np.float64]) -> NDArray[np.float64]:
    """(E,) angle α_e of the discrete Levi-Civita connection across each interior edge
    e with faces (f, g) = ``edge_faces[e]``: the hinge map (rotation about the shared
    edge that unfolds g onto f's plane) takes g's first frame vector to the direction
    α_e in f's frame, so a vector at angle φ in g's frame has angle φ + α_e in f's
    (NaN on boundary edges). ``frames`` (m, 3, 2): orthonormal face frames."""
    ef = mesh.edge_faces
    out = np.full(mesh.n_edges, np.nan)
    keep = np.all(ef >= 0, axis=1)
    f, g = ef[keep, 0], ef[keep, 1]
    e = mesh.edges[keep]
    d = mesh.vertices[e[:, 1]] - mesh.vertices[e[:, 0]]
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    X = _hinge(d, mesh.face_normals[f], mesh.face_normals[g], frames[g, :, 0])
    out[keep] = np.arctan2(np.einsum("ij,ij->i", X, frames[f, :, 1]),
                           np.einsum("ij,ij->i", X, frames[f, :, 0]))
    return out


def _hinge(d: NDArray, nf: NDArray, ng: NDArray, X: NDArray) -> NDArray[np.float64]:
    """Rotate the vectors X (n, 3) about the unit axes d by the angle taking the
    normals ng onto nf (Rodrigues)."""
    cos = np.einsum("ij,ij->i", nf, ng)[:, None]
    sin = np.einsum("ij,ij->i", d, np.cross(ng, nf))[:, None]
    return X * cos + np.cross(d, X) * sin + d * np.einsum("ij,ij->i", d, X)[:, None] * (1 - cos)


def flow_line_transport(
    mesh: Mesh, U: NDArray[np.float64], V: NDArray[np.float64], t: float,
    *, max_steps: int = 1000,
) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """The classical flow-line transport ``Γ_{U,t}(V)`` that eq. 12 avoids.

    Section 4.3; Polthier and Schmies 1998: from each face's barycenter p the discrete
    flow line of U is traced for time t (:func:`covder.core.flowlines.trace`, straight in
    each face), and V at its end is carried back to p face by face with the discrete
    Levi-Civita connection of the mesh (the hinge map across each edge crossed; a
    crossing through a vertex takes the smallest rotation between the two planes).

    A line that stops early (a sink where discrete lines merge, a zero, a vertex loop,
    or ``max_steps`` faces crossed: the tracer holds (faces, max_steps) arrays) carries V
    from where it stopped: the flow-line method has no answer there. Exact on a
    polyhedral surface along the traced lines.

    Parameters
    ----------
    mesh : Mesh
        The surface (m faces).
    U : (m, 3) ndarray
        The flow's field.
    V : (m, 3) ndarray
        The field transported.
    t : float
        The flow time.
    max_steps : int, optional
        Faces a line may cross.

    Returns
    -------
    field : (m, 3) ndarray
        The transported field.
    full : (m,) bool ndarray
        The faces whose line ran the full time t.

    Examples
    --------
    >>> import covder
    >>> from covder.experiments.transport import cogradient_field, flow_line_transport
    >>> mesh = covder.shapes.icosphere(1)
    >>> W = cogradient_field(mesh, axis=(0, 0, 1))
    >>> field, full = flow_line_transport(mesh, W, W, 0.5)
    >>> field.shape, bool(full.all())
    ((80, 3), True)
    """
    from scipy.sparse import coo_matrix

    U = mesh.check_face_field(U, "U")
    V = mesh.check_face_field(V, "V")
    t = check_time(t)
    n = mesh.face_normals
    b1 = mesh.vertices[mesh.faces[:, 1]] - mesh.vertices[mesh.faces[:, 0]]
    b1 /= np.linalg.norm(b1, axis=1, keepdims=True)
    frames = np.stack([b1, np.cross(n, b1)], axis=2)
    alpha = _hinge_angles(mesh, frames)
    ef = mesh.edge_faces
    inner = np.flatnonzero(np.all(ef >= 0, axis=1))
    # (f, g) -> signed edge index + 1: +e where f = edge_faces[e, 0], -e for (g, f)
    lookup = coo_matrix(
        (np.r_[inner + 1, -(inner + 1)], (np.r_[ef[inner, 0], ef[inner, 1]],
                                           np.r_[ef[inner, 1], ef[inner, 0]])),
        shape=(mesh.n_faces, mesh.n_faces)).tocsr()
    lines = trace(mesh, U, np.arange(mesh.n_faces), None, max_steps, max_time=t)
    seqs = []
    for i in range(len(lines)):
        fs = lines.point_faces(i)
        seqs.append(fs[np.r_[True, fs[1:] != fs[:-1]]])
    start = np.cumsum([0] + [len(q) for q in seqs])
    allf = np.concatenate(seqs)
    a, b = allf[:-1], allf[1:]
    same_line = np.ones(a.size, dtype=bool)
    same_line[start[1:-1] - 1] = False  # no step from one line's end to the next's seed
    a, b = a[same_line], b[same_line]
    code = np.asarray(lookup[a, b]).ravel()
    step = np.zeros(a.size)
    hit = code != 0
    step[hit] = np.sign(code[hit]) * alpha[np.abs(code[hit]) - 1]
    for k in np.flatnonzero(~hit):  # through a vertex: the smallest rotation ng -> nf
        f, g = a[k], b[k]
        ax = np.cross(n[g], n[f])
        s = np.linalg.norm(ax)
        Xg = frames[g, :, 0]
        X = Xg if s < 1e-14 else _hinge((ax / s)[None], n[f][None], n[g][None], Xg[None])[0]
        step[k] = np.arctan2(X @ frames[f, :, 1], X @ frames[f, :, 0])
    owner = np.repeat(np.arange(len(seqs)), [len(q) - 1 for q in seqs])
    total = np.bincount(owner, weights=step, minlength=len(seqs))
    last = allf[start[1:] - 1]
    Vl = V[last]
    phi = np.arctan2(np.einsum("ij,ij->i", Vl, frames[last, :, 1]),
                     np.einsum("ij,ij->i", Vl, frames[last, :, 0])) + total
    r = np.linalg.norm(Vl, axis=1)
    out = r[:, None] * (np.cos(phi)[:, None] * frames[:, :, 0]
                        + np.sin(phi)[:, None] * frames[:, :, 1])
    full = np.array([s == "time" for s in lines.stops])
    return out, full


def transport_smoothness_experiment(
    basis: VectorBasis,
    U: NDArray[np.float64],
    t: float = 2 * np.pi,
    *,
    sizes: Sequence[int] = (50, 100, 200),
    method: str = "expm",
    reference: NDArray[np.float64] | None = None,
    threshold: float = DEFAULT_NORM_THRESHOLD,
    n_lines: int = 150,
) -> tuple[pd.DataFrame, dict[str, NDArray]]:
    """Figure 7: ``Γ̃_{U,t}(U)`` on an irregular mesh and its smoothness.

    Against the flow-line transport it replaces (:func:`flow_line_transport`).

    Parameters
    ----------
    basis : VectorBasis
        The basis (the last N_D is its size).
    U : (m, 3) ndarray
        The field transported along itself.
    t : float, optional
        The transport time.
    sizes : sequence of int, optional
        The smaller N_D (those that fit).
    method : str, optional
        The exponential's method ("expm").
    reference : (m, 3) ndarray, optional
        An exact answer.
    threshold : float, optional
        Faces with ``|U| > threshold · max |U|`` are compared.
    n_lines : int, optional
        Flow lines drawn.

    Returns
    -------
    rows : pandas.DataFrame
        One per N_D (``sizes`` that fit, then ``basis.size``; the figure draws the last):
        ``faces, n_d, n_scalar, t``; :func:`face_variation` (intrinsic) of ``U``, of its
        projection ``U_proj``, of the ``result`` exp(t∇̃_U)U, of the result with its norm
        flown separately by D̃_U (:func:`transport_norm`, Section 4.3:
        ``result_norm_flown``), of the roughest field in the span (``basis_last``), of
        the flow-line transport (``flow_reference``) and of its best approximation in the
        span (``flow_reference_projected``) as ``variation_*``; the ambient variations
        ``variation_U_ambient`` and ``variation_result_ambient``; ``norm_ratio`` (‖Γ̃U‖ /
        ‖U‖; not 1 when U is not divergence-free: the flow compresses area),
        ``skew_defect`` (‖C + Cᵀ‖ / ‖C‖), ``high_share`` (share of the result's norm in
        the fields above U's span), ``time`` (s). Against the flow-line transport, on the
        faces whose line ran the full time and where ``|U| > threshold · max |U|``:
        ``angle_to_flow_reference`` (``|U|``-weighted mean angle, rad; the same for its
        projection: ``angle_flow_reference_projected``, what the span can hold),
        ``norm_error`` and ``norm_error_flown`` (mean ``| |X| - |ref| |`` over mean ``|U|``
        of the result and of the scalar-flown norm), and ``flow_reference_stopped``
        (fraction of faces whose line stopped early: merged into a sink). With an exact
        ``reference`` also ``variation_reference`` and ``angle_error``. ``sinks_U``
        counts how many of U's ``half_lines`` (forward and backward from each seed) end
        in a sink: merging flow lines.
    arrays : dict of str to ndarray
        Largest N_D: ``vertices, faces, U, result, result_norm_flown, flow_reference,
        flow_reference_full`` (and ``reference``), and ``n_lines`` flow lines of U and
        of the result, ``lines_U``, ``lines_result`` (NaN-joined, with ``*_faces``), and
        ``sinks_U_points`` (s, 3), where U's lines end in a sink.

    Examples
    --------
    >>> import covder
    >>> from covder.experiments.transport import (projected_rotation_field,
    ...                                          transport_smoothness_experiment)
    >>> mesh = covder.shapes.icosphere(1)
    >>> basis = covder.VectorBasis(mesh, 16, n_scalar=20)
    >>> U = projected_rotation_field(mesh, (0, 0, 1), (0.9, 0, 0))  # lines merge at sinks
    >>> rows, arrays = transport_smoothness_experiment(basis, U, 0.5, sizes=(10,), n_lines=5)
    >>> rows["n_d"].tolist(), arrays["result"].shape
    ([10, 16], (80, 3))
    """
    check_vector_basis(basis)
    mesh = basis.mesh
    U = mesh.check_face_field(U, "U")
    t = check_time(t)
    nU = np.linalg.norm(U, axis=1)
    a_full = basis.coefficients(U)
    tail = np.sqrt(np.cumsum(a_full[::-1] ** 2))[::-1]
    n_U = int(np.argmax(tail <= 1e-8 * np.linalg.norm(a_full))) or basis.size
    flow, full = flow_line_transport(mesh, U, U, t)
    on = full & (nU > threshold * nU.max())
    w = mesh.face_areas * nU * on

    def wmean(x: NDArray) -> float:
        return float(np.sum(w * x) / np.sum(w))

    def norm_error(X: NDArray) -> float:
        return float(np.sum(mesh.face_areas * on * np.abs(X - np.linalg.norm(flow, axis=1)))
                     / np.sum(mesh.face_areas * on * nU))

    seeds = seed_faces(mesh, n_lines, 0)
    halves = [trace(mesh, U, seeds, None, 300, direction=d) for d in (1.0, -1.0)]
    ends = [h.lines[i][-1] for h in halves for i, r in enumerate(h.stops) if r == "sink"]
    sinks = len(ends)
    rows, arrays = [], {"sinks_U_points": np.reshape(ends, (-1, 3))}
    for nd in sorted({int(n) for n in sizes if int(n) < basis.size} | {basis.size}):
        b = basis.truncated(nd)
        t0 = time.perf_counter()
        C = nabla_u_matrix(b, U)
        c = transport_coefficients(C, b.coefficients(U), t, method)
        result = mesh.project_to_faces(b.field(c))
        elapsed = time.perf_counter() - t0
        flown = transport_norm(b, U, U, t, method)
        direction = result / np.maximum(np.linalg.norm(result, axis=1), 1e-300)[:, None]
        result_flown = direction * flown[:, None]
        flow_proj = b.project(flow)
        row = {
            "faces": mesh.n_faces, "n_d": nd,
            "n_scalar": 0 if b.n_scalar is None else int(b.n_scalar), "t": t,
            "variation_U": face_variation(mesh, U),
            "variation_U_proj": face_variation(mesh, b.project(U)),
            "variation_result": face_variation(mesh, result),
            "variation_result_norm_flown": face_variation(mesh, result_flown),
            "variation_basis_last": face_variation(mesh, b.fields[-1]),
            "variation_flow_reference": face_variation(mesh, flow),
            "variation_flow_reference_projected": face_variation(mesh, flow_proj),
            "variation_U_ambient": face_variation(mesh, U, intrinsic=False),
            "variation_result_ambient": face_variation(mesh, result, intrinsic=False),
            "norm_ratio": l2_norm(mesh, result) / l2_norm(mesh, U),
            "skew_defect": float(np.linalg.norm(C + C.T) / np.linalg.norm(C)),
            "high_share": float(np.linalg.norm(c[n_U:]) / np.linalg.norm(c)),
            "angle_to_flow_reference": wmean(angle_between(result, flow)),
            "angle_flow_reference_projected": wmean(angle_between(flow_proj, flow)),
            "norm_error": norm_error(np.linalg.norm(result, axis=1)),
            "norm_error_flown": norm_error(flown),
            "flow_reference_stopped": float(1.0 - full.mean()),
            "time": elapsed,
            "sinks_U": int(sinks), "half_lines": 2 * len(seeds),
        }
        if reference is not None:
            reference = mesh.check_face_field(reference, "reference")
            mask = nU > threshold * nU.max()
            row["variation_reference"] = face_variation(mesh, reference)
            row["angle_error"] = masked_mean(mesh, angle_between(result, reference), mask)
            nref = np.linalg.norm(reference, axis=1)
            row["norm_error_exact"] = masked_mean(
                mesh, np.abs(np.linalg.norm(result, axis=1) - nref), mask)
            row["norm_error_flown_exact"] = masked_mean(mesh, np.abs(flown - nref), mask)
            arrays["reference"] = reference
        rows.append(row)
        arrays.update(vertices=mesh.vertices, faces=mesh.faces, U=U, result=result,
                      result_norm_flown=result_flown, flow_reference=flow,
                      flow_reference_full=full)
    for key, X in (("lines_U", U), ("lines_result", arrays["result"])):
        arrays[key], arrays[key + "_faces"] = trace_both_ways(mesh, X, seeds, None, 300)
    return pd.DataFrame(rows), arrays
