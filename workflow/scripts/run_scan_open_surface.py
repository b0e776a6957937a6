"""run_scan_open_surface: the open-surface panels on one open scan (its smoothest and
most Killing fields, their boundary alignment and transport, the Euler flow with walls;
covder.experiments.open_surfaces with config open_surfaces's sizes) -> table, arrays."""

from covder.core.io import save_npz
from covder.experiments.open_surfaces import open_surface_experiment
from covder.tools.provenance import log_to, write_table
from covder.tools.workflow.scans import read_scan_mesh

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
mesh = read_scan_mesh(sm.input.mesh)
rows, arrays = open_surface_experiment(sm.wildcards.scan, sm.params.cfg, peers=False,
                                       mesh=mesh)
log.info("%r:\n%s", mesh, rows.T.to_string())
write_table(rows, sm.output.table, config=sm.config, inputs=sm.input)
save_npz(sm.output.arrays, **arrays)
