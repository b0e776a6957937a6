"""run_fullres_singularities: transport of a field with many zeros along the rotation
field on Figure 6's sphere, full resolution against the reduced basis and the exact
answer -> table (with provenance) and arrays."""

import covder
from covder.core.io import save_npz
from covder.experiments.fullres import fullres_singularity_experiment
from covder.tools.provenance import log_to, write_table

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
mesh = covder.load_mesh(sm.input.mesh)
scalar = covder.ScalarBasis.load(mesh, sm.input.scalar)
basis = covder.VectorBasis.load(mesh, sm.input.vector, scalar=scalar)
table, arrays = fullres_singularity_experiment(mesh, basis, int(sm.params.degree),
                                               sm.params.t, list(sm.params.methods))
log.info("%r\n%s", basis, table.to_string())
write_table(table, sm.output.table, config=sm.config, inputs=sm.input)
save_npz(sm.output.arrays, **arrays)
