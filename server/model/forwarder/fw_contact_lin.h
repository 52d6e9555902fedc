/* fw_contact_lin.h — the wheel contacts linearised about one pose: the
 * `linear` integrator's per-stage wheel forces (docs/models.md F8).
 *
 * fw_contact.c evaluates the wheels from the frames of a configuration:
 * every RK4/RKN stage a kinematics pass, the base frame, the four wheel
 * points, the ground under them. Over one step (1 ms) a wheel point moves by
 * h·v, well under a millimetre, along a path whose curvature changes its
 * position by ~(h ω)² r, 1e-8 m at the base's rates. So the points'
 * kinematics are linearised once per step about the predicted mid-step pose
 * q0 (only the base coordinates z, roll, pitch move them):
 *   P(q) ≈ P(q0) + J_p (q − q0),   V = J_v q̇,
 * with J_p the derivative of the point's position and J_v its velocity
 * Jacobian (the same in exact mode; the faithful mode's small-angle roll
 * axis, App. B, differs), and the ground as its tangent plane at P(q0)
 * (height and gradient held). What stays per stage is the stiff part: the
 * deflections and their rates from the linear kinematics, the bogies' warp
 * solved exactly (fs_fw_bogie_warp_root) with its stop and its rate, the
 * spring-damper with its unilateral clamp. The forces' lever arms (the
 * base rows J_vᵀ of a vertical force) and the tangent-plane slopes c_i are
 * held at q0 — smooth terms held at the mid-step, which the stages'
 * symmetric weights keep second order, like M (F8); the warp's shift of a
 * point along the base z axis, and the rate that shift adds as the base
 * turns, are taken per stage.
 *
 * The tool contacts are not linearised: their regularised friction is a
 * damper of μ F_n / v_slip (1e6 N s/m and more) on the point's velocity, and
 * a velocity from a Jacobian held over the step is O(h |q̇|²) off — against
 * the full integrator that cost 7e-5 rad on the pendulum joints over the
 * 60 s spool session (F8). They keep their per-stage kinematics.
 *
 * Ownership: a plain value on the stepping thread's stack; threading: pure
 * functions. Units SI, world = machine frame (fw_terrain.h).
 */
#ifndef FS_FW_CONTACT_LIN_H
#define FS_FW_CONTACT_LIN_H

#include "fw_contact.h"

typedef struct fs_fw_contact_lin {
    double q0[3]; /* the base pose linearised about: z, roll, pitch */
    int wheels;   /* 1: wheel contacts (compliant base, contact = wheels) */
    int bogies;   /* 1: the bogies' warp is solved */
    double wmax;  /* |w| at the bogie stop [m] */
    /* Wheel i, warp-free: δ_i = pen[i] + dpen[i]·Δq_base, δ̇_i = vpen[i]·q̇_base. */
    double pen[FS_FW_NWHEELS], dpen[FS_FW_NWHEELS][3], vpen[FS_FW_NWHEELS][3];
    double c[FS_FW_NWHEELS];        /* ∂δ_i/∂w / s_i (fw_contact.h, Bogies) */
    double wrate[FS_FW_NWHEELS][2]; /* the warped point's extra δ̇ per −s_i w, per q̇x, q̇y */
    double row[FS_FW_NWHEELS][3];   /* base-row forces of a unit vertical force at the point */
    double wrow[3];                 /* their change per −s_i w (the point moved along ĉ) */
} fs_fw_contact_lin;

/* Linearise the wheel contacts about pose q0 (n entries; the base's are
 * used) with frames f at q0, filled at least to FS_FW_FRAMES_BASE
 * (velocities not needed). Without wheel contacts l holds nothing to add. */
void fs_fw_contact_linearise(const fs_fw_params *p, const fs_fw_mech *m, const fs_fw_frames *f,
                             const double *q0, fs_fw_contact_lin *l);

/* Add the wheels' generalized forces at (q, q̇) by the linearisation l to
 * the base rows of T. out (may be NULL) gets the wheel loads, deflections,
 * warp and stop (its other fields untouched). */
void fs_fw_contact_lin_forces(const fs_fw_params *p, const fs_fw_contact_lin *l, const double *q,
                              const double *qd, double *T, fs_fw_contact *out);

#endif
