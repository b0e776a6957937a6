"""view_open_surfaces: the interactive view of the open scan (its smoothest and most
Killing fields with their flow lines, the wall-bounded flow), from the arrays only."""

from covder.core.io import load_npz
from covder.plots.interactive import open_scan_view, write_view
from covder.tools.provenance import log_to

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
size = write_view(open_scan_view(load_npz(sm.input.arrays), sm.params.drawn), sm.output[0])
log.info("wrote %s (%.1f MB)", sm.output[0], size / 1e6)
