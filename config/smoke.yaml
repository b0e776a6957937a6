# CI-sized variant of config/config.yaml (same keys; see that file for their meaning).
# The whole workflow runs in well under a minute on 2 cores from an empty results/:
#   snakemake --cores 2 --configfile config/smoke.yaml

sphere_levels: [1, 2, 3]
ellipsoid_levels: [2, 3, 4]
ellipsoid_axes: [1.0, 0.85, 0.7]
# level 1 has 80 faces, so its basis is capped at 78 functions (and N_f 50 still fits)
scalar_basis_size: 50
fig03_n_scalars: [25, 50]
fig04_n_scalar: 25
fig04_vector_basis_size: 8
n_scalar_default: 25
