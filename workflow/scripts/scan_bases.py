"""scan_bases: the scalar eigenbasis and the vector basis of one scan, of the larger of
its design and fluid sizes (covder.tools.workflow.scans.basis_sizes); its design,
transport and fluid experiments take truncations."""

import os

import covder
from covder.reduced.basis import KIND_NAMES
from covder.tools.provenance import log_to
from covder.tools.workflow.scans import basis_sizes, read_scan_mesh

sm = snakemake  # noqa: F821  (injected by snakemake)
os.environ["COVDER_THREADS"] = str(sm.threads)  # the eigensolver's slice threads
log = log_to(sm.log[0])
spec = sm.params.spec
mesh = read_scan_mesh(sm.input.mesh)
n_fields, n_scalar = basis_sizes(spec)
scalar = covder.ScalarBasis(mesh, n_scalar)
basis = covder.VectorBasis(mesh, n_fields, scalar=scalar)
log.info("%r, %r: kinds %s", scalar, basis, [KIND_NAMES[k] for k in basis.kinds])
scalar.save(sm.output.scalar)
basis.save(sm.output.vector)
