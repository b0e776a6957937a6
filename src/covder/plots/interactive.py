"""Interactive figures: self-contained HTML views of face fields on a mesh (plotly).

A view shows one or more panels side by side, each a surface coloured by ``|V|`` with
arrows along the field (and, where the experiment saved them, its flow lines), turnable
and zoomable in any browser; a slider steps through the field's states (the times of a
transport or a vortex run, or the fields of a design). plotly.js is embedded in the page,
so it opens offline and can be mailed as one file.

The views are drawn from the arrays the experiments saved (``results/experiments/…``),
nothing is recomputed: :func:`fig06_view` (transport frames of Figure 6),
:func:`fig11_view` (the smoothest fields of Figure 11), :func:`vortex_view` (a vortex run
of Figures 14–16, its velocity ``Σ a_i(t) Ψ_i`` from the saved coefficients and the
run's basis) and :func:`open_scan_view` (the open bunny's fields). :func:`write_view`
writes one page atomically.

Sizes are bounded by construction: colours are quantised to 8 bits per vertex (256
levels, as many as a colour map shows), arrows are at most ``max_arrows`` per panel
(float32), and a page holds at most ``max_steps`` states (``covder.plots.interactive``'s
callers subsample a longer run evenly, keeping its first and last frame).
"""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from covder.core.io import atomic_path

__all__ = ["Panel", "surface_view", "write_view", "vertex_values", "arrow_faces",
           "even_steps", "fig06_view", "fig11_view", "vortex_view", "open_scan_view",
           "MAX_STEPS", "MAX_ARROWS"]

#: States per page at most (a longer run is subsampled evenly).
MAX_STEPS = 31
#: Arrows per panel at most.
MAX_ARROWS = 700
_LEVELS = 255  # colour levels: uint8


@dataclass
class Panel:
    """One surface of a view and the states the slider steps through.

    Parameters
    ----------
    title : str
        The panel's title.
    vertices : (n, 3) ndarray
    faces : (m, 3) int ndarray
    fields : sequence of (m, 3) ndarray
        One face field per state.
    lines : sequence of (k, 3) ndarray or None, optional
        Per state, NaN-separated flow line points or None.
    outline : (k, 3) ndarray, optional
        NaN-separated polylines drawn in every state (an open mesh's boundary loops).
    up : str, optional
        The axis drawn upwards (pymeshlab's sample scans are "y" up).
    look_at : (3,) ndarray, optional
        A surface point the camera starts facing (default: from the (1, 1, 0.6)
        direction).
    arrows : (k,) int ndarray, optional
        The faces arrows are drawn at (default :func:`arrow_faces`).

    Examples
    --------
    >>> import covder
    >>> from covder.plots import interactive as iv
    >>> mesh = covder.shapes.icosphere(1)
    >>> fields = covder.VectorBasis(mesh, 2, n_scalar=10).fields
    >>> panel = iv.Panel("sphere", mesh.vertices, mesh.faces, list(fields))
    >>> len(panel.fields), panel.up
    (2, 'z')
    """

    title: str
    vertices: NDArray[np.float64]
    faces: NDArray[np.int64]
    fields: Sequence[NDArray[np.float64]]
    lines: Sequence[NDArray[np.float64] | None] | None = None
    outline: NDArray[np.float64] | None = None
    up: str = "z"
    look_at: NDArray[np.float64] | None = None
    arrows: NDArray[np.int64] | None = field(default=None, repr=False)


def vertex_values(vertices: NDArray, faces: NDArray, face_values: NDArray) -> NDArray:
    """Area-weighted average of per-face values at the vertices.

    Parameters
    ----------
    vertices : (nv, 3) ndarray
    faces : (m, 3) int ndarray
    face_values : (m,) or (n, m) ndarray

    Returns
    -------
    (nv,) or (n, nv) ndarray

    Examples
    --------
    >>> import numpy as np
    >>> import covder
    >>> from covder.plots import interactive as iv
    >>> mesh = covder.shapes.icosphere(1)
    >>> values = iv.vertex_values(mesh.vertices, mesh.faces, np.full(mesh.n_faces, 2.0))
    >>> values.shape, bool(np.allclose(values, 2.0))
    ((42,), True)
    """
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces, dtype=np.int64)
    x = np.asarray(face_values, dtype=np.float64)
    area = 0.5 * np.linalg.norm(np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]]),
                                axis=1)
    flat = x.reshape(-1, f.shape[0])
    out = np.zeros((flat.shape[0], v.shape[0]))
    weight = np.zeros(v.shape[0])
    for c in range(3):
        np.add.at(weight, f[:, c], area)
        for row in range(flat.shape[0]):
            np.add.at(out[row], f[:, c], area * flat[row])
    out /= np.where(weight > 0, weight, 1.0)
    return out.reshape(x.shape[:-1] + (v.shape[0],))


def arrow_faces(vertices: NDArray, faces: NDArray, count: int = MAX_ARROWS) -> NDArray:
    """About ``count`` faces (at most) spread evenly over the surface, whatever its shape.

    The first face of each occupied cell of a cubic grid whose spacing gives about
    ``count`` cells on the surface (deterministic).

    Parameters
    ----------
    vertices : (n, 3) ndarray
    faces : (m, 3) int ndarray
    count : int, optional

    Returns
    -------
    (k,) int ndarray
        Face indices, increasing, k ≤ ``count``.

    Examples
    --------
    >>> import covder
    >>> from covder.plots import interactive as iv
    >>> mesh = covder.shapes.icosphere(1)
    >>> faces = iv.arrow_faces(mesh.vertices, mesh.faces, 20)
    >>> len(faces) <= 20, faces[:4].tolist()
    (True, [0, 1, 4, 6])
    """
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces, dtype=np.int64)
    bary = v[f].mean(axis=1)
    spacing = np.sqrt(_area(v, f) / max(count, 1))
    while True:
        cells = np.floor((bary - bary.min(axis=0)) / spacing).astype(np.int64)
        _, first = np.unique(cells, axis=0, return_index=True)
        if first.size <= count:
            return np.sort(first)
        spacing *= 1.1


def even_steps(n: int, count: int = MAX_STEPS) -> NDArray[np.int64]:
    """At most ``count`` indices of ``range(n)``, evenly spaced, first and last kept.

    Parameters
    ----------
    n : int
        Number of states (frames of a run).
    count : int
        Largest number of indices returned.

    Returns
    -------
    (k,) int64 array, k = min(n, count), increasing.

    Examples
    --------
    >>> from covder.plots.interactive import even_steps
    >>> even_steps(61, 5)
    array([ 0, 15, 30, 45, 60])
    >>> even_steps(3)
    array([0, 1, 2])
    """
    if n <= count:
        return np.arange(n)
    return np.unique(np.round(np.linspace(0, n - 1, count)).astype(np.int64))


def _area(vertices: NDArray, faces: NDArray) -> float:
    v = np.asarray(vertices, dtype=np.float64)
    f = np.asarray(faces, dtype=np.int64)
    return float(0.5 * np.linalg.norm(np.cross(v[f[:, 1]] - v[f[:, 0]], v[f[:, 2]] - v[f[:, 0]]),
                                      axis=1).sum())


def _quantised(values: NDArray, top: float) -> NDArray[np.uint8]:
    return np.clip(np.round(values / top * _LEVELS), 0, _LEVELS).astype(np.uint8)


def _ticks(top: float) -> dict:
    vals = np.linspace(0, _LEVELS, 5)
    return {"tickvals": vals.tolist(), "ticktext": [f"{top * t / _LEVELS:.3g}" for t in vals]}


def _arrow_lines(base: NDArray, vec: NDArray, normal: NDArray) -> NDArray[np.float32]:
    """Arrows as one NaN-separated polyline each: base → tip → barb → tip → barb, the
    barbs a quarter of the arrow long at ±25° in the face's plane. (k, 3) -> (6k, 3)."""
    tip = base + vec
    side = np.cross(normal, vec)
    back = -0.25 * (np.cos(0.44) * vec)
    out = np.stack([base, tip, tip + back + 0.25 * np.sin(0.44) * side, tip,
                    tip + back - 0.25 * np.sin(0.44) * side,
                    np.full_like(base, np.nan)], axis=1)
    return out.reshape(-1, 3).astype(np.float32)


def _panel_state(p: Panel, k: int, top: float, length: float) -> list[dict]:
    """The changing properties of the panel's traces (mesh, arrows, lines) in state k."""
    V = np.asarray(p.fields[k], dtype=np.float64)
    norm = np.linalg.norm(V, axis=1)
    colour = _quantised(vertex_values(p.vertices, p.faces, norm), top)
    mesh = {"intensity": colour, "colorbar": _ticks(top)}
    v = np.asarray(p.vertices, dtype=np.float64)
    tri = v[np.asarray(p.faces)[p.arrows]]
    normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    # arrows start a little above the surface so the surface does not hide them
    base = tri.mean(axis=1) + 0.05 * length * normal
    A = _arrow_lines(base, V[p.arrows] * (length / top), normal)
    state = [mesh, {"x": A[:, 0], "y": A[:, 1], "z": A[:, 2]}]
    if p.lines is not None:
        pts = p.lines[k]
        pts = np.full((1, 3), np.nan) if pts is None or len(pts) == 0 else np.asarray(pts)
        pts = pts.astype(np.float32)
        state.append({"x": pts[:, 0], "y": pts[:, 1], "z": pts[:, 2]})
    return state


def surface_view(panels: Sequence[Panel], labels: Sequence[str], *, title: str,
                 slider: str = "", colour_label: str = "|V|", max_arrows: int = MAX_ARROWS,
                 shared_scale: bool = True):
    """A plotly figure of ``panels`` side by side with a slider over the states.

    One 3-D scene per panel, a slider over the states named ``labels`` (one per state,
    every panel the same count) and a play button when there are several. Colour:
    ``|V|`` averaged to the vertices, one scale per panel over all its states
    (``shared_scale``: the frames of one run) or one per state (fields of different
    sizes); arrows (lines with two barbs): the field at up to ``max_arrows`` faces, the
    longest 0.8 of the distance between arrows.

    Parameters
    ----------
    panels : sequence of Panel
    labels : sequence of str
        The states' names.
    title : str
        The page's title.
    slider : str, optional
        The slider's label.
    colour_label : str, optional
        The colour bar's label.
    max_arrows : int, optional
    shared_scale : bool, optional
        One colour scale per panel over its states (else one per state).

    Returns
    -------
    plotly.graph_objects.Figure
        One frame per state.

    Raises
    ------
    ValueError
        If a panel has not one field per label.

    Examples
    --------
    >>> import covder
    >>> from covder.plots import interactive as iv
    >>> mesh = covder.shapes.icosphere(1)
    >>> fields = covder.VectorBasis(mesh, 2, n_scalar=10).fields
    >>> panel = iv.Panel("sphere", mesh.vertices, mesh.faces, list(fields))
    >>> fig = iv.surface_view([panel], ["first", "second"], title="two fields", slider="field")
    >>> len(fig.frames)
    2
    """
    import plotly.graph_objects as go

    n = len(labels)
    if not panels or any(len(p.fields) != n for p in panels):
        raise ValueError(f"every panel needs {n} fields, one per label")
    fig = go.Figure()
    width = 1.0 / len(panels)
    traces: list[int] = []  # indices of the traces that change, panel by panel
    states: list[list[dict]] = [[] for _ in range(n)]
    for j, p in enumerate(panels):
        scene = "scene" if j == 0 else f"scene{j + 1}"
        v = np.asarray(p.vertices, dtype=np.float32)
        f = np.asarray(p.faces, dtype=np.int32)
        if p.arrows is None:
            p.arrows = arrow_faces(p.vertices, p.faces, max_arrows)
        tops = [float(np.linalg.norm(np.asarray(V), axis=1).max()) for V in p.fields]
        tops = [max(tops)] * n if shared_scale else tops
        tops = [t if t > 0 else 1.0 for t in tops]
        # the longest arrow: 0.8 of the distance between arrows
        length = 0.8 * np.sqrt(_area(p.vertices, p.faces) / max(p.arrows.size, 1))
        per_state = [_panel_state(p, k, tops[k], length) for k in range(n)]
        first = len(fig.data)
        fig.add_trace(go.Mesh3d(
            x=v[:, 0], y=v[:, 1], z=v[:, 2], i=f[:, 0], j=f[:, 1], k=f[:, 2],
            intensity=per_state[0][0]["intensity"], intensitymode="vertex",
            colorscale="Viridis", cmin=0, cmax=_LEVELS, name=p.title, scene=scene,
            flatshading=False, hoverinfo="skip",
            lighting={"ambient": 0.6, "diffuse": 0.6, "specular": 0.1},
            colorbar={"title": {"text": colour_label}, "len": 0.6,
                      "x": (j + 1) * width - 0.07, **per_state[0][0]["colorbar"]}))
        fig.add_trace(go.Scatter3d(**per_state[0][1], mode="lines", scene=scene,
                                   line={"color": "#d62728", "width": 3}, hoverinfo="skip",
                                   name=f"{p.title}: V"))
        if p.lines is not None:
            fig.add_trace(go.Scatter3d(**per_state[0][2], mode="lines", scene=scene,
                                       line={"color": "white", "width": 2},
                                       hoverinfo="skip", name=f"{p.title}: flow lines"))
        if p.outline is not None:
            o = np.asarray(p.outline, dtype=np.float32)
            fig.add_trace(go.Scatter3d(x=o[:, 0], y=o[:, 1], z=o[:, 2], mode="lines",
                                       scene=scene, line={"color": "black", "width": 5},
                                       hoverinfo="skip", name=f"{p.title}: boundary"))
        traces += list(range(first, first + len(per_state[0])))
        for k in range(n):
            states[k] += per_state[k]
        fig.update_layout({scene: {
            "domain": {"x": [j * width, (j + 1) * width - 0.08], "y": [0, 0.92]},
            "aspectmode": "data", "camera": _camera(p),
            "xaxis": {"visible": False}, "yaxis": {"visible": False},
            "zaxis": {"visible": False}}})
        fig.add_annotation(text=p.title, x=(j + 0.5) * width, y=0.97, xref="paper",
                           yref="paper", showarrow=False, font={"size": 14})
    fig.update_layout(title={"text": title, "x": 0.01}, showlegend=False,
                      margin={"l": 0, "r": 0, "t": 60, "b": 0}, height=720,
                      paper_bgcolor="white")
    if n > 1:  # a frame's traces hold only what changes
        fig.frames = [go.Frame(name=str(k), data=[type(fig.data[t])(**s) for t, s
                                                   in zip(traces, states[k], strict=True)],
                               traces=traces) for k in range(n)]
        step = {"frame": {"duration": 0, "redraw": True}, "mode": "immediate",
                "transition": {"duration": 0}}
        fig.update_layout(
            sliders=[{"active": 0, "currentvalue": {"prefix": slider},
                      "pad": {"t": 10, "b": 10}, "len": 0.85, "x": 0.12,
                      "steps": [{"label": lab, "method": "animate",
                                 "args": [[str(k)], step]} for k, lab in enumerate(labels)]}],
            updatemenus=[{"type": "buttons", "showactive": False, "x": 0.0, "y": 0,
                          "xanchor": "left", "yanchor": "top", "pad": {"t": 10},
                          "buttons": [
                              {"label": "play", "method": "animate",
                               "args": [None, {**step, "frame": {"duration": 150,
                                                                 "redraw": True},
                                               "fromcurrent": True}]},
                              {"label": "pause", "method": "animate",
                               "args": [[None], step]}]}])
    return fig


def _camera(p: Panel) -> dict:
    """The starting camera of a panel: ``up`` upwards, facing ``look_at``."""
    up = np.eye(3)["xyz".index(p.up)]
    if p.look_at is None:
        eye = {"z": np.array([1.0, 1.0, 0.6]), "y": np.array([1.0, 0.6, 1.0]),
               "x": np.array([0.6, 1.0, 1.0])}[p.up]
    else:
        eye = np.asarray(p.look_at, dtype=np.float64) - np.asarray(p.vertices).mean(axis=0)
        eye = eye - 0.3 * np.dot(eye, up) * up  # from a little lower than the point's normal
    eye = (1.6 if p.look_at is None else 1.15) * eye / np.linalg.norm(eye)
    return {"eye": dict(zip("xyz", eye.tolist(), strict=True)),
            "up": dict(zip("xyz", up.tolist(), strict=True))}


def write_view(fig, path: str | os.PathLike) -> int:
    """Write ``fig`` as one self-contained HTML page (plotly.js embedded), atomically.

    Parameters
    ----------
    fig : plotly.graph_objects.Figure
    path : str or os.PathLike
        The page written.

    Returns
    -------
    int
        Its size in bytes.

    Examples
    --------
    >>> import os, tempfile
    >>> import plotly.graph_objects as go
    >>> from covder.plots.interactive import write_view
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     path = os.path.join(tmp, "view.html")
    ...     size = write_view(go.Figure(), path)
    ...     size == os.path.getsize(path) > 0
    True
    """
    with atomic_path(path, suffix=".html") as tmp:
        fig.write_html(tmp, include_plotlyjs=True, full_html=True, auto_play=False,
                       config={"displaylogo": False, "responsive": True})
        return os.path.getsize(tmp)


# --------------------------------------------------------------------------- the figures
def fig06_view(arrays: Mapping[str, NDArray]):
    """Figure 6: ``Γ̃_{U,t}(U) = exp(t ∇̃_U) U`` on the unit sphere, one state per saved time.

    Parameters
    ----------
    arrays : mapping of str to ndarray
        ``vertices``, ``faces``, ``frame_times``, ``frames`` of
        :func:`covder.experiments.transport.transport_sphere_experiment`.

    Returns
    -------
    plotly.graph_objects.Figure

    Examples
    --------
    >>> import covder
    >>> from covder.plots import interactive as iv
    >>> mesh = covder.shapes.icosphere(1)
    >>> from covder.experiments.transport import transport_sphere_experiment
    >>> basis = covder.VectorBasis(mesh, 16, n_scalar=20)
    >>> _, arrays = transport_sphere_experiment(basis, (16,), n_lines=5, n_frames=3)
    >>> len(iv.fig06_view(arrays).frames)
    3
    """
    times = np.asarray(arrays["frame_times"], dtype=np.float64)
    keep = even_steps(times.size)
    frames = np.asarray(arrays["frames"])
    panel = Panel("ours, exp(t ∇̃_U) U", arrays["vertices"], arrays["faces"],
                  [frames[k] for k in keep])
    return surface_view([panel], [f"{times[k] / np.pi:.2f}π" for k in keep],
                        title="Figure 6: parallel transport of U along itself on the "
                              "unit sphere (the exact answer turns it by −t·x)",
                        slider="t = ")


def fig11_view(shapes: Mapping[str, Mapping[str, NDArray]]):
    """Figure 11: the smoothest fields of each shape, one panel per shape.

    The slider steps through the fields in order of energy.

    Parameters
    ----------
    shapes : mapping of str to mapping
        Per shape, ``fields`` (count, m, 3) and ``energies`` (and vertices, faces) of
        :func:`covder.experiments.design.smoothest_experiment`.

    Returns
    -------
    plotly.graph_objects.Figure

    Examples
    --------
    >>> import covder
    >>> from covder.plots import interactive as iv
    >>> mesh = covder.shapes.icosphere(1)
    >>> from covder.experiments.design import smoothest_experiment
    >>> _, arrays = smoothest_experiment(mesh, covder.VectorBasis(mesh, 10, n_scalar=40), "sphere")
    >>> len(iv.fig11_view({"sphere": arrays}).frames)
    2
    """
    count = min(len(a["fields"]) for a in shapes.values())
    panels = [Panel(name, a["vertices"], a["faces"], [a["fields"][k] for k in range(count)])
              for name, a in shapes.items()]
    labels = [f"field {k + 1}" for k in range(count)]
    energies = "; ".join(f"{name}: " + ", ".join(f"{e:.4g}" for e in a["energies"][:count])
                         for name, a in shapes.items())
    return surface_view(panels, labels,
                        title=f"Figure 11: smoothest fields (Dirichlet energies {energies})",
                        slider="", shared_scale=False)


def vortex_view(arrays: Mapping[str, NDArray], fields: NDArray, title: str, up: str = "z"):
    """A vortex run of Figures 14–16: the velocity ``Σ a_i(t) Ψ_i`` of each saved frame.

    Subsampled to at most :data:`MAX_STEPS` frames; the camera starts facing the
    vortices' starting ``positions``.

    Parameters
    ----------
    arrays : mapping of str to ndarray
        ``coefficients`` (n, k), ``times`` (and vertices, faces, positions) of the run's
        ``*_fields.npz``.
    fields : (k, m, 3) ndarray
        The run's VectorBasis fields.
    title : str
    up : str, optional
        The axis drawn upwards.

    Returns
    -------
    plotly.graph_objects.Figure

    Raises
    ------
    ValueError
        If the coefficients do not fit the fields.

    Examples
    --------
    >>> import numpy as np
    >>> import covder
    >>> from covder.plots import interactive as iv
    >>> mesh = covder.shapes.icosphere(1)
    >>> fields = covder.VectorBasis(mesh, 4, n_scalar=10).fields
    >>> arrays = {"vertices": mesh.vertices, "faces": mesh.faces,
    ...           "coefficients": np.eye(4)[:3], "times": np.arange(3.0)}
    >>> len(iv.vortex_view(arrays, fields, "three frames").frames)
    3
    """
    times = np.asarray(arrays["times"], dtype=np.float64)
    coeffs = np.asarray(arrays["coefficients"], dtype=np.float64)
    fields = np.asarray(fields)
    if coeffs.shape[1] != fields.shape[0] or fields.shape[1] != len(arrays["faces"]):
        raise ValueError(f"coefficients {coeffs.shape} do not fit the basis fields "
                         f"{fields.shape} on {len(arrays['faces'])} faces")
    keep = even_steps(times.size)
    velocity = [np.einsum("k,kfc->fc", coeffs[k], fields) for k in keep]
    start = np.asarray(arrays["positions"])[0].mean(axis=0) if "positions" in arrays else None
    panel = Panel("velocity", arrays["vertices"], arrays["faces"], velocity, up=up,
                  look_at=start)
    return surface_view([panel], [f"{times[k]:.3g}" for k in keep], title=title,
                        slider="t = ")


def open_scan_view(arrays: Mapping[str, NDArray], name: str = "open bunny", up: str = "y"):
    """The open scan of the open-surfaces study: its fields and the wall-bounded flow.

    ``field_smoothest``, ``field_killing`` with their flow lines ``lines_*``, the
    wall-bounded Euler flow's final ``fluid_velocity``, the boundary ``loops``.

    Parameters
    ----------
    arrays : mapping of str to ndarray
        The scan's arrays of
        :func:`covder.experiments.open_surfaces.open_surface_experiment`.
    name : str, optional
        The panel's title.
    up : str, optional
        The axis drawn upwards.

    Returns
    -------
    plotly.graph_objects.Figure
        Three states.

    Examples
    --------
    Arrays of the same names on a small open mesh:

    >>> import numpy as np
    >>> from covder.experiments.open_surfaces import open_surface
    >>> from covder.plots import interactive as iv
    >>> import covder
    >>> mesh = open_surface("disk", level=2)
    >>> V = covder.VectorBasis(mesh, 2, n_scalar=10).fields
    >>> arrays = {"vertices": mesh.vertices, "faces": mesh.faces, "field_smoothest": V[0],
    ...           "field_killing": V[1], "fluid_velocity": V[0],
    ...           "loops": mesh.vertices[mesh.boundary_loops[0]]}
    >>> len(iv.open_scan_view(arrays, up="z").frames)
    3
    """
    states = [("smoothest field", arrays["field_smoothest"], arrays.get("lines_smoothest")),
              ("most Killing field", arrays["field_killing"], arrays.get("lines_killing")),
              ("wall-bounded flow", arrays["fluid_velocity"], None)]
    panel = Panel(name, arrays["vertices"], arrays["faces"], [s[1] for s in states],
                  lines=[s[2] for s in states], outline=arrays.get("loops"), up=up)
    return surface_view([panel], [s[0] for s in states],
                        title=f"Open surfaces: the {name} (boundary loops in black; the "
                              "wall-bounded Euler flow's final velocity last)",
                        slider="", shared_scale=False)
