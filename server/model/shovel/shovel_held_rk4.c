/* shovel_held_rk4.c — RK4 of the drives over a held rigid-body coupling (shovel_held_rk4.h).
 * Every expression below is fs_sh_rhs's and fs_rk4_step's, in their order: keep the two in step
 * (test_shovel_model: fast_step_bit_identical). */
#include "shovel_held_rk4.h"

#include <math.h>

#include "core/linalg.h"
#include "shovel_ctrl.h"

static double clampd(double x, double lo, double hi)
{
    return x < lo ? lo : (x > hi ? hi : x);
}

/* What stays fixed over the step besides the held coupling. */
typedef struct {
    double ff[3]; /* speed control: c_w ω* + c_d T, the law's first two terms */
    double vc[3]; /* voltage mode: the clamped armature voltages */
} step_fixed;

/* One RK4 stage: x = (ω_m, i_a, z) → xd, the joint rates qd = G ω_m and the applied voltages. */
static inline void stage(const fs_sh_rhs_in *c, const step_fixed *sf, const double x[9],
                         double xd[9], double qd[3], double v_out[3])
{
    const fs_shovel_params *p = c->p;
    const fs_sh_couple *k = &c->held;
    const double *wm = x, *ia = x + 3, *z = x + 6;
    double f[3];
    for (int j = 0; j < 3; j++) {
        const fs_sh_motor *m = &p->motor[j];
        f[j] = m->kt * ia[j] - m->b * wm[j] - k->tplant[j];
    }
    fs_m3_mulv(xd, k->Ainv, f);
    for (int j = 0; j < 3; j++) {
        const fs_sh_motor *m = &p->motor[j];
        double e = c->wref[j] - wm[j], v, zd = 0.0;
        if (c->volt) {
            v = sf->vc[j];
        } else {
            /* fs_sh_ctrl_law with its constant part formed once */
            double vu = sf->ff[j] - m->k_i * ia[j] + m->k_w * e + m->k_I * z[j];
            v = clampd(vu, -m->v_max, m->v_max);
            zd = fs_sh_integrator_rate(m, vu, e, ia[j], c->i_max[j]);
        }
        xd[3 + j] = fs_sh_current_rate(m, v, wm[j], ia[j], c->i_max[j]);
        xd[6 + j] = zd;
        v_out[j] = v;
    }
    qd[0] = k->G[0] * wm[0];
    qd[1] = k->G[4] * wm[1] + k->G[5] * wm[2];
    qd[2] = k->G[8] * wm[2];
}

void fs_sh_rk4_held(fs_sh_rhs_in *c, double h, double y[12])
{
    const fs_shovel_params *p = c->p;
    const fs_sh_couple *k = &c->held;
    step_fixed sf;
    for (int j = 0; j < 3; j++) {
        const fs_sh_motor *m = &p->motor[j];
        sf.ff[j] = m->c_w * c->wref[j] + m->c_d * k->tl[j];
        sf.vc[j] =
            c->volt ? clampd(isfinite(c->volt[j]) ? c->volt[j] : 0.0, -m->v_max, m->v_max) : 0.0;
    }
    /* k[0..2]: q̇; k[3..11]: (ω̇_m, i̇_a, ż) */
    double k1[12], k2[12], k3[12], k4[12], xs[9], vs[3];
    stage(c, &sf, y + 3, k1 + 3, k1, c->v);
    {
        /* The first stage is the step's start: its loads (fs_sh_rhs, n_eval == 0). */
        double qdd[3];
        fs_m3_mulv(qdd, k->G, k1 + 3);
        for (int r = 0; r < 3; r++) {
            qdd[r] += k->gdw[r];
            c->tload[r] = k->tl[r];
        }
        for (int r = 0; r < 3; r++) {
            c->qdd[r] = qdd[r];
            c->tau[r] = k->h[r] + k->M[3 * r] * qdd[0] + k->M[3 * r + 1] * qdd[1] +
                        k->M[3 * r + 2] * qdd[2];
        }
    }
    for (int i = 0; i < 9; i++)
        xs[i] = y[3 + i] + 0.5 * h * k1[3 + i];
    stage(c, &sf, xs, k2 + 3, k2, vs);
    for (int i = 0; i < 9; i++)
        xs[i] = y[3 + i] + 0.5 * h * k2[3 + i];
    stage(c, &sf, xs, k3 + 3, k3, vs);
    for (int i = 0; i < 9; i++)
        xs[i] = y[3 + i] + h * k3[3 + i];
    stage(c, &sf, xs, k4 + 3, k4, vs);
    for (int i = 0; i < 12; i++)
        y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    c->n_eval += 4;
}
