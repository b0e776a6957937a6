$schema: "https://json-schema.org/draft/2020-12/schema"
title: covder workflow configuration
description: >
  Configuration of the workflow that rebuilds Figures 2-16 of Azencot et al. 2015
  (Sections 2.3, 3.5, 4.2-4.4, 5.2, 5.3). Validated in workflow/rules/common.smk; a missing key
  takes its default.
type: object
additionalProperties: false

$defs:
  vector3:
    type: array
    items: {type: number}
    minItems: 3
    maxItems: 3
  positive:
    type: number
    exclusiveMinimum: 0
  vortex_experiment:
    type: object
    additionalProperties: false
    required: [surface, kind, center, direction, separation, t_end]
    properties:
      surface:
        description: >-
          Which surface (fluids.surfaces) the vortices live on: the torus, the scan, or
          the unit sphere (a control with room for configurations the scan is too small for).
        enum: [torus, scan, sphere]
      kind:
        description: Vortex configuration (covder.fluids.VORTEX_KINDS).
        enum: [co-rotating pair, counter-rotating pair, colliding pairs, triangle]
      center:
        description: A point near the surface; the nearest face is the configuration's center.
        $ref: "#/$defs/vector3"
      direction:
        description: Direction of e1 of the tangent frame (not normal to the surface there).
        $ref: "#/$defs/vector3"
      separation:
        description: Core distance of a pair, or the triangle's side (length units).
        type: number
        exclusiveMinimum: 0
        maximum: 10
      t_end:
        description: Simulated time.
        type: number
        exclusiveMinimum: 0
        maximum: 1000
      smoothing:
        description: Heat-kernel time damping the projected point vortices (0 = none).
        type: number
        minimum: 0
        maximum: 1
        default: 0.0
      normal_radius:
        description: >-
          Radius over which the face normals are averaged for the tangent frame the
          vortices are placed in (0 = the center face's own normal).
        type: number
        minimum: 0
        maximum: 10
        default: 0.0
      circulation:
        description: Circulation of each vortex (the sign comes from the configuration).
        type: number
        exclusiveMinimum: 0
        maximum: 100
        default: 1.0
      frames:
        description: Frames saved for this run (default fluids.vortices.frames).
        type: integer
        minimum: 2
        maximum: 2000
      gap:
        description: >-
          Colliding pairs: half the distance between the two pairs' midpoints at the start
          (null: twice the separation).
        type: [number, "null"]
        exclusiveMinimum: 0
        maximum: 10
        default: null

  fluids:
    description: Fluid simulation on surfaces (Section 5.3, Figures 13-16).
    type: object
    additionalProperties: false
    properties:
      integrators:
        type: object
        additionalProperties: false
        default: {}
        properties:
          periodic_methods:
            description: Integrators compared on the periodic sphere flow (baseline first).
            type: array
            items: {enum: [RK45, DOP853, exponential, exponential-skew]}
            minItems: 1
            uniqueItems: true
            default: [RK45, DOP853, exponential-skew]
          vortex_method:
            description: Integrator of the vortex experiments.
            enum: [RK45, DOP853, exponential, exponential-skew]
            default: exponential-skew
          rtol:
            description: Relative tolerance of the solve_ivp methods.
            type: number
            exclusiveMinimum: 0
            maximum: 0.1
            default: 1.0e-6
          atol:
            description: Absolute tolerance of the solve_ivp methods.
            type: number
            exclusiveMinimum: 0
            maximum: 0.1
            default: 1.0e-9
          time_step:
            description: Step of the exponential methods (time units).
            type: number
            exclusiveMinimum: 0
            maximum: 1
            default: 0.01

      steady:
        type: object
        additionalProperties: false
        default: {}
        properties:
          levels:
            description: Icosphere levels of the steady-state residual table (at least two).
            type: array
            items: {type: integer, minimum: 0, maximum: 7}
            minItems: 2
            uniqueItems: true
            default: [3, 4, 5, 6]
          n_scalars:
            description: N_f settings of the table (each at most scalar_basis_size).
            type: array
            items: {type: integer, minimum: 2, maximum: 2000}
            minItems: 1
            uniqueItems: true
            default: [25, 49, 64, 100]
          degrees:
            description: Degrees ℓ of the steady fields J∇Y_ℓ.
            type: array
            items: {type: integer, minimum: 1, maximum: 10}
            uniqueItems: true
            default: [2, 3]
          curls:
            description: Rotated-gradient variants compared in the table (the first is drawn).
            type: array
            items: {enum: [auto, whitney, p1, face_gradient]}
            minItems: 1
            uniqueItems: true
            default: [whitney, face_gradient]
          poisson:
            description: Poisson solves compared in the table (galerkin, the paper's spectral).
            type: array
            items: {enum: [galerkin, spectral]}
            minItems: 1
            uniqueItems: true
            default: [galerkin]

      periodic:
        type: object
        additionalProperties: false
        default: {}
        properties:
          level:
            description: Icosphere level of the periodic flow.
            type: integer
            minimum: 1
            maximum: 7
            default: 5
          vector_basis_size:
            description: N_D of the sphere's vector basis.
            type: integer
            minimum: 8
            maximum: 2000
            default: 300
          n_scalar:
            description: N_f of the fluid model (at most scalar_basis_size).
            type: integer
            minimum: 4
            maximum: 2000
            default: 49
          degree:
            description: Eigenvalue group ℓ of the perturbation (ℓ = 2 is the paper's third group).
            type: integer
            minimum: 2
            maximum: 10
            default: 2
          amplitude:
            description: L² norm of the perturbation relative to the Killing field.
            type: number
            minimum: 0
            maximum: 10
            default: 0.5
          periods:
            description: Simulated time in rotation periods of the vorticity.
            type: number
            exclusiveMinimum: 0
            maximum: 20
            default: 1.0
          frames:
            description: Frames saved.
            type: integer
            minimum: 2
            maximum: 2000
            default: 61
          seed:
            description: Seed of the perturbation's random direction.
            type: integer
            minimum: 0
            default: 0

      surfaces:
        type: object
        additionalProperties: false
        default: {}
        properties:
          torus:
            type: object
            additionalProperties: false
            default: {}
            properties:
              level:
                description: covder.shapes.torus level.
                type: integer
                minimum: 0
                maximum: 6
                default: 4
              vector_basis_size:
                description: N_D of the torus's vector basis.
                type: integer
                minimum: 8
                maximum: 2000
                default: 300
              n_scalar:
                description: N_f of the torus's scalar basis and fluid model.
                type: integer
                minimum: 4
                maximum: 2000
                default: 200
          scan:
            type: object
            additionalProperties: false
            default: {}
            properties:
              name:
                description: pymeshlab sample scan (covder.shapes.SCANS).
                enum: [bunny, cow, bone, airplane]
                default: bunny
              file:
                description: >
                  Your own closed mesh file (any format pymeshlab reads), used instead
                  of the sample scan; relative to the working directory. Null: use name.
                type: [string, "null"]
                default: null
              target_edge_length:
                description: Isotropic remeshing target edge length (0 keeps the raw scan).
                type: number
                minimum: 0
                maximum: 1
                default: 0
              vector_basis_size:
                description: N_D of the scan's vector basis.
                type: integer
                minimum: 8
                maximum: 2000
                default: 300
              n_scalar:
                description: N_f of the scan's scalar basis and fluid model.
                type: integer
                minimum: 4
                maximum: 2000
                default: 1200
          sphere:
            type: object
            additionalProperties: false
            default: {}
            properties:
              level:
                description: Icosphere level of the unit sphere (4 -> 5,120 faces).
                type: integer
                minimum: 1
                maximum: 7
                default: 4
              vector_basis_size:
                description: N_D of the sphere's vector basis.
                type: integer
                minimum: 8
                maximum: 2000
                default: 300
              n_scalar:
                description: >-
                  N_f of the sphere's scalar basis and fluid model (scalar_basis_size
                  shares the sphere's basis with Figure 3).
                type: integer
                minimum: 4
                maximum: 2000
                default: 200

      vortices:
        type: object
        additionalProperties: false
        default: {}
        properties:
          fig14_torus_pair: {$ref: "#/$defs/vortex_experiment"}
          fig15_scan_pair: {$ref: "#/$defs/vortex_experiment"}
          fig16_colliding_pairs: {$ref: "#/$defs/vortex_experiment"}
          fig16_triangle: {$ref: "#/$defs/vortex_experiment"}
          fig16_triangle_paper: {$ref: "#/$defs/vortex_experiment"}
          fig16_colliding_pairs_sphere: {$ref: "#/$defs/vortex_experiment"}
          fig16_triangle_merge: {$ref: "#/$defs/vortex_experiment"}
          frames:
            description: Frames saved per vortex experiment.
            type: integer
            minimum: 2
            maximum: 2000
            default: 61

      viscosity:
        description: >
          Viscous flow beyond the paper (ν P_curl(2 div Def U), the Killing operator) on
          the Figure 13 sphere setup; rules run_fluid_viscosity and plot_beyond_viscosity.
        type: object
        additionalProperties: false
        default: {}
        properties:
          viscosities:
            description: ν of the periodic sphere flow (0 = inviscid), length² / time.
            type: array
            items: {type: number, minimum: 0, maximum: 10}
            minItems: 1
            uniqueItems: true
            default: [0.0, 0.01, 0.05]
          operators:
            description: Viscous operators (covder.fluids.VISCOUS_OPERATORS).
            type: array
            items: {enum: [deformation, hodge]}
            minItems: 1
            uniqueItems: true
            default: [deformation, hodge]
          methods:
            description: Integrators of the viscous runs (covder.fluids.METHODS).
            type: array
            items: {enum: [RK45, DOP853, exponential, exponential-skew]}
            minItems: 1
            uniqueItems: true
            default: [exponential-skew, RK45]
          n_scalar:
            description: >
              N_f of the deformation form's reduced Jacobian (at least
              fluids.periodic.n_scalar, at most scalar_basis_size).
            type: integer
            minimum: 4
            maximum: 2000
            default: 100
          periods:
            description: Simulated time in rotation periods of the Figure 13 flow.
            type: number
            exclusiveMinimum: 0
            maximum: 20
            default: 1.0
          frames:
            description: Frames saved per run.
            type: integer
            minimum: 2
            maximum: 2000
            default: 41
          snapshots:
            description: Vorticity snapshots per run kept for the figure.
            type: integer
            minimum: 1
            maximum: 12
            default: 4
          degrees:
            description: Degrees ℓ of the single-mode decay-rate table (1 = rotation).
            type: array
            items: {type: integer, minimum: 1, maximum: 10}
            minItems: 1
            uniqueItems: true
            default: [1, 2, 3]
          rate_viscosity:
            description: ν of the single-mode decay-rate runs.
            type: number
            exclusiveMinimum: 0
            maximum: 10
            default: 0.05
          rate_t_end:
            description: Simulated time of the single-mode decay-rate runs.
            type: number
            exclusiveMinimum: 0
            maximum: 100
            default: 1.0

      animation:
        type: object
        additionalProperties: false
        default: {}
        properties:
          fps:
            description: GIF frames per second.
            type: integer
            minimum: 1
            maximum: 60
            default: 12
          max_frames:
            description: At most this many frames per GIF.
            type: integer
            minimum: 2
            maximum: 1000
            default: 61
          size:
            description: Edge of the square GIF in inches (90 dpi).
            type: number
            minimum: 1
            maximum: 20
            default: 4.0

  level:
    type: integer
    minimum: 0
    maximum: 7
  levels:
    type: array
    items: {$ref: "#/$defs/level"}
    minItems: 2
    uniqueItems: true
  n_scalar:
    type: integer
    minimum: 1

properties:
  results:
    description: >
      Folder every output is written to (meshes, bases, experiments, tables, figures,
      animations, logs, benchmarks), relative to the working directory.
    type: string
    minLength: 1
    default: results

  scalar_basis_size:
    description: >
      N_f of the scalar eigenbasis computed once per mesh (capped at the face count
      minus 2); at least the largest N_f any experiment uses.
    type: integer
    minimum: 10
    default: 200

  ellipsoid_axes:
    description: Semi-axes (x, y, z) of the ellipsoid of Figures 4 and 8, all positive.
    type: array
    items:
      type: number
      exclusiveMinimum: 0
    minItems: 3
    maxItems: 3
    default: [1.0, 0.85, 0.7]

  fig02:
    description: Figure 2, geodesic parallels of a surface of revolution (Section 2.3).
    type: object
    additionalProperties: false
    default: {}
    properties:
      level:
        description: >
          Level of the wavy vase (3 * 2**L vertices around, 2**(L+1) rings;
          5 -> 7,300 faces).
        type: integer
        minimum: 1
        maximum: 7
        default: 5
      n_scalar:
        description: N_f of the directional derivative; 0 = full resolution.
        type: integer
        minimum: 0
        maximum: 2000
        default: 0

  fig03:
    description: Figure 3, convergence of the covariant derivative on the unit sphere.
    type: object
    additionalProperties: false
    default: {}
    properties:
      levels:
        description: >
          Icosphere subdivision levels of the series (level L has 20 * 4**L faces).
          At least two, for a slope; the largest is drawn.
        $ref: "#/$defs/levels"
        default: [2, 3, 4, 5, 6]
      n_scalars:
        description: Reduced N_f settings compared (full resolution is always added).
        type: array
        items: {$ref: "#/$defs/n_scalar"}
        minItems: 1
        uniqueItems: true
        default: [25, 50, 100, 200]
      n_scalar_default:
        description: N_f of "ours" in the panels (the library's DEFAULT_N_SCALAR).
        $ref: "#/$defs/n_scalar"
        default: 100

  fig04:
    description: Figure 4, properties 3-7 of the covariant derivative on the ellipsoid.
    type: object
    additionalProperties: false
    default: {}
    properties:
      levels:
        description: Subdivision levels of the ellipsoid series (at least two).
        $ref: "#/$defs/levels"
        default: [3, 4, 5, 6]
      n_scalar:
        description: >
          N_f of the reduced covariant derivative; at least 10, because f and g are
          scalar eigenfunctions 8 and 10.
        type: integer
        minimum: 10
        default: 100
      vector_basis_size:
        description: >
          N_D, the number of eigen 1-form fields per ellipsoid; U, V, W are forms 4, 3,
          1, so at least 4.
        type: integer
        minimum: 4
        maximum: 200
        default: 8

  fig06:
    description: Figure 6 and the lemma checks, parallel transport on the unit sphere.
    type: object
    additionalProperties: false
    default: {}
    properties:
      level:
        description: Icosphere level of the transport and the lemma checks (5 -> 20,480 faces).
        type: integer
        minimum: 1
        maximum: 7
        default: 5
      n_ds:
        description: N_D values of the angle-error graph (the vector basis has the largest).
        type: array
        items:
          type: integer
          minimum: 1
          maximum: 1000
        minItems: 1
        uniqueItems: true
        default: [50, 100, 200, 300]
      n_scalar:
        description: >
          N_f of the reduced covariant derivative (and the lemma checks'); at least 150
          for the 0.02 rad target at N_D = 300 on 20,480 faces.
        type: integer
        minimum: 1
        maximum: 2000
        default: 200

  fig07:
    description: Figure 7, transport on a mesh whose discrete flow lines merge.
    type: object
    additionalProperties: false
    default: {}
    properties:
      mesh:
        description: The mesh, the raw cow scan or the remeshed irregular unit sphere.
        enum: [cow, irregular_sphere]
        default: cow
      field:
        description: U, the most Killing field or the sphere's rotation field.
        enum: [killing, rotation]
        default: killing
      killing_fields:
        description: N_D of the design basis of the most Killing field.
        type: integer
        minimum: 6
        maximum: 500
        default: 100
      level:
        description: >
          Level of the irregular unit sphere (the icosphere of that level remeshed;
          5 -> 12,344 faces).
        type: integer
        minimum: 2
        maximum: 7
        default: 5
      vector_basis_size:
        description: N_D of the transport.
        type: integer
        minimum: 2
        maximum: 1000
        default: 300
      n_scalar:
        description: N_f of the reduced covariant derivative.
        type: integer
        minimum: 1
        maximum: 2000
        default: 100
      n_ds:
        description: >-
          Smaller N_D rows of the table (truncations of the basis; the figure draws
          vector_basis_size).
        type: array
        items: {type: integer, minimum: 2, maximum: 1000}
        uniqueItems: true
        default: [50, 100, 200]

  fig08:
    description: Figure 8, local parameterization from commuting flows (Section 4.4).
    type: object
    additionalProperties: false
    default: {}
    properties:
      level:
        description: Ellipsoid level (axes ellipsoid_axes; 4 -> 5,120 faces).
        $ref: "#/$defs/level"
        default: 4
      vector_basis_size:
        description: N_D of the basis in which the commuting field V is sought.
        type: integer
        minimum: 4
        maximum: 1000
        default: 80
      n_scalar:
        description: N_f of the Lie bracket matrix and the mesh-level energies.
        type: integer
        minimum: 1
        maximum: 2000
        default: 100
      lams:
        description: >
          Weights lambda of the orthogonality term (non-negative); the grid of the
          largest is drawn.
        type: array
        items:
          type: number
          minimum: 0
          maximum: 1000
        minItems: 1
        uniqueItems: true
        default: [0, 1, 10]

  design:
    default: {}
    description: >
      Vector-field design (Section 5.2; Figures 5, 9, 10, 11, 12; covder.design).
    type: object
    additionalProperties: false
    $defs:
      shape_basis:
        type: object
        additionalProperties: false
        required: [level, n_fields, n_scalar]
        properties:
          level: {type: integer, minimum: 0, maximum: 6}
          n_fields: {type: integer, minimum: 6, maximum: 500}
          n_scalar: {type: integer, minimum: 10, maximum: 2000}
          energy:
            description: Design energy form (covder.design), "bochner" for P1 bases.
            enum: [pointwise, bochner]
            default: pointwise
    properties:
      sphere_levels:
        description: Unit-sphere levels of the Figure 12 table (20 * 4**L faces).
        type: array
        items: {type: integer, minimum: 1, maximum: 6}
        minItems: 1
        uniqueItems: true
        default: [3, 4, 5]
      sphere_n_fields:
        description: N_D of the Figure 12 sphere basis.
        type: integer
        minimum: 7
        maximum: 500
        default: 100
      sphere_n_scalar:
        description: N_f of the Figure 12 smoothest field.
        type: integer
        minimum: 10
        maximum: 2000
        default: 100
      sphere_n_scalar_sweep:
        description: N_f values of the Figure 12 sweep table.
        type: array
        items: {type: integer, minimum: 10, maximum: 2000}
        minItems: 1
        uniqueItems: true
        default: [50, 100, 200, 400]
      operator_fields:
        description: N_D of the paper-style Hilbert-Schmidt energy (0 = skip).
        type: integer
        minimum: 0
        maximum: 300
        default: 100
      peers:
        description: Knoppel-style peers run on every sphere level.
        type: array
        items: {enum: [potpourri3d, lagrange]}
        uniqueItems: true
        default: [potpourri3d, lagrange]
      shapes:
        description: Per-shape mesh level, N_D and N_f of the design basis.
        type: object
        additionalProperties: false
        properties:
          ellipsoid: {$ref: "#/properties/design/$defs/shape_basis"}
          spheroid: {$ref: "#/properties/design/$defs/shape_basis"}
          torus: {$ref: "#/properties/design/$defs/shape_basis"}
          cow: {$ref: "#/properties/design/$defs/shape_basis"}
          oloid: {$ref: "#/properties/design/$defs/shape_basis"}
        required: [oloid]
        default:
          ellipsoid: {level: 4, n_fields: 100, n_scalar: 200}
          spheroid: {level: 4, n_fields: 100, n_scalar: 200}
          torus: {level: 2, n_fields: 100, n_scalar: 200}
          cow: {level: 0, n_fields: 100, n_scalar: 600}
          oloid: {level: 4, n_fields: 100, n_scalar: 300}
      fig05_shapes:
        description: Shapes of Figure 5 (keys of shapes).
        type: array
        items: {enum: [ellipsoid, spheroid, torus, cow, oloid]}
        minItems: 1
        uniqueItems: true
        default: [ellipsoid, spheroid, torus, cow]
      fig05_count:
        description: As-Killing-as-possible fields computed per shape.
        type: integer
        minimum: 1
        maximum: 10
        default: 4
      fig11_shapes:
        description: Shapes of Figure 11 (keys of shapes).
        type: array
        items: {enum: [ellipsoid, spheroid, torus, cow, oloid]}
        minItems: 1
        uniqueItems: true
        default: [torus, cow]
      fig11_count:
        description: Smoothest fields drawn per shape.
        type: integer
        minimum: 1
        maximum: 4
        default: 2
      fig09_smoothness:
        description: Dirichlet tie-breaker weights of the Oloid's as-gradient fields.
        type: array
        items: {type: number, exclusiveMinimum: 0, maximum: 10}
        minItems: 1
        uniqueItems: true
        default: [0.001, 0.01, 0.1]
      fig09_drawn_smoothness:
        description: The tie-breaker weight drawn in Figure 9 (one of fig09_smoothness).
        type: number
        exclusiveMinimum: 0
        maximum: 10
        default: 0.01
      fig09_norm_weights:
        description: Norm weights mu (1 / length^2) of the Oloid's constant-norm as-gradient fields.
        type: array
        items: {type: number, exclusiveMinimum: 0, maximum: 1000}
        minItems: 1
        uniqueItems: true
        default: [0.3, 1.0, 3.0]
      fig09_norm_smoothness:
        description: Dirichlet tie-breaker weight of the constant-norm fields.
        type: number
        minimum: 0
        maximum: 10
        default: 0.01
      fig09_drawn_norm_weight:
        description: The norm weight drawn in Figure 9 (one of fig09_norm_weights).
        type: number
        exclusiveMinimum: 0
        maximum: 1000
        default: 1.0
      fig09_seeds:
        description: Flow-line seed faces on the Oloid.
        type: integer
        minimum: 10
        maximum: 5000
        default: 300
      fig09_crease_margin:
        description: Mean edge lengths from the creases inside which turns are not counted.
        type: number
        minimum: 0
        maximum: 20
        default: 3.0
      fig09_window:
        description: Arc-length window of the geodesic curvature (Oloid units).
        type: number
        exclusiveMinimum: 0
        maximum: 2
        default: 0.25
      fig10_shape:
        description: Shape of Figure 10 (a key of shapes).
        enum: [ellipsoid, spheroid, torus, cow, oloid]
        default: cow
      fig10_weights:
        description: Symmetry weights of Figure 10 (1 / length^2), at least three.
        type: array
        items: {type: number, minimum: 0, maximum: 1000000}
        minItems: 3
        uniqueItems: true
        default: [0, 1, 10, 100]
      fig10_smoothness:
        description: Dirichlet tie-breaker of the Figure 10 as-gradient fields.
        type: number
        minimum: 0
        maximum: 10
        default: 0.01

  fluids:
    default: {}
    $ref: "#/$defs/fluids"

  # ------------------------------------------------------------ beyond the paper (issue 7)
  curvature:
    description: Shape operator and connection Laplacian (workflow/rules/curvature.smk).
    type: object
    additionalProperties: false
    default: {}
    properties:
      levels:
        description: Refinement levels of the shape-operator study per analytic shape.
        type: object
        additionalProperties: false
        default: {sphere: [3, 4, 5, 6], ellipsoid: [3, 4, 5, 6], torus: [1, 2, 3, 4]}
        properties:
          sphere:
            description: Icosphere levels (20 * 4**L faces).
            type: array
            items: {type: integer, minimum: 1, maximum: 7}
            uniqueItems: true
            default: [3, 4, 5, 6]
          ellipsoid:
            description: Ellipsoid levels (ellipsoid_axes; 20 * 4**L faces).
            type: array
            items: {type: integer, minimum: 1, maximum: 7}
            uniqueItems: true
            default: [3, 4, 5, 6]
          torus:
            description: Torus levels (covder.shapes.torus, R = 1, r = 0.4).
            type: array
            items: {type: integer, minimum: 0, maximum: 5}
            uniqueItems: true
            default: [1, 2, 3, 4]
      n_scalar:
        description: >
          N_f of covder's shape operator (a P1 scalar basis of that size is built per
          mesh); the face-based variant uses the shared scalar basis truncated to
          min(n_scalar, scalar_basis_size).
        type: integer
        minimum: 1
        maximum: 2000
        default: 300
      drawn_shape:
        description: Shape drawn in the shape-operator figure.
        type: string
        enum: [sphere, ellipsoid, torus]
        default: ellipsoid
      drawn_level:
        description: Level drawn (one of levels[drawn_shape]).
        type: integer
        minimum: 0
        maximum: 7
        default: 5
      spectrum_level:
        description: Icosphere level of the connection-Laplacian spectrum.
        type: integer
        minimum: 1
        maximum: 7
        default: 5
      spectrum_n_fields:
        description: N_D of the vector basis of the spectrum.
        type: integer
        minimum: 6
        maximum: 2000
        default: 300
      spectrum_n_scalar:
        description: N_f carried by that vector basis (at most scalar_basis_size).
        type: integer
        minimum: 1
        maximum: 2000
        default: 200
      n_eigenvalues:
        description: Eigenvalues compared (at most spectrum_n_fields).
        type: integer
        minimum: 1
        maximum: 500
        default: 30
      smoothing_times:
        description: Heat-flow times t of the smoothing demo (length², 0 = projection).
        type: array
        items: {type: number, minimum: 0, maximum: 100}
        minItems: 1
        default: [0.0, 0.01, 0.05, 0.2]
      smoothing_noise:
        description: Noise standard deviation relative to the clean field's RMS.
        type: number
        minimum: 0
        maximum: 100
        default: 1.0
      smoothing_seed:
        description: Seed of the noise.
        type: integer
        minimum: 0
        maximum: 4294967295
        default: 7

  fullres:
    description: Full-resolution transport with expm_multiply (workflow/rules/fullres.smk).
    type: object
    additionalProperties: false
    default: {}
    properties:
      levels:
        description: Icosphere levels of the full-resolution convergence study.
        type: array
        items: {type: integer, minimum: 1, maximum: 7}
        minItems: 1
        uniqueItems: true
        default: [3, 4, 5, 6]
      methods:
        description: covder.fullres.METHODS run at every level.
        type: array
        items: {enum: [face-none, face-skew, vertex-none, vertex-skew, vertex-skew-consistent, vertex-skew-lumped]}
        minItems: 1
        uniqueItems: true
        default: [face-none, face-skew, vertex-none, vertex-skew, vertex-skew-consistent, vertex-skew-lumped]
      max_level:
        description: Highest level per method (methods not listed run at every level).
        type: object
        propertyNames: {enum: [face-none, face-skew, vertex-none, vertex-skew, vertex-skew-consistent, vertex-skew-lumped]}
        additionalProperties: {type: integer, minimum: 1, maximum: 7}
        default: {vertex-skew-consistent: 5}
      turns:
        description: Flow time in turns of the unit rotation field (t = 2π turns).
        type: number
        exclusiveMinimum: 0
        maximum: 10
        default: 1.0
      history:
        description: Number of times in [0, t] at which the transported norm is recorded.
        type: integer
        minimum: 2
        maximum: 1000
        default: 41
      figure_level:
        description: Level whose transported fields are drawn (one of levels).
        type: integer
        minimum: 1
        maximum: 7
        default: 5
      singular_degree:
        description: Degree of f in the many-singularity field V = P grad f (fig06 mesh).
        type: integer
        minimum: 1
        maximum: 64
        default: 16
      singular_methods:
        description: Full-resolution methods of the many-singularity example.
        type: array
        items: {enum: [face-none, face-skew, vertex-none, vertex-skew, vertex-skew-consistent, vertex-skew-lumped]}
        minItems: 1
        uniqueItems: true
        default: [vertex-skew, face-skew]

  rough_meshes:
    description: Badly shaped triangulations of the sphere and the ellipsoid (issue 12; covder.rough).
    type: object
    additionalProperties: false
    default: {}
    properties:
      meshes:
        description: Entries of covder.rough.ROUGH_MESHES.
        type: array
        items: {enum: [icosphere, jittered_sphere, flipped_sphere, uv_sphere, graded_sphere, ellipsoid, jittered_ellipsoid, flipped_ellipsoid, uv_ellipsoid]}
        minItems: 1
        uniqueItems: true
        default: [icosphere, jittered_sphere, flipped_sphere, uv_sphere, graded_sphere, ellipsoid, jittered_ellipsoid, flipped_ellipsoid, uv_ellipsoid]
      level:
        description: Icosphere level each mesh is built from (5 -> 20,480 faces).
        type: integer
        minimum: 1
        maximum: 7
        default: 5
      seed:
        description: Seed of the random perturbations.
        type: integer
        minimum: 0
        maximum: 4294967295
        default: 0
      n_vector:
        description: N_D of the transport and connection-Laplacian bases.
        type: integer
        minimum: 16
        default: 300
      n_scalar:
        description: N_f of the transport and connection-Laplacian bases.
        type: integer
        minimum: 2
        default: 200
      n_derivative:
        description: N_f of the covariant-derivative error.
        type: integer
        minimum: 2
        default: 100
      n_design:
        description: N_D of smoothest_fields.
        type: integer
        minimum: 7
        default: 200
      n_design_scalar:
        description: N_f of smoothest_fields.
        type: integer
        minimum: 2
        default: 100
      n_steady:
        description: N_f of the steady-state residual.
        type: integer
        minimum: 2
        default: 100
      n_steady_low:
        description: N_f of the second steady-state residual column.
        type: integer
        minimum: 2
        default: 49
      peers:
        description: Run adobe-lagrange and potpourri3d beside covder.
        type: boolean
        default: true
      drawn:
        description: The mesh whose transport errors the figure draws (one of meshes).
        enum: [icosphere, jittered_sphere, flipped_sphere, uv_sphere, graded_sphere, ellipsoid, jittered_ellipsoid, flipped_ellipsoid, uv_ellipsoid]
        default: jittered_sphere
  open_surfaces:
    description: Open surfaces with boundary conditions (issue 15; covder.open_surfaces).
    type: object
    additionalProperties: false
    default: {}
    properties:
      surfaces:
        description: Entries of covder.open_surfaces.OPEN_SURFACES.
        type: array
        items: {enum: [hemisphere, jittered_hemisphere, disk, annulus, bunny10k]}
        minItems: 1
        uniqueItems: true
        default: [hemisphere, jittered_hemisphere, disk, annulus, bunny10k]
      level:
        description: Octasphere level of the hemisphere and the disk (4 * 4**level faces).
        type: integer
        minimum: 2
        maximum: 7
        default: 6
      jitter:
        description: Tangential jitter of the jittered hemisphere (fraction of the edge length).
        type: number
        minimum: 0
        maximum: 0.45
        default: 0.3
      seed:
        description: Seed of the jitter and of the fluid's random initial state.
        type: integer
        minimum: 0
        maximum: 4294967295
        default: 0
      annulus_around:
        description: Vertices per ring of the annulus.
        type: integer
        minimum: 16
        default: 256
      n_vector:
        description: N_D of the transport basis.
        type: integer
        minimum: 16
        default: 300
      n_scalar:
        description: N_f of the transport basis.
        type: integer
        minimum: 2
        default: 200
      transport_time:
        description: Flow time of the axial rotation's transport (2π is one turn).
        type: number
        exclusiveMinimum: 0
        default: 6.283185307179586
      design_n_vector:
        description: N_D of the design and connection-spectrum basis (at least 15).
        type: integer
        minimum: 16
        default: 100
      design_n_scalar:
        description: N_f of the design basis's pointwise reduced Jacobian.
        type: integer
        minimum: 2
        default: 300
      fluid_n_vector:
        description: N_D of the wall-bounded Euler flow.
        type: integer
        minimum: 8
        default: 100
      fluid_n_scalar:
        description: N_f of the Euler flow and of the steady residual.
        type: integer
        minimum: 4
        default: 49
      fluid_t_end:
        description: Simulated time of the Euler flow (RMS speed 1).
        type: number
        exclusiveMinimum: 0
        default: 2.0
      fluid_time_step:
        description: Step of the exponential integrator.
        type: number
        exclusiveMinimum: 0
        default: 0.02
      scan_transport_time:
        description: Transport time of the scan's most Killing field along itself.
        type: number
        exclusiveMinimum: 0
        default: 2.0
      scan_alignment:
        description: Weight (length) of the boundary-alignment term of the scan's aligned smoothest field.
        type: number
        minimum: 0
        default: 10.0
      peers:
        description: Run adobe-lagrange and potpourri3d beside covder.
        type: boolean
        default: true
      drawn:
        description: The surface the figure draws (its scan panels need bunny10k).
        enum: [bunny10k]
        default: bunny10k

  invariance:
    description: >-
      The limitations of Section 5.1 measured (covder.experiments.invariance): the change
      of ∇̃_U V and of the transport under a rigid motion and an isometric bending.
    type: object
    additionalProperties: false
    default: {}
    properties:
      rigid:
        description: A closed mesh and its image under a rotation and translation.
        type: object
        additionalProperties: false
        default: {}
        properties:
          shape:
            description: The mesh (results/meshes/{shape}_L{level}.ply).
            enum: [ellipsoid, sphere, spheroid, torus]
            default: ellipsoid
          level:
            description: Its level (ellipsoid 4 -> 5,120 faces).
            type: integer
            minimum: 1
            maximum: 6
            default: 4
          n_scalars:
            description: N_f of the reduced D̃_U (full resolution is always added).
            type: array
            items: {type: integer, minimum: 2}
            minItems: 1
            uniqueItems: true
            default: [25, 50, 100, 200]
          n_vector:
            description: N_D of the transport basis.
            type: integer
            minimum: 4
            default: 100
          t:
            description: Flow time of the transport.
            type: number
            exclusiveMinimum: 0
            default: 1.0
          axis:
            description: Rotation axis.
            $ref: "#/$defs/vector3"
            default: [1.0, 2.0, 3.0]
          angle:
            description: Rotation angle (rad).
            type: number
            default: 1.0
          shift:
            description: Translation after the rotation.
            $ref: "#/$defs/vector3"
            default: [0.3, -0.2, 0.5]
      cylinder:
        description: A flat strip and the same strip folded onto a polygonal cylinder (exactly isometric).
        type: object
        additionalProperties: false
        default: {}
        properties:
          levels:
            description: Grid columns of the strips (rows = half as many; 2 n² faces).
            type: array
            items: {type: integer, minimum: 4, maximum: 512}
            minItems: 1
            uniqueItems: true
            default: [16, 32, 64]
          n_scalars:
            description: N_f of the reduced D̃_U (those up to 0.4 x the vertices; full resolution is always added).
            type: array
            items: {type: integer, minimum: 2}
            minItems: 1
            uniqueItems: true
            default: [25, 50, 100, 200]
          n_vector:
            description: N_D of the transport basis.
            type: integer
            minimum: 4
            default: 60
          t:
            description: Flow time of the transport (U of unit amplitude).
            type: number
            exclusiveMinimum: 0
            default: 0.5
          radius:
            description: Radius of the cylinder.
            type: number
            exclusiveMinimum: 0
            default: 0.5
          arc_degrees:
            description: Angle the strip is rolled through.
            type: number
            exclusiveMinimum: 0
            maximum: 359
            default: 270
  scans:
    description: >-
      Your own meshes through the paper's figures (docs/scans.rst): name -> mesh path, or
      name -> {file: path, and any key of scan_defaults}. Checked further (each file loaded
      and validated, unknown keys named) by covder.tools.workflow.check_scans.
    type: object
    default: {}
    propertyNames:
      pattern: "^[A-Za-z0-9][A-Za-z0-9_-]*$"
    additionalProperties:
      type: [string, object]
  scan_defaults:
    description: Settings of every scan of `scans` (an entry's own keys win).
    type: object
    additionalProperties: false
    default: {}
    properties:
      repair:
        description: Repair the mesh first (covder check --repair); false refuses such a mesh.
        type: boolean
        default: false
      components:
        description: Keep every connected component (more than one is refused) or the largest.
        enum: [all, largest]
        default: all
      n_fields:
        description: N_D of the scan's vector basis.
        type: integer
        minimum: 4
        default: 100
      n_scalar:
        description: N_f of the scan's scalar basis.
        type: integer
        minimum: 4
        default: 200
      fluid_n_fields:
        description: N_D of the scan's fluid model (Figures 15-16).
        type: integer
        minimum: 4
        default: 300
      fluid_n_scalar:
        description: N_f of the scan's fluid model.
        type: integer
        minimum: 4
        default: 600
      energy:
        description: Design energy form (auto - bochner on P1 bases of a closed genus-0 mesh).
        enum: [auto, pointwise, bochner]
        default: auto
      killing_count:
        description: Most Killing fields of Figure 5.
        type: integer
        minimum: 1
        default: 4
      smoothest_count:
        description: Smoothest fields of Figure 11.
        type: integer
        minimum: 1
        default: 2
      symmetry_weights:
        description: Figure 10's symmetry weights (1 / length^2).
        type: array
        items: {type: number, minimum: 0}
        minItems: 1
        default: [0, 1, 10, 100]
      symmetry_smoothness:
        description: Figure 10's Dirichlet tie-breaker.
        type: number
        minimum: 0
        default: 0.01
      transport_n_ds:
        description: Smaller N_D rows of the Figure 7 table.
        type: array
        items: {type: integer, minimum: 1}
        default: [50]
      vortex_separation:
        description: Vortex separation as a fraction of sqrt(area).
        $ref: "#/$defs/positive"
        default: 0.2
      vortex_travel:
        description: Simulated time in separations travelled by the planar pair (t = 2π k d²).
        $ref: "#/$defs/positive"
        default: 4.0
      vortex_smoothing:
        description: Heat-kernel smoothing of the vortex cores in units of d².
        type: number
        minimum: 0
        default: 0.07
      vortex_frames:
        description: Frames saved per vortex run.
        type: integer
        minimum: 2
        default: 31
      vortex_center:
        description: The vortices' center (default - the flattest spot over two separations).
        oneOf: [{type: "null"}, {$ref: "#/$defs/vector3"}]
        default: null
      vortex_direction:
        description: e1 of the vortices' frame (default - the mesh's long axis).
        oneOf: [{type: "null"}, {$ref: "#/$defs/vector3"}]
        default: null
