"""covder.export (meshes and fields to VTK through meshio) and covder.compare (the
run-vs-run table comparison behind the reproducibility tests)."""

from __future__ import annotations

import meshio
import numpy as np
import pandas as pd
import pytest

from covder import shapes
from covder.core.io import save_npz
from covder.tools.cli import main
from covder.tools.compare import compare_table_dirs, compare_tables, is_timing_column
from covder.tools.export import fields_of_npz, npz_to_vtk, save_fields


@pytest.fixture(scope="module")
def sphere():
    return shapes.icosphere(1)


@pytest.mark.parametrize("ext", [".vtu", ".vtk"])
def test_face_and_vertex_fields_round_trip(tmp_path, sphere, ext):
    rng = np.random.default_rng(0)
    U = rng.standard_normal((sphere.n_faces, 3))
    f = rng.standard_normal(sphere.n_vertices)
    path = tmp_path / f"s{ext}"
    save_fields(path, sphere, cell_data={"U": U}, point_data={"f": f})
    back = meshio.read(path)
    np.testing.assert_allclose(back.points, sphere.vertices)
    np.testing.assert_array_equal(back.cells_dict["triangle"], sphere.faces)
    np.testing.assert_allclose(back.cell_data["U"][0], U)
    np.testing.assert_allclose(back.point_data["f"], f)
    assert [p.name for p in tmp_path.iterdir()] == [path.name]  # no temporary left


def test_wrong_field_shapes_are_rejected(tmp_path, sphere):
    with pytest.raises(ValueError, match=r"cell field 'U' has shape \(3, 3\)"):
        save_fields(tmp_path / "x.vtu", sphere, cell_data={"U": np.zeros((3, 3))})
    with pytest.raises(ValueError, match="point field 'f'"):
        save_fields(tmp_path / "x.vtu", sphere, point_data={"f": np.zeros(sphere.n_faces + 1)})
    assert not list(tmp_path.iterdir())


def test_npz_stacks_become_numbered_fields(sphere):
    m, n = sphere.n_faces, sphere.n_vertices
    arrays = {"vertices": sphere.vertices, "faces": sphere.faces,
              "fields": np.ones((3, m, 3)), "vorticity": np.ones((12, m)),
              "lines_0": np.ones((7, 3)), "phi": np.ones(n), "n_scalar": np.array(5)}
    cell, point = fields_of_npz(arrays, n, m)
    assert sorted(cell) == ["fields_0", "fields_1", "fields_2"] + [
        f"vorticity_{i:02d}" for i in range(12)]
    assert list(point) == ["phi"]


def test_cli_exports_an_experiment_and_errors_without_traceback(tmp_path, sphere, capsys):
    npz = tmp_path / "exp.npz"
    save_npz(npz, vertices=sphere.vertices, faces=sphere.faces,
             U=np.ones((sphere.n_faces, 3)))
    assert main(["export-vtk", str(npz), str(tmp_path / "exp.vtu")]) == 0
    assert "1 face field(s)" in capsys.readouterr().out
    assert meshio.read(tmp_path / "exp.vtu").cell_data["U"][0].shape == (sphere.n_faces, 3)
    bare = tmp_path / "bare.npz"
    save_npz(bare, U=np.ones((sphere.n_faces, 3)))
    assert main(["export-vtk", str(bare), str(tmp_path / "b.vtu")]) == 2
    assert "holds no 'vertices'/'faces'" in capsys.readouterr().err
    assert npz_to_vtk(bare, tmp_path / "b.vtu", mesh=sphere) == (1, 0)


def test_compare_tables_tolerance_and_timing_columns():
    a = pd.DataFrame({"level": [1, 2], "err": [1.0, 2.0], "time_expm": [0.1, 0.2],
                      "kind": ["x", "y"]})
    b = a.copy()
    b["time_expm"] = [5.0, 6.0]  # wall clock: ignored
    b.loc[1, "err"] = 2.0 * (1 + 1e-12)
    assert compare_tables(a, b, "t") == []
    b.loc[1, "err"] = 2.0 * (1 + 1e-8)
    assert compare_tables(a, b, "t") == [
        f"t.err: 1 value(s) differ, first at row 1: 2.0 vs {2.0 * (1 + 1e-8)!r}"]
    b.loc[1, "err"], b.loc[0, "kind"] = 2.0, "z"
    assert compare_tables(a, b, "t") == ["t.kind: row 0: 'x' vs 'z'"]
    assert is_timing_column("fig07_transport_smoothness", "time")
    assert not is_timing_column("fig13_periodic_frames", "time")  # simulated time
    assert not is_timing_column("fig13_periodic", "t")


def test_compare_table_dirs(tmp_path):
    for d in ("a", "b"):
        (tmp_path / d).mkdir()
        pd.DataFrame({"x": [1.0, np.nan]}).to_csv(tmp_path / d / "t.csv", index=False)
    pd.DataFrame({"x": [1.0]}).to_csv(tmp_path / "a" / "only.csv", index=False)
    n, problems = compare_table_dirs(tmp_path / "a", tmp_path / "b")
    assert n == 1 and problems == [f"only.csv: only in {tmp_path / 'a'}"]
    assert main(["compare-tables", str(tmp_path / "a"), str(tmp_path / "b")]) == 1
