/* shovel_arm.h — the shovel's rigid body in closed form: M(q) and h(q, q̇) of the
 * swing-hoist-crowd chain (R θ1, R θ3, P d4) written out for its structure instead
 * of the core's generic Newton–Euler loops (docs/models.md S4, "closed-form body").
 *
 * The structure it uses: the boom plane contains the swing axis, the saddle and
 * the handle move in that plane (CMs in it, one principal axis normal to it), so
 * the kinetic energy is ½ A(θ3, d4) θ̇1² + ½ q̇pᵀ B(d4) q̇p with q̇p = (θ̇3, ḋ4):
 * M is block diagonal (the swing row does not couple to the planar pair) and the
 * Coriolis terms follow from A and B by Lagrange's equations. The same bodies,
 * loads and payload point mass as fs_sh_dynamics on params->chain_fold, which
 * stays the reference (test_shovel_dynamics compares both over random states).
 *
 * Ownership: fs_sh_arm is a plain value inside fs_shovel_params, filled by
 * fs_sh_arm_build at finalize. Threading: pure functions. Units: SI.
 */
#ifndef FS_SHOVEL_ARM_H
#define FS_SHOVEL_ARM_H

#include "shovel_types.h"

/* Build p->arm from p->chain_fold (after fs_sh_build_chain). Returns 0, or -1
 * if the chain lacks the planar structure above (then p->arm.valid = 0 and
 * fs_sh_dynamics uses the generic chain). */
int fs_sh_arm_build(fs_shovel_params *p);

/* fs_sh_dynamics by the closed form (same arguments, same meaning). */
void fs_sh_arm_dynamics(const fs_shovel_params *p, const double q[3], const double qd[3],
                        const double F5[2], double payload, double h[3], double M[9]);
/* The same with cb, sb = cos, sin of β = arm.theta + θ3 given. */
void fs_sh_arm_dynamics_trig(const fs_shovel_params *p, double cb, double sb, const double q[3],
                             const double qd[3], const double F5[2], double payload, double h[3],
                             double M[9]);

#endif
