"""run_invariance_cylinder: ∇̃_U V and the transport on a flat strip and on the same strip
rolled onto a cylinder (exactly isometric), against N_f and h, face and P1 gradient
(Section 5.1, limitations) -> the rows of the isometric bending."""

import math

from covder.experiments.invariance import isometric_bending_experiment
from covder.tools.provenance import log_to, write_csv

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
c = sm.params.cfg
rows = isometric_bending_experiment(c["levels"], n_scalars=c["n_scalars"],
                                    n_vector=c["n_vector"], t=c["t"], radius=c["radius"],
                                    arc=math.radians(c["arc_degrees"]))
log.info("strip:\n%s", rows.to_string())
write_csv(rows, sm.output.row)
