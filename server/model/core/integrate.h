/* integrate.h — fixed-step integrators.
 *
 * fs_rkn4_step: the 4th-order Runge–Kutta–Nyström scheme of the forwarder
 * thesis (Eq. 6.1–6.7) for second-order systems q̈ = f(t, q, q̇); four
 * evaluations of f per step.
 * fs_rk4_step: classic 4th-order Runge–Kutta for first-order systems
 * ẏ = f(t, y) (actuator states: motor currents, chamber pressures, or a whole
 * mechanical + actuator state vector).
 *
 * Ownership: the caller owns every array; nothing is allocated. n <= FS_INT_MAX.
 * Threading: reentrant; the callback receives the caller's ctx untouched.
 * The callback must write all n outputs; outputs never alias inputs.
 */
#ifndef FS_INTEGRATE_H
#define FS_INTEGRATE_H

#define FS_INT_MAX 48

/* q̈ = f(t, q, q̇): write n accelerations into qdd. */
typedef void (*fs_accel_fn)(void *ctx, double t, const double *q, const double *qd, double *qdd);

/* ẏ = f(t, y): write n derivatives into yd. */
typedef void (*fs_deriv_fn)(void *ctx, double t, const double *y, double *yd);

/* Advance q, qd (n each) in place from t by h. */
void fs_rkn4_step(fs_accel_fn f, void *ctx, int n, double t, double h, double *q, double *qd);

/* Advance y (n) in place from t by h. */
void fs_rk4_step(fs_deriv_fn f, void *ctx, int n, double t, double h, double *y);

#endif
