/* shovel_trans.h — motor-to-joint transmission (thesis Ch. 4, docs/models.md S4, docs/models.md
 * S4).
 *
 * Recommended: the hoist drum reels a rope over the boom-point sheave to the
 * bucket (rope length ℓ, ℓ̇ = −R_h r2 ω_h), the crowd pinion drives the handle
 * (ḋ4 = R_c r3 ω_c), the swing gear turns the house (θ̇1 = r1 ω_s).
 * Thesis-literal: q̇ = diag(r1, r2, r3) ω_m (implicitly a 1 m crowd pinion).
 * Both give q̇ = G(q) ω_m and q̈ = G ω̇_m + Ġ ω_m; the motor-side load is Gᵀ τ.
 * Pure functions; lengths m, angles rad.
 */
#ifndef FS_SHOVEL_TRANS_H
#define FS_SHOVEL_TRANS_H

#include "shovel_types.h"

/* Rope span from the sheave to the bucket point, and its partial
 * derivatives in θ3 and d4 (any pointer may be NULL). */
double fs_sh_rope_length(const fs_shovel_params *p, double th3, double d4, double *l_t,
                         double *l_d);

/* G (row-major 3x3), q̇ = G ω_m, and Ġ ω_m, at q for motor speeds wm. */
void fs_sh_trans_map(const fs_shovel_params *p, const double q[3], const double wm[3], double G[9],
                     double qd[3], double gdw[3]);

/* The same with psi_cs = (cos ψ, sin ψ) of the rope angle ψ = θ3 − π/4 given (NULL: libm's). */
void fs_sh_trans_map_trig(const fs_shovel_params *p, const double q[3], const double *psi_cs,
                          const double wm[3], double G[9], double qd[3], double gdw[3]);

/* q̇ = G ω_m alone: fs_sh_trans_map_trig's qd (the same bits) without G and Ġω. */
void fs_sh_joint_rates(const fs_shovel_params *p, const double q[3], const double *psi_cs,
                       const double wm[3], double qd[3]);

/* Motor shaft angles (θ_s, θ_h, θ_c) [rad] for the pose q; the hoist angle is
 * −ℓ/(R_h r2) (rope mode) — absolute up to a constant drum offset. */
void fs_sh_motor_angles(const fs_shovel_params *p, const double q[3], double th_m[3]);

#endif
