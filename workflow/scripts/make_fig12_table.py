"""make_fig12_table: Figure 12's per-level rows stacked into the Dirichlet-energy table
and the N_f sweep, each with its provenance sidecar."""

import pandas as pd

from covder.tools.provenance import log_to, write_table

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
for name in ("table", "sweep"):
    table = pd.concat([pd.read_csv(p) for p in sm.input[name]], ignore_index=True)
    log.info("%s:\n%s", sm.output[name], table.to_string())
    write_table(table, sm.output[name], config=sm.config, inputs=sm.input[name])
