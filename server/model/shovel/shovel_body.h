/* shovel_body.h — rigid-body dynamics of the shovel front (thesis Ch. 4, Eq. 4.1–4.62,
 * docs/models.md S4) on the core's modified-DH Newton–Euler: the chain R θ1, fixed 45°, R θ3,
 * fixed, P d4 (thesis Ch. 4, docs/models.md S4), the bucket load as an external wrench ON the last
 * link (thesis Ch. 4, docs/models.md S4), and the payload optionally as a point mass at the origin
 * of {5}.
 *
 * Generalized forces τ = (τ1 [N·m], τ3 [N·m], f4 [N]) are what the actuators
 * must deliver: τ = M(q) q̈ + h(q, q̇), h including gravity and the bucket load.
 * Pure functions; the thesis-literal moving CM (c4 = d4/2) is evaluated on a
 * stack copy of the chain at each call (rigid at each instant, thesis Ch. 4, docs/models.md S4).
 */
#ifndef FS_SHOVEL_BODY_H
#define FS_SHOVEL_BODY_H

#include "shovel_types.h"

/* Build params->chain from the geometry, masses and options. Returns 0 or -1. */
int fs_sh_build_chain(fs_shovel_params *p);

/* h(q, q̇) = RNE(q, q̇, 0) with gravity, bucket force F5 = (Fx5, Fz5) ON the
 * bucket in {5} (NULL = none) and payload point mass; and M(q) (row-major 3x3,
 * may be NULL). */
void fs_sh_dynamics(const fs_shovel_params *p, const double q[3], const double qd[3],
                    const double F5[2], double payload, double h[3], double M[9]);

/* Full inverse dynamics τ = M q̈ + h. */
void fs_sh_inverse_dynamics(const fs_shovel_params *p, const double q[3], const double qd[3],
                            const double qdd[3], const double F5[2], double payload, double tau[3]);

/* Kinetic energy ½ q̇ᵀ M q̇ of the bodies and the payload [J]. */
double fs_sh_kinetic_energy(const fs_shovel_params *p, const double q[3], const double qd[3],
                            double payload);

/* Bucket-origin velocity-product acceleration J̇ q̇ in {0} (q̈ = 0). */
void fs_sh_bucket_accel_vp(const fs_shovel_params *p, const double q[3], const double qd[3],
                           double a[3]);

#endif
