"""make_fluid_steady_table / make_fig13_table / make_fluid_vortex_table /
make_viscosity_table: stack the per-run rows into results/tables (with provenance
sidecars); with params.by, also the log-log slopes of params.y against h per group; every
other named input (frames, rates) is stacked into the output of the same name."""

import pandas as pd

from covder.convergence import fit_slopes
from covder.io import atomic_path
from covder.provenance import log_to, write_provenance

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
outputs = {"table": pd.concat([pd.read_csv(p) for p in sm.input.rows], ignore_index=True)}
if "by" in sm.params.keys():
    by = list(sm.params.by)
    outputs["table"] = outputs["table"].sort_values([*by, "level"], ignore_index=True)
    outputs["slopes"] = fit_slopes(outputs["table"], by, y=sm.params.y)
for key in sm.input.keys():
    if key != "rows":
        outputs[key] = pd.concat([pd.read_csv(p) for p in sm.input[key]], ignore_index=True)
for name, df in outputs.items():
    log.info("%s:\n%s", name, df.head(40).to_string())
    with atomic_path(sm.output[name]) as tmp:
        df.to_csv(tmp, index=False)
    write_provenance(sm.output[name], config=sm.config, inputs=list(sm.input))
