"""Shared fixtures: meshes built in code, and the few bases several test files reuse.

Expensive objects (icospheres, eigenbases) are session-scoped and cached so the
default run stays well under a minute on two cores.
"""

from __future__ import annotations

import os

# Single-threaded BLAS for the test process, set before numpy is imported. The
# dense work here is small (k <= 100 Lanczos vectors); with several threads on a
# loaded two-core machine OpenBLAS oversubscribes and ScalarBasis(icosphere(4), 100)
# went from 0.4-3 s to 17-39 s (measured). One thread also makes round-off, and so
# the determinism tests, independent of the machine's load.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import functools  # noqa: E402

import numpy as np  # noqa: E402
import pytest  # noqa: E402

import covder  # noqa: E402
from covder import shapes  # noqa: E402


@functools.cache
def _icosphere(level: int) -> covder.Mesh:
    return shapes.icosphere(level)


@functools.cache
def _scalar_basis(level: int, size: int) -> covder.ScalarBasis:
    return covder.ScalarBasis(_icosphere(level), size)


@pytest.fixture(scope="session")
def icosphere():
    """``icosphere(level)``: the cached unit icosphere of that level."""
    return _icosphere


@pytest.fixture(scope="session")
def sphere_scalar_basis():
    """``sphere_scalar_basis(level, size)``: a cached ScalarBasis on the icosphere."""
    return _scalar_basis


@pytest.fixture(scope="session")
def sphere_vector_basis() -> covder.VectorBasis:
    """VectorBasis(icosphere(3), 60) with the default reduced scalar basis (N_f = 100),
    which is the cached ScalarBasis(icosphere(3), 100)."""
    return covder.VectorBasis(_icosphere(3), 60, scalar=_scalar_basis(3, 100))


def _perturbed_sphere(level: int = 2, seed: int = 1, radial: float = 0.15,
                     jitter: float = 0.03) -> covder.Mesh:
    """A seeded random perturbation of the icosphere (radial scaling plus Gaussian
    jitter). With the defaults at level 2: 7 obtuse corners and one edge with a
    negative cotan weight (measured), still a valid closed genus-0 mesh."""
    rng = np.random.default_rng(seed)
    s = _icosphere(level)
    v = s.vertices * (1.0 + radial * rng.uniform(-1.0, 1.0, (s.n_vertices, 1)))
    v = v + jitter * rng.normal(size=v.shape)
    return covder.Mesh(v, s.faces)


@pytest.fixture(scope="session")
def perturbed_sphere():
    """``perturbed_sphere(level=2, seed=1, radial=0.15, jitter=0.03)`` builder."""
    return _perturbed_sphere


@pytest.fixture(scope="session")
def random_sphere() -> covder.Mesh:
    """The default perturbed sphere (level 2, seed 1)."""
    return _perturbed_sphere()


def _two_triangles(apex_b=(0.3, -2.0, 0.0)) -> covder.Mesh:
    """Open mesh of two triangles sharing the edge (0, 1) in the z = 0 plane: face 0 =
    (0, 1, 2) with area 1/2, face 1 = (1, 0, 3) with area |apex_b_y| / 2."""
    v = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], apex_b])
    return covder.Mesh(v, np.array([[0, 1, 2], [1, 0, 3]]), closed=False)


@pytest.fixture(scope="session")
def two_triangles():
    """``two_triangles(apex_b=(0.3, -2, 0))`` builder of the open two-face mesh."""
    return _two_triangles


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20150101)
