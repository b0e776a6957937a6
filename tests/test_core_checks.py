"""covder.core.checks (the shared argument checks) and covder.core.meshlab (pymeshlab's
loading and its TBB), each tested directly."""

from __future__ import annotations

import inspect
import sys

import numpy as np
import pytest

from covder.core import meshlab
from covder.core.checks import check_choice, check_time, removed_keywords


# --------------------------------------------------------------------------- check_time
@pytest.mark.parametrize("t, expected", [(2, 2.0), ("2.5", 2.5), (np.float32(0.5), 0.5),
                                         (-1e300, -1e300), (0, 0.0)])
def test_check_time_returns_a_float(t, expected):
    out = check_time(t)
    assert type(out) is float and out == expected


@pytest.mark.parametrize("t", [None, "soon", [1.0], object()])
def test_check_time_refuses_what_is_not_a_real_number(t):
    with pytest.raises(ValueError, match=r"^t must be a real number; got ") as err:
        check_time(t)
    assert err.value.__cause__ is None and err.value.__suppress_context__


@pytest.mark.parametrize("t", [np.nan, np.inf, -np.inf, "nan"])
def test_check_time_refuses_a_non_finite_time(t):
    with pytest.raises(ValueError, match=r"^t must be finite; got "):
        check_time(t)


# --------------------------------------------------------------------------- check_choice
def test_check_choice_returns_the_value_and_names_every_choice_otherwise():
    assert check_choice("hodge", ("p1", "hodge"), "discretisation") == "hodge"
    with pytest.raises(ValueError) as err:
        check_choice("HODGE", ("p1", "hodge", "dec"), "discretisation")
    assert str(err.value) == "discretisation must be one of 'p1', 'hodge', 'dec'; got 'HODGE'"


# --------------------------------------------------------------------------- removed_keywords
def test_removed_keywords_names_the_replacement_and_passes_everything_else():
    @removed_keywords(energy="pass energies=", size="pass n=")
    def design(mesh, energies=None, n=3):
        """Design a field."""
        return mesh, energies, n

    assert design(1, energies="killing", n=5) == (1, "killing", 5)
    assert design(2) == (2, None, 3)
    with pytest.raises(TypeError) as err:
        design(1, size=4)
    assert str(err.value) == ("test_removed_keywords_names_the_replacement_and_passes_"
                              "everything_else.<locals>.design(size=...) was removed: pass n=")
    with pytest.raises(TypeError, match=r"design\(energy=\.\.\.\) was removed: pass energies="):
        design(1, energy="killing", n=2)
    # functools.wraps: the signature and docstring seen by users are the function's own
    assert list(inspect.signature(design).parameters) == ["mesh", "energies", "n"]
    assert design.__doc__ == "Design a field."
    # a keyword Python itself refuses is still refused by Python
    with pytest.raises(TypeError, match="unexpected keyword"):
        design(1, colour="red")


# --------------------------------------------------------------------------- meshlab
def test_lagrange_tbb_is_none_without_lagrange_or_without_its_library(monkeypatch, tmp_path):
    import importlib.machinery
    import importlib.util

    monkeypatch.setattr(importlib.util, "find_spec", lambda name: None)
    assert meshlab._lagrange_tbb() is None
    # a namespace-less spec (no folders) and folders without the library
    spec = importlib.machinery.ModuleSpec("lagrange", None)
    monkeypatch.setattr(importlib.util, "find_spec", lambda name: spec)
    assert meshlab._lagrange_tbb() is None
    spec.submodule_search_locations = [str(tmp_path / "a"), str(tmp_path / "b")]
    assert meshlab._lagrange_tbb() is None
    (tmp_path / "b").mkdir()
    (tmp_path / "b" / "libtbb.so.12").write_bytes(b"")
    assert meshlab._lagrange_tbb() == str(tmp_path / "b" / "libtbb.so.12")


def test_preload_tbb_maps_lagrange_tbb_only_when_neither_package_is_loaded(monkeypatch):
    import ctypes

    calls = []

    def fake_cdll(path, mode=0):
        calls.append((path, mode))
        if path == "broken":
            raise OSError("not a shared object")

    monkeypatch.setattr(ctypes, "CDLL", fake_cdll)
    monkeypatch.setattr(meshlab, "_lagrange_tbb", lambda: "tbb.so")
    for name in ("pymeshlab", "lagrange"):
        monkeypatch.delitem(sys.modules, name, raising=False)
    monkeypatch.setitem(sys.modules, "pymeshlab", object())
    meshlab.preload_tbb()
    assert calls == []
    monkeypatch.delitem(sys.modules, "pymeshlab")
    monkeypatch.setitem(sys.modules, "lagrange", object())
    meshlab.preload_tbb()
    assert calls == []
    monkeypatch.delitem(sys.modules, "lagrange")
    meshlab.preload_tbb()
    assert calls == [("tbb.so", ctypes.RTLD_GLOBAL)]
    # an unloadable library is skipped, not raised; no library, no call
    monkeypatch.setattr(meshlab, "_lagrange_tbb", lambda: "broken")
    meshlab.preload_tbb()
    monkeypatch.setattr(meshlab, "_lagrange_tbb", lambda: None)
    meshlab.preload_tbb()
    assert calls == [("tbb.so", ctypes.RTLD_GLOBAL), ("broken", ctypes.RTLD_GLOBAL)]


def test_mesh_from_meshset_keeps_pymeshlab_vertices_and_faces():
    ms = meshlab.pymeshlab_module().MeshSet()
    ms.create_sphere(subdiv=1)
    m = ms.current_mesh()
    mesh = meshlab.mesh_from_meshset(ms)
    assert mesh.vertices.dtype == np.float64 and mesh.faces.dtype == np.int64
    np.testing.assert_array_equal(mesh.vertices, m.vertex_matrix())
    assert (mesh.n_faces, mesh.genus, mesh.n_components) == (80, 0, 1)
    assert sorted(map(sorted, mesh.faces.tolist())) == sorted(map(sorted,
                                                                  m.face_matrix().tolist()))
