"""covder.plotting draws tiny synthetic inputs to PNG files (no workflow, no bases)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from matplotlib.figure import Figure

from covder.plots import base as plotting

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def _drawn_png(path, size=None, min_ink=0.05, min_colours=50) -> np.ndarray:
    """The image at ``path`` as an (h, w, 3) array after checking that it is a PNG of
    ``size`` (w, h) pixels with something drawn on it: at least ``min_ink`` of its
    pixels differ from the background (its most common colour) and it holds at least
    ``min_colours`` distinct colours (a colour map, not only black lines)."""
    from PIL import Image

    assert path.read_bytes()[:8] == PNG_SIGNATURE
    with Image.open(path) as im:
        assert im.format == "PNG"
        if size is not None:
            assert im.size == size
        rgb = np.asarray(im.convert("RGB"))
    flat = rgb.reshape(-1, 3)
    colours, counts = np.unique(flat, axis=0, return_counts=True)
    background = colours[np.argmax(counts)]
    ink = np.any(flat != background, axis=1).mean()
    assert ink >= min_ink, f"only {ink:.1%} of the pixels are drawn"
    assert len(colours) >= min_colours, f"only {len(colours)} colours"
    return rgb


def _tangent_field(mesh, seed=0):
    """A smooth-ish tangent face field: the rotation about x, made tangent to faces."""
    x = mesh.barycenters
    return mesh.project_to_faces(np.cross(x, [1.0, 0.0, 0.0]) + 0.1 * seed)


@pytest.fixture(scope="module")
def sphere(icosphere):
    return icosphere(1)  # 80 faces: enough for a picture, instant to draw


def _sphere_table():
    rows = []
    for level, h in ((1, 0.6), (2, 0.3), (3, 0.15)):
        for pair, c in (("paper", 0.1), ("generic", 1.0)):
            for ns, p in ((0, 0.5), (25, 2.0)):
                rows.append({"level": level, "faces": 20 * 4**level, "h": h, "pair": pair,
                             "n_scalar": ns, "rmse": c * h**p, "rel_rmse": h**p})
    return pd.DataFrame(rows)


def _ellipsoid_table():
    rows = [{"level": level, "faces": 20 * 4**level, "h": h, "property": p,
             "rmse": 1e-15 if p == 3 else h ** (p / 3), "rel_rmse": h}
            for level, h in ((2, 0.25), (3, 0.13), (4, 0.065)) for p in range(3, 8)]
    return pd.DataFrame(rows)


def test_plot_convergence_labels_carry_slopes():
    df = pd.DataFrame({"h": [0.4, 0.2, 0.1], "rmse": [0.16, 0.04, 0.01], "k": ["a"] * 3})
    slopes = pd.DataFrame({"k": ["a"], "slope": [2.0]})
    ax = Figure().subplots()
    lines = plotting.plot_convergence(ax, df, ["k"], slopes=slopes, label=lambda k: k[0])
    assert list(lines) == [("a",)]
    assert lines[("a",)].get_label() == "a  (m = 2.00)"
    assert ax.get_xscale() == ax.get_yscale() == "log"


def test_plot_convergence_reads_a_slope_column_and_skips_zero_groups():
    df = pd.DataFrame({"h": [0.4, 0.2, 0.4, 0.2], "rmse": [0.1, 0.05, 0.0, 0.0],
                       "k": ["a", "a", "b", "b"], "slope": [1.0, 1.0, np.nan, np.nan]})
    lines = plotting.plot_convergence(Figure().subplots(), df, ["k"])
    assert list(lines) == [("a",)]  # b is zero everywhere: nothing to draw on a log axis
    assert "m = 1.00" in lines[("a",)].get_label()


def test_plot_face_field_and_function(tmp_path, sphere):
    fig = Figure(figsize=(6, 3))
    a1 = fig.add_subplot(1, 2, 1, projection="3d")
    a2 = fig.add_subplot(1, 2, 2, projection="3d")
    U = _tangent_field(sphere)
    sm = plotting.plot_face_field(a1, sphere.vertices, sphere.faces, U, n_arrows=50,
                                  title="U")
    # the colour range is the field's norm range, from 0
    assert sm.norm.vmin == 0
    assert sm.norm.vmax == pytest.approx(np.linalg.norm(U, axis=1).max())
    assert a1.get_title() == "U"
    z = sphere.barycenters[:, 2]
    sm = plotting.plot_face_function(a2, sphere.vertices, sphere.faces, z, title="z")
    # symmetric range for signed functions, just covering the values
    assert sm.norm.vmin == -sm.norm.vmax == pytest.approx(-np.abs(z).max())
    fig.savefig(tmp_path / "panels.png", dpi=50)
    rgb = _drawn_png(tmp_path / "panels.png", size=(300, 150))
    # the signed function is drawn with both ends of its diverging map: the right panel
    # holds reddish and bluish pixels
    right = rgb[:, 150:].reshape(-1, 3).astype(int)
    assert np.any(right[:, 0] - right[:, 2] > 80) and np.any(right[:, 2] - right[:, 0] > 80)


def test_plot_face_field_rejects_a_wrong_shape(sphere):
    ax = Figure().add_subplot(projection="3d")
    with pytest.raises(ValueError, match="field must have shape"):
        plotting.plot_face_field(ax, sphere.vertices, sphere.faces, np.zeros((3, 3)))
    with pytest.raises(ValueError, match="values must have shape"):
        plotting.plot_face_function(ax, sphere.vertices, sphere.faces, np.zeros(3))


def test_fig03_writes_a_png(tmp_path, sphere):
    U = _tangent_field(sphere)
    fields = {"vertices": sphere.vertices, "faces": sphere.faces, "U": U, "V": U,
              "reference": 0.5 * U, "ours": 0.45 * U}
    out = tmp_path / "sub" / "fig03.png"
    plotting.fig03(_sphere_table(), fields, out, n_scalar=25, dpi=60)
    _drawn_png(out)
    assert [p.name for p in out.parent.iterdir()] == ["fig03.png"]  # no temporary left


def test_fig04_writes_a_png(tmp_path, sphere):
    U = _tangent_field(sphere)
    fields = {"vertices": sphere.vertices, "faces": sphere.faces, "U": U, "V": U, "W": U,
              "f": sphere.barycenters[:, 0], "g": sphere.barycenters[:, 1],
              "index_U": 3, "index_V": 2, "index_W": 0}
    table = _ellipsoid_table()
    slopes = pd.DataFrame({"property": range(3, 8), "slope": [0.0, 1.3, 1.7, 2.0, 2.3]})
    out = tmp_path / "fig04.png"
    plotting.fig04(table, fields, out, slopes=slopes, n_scalar=100, dpi=60)
    _drawn_png(out)

