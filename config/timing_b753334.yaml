# Timing only: the configuration of b753334 (the commit before issues 11-12) for today's
# code, so that make paper's wall time can be compared on the same work (README, Speed).
# Run on top of config.yaml with b753334's figure and table targets (its results/figures,
# tables and animations, without paper_vs_ours):
#   snakemake <targets> --configfile config/config.yaml config/timing_b753334.yaml
fig07: {mesh: irregular_sphere, field: rotation}
design:
  shapes:
    cow: {level: 0, n_fields: 100, n_scalar: 600, energy: bochner}  # pointwise refuses with the P1 basis
fluids:
  # (b753334's fluids.model {curl: whitney, gradient: face} on the scan is no longer a
  # setting: the model follows the bases' construction, issue 22)
  surfaces:
    torus:
      level: 2
    scan:
      target_edge_length: 0.015
      n_scalar: 400
  vortices:
    fig15_scan_pair:
      center: [0.25, 0.10, 0.48]
      t_end: 0.3
      smoothing: 0.0
    fig16_colliding_pairs:
      smoothing: 0.0
    fig16_triangle:
      smoothing: 0.0
rough_meshes:
  meshes: [icosphere]
  peers: false
  drawn: icosphere
