"""The problem every solver of :mod:`covder.reduced.eigensolver` takes: one pencil
``K x = λ M x`` and how many of its smallest eigenpairs are wanted."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from numpy.typing import NDArray

#: relative gap below which eigenvalues are treated as one cluster
CLUSTER_RTOL = 1e-6


@dataclass(frozen=True)
class EigenJob:
    """One pencil to solve: the k smallest eigenpairs of ``K x = λ M x``.

    Parameters
    ----------
    K, M : (n, n) sparse
        Symmetric positive semidefinite stiffness and diagonal positive mass.
    k : int
        How many eigenpairs.
    scale : float
        A typical eigenvalue magnitude (1 / area for the surface Laplacians, units
        1 / length²): it sets the shift below the spectrum, σ₀ = −0.01 scale, and
        the first guess of the cut through Weyl's law N(λ) ≈ λ / (4π scale).
    points : (n, 3) float64, optional
        Positions of the unknowns (vertices or barycenters), on which the smooth
        probe functions for canonicalisation and signs are evaluated.

    Examples
    --------
    >>> from covder.core import dec
    >>> from covder.shapes import icosphere
    >>> mesh = icosphere(1)
    >>> K, M = dec.laplacian0_pencil(mesh, "circumcentric")
    >>> job = EigenJob(K, M, 5, 1 / mesh.total_area, mesh.vertices)
    >>> job.k, job.K.shape
    (5, (42, 42))
    """

    K: sp.spmatrix
    M: sp.spmatrix
    k: int
    scale: float
    points: NDArray[np.float64] | None = None
