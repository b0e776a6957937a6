# covder workflow configuration: the full paper (Azencot et al. 2015, Figures 2-16).
# Checked against config/schemas/config.schema.yaml before any job runs; a misspelt key,
# a wrong type or an out-of-range value stops the workflow with a message naming the key.
# config/smoke.yaml is the CI-sized variant: snakemake --cores 2 --configfile config/smoke.yaml
# Every figure or study has a block of its own (fig02, fig03, ..., design, fluids, ...); a
# --configfile may override any key of a block (snakemake merges nested dicts).

# Folder every output is written to (meshes, bases, experiments, tables, figures, logs);
# config/smoke.yaml writes to results/smoke so that it never overwrites the paper's.
results: results

# N_f of the scalar eigenbasis computed once per mesh and truncated by every experiment:
# at least the largest of fig03.n_scalars, fig04.n_scalar and fig03.n_scalar_default.
# Capped at the mesh's face count minus 2 on small meshes (the file name gives the
# actual size).
scalar_basis_size: 200

# Semi-axes (x, y, z) of the ellipsoid of Figures 4 and 8 and of the shape-operator
# study; (1, 0.85, 0.7) keeps every face acute.
ellipsoid_axes: [1.0, 0.85, 0.7]

# --- Figure 2: geodesic parallels of a surface of revolution (Section 2.3)
fig02:
  # Level of the wavy vase (covder.shapes.wavy_vase: 3 * 2**L vertices around the widest
  # ring, 2**(L+1) rings; 5 -> 96 x 64, 7,300 faces).
  level: 5
  # N_f of the directional derivative; 0 = full resolution. Measured at level 5:
  # relative RMSE of the vector 0.069 at full resolution, 0.18 / 0.14 at N_f 100 / 200.
  n_scalar: 0

# --- Figure 3: convergence of ∇̃_U V on the unit sphere (Section 3.5)
fig03:
  # Icosphere subdivision levels of the refinement series (level L has 20 * 4**L faces:
  # 2 -> 320, 6 -> 81,920). The densest level is drawn.
  levels: [2, 3, 4, 5, 6]
  # Reduced N_f settings compared (full resolution is always added).
  n_scalars: [25, 50, 100, 200]
  # N_f of "ours" in the panels: the library default covder.DEFAULT_N_SCALAR.
  n_scalar_default: 100

# --- Figure 4: properties 3-7 on the ellipsoid (Section 3.5)
fig04:
  # Subdivision levels of the ellipsoid series (same face counts as the sphere's).
  levels: [3, 4, 5, 6]
  # N_f of the reduced covariant derivative. With N_f = 100 properties 4-6 hit the
  # truncation floor at levels 5-6 (slopes 0.73 / 0.37 / 0.69 over levels 3-6); N_f = 200
  # gives 1.36 / 1.67 / 1.19 / 1.67 (measured).
  n_scalar: 200
  # N_D, the number of eigen 1-form fields computed per ellipsoid (U, V, W are picked
  # among forms 1, 3 and 4; see covder.convergence.select_property_fields).
  vector_basis_size: 8

# --- Figure 6 and the lemma checks: parallel transport on the unit sphere (Section 4.3)
fig06:
  # Icosphere level (5 -> 20,480 faces, the paper's sphere); one of fig03.levels, so the
  # mesh and its scalar basis are shared with Figure 3.
  level: 5
  # N_D values of the angle-error graph; the vector basis has the largest.
  n_ds: [50, 100, 200, 300]
  # N_f of the reduced covariant derivative (also the lemma checks'). At N_D = 300 on
  # 20,480 faces N_f = 100 gives a mean angle error of 0.0210 rad (target 0.02), N_f >=
  # 150 0.0177, at the best-approximation floor 0.0176 (measured).
  n_scalar: 200

# --- Figure 7: transport on a mesh whose discrete flow lines merge
fig07:
  # The mesh and field: "cow" (pymeshlab's raw scan, level 0) with U = its most Killing
  # field ("killing": the Bochner energy of a P1 basis of killing_fields fields), whose
  # discrete flow lines merge (measured: 120 of 300 half lines end in a sink), or
  # "irregular_sphere" (level `level`) with the rotation field ("rotation"), whose
  # transport has an exact answer but whose flow lines do not merge.
  mesh: cow
  field: killing
  killing_fields: 100
  # Level of the irregular unit sphere (the icosphere of that level remeshed at 1.3x its
  # edge length, covder.transport.irregular_sphere; 5 -> 12,344 faces). Measured: at
  # level 5 no traced flow line of U ends in a sink (0 of 300), at level 4 (2,860 faces)
  # 5 of 300 merge, but there N_D = 300 fields are too rough for the mesh (face-to-face
  # variation of the result 0.257 vs 0.135 at level 5), so level 5 is the default.
  level: 5
  # N_D and N_f of the transport.
  vector_basis_size: 300
  n_scalar: 100
  # Smaller N_D rows of the table (truncations of the same basis). Measured on the raw
  # cow, face-to-face variation of the result 0.160 / 0.182 / 0.253 / 0.300 at N_D 50 /
  # 100 / 200 / 300 (U's 0.066): the exact transport of this U is itself rough, the
  # flow-line transport 0.389 and its best approximation in the span 0.126-0.240.
  n_ds: [50, 100, 200]

# --- Figure 8: local parameterization from commuting flows (Section 4.4)
fig08:
  # Ellipsoid level (axes ellipsoid_axes; 4 -> 5,120 faces); one of fig04.levels, so the
  # mesh and its scalar basis are shared with Figure 4.
  level: 4
  # N_D and N_f of the basis in which V minimises |[U, V]|^2 + lam <U, V>^2.
  vector_basis_size: 80
  n_scalar: 100
  # The weights lam of the orthogonality term; the figure draws the grid of the largest.
  lams: [0, 1, 10]

# --- Vector-field design (Section 5.2; Figures 5, 9, 10, 11, 12): covder.design
# (workflow/rules/design.smk; the schema is properties.design of
# config/schemas/config.schema.yaml).
design:
  # Unit-sphere levels of the Figure 12 table (level L has 20 * 4**L faces; 5 -> 20,480,
  # the paper's sphere). Shared with the Figure 3 meshes. Measured smallest energy
  # (N_f = 100): 0.99557 / 0.99888 / 0.99972 at levels 3 / 4 / 5 (target |E - 1| < 0.002).
  sphere_levels: [3, 4, 5]

  # N_D of the sphere basis of Figure 12 (the six minimisers are eigenfields 1-6; more
  # fields change the smallest energy by < 1e-4, measured up to N_D = 300).
  sphere_n_fields: 100

  # N_f of "ours" in Figure 12 (the smallest energy is flat in N_f: 0.99972 for N_f =
  # 50-400 at level 5, measured).
  sphere_n_scalar: 100

  # N_f values of the Figure 12 sweep table; the sphere's scalar basis has the largest.
  sphere_n_scalar_sweep: [50, 100, 200, 400]

  # N_D of the paper-style k x k Hilbert-Schmidt energy (k^3 doubles of memory: 100 ->
  # 8 MB; its rescaled minimum depends on k, 0.66-0.89 measured for k = 16-200).
  operator_fields: 100

  # Knoppel-style peers run on every sphere level (covder.peers).
  peers: [potpourri3d, lagrange]

  # Per shape: mesh level, N_D and N_f of the design basis, and the energy form.
  # "pointwise" (the reduced ambient Jacobian): N_f must stay well above N_D
  # (check_sizes refuses N_D >= 3 (N_f - 1); spurious modes appear earlier).
  # "bochner" (P1 bases: the Weitzenböck identity, no scalar basis): the raw cow
  # (pymeshlab's 5,804-face scan, 1,402 negative cotan weights: P1 bases; the level
  # only names the file, cow_L0), whose pointwise minimisers are refused at every
  # N_f <= 600 with the P1 scalar basis (J∇φ combinations circling the thin tail) and
  # whose energies grow with N_f with any scalar basis; its Bochner energies settle
  # (smoothest 8.62 / 8.43 / 8.36 at N_D 100 / 200 / 300; the Killing form turns
  # indefinite on the coarse tail from N_D = 200, so N_D = 100). Measured.
  # torus level 2: 3,328 faces; oloid level 4: 4,838 faces.
  shapes:
    ellipsoid: {level: 4, n_fields: 100, n_scalar: 200}
    spheroid: {level: 4, n_fields: 100, n_scalar: 200}
    torus: {level: 2, n_fields: 100, n_scalar: 200}
    cow: {level: 0, n_fields: 100, n_scalar: 200, energy: bochner}
    oloid: {level: 4, n_fields: 200, n_scalar: 300}

  # Shapes of Figure 5 (as-Killing-as-possible fields) and the fields computed per shape.
  fig05_shapes: [ellipsoid, spheroid, torus, cow]
  fig05_count: 4

  # Shapes of Figure 11 (smoothest fields) and the fields drawn per shape.
  fig11_shapes: [torus, cow]
  fig11_count: 2

  # Weights s of the Dirichlet tie-breaker of the Oloid's as-gradient fields (Figure 9),
  # and the one drawn. Measured windowed geodesic curvature of their flow lines at level
  # 4 with N_D 200: 0.177 / 0.214 / 0.140 (rulings, the discretisation floor, 0.081;
  # AKVF 0.86; at N_D 100: 0.172 / 0.226 / 0.154).
  fig09_smoothness: [0.001, 0.01, 0.1]
  fig09_drawn_smoothness: 0.01

  # The constant-norm variant (covder.design.constant_norm_fields, Pottmann et al.'s
  # geodesic-field condition): norm weights mu (1 / length^2) of mu * dist^2(V, |V| = c),
  # the tie-breaker s it uses, and the mu drawn. Measured at level 4, N_D 200: windowed
  # curvature 0.156 / 0.116 / 0.138 (1.93 / 1.44 / 1.72x the rulings' floor), norm
  # spread std/mean |V| 0.16 / 0.11 / 0.09 (plain s = 0.01: 0.41), 68 / 142 / 240
  # iterations; with N_D 100 (the basis limits how constant |V| can be): 0.191 / 0.146 /
  # 0.162.
  fig09_norm_weights: [0.3, 1.0, 3.0]
  fig09_norm_smoothness: 0.01
  fig09_drawn_norm_weight: 1.0

  # Flow-line seeds, the crease margin (mean edge lengths) inside which turns are not
  # counted, and the arc-length window of the geodesic curvature (Figure 9).
  fig09_seeds: 300
  fig09_crease_margin: 3.0
  fig09_window: 0.25

  # Figure 10: shape (its reflection plane is fitted), symmetry weights (1 / length^2)
  # and the Dirichlet tie-breaker. Measured on the cow: asymmetry 0.20 / 0.083 / 0.047 /
  # 0.034 at weights 0 / 1 / 10 / 100 (exactly symmetric meshes jump at any weight > 0).
  fig10_shape: cow
  fig10_weights: [0, 1, 10, 100]
  fig10_smoothness: 0.01

# Fluid simulation on surfaces (Section 5.3, Figures 13-16; workflow/rules/fluids.smk).
# Smoke-sized values (config/smoke.yaml) are in each comment as "smoke: ...".
fluids:
  # (The fluid model follows the bases' construction: the P1 gradient and J∇φ of the P1
  # functions for P1 bases, the face gradient and the Whitney rotated gradients for the
  # paper's Hodge bases, and a Galerkin Poisson solve; the paper's variants are
  # ablations of the steady-state table, fluids.steady.curls / fluids.steady.poisson.)

  # Time integrators (covder.fluids.simulate).
  integrators:
    # Methods compared on the periodic sphere flow, the paper's baseline first:
    # RK45 (= ode45), DOP853, exponential, exponential-skew. smoke: [RK45, exponential-skew]
    periodic_methods: [RK45, DOP853, exponential-skew]
    # Method of the vortex experiments (Figures 14-16); exponential-skew conserves the
    # kinetic energy to round-off. smoke: exponential-skew
    vortex_method: exponential-skew
    # Relative and absolute tolerances of the solve_ivp methods. smoke: 1.0e-6, 1.0e-9
    rtol: 1.0e-6
    atol: 1.0e-9
    # Step of the exponential methods in time units (about 0.01 keeps the midpoint
    # iteration converged for speeds of order 1). smoke: 0.02
    time_step: 0.01

  # Steady states on the unit sphere (mesh level, needs only the scalar bases).
  steady:
    # Icosphere levels of the residual table (the densest one carries the target
    # residual 5e-5 for the Killing field). smoke: [1, 2, 3]
    levels: [3, 4, 5, 6]
    # N_f settings; each must fit scalar_basis_size (and the level's face count).
    # smoke: [16, 25]
    n_scalars: [25, 49, 64, 100]
    # Degrees ℓ of the analytic steady fields J∇Y_ℓ (and of the basis's J∇̃φ).
    # smoke: [2]
    degrees: [2, 3]
    # Rotated-gradient variants compared in the table: the bases' own ("whitney" for the
    # Hodge icospheres; "auto" names it by the construction) and the paper's J∇̃φ
    # ("face_gradient", which shrinks the flow by 16-75 % on irregular scans). The
    # figure draws the first. smoke: [whitney]
    curls: [whitney, face_gradient]
    # Poisson solves compared: "galerkin" (the library's: the stiffness of the rotated
    # gradients, an exact L² projection) and the paper's "spectral" (divide by the
    # eigenvalues). smoke: [galerkin]
    poisson: [galerkin]

  # The periodic solution on the sphere (Figure 13).
  periodic:
    # Icosphere level (5: 20,480 faces). smoke: 3
    level: 5
    # N_D, vector fields of the basis (computed by compute_vector_basis). smoke: 60
    vector_basis_size: 300
    # N_f of the fluid model; 49 = the complete groups ℓ <= 6 (Killing residual
    # 6.7e-5 at level 5, ~1.7e-5 expected at level 6). smoke: 25
    n_scalar: 49
    # Eigenvalue group ℓ of the perturbation φ_i (ℓ = 2: the paper's "third group",
    # counting the constant first; 2ℓ + 1 functions). smoke: 2
    degree: 2
    # L² norm of Σ a_i J∇φ_i relative to the Killing part. smoke: 0.5
    amplitude: 0.5
    # Simulated time in periods of the vorticity's rotation, 2π / ((1 - 2/λ) Ω).
    # smoke: 0.25
    periods: 1.0
    # Frames saved (and animated). smoke: 11
    frames: 61
    # Seed of the random direction of the a_i. smoke: 0
    seed: 0

  # Non-spherical surfaces: meshes results/meshes/torus_L{level}.ply (shared with the
  # other torus experiments of that level) and scan_L0.ply, each with bases of its own N_f.
  surfaces:
    torus:
      # covder.shapes.torus level (R = 1, r = 0.4; level 2: 3,328 faces, level 3:
      # 13,056, level 4: 52,224). smoke: 1
      level: 4
      # N_D of its vector basis (its co-exact half, about 150 fields, spans the flow).
      # smoke: 60
      vector_basis_size: 300
      # N_f of its scalar basis and fluid model. smoke: 30
      n_scalar: 200
    scan:
      # pymeshlab sample scan: bunny (56,172 faces, raw: P1 bases, 16 negative cotan
      # weights). smoke: bunny
      name: bunny
      # Or your own closed mesh file (validated by covder.load_mesh), used instead of
      # the sample scan: e.g. file: data/my_scan.ply. smoke: null
      file: null
      # Target edge length of covder.shapes.remeshed (0 keeps the raw scan, the
      # default; 0.015: 9,180 faces, the earlier remeshed variant). smoke: 0.04
      target_edge_length: 0
      # N_D of its vector basis. smoke: 60
      vector_basis_size: 300
      # N_f of its scalar basis and fluid model; on the scan N_f > N_D keeps the
      # fields' ambient components resolved: Figure 15's largest enstrophy x1.141 /
      # 1.071 / 1.048 at N_f = 400 / 600 / 800 (remeshed) and x1.044 at 1200 (raw),
      # measured; the subspace's advection tensor costs O(F r³), not O(F N² k), so a
      # large N_f is cheap. smoke: 40
      n_scalar: 1200
    sphere:
      # The unit sphere (icosphere level; 5: 20,480 faces, the Figure 6 mesh, whose
      # bases N_D 300 / N_f 200 it shares): a control for what the scan's flank is too
      # small for (Figure 16's colliding pairs). smoke: level 3, 60, 50
      level: 5
      vector_basis_size: 300
      n_scalar: 200

  # Point-vortex experiments (covder.fluids.vortex_flow), one entry per figure panel.
  # surface: torus or scan; kind: co-rotating pair, counter-rotating pair, colliding
  # pairs or triangle; center: a point near the surface (the nearest face is used);
  # direction: e1 of the tangent frame; separation: core distance (pair / triangle
  # side); t_end: simulated time; smoothing: heat-kernel time damping the projected
  # δ's Gibbs ringing (0: the paper's plain projection); circulation: Γ per vortex;
  # normal_radius: the tangent frame's normal is the mean over faces within it (0, the
  # default: the center face's own normal).
  vortices:
    # Figure 14: co-rotating pair on the torus's outer equator. smoke: separation 1.0,
    # t_end 0.5
    fig14_torus_pair:
      surface: torus
      kind: co-rotating pair
      center: [1.4, 0.0, 0.0]
      direction: [0.0, 1.0, 0.0]
      separation: 0.5
      t_end: 3.0
      smoothing: 0.0
      circulation: 1.0
    # Figure 15: counter-rotating pair travelling the length of the bunny's flank
    # (+x, from the tail end); core smoothing 0.001 keeps the cores intact (smallest
    # peak 0.47 / 0.66 / 0.82 of the start at smoothing 0 / 5e-4 / 1e-3, measured on
    # the remeshed scan). t_end 1.0: the pair reaches the far end (x 0.135 -> 0.553 of
    # the flank's 0.02-0.56) at t = 0.7 and turns down its face (measured on the raw
    # scan: separation 0.91-1.12, peak >= 0.74, enstrophy <= 1.042 of the start).
    # smoke: separation 0.2, t_end 0.1
    fig15_scan_pair:
      surface: scan
      kind: counter-rotating pair
      center: [0.135, 0.11, 0.483]
      direction: [1.0, 0.0, 0.0]
      separation: 0.12
      t_end: 1.0
      smoothing: 0.001
      circulation: 1.0
    # Figure 16 (first): two counter-rotating pairs colliding head-on on the bunny's
    # flank. Measured: the partners swap (0-3, 1-2) at t = 0.25, but the new pairs go on
    # along ±e1 (turns 10 / 161 / 15 / 174 degrees), not along e2: the flank's flat part
    # (0.5 x 0.25) has no room for it. At (0.33, 0.12, 0.54) with the mean normal over
    # 0.05: separation 0.12 / gap 0.13 (smoothing 0.001 or 5e-4) and 0.10 / 0.12 swap at
    # t = 0.09-0.12 and turn 2-180 degrees, never about 90; the cores' half width at
    # N_D 300 is about 0.05, so the pairs need separations >= 0.12 and a collision
    # needs about 3 separations of room across the direction of travel.
    # smoke: separation 0.2, t_end 0.1
    fig16_colliding_pairs:
      surface: scan
      kind: colliding pairs
      center: [0.25, 0.10, 0.48]
      direction: [1.0, 0.0, 0.0]
      separation: 0.1
      t_end: 0.5
      smoothing: 0.001
      circulation: 1.0
    # The same collision on the unit sphere, where it has room (a control, as the issue
    # allows): pairs of separation 0.4 at ±0.5 from the center along e1. Measured at
    # level 5: they collide and swap partners at t = 1.15 and leave along ±e2, turned by
    # 88.9-91.1 degrees (speed 0.226 before, 0.224 after); at level 4 78.6-101.8.
    # smoke: separation 0.8, t_end 0.2
    fig16_colliding_pairs_sphere:
      surface: sphere
      kind: colliding pairs
      center: [1.0, 0.0, 0.0]
      direction: [0.0, 1.0, 0.0]
      separation: 0.4
      gap: 0.5
      t_end: 3.0
      smoothing: 0.0
      circulation: 1.0
    # Figure 16 (second): three co-rotating vortices on an equilateral triangle, on the
    # flattest part of the flank (x 0.4-0.5; mean-normal length 0.94 over a 0.1 ball,
    # 0.85 at the earlier placement below), for one full turn. Measured (cores tracked
    # as distinct vorticity maxima): 3 cores throughout, turned 6.33 rad, side ratio
    # >= 0.84 (0.97 at the start, 0.86 at the end), enstrophy 1.022, peak >= 0.68; run
    # on to t = 0.6 two cores merge at t = 0.55 (1.5 turns). To t = 0.3: 0.79 / 0.82
    # with the triangle turned by 90 / 45 degrees, 0.78 / 0.84 at N_D 600 / N_f 2000,
    # 0.86 at (0.455, 0.177, 0.504); smoothing 0.001: 0.78. The cause at the earlier
    # placement is its ground: at N_D 600 (smaller cores) or N_f 2000 its triangle still
    # shrinks to a side ratio of 0.48-0.51; on the unit sphere at the same resolution
    # (side 0.55, N_D 300) 0.927; RK45 / DOP853 on the same reduced ODE and time step
    # 0.005 agree with exponential-skew to 5 digits.
    # smoke: separation 0.2, t_end 0.1
    fig16_triangle:
      surface: scan
      kind: triangle
      center: [0.48, 0.103, 0.503]
      direction: [1.0, 0.0, 0.0]
      separation: 0.15
      t_end: 0.35
      smoothing: 0.0005
      # the raw scan's face normal at the center is 18 degrees off the mean normal over
      # 0.05: in its plane the triangle starts at side ratio 0.87 (0.97 with the mean
      # normal; 0.64 / 0.91 at the earlier placement, 36 degrees off)
      normal_radius: 0.05
      circulation: 1.0
    # Figure 16 (third): the same triangle run on past one turn, where two of the cores
    # merge and part again (issue 24). Measured (frames every 0.01): 3 cores to t =
    # 0.55, two share one maximum from t = 0.56, flicker between one and two maxima at
    # 0.72-0.96, three again from t = 0.98 with side ratio 0.65-0.92 (0.92 at 1.12); run
    # on, two merge again at 1.16 and part at 1.28. 57 frames: one every 2 steps.
    # smoke: separation 0.2, t_end 0.1
    fig16_triangle_merge:
      surface: scan
      kind: triangle
      center: [0.48, 0.103, 0.503]
      direction: [1.0, 0.0, 0.0]
      separation: 0.15
      t_end: 1.12
      frames: 57
      smoothing: 0.0005
      normal_radius: 0.05
      circulation: 1.0
    # The earlier (paper-like) placement, further back over the haunch, with the
    # center face's own normal. Measured: the triangle starts distorted (sides 0.135 /
    # 0.089 / 0.138) and with cores of half width 0.06 (N_D 300 and smoothing 0.001)
    # two of them are one maximum from the start, all three from t = 0.1: side ratio 0,
    # enstrophy 1.10. With the mean normal (normal_radius 0.05) it starts at 0.91 and
    # two cores merge at t = 0.21 (the remeshed scan: 0.205).
    # smoke: separation 0.2, t_end 0.1
    fig16_triangle_paper:
      surface: scan
      kind: triangle
      center: [0.25, 0.10, 0.48]
      direction: [1.0, 0.0, 0.0]
      separation: 0.15
      t_end: 0.3
      smoothing: 0.001
      circulation: 1.0
    # Frames saved per vortex experiment. smoke: 6
    frames: 61

  # Viscous flow (beyond the paper): ν P_curl(2 div Def U) built from the Killing
  # operator (covder.fluids.simulate(viscosity=ν)). The sphere runs reuse the Figure 13
  # mesh, bases, N_f, perturbation and integrator settings (periodic, integrators).
  viscosity:
    # ν of the periodic sphere flow (length² / time; 0 = the inviscid run, each other ν
    # runs with every operator). smoke: [0.0, 0.05]
    viscosities: [0.0, 0.01, 0.05]
    # Viscous operators: deformation (2 div Def, the Killing operator: rotations are
    # not damped) and, for contrast, hodge (the Hodge Laplacian, νΔω: it damps the
    # rigid rotation at 2ν). smoke: [deformation, hodge]
    operators: [deformation, hodge]
    # Integrators (the viscous term joins the exponential methods' generator).
    # smoke: [exponential-skew]
    methods: [exponential-skew, RK45]
    # N_f of the deformation form's reduced Jacobian (at least periodic.n_scalar, at
    # most scalar_basis_size): a degree-ℓ mode needs its degree-(ℓ+1) components
    # resolved, (ℓ+2)² functions; 100 covers the model's top group ℓ = 6 (64).
    # smoke: 50
    n_scalar: 100
    # Simulated time in rotation periods of the Figure 13 flow. smoke: 0.25
    periods: 1.0
    # Frames saved per run. smoke: 6
    frames: 41
    # Vorticity snapshots per run kept for the figure. smoke: 3
    snapshots: 4
    # Degrees ℓ of the single-mode decay-rate table (1: rotation, J∇Y_ℓ otherwise).
    # smoke: [1, 2, 3]
    degrees: [1, 2, 3]
    # ν and simulated time of the decay-rate runs. smoke: 0.05, 0.5
    rate_viscosity: 0.05
    rate_t_end: 1.0

  # GIF animations (matplotlib PillowWriter).
  animation:
    # Frames per second. smoke: 8
    fps: 12
    # At most this many frames per GIF (evenly subsampled). smoke: 6
    max_frames: 61
    # Edge of the square GIF in inches (at 90 dpi). smoke: 2.5
    size: 4.0

# --- Section 5.1, limitations: invariance of ∇̃_U V and of the transport under a rigid
# motion and an isometric bending (covder.experiments.invariance;
# workflow/rules/invariance.smk).
invariance:
  # A closed mesh and its image under x -> R x + b, U and V carried by R, every basis
  # recomputed on the image; the paper's Hodge bases (face gradient) and P1 bases (P1
  # gradient). Measured: changes 1e-13 to 3e-12 at every N_f, 1e-15 at full resolution
  # (the scalar eigenbasis is intrinsic and the component projection linear).
  # smoke: level 2, n_scalars [16, 25], n_vector 20
  rigid:
    shape: ellipsoid
    level: 4
    n_scalars: [25, 50, 100, 200]
    n_vector: 100
    t: 1.0
    axis: [1.0, 2.0, 3.0]
    angle: 1.0
    shift: [0.3, -0.2, 0.5]
  # A flat strip and the same strip folded along its grid columns onto a polygonal
  # cylinder (every triangle congruent: exactly isometric), U = J∇ψ, V = ∇φ carried by
  # the differential; P1 bases (the strip is open), D̃_U with the face and the P1
  # gradient. smoke: levels [8, 16], n_scalars [16, 25], n_vector 20
  cylinder:
    levels: [16, 32, 64]
    n_scalars: [25, 50, 100, 200]
    n_vector: 60
    t: 0.5
    radius: 0.5
    arc_degrees: 270

# ---------------------------------------------------------------- beyond the paper (issue 7)
# Shape operator from the covariant derivative of the normal, and the connection
# Laplacian ∇*∇ (workflow/rules/curvature.smk).
curvature:
  # Refinement levels of the shape-operator convergence study per shape (the sphere and
  # ellipsoid meshes and scalar bases are those of Figures 3-4; the torus is R = 1,
  # r = 0.4, level 4: 52,224 faces).
  levels:
    sphere: [3, 4, 5, 6]
    ellipsoid: [3, 4, 5, 6]
    torus: [1, 2, 3, 4]
  # N_f of covder's shape operator (covder.shape_operator: a P1 basis of N_f functions,
  # Max's vertex normals, the P1 gradient, built per mesh); the face-based variant
  # (the paper's D̃ of the face normals, column covder_face) uses the shared scalar basis
  # truncated to min(N_f, scalar_basis_size). Measured relative RMSE of (k1, k2) at the
  # torus's level 4 (52,224 faces): N_f 200 / 250 / 300 / 400 -> 3.04e-4 / 2.06e-4 /
  # 2.00e-4 / 1.99e-4 (lagrange 2.29e-4); the face-based variant floors at 1.55e-3
  # (its k2 error 5.3e-3 for every N_f from 200 to 400).
  n_scalar: 300
  # The mesh drawn in the figure (one of levels[drawn_shape]).
  drawn_shape: ellipsoid
  drawn_level: 5
  # Connection-Laplacian spectrum on the unit sphere: icosphere level, N_D and the N_f
  # the saved vector basis carries (level 5, 300, 200: Figure 6's basis, shared).
  # Measured: 6 x 0.9997-1.0002, 10 x 4.996-4.998, 14 x 10.981-10.985.
  spectrum_level: 5
  spectrum_n_fields: 300
  spectrum_n_scalar: 200
  # Eigenvalues compared with potpourri3d, lagrange and ℓ(ℓ+1) - 1 (30 = ℓ = 1..3).
  n_eigenvalues: 30
  # Heat-flow smoothing of a noisy Killing field: times t (0 = projection only), the
  # noise level (Gaussian per face, relative to the field's RMS) and its seed.
  smoothing_times: [0.0, 0.01, 0.05, 0.2]
  smoothing_noise: 1.0
  smoothing_seed: 7

# Full-resolution ("hat basis") transport with expm_multiply (workflow/rules/fullres.smk):
# Figure 6's Γ̃_{U,2π}(U) on the unit sphere with the sparse ∇̃_U on every degree of
# freedom (covder.fullres), against the N_D-field basis of Figure 6 (fig06.level,
# max(fig06.n_ds), fig06.n_scalar) recomputed in the same run.
fullres:
  # Icosphere levels of the convergence study (3 -> 1,280 faces, 6 -> 81,920).
  levels: [3, 4, 5, 6]
  # covder.fullres.METHODS compared at every level: the paper's face operator (eqs.
  # 9-10) unstabilised / area-skew, and the P1 Galerkin vertex operator (corrected,
  # consistent or lumped mass). Measured mean angle error at level 5: face-none blows
  # up (‖Γ̃U‖/‖U‖ = 22.6; 1.6e8 at level 6), face-skew 0.059, vertex-skew 0.0011
  # (‖Γ̃U‖/‖U‖ = 0.9985), lumped 0.0066 (basis N_D = 300: 0.0177). Slopes over
  # levels 3-6: vertex-skew 1.91, face-skew 1.07.
  methods: [face-none, face-skew, vertex-none, vertex-skew, vertex-skew-consistent,
            vertex-skew-lumped]
  # Highest level per method (methods not listed run at every level): the consistent
  # mass needs a sparse LU solve per product (about 25 s at level 5 on a loaded machine).
  # face-none (its blow-up: 22.6 at level 5 already) and vertex-none (= vertex-skew to
  # 2e-6 rad) stop at level 5 too: at level 6 they cost 47 s of the rule's 208 s.
  max_level: {vertex-skew-consistent: 5, face-none: 5, vertex-none: 5}
  # Flow time in turns of the unit rotation field (t = 2π turns; Figure 6: 1).
  turns: 1.0
  # Times in [0, t] at which the norm of the transported field is recorded (figure).
  history: 41
  # The level whose transported fields are drawn (one of levels).
  figure_level: 5
  # Many-singularity example on Figure 6's mesh and basis: V = P ∇f with f of this
  # degree (covder.fullres.singular_field, a spherical harmonic of that degree, outside
  # the span of 300 eigenfields), transported one turn. Measured at level 5, degree 16:
  # relative L² error basis N_D = 300 1.00 (projection error 1.00), vertex-skew 0.197,
  # vertex-skew-consistent 0.076 (the hat functions' projection error 0.063), face-skew
  # 1.05.
  singular_degree: 16
  singular_methods: [vertex-skew, vertex-skew-consistent, face-skew]

# Right on any mesh (issue 12; workflow/rules/rough.smk, covder.rough): the unit sphere
# and the ellipsoid (1, 0.85, 0.7) triangulated badly, with the paper's Hodge bases,
# the default bases (P1 on non-Delaunay meshes) and the peers, against the analytic
# answers.
rough_meshes:
  # Entries of covder.rough.ROUGH_MESHES (icosphere and ellipsoid are the controls).
  # smoke: [icosphere, jittered_sphere]
  meshes: [icosphere, jittered_sphere, flipped_sphere, uv_sphere, graded_sphere,
           ellipsoid, jittered_ellipsoid, flipped_ellipsoid, uv_ellipsoid]
  # Level of the icosphere each mesh is built from (5: 20,480 faces). smoke: 3
  level: 5
  # Seed of the random perturbations.
  seed: 0
  # Transport and connection Laplacian: VectorBasis(n_vector), N_f n_scalar.
  # smoke: 60, 60
  n_vector: 300
  n_scalar: 200
  # N_f of the covariant-derivative error (Figure 3's generic pair). smoke: 40
  n_derivative: 100
  # smoothest_fields(VectorBasis(n_design), 7) with N_f n_design_scalar. smoke: 40, 40
  n_design: 200
  n_design_scalar: 100
  # N_f of the steady-state residual of the Killing field (100: the issue's measure;
  # n_steady_low: the fluid model's N_f). smoke: 16, 9
  n_steady: 100
  n_steady_low: 49
  # Run adobe-lagrange and potpourri3d beside covder.
  peers: true
  # The mesh whose transport errors the figure draws.
  drawn: jittered_sphere

# ---------------------------------------------------------------- open surfaces (issue 15)
# Bases with boundary conditions, transport, design and fluids with a wall on surfaces
# with boundary (covder.open_surfaces; workflow/rules/open.smk).
open_surfaces:
  # Entries of covder.open_surfaces.OPEN_SURFACES. smoke: [hemisphere, annulus, bunny10k]
  surfaces: [hemisphere, jittered_hemisphere, disk, annulus, bunny10k]
  # Hemisphere and disk level (octasphere halves: 4 * 4**level faces, 6 -> 16,384).
  # Measured at level 6: Neumann / Dirichlet eigenvalues within 8.7e-4 (jittered 9.3e-4),
  # the transport of the axial rotation at t = 2π 0.0196 rad (0.0204). smoke: 4
  level: 6
  # Tangential jitter of the jittered hemisphere (fraction of the edge length: 30 %
  # obtuse faces) and its seed.
  jitter: 0.3
  seed: 0
  # Vertices per ring of the annulus 0.5 <= r <= 1. smoke: 64
  annulus_around: 256
  # Transport of the axial rotation: N_D, N_f and the time (2π: one turn).
  # smoke: 60, 40
  n_vector: 300
  n_scalar: 200
  transport_time: 6.283185307179586
  # Design (Killing, smoothest, as-gradient; the connection spectrum): N_D and N_f of
  # the pointwise reduced Jacobian. smoke: 40, 100
  design_n_vector: 100
  design_n_scalar: 300
  # The wall-bounded Euler flow from a random divergence-free state of RMS speed 1:
  # N_D, N_f (also the steady residual's), time and exponential step. smoke: 40, 16
  fluid_n_vector: 100
  fluid_n_scalar: 49
  fluid_t_end: 2.0
  fluid_time_step: 0.02
  # Transport time of the scan's most Killing field along itself.
  scan_transport_time: 2.0
  # Weight (length) of the boundary-alignment term ∮⟨V, ν⟩² of the scan's aligned
  # smoothest field. Measured (N_D 100, N_f 300): ∮⟨V, ν⟩² 5.9e-3 / 2.9e-3 / 3.1e-4 /
  # 8.5e-6 and energy 0.0465 / 0.0473 / 0.0559 / 0.0620 at weights 0 / 1 / 10 / 100.
  scan_alignment: 10.0
  # Run adobe-lagrange and potpourri3d beside covder (their connection Laplacian has
  # the free boundary condition: another problem, first eigenvalue for reference).
  peers: true
  # The surface the figure draws.
  drawn: bunny10k

# ---------------------------------------------------------------- your own scans (issue 25)
# Your meshes through the paper's figures (docs/scans.rst; workflow/rules/scans.smk): each
# entry `name: path/to/mesh.ply` (any format pymeshlab reads), or `name: {file: path,
# repair: true, components: largest, ...}` with any key of scan_defaults, runs the design
# (Figures 5, 10, 11), the transport (Figure 7) and, closed, the vortex runs (Figures
# 15-16) or, open, the open-surface panels (with config open_surfaces's sizes), into
# results/scans/{name}/. Each file is loaded and checked (covder check) before any job.
# Build them with `snakemake scans` (make scans); rule all does not. Example:
# config/scan_example.yaml.
scans: {}

# Settings of every scan (an entry's own keys win).
scan_defaults:
  # Repair the mesh first (weld, drop degenerate / duplicate faces, split non-manifold
  # vertices and edges, orient: covder check --repair); false refuses such a mesh.
  repair: false
  # Keep every connected component ("all": more than one is refused) or the largest.
  components: all
  # N_D and N_f of the design (Figures 5, 10, 11) and the transport (Figure 7), as the
  # cow's; and of the fluid (Figures 15-16: point vortices need many fields, the
  # bunny's N_D 300). One basis of the larger sizes is computed, each experiment takes
  # its truncation.
  n_fields: 100
  n_scalar: 200
  fluid_n_fields: 300
  fluid_n_scalar: 600
  # Design energy form: auto (bochner on P1 bases of a closed genus-0 mesh, as the cow's
  # Figures 5, 10, 11; pointwise otherwise), pointwise or bochner.
  energy: auto
  # Fields of Figure 5 (most Killing) and Figure 11 (smoothest).
  killing_count: 4
  smoothest_count: 2
  # Figure 10: symmetry weights (1 / length^2) and the Dirichlet tie-breaker (the cow's).
  symmetry_weights: [0, 1, 10, 100]
  symmetry_smoothness: 0.01
  # Figure 7: smaller N_D rows of the transport table (truncations of the basis).
  transport_n_ds: [50]
  # Figures 15-16 (closed scans): vortex separation d as a fraction of sqrt(area)
  # (Figure 15's bunny: 0.12; 0.2 resolves the pair at N_D 300 on the 10,796-face
  # airplane, where 0.12 is one blob), time to travel this many separations (t = 2π k d²),
  # core smoothing in units of d², frames; the center (default: the flattest spot over
  # 2 d) and e1 (default: the long axis) as [x, y, z].
  vortex_separation: 0.2
  vortex_travel: 4.0
  vortex_smoothing: 0.07
  vortex_frames: 31
  vortex_center: null
  vortex_direction: null
