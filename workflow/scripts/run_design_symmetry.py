"""run_design_symmetry: Figure 10 — as-gradient fields with a reflection-symmetry term
for each weight -> table (+ provenance) and arrays."""

from covder.core.io import save_npz
from covder.experiments.design import load_design_basis, symmetry_experiment
from covder.tools.provenance import log_to, write_table

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
p = sm.params
mesh, _, basis = load_design_basis(sm.input.mesh, sm.input.scalar, sm.input.vector,
                                   p.n_fields)
table, arrays = symmetry_experiment(mesh, basis, weights=tuple(p.weights),
                                    smoothness=float(p.smoothness), energy=p.energy)
log.info("%r, plane normal %s offset %.4g\n%s", basis, arrays["plane_normal"],
         float(arrays["plane_offset"]), table.to_string())
write_table(table, sm.output.table, config=sm.config, inputs=sm.input)
save_npz(sm.output.arrays, **arrays)
