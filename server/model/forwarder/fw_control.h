/* fw_control.h — the thesis's set-point controller (thesis Sec. 6.3, Eq. 6.17–6.25, docs/models.md
 * F6) and the operator's joystick set-point (docs/models.md F9).
 *
 *   τ_a = τ_ff + K_p (q_d − q) + K_v (q̇_d − q̇)          (Eq. 6.23)
 *   k_p = (2πν)² m_ii,  k_v = 4πζν m_ii                   (Eq. 6.21–6.22)
 *   τ_ff = G_a(q_nominal)
 *
 * evaluated on the nominal model: the arm on a fixed base (the fixed tilt of
 * a 3/5-dof model; level for a compliant base, whose z/roll/pitch are nominal
 * zero), the set-point for swing, boom and stick, and the pendulums hanging
 * (Eq. 6.24; on a pitched fixed base q4 = −(π/2 + q2 + q3 − pitch)).
 * Pure functions; SI units.
 */
#ifndef FS_FW_CONTROL_H
#define FS_FW_CONTROL_H

#include "fw_params.h"

typedef struct fs_fw_gains {
    double kp[3], kv[3], tff[3]; /* swing, boom, stick [N m/rad, N m s/rad, N m] */
    double mii[3];               /* the nominal mass-matrix diagonal they came from */
} fs_fw_gains;

/* Gains and feed-forward for set-point qs (3) with `load` on the arm (same
 * meaning as fs_fw_mech_build). */
void fs_fw_control_gains(const fs_fw_params *p, double load, const double qs[3], fs_fw_gains *g);

/* PD + feed-forward torques for the powered joints at arm state (q, q̇). */
void fs_fw_control_torque(const fs_fw_gains *g, const double qs[3], const double qs_rate[3],
                          const double q[3], const double qd[3], double tau[3]);

/* Joystick: advance the set-point qs by one step dt from axes in [-1, 1].
 * Joint mode: q̇_s = axis · rate_max. Cartesian mode: the axes are the tip
 * velocity (x forward, y left, z up) at tip_speed_max, resolved through the
 * Jacobian (Eq. 2.77); near a singularity (|det J| < 1e-3 m²) the set-point
 * holds. Joint rates are scaled together so none exceeds rate_max. With
 * p->limits the set-point is clamped to the joint and cylinder limits and a
 * clamped joint's rate is zeroed. Writes the set-point rate used (for the
 * K_v term) and returns a bit mask of the joints held at a limit. */
unsigned fs_fw_joystick_advance(const fs_fw_params *p, const double axes[3], int cartesian,
                                double dt, double qs[3], double qs_rate[3]);

/* Clamp a set-point into the limits (no-op without p->limits). Returns the
 * mask of clamped joints. */
unsigned fs_fw_clamp_setpoint(const fs_fw_params *p, double qs[3]);

#endif
