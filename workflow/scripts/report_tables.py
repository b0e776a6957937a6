"""report_tables: every results table, captioned, on one HTML page of the report."""

from covder.tools.provenance import log_to
from covder.tools.report import render_tables_html

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
render_tables_html(sm.input.tables, sm.output[0])
log.info("%d tables -> %s", len(sm.input.tables), sm.output[0])
