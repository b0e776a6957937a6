"""view_fig06_parallel_transport: the interactive Figure 6 (exp(t ∇̃_U) U on the sphere,
a slider over the saved transport frames), from the experiment's arrays only."""

from covder.core.io import load_npz
from covder.plots.interactive import fig06_view, write_view
from covder.tools.provenance import log_to

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
size = write_view(fig06_view(load_npz(sm.input.arrays)), sm.output[0])
log.info("wrote %s (%.1f MB)", sm.output[0], size / 1e6)
