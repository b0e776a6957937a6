# The paper's numbers (Azencot et al. 2015) that results/tables/paper_vs_ours.csv sets
# beside ours: one entry per claim key of covder.tools.paper_table (its row builders read
# "ours" from the workflow's tables, never from here).
#
#   figure:   the figure / section / lemma the claim comes from
#   paper:    the paper's own number (null where the paper only plots or states it
#             qualitatively); a stated order ("on the order of 1e-4") is written as that
#   analytic: the continuous (exact) value where one exists, else null (a row builder
#             may pass a computed one, e.g. the exact transport's variation)
#   claim:    one line: what the row measures; quoted words are the paper's
#
# Edit a value here, then `snakemake results/tables/paper_vs_ours.csv` (the rule lists
# this file as an input).
fig03_slope:
  figure: Fig. 3
  paper: null
  analytic: null
  claim: RMSE of ∇̃_U V on the sphere converges polynomially in h (log-log slope > 0)
fig04_slope:
  figure: Fig. 4
  paper: null
  analytic: null
  claim: RMSE of properties 4-7 on the ellipsoid converges polynomially in h (slope m > 0)
fig06_angle_error:
  figure: Fig. 6
  paper: null
  analytic: 0.0
  claim: parallel-transport angle error decreases with N_D (largest N_D)
fig06_norm_ratio:
  figure: Sec. 4.1
  paper: 1.0
  analytic: 1.0
  claim: Γ_{U,t} (exp of a skew operator) preserves ‖U‖
fig06_expm:
  figure: Sec. 4.1
  paper: null
  analytic: 0.0
  claim: expm and expm_multiply give the same transport (relative difference)
lemma4_skew:
  figure: Lemma 4
  paper: 0.0
  analytic: 0.0
  claim: ∇̃_U is antisymmetric for divergence-free U (skew defect)
bracket_uu:
  figure: Sec. 4 ([U, U] = 0)
  paper: 0.0
  analytic: 0.0
  claim: '[U, U] = 0 (largest residual over the fields)'
fig02_geodesic:
  figure: Fig. 2
  paper: null
  analytic: null
  claim: ‖∇̃_U U‖ is small on geodesic parallels (mean there; analytic = exact mean)
fig02_elsewhere:
  figure: Fig. 2
  paper: null
  analytic: null
  claim: ‖∇̃_U U‖ away from the geodesic parallels (mean; analytic = exact mean)
fig12_ours:
  figure: Fig. 12 / Sec. 5.2
  paper: 0.9515
  analytic: 1.0
  claim: smallest Dirichlet energy on the unit sphere (ours)
fig12_knoppel:
  figure: Fig. 12 / Sec. 5.2
  paper: 1.0017
  analytic: 1.0
  claim: smallest Dirichlet energy, Knöppel et al. 2013 (ours = potpourri3d peer)
steady_killing:
  figure: Sec. 5.3 (steady states)
  paper: 0.0001
  analytic: 0.0
  claim: steady-state residual ‖P_curl(∇̃_U U)‖/‖U‖ of a Killing field (order of)
fig13_energy:
  figure: Fig. 13
  paper: 0.98
  analytic: 1.0
  claim: periodic flow keeps ≥ 98 % of the kinetic energy (min ratio)
fig13_histogram:
  figure: Fig. 13
  paper: 0.0
  analytic: 0.0
  claim: vorticity histogram preserved (W1 distance / spread, first vs last frame)
fig05_killing:
  figure: Fig. 5 / Sec. 5.2
  paper: null
  analytic: null
  claim: 'as-Killing-as-possible field: Killing energy relative to a random field''s (0 for an
    exact Killing field)'
fig07_smooth:
  figure: Fig. 7
  paper: null
  analytic: null
  claim: 'transport along merging flow lines stays smooth: face variation of Γ̃_{U,t}(U) (analytic
    = exact transport''s, where known)'
fig07_merging:
  figure: Fig. 7
  paper: null
  analytic: null
  claim: 'flow lines of U merge: fraction of the traced half flow lines that end in a sink'
fig07_angle:
  figure: Fig. 7
  paper: null
  analytic: 0.0
  claim: 'transport on an irregular mesh: mean angle error vs the exact transport'
fig08_bracket:
  figure: Fig. 8 / Sec. 5.2
  paper: null
  analytic: 0.0
  claim: 'designed commuting field: ∫‖[U, V]‖² in the basis'
fig09_curvature:
  figure: Fig. 9
  paper: null
  analytic: null
  claim: 'as-gradient field on the Oloid flows along geodesics: windowed geodesic curvature of
    its flow lines (analytic = the exact rulings'' on this mesh)'
fig09_constant_norm:
  figure: Fig. 9 / Sec. 5.2
  paper: null
  analytic: null
  claim: 'with Pottmann et al.''s constant-norm condition the as-gradient field''s flow lines
    are nearly straight: windowed geodesic curvature (analytic = the exact rulings'' floor on
    this mesh)'
fig10_asymmetry:
  figure: Fig. 10
  paper: null
  analytic: 0.0
  claim: 'symmetric design: asymmetry of the field under the reflection'
fig11_energy:
  figure: Fig. 11 / Sec. 5.2
  paper: null
  analytic: null
  claim: 'smoothest field: Dirichlet energy (rank 0) and the represented fraction'
fig14_energy:
  figure: Figs. 14-16
  paper: null
  analytic: 1.0
  claim: vortex flows conserve kinetic energy (min ratio)
beyond_shape_rmse:
  figure: 'beyond the paper: shape operator'
  paper: null
  analytic: 0.0
  claim: 'principal curvatures from ∇N (P1 shape operator): relative RMSE on the finest mesh'
beyond_shape_slope:
  figure: 'beyond the paper: shape operator'
  paper: null
  analytic: null
  claim: 'principal curvatures from ∇N (P1 shape operator): convergence slope'
beyond_connection:
  figure: 'beyond the paper: connection Laplacian'
  paper: null
  analytic: 0.0
  claim: '∇*∇ on the unit sphere has eigenvalues ℓ(ℓ+1) − 1: largest relative error of the first
    30'
beyond_viscosity_rate:
  figure: 'beyond the paper: viscosity'
  paper: null
  analytic: null
  claim: viscous decay rate / ν of a single J∇Y_ℓ mode on the sphere
beyond_viscosity_energy:
  figure: 'beyond the paper: viscosity'
  paper: null
  analytic: 0.0
  claim: viscous energy follows the continuum solution (|ratio − analytic| at the end)
beyond_fullres_angle:
  figure: 'beyond the paper: full-resolution transport'
  paper: null
  analytic: 0.0
  claim: 'transport exp(t∇̃_U) at full resolution (hat basis, expm_multiply) vs the reduced basis:
    angle error of Γ_{U,2π}U'
beyond_fullres_norm:
  figure: 'beyond the paper: full-resolution transport'
  paper: null
  analytic: 1.0
  claim: full-resolution transport preserves ‖U‖ (‖Γ_{U,2π}U‖/‖U‖)
beyond_fullres_singular:
  figure: 'beyond the paper: full-resolution transport'
  paper: null
  analytic: 0.0
  claim: 'a field with many singularities (degree-16 gradient): relative error of its transport'
rough_transport:
  figure: 'beyond the paper: rough meshes'
  paper: null
  analytic: 0.0
  claim: 'transport Γ_{U,π/2}U on a badly shaped unit sphere: mean angle error (hodge = the paper''s
    bases)'
rough_connection:
  figure: 'beyond the paper: rough meshes'
  paper: null
  analytic: 0.0
  claim: 'connection Laplacian ℓ = 1, 2 on a badly shaped unit sphere: largest relative eigenvalue
    error'
rough_dirichlet:
  figure: 'beyond the paper: rough meshes'
  paper: null
  analytic: 1.0
  claim: smallest Dirichlet energy on a badly shaped unit sphere (smoothest_fields)
rough_steady:
  figure: 'beyond the paper: rough meshes'
  paper: null
  analytic: 0.0
  claim: steady-state residual of a Killing field on a badly shaped unit sphere
open_eigen:
  figure: 'beyond the paper: open surfaces'
  paper: null
  analytic: 0.0
  claim: 'Neumann eigenvalues on an open surface (hemisphere: ℓ(ℓ+1), ℓ <= 3; disk: Bessel zeros):
    largest relative error'
open_transport:
  figure: 'beyond the paper: open surfaces'
  paper: null
  analytic: 0.0
  claim: 'transport of the axial rotation on the hemisphere (sphere''s holonomy): mean angle error'
open_connection:
  figure: 'beyond the paper: open surfaces'
  paper: null
  analytic: 0.0
  claim: 'tangential connection Laplacian on the hemisphere (Bochner with the boundary term),
    first 15 eigenvalues: largest relative error'
open_steady:
  figure: 'beyond the paper: open surfaces'
  paper: null
  analytic: null
  claim: steady residual of the axial rotation with the wall (analytic = the closed sphere's)
open_fluid_energy:
  figure: 'beyond the paper: open surfaces'
  paper: null
  analytic: 0.0
  claim: 'wall-bounded Euler flow on an open surface: largest kinetic-energy drift (exponential-skew)'
fig14_rotation:
  figure: Fig. 14
  paper: null
  analytic: null
  claim: co-rotating vortex pair rotates about its center (rate; analytic = planar point-vortex
    rate Γ/(π d²))
fig16_triangle_shape:
  figure: Fig. 16 (video)
  paper: null
  analytic: 1.0
  claim: three co-rotating vortices turn as a single unit (smallest shortest/longest side of the
    tracked cores; 0 while two are merged)
fig16_triangle_enstrophy:
  figure: Fig. 16 (video)
  paper: null
  analytic: 1.0
  claim: 'three co-rotating vortices: enstrophy at the end / start (conserved by the Euler equations)'
fig16_triangle_merges:
  figure: Fig. 16 (video)
  paper: 1.0
  analytic: 0.0
  claim: two of the three vortices merge (merge events of the tracked vorticity maxima)
fig16_triangle_separations:
  figure: Fig. 16 (video)
  paper: 1.0
  analytic: 0.0
  claim: the merged vortices separate again (re-separation events)
# issue 24: the claims as the paper shows them, with the paper's words
fig07_smooth_ratio:
  figure: Fig. 7
  paper: null
  analytic: null
  claim: '"although the flow lines of U might split, our result, Γ̃_{U,2π}(U), preserves
    its smooth behavior": face variation of Γ̃_{U,2π}(U) over U''s (analytic = the flow-line
    transport''s ratio)'
fig07_norm_flown:
  figure: Fig. 6 / Sec. 4.3
  paper: null
  analytic: 0.0
  claim: '"the norm of the parallel-transported vector field can be flown separately using
    the flow of the operator for functions D̃_U, which leads to more accurate results":
    mean | |Γ̃U| − |flow-line transport| | / mean |U| with the norm flown'
fig16_collision_turn:
  figure: Fig. 16
  paper: 90.0
  analytic: 90.0
  claim: '"two pairs of counter-rotating vortices which collide, where the expected behavior
    is that they continue in a direction orthogonal to the original direction after
    collision": angle (degrees) between a pair''s direction of travel before and after the
    collision'
fig16_collision_time:
  figure: Fig. 16
  paper: null
  analytic: null
  claim: colliding pairs swap partners (0-3, 1-2) at this time
invariance_rigid_truncated:
  figure: Sec. 5.1 (limitations)
  paper: null
  analytic: 0.0
  claim: '"If we use a small number of basis functions ... we lose invariance to rigid
    transformations. However, the error introduced by the rigid transformation decreases
    polynomially in the number of basis functions": largest relative change of ∇̃_U V
    under a rotation and translation over the N_f'
invariance_rigid_full:
  figure: Sec. 5.1 (limitations)
  paper: 0.0
  analytic: 0.0
  claim: '"If, on the other hand, we use the full basis in Eq. (9), the operator will be
    invariant to rigid transformations": relative change of ∇̃_U V at full resolution'
invariance_isometric_full:
  figure: Sec. 5.1 (limitations)
  paper: null
  analytic: 0.0
  claim: '"For isometric deformations, the averaging operator A introduces some error even
    when using the full basis": relative change of ∇̃_U V at full resolution when a flat
    strip is rolled onto a cylinder (finest grid)'
invariance_isometric_truncated:
  figure: Sec. 5.1 (limitations)
  paper: null
  analytic: null
  claim: '"and for a truncated basis we again have an error which decreases polynomially":
    the strip''s change of ∇̃_U V against N_f, log-log slope (finest grid)'
fig16_triangle_end:
  figure: Fig. 16 (video)
  paper: null
  analytic: 1.0
  claim: '"while two of the vortices merge during the process, they separate again at the
    end of the flow, returning to a configuration similar to the original one": shortest
    over longest side of the tracked cores at the end'
