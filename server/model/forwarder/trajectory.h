/* trajectory.h — point-to-point trajectories of thesis Sec. 5.1, Eq. 5.1–5.48, docs/models.md F5
 * (thesis Sec 5.1, Eq. 5.1–5.48): trapezoidal velocity, cubic and quintic polynomials, for one
 * axis, and the crane's three powered axes planned together at joint level or
 * at piston level (boom and stick piston lengths, swing angle).
 *
 * Every profile starts and ends at rest at t = 0 and t = t_f; outside
 * [0, t_f] the axis holds its end point with zero velocity and acceleration.
 * (The cubic has a non-zero end acceleration inside [0, t_f], Eq. 5.32; the
 * reason the thesis prefers the quintic.)
 *
 * Ownership: plain values. Threading: pure, reentrant. Units: whatever the
 * axis uses (m for pistons, rad for joints), seconds for time.
 */
#ifndef FS_FORWARDER_TRAJECTORY_H
#define FS_FORWARDER_TRAJECTORY_H

#include <stddef.h>

#include "cylinders.h"

typedef enum { FS_TRAJ_TRAPEZOID = 0, FS_TRAJ_CUBIC = 1, FS_TRAJ_QUINTIC = 2 } fs_traj_kind;

/* One axis moving from x0 to x1 in tf seconds. */
typedef struct fs_traj {
    fs_traj_kind kind;
    double x0, x1; /* start and end value */
    double tf;     /* duration [s], > 0 */
} fs_traj;

/* Position, velocity and acceleration at time t (any pointer may be NULL). */
void fs_traj_eval(const fs_traj *tr, double t, double *x, double *xd, double *xdd);

/* Polynomial coefficients a0..a5 of x(t) = Σ a_k t^k on [0, tf] for the cubic
 * (a4 = a5 = 0) and the quintic; for the trapezoid a[2] = a/2 of the first
 * segment and the others zero. Eq. 5.31–5.32, 5.46–5.48. */
void fs_traj_coeffs(const fs_traj *tr, double a[6]);

/* The trapezoid's acceleration a = 16Δx/(3 tf²) (Eq. 5.8) and every
 * profile's peak speed (trapezoid 4Δx/(3tf), cubic 1.5Δx/tf, quintic
 * 1.875Δx/tf) and peak |acceleration| (a; 6|Δx|/tf²; 10/√3·|Δx|/tf²). */
double fs_traj_trapezoid_accel(double dx, double tf);
double fs_traj_peak_speed(const fs_traj *tr);
double fs_traj_peak_accel(const fs_traj *tr);

/* Parse/print a kind: "trapezoid", "cubic", "quintic". Returns -1 if unknown. */
int fs_traj_kind_parse(const char *name, fs_traj_kind *kind);
const char *fs_traj_kind_name(fs_traj_kind kind);

/* The three powered crane axes (swing q1, boom q2, stick q3) moving together.
 * At piston level the boom and stick start/end values are piston lengths [m]
 * and the joint motion follows through the cylinder geometry (thesis Fig. 5.11, Eq. 5.66–5.73,
 * docs/models.md F4); at joint level they are joint angles [rad]. The swing is always an angle. */
typedef struct fs_arm_traj {
    fs_traj_kind kind;
    int piston_level; /* nonzero: axes 1, 2 are piston lengths */
    double tf;        /* [s] */
    double start[3], end[3];
    fs_cylinder boom, stick;
} fs_arm_traj;

/* One sample of an arm trajectory: joints and pistons (boom, stick). */
typedef struct fs_arm_sample {
    double q[3], qd[3], qdd[3]; /* swing, boom, stick [rad, rad/s, rad/s²] */
    double x[2], xd[2], xdd[2]; /* boom, stick piston [m, m/s, m/s²] */
} fs_arm_sample;

/* The standard test trajectory of thesis Sec. 5.2–5.3, docs/models.md F5: quintic, tf = 12 s, boom
 * piston 1.38 → 2.21 m, stick piston 1.49 → 2.41 m, swing 0 → 90°, with the given cylinders. */
fs_arm_traj fs_arm_traj_standard(const fs_cylinder *boom, const fs_cylinder *stick);

/* Returns 0 if the trajectory is usable: finite numbers, tf > 0, and every
 * end point inside the cylinder strokes (piston level) or inside the joint
 * ranges the strokes imply (joint level) and the swing limits of `swing`
 * (may be NULL to skip them). Otherwise -1 and a one-line reason in err. */
int fs_arm_traj_check(const fs_arm_traj *tr, const fs_swing_motor *swing, char *err, size_t errlen);

/* Evaluate at t. Returns 0, or -1 if a piston length leaves the triangle's
 * reach (only possible for an unchecked trajectory). */
int fs_arm_traj_eval(const fs_arm_traj *tr, double t, fs_arm_sample *out);

#endif
