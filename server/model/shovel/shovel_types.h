/* shovel_types.h — the plain structs of the P&H 2300XPA shovel model:
 * parameters, instance state, operator command and published observation.
 *
 * Sections "S<n>" below are those of docs/models.md (Shovel).
 * Units: SI throughout (m, rad, kg, N, N·m, V, A, s). Motor quantities are on
 * the motor shaft (rad/s, N·m); joint quantities on the joints
 * q = (θ1 swing [rad], θ3 saddle/hoist [rad], d4 crowd [m]).
 * Index convention for the three drives: 0 = swing, 1 = hoist, 2 = crowd.
 *
 * Ownership: params are built once (shovel_params.c) and then read-only and
 * shareable between threads; a state belongs to one instance and is touched
 * only by the thread stepping it; everything is memcpy-copyable.
 */
#ifndef FS_SHOVEL_TYPES_H
#define FS_SHOVEL_TYPES_H

#include <stdint.h>

#include "core/chain.h"
#include "shovel_faults.h"

enum { FS_SH_SWING = 0, FS_SH_HOIST = 1, FS_SH_CROWD = 2 };

/* Motor parameter sets (thesis Table 7.1, docs/models.md S3, thesis Table 7.1, docs/models.md S5,
 * docs/models.md S5). */
typedef enum {
    FS_SH_MOTORS_CONSISTENT = 0, /* set C [P]: kt = k2, Ra from the P&H operating point */
    FS_SH_MOTORS_ANALYTICAL = 1, /* Table 7.1 analytical (P&H data) */
    FS_SH_MOTORS_EMPIRICAL = 2,  /* Table 7.1 empirical (MLE coefficients) */
} fs_sh_motor_set;

/* Every thesis-literal / recommended choice: 0 = recommended (default). */
typedef enum {
    FS_SH_ROPE = 0,
    FS_SH_GEAR_ONLY = 1
} fs_sh_transmission; /* thesis Ch. 4, docs/models.md S4 / docs/models.md S4 */
typedef enum { FS_SH_IMPLICIT = 0, FS_SH_EXPLICIT = 1 } fs_sh_coupling; /* docs/models.md S4 */
typedef enum {
    FS_SH_CM_FIXED = 0,
    FS_SH_CM_MOVING = 1
} fs_sh_handle_cm; /* thesis Ch. 4, docs/models.md S4 */
typedef enum {
    FS_SH_IMPACT_OPPOSE = 0,
    FS_SH_IMPACT_ADD = 1,
    FS_SH_IMPACT_HERTZ = 2,
    FS_SH_IMPACT_OFF = 3
} fs_sh_impact; /* thesis Sec. 6.2, Eq. 6.9–6.17, docs/models.md S6 */
typedef enum {
    FS_SH_EASY = 0,
    FS_SH_HARD = 1
} fs_sh_digging; /* thesis Ch. 9, docs/models.md S9(d) */
/* RK4 of the 12 states with the rigid-body coupling evaluated once per step
 * at the predicted mid-step pose (held, default, fast) or at every stage. */
typedef enum { FS_SH_INTEGRATOR_HELD = 0, FS_SH_INTEGRATOR_FULL = 1 } fs_sh_integrator;
/* The rigid body's M and h: written out for the shovel's chain (closed, default, fast) or by the
 * core's generic Newton–Euler on chain_fold (chain, the reference). */
typedef enum { FS_SH_BODY_CLOSED = 0, FS_SH_BODY_CHAIN = 1 } fs_sh_body;

/* The closed-form body's constants, derived from chain_fold at finalize (shovel_arm.h). A planar
 * body whose CM is at (ρ, z) = O + X x3(β) + (Y0 + Yq d4) y3(β), β = theta + θ3, with
 * x3 = (cos β, sin β) and y3 = (−sin β, cos β) in the boom plane, and moves as a point fixed in
 * its link: ∂/∂d4 = Y1 y3. Yq = Y1 except for the thesis's moving handle CM, rigid at each instant
 * (Yq = −½, Y1 = −1; docs/models.md S4). Ia, Ib: moments about the in-plane axes along x3 and y3,
 * In about the normal. Body 0 is the saddle, 1 the handle + dipper. */
typedef struct fs_sh_arm_body {
    double m, X, Y0, Yq, Y1; /* kg, m, m, 1, 1 */
    double Ia, Ib, In;       /* kg·m² */
} fs_sh_arm_body;
typedef struct fs_sh_arm {
    int valid;              /* 0: chain_fold lacks the structure; the chain is used */
    double A0;              /* swing inertia of house + boom about the swing axis [kg·m²] */
    double O[2];            /* θ3 pivot (ρ, z) in the boom plane [m] */
    double theta;           /* θ3 offset of the saddle frame [rad] */
    double X_tip, Y0_tip;   /* origin of the bucket frame {5}: X, Y0 (Y1 = −1) [m] */
    fs_sh_arm_body body[2]; /* saddle, handle + dipper */
} fs_sh_arm;

/* One DC shunt drive (thesis Figs. 5.1–5.2, Eq. 5.1–5.12, docs/models.md S5): physical constants,
 * limits, derived linear coefficients and speed-controller gains. */
typedef struct fs_sh_motor {
    double Ra, La;  /* armature resistance [Ω], inductance [H] */
    double kt, k2;  /* torque constant [N·m/A], back-emf constant [V·s/rad] */
    double J;       /* motor + gear inertia seen by the shaft [kg·m²] (Im) */
    double Ia;      /* armature-only inertia [kg·m²] (thesis Td gain option) */
    double b;       /* viscous friction [N·m·s/rad] */
    double v_max;   /* armature voltage limit [V] */
    double i_max;   /* armature current limit [A] */
    double w_rated; /* rated speed [rad/s] (joystick full scale) */
    double r;       /* gear ratio joint/motor (swing, hoist drum, crowd pinion) */
    /* derived by finalize (thesis Figs. 5.1–5.2, Eq. 5.1–5.12, docs/models.md S5): ω̇ = −a22 ω + a23
     * i − d·T, i̇ = −a32 ω − a33 i + b3 v */
    double a22, a23, a32, a33, b3, d;
    double k_w, k_i, k_I; /* state feedback on speed, current; integral gain (thesis Sec. 9.2,
                             docs/models.md S7) */
    double c_w,
        c_d; /* feed-forward (thesis Sec. 9.2, docs/models.md S7): v* = c_w ω* + c_d T_load */
} fs_sh_motor;

/* Bucket–muck-pile interaction parameters (thesis Sec. 6.3, Eq. 6.34, docs/models.md S3, thesis Ch.
 * 6, Eq. 6.1–6.46, docs/models.md S6). */
typedef struct fs_sh_soil {
    double Mp, Mb, Hf, phi, mu, gamma, kp, kr; /* kg, kg, m, rad, 1, N/m³, 1, 1 */
    double n_teeth, wT, wL, D;                 /* 1, m, m, m */
    double FI, FII;                            /* constant impact forces [N] */
    double beta, Hb;                           /* pile repose angle [rad], bench height [m] */
    double v_smooth;                           /* tanh friction smoothing speed [m/s] */
    double hard_factor;                        /* hard digging: resistance multiplier [P] */
    double rate_easy, rate_hard;               /* Hertz impact Poisson rates [1/s] */
    double E_star, R_frag, M_frag;             /* Hertz: Pa, m, kg */
    double floor_k, floor_c;                   /* pit-floor contact [N/m, N·s/m] [P]; 0: off */
    double dump_time;                          /* dipper-trip emptying time [s] [P] */
    double noise_easy, noise_hard;             /* relative soil-resistance noise [P] */
    double noise_tau, noise_tau_hard;          /* soil-noise correlation times [s] [P] */
    double tan_beta, tan_beta_beta;            /* derived: tan β and the β it was taken of */
} fs_sh_soil;

typedef struct fs_shovel_params {
    /* geometry thesis Sec. 5.3, docs/models.md S2, work site thesis Eq. 2.7–2.29, docs/models.md S2
     */
    double L1, L2, L3, L4, boom_len, x0, y0, z0;
    /* masses, CMs, inertias thesis Sec. 5.3; Sec. 5.4, Eq. 4.3–4.4, docs/models.md S3 (link 4 =
     * handle + dipper) */
    double m1, m2, m3, m4, m5;
    double I1[3], I2[3], I3[3], I4[3]; /* principal moments at the CM [kg·m²] */
    double boom_cm;                    /* along x2 [m] */
    double c4_fixed;                   /* handle+dipper CM behind frame {5} [m] */
    double g;                          /* [m/s²] */
    /* transmission docs/models.md S4 */
    double R_h, R_c; /* hoist drum, crowd pinion radius [m] */
    /* joint limits [P] docs/models.md S2 */
    double th3_min, th3_max, d4_min, d4_max, k_stop_th3, k_stop_d4, c_stop_th3, c_stop_d4;
    /* options */
    fs_sh_motor_set motor_set;
    fs_sh_transmission transmission;
    fs_sh_coupling coupling;
    fs_sh_handle_cm handle_cm;
    fs_sh_impact impact;
    fs_sh_integrator integrator;
    fs_sh_body body;
    /* 1: the step runs its unspecialised reference code (RK4 through the generic fs_rk4_step
     * over fs_sh_rhs, ...) instead of the paths written out for the default configuration:
     * the same bits, slower; kept so tests can prove the fast paths equal to it. */
    int reference_step;
    /* 1 (default): the step's mid-step and end poses take cos/sin of θ3 by the angle sum from its
     * start pose's (libm's) instead of calling libm again; within an ulp, tested against 0 and
     * the reference (docs/models.md S9). */
    int anchored_trig;
    int thesis_inertia;      /* 1: I4 with the thesis's subtracted parallel axis */
    int thesis_boom_cm;      /* 1: boom CM at L2/2 */
    int thesis_dig_angle;    /* 1: φ = 20° constant; 0: φ = θ3 + 45° */
    int thesis_friction;     /* 1: resistance always along −x5; 0: opposes velocity */
    int payload_as_force;    /* 1: payload only as the force fp (thesis); 0: point mass at {5} */
    int thesis_td_gain;      /* 1: plant and controller use d = 1/Ia (empirical set) */
    int thesis_gains;        /* 1: printed thesis gains (sets A/E); 0: pole placement */
    int variant_thesis;      /* set by "variant": later motor_set choices follow it */
    double accel_filter_tau; /* explicit coupling: q̈ low-pass [s] */
    /* controller design (thesis Sec. 9.2, docs/models.md S7): desired s³ + p2 s² + p1 s + p0 */
    double pole_p2, pole_p1, pole_p0;
    double deadband, ref_rate; /* joystick dead band [1], full-scale rate [1/s] */
    double filter_hz;          /* reported v, ia Butterworth cut-off [Hz] */
    /* structural modes and measurement noise thesis Ch. 8, docs/models.md S8 [P] */
    int structural;               /* 0/1 */
    double mode_hz, mode_zeta;    /* lightly damped mode on the dig load (33 Hz) */
    int noise;                    /* 0/1 measurement noise */
    double noise_v, noise_i;      /* white std on reported v [V], ia [A] */
    double spike_rate, spike_amp; /* contactor spikes [1/s], amplitude [× noise std] */
    uint32_t seed;
    fs_sh_soil soil;
    fs_sh_motor motor[3];
    /* derived by finalize */
    fs_chain chain;                  /* R θ1, fixed 45°, R θ3, fixed, P d4 (Table 2.1) */
    fs_chain chain_fold;             /* the same mechanism, fixed links folded: R, R, P */
    fs_sh_arm arm;                   /* chain_fold's M and h in closed form (shovel_arm.h) */
    double sheave[2];                /* boom-point sheave (ρ, z) in the boom plane [m] */
    double gx[3];                    /* actuator-coordinate rate per motor rad */
    double mode_phi[4], mode_gam[2]; /* 33 Hz mode discrete transition (per dt_design) */
    double bw_b[3], bw_a[2];         /* reported-signal biquad (at dt 1 ms) */
    double soil_decay[2];            /* exp(−dt_design / τ) for easy, hard */
    double dt_design;                /* step the discrete filters were built for [s] */
    int finalized;
} fs_shovel_params;

/* Dig phase as seen by the engagement logic (docs/models.md S6). */
enum { FS_SH_PHASE_EMPTY = 0, FS_SH_PHASE_DIG = 1, FS_SH_PHASE_LOADED = 2, FS_SH_PHASE_DUMP = 3 };
/* Autopilot cycle phases (docs/models.md S10). */
enum {
    FS_SH_AP_SWING_EMPTY = 0,
    FS_SH_AP_APPROACH = 1,
    FS_SH_AP_DIG = 2,
    FS_SH_AP_EXIT = 3,
    FS_SH_AP_SWING_LOADED = 4,
    FS_SH_AP_DUMP = 5
};

/* Command modes. */
enum {
    FS_SH_CMD_JOYSTICK = 0,
    FS_SH_CMD_SPEED = 1,
    FS_SH_CMD_VOLTAGE = 2,
    FS_SH_CMD_AUTOPILOT = 3
};

typedef struct fs_shovel_command {
    double axis[3];   /* joystick swing, hoist, crowd in [-1, 1] */
    double direct[3]; /* mode SPEED: motor speed refs [rad/s]; mode VOLTAGE: armature V */
    uint32_t mode;    /* FS_SH_CMD_* */
    uint32_t trip;    /* dipper-trip counter: each new value dumps once */
    uint32_t digging; /* FS_SH_EASY / FS_SH_HARD */
    uint32_t pad;
} fs_shovel_command;

/* Diggability accumulator for one signal (thesis Sec. 9.9, Eq. 9.75–9.76, docs/models.md S9). */
typedef struct fs_sh_dig_acc {
    double sum_abs_diff, sum_abs, last;
    uint32_t n, pad;
} fs_sh_dig_acc;

typedef struct fs_shovel_state {
    /* integrated continuous states (the RK4 vector is y[0..11]) */
    double q[3];  /* joint coordinates */
    double wm[3]; /* motor speeds [rad/s] */
    double ia[3]; /* armature currents [A] */
    double z[3];  /* controller integrators ∫(ω* − ω) dt [rad] */
    /* drive */
    double wref[3];            /* rate-limited speed references [rad/s] */
    double v[3];               /* applied armature voltages [V] */
    double tload[3];           /* motor-side load torque Gᵀh [N·m] */
    double tau[3];             /* joint generalized load (τ1, τ3, f4) [N·m, N·m, N] */
    double qdd[3];             /* joint accelerations (low-passed for explicit coupling) */
    double qd[3];              /* joint velocities */
    double bw[6][2];           /* biquad states of reported v (0..2) and ia (3..5) */
    double v_rep[3], i_rep[3]; /* reported (filtered, noisy) voltage and current */
    /* dig */
    double F5[2];              /* force on the bucket (Fx5, Fz5) in {5} applied this step [N] */
    double F5_raw[2];          /* before the structural mode [N] */
    double forces[8];          /* f1 f2 f3 f4 T L fpx fpz [N] */
    double dig_start[3];       /* bucket position in {6} at the start of engagement [m] */
    double s_offset;           /* dig distance accumulated in earlier engagements [m] */
    double lambda;             /* fill fraction [0, 1] */
    double payload;            /* payload mass [kg] */
    double soil_noise;         /* coloured soil-resistance noise [1] */
    double impact_t;           /* remaining Hertz pulse time [s] */
    double impact_T, impact_F; /* pulse duration [s], peak [N] */
    double mode_x[2][2];       /* 33 Hz mode states on Fx5, Fz5 */
    double n_v[3], n_i[3];     /* this step's measurement noise on v, ia [V, A] */
    uint32_t phase, in_pile, digging, last_trip;
    /* diggability (thesis Sec. 9.9, Eq. 9.75–9.76, docs/models.md S9): current dig's accumulators
     * and last finished values */
    fs_sh_dig_acc acc[4]; /* hoist V, hoist I, crowd V, crowd I */
    double hdi, cdi, hvdi, hcdi, cvdi, ccdi;
    double sample_t; /* time since the last 100 Hz diggability sample [s] */
    uint32_t n_digs, mode_used;
    /* autopilot */
    double ap_t;       /* time in the current autopilot phase [s] */
    double ap_from[3]; /* bucket {6} position (line moves) or joints at the phase start */
    double ap_s;       /* progress along the current move [m or rad] */
    double ap_stall;   /* time the hoist has been stalled in this dig [s] */
    double ap_stop;    /* time since the dig began to slow down [s] */
    double ap_v;       /* speed along the current line move [m/s] */
    double ap_v0[3];   /* joint rates when a swing move began (blended out) */
    uint32_t ap_phase, ap_cycles;
    /* bookkeeping */
    uint64_t rng;
    uint64_t steps;
    double t;
    fs_sh_faults faults; /* injected faults (shovel_faults.h); none after a reset */
} fs_shovel_state;

/* The published record (field table in shovel.c). */
typedef struct fs_shovel_obs {
    double t;
    double q[3], qd[3];         /* θ1 θ3 d4 and rates */
    double motor_angle[3];      /* θm (swing from θ1; hoist from rope length or θ3; crowd) */
    double wm[3], ia[3], v[3];  /* raw motor speed, current, voltage */
    double ia_rep[3], v_rep[3]; /* reported (5 Hz Butterworth + optional noise) */
    double torque[3];           /* motor torque kt·ia [N·m] */
    double tload[3];            /* motor-side load torque [N·m] */
    double tau[3];              /* joint loads τ1, τ3, f4 */
    double wref[3];             /* speed references [rad/s] */
    double rope_length;         /* sheave to bucket [m] */
    double bucket0[3];          /* frame {5} origin in {0} [m] */
    double bucket6[3];          /* frame {5} origin in {6} [m] */
    double bucket_v6[3];        /* its velocity in {6} [m/s] */
    double cut_angle;           /* elevation of x5 (cutting direction) [rad] */
    double saddle0[3];          /* shipper shaft (frame {3} origin) in {0} [m] */
    double handle_axis0[3];     /* frame {4} origin (handle axis at the saddle) in {0} [m] */
    double sheave0[3];          /* boom-point sheave in {0} [m] */
    double boom_foot0[3];       /* boom foot (frame {2} origin) in {0} [m] */
    double F5[2];               /* Fx5, Fz5 on the bucket [N] */
    double dig_forces[8];       /* f1 f2 f3 f4 T L fpx fpz [N] */
    double payload, lambda;     /* kg, 1 */
    double phase, in_pile, digging, ap_phase;
    double hdi, cdi, hvdi, hcdi, cvdi, ccdi;
    double n_digs;
    /* static geometry for a drawing */
    double pile_origin0[3]; /* {6} origin (pile toe) in {0} [m] */
    double pile_beta, pile_height;
    double L1, L2, L3, boom_len, d4_max;
    double payload_max;
} fs_shovel_obs;

#endif
