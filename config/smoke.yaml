# CI-sized variant of config/config.yaml (same keys; see that file for their meaning).
# The whole workflow runs in a few minutes on 2 cores from an empty results folder:
#   snakemake --cores 2 --configfile config/smoke.yaml

# Its own folder, so that a smoke run never overwrites the paper's results/.
results: results/smoke
# level 1 has 80 faces, so its basis is capped at 78 functions (and N_f 50 still fits)
scalar_basis_size: 50
ellipsoid_axes: [1.0, 0.85, 0.7]
fig02: {level: 4, n_scalar: 0}
fig03: {levels: [1, 2, 3], n_scalars: [25, 50], n_scalar_default: 25}
fig04: {levels: [2, 3, 4], n_scalar: 25, vector_basis_size: 8}
# Figures 6-8 and 2 on the smoke meshes: sphere_L3 and ellipsoid_L3 are shared with
# Figures 3 and 4; Figure 6 N_D up to 60, angle errors here are far from the paper's.
fig06: {level: 3, n_ds: [15, 30, 60], n_scalar: 50}
# the irregular sphere with the rotation field (its exact transport); the cow is too big
fig07: {mesh: irregular_sphere, field: rotation, level: 3, vector_basis_size: 60,
        n_scalar: 50, n_ds: [30]}
fig08: {level: 3, vector_basis_size: 30, n_scalar: 25, lams: [0, 1, 10]}

# Vector-field design (Figures 5, 9-12) on small meshes: N_D 30, N_f 50 (= scalar_basis_size,
# so every design scalar basis is the shared one: fewer jobs); no cow (its 5,804-face scan
# needs N_f = 600) and no tri-axial ellipsoid. Nested keys merge over config/config.yaml's
# `design:` block (its cow and ellipsoid entries stay, unused). The Oloid needs level 3
# (1,200 faces): at level 2 no flow line leaves the crease margin. The energies here are
# far from the paper's targets (which hold at sphere level 5).
design:
  sphere_levels: [2, 3]
  sphere_n_fields: 30
  sphere_n_scalar: 50
  sphere_n_scalar_sweep: [25, 50]
  operator_fields: 30
  shapes:
    ellipsoid: {level: 3, n_fields: 30, n_scalar: 50}
    spheroid: {level: 3, n_fields: 30, n_scalar: 50}
    torus: {level: 1, n_fields: 30, n_scalar: 50}
    oloid: {level: 3, n_fields: 30, n_scalar: 50}
  fig05_shapes: [spheroid, torus]
  fig11_shapes: [torus, spheroid]
  fig09_seeds: 50
  fig10_shape: spheroid

# Fluids (Section 5.3, Figures 13-16) on tiny meshes: steady states on sphere L1-3 (the
# Figure 3 bases), the periodic flow on sphere_L3 with N_D 60 (Figure 6's basis
# vector_60_nf50), the torus at level 1, the bunny remeshed coarsely; short runs, small
# GIFs. Nested keys merge over config/config.yaml's `fluids:` block.
fluids:
  integrators:
    periodic_methods: [RK45, exponential-skew]
    time_step: 0.02
  steady:
    levels: [2, 3]
    n_scalars: [16, 25]
    degrees: [2]
    curls: [whitney]
  periodic:
    level: 3
    vector_basis_size: 60
    n_scalar: 25
    periods: 0.25
    frames: 11
  surfaces:
    torus: {level: 1, vector_basis_size: 40, n_scalar: 30}
    scan: {name: bunny, target_edge_length: 0.04, vector_basis_size: 40, n_scalar: 40}
    sphere: {level: 3, vector_basis_size: 60, n_scalar: 50}
  vortices:
    fig14_torus_pair: {separation: 1.0, t_end: 0.5}
    fig15_scan_pair: {separation: 0.2, t_end: 0.1}
    fig16_colliding_pairs: {separation: 0.2, t_end: 0.1}
    fig16_triangle: {separation: 0.2, t_end: 0.1}
    fig16_triangle_paper: {separation: 0.2, t_end: 0.1}
    fig16_colliding_pairs_sphere: {separation: 0.8, gap: 0.9, t_end: 0.2}
    fig16_triangle_merge: {separation: 0.2, t_end: 0.1, frames: 6}
    frames: 6
  viscosity:
    viscosities: [0.0, 0.05]
    operators: [deformation, hodge]
    methods: [exponential-skew]
    n_scalar: 50
    periods: 0.25
    frames: 6
    snapshots: 3
    degrees: [1, 2, 3]
    rate_viscosity: 0.05
    rate_t_end: 0.5
  animation: {fps: 8, max_frames: 6, size: 2.5}

# Beyond the paper (issue 7).
# Shape operator on the Figure 3-4 smoke meshes (N_f 50) and the torus level 1 (the
# design torus);
# connection spectrum on Figure 6's smoke basis (sphere_L3, N_D 60, N_f 50).
curvature:
  levels: {sphere: [2], ellipsoid: [2, 3], torus: [1]}
  n_scalar: 50
  drawn_shape: ellipsoid
  drawn_level: 3
  spectrum_level: 3
  spectrum_n_fields: 60
  spectrum_n_scalar: 50
  n_eigenvalues: 30
  smoothing_times: [0.0, 0.05]
# Full-resolution transport on sphere levels 2-3 (Figure 6's smoke basis: sphere_L3,
# N_D 60, N_f 50); errors here are far from the level-5 targets.
fullres:
  levels: [2, 3]
  methods: [face-none, face-skew, vertex-none, vertex-skew, vertex-skew-consistent,
            vertex-skew-lumped]
  max_level: {}
  turns: 1.0
  history: 11
  figure_level: 3
  singular_degree: 6
  singular_methods: [vertex-skew, vertex-skew-consistent, face-skew]
# Rough meshes (issue 12) at level 3 with small bases.
rough_meshes:
  meshes: [icosphere, jittered_sphere]
  level: 3
  n_vector: 60
  n_scalar: 60
  n_derivative: 40
  n_design: 40
  n_design_scalar: 40
  n_steady: 16
  n_steady_low: 9
  drawn: jittered_sphere
# Open surfaces (issue 15) at level 4 with small bases.
open_surfaces:
  surfaces: [hemisphere, annulus, bunny10k]
  level: 4
  annulus_around: 64
  n_vector: 60
  n_scalar: 40
  design_n_vector: 40
  design_n_scalar: 100
  fluid_n_vector: 40
  fluid_n_scalar: 16
  drawn: bunny10k
# Section 5.1's invariance on small meshes.
invariance:
  rigid: {level: 2, n_scalars: [16, 25], n_vector: 20}
  cylinder: {levels: [8, 16], n_scalars: [16, 25], n_vector: 20}
# Your own scans (none listed, as in config.yaml) with the smallest sizes that work.
scans: {}
scan_defaults: {n_fields: 20, n_scalar: 40, fluid_n_fields: 20, fluid_n_scalar: 40,
                killing_count: 2, transport_n_ds: [10], vortex_frames: 6, vortex_travel: 0.5}
