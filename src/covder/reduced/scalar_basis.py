"""The scalar half of the reduced eigenbases (:mod:`covder.reduced.basis`, Section 5.1):
:class:`ScalarBasis`, N_f smooth face functions orthonormal in the area-weighted inner
product, the choice of construction ("hodge" or "p1") and the P1 eigenpairs with
their boundary conditions."""

from __future__ import annotations

import logging
import os
import time

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
from numpy.typing import NDArray

from covder.core import dec
from covder.core.mesh import Mesh
from covder.reduced.components import component_eigenpairs
from covder.reduced.eigensolver import EigenJob
from covder.reduced.eigensolver.memory import check_memory

# the public module's logger: callers (make bench) listen to covder.reduced.basis
log = logging.getLogger("covder.reduced.basis")

#: default N_f of the reduced directional derivative (see covder.operators)
DEFAULT_N_SCALAR = 100
CONSTRUCTIONS = ("auto", "hodge", "p1")
#: boundary conditions of the scalar functions on an open surface
SCALAR_BOUNDARIES = ("neumann", "dirichlet")


def resolve_construction(mesh: Mesh, construction: str = "auto", dual: str = "auto") -> str:
    """The concrete construction (``"hodge"`` or ``"p1"``) that ``construction`` stands
    for on ``mesh`` (basis docstring).

    Parameters
    ----------
    mesh : Mesh
    construction : "auto", "hodge" or "p1"
        ``"auto"`` is ``"hodge"`` when ``dual`` is explicit or the circumcentric dual
        is positive, else ``"p1"``; always ``"p1"`` on an open mesh.
    dual : str
        ``"auto"``, ``"circumcentric"`` or ``"barycentric"``.

    Returns
    -------
    str
        ``"hodge"`` or ``"p1"``.

    Raises
    ------
    ValueError
        On an unknown construction, or ``"hodge"`` on an open mesh.

    Examples
    --------
    >>> from covder.shapes import icosphere, jittered_sphere
    >>> resolve_construction(icosphere(2)), resolve_construction(jittered_sphere(2))
    ('hodge', 'p1')
    """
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


def p1_eigenpairs(mesh: Mesh, k: int, solver: str, boundary: str = "neumann"
                  ) -> tuple[NDArray, NDArray]:
    """The k smallest eigenpairs of the P1 pencil, M-orthonormal: Neumann (the
    components' constants first) or Dirichlet (the pencil of the interior vertices,
    zero on the boundary; a closed component keeps its constant). On several
    components, solved component by component (:mod:`covder.reduced.components`)."""
    K, M = dec.p1_pencil(mesh)
    if boundary == "neumann":
        job = EigenJob(K, M, k, 1.0 / mesh.total_area, mesh.vertices)
        return component_eigenpairs(mesh, [job], [mesh.vertex_components], solver=solver)[0]
    inner = np.flatnonzero(~mesh.boundary_vertex_mask)
    Ki = sp.csr_matrix(K)[inner][:, inner]
    Mi = sp.diags(M.diagonal()[inner])
    job = EigenJob(Ki, Mi, k, 1.0 / mesh.total_area, mesh.vertices[inner])
    w, Xi = component_eigenpairs(mesh, [job], [mesh.vertex_components[inner]],
                                 solver=solver)[0]
    X = np.zeros((mesh.n_vertices, Xi.shape[1]))
    X[inner] = Xi
    return w, X


def constant_count(mesh: Mesh, boundary: str = "neumann") -> int:
    """How many constants the scalar pencil's kernel holds: one per connected
    component (Neumann or closed), one per closed component (Dirichlet)."""
    if boundary == "neumann" or mesh.closed:
        return mesh.n_components
    return sum(1 for c in mesh.components if c.boundary_loops == 0)


def check_boundary(mesh: Mesh, boundary: str, allowed: tuple[str, ...], default: str) -> str:
    """``boundary`` if it is one of ``allowed`` and fits the mesh (closed: ``default``)."""
    if boundary not in allowed:
        raise ValueError(f"boundary must be one of {allowed}; got {boundary!r}")
    if mesh.closed and boundary != default:
        raise ValueError(f"boundary={boundary!r} needs an open mesh; this one is closed "
                         f"(no boundary condition applies)")
    return boundary


class ScalarBasis:
    """``size`` smooth face functions orthonormal in the area-weighted inner product
    (Section 5.1).

    The first eigenfunctions of the 2-form Hodge Laplacian ``⋆2 d1 ⋆1⁻¹ d1ᵀ``
    (``construction="hodge"``), or the face averages of the first P1 eigenfunctions,
    area-orthonormalised (``"p1"``); ``"auto"`` picks by the mesh (basis docstring).
    Before any work the basis estimates its peak memory
    (:func:`covder.reduced.eigensolver.memory.scalar_basis_bytes`) and refuses a
    size the machine cannot hold.

    Parameters
    ----------
    mesh : Mesh
    size : int
        N_f, the number of functions (at most the faces; for ``"p1"`` the vertices).
    dual : "auto", "circumcentric" or "barycentric"
        The Hodge stars' dual (see :mod:`covder.dec`).
    construction : "auto", "hodge" or "p1"
    boundary : "neumann" or "dirichlet"
        The condition on an open surface (closed: ``"neumann"``, none applies).
    solver : str
        The eigensolver (:data:`covder.eigensolver.SOLVERS`: ``"auto"`` is
        spectrum-slicing block Lanczos, ``"arpack"`` the textbook ``eigsh`` call);
        the result is the same to the solver tolerance.

    Raises
    ------
    ValueError
        On a size out of range, an unknown construction or boundary, or a boundary
        condition on a closed mesh.
    BasisMemoryError
        (a ``MemoryError``) where the estimated peak exceeds the memory available:
        the message gives the estimate and the largest size that fits.

    Examples
    --------
    >>> import numpy as np
    >>> from covder.shapes import icosphere
    >>> mesh = icosphere(2)
    >>> basis = ScalarBasis(mesh, 10)
    >>> basis.functions.shape, basis.construction, basis.eigenvalues[1:4].round(2)
    ((320, 10), 'hodge', array([2.05, 2.05, 2.05]))
    >>> a = mesh.face_areas
    >>> np.allclose(basis.functions.T @ (a[:, None] * basis.functions), np.eye(10))
    True

    Attributes
    ----------
    functions : (m, size) float64
        Column i is function i; ``functionsᵀ diag(area) functions = I``.
    eigenvalues : (size,) float64
        Nondecreasing (within the eigensolver's cluster tolerance), eigenvalue 0 (the
        constants, :attr:`n_constants`) first. Units 1 / length². For
        ``"p1"`` the P1 eigenvalues λ_i of the vertex functions behind column i.
    n_constants : int
        How many leading functions are constants: one per connected component (its
        indicator function, normalised and positive; components in the order of
        :attr:`covder.Mesh.components`), with ``boundary="dirichlet"`` one per
        closed component. Every later function lives on one component.
    construction : str
        ``"hodge"`` or ``"p1"`` (always ``"p1"`` on an open mesh).
    boundary : str
        ``"neumann"`` or ``"dirichlet"`` on an open mesh (basis docstring, *Open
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
        self.boundary = check_boundary(mesh, boundary, SCALAR_BOUNDARIES, "neumann")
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
            check_memory("scalar", mesh, self.size, construction=self.construction)
            t = time.perf_counter()
            if self.construction == "hodge":
                K, M = dec.laplacian2_pencil(mesh, self.dual)
                job = EigenJob(K, M, self.size, 1.0 / mesh.total_area, mesh.barycenters)
                w, X = component_eigenpairs(mesh, [job], [mesh.face_components],
                                            solver=solver)[0]
            else:
                w, Xv = p1_eigenpairs(mesh, self.size, solver, self.boundary)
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
    def n_constants(self) -> int:
        """The number of leading constant functions (class docstring)."""
        return min(self.size, constant_count(self.mesh, self.boundary))

    @property
    def discretisation(self) -> str:
        """What every operator of this basis follows (the docs' Conventions page): ``"hodge,
        <dual> dual"`` (the paper's face gradient, eq. 9) or ``"p1"`` (the exact
        gradient of the P1 functions), with ``", <boundary>"`` on an open mesh."""
        rec = f"hodge, {self.dual} dual" if self.construction == "hodge" else "p1"
        return rec if self.mesh.closed else f"{rec}, {self.boundary}"

    @property
    def vertex_functions(self) -> NDArray[np.float64] | None:
        """``"p1"``: (n, size) the P1 functions whose face averages are ``functions``
        (``vertex_eigenvectors @ L⁻ᵀ``); None for ``"hodge"``.

        A triangular solve on every access, not cached (n × size doubles, as much
        again as the eigenvectors): the library's products with a few coefficient
        columns go through :meth:`vertex_function` instead."""
        if self.vertex_eigenvectors is None:
            return None
        return sla.solve_triangular(self.cholesky, self.vertex_eigenvectors.T, lower=True).T

    def vertex_function(self, c: NDArray[np.float64]) -> NDArray[np.float64]:
        """``"p1"``: the P1 (vertex) function(s) of coefficients, ``vertex_functions @
        c`` without forming ``vertex_functions``.

        Parameters
        ----------
        c : (size,) or (size, k) float64

        Returns
        -------
        (n,) or (n, k) float64
            Vertex values.

        Raises
        ------
        ValueError
            On a ``"hodge"`` basis (it has no vertex functions).

        Examples
        --------
        >>> from covder.shapes import jittered_sphere
        >>> basis = ScalarBasis(jittered_sphere(2), 6)
        >>> basis.construction, basis.vertex_function(np.ones(6)).shape
        ('p1', (162,))
        """
        if self.vertex_eigenvectors is None:
            raise ValueError("vertex_function needs a P1 basis (construction='p1'); this "
                             f"one is {self.construction!r}")
        return self.vertex_eigenvectors @ sla.solve_triangular(self.cholesky.T, c, lower=False)

    def coefficients(self, f: NDArray[np.float64]) -> NDArray[np.float64]:
        """Coefficients ``Φᵀ diag(area) f`` of face function(s) f.

        Parameters
        ----------
        f : (m,) or (m, c) float64
            Face values.

        Returns
        -------
        (size,) or (size, c) float64

        Examples
        --------
        >>> from covder.shapes import icosphere
        >>> basis = ScalarBasis(icosphere(2), 10)
        >>> bool(np.allclose(basis.coefficients(basis.functions[:, 3]), np.eye(10)[3]))
        True
        """
        a = self.mesh.face_areas
        f = np.asarray(f, dtype=np.float64)
        return self.functions.T @ (a[:, None] * f if f.ndim == 2 else a * f)

    def function(self, c: NDArray[np.float64]) -> NDArray[np.float64]:
        """Face function(s) from coefficients, ``Φ c``.

        Parameters
        ----------
        c : (size,) or (size, k) float64

        Returns
        -------
        (m,) or (m, k) float64

        Examples
        --------
        >>> from covder.shapes import icosphere
        >>> ScalarBasis(icosphere(2), 10).function(np.ones(10)).shape
        (320,)
        """
        return self.functions @ c

    def project(self, f: NDArray[np.float64]) -> NDArray[np.float64]:
        """Area-orthogonal projection Π f onto the span; column-wise on (m, c).

        Parameters
        ----------
        f : (m,) or (m, c) float64

        Returns
        -------
        (m,) or (m, c) float64
            ``Φ Φᵀ diag(area) f``.

        Examples
        --------
        >>> from covder.shapes import icosphere
        >>> mesh = icosphere(2)
        >>> basis = ScalarBasis(mesh, 4)  # the constant and x, y, z
        >>> x = mesh.barycenters[:, 0]
        >>> float(np.abs(basis.project(x) - x).max() / np.abs(x).max()) < 0.05
        True
        """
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
        """The leading ``size`` functions (no recomputation).

        Parameters
        ----------
        size : int
            At most :attr:`size`.

        Returns
        -------
        ScalarBasis

        Raises
        ------
        ValueError
            If ``size`` exceeds this basis's.

        Examples
        --------
        >>> from covder.shapes import icosphere
        >>> ScalarBasis(icosphere(2), 10).truncated(4).functions.shape
        (320, 4)
        """
        if size > self.size:
            raise ValueError(f"cannot truncate a {self.size}-function basis to {size}")
        return ScalarBasis(self.mesh, size, self.dual if self.mesh.closed else "auto",
                           _data=self._state(size))

    def save(self, path: str | os.PathLike) -> None:
        """Write the basis to ``path`` (an uncompressed ``.npz``, atomically).

        Parameters
        ----------
        path : str or PathLike

        Examples
        --------
        >>> import tempfile, pathlib
        >>> from covder.shapes import icosphere
        >>> mesh = icosphere(2)
        >>> basis = ScalarBasis(mesh, 6)
        >>> path = pathlib.Path(tempfile.mkdtemp()) / "scalar.npz"
        >>> basis.save(path)
        >>> np.array_equal(ScalarBasis.load(mesh, path).functions, basis.functions)
        True
        """
        from covder.core.io import save_npz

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
        """A basis written by :meth:`save`, on the mesh it was built for.

        Parameters
        ----------
        mesh : Mesh
        path : str or PathLike

        Returns
        -------
        ScalarBasis

        Raises
        ------
        ValueError
            If the file's basis is for another number of faces.

        :meth:`save`'s example loads a basis back.
        """
        from covder.core.io import load_npz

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


#: a P1 basis's face averages are dependent when a Cholesky pivot of their Gram matrix
#: falls below this fraction of its largest diagonal entry (a kernel shows as ~1e-16;
#: genuine bases' smallest pivots measured ≥ 0.09 on a 13-vertex hemisphere)
GRAM_PIVOT_RTOL = 1e-10


def _face_orthonormal(mesh: Mesh, Xv: NDArray[np.float64]) -> tuple[NDArray, NDArray]:
    """Face averages of the vertex functions Xv, area-orthonormalised: (functions, L)
    with ``functions = face_averaging @ Xv @ L⁻ᵀ`` and L the Cholesky factor of the
    averages' Gram matrix (so every leading subset keeps its span).

    The Gram matrix is ``Xvᵀ (Aᵀ diag(area) A) Xv`` with the averaging A: a sparse
    vertex-by-vertex product, so the dense work runs over the n vertices (about half
    the faces), and the faces are formed once, from ``Xv L⁻ᵀ``."""
    A = dec.face_averaging(mesh)
    S = (A.T @ sp.diags(mesh.face_areas) @ A).tocsr()
    G = Xv.T @ (S @ Xv)
    try:
        L = np.linalg.cholesky(0.5 * (G + G.T))
        # a pivot at round-off level is a kernel too (G is PSD only up to round-off)
        if np.min(np.diag(L)) ** 2 <= GRAM_PIVOT_RTOL * np.max(np.diag(G)):
            raise np.linalg.LinAlgError
    except np.linalg.LinAlgError:  # a coarse mesh: averaging has a kernel among them
        raise ValueError(
            f"the face averages of the first {Xv.shape[1]} P1 eigenfunctions are linearly "
            f"dependent on this mesh ({mesh.n_vertices} vertices, {mesh.n_faces} faces): "
            f"ask for fewer functions or refine the mesh") from None
    return A @ sla.solve_triangular(L, Xv.T, lower=True).T, L


def as_scalar_basis(mesh: Mesh, n_scalar: int | ScalarBasis | None) -> ScalarBasis | None:
    """An integer N_f as a ScalarBasis built once (a ScalarBasis or None passes).

    Parameters
    ----------
    mesh : Mesh
    n_scalar : int, ScalarBasis or None

    Returns
    -------
    ScalarBasis or None

    Examples
    --------
    >>> from covder.shapes import icosphere
    >>> mesh = icosphere(2)
    >>> basis = as_scalar_basis(mesh, 10)
    >>> basis.size, as_scalar_basis(mesh, basis) is basis, as_scalar_basis(mesh, None)
    (10, True, None)
    """
    if n_scalar is None or isinstance(n_scalar, ScalarBasis):
        return n_scalar
    return ScalarBasis(mesh, int(n_scalar))
