/* cylinders.h — actuator geometry of the forwarder crane: the boom and stick
 * hydraulic cylinders (docs/models.md F4, thesis Eq. 5.66–5.79) and the swing
 * gear motor (docs/models.md F4, Eq. 5.51, 5.65, 5.82).
 *
 * A cylinder spans a triangle with two fixed sides l1, l2 about the joint
 * axis A; the included angle α between them is the joint angle plus a
 * constant offset, α = q + offset, and the piston (pin-to-pin) length is the
 * third side, x = √(l1² + l2² − 2 l1 l2 cos α). Every relation below follows
 * from that triangle:
 *   stick:  α_s = q3 + π + ψs          (offset = π + ψs,  Eq. 5.72 inverted)
 *   boom:   α_b = q2 + δ + ψb          (offset = δ + ψb,  Eq. 5.78)
 * x grows with α on (0, π), so the piston limits x_min/x_max map to the joint
 * limits q_min/q_max in the same order.
 *
 * Ownership: plain values; the caller owns them. Threading: every function is
 * pure and reentrant (no globals, no allocation). Units: SI throughout — m,
 * rad, m/s, N, N·m, m², m³/s, Pa. bar and L/min appear only in valves.h.
 */
#ifndef FS_FORWARDER_CYLINDERS_H
#define FS_FORWARDER_CYLINDERS_H

#include <math.h>

/* Table 5.1 / Sec 5.1 numbers (thesis unless marked DEFAULT). */
#define FS_STICK_L1S     1.934 /* [m] triangle side from the stick pivot */
#define FS_STICK_L2S     0.884 /* [m] the other side */
#define FS_STICK_PSI_DEG 2.5   /* [deg] ψs, rod attachment off the stick axis */
#define FS_STICK_X_MIN   1.49  /* [m] pin-to-pin, fully retracted */
#define FS_STICK_X_MAX   2.41  /* [m] fully extended */
#define FS_BOOM_L1B      0.563 /* [m] */
#define FS_BOOM_L2B      1.786 /* [m] */
#define FS_BOOM_PSI_DEG  0.31  /* [deg] ψb */
#define FS_BOOM_X_MIN    1.38  /* [m] */
#define FS_BOOM_X_MAX    2.21  /* [m] */
/* DEFAULT (not in the thesis): δ = ∠AEF of the boom cylinder; admissible
 * 37.2°–60.4° with Set A (thesis Fig. 5.12, Eq. 5.74–5.79, docs/models.md F4). */
#define FS_BOOM_DELTA_DEG_DEFAULT 50.0
/* DEFAULT average piston areas (A_cap + A_annulus)/2: boom 150/90 mm bore/rod,
 * stick 125/80 mm (thesis Sec. 5.2.1–5.3.1, Table 5.1, docs/models.md F2). */
#define FS_BOOM_AREA_DEFAULT  (0.5 * (M_PI * 0.150 * 0.150 / 2.0 - M_PI * 0.090 * 0.090 / 4.0))
#define FS_STICK_AREA_DEFAULT (0.5 * (M_PI * 0.125 * 0.125 / 2.0 - M_PI * 0.080 * 0.080 / 4.0))
/* Swing drive (Sec 5.2.1, 5.1.3). D's unit is garbled in the OCR; per rev is
 * the reading consistent with the valve rating (thesis Sec. 5.2.1–5.3.1, Table 5.1, docs/models.md
 * F2). */
#define FS_SWING_D_DEFAULT 1.8e-4  /* [m³/rev] motor displacement */
#define FS_SWING_N         221.778 /* gear ratio motor → swing */
#define FS_SWING_Q_MIN_DEG -131.21
#define FS_SWING_Q_MAX_DEG 94.54

typedef struct fs_cylinder {
    double l1, l2;       /* triangle sides about the joint axis [m] */
    double offset;       /* α = q + offset [rad] */
    double x_min, x_max; /* pin-to-pin length limits [m] */
    double area;         /* average piston area [m²] (flow = area·ẋ, Δp = f/area) */
} fs_cylinder;

typedef struct fs_swing_motor {
    double displacement; /* D [m³ per motor revolution] */
    double ratio;        /* n, motor turns per swing turn */
    double q_min, q_max; /* swing joint limits [rad] */
} fs_swing_motor;

/* The thesis cylinders with the documented defaults (docs/models.md F2). delta_rad is δ (boom
 * only). */
fs_cylinder fs_cylinder_stick_default(void);
fs_cylinder fs_cylinder_boom_default(double delta_rad);
fs_swing_motor fs_swing_motor_default(void);

/* Returns 0 if the geometry is usable (finite, positive sides and area,
 * 0 < x_min < x_max within the triangle's reach |l1−l2| < x < l1+l2), else -1. */
int fs_cylinder_check(const fs_cylinder *c);

/* Joint angle ↔ piston length. fs_cylinder_angle returns NaN when x lies
 * outside the triangle's reach (no real angle exists). */
double fs_cylinder_length(const fs_cylinder *c, double q);
double fs_cylinder_angle(const fs_cylinder *c, double x);

/* Joint limits implied by the piston limits [rad]. */
double fs_cylinder_q_min(const fs_cylinder *c);
double fs_cylinder_q_max(const fs_cylinder *c);

/* Moment arm ∂x/∂q = l1 l2 sin α / x [m/rad] (Eq. 5.73, 5.79). Positive on
 * the whole stroke; it vanishes only at α = 0 or π (never inside the limits). */
double fs_cylinder_arm(const fs_cylinder *c, double q);

/* Joint → piston: ẋ = (∂x/∂q) q̇ and ẍ = (∂x/∂q) q̈ + (∂²x/∂q²) q̇². */
double fs_cylinder_speed(const fs_cylinder *c, double q, double qd);
double fs_cylinder_accel(const fs_cylinder *c, double q, double qd, double qdd);

/* Piston → joint (docs/models.md F4, Fig. 6.1 block): from x, ẋ, ẍ give q, q̇, q̈.
 * Any output pointer may be NULL. Returns 0, or -1 if x is out of reach. */
int fs_cylinder_to_joint(const fs_cylinder *c, double x, double xd, double xdd, double *q,
                         double *qd, double *qdd);

/* Force ↔ torque through the moment arm: τ = f·∂x/∂q (virtual work,
 * Eq. 5.66, 5.74–5.77). A positive piston force pushes the rod out. */
double fs_cylinder_force(const fs_cylinder *c, double q, double tau);
double fs_cylinder_torque(const fs_cylinder *c, double q, double force);

/* Hydraulic side with the average area (Eq. 5.49–5.50, 5.80–5.81):
 * flow [m³/s] of a piston speed, pressure drop [Pa] of a force. */
double fs_cylinder_flow(const fs_cylinder *c, double xd);
double fs_cylinder_pressure(const fs_cylinder *c, double force);

/* Swing motor (Eq. 5.65, 5.51, 5.82): shaft torque τ_m = τ_sw/n [N·m];
 * flow Q = D·n·q̇1/(2π) [m³/s]; pressure drop Δp = 2π τ_m / D [Pa]; and the
 * inverses (swing torque of a pressure drop, swing rate of a flow). */
double fs_swing_motor_shaft_torque(const fs_swing_motor *m, double tau_sw);
double fs_swing_motor_flow(const fs_swing_motor *m, double q1d);
double fs_swing_motor_pressure(const fs_swing_motor *m, double tau_sw);
double fs_swing_motor_torque_of_pressure(const fs_swing_motor *m, double dp);
double fs_swing_motor_rate_of_flow(const fs_swing_motor *m, double flow);

#endif
