"""sphinx-gallery hooks for covder's examples: each example runs as a script with
``--out`` into the build tree (:class:`ExampleArgv`), and :class:`ExampleOutputs` shows
the figures it wrote there (PNG files; the examples draw with matplotlib's object API
and save their own files, so the usual pyplot scraper sees nothing). An example that
writes no picture, like ``small_fluid.py``, gets its written ``.vtu`` fields drawn
(the last cell-data field of the last file, with covder.plots.base)."""

from __future__ import annotations

import shutil
from pathlib import Path

OUT = Path(__file__).resolve().parent / "_build" / "gallery-outputs"


class ExampleArgv:
    """``reset_argv``: the command-line arguments of one example, its own output folder
    (emptied first)."""

    def __repr__(self) -> str:  # sphinx-gallery hashes the config by its repr
        return "ExampleArgv()"

    def __call__(self, gallery_conf, script_vars) -> list[str]:
        out = OUT / Path(script_vars["src_file"]).stem
        shutil.rmtree(out, ignore_errors=True)
        return ["--out", str(out)]


class ExampleOutputs:
    """Image scraper: the PNGs an example wrote into its output folder since the last
    call (or a picture of its VTU fields when it writes none)."""

    def __init__(self):
        self.seen: set[Path] = set()

    def __repr__(self) -> str:  # sphinx-gallery hashes the config by its repr
        return "ExampleOutputs()"

    def __call__(self, block, block_vars, gallery_conf):
        from sphinx_gallery.scrapers import figure_rst

        out = OUT / Path(block_vars["src_file"]).stem
        if not out.is_dir():
            return ""
        pngs = sorted(p for p in out.glob("*.png") if p not in self.seen)
        if not pngs and not any(out.glob("*.png")):
            pngs = self._draw_vtu(out)
        self.seen.update(pngs)
        names = []
        for png, dest in zip(pngs, block_vars["image_path_iterator"], strict=False):
            shutil.copy2(png, dest)
            names.append(dest)
        return figure_rst(names, gallery_conf["src_dir"])

    def _draw_vtu(self, out: Path) -> list[Path]:
        vtus = sorted(out.glob("*.vtu"))
        picture = out / "fields.png"
        if not vtus:
            return []
        import meshio
        import numpy as np
        from matplotlib.figure import Figure

        from covder.plots.base import colorbar, plot_face_function, save_figure

        fig = Figure(figsize=(4.0 * len(vtus), 4.0))
        for i, path in enumerate(vtus):
            m = meshio.read(path)
            name = list(m.cell_data)[-1]
            values = np.asarray(m.cell_data[name][0])
            values = values if values.ndim == 1 else np.linalg.norm(values, axis=1)
            ax = fig.add_subplot(1, len(vtus), i + 1, projection="3d")
            sm = plot_face_function(ax, m.points, m.cells_dict["triangle"], values,
                                    view=(30.0, -60.0), title=f"{path.stem}: {name}")
            colorbar(fig, sm, ax)
        save_figure(fig, picture, dpi=100)
        return [picture]
