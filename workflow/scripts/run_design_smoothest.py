"""run_design_smoothest: Figure 11 on one shape — the smoothest fields and their
Dirichlet energies."""

from covder.core.io import save_npz
from covder.experiments.design import load_design_basis, smoothest_experiment
from covder.tools.provenance import log_to, write_csv

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
p = sm.params
spec = p.spec  # the shape's design config: n_fields, energy
mesh, _, basis = load_design_basis(sm.input.mesh, sm.input.scalar, sm.input.vector,
                                   spec["n_fields"])
rows, arrays = smoothest_experiment(mesh, basis, sm.wildcards.shape, count=int(p.n_count),
                                    energy=spec["energy"])
log.info("%r\n%s", basis, rows.to_string())
write_csv(rows, sm.output.rows)
save_npz(sm.output.arrays, **arrays)
