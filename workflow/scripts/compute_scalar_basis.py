"""compute_scalar_basis: the first N_f face eigenfunctions of a mesh, saved once and
truncated by every experiment."""

import os

import covder
from covder.tools.provenance import log_to

sm = snakemake  # noqa: F821  (injected by snakemake)
os.environ["COVDER_THREADS"] = str(sm.threads)  # the eigensolver's slice threads
log = log_to(sm.log[0])
mesh = covder.load_mesh(sm.input.mesh)
basis = covder.ScalarBasis(mesh, int(sm.wildcards.size))
log.info("%r: eigenvalues %.6g .. %.6g", basis, basis.eigenvalues[0], basis.eigenvalues[-1])
basis.save(sm.output[0])
