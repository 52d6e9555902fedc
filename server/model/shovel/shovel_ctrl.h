/* shovel_ctrl.h — the speed controllers of thesis Sec. 9.2, Eq. 9.5–9.74, docs/models.md S7: pole
 * placement on the integral-augmented design model, the steady-state feed-forward with load
 * compensation, and the control law
 *   v = c_w ω* + c_d T − k_i i + k_w (ω* − ω) + k_I ∫(ω* − ω) dt.
 * The design model is the per-motor (a22, a23, a32, a33, b3) of thesis Figs. 5.1–5.2, Eq. 5.1–5.12,
 * docs/models.md S5. Pure functions; gains in V per (rad/s), V/A, V per rad.
 */
#ifndef FS_SHOVEL_CTRL_H
#define FS_SHOVEL_CTRL_H

#include "shovel_types.h"

/* Coefficients of det(sI − Â + B̂K) = s³ + c[2] s² + c[1] s + c[0]. */
void fs_sh_char_poly(const double coef[5], double k_w, double k_i, double k_I, double c[3]);

/* Gains placing the closed loop on s³ + p2 s² + p1 s + p0. */
void fs_sh_place_poles(const double coef[5], double p2, double p1, double p0, double *k_w,
                       double *k_i, double *k_I);

/* Controllability matrix Q = [B̂, ÂB̂, Â²B̂] of the augmented model (row-major). */
void fs_sh_ctrb(const double coef[5], double q[9]);

/* Feed-forward c_w = (a32 + a33 a22/a23)/b3 and c_d = (a33/a23) d/b3. */
void fs_sh_feedforward(const double coef[5], double d, double *c_w, double *c_d);

/* The printed thesis gains (k_w, k_i, k_I, c_w, c_d) for the analytical
 * (set = FS_SH_MOTORS_ANALYTICAL) and empirical sets; -1 for set C. */
int fs_sh_thesis_gains(fs_sh_motor_set set, int motor, double g[5]);

/* Unsaturated control voltage. */
static inline double fs_sh_ctrl_law(const fs_sh_motor *m, double wref, double w, double i, double z,
                                    double tload)
{
    return m->c_w * wref + m->c_d * tload - m->k_i * i + m->k_w * (wref - w) + m->k_I * z;
}

/* The integrator's rate given the error e: frozen while the unsaturated
 * voltage vu is past ±v_max, or the current at ±i_max, in the direction the
 * error pushes (anti-windup, thesis Sec. 9.3–9.4, docs/models.md S5). One
 * home for the generic right-hand side and the held-coupling RK4. */
static inline double fs_sh_integrator_rate(const fs_sh_motor *m, double vu, double e, double i,
                                           double i_max)
{
    if ((vu > m->v_max && e > 0) || (vu < -m->v_max && e < 0))
        return 0.0;
    if ((i >= i_max && e > 0) || (i <= -i_max && e < 0))
        return 0.0;
    return e;
}

/* The armature current's rate at voltage v; the drive holds |i| at i_max
 * (the state is clamped too). */
static inline double fs_sh_current_rate(const fs_sh_motor *m, double v, double w, double i,
                                        double i_max)
{
    double di = (v - m->k2 * w - m->Ra * i) / m->La;
    if ((i >= i_max && di > 0) || (i <= -i_max && di < 0))
        di = 0.0;
    return di;
}

/* The motor's coefficient vector (a22, a23, a32, a33, b3). */
static inline void fs_sh_motor_coef(const fs_sh_motor *m, double coef[5])
{
    coef[0] = m->a22, coef[1] = m->a23, coef[2] = m->a32, coef[3] = m->a33, coef[4] = m->b3;
}

#endif
