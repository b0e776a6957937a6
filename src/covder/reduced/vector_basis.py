"""The vector half of the reduced eigenbases (:mod:`covder.reduced.basis`, Section 5.1):
:class:`VectorBasis`, N_D tangent face fields with ``∫⟨Ψ_i, Ψ_j⟩ = δ_ij``, built from
the vertex and face eigenpairs ("hodge") or from P1 eigenfunctions ("p1"), on closed
and open surfaces."""

from __future__ import annotations

import logging
import math
import os
import time

import numpy as np
import scipy.linalg as sla
from numpy.typing import NDArray

from covder.core import dec
from covder.core.mesh import Mesh
from covder.core.operators import face_frames
from covder.reduced.components import component_eigenpairs
from covder.reduced.eigensolver import CLUSTER_RTOL, EigenJob
from covder.reduced.eigensolver.memory import check_memory, vector_storage
from covder.reduced.forms import (
    COEXACT,
    EXACT,
    HARMONIC,
    boundary_harmonic_fields,
    harmonic_forms,
    hodge_frame_fields,
    p1_fields,
    p1_frame_fields,
    p1_harmonic_fields,
    p1_order,
    sharp_fields,
    stiffness_orthogonal,
    used_potentials,
    whitney_gram,
)
from covder.reduced.scalar_basis import (
    DEFAULT_N_SCALAR,
    ScalarBasis,
    check_boundary,
    constant_count,
    p1_eigenpairs,
    resolve_construction,
)

# the public module's logger: callers (make bench) listen to covder.reduced.basis
log = logging.getLogger("covder.reduced.basis")

#: boundary conditions of the vector fields on an open surface
VECTOR_BOUNDARIES = ("tangential", "normal")
#: fields per block where a frame-stored basis forms ambient values
_FIELD_BLOCK = 64


class VectorBasis:
    """``size`` orthonormal tangent face fields: eigen 1-forms of the 1-form Hodge
    Laplacian (``construction="hodge"``), or P1 gradients and rotated gradients
    (``"p1"``); ``"auto"`` picks by the mesh (basis docstring).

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
    boundary : "tangential" or "normal"
        The condition on an open surface (closed: ``"tangential"``, none applies).
    ambient_budget : float, optional
        Bytes up to which the fields are held ambient (:attr:`storage`
        ``"ambient"``: (size, m, 3) arrays, and the 1-forms of "hodge"); above it
        ``"frames"``: (size, m, 2) coefficients in each face's tangent frame
        (:func:`covder.core.operators.face_frames`; exact, the fields are tangent),
        two thirds of the fields' bytes and no 1-forms, "hodge" then forming them
        face chunk by face chunk without the (E, size) 1-forms. Default
        :data:`covder.reduced.eigensolver.memory.AMBIENT_STORAGE_BYTES`
        (:func:`~covder.reduced.eigensolver.memory.vector_storage`); 0 always
        frames, ``math.inf`` always ambient. A loaded or truncated basis keeps the
        storage it was saved with unless a budget is given.

    Raises
    ------
    ValueError
        On a size or ``n_scalar`` out of range, an unknown construction or boundary,
        or a boundary condition on a closed mesh.
    BasisMemoryError
        (a ``MemoryError``) where the estimated peak memory
        (:func:`covder.reduced.eigensolver.memory.vector_basis_bytes`) exceeds the
        memory available, before any work: the message gives the estimate and the
        largest size that fits.

    Examples
    --------
    >>> import numpy as np
    >>> from covder.shapes import icosphere
    >>> basis = VectorBasis(icosphere(2), 20, n_scalar=None)
    >>> basis.fields.shape, basis.construction, basis.kinds[:6]
    ((20, 320, 3), 'hodge', array([0, 0, 0, 1, 1, 1]))
    >>> basis.eigenvalues[:3].round(2), np.allclose(basis.gram(), np.eye(20))
    (array([2., 2., 2.]), True)

    Attributes
    ----------
    fields : (size, m, 3) float64
        Tangent face fields with ``Σ_f area_f ⟨Ψ_i, Ψ_j⟩ = δ_ij`` (to round-off).
        With frame storage a property that forms the ambient array from
        :attr:`frame_fields` on every access (a (size, m, 3) allocation each time);
        the basis's own methods and :meth:`component` / :meth:`pointwise_dot` work
        on the frame coefficients block by block.
    storage : str
        ``"ambient"`` or ``"frames"``, resolved.
    frame_fields : (size, m, 2) float64 or None
        ``"frames"``: the fields' coefficients in :attr:`face_frames`.
    eigenvalues : (size,) float64
        The 1-form eigenvalues, nondecreasing but for the P1 ordering convention
        (units 1 / length²).
    kinds : (size,) int
        0 exact (``d0 φ`` / ``∇φ``), 1 co-exact (``⋆ d ⋆ f`` / ``J∇φ``), 2 harmonic.
    construction : str
        ``"hodge"``, ``"p1"`` or ``"fields"`` (:meth:`from_fields`).
    one_forms : (size, E) float64 or None
        ``"hodge"`` with ambient storage: the 1-forms whose Whitney sharps are
        ``fields`` (None with frame storage).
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
        ambient_budget: float | None = None,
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
        self.boundary = check_boundary(mesh, boundary, VECTOR_BOUNDARIES, "tangential")
        self.construction = (construction if construction == "fields"
                             else resolve_construction(mesh, construction, dual))
        self.dual = dec.resolve_dual(mesh, dual) if mesh.closed else "barycentric"
        self.n_scalar = scalar.size if scalar is not None else n_scalar
        if self.n_scalar is not None and not (1 <= int(self.n_scalar) <= mesh.n_faces):
            raise ValueError(f"n_scalar must be in 1..{mesh.n_faces} or None; got {n_scalar}")
        self._scalar = scalar
        self.solver = solver
        self._frames: NDArray | None = None
        if ambient_budget is None and _data is not None and "frame_fields" in _data:
            ambient_budget = 0.0  # a loaded or truncated basis keeps its storage
        construction_kind = "p1" if self.construction == "fields" else self.construction
        self.storage = vector_storage(mesh, self.size, construction_kind, ambient_budget)
        if _data is None:
            check_memory("vector", mesh, self.size, construction=self.construction,
                         ambient_budget=ambient_budget)
            _data = (self._compute_hodge() if self.construction == "hodge"
                     else self._compute_p1() if mesh.closed else self._compute_p1_open())
        self.eigenvalues = np.asarray(_data["eigenvalues"], dtype=np.float64)
        self.kinds = np.asarray(_data["kinds"]).astype(np.int64)
        self.one_forms = self.cholesky = self.potentials = None
        self.potential_index = self.harmonic = None
        self.frame_fields = self._fields = None
        if self.construction == "hodge":
            self.cholesky = _data["cholesky"]
            if self.storage == "ambient":
                self.one_forms = _data.get("one_forms")
        elif self.construction == "p1":
            self.potentials = np.asarray(_data["potentials"], dtype=np.float64)
            self.potential_index = np.asarray(_data["potential_index"]).astype(np.int64)
            self.harmonic = np.asarray(_data["harmonic"], dtype=np.float64)
        if "frame_fields" in _data:
            self._hold(frames=np.asarray(_data["frame_fields"], dtype=np.float64))
            return
        if self.construction == "hodge":
            fields = (_data["fields"] if "fields" in _data
                      else sharp_fields(mesh, _data["one_forms"]))
        elif self.construction == "p1":
            fields = (_data["fields"] if "fields" in _data else p1_fields(
                mesh, self.potentials, self.potential_index, self.kinds, self.eigenvalues,
                self.harmonic))
        else:
            fields = _data["fields"]
        self._hold(fields=np.asarray(fields, dtype=np.float64))

    def _budget(self) -> float:
        """The ambient budget that keeps this basis's storage."""
        return math.inf if self.storage == "ambient" else 0.0

    def _hold(self, fields: NDArray | None = None, frames: NDArray | None = None) -> None:
        """Keep the fields in :attr:`storage`, given ambient or in frames."""
        m = self.mesh.n_faces
        given, shape = (fields, 3) if frames is None else (frames, 2)
        if given.shape != (self.size, m, shape):
            raise ValueError(f"{'fields' if frames is None else 'frame_fields'} must have "
                             f"shape ({self.size}, {m}, {shape}); got {given.shape}")
        self._component_coeffs: NDArray | None = None
        if self.storage == "ambient":
            self._fields = fields if frames is None else self._ambient(frames)
        else:
            self.frame_fields = frames if fields is None else np.ascontiguousarray(
                np.einsum("kfc,fac->kfa", fields, self.face_frames))

    @property
    def face_frames(self) -> NDArray[np.float64]:
        """(m, 2, 3) the orthonormal face frames ``(e_1, e_2 = n × e_1)`` of
        :attr:`frame_fields` (:func:`covder.core.operators.face_frames`; cached)."""
        if self._frames is None:
            self._frames = face_frames(self.mesh)
        return self._frames

    def face_frame_coefficients(self, faces: slice) -> NDArray[np.float64]:
        """The fields on a chunk of faces in their face frames, whichever the storage.

        Formed from the chunk only: no (size, m, 3) copy with either storage.

        Parameters
        ----------
        faces : slice
            The chunk, b faces.

        Returns
        -------
        (size, b, 2) float64
            ``P[i, f, a] = ⟨Ψ_i(f), e_a(f)⟩`` with :attr:`face_frames` (units of the
            fields); a view of :attr:`frame_fields` with frame storage.

        Examples
        --------
        >>> import numpy as np
        >>> from covder.shapes import icosphere
        >>> basis = VectorBasis(icosphere(1), 4, n_scalar=None)
        >>> P = basis.face_frame_coefficients(slice(3, 7))
        >>> E = basis.face_frames[3:7]
        >>> bool(np.allclose(np.einsum("kfa,fac->kfc", P, E), basis.fields[:, 3:7]))
        True
        """
        if self.storage == "ambient":
            # per face a (k, 3) @ (3, 2) product: one batched matmul, not an einsum
            P = np.matmul(self._fields[:, faces].transpose(1, 0, 2),
                          self.face_frames[faces].transpose(0, 2, 1))  # (b, k, 2)
            return P.transpose(1, 0, 2)
        return self.frame_fields[:, faces]

    def _ambient(self, frames: NDArray[np.float64]) -> NDArray[np.float64]:
        # Σ_a P[i, f, a] e_a(f) one component at a time: an einsum over the two frame
        # vectors is 4-7x slower (tiny inner dims); the same products and sum, so the
        # same bits. Field blocks keep the temporary at (_FIELD_BLOCK, m)
        E = self.face_frames
        out = np.empty(frames.shape[:2] + (3,))
        for i in range(0, frames.shape[0], _FIELD_BLOCK):
            P = frames[i:i + _FIELD_BLOCK]
            tmp = np.empty(P.shape[:2])
            for c in range(3):
                np.multiply(P[:, :, 0], E[:, 0, c], out=out[i:i + _FIELD_BLOCK, :, c])
                np.multiply(P[:, :, 1], E[:, 1, c], out=tmp)
                out[i:i + _FIELD_BLOCK, :, c] += tmp
        return out

    @property
    def fields(self) -> NDArray[np.float64]:
        """(size, m, 3) the tangent face fields (class docstring). With frame storage
        formed from :attr:`frame_fields` on every access: a (size, m, 3) allocation
        each time; :meth:`field_block`, :meth:`component`, :meth:`pointwise_dot` and
        the basis's own methods do not form it."""
        return self._fields if self.storage == "ambient" else self._ambient(self.frame_fields)

    def field_block(self, start: int, stop: int) -> NDArray[np.float64]:
        """(stop - start, m, 3): the ambient fields ``start..stop - 1``.

        A view of :attr:`fields` with ambient storage; with frame storage formed
        from those fields' frame coefficients only.

        Examples
        --------
        >>> from covder.shapes import icosphere
        >>> basis = VectorBasis(icosphere(2), 6, n_scalar=None, ambient_budget=0)
        >>> bool(np.allclose(basis.field_block(2, 4), basis.fields[2:4]))
        True
        """
        if self.storage == "ambient":
            return self._fields[start:stop]
        return self._ambient(self.frame_fields[start:stop])

    def component(self, c: int) -> NDArray[np.float64]:
        """(size, m): the ambient component ``c`` (0, 1, 2) of every field.

        A view of :attr:`fields` with ambient storage; with frame storage a new
        (size, m) array (a third of the ambient fields).

        Examples
        --------
        >>> from covder.shapes import icosphere
        >>> basis = VectorBasis(icosphere(2), 6, n_scalar=None, ambient_budget=0)
        >>> bool(np.allclose(basis.component(2), basis.fields[:, :, 2]))
        True
        """
        if self.storage == "ambient":
            return self._fields[:, :, c]
        return self._frame_component(self.frame_fields, c)

    def _frame_component(self, P: NDArray[np.float64], c: int) -> NDArray[np.float64]:
        # (j, m): ambient component c of the frame coefficients P (j, m, 2)
        E = self.face_frames
        return P[:, :, 0] * E[:, 0, c] + P[:, :, 1] * E[:, 1, c]

    def pointwise_dot(self, W: NDArray[np.float64]) -> NDArray[np.float64]:
        """(m, size): ``⟨W_f, Ψ_i(f)⟩`` on every face for an (m, 3) array W.

        W's normal part drops out with frame storage (the fields are tangent).

        Examples
        --------
        >>> from covder.shapes import icosphere
        >>> basis = VectorBasis(icosphere(2), 6, n_scalar=None)
        >>> W = basis.mesh.project_to_faces(basis.mesh.barycenters[:, ::-1])
        >>> bool(np.allclose(basis.pointwise_dot(W), np.einsum("fc,kfc->fk", W, basis.fields)))
        True
        """
        if self.storage == "ambient":
            return np.einsum("fd,kfd->fk", W, self._fields)
        Wa = np.einsum("fc,fac->fa", W, self.face_frames)
        return np.einsum("fa,kfa->fk", Wa, self.frame_fields)

    @classmethod
    def from_fields(
        cls, mesh: Mesh, fields: NDArray[np.float64], *, scalar: ScalarBasis | None = None,
        eigenvalues: NDArray[np.float64] | None = None, kinds: NDArray | None = None,
        ambient_budget: float | None = None,
    ) -> VectorBasis:
        """A basis of given fields, assumed L²-orthonormal (``gram()`` checks it).

        Parameters
        ----------
        mesh : Mesh
        fields : (k, m, 3) float64
            Tangent face fields.
        scalar : ScalarBasis, optional
            For the reduced operators (None: full resolution).
        eigenvalues : (k,) float64, optional
            Default NaN.
        kinds : (k,) int, optional
            Default -1 (unknown).
        ambient_budget : float, optional
            As for the constructor.

        Returns
        -------
        VectorBasis
            ``construction == "fields"``.

        Examples
        --------
        >>> from covder.shapes import icosphere
        >>> mesh = icosphere(2)
        >>> hodge = VectorBasis(mesh, 6, n_scalar=None)
        >>> basis = VectorBasis.from_fields(mesh, hodge.fields)
        >>> basis.construction, basis.size, bool(np.allclose(basis.gram(), np.eye(6)))
        ('fields', 6, True)
        """
        fields = np.asarray(fields, dtype=np.float64)
        k = fields.shape[0]
        return cls(mesh, k, None if scalar is None else scalar.size, scalar=scalar,
                   ambient_budget=ambient_budget,
                   _data={"construction": "fields", "fields": fields,
                          "eigenvalues": np.full(k, np.nan) if eigenvalues is None
                          else eigenvalues,
                          "kinds": np.full(k, -1) if kinds is None else kinds})

    def combined(self, Q: NDArray[np.float64], *, scalar: ScalarBasis | None = None
                 ) -> VectorBasis:
        """The basis (:meth:`from_fields`) of the fields ``Σ_k Q[k, r] Ψ_k``, in this
        basis's storage (with frames the ambient fields are never formed).

        Parameters
        ----------
        Q : (size, r) float64
            Orthonormal columns, for the result to be orthonormal.
        scalar : ScalarBasis, optional
            For the reduced operators of the result.

        Returns
        -------
        VectorBasis
            ``construction == "fields"``, r fields.

        Examples
        --------
        >>> from covder.shapes import icosphere
        >>> basis = VectorBasis(icosphere(2), 6, n_scalar=None, ambient_budget=0)
        >>> Q = np.linalg.qr(np.arange(18.0).reshape(6, 3) ** 0.5)[0]
        >>> sub = basis.combined(Q)
        >>> sub.storage, bool(np.allclose(sub.gram(), np.eye(3)))
        ('frames', True)
        """
        Q = np.asarray(Q, dtype=np.float64)
        if Q.ndim != 2 or Q.shape[0] != self.size:
            raise ValueError(f"Q must have shape ({self.size}, r); got {Q.shape}")
        if self.storage == "ambient":
            return VectorBasis.from_fields(self.mesh, np.einsum("kr,kfc->rfc", Q, self._fields),
                                           scalar=scalar, ambient_budget=math.inf)
        r = Q.shape[1]
        sub = VectorBasis(self.mesh, r, None if scalar is None else scalar.size,
                          scalar=scalar, ambient_budget=0.0,
                          _data={"construction": "fields", "eigenvalues": np.full(r, np.nan),
                                 "kinds": np.full(r, -1), "frame_fields": np.einsum(
                                     "kr,kfa->rfa", Q, self.frame_fields)})
        sub._frames = self._frames
        return sub

    # -- construction
    def _compute_hodge(self) -> dict:
        mesh = self.mesh
        t0 = time.perf_counter()
        nd = self.size
        g = mesh.genus
        nc = mesh.n_components  # one constant per component in each scalar problem
        scale = 1.0 / mesh.total_area
        extra = 12
        # a closed surface has V - c exact and F - c co-exact eigenforms (plus 2g)
        max0, max2 = mesh.n_vertices - nc, mesh.n_faces - nc
        if nd > max0 + max2 + 2 * g:
            raise ValueError(f"VectorBasis size {nd} exceeds the {max0 + max2 + 2 * g} "
                             f"non-zero-dimensional 1-form eigenspaces of this mesh")
        n0 = min(nd // 2 + extra, max0)
        n2 = min(nd // 2 + extra, max2)
        K0, M0 = dec.laplacian0_pencil(mesh, self.dual)
        K2, M2 = dec.laplacian2_pencil(mesh, self.dual)
        p0, p2 = mesh.vertices, mesh.barycenters
        lab0, lab2 = mesh.vertex_components, mesh.face_components
        sb = self._scalar
        while True:
            if (sb is not None and sb.construction == "hodge" and sb.dual == self.dual
                    and sb.size >= n2 + nc):
                # the co-exact forms come from the 2-form eigenfunctions the scalar
                # basis already holds: only the vertex problem is left to solve
                (w0, X0), = component_eigenpairs(mesh, [EigenJob(K0, M0, n0 + nc, scale, p0)],
                                                 [lab0], solver=self.solver)
                w2, X2 = sb.eigenvalues[: n2 + nc], sb.functions[:, : n2 + nc]
            else:
                # the vertex and face problems share the solver's threads
                (w0, X0), (w2, X2) = component_eigenpairs(
                    mesh, [EigenJob(K0, M0, n0 + nc, scale, p0),
                           EigenJob(K2, M2, n2 + nc, scale, p2)], [lab0, lab2],
                    solver=self.solver)
            w0, X0, w2, X2 = w0[nc:], X0[:, nc:], w2[nc:], X2[:, nc:]  # drop the constants
            lam = np.concatenate([np.zeros(2 * g), w0, w2])
            kinds = np.concatenate([np.full(2 * g, HARMONIC), np.full(w0.size, EXACT),
                                    np.full(w2.size, COEXACT)])
            comp = np.concatenate([np.zeros(2 * g, dtype=np.int64),
                                   mesh.vertex_components[np.argmax(np.abs(X0), axis=0)],
                                   mesh.face_components[np.argmax(np.abs(X2), axis=0)]])
            order = _cluster_order(lam, kinds, comp)[:nd]
            # each list must extend past the cut (or be complete), else an eigenvalue
            # below the cut could be missing from it
            cut = lam[order[-1]]
            grow0 = n0 < max0 and cut >= w0[-1]
            grow2 = n2 < max2 and cut >= w2[-1]
            if not (grow0 or grow2) and order.size == nd:
                break
            n0 = min(2 * n0, max0) if grow0 else n0
            n2 = min(2 * n2, max2) if grow2 else n2
        cols_h = np.flatnonzero(kinds[order] == HARMONIC)
        H = (harmonic_forms(mesh, self.dual, 2 * g, self.solver)[:, : cols_h.size]
             if cols_h.size else None)
        if self.storage == "frames":
            # the eigenvectors are handed over, so that each is released once its
            # basis columns are copied out
            eig = [(w0, X0), (w2, X2)]
            del w0, X0, w2, X2
            return self._compute_hodge_frames(t0, eig, H, lam[order], kinds[order],
                                              order - 2 * g)
        forms = _exact_coexact_forms(mesh, self.dual, (w0, X0), (w2, X2), kinds[order],
                                     order - 2 * g)
        if cols_h.size:
            forms[:, cols_h] = H
        t1 = time.perf_counter()
        G = whitney_gram(mesh, forms)  # the L² inner products of the Whitney images
        L = np.linalg.cholesky(G)
        # rows orthonormal: L⁻¹ formsᵀ, in place (formsᵀ is Fortran-ordered)
        forms = sla.solve_triangular(L, forms.T, lower=True, overwrite_b=True,
                                     check_finite=False)
        fields = sharp_fields(mesh, forms)
        log.info("VectorBasis(%d) on %d faces: eigen %.2f s, sharp %.2f s", nd, mesh.n_faces,
                 t1 - t0, time.perf_counter() - t1)
        return {"eigenvalues": lam[order], "kinds": kinds[order], "one_forms": forms,
                "cholesky": L, "fields": fields}

    def _compute_hodge_frames(self, t0: float, eig: list, H: NDArray | None,
                              lam: NDArray, kinds: NDArray, index: NDArray) -> dict:
        """The Hodge fields in frames without the (E, size) 1-forms
        (:func:`covder.reduced.forms.hodge_frame_fields`). ``eig`` holds the vertex
        and face eigenpairs, emptied here: each eigenvector block is released once
        the basis's columns, scaled by 1/√λ, are copied out of it."""
        ex = index[kinds == EXACT]
        scaled = []
        for which, cols in ((0, ex), (1, index[kinds == COEXACT] - eig[0][0].size)):
            w, X = eig[which]
            eig[which] = None
            Y = np.empty((X.shape[0], cols.size))
            np.take(X, cols, axis=1, out=Y)
            Y *= 1.0 / np.sqrt(w[cols])
            scaled.append(Y)
            del w, X
        order = np.concatenate([np.flatnonzero(kinds == kind)
                                for kind in (EXACT, COEXACT, HARMONIC)])
        t1 = time.perf_counter()
        L, frames = hodge_frame_fields(self.mesh, self.dual, scaled[0], scaled[1], H,
                                       order, self.face_frames)
        log.info("VectorBasis(%d) on %d faces: eigen %.2f s, sharp in frames %.2f s",
                 kinds.size, self.mesh.n_faces, t1 - t0, time.perf_counter() - t1)
        return {"eigenvalues": lam, "kinds": kinds, "cholesky": L, "frame_fields": frames}

    def _compute_p1(self) -> dict:
        mesh = self.mesh
        t0 = time.perf_counter()
        nd = self.size
        g2 = 2 * mesh.genus
        nc = mesh.n_components  # one constant per component
        maxp = mesh.n_vertices - nc
        if nd > 2 * maxp + g2:
            raise ValueError(f"VectorBasis size {nd} exceeds the {2 * maxp + g2} fields of "
                             f"the P1 construction on this mesh")
        npairs = min(maxp, -(-(nd - g2) // 2) + 12)
        sb = self._scalar
        while True:
            if (sb is not None and sb.construction == "p1" and sb.size >= npairs + nc):
                w, X = sb.eigenvalues[: npairs + nc], sb.vertex_eigenvectors[:, : npairs + nc]
            else:
                w, X = p1_eigenpairs(mesh, npairs + nc, self.solver)
            w, X = w[nc:], X[:, nc:]  # drop the constants
            # ∇φ and J∇φ of the same φ: the co-exact fields share the exact ones' columns
            lam, kinds, index, key, order = p1_order(g2, w, w, 0, nd)
            # the exact list must reach past the cut (or be complete), else a field
            # below the cut could be missing (the co-exact keys are larger still)
            if key[order[-1]] < w[-1] or npairs == maxp:
                break
            npairs = min(2 * npairs, maxp)
        harmonic = (p1_harmonic_fields(mesh, self.dual, g2, self.solver) if g2
                    else np.zeros((0, mesh.n_faces, 3)))
        kinds, lam, index = kinds[order], lam[order], index[order]
        # in frames the potentials are a view of the eigenvectors where they can be
        # (of the scalar basis's, when reused: no copy)
        potentials, index = used_potentials(X, index, kinds, view=self.storage == "frames")
        del X
        out = {"eigenvalues": lam, "kinds": kinds, "potentials": potentials,
               "potential_index": index, "harmonic": harmonic,
               **self._p1_fields(potentials, index, kinds, lam, harmonic)}
        log.info("VectorBasis(%d, p1) on %d faces: %.2f s", nd, mesh.n_faces,
                 time.perf_counter() - t0)
        return out

    def _p1_fields(self, potentials: NDArray, index: NDArray, kinds: NDArray,
                   lam: NDArray, harmonic: NDArray) -> dict:
        """The P1 fields as :attr:`storage` keeps them: ``{"fields": (size, m, 3)}``
        ambient, else ``{"frame_fields": (size, m, 2)}`` formed face chunk by face
        chunk without the ambient array (:func:`covder.reduced.forms.p1_frame_fields`)."""
        if self.storage == "frames":
            return {"frame_fields": p1_frame_fields(self.mesh, potentials, index, kinds, lam,
                                                    harmonic, self.face_frames)}
        return {"fields": p1_fields(self.mesh, potentials, index, kinds, lam, harmonic)}

    def _compute_p1_open(self) -> dict:
        """The P1 fields of an open surface with ``self.boundary`` (basis docstring,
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
        # one harmonic field per boundary loop beyond the first of its component
        nh = sum(max(c.boundary_loops - 1, 0) for c in mesh.components)
        ex_bc, co_bc = (("neumann", "dirichlet") if self.boundary == "tangential"
                        else ("dirichlet", "neumann"))
        n_inner = int(np.sum(~mesh.boundary_vertex_mask))
        # the constants in each pencil's kernel (closed components keep theirs in both)
        drop = {bc: constant_count(mesh, bc) for bc in ("neumann", "dirichlet")}
        cap = {"neumann": mesh.n_vertices - drop["neumann"],
               "dirichlet": n_inner - drop["dirichlet"]}
        if nd > cap[ex_bc] + cap[co_bc] + nh:
            raise ValueError(f"VectorBasis size {nd} exceeds the "
                             f"{cap[ex_bc] + cap[co_bc] + nh} fields of the P1 construction "
                             f"on this mesh")
        want = {bc: min(cap[bc], -(-(nd - nh) // 2) + 12) for bc in cap}
        sb = self._scalar
        while True:
            pairs = {}
            for bc in (ex_bc, co_bc):
                extra = drop[bc]  # the constants, dropped
                if (bc == "neumann" and sb is not None and sb.construction == "p1"
                        and sb.boundary == "neumann" and sb.size >= want[bc] + extra):
                    w = sb.eigenvalues[: want[bc] + extra]
                    X = sb.vertex_eigenvectors[:, : want[bc] + extra]
                else:
                    w, X = p1_eigenpairs(mesh, want[bc] + extra, self.solver, bc)
                pairs[bc] = (w[extra:], X[:, extra:])
            (we, Xe), (wc, Xc) = pairs[ex_bc], pairs[co_bc]
            # the co-exact potentials are columns we.size.. of [Xe, Xc]
            lam, kinds, index, key, order = p1_order(nh, we, wc, we.size, nd)
            # both lists must reach past the cut (or be complete)
            grow = [bc for bc, w in ((ex_bc, we), (co_bc, wc))
                    if want[bc] < cap[bc] and key[order[-1]] >= w[-1]]
            if not grow:
                break
            for bc in grow:
                want[bc] = min(2 * want[bc], cap[bc])
        X = np.hstack([stiffness_orthogonal(mesh, Xe, we), stiffness_orthogonal(mesh, Xc, wc)])
        harmonic = boundary_harmonic_fields(mesh, rotated=self.boundary == "tangential")
        kinds, lam, index = kinds[order], lam[order], index[order]
        potentials, index = used_potentials(X, index, kinds, view=self.storage == "frames")
        del X, Xe, Xc, pairs
        out = {"eigenvalues": lam, "kinds": kinds, "potentials": potentials,
               "potential_index": index, "harmonic": harmonic,
               **self._p1_fields(potentials, index, kinds, lam, harmonic)}
        log.info("VectorBasis(%d, p1, %s) on %d faces (open, %d loops): %.2f s", nd,
                 self.boundary, mesh.n_faces, nh + 1, time.perf_counter() - t0)
        return out

    def _state(self, size: int) -> dict:
        """The data of the leading ``size`` fields, as ``_data`` and ``save`` take it."""
        out = {"construction": self.construction, "eigenvalues": self.eigenvalues[:size],
               "kinds": self.kinds[:size]}
        if self.storage == "ambient":
            out["fields"] = self._fields[:size]
        else:
            out["frame_fields"] = self.frame_fields[:size]
        if not self.mesh.closed:
            out["boundary"] = self.boundary
        if self.construction == "hodge":
            if self.one_forms is not None:
                out["one_forms"] = self.one_forms[:size]
            out["cholesky"] = self.cholesky[:size, :size]
        elif self.construction == "p1":
            kinds = self.kinds[:size]
            out["potentials"], out["potential_index"] = used_potentials(
                self.potentials, self.potential_index[:size], kinds)
            out["harmonic"] = self.harmonic[: int(np.sum(kinds == HARMONIC))]
        return out

    # -- representation
    @property
    def discretisation(self) -> str:
        """What every operator of this basis follows: the scalar basis's
        :attr:`~covder.ScalarBasis.discretisation` (``"full resolution"`` without one:
        the face gradient of the fields' piecewise-constant components); on an open
        mesh with the fields' ``boundary`` condition."""
        sb = self.scalar
        rec = ("full resolution" if sb is None else "p1" if sb.construction == "p1"
               else f"hodge, {sb.dual} dual")
        return rec if self.mesh.closed else f"{rec}, {self.boundary}"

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
        (``None``: full resolution); nothing is recomputed.

        Passed this basis's own scalar basis (the same object), the cached
        :meth:`component_coefficients` carry over too.

        Parameters
        ----------
        scalar : ScalarBasis or None
            On the same mesh.

        Returns
        -------
        VectorBasis

        Raises
        ------
        ValueError
            If the scalar basis is on a mesh of another size.

        Examples
        --------
        >>> from covder.shapes import icosphere
        >>> mesh = icosphere(2)
        >>> basis = VectorBasis(mesh, 6, n_scalar=None)
        >>> basis.with_scalar(ScalarBasis(mesh, 10)).n_scalar
        10
        """
        if scalar is not None and scalar.mesh.n_faces != self.mesh.n_faces:
            raise ValueError(f"the scalar basis has {scalar.mesh.n_faces} faces, the vector "
                             f"basis {self.mesh.n_faces}")
        out = VectorBasis(self.mesh, self.size, None if scalar is None else scalar.size,
                          self.dual, scalar=scalar, solver=self.solver,
                          ambient_budget=self._budget(), _data=self._state(self.size))
        # the same mesh and fields: the frames, and with this basis's own scalar basis
        # the component coefficients, carry over (FluidModel.build passes the basis's
        # scalar basis; recomputing them is an O(F N k) pass)
        out._frames = self._frames
        if scalar is not None and scalar is self._scalar:
            out._component_coeffs = self._component_coeffs
        return out

    def coefficients(self, V: NDArray[np.float64]) -> NDArray[np.float64]:
        """Coefficients ``a_i = ∫⟨V, Ψ_i⟩`` of a face field (its L² projection).

        Parameters
        ----------
        V : (m, 3) float64

        Returns
        -------
        (size,) float64

        Raises
        ------
        ValueError
            If V is not an (m, 3) finite array.

        Examples
        --------
        >>> from covder.shapes import icosphere
        >>> basis = VectorBasis(icosphere(2), 6, n_scalar=None)
        >>> bool(np.allclose(basis.coefficients(basis.fields[2]), np.eye(6)[2]))
        True
        """
        V = self.mesh.check_face_field(V, "V")
        if self.storage == "ambient":
            return np.einsum("kfc,fc->k", self._fields, self.mesh.face_areas[:, None] * V)
        Va = np.einsum("fc,fac->fa", self.mesh.face_areas[:, None] * V, self.face_frames)
        return self.frame_fields.reshape(self.size, -1) @ Va.ravel()

    def field(self, a: NDArray[np.float64]) -> NDArray[np.float64]:
        """The field ``Σ a_i Ψ_i`` of a coefficient vector.

        Parameters
        ----------
        a : (size,) float64

        Returns
        -------
        (m, 3) float64

        Raises
        ------
        ValueError
            If ``a`` is not of shape (size,).

        Examples
        --------
        >>> from covder.shapes import icosphere
        >>> basis = VectorBasis(icosphere(2), 6, n_scalar=None)
        >>> basis.field(np.eye(6)[0]).shape
        (320, 3)
        """
        a = np.asarray(a, dtype=np.float64)
        if a.shape != (self.size,):
            raise ValueError(f"coefficients must have shape ({self.size},); got {a.shape}")
        if self.storage == "ambient":
            return np.einsum("k,kfc->fc", a, self._fields)
        Pa = (a @ self.frame_fields.reshape(self.size, -1)).reshape(-1, 2)
        return np.einsum("fa,fac->fc", Pa, self.face_frames)

    def project(self, V: NDArray[np.float64]) -> NDArray[np.float64]:
        """L² projection of a face field onto the span of the basis.

        Parameters
        ----------
        V : (m, 3) float64

        Returns
        -------
        (m, 3) float64

        Examples
        --------
        >>> from covder.shapes import icosphere
        >>> basis = VectorBasis(icosphere(2), 6, n_scalar=None)
        >>> bool(np.allclose(basis.project(basis.fields[4]), basis.fields[4]))
        True
        """
        return self.field(self.coefficients(V))

    def gram(self, weights: NDArray[np.float64] | None = None) -> NDArray[np.float64]:
        """``∫⟨Ψ_i, Ψ_j⟩`` — the identity to round-off; with ``weights`` w (one per
        face) ``Σ_f area_f w_f ⟨Ψ_i, Ψ_j⟩_f``.

        Parameters
        ----------
        weights : (m,) float64, optional

        Returns
        -------
        (size, size) float64

        Examples
        --------
        >>> from covder.shapes import icosphere
        >>> bool(np.allclose(VectorBasis(icosphere(2), 6, n_scalar=None).gram(), np.eye(6)))
        True
        """
        w = self.mesh.face_areas if weights is None else self.mesh.face_areas * weights
        if self.storage == "ambient":
            F = self._fields.reshape(self.size, -1)
            return (F * np.repeat(w, 3)[None]) @ F.T
        G = np.zeros((self.size, self.size))
        for f in range(0, self.mesh.n_faces, 4096):  # face blocks: no field-sized copy
            P = self.frame_fields[:, f:f + 4096].reshape(self.size, -1)
            G += (P * np.repeat(w[f:f + 4096], 2)[None]) @ P.T
        return 0.5 * (G + G.T)

    def component_coefficients(self) -> NDArray[np.float64]:
        """(3, N_f, size): scalar-basis coefficients of each ambient component of each
        field, ``C[c, :, i] = Φᵀ diag(area) Ψ_i^(c)`` (cached; needs a scalar basis)."""
        if self._component_coeffs is None:
            sb = self.scalar
            if sb is None:
                raise ValueError("component coefficients need a scalar basis (n_scalar)")
            a = self.mesh.face_areas
            if self.storage == "ambient":
                self._component_coeffs = np.stack(
                    [sb.functions.T @ (a[:, None] * self._fields[:, :, c].T) for c in range(3)]
                )
                return self._component_coeffs
            C = np.empty((3, sb.size, self.size))
            for i in range(0, self.size, _FIELD_BLOCK):  # field blocks: no (size, m) copy
                P = self.frame_fields[i:i + _FIELD_BLOCK]
                for c in range(3):
                    comp = self._frame_component(P, c)
                    C[c, :, i:i + _FIELD_BLOCK] = sb.functions.T @ (a[:, None] * comp.T)
            self._component_coeffs = C
        return self._component_coeffs

    def truncated(self, size: int) -> VectorBasis:
        """The leading ``size`` fields (no recomputation; spans are nested).

        Parameters
        ----------
        size : int
            At most :attr:`size`.

        Returns
        -------
        VectorBasis

        Raises
        ------
        ValueError
            If ``size`` exceeds this basis's.

        Examples
        --------
        >>> from covder.shapes import icosphere
        >>> VectorBasis(icosphere(2), 8, n_scalar=None).truncated(3).fields.shape
        (3, 320, 3)
        """
        if size > self.size:
            raise ValueError(f"cannot truncate a {self.size}-field basis to {size}")
        return VectorBasis(self.mesh, size, self.n_scalar, self.dual, scalar=self._scalar,
                           solver=self.solver, ambient_budget=self._budget(),
                           _data=self._state(size))

    # -- persistence
    def save(self, path: str | os.PathLike) -> None:
        """Save to an ``.npz``: the 1-forms ("hodge"), the P1 potentials and harmonic
        fields ("p1") or the fields themselves ("fields"); the fields of the first two
        are rebuilt on load (cheap sharps / gradients). With frame storage the frame
        coefficients (:attr:`frame_fields`), loaded back as they are.

        Parameters
        ----------
        path : str or PathLike

        Examples
        --------
        >>> import tempfile, pathlib
        >>> from covder.shapes import icosphere
        >>> mesh = icosphere(2)
        >>> basis = VectorBasis(mesh, 6, n_scalar=None)
        >>> path = pathlib.Path(tempfile.mkdtemp()) / "vector.npz"
        >>> basis.save(path)
        >>> bool(np.allclose(VectorBasis.load(mesh, path).fields, basis.fields))
        True
        """
        from covder.core.io import save_npz

        state = self._state(self.size)
        # the fields are rebuilt on load from what "p1" and "hodge" keep (a Hodge
        # basis moved from frames to ambient storage has no 1-forms: its fields stay)
        if "fields" in state and (self.construction == "p1" or "one_forms" in state):
            del state["fields"]
        state["construction"] = np.array(self.construction)
        if "boundary" in state:
            state["boundary"] = np.array(self.boundary)
        save_npz(path, compress=False, dual=np.array(self.dual),
                 n_scalar=np.array(-1 if self.n_scalar is None else self.n_scalar),
                 n_faces=np.array(self.mesh.n_faces), **state)

    @classmethod
    def load(
        cls, mesh: Mesh, path: str | os.PathLike, scalar: ScalarBasis | None = None,
        ambient_budget: float | None = None,
    ) -> VectorBasis:
        """Load a basis written by :meth:`save` for ``mesh``.

        Parameters
        ----------
        mesh : Mesh
        path : str or PathLike
        scalar : ScalarBasis, optional
            Supplies the saved ScalarBasis so it is not recomputed.
        ambient_budget : float, optional
            As for the constructor; by default a basis saved in frames stays in
            frames.

        Returns
        -------
        VectorBasis

        Raises
        ------
        ValueError
            If the file is for another number of faces, or ``scalar`` is too small.

        :meth:`save`'s example loads a basis back.
        """
        from covder.core.io import load_npz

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
                   scalar=scalar, ambient_budget=ambient_budget, _data=data)

    def __repr__(self) -> str:
        return (f"VectorBasis(size={self.size}, n_faces={self.mesh.n_faces}, "
                f"n_scalar={self.n_scalar}, construction={self.construction!r}, "
                f"dual={self.dual!r}, storage={self.storage!r})")


def _cluster_order(lam: NDArray[np.float64], kinds: NDArray, comp: NDArray[np.int64]
                   ) -> NDArray[np.intp]:
    """Candidates by eigenvalue; ties (one cluster within CLUSTER_RTOL) by kind, then
    by rank within their component (``comp``, the component each eigenvector lives
    on), then by component. The equal eigenvalues of identical components differ by
    round-off: which of them falls below the cut must not depend on it, and a cluster
    that the cut splits is shared member by member."""
    o = np.argsort(lam, kind="stable")
    w = lam[o]
    scale = float(np.abs(lam).max()) if lam.size else 1.0
    gap = np.diff(w) > CLUSTER_RTOL * np.maximum(np.abs(w[1:]), 1e-3 * scale)
    cluster = np.empty(lam.size, dtype=np.int64)
    cluster[o] = np.concatenate([[0], np.cumsum(gap)])
    rank = np.zeros(lam.size, dtype=np.int64)
    for key in set(zip(kinds.tolist(), comp.tolist(), strict=True)):
        sel = np.flatnonzero((kinds == key[0]) & (comp == key[1]))
        rank[sel] = np.arange(sel.size)
    return np.lexsort((comp, rank, kinds, cluster))


def _exact_coexact_forms(mesh: Mesh, dual: str, vertex: tuple[NDArray, NDArray],
                         face: tuple[NDArray, NDArray], kinds: NDArray, index: NDArray
                         ) -> NDArray[np.float64]:
    """(E, k) the ⋆1-orthonormal 1-forms ``d0 φ / √λ`` (exact: vertex eigenpairs) and
    ``⋆1⁻¹ d1ᵀ f / √λ`` (co-exact: face eigenpairs) of the basis's columns of those
    kinds; ``index`` numbers the candidates of both lists in turn (harmonic columns
    stay zero)."""
    (w0, X0), (w2, X2) = vertex, face
    S1 = dec.star1(mesh, dual).diagonal()
    forms = np.zeros((mesh.n_edges, kinds.size))
    ex = index[kinds == EXACT]
    co = index[kinds == COEXACT] - w0.size
    Y = dec.d0(mesh) @ X0[:, ex]
    Y *= 1.0 / np.sqrt(w0[ex])
    forms[:, np.flatnonzero(kinds == EXACT)] = Y
    Y = dec.d1(mesh).T.tocsr() @ X2[:, co]
    Y *= (1.0 / S1)[:, None]
    Y *= 1.0 / np.sqrt(w2[co])
    forms[:, np.flatnonzero(kinds == COEXACT)] = Y
    return forms


def check_vector_basis(basis: VectorBasis) -> VectorBasis:
    """``basis`` itself if it is a :class:`VectorBasis`.

    Parameters
    ----------
    basis : object

    Returns
    -------
    VectorBasis

    Raises
    ------
    ValueError
        Naming the type, for anything else.

    Examples
    --------
    >>> from covder.shapes import icosphere
    >>> basis = VectorBasis(icosphere(1), 4, n_scalar=None)
    >>> check_vector_basis(basis) is basis
    True
    """
    if not isinstance(basis, VectorBasis):
        raise ValueError(f"basis must be a covder.VectorBasis; got {type(basis).__name__}")
    return basis
