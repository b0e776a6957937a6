# covder workflow configuration: the full paper (Azencot et al. 2015, Figures 3 and 4).
# Checked against config/schemas/config.schema.yaml before any job runs; a misspelt key,
# a wrong type or an out-of-range value stops the workflow with a message naming the key.
# config/smoke.yaml is the CI-sized variant: snakemake --cores 2 --configfile config/smoke.yaml

# Icosphere subdivision levels of the Figure 3 refinement series on the unit sphere
# (level L has 20 * 4**L faces: 2 -> 320, 6 -> 81,920). The densest level is drawn.
sphere_levels: [2, 3, 4, 5, 6]

# Subdivision levels of the Figure 4 ellipsoid series (same face counts as the sphere).
ellipsoid_levels: [3, 4, 5, 6]

# Semi-axes (x, y, z) of the Figure 4 ellipsoid; (1, 0.85, 0.7) keeps every face acute.
ellipsoid_axes: [1.0, 0.85, 0.7]

# N_f of the scalar eigenbasis computed once per mesh and truncated by every experiment:
# at least the largest of fig03_n_scalars, fig04_n_scalar and n_scalar_default. Capped
# at the mesh's face count minus 2 on small meshes (the file name gives the actual size).
scalar_basis_size: 200

# Reduced N_f settings compared in Figure 3 (full resolution is always added).
fig03_n_scalars: [25, 50, 100, 200]

# N_f of the reduced covariant derivative in the Figure 4 property experiment. With
# N_f = 100 properties 4-6 hit the truncation floor at levels 5-6 (slopes 0.73 / 0.37 /
# 0.69 over levels 3-6); N_f = 200 gives 1.36 / 1.67 / 1.19 / 1.67 (measured).
fig04_n_scalar: 200

# N_D, the number of eigen 1-form fields computed per ellipsoid (U, V, W are picked
# among forms 1, 3 and 4; see covder.convergence.select_property_fields).
fig04_vector_basis_size: 8

# N_f of "ours" in the Figure 3 panels: the library default covder.DEFAULT_N_SCALAR.
n_scalar_default: 100
