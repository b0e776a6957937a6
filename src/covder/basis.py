"""Reduced eigenbases (Section 5.1): scalar face functions and tangent face fields.

* :class:`ScalarBasis` — N_f smooth face functions, orthonormal in the area-weighted
  inner product ``⟨f, g⟩ = Σ_f area_f f_f g_f``. Function 0 is the constant.
* :class:`VectorBasis` — N_D tangent face fields with ``∫⟨Ψ_i, Ψ_j⟩ = δ_ij`` exactly,
  ordered by the eigenvalue of the 1-form Hodge Laplacian they stand for.

Constructions
-------------
``"hodge"`` — the paper's (Section 5.1)
    The ScalarBasis holds eigenfunctions of the DEC 2-form Hodge Laplacian; the
    VectorBasis eigen 1-forms of the DEC 1-form Hodge Laplacian, turned into face
    fields by the Whitney sharp at barycenters (Fisher et al. 2007, eq. 4) and
    re-orthonormalised. On a closed surface the 1-form spectrum splits (Hodge
    decomposition) into exact forms ``d0 φ / √λ`` (``Δ0 φ = λ φ``), co-exact forms
    ``⋆1⁻¹ d1ᵀ f / √λ`` (``Δ2 f = λ f``) with the same eigenvalues, and 2g harmonic
    forms (λ = 0): the two scalar problems (vertices, faces) are solved instead of the
    1-form problem on edges — the same eigenpairs, 4–5× faster.
``"p1"`` — conforming piecewise-linear eigenfunctions, right on any triangulation
    From the first eigenpairs ``K φ = λ M φ`` of the cotan stiffness (the P1 Galerkin
    stiffness, positive semidefinite whatever the angles) with the lumped barycentric
    mass (:func:`covder.dec.p1_pencil`). The VectorBasis holds ``∇φ_i / √λ_i`` (exact)
    and ``J∇φ_i / √λ_i`` (co-exact): on a closed surface these are exactly
    L²-orthonormal face fields on any triangulation, since ``∫⟨∇φ_i, ∇φ_j⟩ = φ_iᵀ K φ_j
    = λ_i δ_ij`` and ``∫⟨∇φ, J∇ψ⟩ = 0`` (Stokes). Genus g > 0 adds 2g harmonic fields
    ``♯ω − ∇u``: the Whitney sharp of a DEC harmonic 1-form (a closed, non-exact
    cochain; ♯ of it is the gradient of a multivalued P1 function) minus its ∇P1 part,
    orthogonal to every ∇φ by construction and to every J∇ψ by Stokes. The
    ScalarBasis holds the face averages of φ_i (the P1 functions' values at the
    barycenters, their exact L² projections onto face-constant functions),
    area-orthonormalised by the Cholesky factor of their Gram matrix (nested spans).
``"auto"`` (default)
    ``"hodge"`` where the circumcentric dual is positive (every cotan weight > 0:
    icospheres, the acute ellipsoid, remeshed scans), ``"p1"`` otherwise (obtuse,
    non-Delaunay triangulations: raw scans). The DEC fallback to the barycentric dual
    represents smooth fields badly (e.g. 0.17 rad instead of 0.021 rad for the
    transport of Figure 6 on a unit sphere with 24 % obtuse faces); an explicit
    ``dual=`` asks for ``"hodge"`` with that dual. On an open surface ``"p1"`` always.

Open surfaces
-------------
On a mesh with boundary (``Mesh(..., closed=False)``) the bases are P1 and carry a
named boundary condition. Scalar functions: ``boundary="neumann"`` (natural, the
default: the cotan pencil as it is; the constant is function 0) or ``"dirichlet"``
(zero on the boundary: the pencil on the interior vertices). Vector fields:
``boundary="tangential"`` (V·n = 0 on the boundary: ``∇φ`` of Neumann φ, ``J∇ψ`` of
Dirichlet ψ) or ``"normal"`` (V parallel to n: ``∇ψ`` of Dirichlet ψ, ``J∇φ`` of
Neumann φ), plus one harmonic field per boundary loop beyond the first, ``J∇h`` or
``∇h`` of the discrete harmonic h that is 1 on that loop and 0 on the others. Both
families stay exactly L²-orthonormal: ``∫⟨∇φ, J∇ψ⟩`` is a sum of boundary terms
``∮ φ dψ`` that vanish when ψ is constant on every loop, and ``∫⟨∇h, ∇ψ⟩ = hᵀ K ψ = 0``
for Dirichlet ψ since ``K h = 0`` at the interior vertices.

Order of the fields: by eigenvalue, harmonic first; on ties exact before co-exact.
In the P1 construction exact and co-exact fields of one φ share λ exactly, and a
co-exact field is ordered as if its eigenvalue were ``λ (1 + COEXACT_ORDER_PENALTY)``,
which puts every gradient of a (near-)degenerate cluster before its rotated
gradients — a convention (the eigenvalues are equal), chosen because the ambient
components of ``J∇Y_ℓ`` on the sphere are of degree ℓ exactly: interleaved, the last
fields of ``VectorBasis(200)`` would be invisible to ``N_f = 100`` scalar functions.

Eigensolvers
------------
Every basis is computed by :mod:`covder.eigensolver` — by default spectrum slicing
with a shifted block Lanczos method (``solver="lanczos"``), or the textbook ARPACK
call (``solver="arpack"``, the baseline of ``make bench``). Both return all
eigenpairs up to the cut (the count is checked by Sylvester's law of inertia),
ordered by eigenvalue, with degenerate clusters canonicalised and signs fixed by
smooth probes, so the same field is picked at every refinement level and reruns are
bit-identical.
"""

from __future__ import annotations

import logging
import os
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
from numpy.typing import NDArray
from threadpoolctl import threadpool_limits

from . import dec
from .eigensolver import (
    CLUSTER_RTOL,
    SOLVERS,
    EigenJob,
    count_eigenvalues_below,
    smallest_eigenpairs,
    smallest_eigenpairs_many,
)
from .mesh import Mesh

#: default N_f of the reduced directional derivative (see covder.operators)
DEFAULT_N_SCALAR = 100

__all__ = [
    "ScalarBasis",
    "VectorBasis",
    "CONSTRUCTIONS",
    "resolve_construction",
    "SCALAR_BOUNDARIES",
    "VECTOR_BOUNDARIES",
    "smallest_eigenpairs",
    "count_eigenvalues_below",
    "KIND_NAMES",
    "CLUSTER_RTOL",
    "SOLVERS",
]

log = logging.getLogger(__name__)

EXACT, COEXACT, HARMONIC = 0, 1, 2
KIND_NAMES = {EXACT: "exact", COEXACT: "co-exact", HARMONIC: "harmonic"}
CONSTRUCTIONS = ("auto", "hodge", "p1")
#: boundary conditions of the scalar functions on an open surface
SCALAR_BOUNDARIES = ("neumann", "dirichlet")
#: boundary conditions of the vector fields on an open surface
VECTOR_BOUNDARIES = ("tangential", "normal")
#: a P1 co-exact field sorts as if its eigenvalue were λ (1 + this) (module docstring)
COEXACT_ORDER_PENALTY = 0.02


def resolve_construction(mesh: Mesh, construction: str = "auto", dual: str = "auto") -> str:
    """The concrete construction (``"hodge"`` or ``"p1"``) that ``construction`` stands
    for on ``mesh`` (module docstring): ``"auto"`` is ``"hodge"`` when ``dual`` is
    explicit or the circumcentric dual is positive, else ``"p1"``."""
    if construction not in CONSTRUCTIONS:
        raise ValueError(f"construction must be one of {CONSTRUCTIONS}; got {construction!r}")
    if not mesh.closed:
        if construction == "hodge":
            raise ValueError("construction='hodge' needs a closed mesh (the paper's DEC "
                             "Laplacians have no boundary conditions); on an open surface "
                             "use 'p1' (the default there)")
        return "p1"
    if construction != "auto":
        return construction
    if dual != "auto":
        return "hodge"
    return "hodge" if dec.resolve_dual(mesh, "auto") == "circumcentric" else "p1"


def _p1_eigenpairs(mesh: Mesh, k: int, solver: str, boundary: str = "neumann"
                   ) -> tuple[NDArray, NDArray]:
    """The k smallest eigenpairs of the P1 pencil, M-orthonormal: Neumann (the
    constant first) or Dirichlet (the pencil of the interior vertices, zero on the
    boundary)."""
    K, M = dec.p1_pencil(mesh)
    if boundary == "neumann":
        return smallest_eigenpairs(K, M, k, scale=1.0 / mesh.total_area,
                                   points=mesh.vertices, solver=solver)
    inner = np.flatnonzero(~mesh.boundary_vertex_mask)
    Ki = sp.csr_matrix(K)[inner][:, inner]
    Mi = sp.diags(M.diagonal()[inner])
    w, Xi = smallest_eigenpairs(Ki, Mi, k, scale=1.0 / mesh.total_area,
                                points=mesh.vertices[inner], solver=solver)
    X = np.zeros((mesh.n_vertices, Xi.shape[1]))
    X[inner] = Xi
    return w, X


def _check_boundary(mesh: Mesh, boundary: str, allowed: tuple[str, ...], default: str) -> str:
    if boundary not in allowed:
        raise ValueError(f"boundary must be one of {allowed}; got {boundary!r}")
    if mesh.closed and boundary != default:
        raise ValueError(f"boundary={boundary!r} needs an open mesh; this one is closed "
                         f"(no boundary condition applies)")
    return boundary


# --------------------------------------------------------------------------- scalar
class ScalarBasis:
    """``size`` smooth face functions: the first eigenfunctions of the 2-form Hodge
    Laplacian (``construction="hodge"``), or the face averages of the first P1
    eigenfunctions, area-orthonormalised (``"p1"``); ``"auto"`` picks by the mesh
    (module docstring).

    ``solver`` picks the eigensolver (:data:`covder.eigensolver.SOLVERS`: ``"auto"``
    is spectrum-slicing block Lanczos, ``"arpack"`` the textbook ``eigsh`` call);
    the result is the same to the solver tolerance.

    Attributes
    ----------
    functions : (m, size) float64
        Column i is function i; ``functionsᵀ diag(area) functions = I``.
    eigenvalues : (size,) float64
        Nondecreasing, eigenvalue 0 (the constant) first. Units 1 / length². For
        ``"p1"`` the P1 eigenvalues λ_i of the vertex functions behind column i.
    construction : str
        ``"hodge"`` or ``"p1"`` (always ``"p1"`` on an open mesh).
    boundary : str
        ``"neumann"`` or ``"dirichlet"`` on an open mesh (module docstring, *Open
        surfaces*); ``"neumann"`` on a closed one, where no condition applies.
    vertex_eigenvectors : (n, size) float64 or None
        ``"p1"``: the P1 eigenvectors φ_i (lumped-mass orthonormal), else None.
    cholesky : (size, size) float64 or None
        ``"p1"``: lower-triangular L of the Gram matrix of the face averages, so that
        ``functions = face_averaging @ vertex_eigenvectors @ L⁻ᵀ``.
    """

    def __init__(
        self, mesh: Mesh, size: int, dual: str = "auto", *, construction: str = "auto",
        boundary: str = "neumann", solver: str = "auto",
        _data: tuple[NDArray, NDArray] | dict | None = None,
    ) -> None:
        if not isinstance(size, (int, np.integer)) or size < 1:
            raise ValueError(f"ScalarBasis size must be a positive integer; got {size!r}")
        if size > mesh.n_faces:
            raise ValueError(f"ScalarBasis size {size} exceeds the {mesh.n_faces} faces")
        self.mesh = mesh
        self.size = int(size)
        if isinstance(_data, dict) and "construction" in _data:
            construction = str(_data["construction"])
        if isinstance(_data, dict) and "boundary" in _data:
            boundary = str(_data["boundary"])
        self.boundary = _check_boundary(mesh, boundary, SCALAR_BOUNDARIES, "neumann")
        self.construction = resolve_construction(mesh, construction, dual)
        self.dual = dec.resolve_dual(mesh, dual) if mesh.closed else "barycentric"
        unknowns = mesh.n_vertices - (int(mesh.boundary_vertex_mask.sum())
                                      if self.boundary == "dirichlet" else 0)
        if self.construction == "p1" and size > unknowns:
            raise ValueError(f"a P1 ScalarBasis has at most {unknowns} functions (the "
                             f"{'interior ' if self.boundary == 'dirichlet' else ''}"
                             f"vertices); got size {size}")
        self.vertex_eigenvectors: NDArray | None = None
        self.cholesky: NDArray | None = None
        if _data is None:
            t = time.perf_counter()
            if self.construction == "hodge":
                K, M = dec.laplacian2_pencil(mesh, self.dual)
                w, X = smallest_eigenpairs(K, M, self.size, scale=1.0 / mesh.total_area,
                                           points=mesh.barycenters, solver=solver)
            else:
                w, Xv = _p1_eigenpairs(mesh, self.size, solver, self.boundary)
                X, L = _face_orthonormal(mesh, Xv)
                self.vertex_eigenvectors, self.cholesky = Xv, L
            log.info("ScalarBasis(%d, %s) on %d faces: %.2f s", size, self.construction,
                     mesh.n_faces, time.perf_counter() - t)
        elif isinstance(_data, dict):
            w, X = _data["eigenvalues"], _data["functions"]
            if self.construction == "p1":
                self.vertex_eigenvectors = np.asarray(_data["vertex_eigenvectors"], np.float64)
                self.cholesky = np.asarray(_data["cholesky"], np.float64)
        else:
            w, X = _data
        self.eigenvalues = np.asarray(w, dtype=np.float64)
        self.functions = np.asarray(X, dtype=np.float64)

    @property
    def vertex_functions(self) -> NDArray[np.float64] | None:
        """``"p1"``: (n, size) the P1 functions whose face averages are ``functions``
        (``vertex_eigenvectors @ L⁻ᵀ``); None for ``"hodge"``."""
        if self.vertex_eigenvectors is None:
            return None
        return sla.solve_triangular(self.cholesky, self.vertex_eigenvectors.T, lower=True).T

    def vertex_function(self, c: NDArray[np.float64]) -> NDArray[np.float64]:
        """``"p1"``: the P1 (vertex) function(s) of coefficients, ``vertex_functions @
        c`` without forming ``vertex_functions``: (size,) -> (n,), (size, k) -> (n, k)."""
        if self.vertex_eigenvectors is None:
            raise ValueError("vertex_function needs a P1 basis (construction='p1'); this "
                             f"one is {self.construction!r}")
        return self.vertex_eigenvectors @ sla.solve_triangular(self.cholesky.T, c, lower=False)

    def coefficients(self, f: NDArray[np.float64]) -> NDArray[np.float64]:
        """Coefficients ``Φᵀ diag(area) f`` of face function(s) f: (m,) -> (size,),
        (m, c) -> (size, c)."""
        a = self.mesh.face_areas
        f = np.asarray(f, dtype=np.float64)
        return self.functions.T @ (a[:, None] * f if f.ndim == 2 else a * f)

    def function(self, c: NDArray[np.float64]) -> NDArray[np.float64]:
        """Face function(s) from coefficients: (size,) -> (m,), (size, c) -> (m, c)."""
        return self.functions @ c

    def project(self, f: NDArray[np.float64]) -> NDArray[np.float64]:
        """Area-orthogonal projection Π f onto the span; works column-wise on (m, c)."""
        return self.function(self.coefficients(f))

    def _state(self, size: int) -> dict:
        out = {"construction": self.construction, "eigenvalues": self.eigenvalues[:size],
               "functions": self.functions[:, :size]}
        if not self.mesh.closed:
            out["boundary"] = self.boundary
        if self.construction == "p1":
            # the leading block of a Cholesky factor is the factor of the leading block
            out["vertex_eigenvectors"] = self.vertex_eigenvectors[:, :size]
            out["cholesky"] = self.cholesky[:size, :size]
        return out

    def truncated(self, size: int) -> ScalarBasis:
        """The leading ``size`` functions (no recomputation)."""
        if size > self.size:
            raise ValueError(f"cannot truncate a {self.size}-function basis to {size}")
        return ScalarBasis(self.mesh, size, self.dual if self.mesh.closed else "auto",
                           _data=self._state(size))

    def save(self, path: str | os.PathLike) -> None:
        from .io import save_npz

        state = self._state(self.size)
        state["construction"] = np.array(self.construction)
        if "boundary" in state:
            state["boundary"] = np.array(self.boundary)
        # raw: eigenvectors do not compress (783 of 810 MB for the raw bunny's 1200
        # functions) and zlib took longer than the eigensolve's slices
        save_npz(path, compress=False, dual=np.array(self.dual),
                 n_faces=np.array(self.mesh.n_faces), **state)

    @classmethod
    def load(cls, mesh: Mesh, path: str | os.PathLike) -> ScalarBasis:
        from .io import load_npz

        z = load_npz(path)
        if int(z["n_faces"]) != mesh.n_faces:
            raise ValueError(f"{path}: basis for {z['n_faces']} faces, mesh has {mesh.n_faces}")
        data = dict(z)
        data["construction"] = str(z["construction"]) if "construction" in z else "hodge"
        return cls(mesh, z["functions"].shape[1], str(z["dual"]) if mesh.closed else "auto",
                   _data=data)

    def __repr__(self) -> str:
        bc = "" if self.mesh.closed else f", boundary={self.boundary!r}"
        return (f"ScalarBasis(size={self.size}, n_faces={self.mesh.n_faces}, "
                f"construction={self.construction!r}, dual={self.dual!r}{bc})")


def _face_orthonormal(mesh: Mesh, Xv: NDArray[np.float64]) -> tuple[NDArray, NDArray]:
    """Face averages of the vertex functions Xv, area-orthonormalised: (functions, L)
    with ``functions = face_averaging @ Xv @ L⁻ᵀ`` and L the Cholesky factor of the
    averages' Gram matrix (so every leading subset keeps its span)."""
    F = dec.face_averaging(mesh) @ Xv
    G = F.T @ (mesh.face_areas[:, None] * F)
    L = np.linalg.cholesky(0.5 * (G + G.T))
    return sla.solve_triangular(L, F.T, lower=True).T, L


# --------------------------------------------------------------------------- vector
class VectorBasis:
    """``size`` orthonormal tangent face fields: eigen 1-forms of the 1-form Hodge
    Laplacian (``construction="hodge"``), or P1 gradients and rotated gradients
    (``"p1"``); ``"auto"`` picks by the mesh (module docstring).

    Parameters
    ----------
    mesh : Mesh (closed)
    size : int
        N_D, the number of fields.
    n_scalar : int or None
        Size N_f of the :class:`ScalarBasis` that the operator matrices (∇_U, ∇V,
        [U, ·]) use for the reduced directional derivative; None = full resolution.
    dual : "auto", "circumcentric" or "barycentric" (see :mod:`covder.dec`).
    scalar : ScalarBasis, optional
        A prebuilt scalar basis for the reduced operators (its size overrides
        ``n_scalar``). When it is of the same construction and holds enough
        functions (``size // 2 + 13`` for "hodge"), its eigenpairs are reused (the
        co-exact fields' 2-form problem, or the P1 problem).
    solver : str
        The eigensolver (see :class:`ScalarBasis`).
    construction : "auto", "hodge" or "p1"
        The default scalar basis is built with the same construction.

    Attributes
    ----------
    fields : (size, m, 3) float64
        Tangent face fields with ``Σ_f area_f ⟨Ψ_i, Ψ_j⟩ = δ_ij`` (to round-off).
    eigenvalues : (size,) float64
        The 1-form eigenvalues, nondecreasing but for the P1 ordering convention
        (units 1 / length²).
    kinds : (size,) int
        0 exact (``d0 φ`` / ``∇φ``), 1 co-exact (``⋆ d ⋆ f`` / ``J∇φ``), 2 harmonic.
    construction : str
        ``"hodge"``, ``"p1"`` or ``"fields"`` (:meth:`from_fields`).
    one_forms : (size, E) float64 or None
        ``"hodge"``: the 1-forms whose Whitney sharps are ``fields``.
    cholesky : (size, size) float64 or None
        ``"hodge"``: lower-triangular L with ``eigenforms = one_formsᵀ Lᵀ`` (the
        ⋆1-orthonormal eigen 1-forms are ``(L @ one_forms)`` row-wise).
    potentials : (n, p) float64 or None
        ``"p1"``: the P1 eigenvectors φ behind the fields; ``potential_index[i]`` is
        the column of field i (-1: harmonic, ``harmonic[j]``).

    In the "hodge" construction the Whitney images of ⋆1-orthonormal forms are not
    L²-orthonormal (the Gram diagonal is off by ~14 % / 3.5 % / 0.9 % at sphere levels
    3 / 4 / 5), so they are re-orthonormalised by the Cholesky factor L of their Gram
    matrix (computed on the forms through the sparse ``Wᵀ A W``), which keeps every
    leading subset's span: field i is a combination of eigenfields 0..i.
    """

    def __init__(
        self,
        mesh: Mesh,
        size: int,
        n_scalar: int | None = DEFAULT_N_SCALAR,
        dual: str = "auto",
        *,
        scalar: ScalarBasis | None = None,
        solver: str = "auto",
        construction: str = "auto",
        boundary: str = "tangential",
        _data: dict | None = None,
    ) -> None:
        if not isinstance(size, (int, np.integer)) or size < 1:
            raise ValueError(f"VectorBasis size must be a positive integer; got {size!r}")
        self.mesh = mesh
        self.size = int(size)
        if _data is not None and "construction" in _data:
            construction = str(_data["construction"])
        elif _data is not None:
            construction = "hodge"
        if _data is not None and "boundary" in _data:
            boundary = str(_data["boundary"])
        self.boundary = _check_boundary(mesh, boundary, VECTOR_BOUNDARIES, "tangential")
        self.construction = (construction if construction == "fields"
                             else resolve_construction(mesh, construction, dual))
        self.dual = dec.resolve_dual(mesh, dual) if mesh.closed else "barycentric"
        self.n_scalar = scalar.size if scalar is not None else n_scalar
        if self.n_scalar is not None and not (1 <= int(self.n_scalar) <= mesh.n_faces):
            raise ValueError(f"n_scalar must be in 1..{mesh.n_faces} or None; got {n_scalar}")
        self._scalar = scalar
        self.solver = solver
        if _data is None:
            _data = (self._compute_hodge() if self.construction == "hodge"
                     else self._compute_p1() if mesh.closed else self._compute_p1_open())
        self.eigenvalues = np.asarray(_data["eigenvalues"], dtype=np.float64)
        self.kinds = np.asarray(_data["kinds"]).astype(np.int64)
        self.one_forms = self.cholesky = self.potentials = None
        self.potential_index = self.harmonic = None
        if self.construction == "hodge":
            self.one_forms = _data["one_forms"]
            self.cholesky = _data["cholesky"]
            fields = _data["fields"] if "fields" in _data else _sharp_fields(mesh, self.one_forms)
        elif self.construction == "p1":
            self.potentials = np.asarray(_data["potentials"], dtype=np.float64)
            self.potential_index = np.asarray(_data["potential_index"]).astype(np.int64)
            self.harmonic = np.asarray(_data["harmonic"], dtype=np.float64)
            fields = (_data["fields"] if "fields" in _data else _p1_fields(
                mesh, self.potentials, self.potential_index, self.kinds, self.eigenvalues,
                self.harmonic))
        else:
            fields = _data["fields"]
        self.fields = np.asarray(fields, dtype=np.float64)
        if self.fields.shape != (self.size, mesh.n_faces, 3):
            raise ValueError(f"fields must have shape ({self.size}, {mesh.n_faces}, 3); got "
                             f"{self.fields.shape}")
        self._component_coeffs: NDArray | None = None

    @classmethod
    def from_fields(
        cls, mesh: Mesh, fields: NDArray[np.float64], *, scalar: ScalarBasis | None = None,
        eigenvalues: NDArray[np.float64] | None = None, kinds: NDArray | None = None,
    ) -> VectorBasis:
        """A basis of given fields (k, m, 3), assumed L²-orthonormal (``gram()``
        checks it), with ``scalar`` for the reduced operators (None: full
        resolution); eigenvalues and kinds default to NaN and -1."""
        fields = np.asarray(fields, dtype=np.float64)
        k = fields.shape[0]
        return cls(mesh, k, None if scalar is None else scalar.size, scalar=scalar,
                   _data={"construction": "fields", "fields": fields,
                          "eigenvalues": np.full(k, np.nan) if eigenvalues is None
                          else eigenvalues,
                          "kinds": np.full(k, -1) if kinds is None else kinds})

    # -- construction
    def _compute_hodge(self) -> dict:
        mesh = self.mesh
        t0 = time.perf_counter()
        nd = self.size
        g = mesh.genus
        scale = 1.0 / mesh.total_area
        extra = 12
        # a closed surface has V - 1 exact and F - 1 co-exact eigenforms (plus 2g)
        max0, max2 = mesh.n_vertices - 1, mesh.n_faces - 1
        if nd > max0 + max2 + 2 * g:
            raise ValueError(f"VectorBasis size {nd} exceeds the {max0 + max2 + 2 * g} "
                             f"non-zero-dimensional 1-form eigenspaces of this mesh")
        n0 = min(nd // 2 + extra, max0)
        n2 = min(nd // 2 + extra, max2)
        K0, M0 = dec.laplacian0_pencil(mesh, self.dual)
        K2, M2 = dec.laplacian2_pencil(mesh, self.dual)
        p0, p2 = mesh.vertices, mesh.barycenters
        sb = self._scalar
        while True:
            if (sb is not None and sb.construction == "hodge" and sb.dual == self.dual
                    and sb.size >= n2 + 1):
                # the co-exact forms come from the 2-form eigenfunctions the scalar
                # basis already holds: only the vertex problem is left to solve
                w0, X0 = smallest_eigenpairs(K0, M0, n0 + 1, scale=scale, points=p0,
                                             solver=self.solver)
                w2, X2 = sb.eigenvalues[: n2 + 1], sb.functions[:, : n2 + 1]
            else:
                # the vertex and face problems share the solver's threads
                (w0, X0), (w2, X2) = smallest_eigenpairs_many(
                    [EigenJob(K0, M0, n0 + 1, scale, p0), EigenJob(K2, M2, n2 + 1, scale, p2)],
                    solver=self.solver)
            w0, X0, w2, X2 = w0[1:], X0[:, 1:], w2[1:], X2[:, 1:]  # drop the constants
            lam = np.concatenate([np.zeros(2 * g), w0, w2])
            kinds = np.concatenate([np.full(2 * g, HARMONIC), np.full(w0.size, EXACT),
                                    np.full(w2.size, COEXACT)])
            order = np.lexsort((kinds, lam))[:nd]
            # each list must extend past the cut (or be complete), else an eigenvalue
            # below the cut could be missing from it
            cut = lam[order[-1]]
            grow0 = n0 < max0 and cut >= w0[-1]
            grow2 = n2 < max2 and cut >= w2[-1]
            if not (grow0 or grow2) and order.size == nd:
                break
            n0 = min(2 * n0, max0) if grow0 else n0
            n2 = min(2 * n2, max2) if grow2 else n2
        S1 = dec.star1(mesh, self.dual).diagonal()
        D0, D1 = dec.d0(mesh), dec.d1(mesh)
        forms = np.zeros((mesh.n_edges, nd))
        ex = order[kinds[order] == EXACT] - 2 * g
        co = order[kinds[order] == COEXACT] - 2 * g - w0.size
        cols_ex = np.flatnonzero(kinds[order] == EXACT)
        cols_co = np.flatnonzero(kinds[order] == COEXACT)
        Y = D0 @ X0[:, ex]
        Y *= 1.0 / np.sqrt(w0[ex])
        forms[:, cols_ex] = Y
        Y = D1.T.tocsr() @ X2[:, co]
        Y *= (1.0 / S1)[:, None]
        Y *= 1.0 / np.sqrt(w2[co])
        forms[:, cols_co] = Y
        del Y
        cols_h = np.flatnonzero(kinds[order] == HARMONIC)
        if cols_h.size:
            forms[:, cols_h] = _harmonic_forms(mesh, self.dual, 2 * g,
                                               self.solver)[:, : cols_h.size]
        t1 = time.perf_counter()
        G = _whitney_gram(mesh, forms)  # the L² inner products of the Whitney images
        L = np.linalg.cholesky(G)
        # rows orthonormal: L⁻¹ formsᵀ, in place (formsᵀ is Fortran-ordered)
        forms = sla.solve_triangular(L, forms.T, lower=True, overwrite_b=True,
                                     check_finite=False)
        fields = _sharp_fields(mesh, forms)
        log.info("VectorBasis(%d) on %d faces: eigen %.2f s, sharp %.2f s", nd, mesh.n_faces,
                 t1 - t0, time.perf_counter() - t1)
        return {"eigenvalues": lam[order], "kinds": kinds[order], "one_forms": forms,
                "cholesky": L, "fields": fields}

    def _compute_p1(self) -> dict:
        mesh = self.mesh
        t0 = time.perf_counter()
        nd = self.size
        g2 = 2 * mesh.genus
        maxp = mesh.n_vertices - 1
        if nd > 2 * maxp + g2:
            raise ValueError(f"VectorBasis size {nd} exceeds the {2 * maxp + g2} fields of "
                             f"the P1 construction on this mesh")
        npairs = min(maxp, -(-(nd - g2) // 2) + 12)
        sb = self._scalar
        while True:
            if (sb is not None and sb.construction == "p1" and sb.size >= npairs + 1):
                w, X = sb.eigenvalues[: npairs + 1], sb.vertex_eigenvectors[:, : npairs + 1]
            else:
                w, X = _p1_eigenpairs(mesh, npairs + 1, self.solver)
            w, X = w[1:], X[:, 1:]  # drop the constant
            # ∇φ and J∇φ of the same φ: the co-exact fields share the exact ones' columns
            lam, kinds, index, key, order = _p1_order(g2, w, w, 0, nd)
            # the exact list must reach past the cut (or be complete), else a field
            # below the cut could be missing (the co-exact keys are larger still)
            if key[order[-1]] < w[-1] or npairs == maxp:
                break
            npairs = min(2 * npairs, maxp)
        harmonic = (_p1_harmonic_fields(mesh, self.dual, g2, self.solver) if g2
                    else np.zeros((0, mesh.n_faces, 3)))
        kinds, lam, index = kinds[order], lam[order], index[order]
        potentials, index = _used_potentials(X, index, kinds)
        fields = _p1_fields(mesh, potentials, index, kinds, lam, harmonic)
        log.info("VectorBasis(%d, p1) on %d faces: %.2f s", nd, mesh.n_faces,
                 time.perf_counter() - t0)
        return {"eigenvalues": lam, "kinds": kinds, "potentials": potentials,
                "potential_index": index, "harmonic": harmonic, "fields": fields}

    def _compute_p1_open(self) -> dict:
        """The P1 fields of an open surface with ``self.boundary`` (module docstring,
        *Open surfaces*): gradients of one boundary condition's eigenfunctions,
        rotated gradients of the other's, and the b - 1 boundary-harmonic fields."""
        mesh = self.mesh
        t0 = time.perf_counter()
        if mesh.genus > 0:
            raise ValueError(f"VectorBasis on an open surface of genus {mesh.genus} is not "
                             f"supported yet (its 2g harmonic fields with boundary "
                             f"conditions are not built); genus-0 surfaces with any number "
                             f"of boundary loops are")
        nd = self.size
        nh = len(mesh.boundary_loops) - 1
        ex_bc, co_bc = (("neumann", "dirichlet") if self.boundary == "tangential"
                        else ("dirichlet", "neumann"))
        n_inner = int(np.sum(~mesh.boundary_vertex_mask))
        cap = {"neumann": mesh.n_vertices - 1, "dirichlet": n_inner}
        if nd > cap[ex_bc] + cap[co_bc] + nh:
            raise ValueError(f"VectorBasis size {nd} exceeds the "
                             f"{cap[ex_bc] + cap[co_bc] + nh} fields of the P1 construction "
                             f"on this mesh")
        want = {bc: min(cap[bc], -(-(nd - nh) // 2) + 12) for bc in cap}
        sb = self._scalar
        while True:
            pairs = {}
            for bc in (ex_bc, co_bc):
                extra = 1 if bc == "neumann" else 0  # the constant, dropped
                if (bc == "neumann" and sb is not None and sb.construction == "p1"
                        and sb.boundary == "neumann" and sb.size >= want[bc] + 1):
                    w, X = sb.eigenvalues[: want[bc] + 1], sb.vertex_eigenvectors[:, : want[bc] + 1]
                else:
                    w, X = _p1_eigenpairs(mesh, want[bc] + extra, self.solver, bc)
                pairs[bc] = (w[extra:], X[:, extra:])
            (we, Xe), (wc, Xc) = pairs[ex_bc], pairs[co_bc]
            # the co-exact potentials are columns we.size.. of [Xe, Xc]
            lam, kinds, index, key, order = _p1_order(nh, we, wc, we.size, nd)
            # both lists must reach past the cut (or be complete)
            grow = [bc for bc, w in ((ex_bc, we), (co_bc, wc))
                    if want[bc] < cap[bc] and key[order[-1]] >= w[-1]]
            if not grow:
                break
            for bc in grow:
                want[bc] = min(2 * want[bc], cap[bc])
        X = np.hstack([_stiffness_orthogonal(mesh, Xe, we), _stiffness_orthogonal(mesh, Xc, wc)])
        harmonic = _boundary_harmonic_fields(mesh, rotated=self.boundary == "tangential")
        kinds, lam, index = kinds[order], lam[order], index[order]
        potentials, index = _used_potentials(X, index, kinds)
        fields = _p1_fields(mesh, potentials, index, kinds, lam, harmonic)
        log.info("VectorBasis(%d, p1, %s) on %d faces (open, %d loops): %.2f s", nd,
                 self.boundary, mesh.n_faces, nh + 1, time.perf_counter() - t0)
        return {"eigenvalues": lam, "kinds": kinds, "potentials": potentials,
                "potential_index": index, "harmonic": harmonic, "fields": fields}

    def _state(self, size: int) -> dict:
        """The data of the leading ``size`` fields, as ``_data`` and ``save`` take it."""
        out = {"construction": self.construction, "eigenvalues": self.eigenvalues[:size],
               "kinds": self.kinds[:size], "fields": self.fields[:size]}
        if not self.mesh.closed:
            out["boundary"] = self.boundary
        if self.construction == "hodge":
            out["one_forms"] = self.one_forms[:size]
            out["cholesky"] = self.cholesky[:size, :size]
        elif self.construction == "p1":
            kinds = self.kinds[:size]
            out["potentials"], out["potential_index"] = _used_potentials(
                self.potentials, self.potential_index[:size], kinds)
            out["harmonic"] = self.harmonic[: int(np.sum(kinds == HARMONIC))]
        return out

    # -- representation
    @property
    def scalar(self) -> ScalarBasis | None:
        """The ScalarBasis used for the reduced directional derivative (None = full)."""
        if self._scalar is None and self.n_scalar is not None:
            self._scalar = ScalarBasis(self.mesh, self.n_scalar, self.dual,
                                       construction=(self.construction
                                                     if self.construction != "fields"
                                                     else "auto"),
                                       solver=self.solver)
        return self._scalar

    def with_scalar(self, scalar: ScalarBasis | None) -> VectorBasis:
        """The same fields with another scalar basis for the reduced derivative
        (``None``: full resolution); nothing is recomputed."""
        if scalar is not None and scalar.mesh.n_faces != self.mesh.n_faces:
            raise ValueError(f"the scalar basis has {scalar.mesh.n_faces} faces, the vector "
                             f"basis {self.mesh.n_faces}")
        return VectorBasis(self.mesh, self.size, None if scalar is None else scalar.size,
                           self.dual, scalar=scalar, solver=self.solver,
                           _data=self._state(self.size))

    def coefficients(self, V: NDArray[np.float64]) -> NDArray[np.float64]:
        """Coefficients ``a_i = ∫⟨V, Ψ_i⟩`` of an (m, 3) field (its L² projection)."""
        V = self.mesh.check_face_field(V, "V")
        return np.einsum("kfc,fc->k", self.fields, self.mesh.face_areas[:, None] * V)

    def field(self, a: NDArray[np.float64]) -> NDArray[np.float64]:
        """The field ``Σ a_i Ψ_i`` (m, 3) of a coefficient vector (size,)."""
        a = np.asarray(a, dtype=np.float64)
        if a.shape != (self.size,):
            raise ValueError(f"coefficients must have shape ({self.size},); got {a.shape}")
        return np.einsum("k,kfc->fc", a, self.fields)

    def project(self, V: NDArray[np.float64]) -> NDArray[np.float64]:
        """L² projection of a face field onto the span of the basis."""
        return self.field(self.coefficients(V))

    def gram(self) -> NDArray[np.float64]:
        """``∫⟨Ψ_i, Ψ_j⟩`` — the identity to round-off."""
        F = self.fields.reshape(self.size, -1)
        return (F * np.repeat(self.mesh.face_areas, 3)[None]) @ F.T

    def component_coefficients(self) -> NDArray[np.float64]:
        """(3, N_f, size): scalar-basis coefficients of each ambient component of each
        field, ``C[c, :, i] = Φᵀ diag(area) Ψ_i^(c)`` (cached; needs a scalar basis)."""
        if self._component_coeffs is None:
            sb = self.scalar
            if sb is None:
                raise ValueError("component coefficients need a scalar basis (n_scalar)")
            a = self.mesh.face_areas
            self._component_coeffs = np.stack(
                [sb.functions.T @ (a[:, None] * self.fields[:, :, c].T) for c in range(3)]
            )
        return self._component_coeffs

    def truncated(self, size: int) -> VectorBasis:
        """The leading ``size`` fields (no recomputation; spans are nested)."""
        if size > self.size:
            raise ValueError(f"cannot truncate a {self.size}-field basis to {size}")
        return VectorBasis(self.mesh, size, self.n_scalar, self.dual, scalar=self._scalar,
                           solver=self.solver, _data=self._state(size))

    # -- persistence
    def save(self, path: str | os.PathLike) -> None:
        """Save to an ``.npz``: the 1-forms ("hodge"), the P1 potentials and harmonic
        fields ("p1") or the fields themselves ("fields"); the fields of the first two
        are rebuilt on load (cheap sharps / gradients)."""
        from .io import save_npz

        state = self._state(self.size)
        if self.construction != "fields":
            del state["fields"]
        state["construction"] = np.array(self.construction)
        if "boundary" in state:
            state["boundary"] = np.array(self.boundary)
        save_npz(path, compress=False, dual=np.array(self.dual),
                 n_scalar=np.array(-1 if self.n_scalar is None else self.n_scalar),
                 n_faces=np.array(self.mesh.n_faces), **state)

    @classmethod
    def load(
        cls, mesh: Mesh, path: str | os.PathLike, scalar: ScalarBasis | None = None
    ) -> VectorBasis:
        """Load a saved basis for ``mesh``; ``scalar`` (optional) supplies the saved
        ScalarBasis so it is not recomputed."""
        from .io import load_npz

        z = load_npz(path)
        if int(z["n_faces"]) != mesh.n_faces:
            raise ValueError(f"{path}: basis for {z['n_faces']} faces, mesh has {mesh.n_faces}")
        ns = int(z["n_scalar"])
        if scalar is not None and ns > 0:
            if scalar.size < ns:
                raise ValueError(f"scalar basis has {scalar.size} functions; need {ns}")
            scalar = scalar.truncated(ns)
        data = dict(z)
        data["construction"] = str(z["construction"]) if "construction" in z else "hodge"
        return cls(mesh, z["kinds"].shape[0], None if ns <= 0 else ns, str(z["dual"]),
                   scalar=scalar, _data=data)

    def __repr__(self) -> str:
        return (f"VectorBasis(size={self.size}, n_faces={self.mesh.n_faces}, "
                f"n_scalar={self.n_scalar}, construction={self.construction!r}, "
                f"dual={self.dual!r})")


def _p1_order(n_harmonic: int, w_exact: NDArray, w_coexact: NDArray, coexact_offset: int,
              size: int) -> tuple[NDArray, NDArray, NDArray, NDArray, NDArray]:
    """The P1 fields' order (module docstring): ``(lam, kinds, index, key, order)`` of
    the candidates — n_harmonic harmonic fields, then one exact field per ``w_exact``
    (potential columns 0..) and one co-exact per ``w_coexact`` (columns
    ``coexact_offset``..) — and the first ``size`` of them by the ordering key."""
    lam = np.concatenate([np.zeros(n_harmonic), w_exact, w_coexact])
    kinds = np.concatenate([np.full(n_harmonic, HARMONIC), np.full(w_exact.size, EXACT),
                            np.full(w_coexact.size, COEXACT)])
    index = np.concatenate([np.arange(n_harmonic), np.arange(w_exact.size),
                            coexact_offset + np.arange(w_coexact.size)])
    key = lam * np.where(kinds == COEXACT, 1.0 + COEXACT_ORDER_PENALTY, 1.0)
    return lam, kinds, index, key, np.lexsort((kinds, key))[:size]


def _used_potentials(X: NDArray, index: NDArray, kinds: NDArray) -> tuple[NDArray, NDArray]:
    """The potential columns the fields (``index``, ``kinds``) use, and ``index``
    renumbered into them (harmonic fields keep their own index)."""
    used = np.unique(index[kinds != HARMONIC])
    remap = np.full(X.shape[1], -1)
    remap[used] = np.arange(used.size)
    return X[:, used], np.where(kinds == HARMONIC, index, remap[index])


def _p1_fields(mesh: Mesh, potentials: NDArray, index: NDArray, kinds: NDArray,
               lam: NDArray, harmonic: NDArray) -> NDArray[np.float64]:
    """(k, m, 3): ``∇φ/√λ`` (exact), ``J∇φ/√λ`` (co-exact) of the potential columns
    ``index`` and the harmonic fields ``harmonic[index]``."""
    k = kinds.size
    out = np.empty((k, mesh.n_faces, 3))
    if potentials.shape[1]:
        grads = (dec.p1_gradient(mesh) @ potentials).T.reshape(-1, mesh.n_faces, 3)
        for kind in (EXACT, COEXACT):
            sel = np.flatnonzero(kinds == kind)
            g = grads[index[sel]] / np.sqrt(lam[sel])[:, None, None]
            out[sel] = g if kind == EXACT else np.cross(mesh.face_normals[None], g)
    sel = np.flatnonzero(kinds == HARMONIC)
    out[sel] = harmonic[index[sel]]
    return out


def _stiffness_orthogonal(mesh: Mesh, X: NDArray[np.float64], w: NDArray[np.float64]
                          ) -> NDArray[np.float64]:
    """X re-combined (lower-triangularly: leading spans kept) so that ``Xᵀ K X =
    diag(w)`` to round-off: the canonical basis of a near-degenerate cluster (gap
    below CLUSTER_RTOL) mixes eigenvectors of slightly different eigenvalues, whose
    gradients are then not exactly orthogonal."""
    if X.shape[1] == 0:
        return X
    s = 1.0 / np.sqrt(w)
    G = (X * s).T @ (dec.cotan_stiffness(mesh) @ (X * s))
    L = np.linalg.cholesky(0.5 * (G + G.T))
    return sla.solve_triangular(L, (X * s).T, lower=True).T / s


def _boundary_harmonic_fields(mesh: Mesh, rotated: bool) -> NDArray[np.float64]:
    """(b - 1, m, 3) L²-orthonormal fields ``J∇h`` (``rotated``) or ``∇h`` of the P1
    harmonic functions h_i (``K h = 0`` at the interior vertices) equal to 1 on
    boundary loop i ≥ 1 and 0 on the others; combinations orthonormalised by the
    Cholesky factor of ``h_iᵀ K h_j``."""
    import scipy.sparse.linalg as spla

    loops = mesh.boundary_loops
    nh = len(loops) - 1
    if nh <= 0:
        return np.zeros((0, mesh.n_faces, 3))
    K = sp.csr_matrix(dec.cotan_stiffness(mesh))
    inner = np.flatnonzero(~mesh.boundary_vertex_mask)
    H = np.zeros((mesh.n_vertices, nh))
    for i, loop in enumerate(loops[1:]):
        H[loop, i] = 1.0
    rhs = -(K[inner] @ H)
    H[inner] = spla.splu(sp.csc_matrix(K[inner][:, inner])).solve(np.asarray(rhs))
    G = H.T @ (K @ H)
    L = np.linalg.cholesky(0.5 * (G + G.T))
    H = sla.solve_triangular(L, H.T, lower=True).T  # ∫⟨∇h_i, ∇h_j⟩ = δ_ij
    grads = (dec.p1_gradient(mesh) @ H).T.reshape(nh, mesh.n_faces, 3)
    return np.cross(mesh.face_normals[None], grads) if rotated else grads


def _p1_harmonic_fields(mesh: Mesh, dual: str, count: int, solver: str) -> NDArray[np.float64]:
    """(count, m, 3) L²-orthonormal harmonic fields ``♯ω − ∇u`` of the P1 construction
    (module docstring): ω the DEC harmonic 1-forms of ``dual``, u the P1 potential of
    ``♯ω``'s gradient part (``K u = Gᵀ A ♯ω``, one vertex pinned)."""
    import scipy.sparse.linalg as spla

    forms = _harmonic_forms(mesh, dual, count, solver)  # (E, count), closed cochains
    H = dec.whitney_sharp(mesh) @ forms  # (3m, count)
    G = dec.p1_gradient(mesh)
    a3 = np.repeat(mesh.face_areas, 3)
    K = dec.cotan_stiffness(mesh)
    rhs = G.T @ (a3[:, None] * H)
    u = np.zeros((mesh.n_vertices, count))
    u[1:] = spla.splu(sp.csc_matrix(K[1:, 1:])).solve(rhs[1:])  # u_0 = 0 fixes the constant
    H = H - G @ u
    Gram = H.T @ (a3[:, None] * H)
    L = np.linalg.cholesky(0.5 * (Gram + Gram.T))
    H = sla.solve_triangular(L, H.T, lower=True)  # (count, 3m), rows orthonormal
    return np.ascontiguousarray(H).reshape(count, mesh.n_faces, 3)


#: faces per chunk when Whitney sharps are applied to many 1-forms at once
_SHARP_CHUNK = 4096


def _sharp_chunk(Ct: NDArray, face_edges: NDArray, formsT: NDArray, f: slice) -> NDArray:
    """(c, 3, k): the Whitney sharps on faces f of the 1-forms formsᵀ (E, k); Ct is
    (F, 3 components, 3 edges)."""
    return np.matmul(Ct[f], formsT[face_edges[f]])  # (c, 3, 3) @ (c, 3 edges, k)


def _sharp_coefficients(mesh: Mesh) -> NDArray[np.float64]:
    # (F, 3 components, 3 edges): per face the matrix applied to its edges' values
    return np.ascontiguousarray(dec.whitney_sharp_coefficients(mesh).transpose(0, 2, 1))


def _face_chunks(m: int) -> list[slice]:
    return [slice(a, min(a + _SHARP_CHUNK, m)) for a in range(0, m, _SHARP_CHUNK)]


def _sharp_fields(mesh: Mesh, forms: NDArray[np.float64]) -> NDArray[np.float64]:
    """(k, m, 3) Whitney sharps of the (k, E) 1-forms, face chunk by face chunk (no
    full-size temporary)."""
    Ct = _sharp_coefficients(mesh)
    formsT = np.ascontiguousarray(forms.T)
    k = forms.shape[0]
    out = np.empty((k, mesh.n_faces, 3))
    for f in _face_chunks(mesh.n_faces):
        A = _sharp_chunk(Ct, mesh.face_edges, formsT, f).reshape(-1, k)
        dst = out[:, f].reshape(k, -1)  # a view: (c, 3) is contiguous in each row
        for i in range(0, k, 64):  # transposed in column blocks: cache-friendly
            dst[i:i + 64] = A[:, i:i + 64].T
    return out


def _whitney_gram(mesh: Mesh, forms: NDArray[np.float64]) -> NDArray[np.float64]:
    """(k, k) ``∫⟨♯ω_i, ♯ω_j⟩`` of the (E, k) 1-forms' Whitney images: per face chunk a
    symmetric rank update, on two fixed halves of the faces in two threads with
    single-threaded BLAS (the same bits whatever the number of cores)."""
    Ct = _sharp_coefficients(mesh)
    formsT = np.ascontiguousarray(forms)
    sq = np.sqrt(mesh.face_areas)
    k = formsT.shape[1]
    chunks = _face_chunks(mesh.n_faces)
    half = (len(chunks) + 1) // 2

    def part(fs: list[slice]) -> NDArray:
        G = np.zeros((k, k))
        for f in fs:
            A = _sharp_chunk(Ct, mesh.face_edges, formsT, f)
            A *= sq[f, None, None]
            A = A.reshape(-1, k)
            G += A.T @ A
        return G

    with threadpool_limits(1, user_api="blas"), ThreadPoolExecutor(2) as pool:
        G0, G1 = pool.map(part, [chunks[:half], chunks[half:]])
    G = G0 + G1
    return 0.5 * (G + G.T)


def _harmonic_forms(mesh: Mesh, dual: str, count: int, solver: str = "auto"
                    ) -> NDArray[np.float64]:
    """(E, count) ⋆1-orthonormal harmonic 1-forms: the kernel of the 1-form pencil."""
    K1, M1 = dec.laplacian1_pencil(mesh, dual)
    # 2g eigenpairs at λ = 0: a few ARPACK iterations converge to round-off, which
    # the spectrum slicer (built for hundreds of pairs) does not try to reach
    w, X = smallest_eigenpairs(K1, M1, count, scale=1.0 / mesh.total_area,
                               points=mesh.edge_midpoints,
                               solver="arpack" if solver == "auto" else solver)
    return X
