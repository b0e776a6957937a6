"""view_fig11_smoothest: the interactive Figure 11 (the smoothest fields, one panel per
shape), from the experiment's arrays only."""

from covder.core.io import load_npz
from covder.plots.interactive import fig11_view, write_view
from covder.tools.provenance import log_to

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
arrays = {s: load_npz(p) for s, p in zip(sm.params.shapes, sm.input.arrays, strict=True)}
size = write_view(fig11_view(arrays), sm.output[0])
log.info("wrote %s (%.1f MB)", sm.output[0], size / 1e6)
