"""run_scan_transport: Figure 7 on one scan, exp(2π ∇̃_U) U of its most Killing field
U against the flow-line transport, with the face-to-face variations (table with
provenance, arrays)."""

from covder.core.io import save_npz
from covder.experiments.transport import transport_smoothness_experiment
from covder.reduced.basis import ScalarBasis, VectorBasis
from covder.tools.provenance import log_to, write_table
from covder.tools.workflow.scans import read_scan_mesh, scan_killing_field

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
spec = sm.params.spec
mesh = read_scan_mesh(sm.input.mesh)
basis = VectorBasis.load(mesh, sm.input.vector, scalar=ScalarBasis.load(mesh, sm.input.scalar))
U = scan_killing_field(basis, spec["energy"])
table, arrays = transport_smoothness_experiment(basis, U, sizes=spec["transport_n_ds"])
table.insert(0, "mesh", sm.wildcards.scan)
table.insert(1, "field", "killing")
log.info("%r\n%s", basis, table.T.to_string())
write_table(table, sm.output.table, config=sm.config, inputs=sm.input)
save_npz(sm.output.arrays, **arrays)
