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

Modules
-------
This module is the one to import; the code lives in
:mod:`~covder.reduced.scalar_basis` (:class:`ScalarBasis`, the construction and the P1
eigenpairs), :mod:`~covder.reduced.vector_basis` (:class:`VectorBasis`) and
:mod:`~covder.reduced.forms` (field kinds, P1 fields, harmonic forms, Whitney sharps).
"""

from covder.reduced.eigensolver import (
    CLUSTER_RTOL,
    SOLVERS,
    count_eigenvalues_below,
    smallest_eigenpairs,
)
from covder.reduced.forms import COEXACT, COEXACT_ORDER_PENALTY, EXACT, HARMONIC, KIND_NAMES
from covder.reduced.scalar_basis import (
    CONSTRUCTIONS,
    DEFAULT_N_SCALAR,
    SCALAR_BOUNDARIES,
    ScalarBasis,
    as_scalar_basis,
    resolve_construction,
)
from covder.reduced.vector_basis import VECTOR_BOUNDARIES, VectorBasis, check_vector_basis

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
    "DEFAULT_N_SCALAR",
    "EXACT",
    "COEXACT",
    "HARMONIC",
    "COEXACT_ORDER_PENALTY",
    "check_vector_basis",
    "as_scalar_basis",
]
