"""run_rough_mesh: one badly shaped sphere or ellipsoid (covder.rough) with the paper's
bases, the default bases and the peers -> its table rows and the figure's arrays."""

import os

from covder.core.io import save_npz
from covder.experiments.rough import rough_mesh_experiment
from covder.tools.provenance import log_to, write_csv

sm = snakemake  # noqa: F821  (injected by snakemake)
os.environ["COVDER_THREADS"] = str(sm.threads)  # the eigensolver's slice threads
log = log_to(sm.log[0])
c = sm.params.cfg
rows, arrays = rough_mesh_experiment(
    sm.wildcards.name, c["level"], seed=c["seed"], peers=c["peers"], n_vector=c["n_vector"],
    n_scalar=c["n_scalar"], n_derivative=c["n_derivative"], n_design=c["n_design"],
    n_design_scalar=c["n_design_scalar"], n_steady=c["n_steady"],
    n_steady_low=c["n_steady_low"])
log.info("%s:\n%s", sm.wildcards.name, rows.to_string())
write_csv(rows, sm.output.row)
save_npz(sm.output.arrays, **arrays)
