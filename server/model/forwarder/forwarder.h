/* forwarder.h — the FERIC forwarder as an fs_model (see model/model.h).
 *
 * One descriptor, fs_forwarder_model, over these plain structs:
 *   params  fs_fw_params (fw_params.h): variant (3/5/6/8-dof), base mode,
 *           control mode, Set A numbers, scenario;
 *   state   fs_fw_state: generalized coordinates and rates, chamber
 *           pressures and spools (hydraulic mode), the moving set-point and
 *           the controller's cached gains; memcpy-able, < 4 KiB;
 *   command fs_fw_command: joystick axes, set-point, torques, tree mass,
 *           and a reset counter (discrete event, counted);
 *   obs     fs_fw_obs: everything docs/models.md F9 lists for a frame.
 *
 * Ownership and threading as in model.h: params are shared read-only, a
 * state belongs to the one thread that steps it; step()/observe() are pure
 * and never allocate. Units SI; angles in rad. Index order of every
 * 3-vector of actuators: swing, boom, stick.
 */
#ifndef FS_FORWARDER_H
#define FS_FORWARDER_H

#include <stdint.h>

#include "fw_contact.h"
#include "fw_control.h"
#include "fw_dynamics.h"
#include "fw_faults.h"
#include "fw_params.h"
#include "model.h"

extern const fs_model fs_forwarder_model;

typedef struct fs_fw_command {
    double axis[3];     /* joystick / spool, [-1, 1]: swing, boom, stick; or tip vx, vy, vz */
    double setpoint[3]; /* control = setpoint: target swing, boom, stick [rad] */
    double torque[3];   /* control = torque: joint torques [N m] */
    double tree_mass;   /* tree held at the head [kg], >= 0 */
    uint32_t cartesian; /* joystick mode: 1 = axes are tip velocity */
    uint32_t reset;     /* event counter: a change restarts from the initial state */
} fs_fw_command;

typedef struct fs_fw_state {
    double t; /* [s] */
    uint64_t steps;
    double q[FS_FW_NMAX]; /* [z, qx, qy,] q1..q_n_arm */
    double qd[FS_FW_NMAX];
    /* q̈ of the last step's last stage (0 after init): the midstep
     * integrator's prediction of the next step's mid-step state
     * (docs/models.md F8); the other integrators only keep it. */
    double qdd[FS_FW_NMAX];
    double pr[6];             /* chamber pressures A, B per actuator [Pa] */
    double spool[3];          /* spool positions [-1, 1] */
    double qs[3], qs_rate[3]; /* set-point and its rate (swing, boom, stick) */
    double qs_since;          /* set-point mode: sim time qs last changed [s] */
    fs_fw_gains gains;        /* for gains_q / gains_load */
    double gains_q[3], gains_load;
    int gains_valid;
    double tau[FS_FW_NMAX]; /* generalized forces applied in the last step */
    double tree_mass;       /* [kg] */
    uint32_t last_reset;
    uint32_t limit_flags; /* bit i: set-point of joint i held at a limit */
    int fault;            /* 1: a step failed (M not positive definite or non-finite
                             numbers) and was undone; frozen until a reset */
    /* Ground contact and tip-over (fw_contact.h, fw_stability.h), at the
     * end of the last step. */
    double wheel_load[FS_FW_NWHEELS]; /* [N] */
    double bogie_warp;                /* bogie warp w [m] (fw_contact.h) */
    int bogie_stop;                   /* 1: the bogies at their stop */
    double tool_force[3];             /* [N], world */
    double tool_pen;                  /* deepest tool penetration [m] (< 0: above ground) */
    double tool_speed;                /* fastest tool point [m/s] */
    double stability, stability_beta; /* force-angle θ_min [rad], β_min [N m] */
    double vc_prev[3], L_prev[3];     /* mass state of the previous step (inertial terms) */
    int mom_valid;                    /* vc_prev / L_prev hold */
    int stab_age;                     /* steps since the measure was last evaluated */
    double stab_dt;                   /* time since then [s] */
    int below_warn;                   /* stability under stability_warn now */
    uint32_t stability_warnings;      /* event counter: entries below the warning margin */
    uint32_t overturned;              /* 1: past the tip-over point; frozen until a reset */
    fs_fw_faults faults;              /* injected faults (fw_faults.h); none after a reset */
    /* The fast integrators' trig anchor (fs_fw_eval_hold): libm's cos and
     * sin at angles each within 1/16 rad of the joints, kept from step to
     * step so that a step calls libm only for a joint that moved away
     * (docs/models.md F8); `full` leaves it empty. */
    fs_fw_trig_anchor trig_anchor;
    /* The ground generalized forces (wheels or tires, tool contacts) at
     * (q, q̇) as the last step's end evaluated them, with the anchor's
     * trigonometry and a mechanism carrying ground_load: the held
     * integrators' next first stage, at that very state, takes them
     * instead of evaluating them again (fw_model.c, ground_forces).
     * ground_valid = 0: none (after an init, and with `full` or `linear`). */
    double ground_T[FS_FW_NMAX];
    double ground_load;
    int ground_valid;
} fs_fw_state;

#define FS_FW_NFRAMES 7 /* base, links 1..5 (unused repeat the last), end point */

typedef struct fs_fw_obs {
    double base[3], base_rate[3]; /* z [m], roll, pitch [rad] (0 on a fixed base) */
    double q[5], qd[5];           /* arm joints (q4, q5 = 0 for 3/6-dof) */
    double setpoint[3];
    double tau[5];                    /* applied joint torques (friction excluded) [N m] */
    double tire_force[3];             /* tire generalized forces [N, N m, N m] */
    double tip[3];                    /* stick tip, world frame [m] */
    double tip_speed;                 /* [m/s] */
    double grapple[3];                /* frame 6 (5-link) or tip (3-link) [m] */
    double piston[2], piston_rate[2]; /* boom, stick [m, m/s] */
    double actuator_force[3];         /* swing motor torque at the shaft [N m]; boom, stick [N] */
    double dp[3];                     /* actuator pressure difference f/A (Eq. 5.80–5.82) [Pa] */
    double p_a[3], p_b[3];            /* chamber pressures, hydraulic mode (else 0) [Pa] */
    double flow[3];                   /* actuator flow [m³/s] */
    double valve_dp[3];               /* valve pressure drop (Eq. 5.83–5.85) [Pa] */
    double power[3];                  /* τ q̇ [W] */
    double spool[3];
    double frames[3 * FS_FW_NFRAMES]; /* frame origins, world [m] */
    double energy;                    /* total mechanical energy [J] */
    double tree_mass;
    double wheel_load[FS_FW_NWHEELS]; /* FL, RL, RR, FR [N] (lumped: from the base rows) */
    double tool_force[3];             /* head + grapple ground contact force [N] */
    double stability, stability_beta; /* force-angle margin θ_min [rad], β_min [N m] */
    double com[3];                    /* centre of mass of machine plus load [m] */
    uint32_t variant, control, limit_flags, fault;
    uint32_t wheel_contact;      /* bit i: wheel i carries load */
    uint32_t stability_warnings; /* event counter (fw_stability.h) */
    uint32_t overturned;         /* 1: the machine tipped over; frozen until a reset */
} fs_fw_obs;

/* Convenience for tools and tests: the model's functions with their types. */
void fs_fw_state_init(const fs_fw_params *p, fs_fw_state *s);
void fs_fw_command_neutral(const fs_fw_params *p, fs_fw_command *c);
/* last may be NULL (no command applied yet). */
void fs_fw_hold(const fs_fw_params *p, const fs_fw_state *s, const fs_fw_command *last,
                fs_fw_command *c);
void fs_fw_step(const fs_fw_params *p, fs_fw_state *s, const fs_fw_command *c, double dt);
void fs_fw_observe(const fs_fw_params *p, const fs_fw_state *s, fs_fw_obs *o);

#endif
