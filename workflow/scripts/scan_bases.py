"""scan_bases: the scalar eigenbasis (N_f = n_scalar) and the vector basis (N_D =
n_fields) of one scan, shared by its design, transport and fluid experiments."""

import os

import covder
from covder.reduced.basis import KIND_NAMES
from covder.tools.provenance import log_to
from covder.tools.workflow.scans import read_scan_mesh

sm = snakemake  # noqa: F821  (injected by snakemake)
os.environ["COVDER_THREADS"] = str(sm.threads)  # the eigensolver's slice threads
log = log_to(sm.log[0])
spec = sm.params.spec
mesh = read_scan_mesh(sm.input.mesh)
scalar = covder.ScalarBasis(mesh, int(spec["n_scalar"]))
basis = covder.VectorBasis(mesh, int(spec["n_fields"]), scalar=scalar)
log.info("%r, %r: kinds %s", scalar, basis, [KIND_NAMES[k] for k in basis.kinds])
scalar.save(sm.output.scalar)
basis.save(sm.output.vector)
