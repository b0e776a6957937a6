"""Memory before the work: the peak memory of an eigensolve and of the reduced bases,
estimated from the mesh's size and the number of eigenpairs, and the check that
refuses a basis the machine cannot hold (issue 23).

The model follows what the solver holds (:mod:`covder.reduced.eigensolver`,
*Memory*): a slice's Lanczos basis, its Ritz vectors and the result, n doubles each
a vector, and its LDLᵀ factor (8-byte values and about 4 bytes of indices an entry);
a pencil that spills to disk holds, beyond the result, only the factor and a few
blocks. The factor's fill on a METIS nested-dissection ordering grows as n log₂ n
(:data:`FILL`, measured on the sphere's 2-form pencils: 2.95 at 81,920 unknowns,
3.13 at 1,310,720). The coefficients of the two paths and of the VectorBasis's
fields were fitted to the peaks of ``covder bench --tasks scale`` (peak RSS above
the mesh's set-up, one fresh process per basis); the bench's ``estimate_mb`` column
compares them with every measured row.
"""

from __future__ import annotations

import math
import os

__all__ = ["FILL", "SOLVER_BASE", "IN_MEMORY_PER_RESULT", "SPILLED_PER_RESULT",
           "VECTOR_BASE", "VECTOR_PEAK_PER_HELD", "P1_PEAK_PER_HELD", "P1_FRAMES_PER_PAIR",
           "AMBIENT_STORAGE_BYTES",
           "BasisMemoryError", "available_bytes", "eigensolve_bytes",
           "scalar_basis_bytes", "vector_basis_bytes", "vector_storage", "ambient_bytes",
           "largest_size", "check_memory"]

#: entries of L + U per n log₂ n unknowns of a METIS-ordered SuperLU factor
FILL = 3.1
#: bytes a basis's first eigensolve adds whatever its size: the solver's modules,
#: the pencil's ordering and the small projected matrices (fitted: 63 MiB)
SOLVER_BASE = 64 * 2**20
#: peak over the result of an in-memory eigensolve, beyond its factor: the Lanczos
#: basis (about 2.5 vectors a pair), the Ritz vectors and the result, held at once
#: (fitted to the ScalarBasis(200) rows of levels 5-7: 4.45)
IN_MEMORY_PER_RESULT = 4.45
#: the same for a pencil that spills its basis and Ritz vectors to disk: the result
#: (beside the factor, released before the Ritz vectors; level 8: 1.45x the result)
SPILLED_PER_RESULT = 1.0
#: a VectorBasis's peak while it forms its fields: a fixed part (the two pencils'
#: solver set-up, the sparse d0, d1, stars and Whitney maps; fitted: 265 MiB) and
#: this many times the arrays it holds (fields and 1-forms; their transposed copies
#: and the eigenvectors beside them; fitted to the VectorBasis(300) rows of levels
#: 5-7: 1.29)
VECTOR_BASE = 265 * 2**20
VECTOR_PEAK_PER_HELD = 1.29
#: the same for a P1 VectorBasis, whose gradients, rotated gradients and their
#: orthonormalised copies are all field-sized (fitted to VectorBasis(300) on the
#: jittered spheres of levels 5-6: 3.27 and 3.17 times its fields)
P1_PEAK_PER_HELD = 3.2
#: a P1 VectorBasis in frames forms its (N, F, 2) coefficients face chunk by face
#: chunk (:func:`covder.reduced.forms.p1_frame_fields`); beside them it holds the
#: potentials (a view of the P1 eigenvectors, one vertex vector a pair) and what
#: the eigensolve leaves in the process: this many vertex vectors a pair in all
#: (the peaks on the jittered spheres of levels 5 / 6 / 7, less the coefficients and
#: SOLVER_BASE: 4.0 / 3.3 / 2.3; the model is within 30 % of each peak)
P1_FRAMES_PER_PAIR = 3.0
#: a VectorBasis holds its fields in each face's tangent frame (N × F × 2, no
#: 1-forms) where its ambient arrays (fields N × F × 3 and, for "hodge", 1-forms
#: N × E: :func:`ambient_bytes`) would exceed this; a fixed size, not the memory
#: available, so that the storage, and the bits, do not depend on the machine
AMBIENT_STORAGE_BYTES = 4 * 2**30
_GIB = 1024.0**3


class BasisMemoryError(MemoryError):
    """A basis whose estimated peak memory exceeds the memory available: raised before
    any work, with the estimate and the largest size that fits.

    Attributes
    ----------
    need, available : float
        The estimated peak and the memory available, in bytes.
    fits : int
        The largest basis size whose estimate fits (0: none does).
    """

    def __init__(self, message: str, need: float, available: float, fits: int) -> None:
        super().__init__(message)
        self.need, self.available, self.fits = need, available, fits


def available_bytes() -> float:
    """Memory available to this process in bytes.

    ``MemAvailable`` of ``/proc/meminfo``, or less where a cgroup (v2) limit leaves
    less; ``COVDER_MEMORY_BYTES`` overrides both (``inf``: no check). Infinite where
    neither is known.

    Returns
    -------
    float
        Bytes.

    Examples
    --------
    >>> available_bytes() > 0
    True
    """
    env = os.environ.get("COVDER_MEMORY_BYTES")
    if env:
        return float(env)
    out = math.inf
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    out = 1024.0 * int(line.split()[1])
                    break
    except OSError:
        pass
    try:
        with open("/sys/fs/cgroup/memory.max") as fh:
            limit = fh.read().strip()
        with open("/sys/fs/cgroup/memory.current") as fh:
            used = int(fh.read().strip())
        if limit != "max":
            out = min(out, float(int(limit) - used))
    except (OSError, ValueError):
        pass
    return out


def _spills(n: int, k: int, results: float) -> bool:
    # slicing.spills_to_disk from the sizes alone (imported lazily: no cycle)
    from covder.reduced.eigensolver import slicing

    budget = max(slicing.workspace_bytes(), results)
    return 8.0 * n * slicing.VECTORS_PER_PAIR * k > budget + 16 * n * k


def eigensolve_bytes(n: int, k: int, results: float | None = None) -> float:
    """Estimated peak bytes of one pencil's eigensolve (``solver="auto"``).

    Parameters
    ----------
    n : int
        Unknowns of the pencil (vertices or faces).
    k : int
        Eigenpairs wanted.
    results : float, optional
        Bytes of the results of all pencils solved together (default: this one's,
        8 n k), which set the solver's workspace budget.

    Returns
    -------
    float
        Bytes above the pencil itself: the result, the Lanczos basis and Ritz vectors
        (unless spilled to disk) and the LDLᵀ factor.

    Examples
    --------
    >>> round(eigensolve_bytes(81920, 200) / 2**20)  # the level-6 sphere's 2-form pencil
    604
    >>> round(eigensolve_bytes(1310720, 200) / 2**20)  # level 8: spilled to disk
    2945
    """
    result = 8.0 * n * k
    factor = 12.0 * FILL * n * math.log2(max(n, 2))
    per = (SPILLED_PER_RESULT if _spills(n, k, result if results is None else results)
           else IN_MEMORY_PER_RESULT)
    return per * result + factor


def scalar_basis_bytes(mesh, size: int, construction: str) -> float:
    """Estimated peak bytes of ``ScalarBasis(mesh, size)`` above the mesh.

    Parameters
    ----------
    mesh : Mesh
    size : int
        N_f, the number of functions.
    construction : "hodge" or "p1"
        The basis's construction, resolved (``ScalarBasis.construction``; the
        mesh's default: :func:`covder.reduced.basis.resolve_construction`).

    Returns
    -------
    float
        Bytes: :data:`SOLVER_BASE` and the eigensolve of the 2-form pencil (F
        unknowns), or for ``"p1"`` that
        of the P1 pencil (V unknowns) plus the face functions and the two
        vertex-sized arrays of their orthonormalisation (V ≈ F / 2).

    Examples
    --------
    >>> from covder.shapes import icosphere
    >>> scalar_basis_bytes(icosphere(6), 200, "hodge") == SOLVER_BASE + eigensolve_bytes(81920, 200)
    True
    """
    if construction == "p1":
        return (SOLVER_BASE + eigensolve_bytes(mesh.n_vertices, size)
                + 16.0 * mesh.n_faces * size)
    return SOLVER_BASE + eigensolve_bytes(mesh.n_faces, size)


def ambient_bytes(mesh, size: int, construction: str) -> float:
    """Bytes of a VectorBasis's ambient arrays: fields (24 F per field) and, for
    ``"hodge"``, its 1-forms (8 E per field).

    Examples
    --------
    >>> from covder.shapes import icosphere
    >>> ambient_bytes(icosphere(2), 10, "hodge") == 8 * 10 * (3 * 320 + 480)
    True
    """
    per = 3.0 * mesh.n_faces + (mesh.n_edges if construction == "hodge" else 0)
    return 8.0 * size * per


def vector_storage(mesh, size: int, construction: str,
                   ambient_budget: float | None = None) -> str:
    """How a VectorBasis holds its fields: ``"ambient"`` ((N, F, 3), and the 1-forms
    of a Hodge basis) while :func:`ambient_bytes` is at most ``ambient_budget``, else
    ``"frames"`` ((N, F, 2) in each face's tangent frame).

    Parameters
    ----------
    mesh : Mesh
    size : int
    construction : "hodge" or "p1"
    ambient_budget : float, optional
        Bytes; default :data:`AMBIENT_STORAGE_BYTES`. 0 always picks frames,
        ``math.inf`` always ambient.

    Raises
    ------
    ValueError
        For a negative or NaN budget.

    Examples
    --------
    >>> from covder.tools.bench.scale import icosphere_sizes
    >>> [vector_storage(icosphere_sizes(L), 300, "hodge") for L in (7, 8)]
    ['ambient', 'frames']
    >>> vector_storage(icosphere_sizes(2), 10, "hodge", ambient_budget=0)
    'frames'
    """
    budget = AMBIENT_STORAGE_BYTES if ambient_budget is None else float(ambient_budget)
    if not budget >= 0:
        raise ValueError(f"ambient_budget must be a non-negative number of bytes; got "
                         f"{ambient_budget!r}")
    return "frames" if ambient_bytes(mesh, size, construction) > budget else "ambient"


def vector_basis_bytes(mesh, size: int, construction: str,
                       ambient_budget: float | None = None) -> float:
    """Estimated peak bytes of ``VectorBasis(mesh, size, n_scalar=None)`` above the mesh.

    Parameters
    ----------
    mesh : Mesh
    size : int
        N_D, the number of fields.
    construction : "hodge" or "p1"
        The basis's construction, resolved (as for :func:`scalar_basis_bytes`).
    ambient_budget : float, optional
        As the basis takes it: the storage follows :func:`vector_storage`.

    Returns
    -------
    float
        Bytes: the larger of its eigensolves (``"hodge"``: the vertex and face pencils
        of about ``size / 2 + 13`` pairs each, side by side; ``"p1"``: one P1 pencil)
        and the forming of its fields. Ambient: :data:`VECTOR_BASE` plus
        :data:`VECTOR_PEAK_PER_HELD` times the arrays it holds (fields, F × 3 per
        field, and the 1-forms, E per field; for ``"p1"`` :data:`P1_PEAK_PER_HELD`
        times its fields). Frames (``"hodge"``): :data:`VECTOR_BASE`, the two
        eigensolves' results (V + F per pair, held while the fields are formed face
        chunk by face chunk) and the frame coefficients (F × 2 per field); for
        ``"p1"`` :data:`SOLVER_BASE`, :data:`P1_FRAMES_PER_PAIR` vertex vectors a
        pair of its eigensolve and the frame coefficients. A scalar basis built
        for the reduced operators (``n_scalar``) is built later, on first use, and
        is not counted.

    Examples
    --------
    >>> from covder.shapes import icosphere
    >>> round(vector_basis_bytes(icosphere(4), 300, "hodge") / 2**20)
    333
    >>> round(vector_basis_bytes(icosphere(4), 300, "hodge", ambient_budget=0) / 2**20)
    298
    """
    F, V, E = mesh.n_faces, mesh.n_vertices, mesh.n_edges
    k = size // 2 + 13
    if construction == "p1":
        eig = SOLVER_BASE + eigensolve_bytes(V, k)
        if vector_storage(mesh, size, construction, ambient_budget) == "frames":
            return max(eig, SOLVER_BASE + P1_FRAMES_PER_PAIR * 8.0 * V * k + 16.0 * F * size)
        return max(eig, P1_PEAK_PER_HELD * 24.0 * F * size)
    results = 8.0 * (V + F) * k
    eig = SOLVER_BASE + eigensolve_bytes(V, k, results) + eigensolve_bytes(F, k, results)
    if vector_storage(mesh, size, construction, ambient_budget) == "frames":
        return max(eig, VECTOR_BASE + results + 16.0 * F * size)
    held = 24.0 * F * size + 8.0 * E * size
    return max(eig, VECTOR_BASE + VECTOR_PEAK_PER_HELD * held)


def largest_size(estimate, mesh, available: float, upper: int, **kw) -> int:
    """The largest size in 1..``upper`` whose ``estimate(mesh, size, **kw)`` fits in
    ``available`` bytes (0 where none does): the estimates grow with the size, so by
    bisection.

    Examples
    --------
    >>> from covder.shapes import icosphere
    >>> mesh = icosphere(4)
    >>> n = largest_size(scalar_basis_bytes, mesh, 80 * 2**20, 5000, construction="hodge")
    >>> need = [scalar_basis_bytes(mesh, m, "hodge") for m in (n, n + 1)]
    >>> n, need[0] <= 80 * 2**20 < need[1]
    (79, True)
    """
    lo, hi = 0, int(upper)
    while lo < hi:
        mid = (lo + hi + 1) // 2
        if estimate(mesh, mid, **kw) <= available:
            lo = mid
        else:
            hi = mid - 1
    return lo


def check_memory(kind: str, mesh, size: int, **kw) -> float:
    """Refuse a basis whose estimated peak exceeds the memory available.

    Parameters
    ----------
    kind : "scalar" or "vector"
        :class:`~covder.reduced.basis.ScalarBasis` or
        :class:`~covder.reduced.basis.VectorBasis`.
    mesh : Mesh
    size : int
        Its size (N_f or N_D).
    **kw
        ``construction`` (resolved), as for :func:`scalar_basis_bytes`, and for a
        VectorBasis its ``ambient_budget``.

    Returns
    -------
    float
        The estimate in bytes, when it fits.

    Raises
    ------
    BasisMemoryError
        Where the estimate exceeds :func:`available_bytes`, with the estimate and
        the largest size that fits.

    Examples
    --------
    >>> from covder.shapes import icosphere
    >>> check_memory("scalar", icosphere(2), 20, construction="hodge") < 2**30
    True
    """
    estimate = scalar_basis_bytes if kind == "scalar" else vector_basis_bytes
    need = estimate(mesh, size, **kw)
    have = available_bytes()
    if need <= have:
        return need
    fits = largest_size(estimate, mesh, have, size, **kw)
    name = "ScalarBasis" if kind == "scalar" else "VectorBasis"
    advice = (f"the largest size that fits is {fits}" if fits
              else "no size fits on this mesh; coarsen it or use a larger machine")
    raise BasisMemoryError(
        f"{name}({size}) on {mesh.n_faces} faces needs about {need / _GIB:.1f} GiB at its "
        f"peak and {have / _GIB:.1f} GiB are available: {advice} (the estimate is "
        f"covder.reduced.eigensolver.memory's model; COVDER_MEMORY_BYTES overrides the "
        f"available figure)", need, have, fits)
