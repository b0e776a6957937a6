"""run_open_surface: one open surface (covder.open_surfaces) against its analytic
answers, or the open scan -> its table row and the figure's arrays."""

import os

from covder.core.io import save_npz
from covder.experiments.open_surfaces import open_surface_experiment
from covder.tools.provenance import log_to, write_csv

sm = snakemake  # noqa: F821  (injected by snakemake)
os.environ["COVDER_THREADS"] = str(sm.threads)  # the eigensolver's slice threads
log = log_to(sm.log[0])
c = sm.params.cfg
rows, arrays = open_surface_experiment(sm.wildcards.surface, c, peers=c["peers"])
log.info("%s:\n%s", sm.wildcards.surface, rows.T.to_string())
write_csv(rows, sm.output.row)
save_npz(sm.output.arrays, **arrays)
