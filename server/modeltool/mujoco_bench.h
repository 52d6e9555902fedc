/* mujoco_bench.h — a thin harness over MuJoCo (Debian's libmujoco 2.2.2) for
 * two jobs: an independent check of an exported URDF (mass matrix and bias
 * forces at a state) and a side-by-side step-cost benchmark (RK4 at the same
 * step as our model). Generic: any URDF string, any machine.
 *
 * Ownership: fs_mj_load_urdf returns an instance the caller frees with
 * fs_mj_free. Threading: one instance per thread. Units: MuJoCo's SI.
 * Joint order: MuJoCo's qpos/qvel follow the body tree, i.e. the chain order
 * for a serial URDF (one coordinate per revolute/prismatic joint).
 */
#ifndef FS_MUJOCO_BENCH_H
#define FS_MUJOCO_BENCH_H

#include <stddef.h>

typedef struct fs_mj fs_mj;

/* Compile a URDF given as text. Returns NULL with MuJoCo's message in err. */
fs_mj *fs_mj_load_urdf(const char *urdf, char *err, size_t errlen);
void fs_mj_free(fs_mj *mj);

int fs_mj_nv(const fs_mj *mj);

/* Gravity vector of the world [m/s²] (MuJoCo's default is (0, 0, −9.81)). */
void fs_mj_set_gravity(fs_mj *mj, const double g[3]);

/* RK4 integrator at the given timestep [s]. */
void fs_mj_use_rk4(fs_mj *mj, double timestep);

/* Set q, q̇ (nv each), run mj_forward, and return the dense mass matrix
 * (nv×nv row-major, may be NULL) and the bias forces C(q,q̇)q̇ + G(q)
 * (qfrc_bias, may be NULL). */
void fs_mj_dynamics(fs_mj *mj, const double *q, const double *qd, double *mass, double *bias);

/* Forward dynamics: joint accelerations (nv) under applied joint forces tau (nv). */
void fs_mj_accel(fs_mj *mj, const double *q, const double *qd, const double *tau, double *qdd);

/* Step cost: from state (q, q̇) with constant joint forces tau (may be NULL),
 * run `steps` mj_step calls, `repeats` times (each restarting from the same
 * state), and return the best time per step [ns]. */
double fs_mj_bench(fs_mj *mj, const double *q, const double *qd, const double *tau, long steps,
                   int repeats);

/* The same, timed on a given clock (e.g. CLOCK_THREAD_CPUTIME_ID, which
 * leaves out the time the thread is descheduled on a shared machine);
 * fs_mj_bench uses CLOCK_MONOTONIC. */
double fs_mj_bench_clock(fs_mj *mj, const double *q, const double *qd, const double *tau,
                         long steps, int repeats, int clock_id);

/* A linear spring −stiffness·(q − q_ref) (MuJoCo's jnt_stiffness about
 * qpos_spring) and a viscous damper −damping·q̇ on joint j (chain order). */
void fs_mj_set_joint_spring(fs_mj *mj, int j, double stiffness, double damping, double q_ref);

/* Range of joint j (chain order); returns 1 if MuJoCo treats it as limited. */
int fs_mj_joint_range(const fs_mj *mj, int j, double *lo, double *hi);

/* MuJoCo's version string. */
const char *fs_mj_version(void);

#endif
