"""export_vtk: one experiment's mesh and fields -> a VTK file (covder.export)."""

from covder.tools.export import npz_to_vtk
from covder.tools.provenance import log_to

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
n_cell, n_point = npz_to_vtk(sm.input[0], sm.output[0])
log.info("%s -> %s: %d face field(s), %d vertex field(s)", sm.input[0], sm.output[0],
         n_cell, n_point)
