/* fw_params.h — the parameters of the FERIC forwarder model (docs/models.md, Forwarder).
 *
 * One plain struct holds every number the model uses: the thesis's geometry,
 * mass properties ("Set A", docs/models.md F2), tire compliance, cylinder geometry,
 * hydraulics, controller settings and the scenario (variant, modes, initial
 * and desired configuration). Values marked [P] in fw_params.c are proposed
 * defaults that the thesis does not give (docs/models.md F10); all stay configurable.
 *
 * Ownership: a plain value; fill it with fs_fw_params_default(), change fields
 * (directly or by name with fs_fw_params_set()), then fs_fw_params_finalize()
 * once. After that it is read-only and may be shared between threads.
 * Units: SI throughout (m, rad, kg, N, Pa, m³/s) unless a field says
 * otherwise; the valve coefficients keep the thesis's (L/min)/√bar.
 */
#ifndef FS_FW_PARAMS_H
#define FS_FW_PARAMS_H

#include <stddef.h>

#include "fw_mech.h"
#include "fw_terrain.h"

/* Model variants of thesis Sec. 2.2, 3, 6.1, docs/models.md F1: arm links 3 or 5, fixed or
 * compliant base. */
typedef enum {
    FS_FW_3DOF = 3, /* swing, boom, stick; fixed (tiltable) base; lumped tip load */
    FS_FW_5DOF = 5, /* + free gimbal pin and head */
    FS_FW_6DOF = 6, /* 3-dof arm on tires: z, roll, pitch */
    FS_FW_8DOF = 8  /* 5-dof arm on tires: the thesis's complete model */
} fs_fw_variant;

/* Compliant-base kinematics (thesis Sec. 3.3, Eq. 3.53–3.72, App. B, docs/models.md F3). */
typedef enum {
    FS_FW_BASE_FAITHFUL = 0, /* thesis App. B: small-angle base, world-frame rows */
    FS_FW_BASE_EXACT = 1     /* exact Euler-angle base: symmetric M, energy-consistent */
} fs_fw_base_mode;

/* How the base meets the ground (6/8-dof). */
typedef enum {
    FS_FW_CONTACT_LUMPED = 0, /* thesis Eq. 3.67–3.71: two-way spring-damper on z, roll, pitch */
    FS_FW_CONTACT_WHEELS = 1  /* four unilateral wheel contacts on the terrain (fw_contact.h) */
} fs_fw_contact_mode;

/* How a step integrates the rigid body (docs/models.md F8). */
typedef enum {
    FS_FW_INTEGRATOR_FULL = 0,    /* M(q) and its factor at every stage's pose (the reference) */
    FS_FW_INTEGRATOR_HELD = 1,    /* M(q) and its factor once per step at the predicted mid-step
                                     pose, the rest (bias, contacts, actuators) at every stage:
                                     second order, within the budget of docs/models.md F8 */
    FS_FW_INTEGRATOR_MIDSTEP = 2, /* M, its factor and the bias V + G once per step at the
                                     predicted mid-step state, the stiff terms (contacts,
                                     controller) at every stage; hydraulic mode: M as HELD,
                                     the bias at the first three RK4 stages and extrapolated
                                     to the fourth: second order, within the budget of
                                     docs/models.md F8 */
    FS_FW_INTEGRATOR_LINEAR = 3   /* MIDSTEP, and the contact points'
                                     kinematics and the ground under them linearised about
                                     the mid-step pose, the contact force laws at every stage
                                     (fw_contact_lin.h): within the budget of docs/models.md F8 */
} fs_fw_integrator;

/* How the powered joints are driven. */
typedef enum {
    FS_FW_CTRL_SETPOINT = 0,  /* thesis Sec. 6.3, Eq. 6.17–6.25, docs/models.md F6: PD + gravity
                                 feed-forward to a set-point */
    FS_FW_CTRL_JOYSTICK = 1,  /* docs/models.md F9: rate axes move the set-point of thesis Sec. 6.3,
                                 Eq. 6.17–6.25, docs/models.md F6 controller */
    FS_FW_CTRL_HYDRAULIC = 2, /* axes drive valve spools; cylinders build pressure */
    FS_FW_CTRL_TORQUE = 3     /* joint torques straight from the command (external controllers) */
} fs_fw_control;

typedef struct fs_fw_params {
    /* --- scenario ------------------------------------------------------ */
    fs_fw_variant variant;
    fs_fw_base_mode base_mode;
    fs_fw_control control;
    fs_fw_integrator integrator;
    int limits;       /* 1: start inside the joint/cylinder limits, clamp set-points
                         to them and (hydraulic mode) stop pistons at their ends;
                         0: the thesis's unlimited runs (docs/models.md F11) */
    double tilt_roll; /* fixed-base tilt, wR0 = Ry(pitch) Rx(roll) [rad] */
    double tilt_pitch;
    double tip_load;    /* 3/6-dof: point mass at the stick tip (Sec 5.2.2) [kg] */
    double tree_mass;   /* initial tree held at frame 6 (5/8-dof) or added to the
                           tip load (3/6-dof) [kg] */
    double q0[5];       /* initial arm angles q1..q5 [rad] */
    int q0_pin_hanging; /* 1: start the pin and head hanging (Eq. 6.24/6.25) */
    double qd[3];       /* set-point of swing, boom, stick [rad] (Table 6.2) */

    /* --- geometry, Tables 2.1/3.1 ---------------------------------------- */
    double d1, l1, l2, l3, l4, l5;
    double p01[3]; /* swing frame origin in the base-COM frame (compliant base) [m] */
    double g;

    /* --- mass properties, docs/models.md F2 Set A; index 0..4 = swing..head ------ */
    double m[5];
    double com[5][3];
    double inertia[5][6]; /* Ixx, Iyy, Izz, Ixy, Iyz, Ixz about the COM (Table 4.1) */
    double m0;            /* base mass [kg] */
    double i0[3];         /* base principal inertia about x, y, z [kg m²] */
    double bj[5];         /* viscous joint friction [N m s/rad] (Table 6.2) */

    /* --- tires, Tables 4.3/4.4 ------------------------------------------ */
    double k_z, k_roll, k_pitch; /* [N/m], [N m/rad] */
    double b_z, b_roll, b_pitch; /* [N s/m], [N m s/rad] */

    /* --- bogies, Sec. 2.2.1 (fw_bogie.h kinematics; fw_contact.h dynamics) - */
    double bogie_b;       /* connecting link AB [m] */
    double bogie_link;    /* side link l [m] */
    double bogie_radius;  /* bogie radius r [m] */
    int bogies;           /* 1: the wheels on counter-rotating bogies; 0: fixed to the
                             platform (contact = wheels only) */
    double bogie_phi_max; /* bogie stop: largest |φ| relative to the platform [rad] */

    /* --- ground and contacts (fw_terrain.h, fw_contact.h) ---------------- */
    int contact;           /* fs_fw_contact_mode (6/8-dof) */
    int tool_contact;      /* 1: head pivot and grapple meet the ground (every variant) */
    double wheel_depth;    /* base COM height above the wheels' ground points,
                              undeflected tires [m] */
    fs_fw_terrain terrain; /* level, plane or height field; the placement */
    double tool_k, tool_b; /* tool contact stiffness [N/m], damping [N s/m] */
    double tool_mu;        /* tool–ground friction coefficient */
    double tool_v_slip;    /* friction regularisation speed [m/s] */
    double stability_warn; /* force-angle margin below which a warning is counted [rad] */
    double overturn_angle; /* roll or pitch beyond which the model no longer holds [rad] */
    int stability_every;   /* far from the margin, refresh the measure every N steps */

    /* --- cylinders and swing limits, Table 5.1 / Sec 5.1 ----------------- */
    double l1s, l2s, psi_s; /* stick cylinder triangle */
    double l1b, l2b, psi_b; /* boom cylinder triangle */
    double delta;           /* boom-cylinder base angle δ [rad] */
    double xs_min, xs_max;  /* stick cylinder pin-to-pin [m] */
    double xb_min, xb_max;  /* boom cylinder pin-to-pin [m] */
    double q1_min, q1_max;  /* swing [rad] */

    /* --- hydraulics, thesis Sec. 5.2.1–5.3.1, Table 5.1, docs/models.md F2/thesis
     * Sec. 5.2.1–5.3.1, Eq. 5.49–5.88, docs/models.md F4 -----------------------------------------
     */
    double motor_disp;                   /* swing motor displacement D [m³/rev] */
    double gear_ratio;                   /* n */
    double c_valve;                      /* valve coefficient at full opening [(L/min)/√bar] */
    double k_check;                      /* check-valve coefficient [(L/min)/√bar] */
    int check_valves;                    /* 1: check valves on both actuator ports */
    double p_supply;                     /* P_op, constant supply pressure [Pa] */
    double line_derate;                  /* fraction of the valve Δp lost in lines (0 or 0.1) */
    double area_b;                       /* boom cylinder "average area" [m²] (inverse dynamics) */
    double area_s;                       /* stick cylinder average area [m²] */
    double bore_b, rod_b, bore_s, rod_s; /* hydraulic mode: both chamber areas [m] */
    double bulk_modulus;                 /* effective oil bulk modulus β [Pa] */
    double v_line;                       /* dead volume per actuator port (hoses, valve) [m³] */
    double leak;                         /* cross-port leakage coefficient [m³/(s Pa)] */
    double p_tank;                       /* return-line pressure [Pa] */
    double relief_gain;                  /* relief-valve flow per Pa above p_supply [m³/(s Pa)] */
    double pump_flow_max;              /* pump flow limit shared by the valves [m³/s]; 0 = none */
    double spool_tau;                  /* spool time constant [s] */
    double hyd_substep;                /* largest internal step of the hydraulic mode [s] */
    double stop_k, stop_c;             /* end stops at the piston [N/m], [N s/m] */
    double stop_k_swing, stop_c_swing; /* swing end stops [N m/rad], [N m s/rad] */

    /* --- controller, thesis Sec. 6.3, Eq. 6.17–6.25, docs/models.md F6 and docs/models.md F9
     * --------------------------------------- */
    double zeta[3], nu[3]; /* damping ratio, bandwidth [Hz] */
    double rate_max[3];    /* joystick: joint rate at full deflection [rad/s] */
    double tip_speed_max;  /* joystick, Cartesian: tip speed at full deflection [m/s] */

    /* --- derived by fs_fw_params_finalize() ------------------------------- */
    int n_arm;               /* 3 or 5 */
    int compliant;           /* 1 for 6/8-dof */
    int nb;                  /* base coordinates: 0 or 3 */
    int n;                   /* generalized coordinates nb + n_arm */
    double q_lo[3], q_hi[3]; /* joint ranges of swing, boom, stick from the limits [rad] */
    double cyl_cs[2][2];     /* cos, sin of the cylinder-triangle offsets δ + ψb (boom)
                                and π + ψs (stick): α = q + offset (fw_kinematics.h) */
    double wheel_k, wheel_b; /* per wheel: k_z / 4, b_z / 4 */
    double wheel_xy[4][2];   /* wheel points in the base frame, fw_contact.h order [m] */
    double hyd_area[3][2];   /* chamber areas A, B of swing, boom, stick (fs_fw_hyd_derive) */
    double hyd_edge_k;       /* one metering edge with its check valve [m³/s/√Pa] (same) */
    double bogie_warp_max;   /* |w| at the bogie stop, fs_fw_bogie_warp_max (fw_contact.h) [m] */
    double ground_depth;     /* ground below the model frame's origin at the placement [m] */
    /* The mechanism carrying mech_load = fs_fw_carried_load(tree_mass) [kg], built once here
     * instead of every step (fs_fw_mech_for; a step with another tree builds its own). */
    fs_fw_mech mech;
    double mech_load;
    int finalized;
} fs_fw_params;

void fs_fw_params_default(fs_fw_params *p);

/* Set one parameter by name: a number, or text for the enumerations
 * ("variant": 3dof|5dof|6dof|8dof, "base_mode": faithful|exact,
 * "control": setpoint|joystick|hydraulic|torque, "contact": lumped|wheels,
 * "ground": level|plane|grid), or "terrain_grid" with CSV heights
 * (fw_terrain.h). Array entries are named
 * name[i], e.g. "q0[1]", "m[2]"; two-dimensional arrays are flattened row by
 * row ("com[4]" is the boom COM y). Angles are in rad, like every field.
 * Returns 0, or -1 with a one-line reason in err. */
int fs_fw_params_set(fs_fw_params *p, const char *key, double number, const char *text, char *err,
                     size_t errlen);

/* Check ranges, derive n_arm/nb/n and (when asked) the hanging pin angle.
 * Returns 0, or -1 with a one-line reason. */
int fs_fw_params_finalize(fs_fw_params *p, char *err, size_t errlen);

/* Number of named parameters and the i-th name (for --help and JSON dumps). */
int fs_fw_params_count(void);
const char *fs_fw_params_name(int i);
/* Value of a named numeric parameter (enumerations as their number). Returns 0 or -1. */
int fs_fw_params_get(const fs_fw_params *p, const char *key, double *out);

#endif
