/* fw_contact.h — the forwarder's contacts with the ground.
 *
 * Wheels (6/8-dof, contact = wheels): four unilateral spring-dampers, one per
 * wheel (the bogie pair of a side lumped into its tire, as the thesis's
 * Sec 4.3 does), at body points r_i = (±l_pitch/2, ±l_roll/2, −wheel_depth)
 * of the base frame. Per-wheel stiffness and damping are the single-tire
 * values k = k_z/4, b = b_z/4 (Table 4.3/4.4) and the spacings come from the
 * lumped rates, l = 2√(k_rot/k_z), so that on level ground the linearised
 * contact gives back the thesis's K and B exactly (Eq. 4.4–4.9, 4.16–4.19):
 *   ∂F/∂z = −4k = −k_z,  ∂M_roll/∂qx = −k l_roll² = −k_roll,  likewise pitch,
 * plus the one term the lumped model leaves out: the static wheel loads
 * acting below the centre of mass, −W·wheel_depth on roll and pitch
 * (W = the supported weight). The deflection is taken vertically,
 * δ = ground(x, y) − z_point; the force F = max(0, kδ + bδ̇) acts vertically
 * at the wheel's ground point: it is the normal reaction together with the
 * friction that the base's fixed x, y and yaw (the thesis drops those rows,
 * Sec 3.3) imply. A wheel with δ ≤ 0 carries nothing: it has lifted off.
 *
 * Bogies (bogies = 1, Sec. 2.2.1): each side's two wheels sit on a bogie
 * pivoted on the platform, and the two bogies are linked so that they
 * counter-rotate (at a fixed piston, the left turning by φ turns the right
 * by −φ). The four wheels then move, relative to the platform, by the warp
 * w = (b_l/2) sin φ along the base z axis, b_l/2 = l_pitch/2 the pivot to
 * wheel distance: FL and RR down by w, RL and FR up by w (s = +1, −1, +1, −1
 * in the order below). The linkage and bogies are massless and frictionless
 * (quasi-static): w is where the pivot moments balance, Σ s_i c_i F_i = 0
 * with c_i = ∂δ_i/∂w / s_i (= 1 on level ground) — on level ground the loads
 * of the two diagonals are equal, F_FL + F_RR = F_RL + F_FR, whatever the
 * ground's unevenness under them. With the springs alone that is the
 * minimum over w of the springs' energy, found exactly (the balance is
 * piecewise linear in w); the dampers' share is balanced the same way,
 * giving ẇ. Beyond the bogie stop |φ| ≤ bogie_phi_max the linkage is rigid
 * and passes the unbalanced moment to the platform. The bogie's small
 * horizontal shift (b_l/2)(1 − cos φ) is neglected (< 1 % of b_l/2 for
 * |φ| < 0.14 rad). A planar deflection pattern (z, roll, pitch on level
 * ground) has no warp, so the level-ground linearisation above is the same
 * with bogies or without (bogies = 0: the wheels fixed to the platform).
 *
 * Tool (every variant): penalty contacts of the head pivot (frame 5) and the
 * grapple point (frame 6; the stick tip on a 3-link arm) with the ground:
 * normal force max(0, k_g δ + b_g δ̇) along the ground normal, with δ the
 * penetration along it, and regularised Coulomb friction μ F_n v_t/√(v_t² + v_s²).
 *
 * Ownership: plain values; threading: pure functions. Units SI, world =
 * machine frame (fw_terrain.h).
 */
#ifndef FS_FW_CONTACT_H
#define FS_FW_CONTACT_H

#include "fw_dynamics.h"
#include "fw_params.h"

#define FS_FW_NWHEELS 4 /* front left, rear left, rear right, front right (CCW from above) */
#define FS_FW_NTOOL   2 /* head pivot, grapple point */

/* Frames of the mechanism at one configuration, world frame: index 0 the
 * base (frame 0), 1..n_arm the links, n_arm+1 the end point (its R = the last
 * link's). o: origins, w: angular velocities, v: origin velocities (the
 * base's always; the others only when asked for). */
typedef struct fs_fw_frames {
    double R[FS_FW_NMAX][9], o[FS_FW_NMAX][3], w[FS_FW_NMAX][3], v[FS_FW_NMAX][3];
    double base_axis_x[3]; /* direction of the roll coordinate's rotation */
} fs_fw_frames;

/* How much of the frames to fill: the base only, every pose, or every pose
 * and velocity. */
enum { FS_FW_FRAMES_BASE = 0, FS_FW_FRAMES_POSES = 1, FS_FW_FRAMES_VELOCITIES = 2 };

/* The frames from the arm joints' cos/sin (c, s: n_arm entries) and the
 * base rotation rw0 (as in fs_fw_kin), to `level` (above). qd may be NULL
 * (velocities zero). The base's pose and velocity are always filled. */
void fs_fw_frames_at(const fs_fw_mech *m, const double *c, const double *s, const double rw0[9],
                     const double *q, const double *qd, int level, fs_fw_frames *f);

/* Contact forces at one state, and what they add to the generalized
 * forces. Filled by fs_fw_contact_forces. */
typedef struct fs_fw_contact {
    double wheel_load[FS_FW_NWHEELS];     /* vertical wheel forces [N], 0 when lifted */
    double wheel_point[FS_FW_NWHEELS][3]; /* wheel ground points, world [m] */
    double wheel_pen[FS_FW_NWHEELS];      /* vertical deflection [m], < 0 when lifted */
    double tool_force[3];                 /* sum of the tool contacts' forces, world [N] */
    double tool_pen[FS_FW_NTOOL];         /* tool penetrations along the normal [m] */
    double tool_point[FS_FW_NTOOL][3];
    double tool_f[FS_FW_NTOOL][3]; /* each tool contact's force, world [N] */
    double bogie_warp;             /* w [m]: FL, RR down, RL, FR up (0 without bogies) */
    int bogie_stop;                /* 1: the bogies are at their stop (rigid) */
} fs_fw_contact;

/* Ground height under machine-frame (x, y) in the model's own frame (the
 * frame positions are given in) and its gradient. */
void fs_fw_ground_at(const fs_fw_params *p, double x, double y, double *h, double *hx, double *hy);

/* Add the contact generalized forces at frames f (of q, with q̇ = qd) to T
 * (n rows): wheels on the base rows (contact = wheels, compliant base), and
 * with tools = 1 (frames filled to poses) the tool contacts on every row
 * they reach. qd may be NULL; out may be NULL. */
void fs_fw_contact_forces(const fs_fw_params *p, const fs_fw_mech *m, const fs_fw_frames *f,
                          const double *qd, int tools, double *T, fs_fw_contact *out);

/* The tool contacts alone (fs_fw_contact_forces with tools = 1 without the
 * wheels): f filled to poses, qd not NULL; out (may be NULL) must have been
 * zeroed by the caller, its tool entries are added to. */
void fs_fw_tool_forces(const fs_fw_params *p, const fs_fw_mech *m, const fs_fw_frames *f,
                       const double *qd, double *T, fs_fw_contact *out);

/* The frames at q with libm trigonometry (tools, equilibrium, observe). */
void fs_fw_frames_libm(const fs_fw_mech *m, const double *q, const double *qd, int level,
                       fs_fw_frames *f);

/* Every ground generalized force at (q, q̇) into T (n rows, overwritten):
 * the lumped tires (contact = lumped) or the wheels, and the tool contacts.
 * qd may be NULL (at rest). out may be NULL. */
void fs_fw_ground_generalized(const fs_fw_params *p, const fs_fw_mech *m, const double *q,
                              const double *qd, double *T, fs_fw_contact *out);

/* The same with the tool contacts left out when tools = 0. */
void fs_fw_ground_generalized_tools(const fs_fw_params *p, const fs_fw_mech *m, const double *q,
                                    const double *qd, int tools, double *T, fs_fw_contact *out);

/* The warp at the bogie stop, (l_pitch/2) sin(bogie_phi_max) [m] (kept in
 * p->bogie_warp_max by fs_fw_params_finalize, not recomputed per stage). */
double fs_fw_bogie_warp_max(const fs_fw_params *p);

/* The bogies' warp pattern: wheel i moves by −s_i w along the base z axis,
 * s = +1 (FL, RR), −1 (RL, FR). */
static inline double fs_fw_wheel_warp_sign(int i)
{
    return (i & 1) ? -1.0 : 1.0;
}

/* fmax(x, lo) for a number lo, NaN x included (both give lo), without
 * libm's out-of-line call. */
static inline double fs_fw_at_least(double x, double lo)
{
    return x > lo ? x : lo;
}

/* The warp w held at the bogies' stops ±wmax [m]; *at_stop: 1 if it was. */
static inline double fs_fw_bogie_warp_stop(double w, double wmax, int *at_stop)
{
    *at_stop = w > wmax || w < -wmax;
    return *at_stop ? (w > 0.0 ? wmax : -wmax) : w;
}

/* A wheel's tire force [N] along the base z axis at deflection pen [m] and
 * its rate [m/s]: the spring-damper k δ + b δ̇ while in contact (δ > 0),
 * never pulling (Bogies, above). */
static inline double fs_fw_wheel_force(const fs_fw_params *p, double pen, double rate)
{
    if (!(pen > 0.0))
        return 0.0;
    const double F = p->wheel_k * pen + p->wheel_b * rate;
    return F > 0.0 ? F : 0.0;
}

/* The warp w where the bogies' pivot moments balance (above, Bogies), for
 * the deflections pen0 at w = 0 and c_i = ∂δ_i/∂w / s_i, exactly (the
 * balance is piecewise linear in w); before the stop is applied. */
double fs_fw_bogie_warp_root(const double pen0[FS_FW_NWHEELS], const double c[FS_FW_NWHEELS]);

/* The wheels' body points (±l_pitch/2, ±l_roll/2, −wheel_depth) at frames f,
 * before any warp, world [m]. */
void fs_fw_wheel_points(const fs_fw_params *p, const fs_fw_frames *f, double P[FS_FW_NWHEELS][3]);

/* Potential energy stored in the contact springs at f [J]. */
double fs_fw_contact_energy(const fs_fw_params *p, const fs_fw_mech *m, const fs_fw_frames *f);

#endif
