"""run_scan_transport: Figure 7 on one scan, exp(2π ∇̃_U) U of its most Killing field
U against the flow-line transport, with the face-to-face variations (table with
provenance, arrays)."""

from covder.core.io import save_npz
from covder.experiments.transport import transport_smoothness_experiment
from covder.tools.provenance import log_to, write_table
from covder.tools.workflow.scans import load_scan_bases, scan_killing_field

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
spec = sm.params.spec
mesh, _, basis = load_scan_bases(sm.input.mesh, sm.input.scalar, sm.input.vector,
                                 spec["n_fields"], spec["n_scalar"])
U = scan_killing_field(basis, spec["energy"])
table, arrays = transport_smoothness_experiment(basis, U, sizes=spec["transport_n_ds"])
table.insert(0, "mesh", sm.wildcards.scan)
table.insert(1, "field", "killing")
log.info("%r\n%s", basis, table.T.to_string())
write_table(table, sm.output.table, config=sm.config, inputs=sm.input)
save_npz(sm.output.arrays, **arrays)
