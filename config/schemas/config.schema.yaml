$schema: "https://json-schema.org/draft/2020-12/schema"
title: covder workflow configuration
description: >
  Configuration of the workflow that rebuilds Figures 3 and 4 of Azencot et al. 2015
  (Section 3.5). Validated in workflow/rules/common.smk; a missing key takes its default.
type: object
additionalProperties: false

$defs:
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
  sphere_levels:
    description: >
      Icosphere subdivision levels of the Figure 3 series (level L has 20 * 4**L faces).
      At least two, for a slope; the largest is drawn.
    $ref: "#/$defs/levels"
    default: [2, 3, 4, 5, 6]

  ellipsoid_levels:
    description: Subdivision levels of the Figure 4 ellipsoid series (at least two).
    $ref: "#/$defs/levels"
    default: [3, 4, 5, 6]

  ellipsoid_axes:
    description: Semi-axes (x, y, z) of the Figure 4 ellipsoid, all positive.
    type: array
    items:
      type: number
      exclusiveMinimum: 0
    minItems: 3
    maxItems: 3
    default: [1.0, 0.85, 0.7]

  scalar_basis_size:
    description: >
      N_f of the scalar eigenbasis computed once per mesh (capped at the face count
      minus 2); at least the largest N_f any experiment uses.
    type: integer
    minimum: 10
    default: 200

  fig03_n_scalars:
    description: Reduced N_f settings compared in Figure 3 (full resolution is always added).
    type: array
    items: {$ref: "#/$defs/n_scalar"}
    minItems: 1
    uniqueItems: true
    default: [25, 50, 100, 200]

  fig04_n_scalar:
    description: >
      N_f of the reduced covariant derivative in Figure 4; at least 10, because f and g
      are scalar eigenfunctions 8 and 10.
    type: integer
    minimum: 10
    default: 100

  fig04_vector_basis_size:
    description: >
      N_D, the number of eigen 1-form fields per ellipsoid; U, V, W are forms 4, 3, 1,
      so at least 4.
    type: integer
    minimum: 4
    maximum: 200
    default: 8

  n_scalar_default:
    description: N_f of "ours" in the Figure 3 panels (the library's DEFAULT_N_SCALAR).
    $ref: "#/$defs/n_scalar"
    default: 100
