"""run_design_oloid: Figure 9 — as-gradient fields on the Oloid (the paper's and the
constant-norm variant) and the geodesic curvature of their flow lines on the isometric
development -> table (+ provenance) and arrays."""

from covder.core.io import save_npz
from covder.experiments.design import load_design_basis, oloid_experiment
from covder.tools.provenance import log_to, write_table

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
p = sm.params
mesh, _, basis = load_design_basis(sm.input.mesh, sm.input.scalar, sm.input.vector,
                                   p.n_fields)
table, arrays = oloid_experiment(mesh, basis, smoothness=tuple(p.smoothness),
                                 norm_weights=tuple(p.norm_weights),
                                 norm_smoothness=float(p.norm_smoothness),
                                 n_seeds=int(p.n_seeds), crease_margin=float(p.crease_margin),
                                 window=float(p.window))
log.info("%r\n%s", basis, table.to_string())
write_table(table, sm.output.table, config=sm.config, inputs=sm.input)
save_npz(sm.output.arrays, **arrays)
