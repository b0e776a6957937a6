"""covder.plots.interactive: the self-contained HTML views (issue 25), by hand on small
inputs, and the smoke workflow's four views opened in headless Chromium.

The browser tests need Debian's chromium (``apt-get install chromium``; .ci/run installs
it) and the playwright wheel (dev extra), which drives it without downloading a browser.
Where either is missing they skip saying so, except under CI (``CI`` set), where they
fail: CI must run them.
"""

from __future__ import annotations

import io
import os
import shutil
from pathlib import Path

import numpy as np
import pytest

from conftest import SMOKE_RESULTS
from covder.shapes import analytic as an

pytest.importorskip("plotly")
from covder.plots import interactive as iv  # noqa: E402

#: Every page stays below this (issue 25).
MAX_BYTES = 20_000_000
VIEWS = ("fig06_parallel_transport", "fig11_smoothest", "fig15_scan_pair", "open_surfaces")


# --------------------------------------------------------------------------- by hand
def test_vertex_values_are_area_weighted(two_triangles):
    m = two_triangles()
    x = np.array([1.0, 3.0])
    out = iv.vertex_values(m.vertices, m.faces, x)
    a = m.face_areas
    shared = np.intersect1d(m.faces[0], m.faces[1])
    only0 = np.setdiff1d(m.faces[0], shared)
    np.testing.assert_allclose(out[shared], (a[0] * 1 + a[1] * 3) / a.sum())
    np.testing.assert_allclose(out[only0], 1.0)
    stacked = iv.vertex_values(m.vertices, m.faces, np.stack([x, 2 * x]))
    np.testing.assert_allclose(stacked, np.stack([out, 2 * out]))


def test_arrow_faces_spread_and_bounded(icosphere):
    mesh = icosphere(4)
    faces = iv.arrow_faces(mesh.vertices, mesh.faces, 300)
    assert 150 <= faces.size <= 300 and np.all(np.diff(faces) > 0)
    np.testing.assert_array_equal(faces, iv.arrow_faces(mesh.vertices, mesh.faces, 300))
    # spread: every face of the sphere is within a few arrow spacings of an arrow
    bary = mesh.barycenters
    d = np.linalg.norm(bary[:, None, :] - bary[faces][None, :, :], axis=2).min(axis=1)
    assert d.max() < 3 * np.sqrt(4 * np.pi / faces.size)


def test_even_steps_keep_the_ends():
    np.testing.assert_array_equal(iv.even_steps(5, 31), np.arange(5))
    k = iv.even_steps(61, 31)
    assert k.size == 31 and k[0] == 0 and k[-1] == 60 and np.all(np.diff(k) > 0)


def _rotation_frames(mesh, n):
    U = an.sample_face_field(mesh, an.UNIT_SPHERE, an.rotation_field((0, 0, 1)))
    return [U * (1 + k) for k in range(n)]


def test_surface_view_states_and_offline_page(icosphere, tmp_path):
    mesh = icosphere(3)
    frames = _rotation_frames(mesh, 3)
    fig = iv.surface_view([iv.Panel("sphere", mesh.vertices, mesh.faces, frames)],
                          ["a", "b", "c"], title="test", slider="t = ")
    assert len(fig.frames) == 3 and len(fig.layout.sliders[0].steps) == 3
    # colour: one scale over all states, the largest |V| is the top level
    top = fig.frames[-1].data[0].intensity
    assert np.asarray(top).dtype == np.uint8 and np.asarray(top).max() == 255
    assert np.asarray(fig.frames[0].data[0].intensity).max() in (85, 86)  # 1/3 of it
    assert fig.frames[0].data[0].colorbar.ticktext == fig.frames[-1].data[0].colorbar.ticktext
    per_state = iv.surface_view([iv.Panel("s", mesh.vertices, mesh.faces, frames)],
                                ["a", "b", "c"], title="t", shared_scale=False)
    assert np.asarray(per_state.frames[0].data[0].intensity).max() == 255
    # arrows: polylines base -> tip -> barb -> tip -> barb, NaN; tip - base is the field
    # at the chosen faces, the longest 0.8 of the spacing between arrows
    line = fig.frames[-1].data[1]
    P = np.stack([line.x, line.y, line.z], axis=1).reshape(-1, 6, 3)
    assert np.isnan(P[:, 5]).all()
    A = P[:, 1] - P[:, 0]
    faces = iv.arrow_faces(mesh.vertices, mesh.faces, iv.MAX_ARROWS)
    V = frames[-1][faces]
    np.testing.assert_allclose(A / np.linalg.norm(A, axis=1).max(),
                               V / np.linalg.norm(V, axis=1).max(), atol=1e-5)
    spacing = np.sqrt(mesh.face_areas.sum() / faces.size)
    assert np.linalg.norm(A, axis=1).max() == pytest.approx(0.8 * spacing, rel=1e-5)
    np.testing.assert_allclose(P[:, 1], P[:, 3])  # both barbs hang off the tip
    # the barbs are in the face's plane: no normal component
    n = mesh.face_normals[faces]
    assert np.abs(np.sum((P[:, 2] - P[:, 1]) * n, axis=1)).max() < 1e-5
    path = tmp_path / "v.html"
    size = iv.write_view(fig, path)
    text = path.read_text()
    assert size == path.stat().st_size < MAX_BYTES
    assert "<script src=" not in text  # plotly.js is embedded: the page opens offline
    assert "Plotly.newPlot" in text and len(text) > 3_000_000


def test_surface_view_refuses_mismatched_states(icosphere):
    mesh = icosphere(1)
    with pytest.raises(ValueError, match="every panel needs 2 fields"):
        iv.surface_view([iv.Panel("s", mesh.vertices, mesh.faces, _rotation_frames(mesh, 3))],
                        ["a", "b"], title="t")


def test_fig06_frames_run_from_the_projection_to_the_transport(sphere_vector_basis):
    from covder.experiments.transport import transport_sphere_experiment

    _, arrays = transport_sphere_experiment(sphere_vector_basis, (60,), n_lines=5, n_frames=7)
    frames, times = arrays["frames"], arrays["frame_times"]
    assert frames.shape == (7, 1280, 3) and frames.dtype == np.float32
    np.testing.assert_allclose(times, np.linspace(0, 2 * np.pi, 7))
    scale = np.abs(arrays["ours"]).max()
    np.testing.assert_allclose(frames[-1], arrays["ours"], atol=1e-5 * scale)
    mesh = sphere_vector_basis.mesh
    start = mesh.project_to_faces(sphere_vector_basis.project(arrays["U"]))
    np.testing.assert_allclose(frames[0], start, atol=1e-5 * scale)
    fig = iv.fig06_view(arrays)
    assert [s.label for s in fig.layout.sliders[0].steps][-1] == "2.00π"


def test_vortex_view_checks_the_basis(icosphere):
    mesh = icosphere(1)
    arrays = {"vertices": mesh.vertices, "faces": mesh.faces, "times": np.arange(2.0),
              "coefficients": np.ones((2, 4))}
    with pytest.raises(ValueError, match="do not fit the basis"):
        iv.vortex_view(arrays, np.ones((3, mesh.n_faces, 3)), "t")


# --------------------------------------------------------------------------- in a browser
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
#: Debian's chromium, headless on a machine without a GPU: WebGL through SwiftShader;
#: no background networking (this machine's network is closed)
CHROMIUM_ARGS = ["--no-sandbox", "--disable-gpu", "--use-angle=swiftshader",
                 "--enable-unsafe-swiftshader", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync", "--no-first-run",
                 "--disable-quic"]


@pytest.fixture(scope="module")
def browser():
    reason = None
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        reason = "playwright is not installed (pip install -e '.[dev]')"
    if reason is None and CHROMIUM is None:
        reason = "no chromium on PATH (apt-get install chromium)"
    if reason is not None:
        if os.environ.get("CI"):
            pytest.fail(f"CI must run the browser tests: {reason}")
        pytest.skip(reason)
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        yield b
        b.close()


def _pixels(png: bytes) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=np.int16)


#: two animation frames: what plotly drew for the last change is on the canvas then
NEXT_PAINT = "() => new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))"


def open_view(page, path: Path) -> dict:
    """Load ``path`` in ``page``: its console errors, WebGL canvases, and screenshots of
    the first state and of the last (after animating to it)."""
    errors: list[str] = []
    on_console = lambda m: errors.append(m.text) if m.type == "error" else None  # noqa: E731
    on_error = lambda e: errors.append(f"page error: {e}")  # noqa: E731
    page.on("console", on_console)
    page.on("pageerror", on_error)
    page.goto(path.as_uri(), wait_until="domcontentloaded", timeout=180_000)
    page.wait_for_function("() => document.querySelector('.plotly-graph-div')"
                           " && document.querySelector('.plotly-graph-div')._fullLayout",
                           timeout=180_000)
    page.evaluate(NEXT_PAINT)
    webgl = page.evaluate("""() => Array.from(document.querySelectorAll('canvas')).filter(
        c => { const g = c.getContext('webgl') || c.getContext('webgl2');
               return g && g.drawingBufferWidth > 0; }).length""")
    first = page.screenshot()
    frames = page.evaluate("() => document.querySelector('.plotly-graph-div')"
                           "._transitionData._frames.map(f => f.name)")
    last = None
    if frames:
        page.evaluate("""(name) => Plotly.animate(document.querySelector('.plotly-graph-div'),
            [name], {frame: {duration: 0, redraw: true}, mode: 'immediate',
                     transition: {duration: 0}})""", frames[-1])
        page.evaluate(NEXT_PAINT)
        last = page.screenshot()
    page.remove_listener("console", on_console)
    page.remove_listener("pageerror", on_error)
    return {"errors": errors, "webgl": webgl, "first": first, "last": last, "frames": frames}


def _changed(a: bytes, b: bytes) -> float:
    """Fraction of pixels that differ between two screenshots."""
    return float(np.mean(np.abs(_pixels(a) - _pixels(b)).sum(axis=2) > 30))


@pytest.mark.workflow
def test_smoke_views_in_chromium(smoke_run, browser):
    wd, proc = smoke_run
    assert proc.returncode == 0, proc.stdout[-5000:]
    root = wd / SMOKE_RESULTS
    page = browser.new_page(viewport={"width": 900, "height": 640})
    page.goto("about:blank")
    blank = page.screenshot()
    for name in VIEWS:
        path = root / "views" / f"{name}.html"
        assert path.stat().st_size < MAX_BYTES, name
        seen = open_view(page, path)
        assert seen["errors"] == [], (name, seen["errors"])
        assert seen["webgl"] >= 1, name  # a WebGL canvas was drawn
        # the surface covers a good part of the page (measured 14-34 % at 1100 x 760)
        assert _changed(seen["first"], blank) > 0.05, name
        assert seen["frames"], name  # every view has a slider (times, fields)
        if seen["last"] is not None:  # the slider's last state draws something else
            assert _changed(seen["first"], seen["last"]) > 0.002, name
    page.close()
