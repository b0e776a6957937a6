"""run_scan_design: the design experiments of Figures 5, 11 and 10 (most Killing,
smoothest and symmetric as-gradient fields) on one scan -> their tables (with
provenance) and the arrays the figures draw (covder.tools.workflow.scans.scan_design)."""

from covder.core.io import save_npz
from covder.tools.provenance import log_to, write_table
from covder.tools.workflow.scans import load_scan_bases, scan_design

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
spec = sm.params.spec
mesh, _, basis = load_scan_bases(sm.input.mesh, sm.input.scalar, sm.input.vector,
                                 spec["n_fields"], spec["n_scalar"])
results = scan_design(mesh, basis, sm.wildcards.scan, spec)
for (fig, (table, arrays)), path, npz in zip(results.items(), sm.output.tables,
                                             sm.output.arrays, strict=True):
    log.info("%s %r\n%s", fig, basis, table.to_string())
    write_table(table, path, config=sm.config, inputs=sm.input)
    save_npz(npz, **arrays)
