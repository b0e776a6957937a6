"""Open surfaces (beyond the paper; issue 15): the bases with boundary conditions, the
transport, the design energies and the fluids with a wall, measured against analytic
answers on a hemisphere (octasphere and jittered), a flat disk and an annulus, and
run on pymeshlab's open bunny scan (five holes).

One function per surface kind returns a table row (a dict; NaN where a quantity does
not apply) and the arrays the figure draws: :func:`open_surface_experiment`.
Conventions of the rows (all dimensionless but for the times and energies):

* ``neumann_error`` / ``dirichlet_error``: largest relative eigenvalue error of the
  scalar bases (hemisphere: ℓ(ℓ + 1) for ℓ ≤ 3 with multiplicities ℓ + 1 / ℓ; disk:
  the squared Bessel zeros ``j'_{m,k}`` / ``j_{m,k}`` below 15); the peers' cotan
  Laplacians (natural condition) as ``neumann_error_<peer>``.
* ``transport_*``: Γ̃_{U,t}U of the axial rotation against the sphere's holonomy
  (:func:`covder.analytic.sphere_transport_reference`), mean angle (rad) over faces
  with ``|U| > 0.1``, the basis's best approximation, and the L² norm ratio; on the scan
  U is its most Killing field, with no exact answer: the face-to-face variation of the
  result and its norm ratio.
* ``connection_error_*``: the tangential connection Laplacian's first 15 eigenvalues
  against the sphere's even fields' 1, 5, 11 (multiplicities 3, 5, 7), with the
  Bochner form (boundary turning angles) and with the pointwise reduced Jacobian.
* ``steady_residual`` / ``steady_residual_closed``: the axial rotation's Euler residual
  with the wall, and on the closed octasphere of the same level.
* ``*_boundary_normal``: ``∮⟨V, ν⟩² ds`` of the scan's smoothest field without and
  with the alignment term (weight ``scan_alignment``), ``aligned_energy`` the latter's
  Dirichlet energy.
* ``energy_drift_*``: ``max |E(t)/E(0) − 1|`` of a random divergence-free state of RMS
  speed 1 (exponential-skew and RK45);
  ``wall_flux``: the flow's largest normal component on the boundary edges over ``|U|``.
"""

from __future__ import annotations

import time

import numpy as np
import pandas as pd
from numpy.typing import NDArray

from covder import shapes
from covder.apps import design
from covder.apps.fluids import (
    CurlProjection,
    FluidModel,
    killing_field,
    simulate,
    steady_state_residual,
)
from covder.apps.transport import face_variation, parallel_transport
from covder.core.dec import triangulation_quality
from covder.core.flowlines import seed_faces, trace_both_ways
from covder.core.measures import angle_between, wall_flux
from covder.core.mesh import Mesh
from covder.experiments.peers import lagrange_laplace_spectrum, potpourri3d_laplace_spectrum
from covder.reduced.basis import ScalarBasis, VectorBasis
from covder.shapes.analytic import sphere_transport_reference

__all__ = ["OPEN_SURFACES", "open_surface", "open_surface_experiment", "wall_flux"]

#: the surfaces of the experiment (rows of ``results/tables/open_surfaces.csv``)
OPEN_SURFACES = shapes.OPEN_SHAPES

#: the squared Bessel zeros below 15 of the unit disk: Neumann j'_{1,1} (x2), j'_{2,1}
#: (x2), j'_{0,1}; Dirichlet j_{0,1}, j_{1,1} (x2)
_DISK_NEUMANN = np.array([1.84118378, 1.84118378, 3.05423693, 3.05423693, 3.83170597]) ** 2
_DISK_DIRICHLET = np.array([2.40482556, 3.83170597, 3.83170597]) ** 2


def open_surface(name: str, level: int = 6, jitter: float = 0.3, around: int = 256,
                 seed: int = 0) -> Mesh:
    """The mesh of one of :data:`OPEN_SURFACES`.

    Parameters
    ----------
    name : str
        A name of :data:`OPEN_SURFACES` (hemisphere, jittered_hemisphere, disk, annulus or
        an open scan).
    level : int, optional
        The hemisphere's and disk's level: ``4 * 4**level`` faces.
    jitter : float, optional
        The jittered hemisphere's tangential jitter (fraction of the edge length).
    around : int, optional
        The annulus's ring size.
    seed : int, optional
        The jitter's seed.

    Returns
    -------
    Mesh
        An open mesh.

    Raises
    ------
    ValueError
        If ``name`` is not an open surface.

    Examples
    --------
    >>> from covder.experiments.open_surfaces import open_surface
    >>> mesh = open_surface("hemisphere", level=1)
    >>> mesh.n_faces, len(mesh.boundary_loops)
    (16, 1)
    """
    if name in OPEN_SURFACES:
        extra = {"jittered_hemisphere": {"jitter": jitter}, "annulus": {"around": around}}
        return shapes.make(name, level, seed=seed, **extra.get(name, {}))
    raise ValueError(f"unknown open surface {name!r}; choose one of {', '.join(OPEN_SURFACES)}")


def _max_rel(values: NDArray, ref: NDArray) -> float:
    return float(np.max(np.abs(np.asarray(values)[: ref.size] - ref) / ref))


class _Bases:
    """One Neumann and one Dirichlet scalar basis and one vector basis per mesh, of the
    largest sizes the surface's checks need; every check takes truncations (the spans
    are nested), so no eigenproblem is solved twice."""

    def __init__(self, mesh: Mesh, scalar: int, dirichlet: int, vector: int) -> None:
        self.mesh = mesh
        n_inner = int(np.sum(~mesh.boundary_vertex_mask))
        self._neumann = ScalarBasis(mesh, min(scalar, mesh.n_vertices))
        self._dirichlet = (ScalarBasis(mesh, min(dirichlet, n_inner), boundary="dirichlet")
                           if dirichlet else None)
        # the vector basis's Neumann potentials come from the scalar basis
        self._vector = VectorBasis(mesh, vector, scalar=self._neumann)

    def scalar(self, n: int) -> ScalarBasis:
        return self._neumann.truncated(min(n, self._neumann.size))

    def dirichlet(self, n: int) -> ScalarBasis:
        return self._dirichlet.truncated(min(n, self._dirichlet.size))

    def vector(self, k: int, n_scalar: int | None) -> VectorBasis:
        return self._vector.truncated(k).with_scalar(
            None if n_scalar is None else self.scalar(n_scalar))


def _references(kind: str) -> tuple[NDArray, NDArray]:
    if kind == "disk":
        return _DISK_NEUMANN, _DISK_DIRICHLET
    return np.repeat([2.0, 6.0, 12.0], [2, 3, 4]), np.repeat([2.0, 6.0, 12.0], [1, 2, 3])


def _spectra(bases: _Bases, kind: str, peers: bool) -> dict:
    ref_n, ref_d = _references(kind)
    sn = bases.scalar(ref_n.size + 1)
    sd = bases.dirichlet(ref_d.size)
    row = {"neumann_error": _max_rel(sn.eigenvalues[1:], ref_n),
           "dirichlet_error": _max_rel(sd.eigenvalues, ref_d)}
    if peers:  # their cotan Laplacians have the natural (Neumann) condition too

        for fn in (potpourri3d_laplace_spectrum, lagrange_laplace_spectrum):
            spec = fn(bases.mesh, ref_n.size + 1)
            row[f"neumann_error_{spec.name}"] = _max_rel(spec.eigenvalues[1:], ref_n)
    return row


def _fluid(bases: _Bases, cfg: dict) -> tuple[dict, dict]:
    mesh = bases.mesh
    n = int(cfg["fluid_n_scalar"])
    model = FluidModel.build(bases.vector(int(cfg["fluid_n_vector"]), n),
                             stream=bases.dirichlet(n))
    Q = model.subspace
    a0 = Q @ np.random.default_rng(int(cfg["seed"])).normal(size=Q.shape[1])
    a0 *= np.sqrt(mesh.total_area) / np.linalg.norm(a0)  # RMS speed 1
    row: dict = {"fluid_subspace": Q.shape[1]}
    keep = {}
    for method, tag in (("exponential-skew", "skew"), ("RK45", "rk45")):
        sim = simulate(model, a0, float(cfg["fluid_t_end"]), 11, method,
                       time_step=float(cfg["fluid_time_step"]))
        e = sim.diagnostics["energy_ratio"].to_numpy()
        row[f"energy_drift_{tag}"] = float(np.abs(e - 1).max())
        if tag == "skew":
            U = model.velocity(sim.coefficients[-1])
            row["wall_flux"] = wall_flux(mesh, U)
            keep = {"fluid_velocity": U, "fluid_vorticity": model.vorticity(sim.coefficients[-1])}
    return row, keep


def _norm_ratio(mesh: Mesh, X: NDArray, Y: NDArray) -> float:
    """‖X‖ / ‖Y‖ (L²)."""
    a = mesh.face_areas
    return float(np.sqrt(np.sum(a * np.sum(X**2, 1)) / np.sum(a * np.sum(Y**2, 1))))


def _hemisphere(bases: _Bases, level: int, cfg: dict, peers: bool) -> tuple[dict, dict]:
    mesh = bases.mesh
    row = _spectra(bases, "hemisphere", peers)
    # transport of the axial rotation (the sphere's holonomy)
    vb = bases.vector(int(cfg["n_vector"]), int(cfg["n_scalar"]))
    t = float(cfg["transport_time"])
    U, exact = sphere_transport_reference(mesh, t, axis=(0.0, 0.0, 1.0))
    ours = mesh.project_to_faces(parallel_transport(vb, U, U, t))
    mask = np.linalg.norm(U, axis=1) > 0.1
    w = mesh.face_areas * mask
    ang = angle_between(ours, exact)
    row["transport_error"] = float(np.sum(w * ang) / w.sum())
    row["transport_best"] = float(np.sum(w * angle_between(vb.project(exact), exact)) / w.sum())
    row["transport_norm_ratio"] = _norm_ratio(mesh, ours, U)
    # Killing: the axial rotation against a random field, and the most Killing field
    dv = bases.vector(int(cfg["design_n_vector"]), int(cfg["design_n_scalar"]))
    E = design.energy_matrices(dv)
    rotation = killing_field(mesh, (0.0, 0.0, 1.0))
    a = dv.coefficients(rotation)
    a /= np.linalg.norm(a)
    r = np.random.default_rng(0).normal(size=dv.size)
    r /= np.linalg.norm(r)
    row["killing_ratio"] = float((a @ E.killing @ a) / (r @ E.killing @ r))
    F, _ = design.killing_fields(dv, 1, energies=E)
    c = dv.coefficients(F[0])
    row["killing_alignment"] = float(abs(c @ a) / np.linalg.norm(c))
    # the tangential connection spectrum: Bochner (boundary turning angles) and pointwise
    ref = np.repeat([1.0, 5.0, 11.0], [3, 5, 7])
    row["connection_error_bochner"] = _max_rel(
        np.linalg.eigvalsh(design.bochner_energy_matrices(dv.with_scalar(None)).dirichlet), ref)
    row["connection_error_pointwise"] = _max_rel(np.linalg.eigvalsh(E.dirichlet), ref)
    if peers:
        from covder.experiments.peers import (
            lagrange_connection_spectrum,
            potpourri3d_connection_spectrum,
        )

        # free (natural) boundary: another problem, its first eigenvalue for reference
        row["peer_first_potpourri3d"] = float(potpourri3d_connection_spectrum(mesh, 2)
                                              .eigenvalues[0])
        row["peer_first_lagrange"] = float(lagrange_connection_spectrum(mesh, 2).eigenvalues[0])
    # the axial rotation is a steady Euler flow with the wall
    n = int(cfg["fluid_n_scalar"])
    row["steady_residual"] = steady_state_residual(
        CurlProjection(bases.scalar(n), stream=bases.dirichlet(n)), rotation)
    closed = shapes.octasphere(level)
    row["steady_residual_closed"] = steady_state_residual(
        CurlProjection(ScalarBasis(closed, n)), killing_field(closed, (0.0, 0.0, 1.0)))
    return row, {"transport_angle_error": ang, "transport_mask": mask}


def _annulus(bases: _Bases) -> dict:
    """The tangential harmonic field against e_θ / r (|correlation|)."""
    mesh = bases.mesh
    vb = bases.vector(4, None)
    x = mesh.barycenters
    r2 = x[:, 0] ** 2 + x[:, 1] ** 2
    ref = np.stack([-x[:, 1], x[:, 0], np.zeros_like(r2)], 1) / r2[:, None]
    ref /= np.sqrt(np.sum(mesh.face_areas * np.sum(ref**2, 1)))
    h = vb.fields[np.flatnonzero(vb.kinds == 2)[0]]
    return {"harmonic_correlation": float(abs(np.sum(mesh.face_areas * np.sum(h * ref, 1))))}


def _scan(bases: _Bases, cfg: dict) -> tuple[dict, dict]:
    """Design (smoothest, Killing, as-gradient; pointwise energies) and the transport of
    the most Killing field along itself, with their face-to-face variation."""

    mesh = bases.mesh
    dv = bases.vector(int(cfg["design_n_vector"]), int(cfg["design_n_scalar"]))
    E = design.energy_matrices(dv)
    row: dict = {}
    fields = {}
    for name, fn in (("smoothest", design.smoothest_fields),
                     ("killing", design.killing_fields),
                     ("as_gradient", design.as_gradient_fields)):
        F, val = fn(dv, 1, energies=E)
        row[f"{name}_energy"] = float(val[0])
        row[f"{name}_variation"] = face_variation(mesh, F[0])
        fields[name] = F[0]
    # the optional alignment to the boundary (∮⟨V, ν⟩² added with weight scan_alignment)
    B = design.boundary_alignment_matrix(dv)
    a = dv.coefficients(fields["smoothest"])
    row["smoothest_boundary_normal"] = float(a @ B @ a)
    F, _ = design.smoothest_fields(dv, 1, energies=E, alignment=float(cfg["scan_alignment"]))
    a = dv.coefficients(F[0])
    row["aligned_energy"] = float(a @ E.dirichlet @ a)
    row["aligned_boundary_normal"] = float(a @ B @ a)
    U = fields["killing"]
    out = parallel_transport(dv, U, U, float(cfg["scan_transport_time"]))
    row["transport_variation"] = face_variation(mesh, out)
    row["transport_norm_ratio"] = _norm_ratio(mesh, out, U)
    seeds = seed_faces(mesh, 150, 0)
    arrays = {}
    for name in ("smoothest", "killing"):
        arrays[f"field_{name}"] = fields[name]
        arrays[f"lines_{name}"], arrays[f"line_faces_{name}"] = trace_both_ways(
            mesh, fields[name], seeds, None, 120)
    return row, arrays


def _sizes(name: str, cfg: dict) -> tuple[int, int, int]:
    """(Neumann N, Dirichlet N, N_D) the checks of surface ``name`` need."""
    nf, kf = int(cfg["fluid_n_scalar"]), int(cfg["fluid_n_vector"])
    if name in ("hemisphere", "jittered_hemisphere"):
        return (max(nf, int(cfg["n_scalar"]), int(cfg["design_n_scalar"]), 10), max(nf, 9),
                max(kf, int(cfg["n_vector"]), int(cfg["design_n_vector"])))
    if name == "disk":
        return max(nf, 6), max(nf, 3), kf
    if name == "annulus":
        return nf, nf, max(kf, 4)
    return max(nf, int(cfg["design_n_scalar"])), nf, max(kf, int(cfg["design_n_vector"]))


def open_surface_experiment(name: str, cfg: dict, *, peers: bool = True,
                            mesh: Mesh | None = None
                            ) -> tuple[pd.DataFrame, dict[str, NDArray]]:
    """The row of one open surface (module docstring) and its arrays.

    Parameters
    ----------
    name : str
        A name of :data:`OPEN_SURFACES` (with ``mesh``: any name for the row).
    cfg : dict
        ``level``, ``jitter``, ``annulus_around``, ``n_vector`` / ``n_scalar``
        (transport), ``transport_time``, ``design_n_vector`` / ``design_n_scalar``,
        ``fluid_n_vector`` / ``fluid_n_scalar``, ``fluid_t_end``, ``fluid_time_step``,
        ``scan_transport_time``, ``scan_alignment`` and ``seed`` (``config/config.yaml``,
        ``open_surfaces``).
    peers : bool, optional
        Whether to run lagrange and potpourri3d beside covder (their packages needed).
    mesh : Mesh, optional
        Run on this open mesh instead (a user's scan, named ``name``): the scan's
        checks, never the analytic ones.

    Returns
    -------
    row : pandas.DataFrame
        One row: surface, faces, vertices, loops, genus, boundary_length,
        obtuse_fraction, the eigenvalue errors, the fluid's measures, …
    arrays : dict of str to ndarray
        The mesh, its boundary loops (NaN-separated closed polylines), the fluid run's
        final velocity and vorticity, and the surface's own fields (hemisphere: the
        transport's angle error; scan: the smoothest and most Killing fields with flow
        lines).

    Raises
    ------
    ValueError
        If ``name`` is not an open surface.

    Examples
    --------
    >>> from covder.experiments.open_surfaces import open_surface_experiment
    >>> cfg = dict(level=2, jitter=0.3, annulus_around=16, n_vector=8, n_scalar=8,
    ...            transport_time=1.0, design_n_vector=6, design_n_scalar=8,
    ...            fluid_n_vector=6, fluid_n_scalar=8, fluid_t_end=0.1,
    ...            fluid_time_step=0.05, scan_transport_time=0.5, scan_alignment=1.0, seed=0)
    >>> row, arrays = open_surface_experiment("disk", cfg, peers=False)
    >>> row.loc[0, "surface"], int(row.loc[0, "faces"]), int(row.loc[0, "loops"])
    ('disk', 64, 1)
    >>> sorted(arrays)
    ['faces', 'fluid_velocity', 'fluid_vorticity', 'loops', 'vertices']
    """
    t0 = time.perf_counter()
    analytic = mesh is None
    if analytic:
        mesh = open_surface(name, int(cfg["level"]), float(cfg["jitter"]),
                            int(cfg["annulus_around"]), int(cfg["seed"]))

    q = triangulation_quality(mesh)
    row: dict = {"surface": name, "faces": mesh.n_faces, "vertices": mesh.n_vertices,
                 "loops": len(mesh.boundary_loops), "genus": mesh.genus,
                 "boundary_length": float(mesh.boundary_loop_lengths().sum()),
                 "obtuse_fraction": float(q["obtuse_fraction"])}
    arrays: dict[str, NDArray] = {"vertices": mesh.vertices, "faces": mesh.faces}
    pts = []
    for loop in mesh.boundary_loops:
        pts += [mesh.vertices[np.append(loop, loop[0])], np.full((1, 3), np.nan)]
    arrays["loops"] = np.concatenate(pts)
    kind = name if analytic else "scan"
    bases = _Bases(mesh, *_sizes(kind, cfg))
    if kind in ("hemisphere", "jittered_hemisphere"):
        extra, arr = _hemisphere(bases, int(cfg["level"]), cfg, peers)
    elif kind == "disk":
        extra, arr = _spectra(bases, "disk", peers), {}
    elif kind == "annulus":
        extra, arr = _annulus(bases), {}
    else:
        extra, arr = _scan(bases, cfg)
    row.update(extra)
    arrays.update(arr)
    fluid, keep = _fluid(bases, cfg)
    row.update(fluid)
    arrays.update(keep)
    row["seconds"] = time.perf_counter() - t0
    return pd.DataFrame([row]), arrays
