/* profile.h — inverse-dynamics profiles of a crane trajectory (thesis Sec. 5.2–5.3, docs/models.md
 * F5, thesis Sec 5.2–5.3, Fig. 6.1 pipeline): trajectory → joint motion → Newton–Euler torques of
 * the 3-dof arm with the head and tree lumped at the stick tip (Sec 5.2.2) on a fixed, optionally
 * tilted base → piston forces, actuator pressures (Δp = f/A), flows (Q = A ẋ, swing D n q̇1/2π),
 * valve pressure drops and margins (valves.h), joint powers and the tip speed.
 *
 * The three cases of the thesis: no load & no tilt; 1500 kg & no tilt;
 * 1500 kg & the base rolled +20° about x0 (docs/models.md F3: wR0 = Rx(+20°)).
 *
 * Actuator arrays are indexed 0 = swing, 1 = boom, 2 = stick.
 * Ownership: plain values. Threading: pure functions. Units: SI
 * (Pa, m³/s, W); convert with FS_BAR / FS_LPM from valves.h for display.
 */
#ifndef FS_FORWARDER_PROFILE_H
#define FS_FORWARDER_PROFILE_H

#include "cylinders.h"
#include "fw_dynamics.h"
#include "fw_params.h"
#include "trajectory.h"
#include "valves.h"

/* Sec 5.2.3: head 955 kg + large tree 545 kg. */
#define FS_PROFILE_LOAD_EXTREME 1500.0
#define FS_PROFILE_TILT_DEG     20.0

typedef enum {
    FS_PROFILE_NO_LOAD = 0, /* "no load & no tilt" */
    FS_PROFILE_LOADED = 1,  /* "loaded & no tilt" */
    FS_PROFILE_TILTED = 2   /* "loaded & tilted" */
} fs_profile_case;

/* Everything a profile needs, built once. */
typedef struct fs_profile_setup {
    fs_fw_params params; /* a 3-dof copy of the caller's parameters */
    fs_fw_mech mech;     /* fixed-base 3-link arm with the lumped load and tilt */
    fs_cylinder boom, stick;
    fs_swing_motor swing;
    fs_valve_spec valve;
    double load, roll, pitch; /* [kg], [rad], [rad] */
} fs_profile_setup;

/* The valve of a parameter set: c, k, check valves, P_op and the line-loss
 * derating (valves.h: the one home of the valve-drop formula, used by the
 * sizing and by the model's published valve_dp alike). */
fs_valve_spec fs_profile_valve_spec(const fs_fw_params *p);

/* Cylinders, swing motor and valve of a parameter set (areas, δ, P_op,
 * c, k, check valves and derating are read from p). */
void fs_profile_actuators(const fs_fw_params *p, fs_cylinder *boom, fs_cylinder *stick,
                          fs_swing_motor *swing, fs_valve_spec *valve);

/* Build the setup for an arbitrary load [kg] and base tilt [rad].
 * Returns 0, or -1 with a one-line reason (bad parameters). */
int fs_profile_setup_init(fs_profile_setup *s, const fs_fw_params *p, double load, double roll,
                          double pitch, char *err, size_t errlen);

/* The same for one of the thesis's three cases. */
int fs_profile_setup_case(fs_profile_setup *s, const fs_fw_params *p, fs_profile_case c, char *err,
                          size_t errlen);
const char *fs_profile_case_name(fs_profile_case c); /* "no-load", "loaded", "tilted" */
int fs_profile_case_parse(const char *name, fs_profile_case *c);

/* One sample of the profile. */
typedef struct fs_profile_row {
    double t;
    fs_arm_sample m;     /* q, q̇, q̈ and the boom/stick piston x, ẋ, ẍ */
    double tau[3];       /* joint torques [N m] */
    double motor_torque; /* swing motor shaft torque τ_sw/n [N m] */
    double force[2];     /* boom, stick piston force [N] (+ pushes the rod out) */
    double dp[3];        /* actuator pressure drop [Pa] */
    double flow[3];      /* actuator flow [m³/s] */
    double dp_valve[3];  /* valve pressure drop P_op − |Δp| (…) [Pa] */
    double margin[3];    /* valve capacity − |Q| [m³/s] */
    double power[3];     /* τ_i q̇_i [W] */
    double power_total;  /* Σ power (losses 0, Eq. 5.87) [W] */
    double tip_speed;    /* |J q̇| of the stick tip [m/s] */
} fs_profile_row;

/* Evaluate the profile at time t. Returns 0, or -1 if the trajectory leaves
 * the cylinder triangles. */
int fs_profile_eval(const fs_profile_setup *s, const fs_arm_traj *tr, double t,
                    fs_profile_row *row);

/* Extremes over a sampled profile. */
typedef struct fs_profile_summary {
    int n;
    double tau_min[3], tau_max[3];
    double t_tau_min[3], t_tau_max[3];
    double force_min[2], force_max[2];
    double t_force_max[2];
    double dp_abs_max[3];
    double flow_abs_max[3], flow_total_max; /* max_t Σ|Q_i| */
    double power_total_max;
    double tip_speed_max, t_tip_speed_max;
    double xd_abs_max[2], qd_abs_max[3];
    fs_profile_row first, last;
    fs_valve_verdict valve[3];
} fs_profile_summary;

/* Sample the trajectory at n ≥ 2 evenly spaced times over [0, tf] (the
 * reference uses 1201 for 12 s), write each row to rows (may be NULL) and the
 * extremes to sum (may be NULL). Returns 0 or -1 (see fs_profile_eval). */
int fs_profile_run(const fs_profile_setup *s, const fs_arm_traj *tr, int n, fs_profile_row *rows,
                   fs_profile_summary *sum);

/* Incremental form of fs_profile_run (for streaming to CSV). */
void fs_profile_summary_init(fs_profile_summary *sum);
void fs_profile_summary_add(fs_profile_summary *sum, const fs_profile_setup *s,
                            const fs_profile_row *row);

/* The test bed of Fig. 6.1 / case T18 (docs/models.md F7), R10: feed the trajectory's inverse-
 * dynamics torques open-loop into the forward dynamics (thesis RKN, step h,
 * torques re-evaluated at every RKN stage) from the trajectory's initial
 * state, and return the largest joint deviation max_t,i |q_i − q_des,i|
 * [rad] over [0, tf] in *max_err. Returns 0, or -1 if M is not positive
 * definite somewhere or the trajectory leaves the cylinder triangles. */
int fs_profile_replay(const fs_profile_setup *s, const fs_arm_traj *tr, double h, double *max_err);

#endif
