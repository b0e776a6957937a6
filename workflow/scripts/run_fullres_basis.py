"""run_fullres_basis: the reduced-basis Figure 6 result (N_D fields, N_f scalar
functions) recomputed in this workflow with its time and memory, as one row of the
full-resolution table."""

import covder
from covder.experiments.fullres import basis_transport_row
from covder.tools.provenance import log_to, write_csv

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
mesh = covder.load_mesh(sm.input.mesh)
scalar = covder.ScalarBasis.load(mesh, sm.input.scalar)
basis = covder.VectorBasis.load(mesh, sm.input.vector, scalar=scalar)
row = basis_transport_row(basis, sm.params.t, history=int(sm.params.history))
log.info("%r, N_f = %s\n%s", basis, basis.n_scalar, row.to_string())
write_csv(row, sm.output.table)
