"""compute_vector_basis: the first N_D eigen 1-forms of a mesh as face fields, with the
saved scalar basis truncated to the experiment's N_f (both from the file name)."""

import os

import covder
from covder.reduced.basis import KIND_NAMES
from covder.tools.provenance import log_to

sm = snakemake  # noqa: F821  (injected by snakemake)
os.environ["COVDER_THREADS"] = str(sm.threads)  # the eigensolver's slice threads
log = log_to(sm.log[0])
mesh = covder.load_mesh(sm.input.mesh)
scalar = covder.ScalarBasis.load(mesh, sm.input.scalar)
basis = covder.VectorBasis(mesh, int(sm.wildcards.size),
                           scalar=scalar.truncated(int(sm.wildcards.n_scalar)))
log.info("%r: kinds %s, eigenvalues %s", basis, [KIND_NAMES[k] for k in basis.kinds],
         basis.eigenvalues.round(4).tolist())
basis.save(sm.output[0])
