/* fw_kinematics.h — crane kinematics of thesis Sec. 2.2.3–2.2.7, docs/models.md F1 and the cylinder
 * geometry of thesis Fig. 5.11, Eq. 5.66–5.73; Eq. 5.51, 5.65, 5.82, docs/models.md F4.
 *
 * Arm angles q1 (swing), q2 (boom), q3 (stick) in rad; positions in the
 * swing-base frame of the 3-dof model (origin on the swing axis at the height
 * where the thesis's world frame sits, d1 below the swing frame).
 * All functions are pure; no allocation.
 */
#ifndef FS_FW_KINEMATICS_H
#define FS_FW_KINEMATICS_H

#include "fw_params.h"

/* Stick tip (origin of frame 4), Eq. 2.53–2.57. */
void fs_fw_tip_position(const fs_fw_params *p, const double q[3], double x[3]);

/* Tip Jacobian v = J q̇ (3x3 row-major), Eq. 2.77–2.81. */
void fs_fw_tip_jacobian(const fs_fw_params *p, const double q[3], double j[9]);

/* det J = -l2 l3 s3 (l1 + l2 c2 + l3 c23), Eq. 2.82. */
double fs_fw_tip_jacobian_det(const fs_fw_params *p, const double q[3]);

/* Distances from the two singularities (Eq. 2.83, 2.84): |sin q3| and the
 * tip's horizontal distance from the swing axis l1 + l2 c2 + l3 c23 [m]. */
void fs_fw_singularity_margins(const fs_fw_params *p, const double q[3], double *sin_q3,
                               double *axis_distance);

/* Thesis inverse kinematics (Eq. 2.58–2.68, stick root q3 < 0). Returns 0, or
 * -1 when the point is out of reach (q untouched). */
int fs_fw_inverse_kinematics(const fs_fw_params *p, const double x[3], double q[3]);

/* Grapple point, frame 6, of the 5-link arm, in the same frame as the tip. */
void fs_fw_grapple_position(const fs_fw_params *p, const double q[5], double x[3]);

/* ---- cylinders (Fig. 5.11, 5.12) ------------------------------------------
 * A cylinder is a triangle with sides l1, l2 about the joint and the
 * pin-to-pin length x opposite the angle α:  x² = l1² + l2² − 2 l1 l2 cos α.
 * Stick: α_s = q3 + π + ψs.  Boom: α_b = q2 + δ + ψb. */

typedef struct fs_fw_piston {
    double x;    /* pin-to-pin length [m] */
    double dxdq; /* ∂x/∂q: piston speed per joint rate, and torque per force [m/rad] */
} fs_fw_piston;

fs_fw_piston fs_fw_stick_piston(const fs_fw_params *p, double q3);
fs_fw_piston fs_fw_boom_piston(const fs_fw_params *p, double q2);

/* The same from cos, sin of the joint angle (the dynamics' own, reused in
 * the hydraulic step) and the offsets' cos, sin from fs_fw_params_finalize:
 * equal to the two above to round-off. */
fs_fw_piston fs_fw_stick_piston_cs(const fs_fw_params *p, double c3, double s3);
fs_fw_piston fs_fw_boom_piston_cs(const fs_fw_params *p, double c2, double s2);

/* Piston level -> joint level (Fig. 6.1): given x, ẋ, ẍ, the joint angle,
 * rate and acceleration. Returns 0, or -1 if x is outside the triangle. */
int fs_fw_stick_from_piston(const fs_fw_params *p, double x, double xd, double xdd, double out[3]);
int fs_fw_boom_from_piston(const fs_fw_params *p, double x, double xd, double xdd, double out[3]);

/* Joint ranges implied by the cylinder and swing limits [rad]. */
void fs_fw_joint_limits(const fs_fw_params *p, double lo[3], double hi[3]);

/* Swing motor: volume per swing radian, D n / 2π [m³/rad]; the torque at the
 * swing is this times the motor pressure difference (Eq. 5.65, 5.82). */
double fs_fw_swing_displacement(const fs_fw_params *p);

#endif
