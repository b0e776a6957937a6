"""scan_mesh: one of your scans (config scans) -> scans/{name}/mesh.ply, the file read
and validated with the entry's repair / components (covder.tools.workflow.load_scan),
and check.txt, the `covder check` report of the mesh written."""

import contextlib
import io

import covder
from covder.tools.cli import main as covder_cli
from covder.tools.provenance import log_to
from covder.tools.workflow.scans import load_scan

sm = snakemake  # noqa: F821  (injected by snakemake)
log = log_to(sm.log[0])
mesh = load_scan(sm.params.spec)
covder.save_mesh(mesh, sm.output.mesh)
report = io.StringIO()
with contextlib.redirect_stdout(report), contextlib.redirect_stderr(report):
    status = covder_cli(["check", sm.output.mesh, *([] if mesh.closed else ["--open"])])
if status:
    raise RuntimeError(f"covder check {sm.output.mesh} failed:\n{report.getvalue()}")
log.info("%s: %r\n%s", sm.params.spec["file"], mesh, report.getvalue())
with covder.core.io.atomic_path(sm.output.check) as tmp, open(tmp, "w") as fh:
    fh.write(report.getvalue())
