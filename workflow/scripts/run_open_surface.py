"""run_open_surface: one open surface (covder.open_surfaces) against its analytic
answers, or the open scan -> its table row and the figure's arrays."""

import os

from covder.io import atomic_path, save_npz
from covder.open_surfaces import open_surface_experiment
from covder.provenance import log_to

sm = snakemake  # noqa: F821  (injected by snakemake)
os.environ["COVDER_THREADS"] = str(sm.threads)  # the eigensolver's slice threads
log = log_to(sm.log[0])
c = sm.params.cfg
rows, arrays = open_surface_experiment(sm.wildcards.surface, c, peers=c["peers"])
log.info("%s:\n%s", sm.wildcards.surface, rows.T.to_string())
with atomic_path(sm.output.row) as tmp:
    rows.to_csv(tmp, index=False)
save_npz(sm.output.arrays, **arrays)
