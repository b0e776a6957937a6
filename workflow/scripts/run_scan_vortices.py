"""run_scan_vortices: the vortex runs of Figures 15-16 (counter-rotating pair,
colliding pairs, co-rotating triangle) on one closed scan, placed and sized from the
mesh (covder.tools.workflow.scans.scan_vortex_specs) -> per run the frames and fields,
and the summaries stacked into one table (with provenance)."""

import pandas as pd

from covder.apps.fluids import FluidModel
from covder.core.io import save_npz
from covder.tools.provenance import log_to, write_csv, write_table
from covder.tools.workflow.scans import (
    load_scan_bases,
    run_vortex_experiments,
    scan_vortex_specs,
)

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
spec = sm.params.spec
mesh, scalar, basis = load_scan_bases(sm.input.mesh, sm.input.scalar, sm.input.vector,
                                      spec["fluid_n_fields"], spec["fluid_n_scalar"])
model = FluidModel.build(basis, scalar)
specs = scan_vortex_specs(mesh, spec)
log.info("%r; vortex runs %s", mesh, specs)
summaries = []
for run, frames, summary, arrays in run_vortex_experiments(
        model, specs, sm.params.integrators, int(spec["vortex_frames"])):
    summaries.append(summary)
    log.info("%s:\n%s", run, summary.T.to_string())
    write_csv(frames, sm.output[f"{run}_frames"])
    write_csv(summary, sm.output[f"{run}_summary"])
    save_npz(sm.output[f"{run}_fields"], **arrays)
table = pd.concat(summaries, ignore_index=True)
write_table(table, sm.output.table, config=sm.config, inputs=sm.input)
