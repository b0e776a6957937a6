"""Repair on request (issue 23 item 4): every defect refused with a MeshError that names
it and says repair fixes it; repair_mesh / load_mesh(repair=True) / covder check
--repair OUT fix it with pymeshlab's filters and count what they changed.

The test meshes are covder.shapes.defects applied to icosphere(3) (642 vertices, 1,280
faces), written as OBJ files by hand (one vertex triple per face where unwelded)."""

from __future__ import annotations

import numpy as np
import pytest

import covder
from covder.core import measures
from covder.core.repair import REPAIR_KINDS, repair_mesh
from covder.core.validation import UnweldedMeshError
from covder.shapes import analytic as an
from covder.shapes import defects
from covder.tools.cli import main


def _write_obj(path, V, F):
    with open(path, "w") as fh:
        fh.writelines(f"v {x:.17g} {y:.17g} {z:.17g}\n" for x, y, z in V)
        fh.writelines(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in F)
    return path


def _same_surface(mesh, ref):
    """The same vertices (as a set) and the same faces on them, orientation included."""
    order = np.lexsort(mesh.vertices.T)
    ref_order = np.lexsort(ref.vertices.T)
    np.testing.assert_array_equal(mesh.vertices[order], ref.vertices[ref_order])
    to_ref = np.empty(mesh.n_vertices, dtype=np.int64)
    to_ref[order] = ref_order

    def canonical(F):
        F = np.array([np.roll(f, -int(np.argmin(f))) for f in F])
        return F[np.lexsort(F.T[::-1])]

    np.testing.assert_array_equal(canonical(to_ref[mesh.faces]), canonical(ref.faces))


CASES = {
    # name: (arrays, the refusal, the repair's counts)
    "duplicate faces": (lambda s: defects.with_duplicate_faces(s, 3),
                        r"duplicate faces 1280, 1281, 1282: .* removes them",
                        {"duplicate_faces": 3}),
    "bow-tie": (lambda s: defects.bow_tie(1),
                r"non-manifold vertices 18: .* splits them", {"split_vertices": 1}),
    "sliver": (lambda s: defects.with_sliver(s, 1e-13),
               r"degenerate faces .*: 0, 4; .* removes them",
               {"welded_vertices": 1, "zero_area_faces": 2}),
    "fin": (lambda s: defects.with_fin(s),
            r"non-manifold edges 0 .* removes the faces that make them non-manifold",
            {"non_manifold_edge_faces": 1, "unreferenced_vertices": 1}),
    "flipped face": (lambda s: defects.with_flipped_face(s, 7),
                     r"inconsistent orientation .* orients the faces coherently",
                     {"reoriented_faces": 1}),
}


@pytest.mark.parametrize("name", list(CASES))
def test_each_defect_is_refused_by_name_and_repaired(icosphere, name):
    s = icosphere(3)
    build, refusal, counts = CASES[name]
    V, F = build(s)
    with pytest.raises(covder.MeshError, match=refusal):
        covder.Mesh(V, F)
    v, f, report = repair_mesh(V, F)
    assert report.counts == {k: counts.get(k, 0) for k in REPAIR_KINDS}
    mesh = covder.Mesh(v, f)
    if name == "bow-tie":  # split into its two spheres, each closed and outward
        assert [(c.n_faces, c.genus) for c in mesh.components] == [(80, 0), (80, 0)]
        assert report.vertices == (83, 84) and report.faces == (160, 160)
    else:  # the icosphere again, vertex for vertex and face for face
        _same_surface(mesh, s)


def test_flipped_duplicate_is_removed_and_the_orientation_mended(icosphere):
    s = icosphere(3)
    V, F = defects.with_duplicate_faces(s, 3, flipped=True)
    with pytest.raises(covder.MeshError, match="duplicate faces 1280, 1281, 1282"):
        covder.Mesh(V, F)
    v, f, report = repair_mesh(V, F)
    # pymeshlab keeps one face of each pair, here once the flipped one: measured 1
    assert report.counts["duplicate_faces"] == 3 and report.counts["reoriented_faces"] <= 3
    _same_surface(covder.Mesh(v, f), s)


def test_a_closed_two_face_pillow_is_a_duplicate():
    V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]])
    with pytest.raises(covder.MeshError, match="duplicate faces 1: e.g. face 1 has the "
                                               r"vertices of face 0 \(\[0, 1, 2\]\)"):
        covder.Mesh(V, [[0, 1, 2], [0, 2, 1]])


def test_a_valid_mesh_is_left_alone(icosphere):
    s = icosphere(3)
    v, f, report = repair_mesh(s.vertices, s.faces)
    assert not report.changed and "nothing to repair" in str(report)
    np.testing.assert_array_equal(v, s.vertices)
    np.testing.assert_array_equal(f, s.faces)


def test_small_components_are_dropped_on_request():
    m = covder.shapes.sphere_with_speck(2)
    v, f, report = repair_mesh(m.vertices, m.faces, min_component_faces=21)
    assert report.counts["small_components"] == 1
    assert report.counts["small_component_faces"] == 20
    assert report.counts["unreferenced_vertices"] == 12
    assert "dropped 1 small components (20 faces)" in str(report)
    assert covder.Mesh(v, f).n_components == 1
    v, f, report = repair_mesh(m.vertices, m.faces, min_component_faces=20)
    assert not report.changed


def test_what_no_repair_can_read_is_refused(icosphere):
    s = icosphere(1)
    V = np.array(s.vertices)
    V[3] = np.nan
    with pytest.raises(covder.MeshError, match="non-finite"):
        repair_mesh(V, s.faces)
    with pytest.raises(covder.MeshError, match="outside"):
        repair_mesh(s.vertices, s.faces + 1)
    flat = np.zeros((3, 3))
    flat[1, 0] = flat[2, 0] = 1.0  # three collinear points: the only face has no area
    with pytest.raises(covder.MeshError, match="no faces are left after the repair"):
        repair_mesh(flat, [[0, 1, 2]])
    with pytest.raises(ValueError, match="weld_tolerance"):
        repair_mesh(s.vertices, s.faces, weld_tolerance=-1)
    with pytest.raises(ValueError, match="min_component_faces"):
        repair_mesh(s.vertices, s.faces, min_component_faces=1.5)


# --------------------------------------------------------------------------- unwelded
def test_unwelded_sphere_is_refused_then_repaired_with_transport_as_before(
        tmp_path, caplog, sphere_vector_basis):
    s = sphere_vector_basis.mesh  # icosphere(3)
    path = _write_obj(tmp_path / "unwelded.obj", *defects.unwelded(s))
    with pytest.raises(UnweldedMeshError, match=r"unwelded.obj: the surface is open: 3840 "
                       r"boundary edges .*: 3198 vertices coincide with others .*repair=True"):
        covder.load_mesh(path)
    mesh = covder.load_mesh(path, repair=True)
    assert "welded 3198 coincident vertices" in caplog.text
    assert mesh.closed and mesh.n_components == 1 and mesh.genus == 0
    _same_surface(mesh, s)
    # transport Γ_{U,π/2}(U) as on the original: the same basis (60 fields, N_f = 100)
    # on the repaired mesh; measured angle errors 0.022533 on both, equal to 1e-13
    t = np.pi / 2
    errors = []
    for basis in (sphere_vector_basis, covder.VectorBasis(mesh, 60)):
        U, exact = an.sphere_transport_reference(basis.mesh, t)
        ours = covder.parallel_transport(basis, U, U, t)
        a = basis.mesh.face_areas
        errors.append(float(np.sum(a * measures.angle_between(ours, exact)) / a.sum()))
    assert errors[0] < 0.03
    assert errors[1] == pytest.approx(errors[0], rel=1e-9)


def test_repair_that_leaves_a_hole_says_what_is_left(tmp_path, icosphere):
    s = icosphere(2)
    path = _write_obj(tmp_path / "holed.obj", s.vertices, s.faces[1:])
    with pytest.raises(covder.OpenMeshError, match=r"the surface is open: 3 boundary edges"
                       r".*closed=False accepts an open surface.*\(after the repair: .*nothing "
                       r"to repair\)"):
        covder.load_mesh(path, repair=True)
    assert covder.load_mesh(path, repair=True, closed=False).n_faces == 319
    with pytest.raises(ValueError, match="min_component_faces is a repair step"):
        covder.load_mesh(path, min_component_faces=10)


# --------------------------------------------------------------------------- command line
def test_check_refuses_then_repairs_an_unwelded_mesh(tmp_path, capsys, icosphere):
    s = icosphere(2)
    path = _write_obj(tmp_path / "unwelded.obj", *defects.unwelded(s))
    assert main(["check", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("covder: error: ")
    assert "798 vertices coincide with others" in err and "--repair OUT welds them" in err
    out_path = tmp_path / "fixed" / "sphere.ply"
    assert main(["check", str(path), "--repair", str(out_path)]) == 0
    out = capsys.readouterr().out
    assert "repaired: 960 -> 162 vertices, 320 -> 320 faces: welded 798 coincident" in out
    assert f"{out_path}: OK" in out and "1 connected component" in out
    _same_surface(covder.load_mesh(out_path), s)
    # --open reports the unwelded file as what it is, with the way forward
    assert main(["check", "--open", str(path)]) == 0
    out = capsys.readouterr().out
    assert "320 connected components" in out and "--repair OUT welds them" in out


def test_check_lists_the_components_and_drops_small_ones(tmp_path, capsys):
    path = tmp_path / "speck.ply"
    covder.save_mesh(covder.shapes.sphere_with_speck(2), path)
    assert main(["check", str(path)]) == 0
    out = capsys.readouterr().out
    assert "2 connected components (largest first):" in out
    assert "0: 320 faces, 162 vertices, closed, genus 0" in out
    assert "1: 20 faces, 12 vertices, closed, genus 0" in out
    out_path = tmp_path / "clean.ply"
    assert main(["check", str(path), "--repair", str(out_path),
                 "--min-component-faces", "21"]) == 0
    assert "dropped 1 small components (20 faces)" in capsys.readouterr().out
    assert covder.load_mesh(out_path).n_faces == 320
    assert main(["check", str(path), "--min-component-faces", "21"]) == 2
    assert "is a repair step" in capsys.readouterr().err
    assert main(["check", str(path), "--repair", str(out_path), "--components",
                 "largest"]) == 0
    assert "kept the largest of 2 components (320 of 340 faces)" in capsys.readouterr().out


def test_a_whole_component_turned_over_is_not_counted_as_reoriented(icosphere):
    s = icosphere(1)
    f = s.faces[:, ::-1].copy()
    _, _, report = repair_mesh(s.vertices, f)
    assert report.counts["reoriented_faces"] == 0
    f[3] = f[3, ::-1]  # one face against its (inside-out) neighbours: one to turn
    _, _, report = repair_mesh(s.vertices, f)
    assert report.counts["reoriented_faces"] == 1


def test_tiny_faces_are_measured_against_the_squared_mean_edge_length(icosphere):
    s = icosphere(2)
    h2 = s.mean_edge_length ** 2
    area = s.face_areas[s.edge_faces[0]].min()
    for factor, dropped in ((3.0, 0), (0.3, 2)):  # needles of factor * 1e-12 h^2
        v, f = defects.with_sliver(s, factor * 1e-12 * h2 / area)
        _, _, report = repair_mesh(v, f, weld_tolerance=0.0)
        assert report.counts["zero_area_faces"] == dropped, factor


# --------------------------------------------------------------------------- fresh checks
def test_a_fin_larger_than_the_surface_faces_is_the_face_removed(icosphere):
    # pymeshlab's own filter keeps the two largest faces of a non-manifold edge: a tall
    # fin would stay and a face of the sphere go; the dangling-face pass removes the fin
    s = icosphere(2)
    V, F = defects.with_fin(s, edge=5, height=3.0)
    v, f, report = repair_mesh(V, F)
    assert report.counts["non_manifold_edge_faces"] == 1
    _same_surface(covder.Mesh(v, f), s)


def test_an_open_fan_has_no_dangling_face():
    # three triangles around vertex 0: corners of one face and of three, but every edge
    # in at most two faces, so nothing is non-manifold and nothing is removed
    V = np.array([[0.0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [-1, 1, 0]])
    F = np.array([[0, 1, 2], [0, 2, 3], [0, 3, 4]])
    v, f, report = repair_mesh(V, F)
    assert not report.changed
    np.testing.assert_array_equal(f, F)


def test_a_split_bow_tie_keeps_both_copies_of_the_vertex_in_place():
    V, F = defects.bow_tie(1)
    v, f, report = repair_mesh(V, F)
    assert report.counts["split_vertices"] == 1
    # every repaired vertex is an input vertex, and the split one appears twice
    pts, counts = np.unique(v, axis=0, return_counts=True)
    np.testing.assert_array_equal(pts, np.unique(V, axis=0))
    assert sorted(counts.tolist())[-2:] == [1, 2]


def test_the_report_reads_before_and_after(icosphere):
    s = icosphere(2)
    v, f, report = repair_mesh(*defects.with_duplicate_faces(s, 3))
    assert str(report) == (f"{s.n_vertices} -> {s.n_vertices} vertices, 323 -> 320 faces: "
                           f"removed 3 duplicate faces")


@pytest.mark.parametrize("faces, match", [
    (np.array([0, 1, 2]), r"faces must have shape \(m, 3\)"),
    (np.array([[0, 1, 2, 3], [0, 0, 1, 2]]), r"got \(2, 4\)"),
    (np.zeros((0, 3), dtype=np.int64), "no faces"),
])
def test_faces_that_no_repair_can_read_are_refused_with_their_shape(icosphere, faces, match):
    s = icosphere(1)
    with pytest.raises(covder.MeshError, match=match):
        repair_mesh(s.vertices, faces)


# --------------------------------------------------------------------------- seed-1 survivors
def test_a_single_triangle_is_repaired_as_itself():
    V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0]])
    v, f, report = repair_mesh(V, [[0, 1, 2]])
    assert not report.changed and str(report).startswith("3 -> 3 vertices, 1 -> 1 faces")
    np.testing.assert_array_equal(f, [[0, 1, 2]])


def test_no_faces_left_says_what_was_removed():
    flat = np.zeros((3, 3))
    flat[1, 0] = flat[2, 0] = 1.0  # two corners coincide: welded, and the face is gone
    with pytest.raises(covder.MeshError) as err:
        repair_mesh(flat, [[0, 1, 2]])
    assert str(err.value) == ("no faces are left after the repair (3 -> 0 vertices, 1 -> 0 "
                              "faces: welded 1 coincident vertices, removed 1 zero-area faces)")


def test_a_pymeshlab_failure_is_a_mesh_error_naming_the_filter(icosphere, monkeypatch):
    from covder.core import repair

    class Failing:
        def __init__(self, ms):
            self.ms = ms

        def __getattr__(self, name):
            if name == "meshing_remove_duplicate_faces":
                def fail(**kw):
                    raise RuntimeError("filter crashed")
                return fail
            return getattr(self.ms, name)

    make = repair._meshset
    monkeypatch.setattr(repair, "_meshset", lambda v, f: Failing(make(v, f)))
    s = icosphere(1)
    with pytest.raises(covder.MeshError, match="^the repair failed in pymeshlab's "
                                               "meshing_remove_duplicate_faces: filter crashed$"):
        repair_mesh(s.vertices, s.faces)


# --------------------------------------------------------------------------- exploratory sample
# (seed 102, not scored)
def test_the_repair_s_edge_length_is_the_mesh_s(icosphere):
    from covder.core.repair import _mean_edge_length

    V = np.array([[0.0, 0, 0], [1, 0, 0], [0, 2, 0]])
    assert _mean_edge_length(V, np.array([[0, 1, 2]])) == pytest.approx((3 + np.sqrt(5)) / 3)
    m = covder.shapes.jittered_sphere(1)
    assert _mean_edge_length(m.vertices, m.faces) == pytest.approx(m.mean_edge_length,
                                                                   rel=1e-14)


# --------------------------------------------------------------------------- seed-2 survivors
def test_a_mesh_with_no_edge_length_is_not_welded():
    # all corners at one point: the weld tolerance would be 0, so no welding is tried;
    # the face has no area and goes
    with pytest.raises(covder.MeshError) as err:
        repair_mesh(np.zeros((3, 3)), [[0, 1, 2]])
    assert str(err.value) == ("no faces are left after the repair (3 -> 0 vertices, 1 -> 0 "
                              "faces: removed 1 zero-area faces)")


@pytest.mark.parametrize("bad", [-1, -20, 2.0, "3"])
def test_min_component_faces_must_be_a_non_negative_integer(icosphere, bad):
    s = icosphere(1)
    with pytest.raises(ValueError, match=rf"min_component_faces must be a non-negative "
                                         rf"integer; got {bad!r}"):
        repair_mesh(s.vertices, s.faces, min_component_faces=bad)
