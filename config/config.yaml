# covder workflow configuration: the full paper (Azencot et al. 2015, Figures 2-4, 6-8).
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

# --- Figure 6 and the lemma checks: parallel transport on the unit sphere (Section 4.3)
# Icosphere level of Figure 6 (5 -> 20,480 faces, the paper's sphere); one of
# sphere_levels, so the mesh and its scalar basis are shared with Figure 3.
fig06_level: 5

# N_D values of the Figure 6 angle-error graph; the vector basis has the largest.
fig06_n_ds: [50, 100, 200, 300]

# N_f of the reduced covariant derivative in Figure 6 and the lemma checks. At N_D = 300
# on 20,480 faces N_f = 100 gives a mean angle error of 0.0210 rad (target 0.02),
# N_f >= 150 0.0177, at the best-approximation floor 0.0176 (measured).
fig06_n_scalar: 200

# --- Figure 7: transport on a mesh whose discrete flow lines merge
# Level of the irregular unit sphere (the icosphere of that level remeshed at 1.3x its
# edge length, covder.transport.irregular_sphere; 5 -> 12,344 faces). Measured: at level 5
# no traced flow line of U ends in a sink (0 of 300), at level 4 (2,860 faces) 5 of 300
# merge, but there N_D = 300 fields are too rough for the mesh (face-to-face variation of
# the result 0.257 vs 0.135 at level 5), so level 5 is the default.
fig07_level: 5

# N_D and N_f of the Figure 7 transport.
fig07_vector_basis_size: 300
fig07_n_scalar: 100

# --- Figure 2: geodesic parallels of a surface of revolution (Section 2.3)
# Level of the wavy vase (covder.shapes.wavy_vase: 3 * 2**L vertices around the widest
# ring, 2**(L+1) rings; 5 -> 96 x 64, 7,300 faces).
fig02_level: 5

# N_f of the directional derivative in Figure 2; 0 = full resolution. Measured at level
# 5: relative RMSE of the vector 0.069 at full resolution, 0.18 / 0.14 at N_f 100 / 200.
fig02_n_scalar: 0

# --- Figure 8: local parameterization from commuting flows (Section 4.4)
# Ellipsoid level of Figure 8 (axes ellipsoid_axes; 4 -> 5,120 faces); one of
# ellipsoid_levels, so the mesh and its scalar basis are shared with Figure 4.
fig08_level: 4

# N_D and N_f of the basis in which V minimises |[U, V]|^2 + lam <U, V>^2.
fig08_vector_basis_size: 80
fig08_n_scalar: 100

# The weights lam of the orthogonality term; the figure draws the grid of the largest.
fig08_lams: [0, 1, 10]
