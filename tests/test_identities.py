"""The operators' identities with every option at its default, on the icosphere, on badly
shaped spheres, on an open hemisphere and on meshes of two components (two spheres; a
jittered sphere and a floating icosahedron), in both constructions (issue 22, item 2).

A basis records its discretisation and every operator follows it, so for fields of the
basis the discrete identities that hold by construction hold to round-off:

* ``[U, U] = 0`` and ``[U, V] = −[V, U]`` (``lie_bracket_matrix``): ∇̃_U and ∇̃V use the
  same gradient (before issue 22 ∇̃V always used the face gradient: 4e-2 to 1e-1 on P1
  bases);
* ``∇̃_U V − ∇̃_V U = [U, V]`` with the mesh-level ``covariant_derivative``;
* property 3 as Figure 4 measures it (``∇̃_U (V + 2.5 W) = ∇̃_U V + 2.5 ∇̃_U W``), and
  locality ``∇̃_{fU} V = f ∇̃_U V`` where it is exact, at full resolution;
* Lemma 4, ``∇̃_U`` skew for every divergence-free U of a P1 basis (for the paper's Hodge
  bases it holds to the discretisation error only: the area-weighted averaging of eq. 9
  and the barycentric Whitney fields have no exact product rule; measured 1.7e-2 / 4.1e-3
  / 1.0e-3 on the icospheres of levels 3 / 4 / 5: order h²).
"""

from __future__ import annotations

import functools

import numpy as np
import pytest

import covder
from covder import shapes
from covder.reduced.basis import COEXACT, HARMONIC

MESHES = {
    "icosphere": lambda: shapes.icosphere(3),
    "jittered": lambda: shapes.jittered_sphere(3),
    "flipped": lambda: shapes.flipped_sphere(3),
    "uv": lambda: shapes.uv_sphere(3),
    "graded": lambda: shapes.graded_sphere(3),
    "hemisphere": lambda: shapes.hemisphere(4),
    "two_spheres": lambda: shapes.two_spheres(2),
    "jittered_speck": lambda: shapes.disjoint_union(
        [shapes.jittered_sphere(3), shapes.icosphere(0)], [(0, 0, 0), (0, 0, 3)]),
}
#: (mesh, construction): the default ("auto": Hodge on the icosphere and the graded
#: sphere, P1 on the others) and the other construction where it applies
CASES = [("icosphere", "auto"), ("icosphere", "p1"), ("jittered", "auto"),
         ("jittered", "hodge"), ("flipped", "auto"), ("uv", "auto"), ("graded", "auto"),
         ("graded", "p1"), ("hemisphere", "auto"), ("two_spheres", "auto"),
         ("jittered_speck", "auto"),
         # the fields held in face frames (what a basis too large for 4 GiB does)
         ("icosphere", "auto+frames"), ("jittered", "auto+frames"),
         ("jittered", "hodge+frames"), ("hemisphere", "auto+frames")]
RTOL = 1e-12


@functools.cache
def _basis(mesh_name: str, construction: str) -> covder.VectorBasis:
    mesh = MESHES[mesh_name]()
    construction, _, storage = construction.partition("+")
    kw = {"ambient_budget": 0} if storage == "frames" else {}
    if construction != "auto":
        kw["construction"] = construction
    basis = covder.VectorBasis(mesh, 60, **kw)  # every other option at its default
    assert basis.storage == (storage or "ambient")
    return basis


def _rel(a, b) -> float:
    return float(np.linalg.norm(a) / np.linalg.norm(b))


@pytest.mark.parametrize("mesh_name,construction", CASES)
def test_bracket_identities_to_round_off(mesh_name, construction):
    basis = _basis(mesh_name, construction)
    mesh, sb = basis.mesh, basis.scalar
    p1 = ("jittered", "flipped", "uv", "hemisphere", "jittered_speck")
    assert basis.construction == ("p1" if mesh_name in p1 else "hodge") or (
        not construction.startswith("auto"))
    rng = np.random.default_rng(0)
    a, b = rng.standard_normal((2, basis.size))
    U, V = basis.field(a), basis.field(b)
    CU = covder.nabla_u_matrix(basis, U)
    BU, BV = covder.lie_bracket_matrix(basis, U), covder.lie_bracket_matrix(basis, V)
    # measured ≤ 1.5e-15 in every case
    assert _rel(BU @ a, CU @ a) < RTOL  # [U, U] = 0
    assert _rel(BU @ b + BV @ a, BU @ b) < RTOL  # [U, V] = −[V, U]
    W = (covder.covariant_derivative(mesh, U, V, sb)
         - covder.covariant_derivative(mesh, V, U, sb))
    assert _rel(basis.coefficients(W) - BU @ b, BU @ b) < RTOL  # ∇̃_U V − ∇̃_V U = [U, V]


@pytest.mark.parametrize("mesh_name,construction", CASES)
def test_linearity_and_locality_to_round_off(mesh_name, construction):
    basis = _basis(mesh_name, construction)
    mesh, sb = basis.mesh, basis.scalar
    rng = np.random.default_rng(1)
    U, V, W = (basis.field(x) for x in rng.standard_normal((3, basis.size)))
    # property 3 as Figure 4 measures it (measured ≤ 1.2e-15)
    lhs = covder.covariant_derivative(mesh, U, V + 2.5 * W, sb)
    rhs = (covder.covariant_derivative(mesh, U, V, sb)
           + 2.5 * covder.covariant_derivative(mesh, U, W, sb))
    assert _rel(lhs - rhs, lhs) < RTOL
    # ∇̃_{fU} V = f ∇̃_U V at full resolution (the reduced Π does not commute with f:
    # property 5 of Figure 4, which converges like h); measured ≤ 7e-16
    f = sb.functions[:, 7]
    full = covder.covariant_derivative(mesh, f[:, None] * U, V, None)
    assert _rel(full - f[:, None] * covder.covariant_derivative(mesh, U, V, None), full) < RTOL


@pytest.mark.parametrize("mesh_name,construction", CASES)
def test_lemma_4(mesh_name, construction):
    basis = _basis(mesh_name, construction)
    rng = np.random.default_rng(2)
    div_free = np.isin(basis.kinds, (COEXACT, HARMONIC))
    U = basis.field(np.where(div_free, rng.standard_normal(basis.size), 0.0))
    C = covder.nabla_u_matrix(basis, U)
    skew = _rel(C + C.T, C)
    if basis.construction == "p1":
        assert skew < RTOL  # measured ≤ 9.5e-16
    else:  # the paper's discretisation: the discretisation error (module docstring)
        # measured 1.7e-2 (icosphere), 5.3e-2 (graded), 4.2e-2 (two spheres of level 2),
        # 0.12 (jittered: the barycentric dual of a Hodge basis on an obtuse mesh)
        assert 1e-4 < skew < 0.3
