/* shovel_trans.c — gear / rope / pinion mapping (docs/models.md S4). */
#include "shovel_trans.h"

#include <math.h>
#include <stddef.h>

/* Planar bucket point and its derivatives in ψ = θ3 − π/4 and d4. */
typedef struct {
    double e[2], pt[2], pd[2], ptt[2], ptd[2];
} rope_geom;

/* c, s: cos, sin of ψ = θ3 − π/4. */
static inline double rope_eval_trig(const fs_shovel_params *p, double c, double s, double d4,
                                    rope_geom *g)
{
    double L3 = p->L3;
    const double k = 0.70710678118654752440;
    g->e[0] = p->L1 + k * p->L2 - L3 * s + d4 * c - p->sheave[0];
    g->e[1] = k * p->L2 + L3 * c + d4 * s - p->sheave[1];
    g->pt[0] = -L3 * c - d4 * s, g->pt[1] = -L3 * s + d4 * c;
    g->pd[0] = c, g->pd[1] = s;
    g->ptt[0] = L3 * s - d4 * c, g->ptt[1] = -L3 * c - d4 * s;
    g->ptd[0] = -s, g->ptd[1] = c;
    return sqrt(g->e[0] * g->e[0] + g->e[1] * g->e[1]);
}

static inline double rope_eval(const fs_shovel_params *p, double th3, double d4, rope_geom *g)
{
    double psi = th3 - M_PI / 4.0;
    return rope_eval_trig(p, cos(psi), sin(psi), d4, g);
}

static double dot2(const double a[2], const double b[2])
{
    return a[0] * b[0] + a[1] * b[1];
}

double fs_sh_rope_length(const fs_shovel_params *p, double th3, double d4, double *l_t, double *l_d)
{
    rope_geom g;
    double l = rope_eval(p, th3, d4, &g);
    if (l_t)
        *l_t = dot2(g.e, g.pt) / l;
    if (l_d)
        *l_d = dot2(g.e, g.pd) / l;
    return l;
}

/* The rope at q: its geometry, length ℓ and partials ℓ_θ, ℓ_d, and G's hoist row
 * θ̇3 = G4 ω_h + G5 ω_c = (ℓ̇ − ℓ_d ḋ4)/ℓ_θ with ℓ̇ = gx1 ω_h. */
static inline double rope_row(const fs_shovel_params *p, const double q[3], const double *psi_cs,
                              rope_geom *g, double *lt, double *ld, double *G4, double *G5)
{
    double l =
        psi_cs ? rope_eval_trig(p, psi_cs[0], psi_cs[1], q[2], g) : rope_eval(p, q[1], q[2], g);
    *lt = dot2(g->e, g->pt) / l, *ld = dot2(g->e, g->pd) / l;
    *G4 = p->gx[1] / *lt;
    *G5 = -*ld * p->gx[2] / *lt;
    return l;
}

void fs_sh_trans_map(const fs_shovel_params *p, const double q[3], const double wm[3], double G[9],
                     double qd[3], double gdw[3])
{
    fs_sh_trans_map_trig(p, q, NULL, wm, G, qd, gdw);
}

void fs_sh_trans_map_trig(const fs_shovel_params *p, const double q[3], const double *psi_cs,
                          const double wm[3], double G[9], double qd[3], double gdw[3])
{
    const double *gx = p->gx;
    for (int i = 0; i < 9; i++)
        G[i] = 0.0;
    G[0] = gx[0];
    G[8] = gx[2];
    gdw[0] = gdw[1] = gdw[2] = 0.0;
    if (p->transmission == FS_SH_GEAR_ONLY) {
        G[4] = gx[1];
    } else {
        rope_geom g;
        double lt, ld, l = rope_row(p, q, psi_cs, &g, &lt, &ld, &G[4], &G[5]);
        double w3 = G[4] * wm[1] + G[5] * wm[2], dd = gx[2] * wm[2];
        double ltt = (dot2(g.pt, g.pt) + dot2(g.e, g.ptt)) / l - lt * lt / l;
        double ltd = (dot2(g.pt, g.pd) + dot2(g.e, g.ptd)) / l - lt * ld / l;
        double ldd = dot2(g.pd, g.pd) / l - ld * ld / l;
        gdw[1] = -(ltt * w3 * w3 + 2.0 * ltd * w3 * dd + ldd * dd * dd) / lt;
    }
    qd[0] = G[0] * wm[0];
    qd[1] = G[4] * wm[1] + G[5] * wm[2];
    qd[2] = G[8] * wm[2];
}

void fs_sh_joint_rates(const fs_shovel_params *p, const double q[3], const double *psi_cs,
                       const double wm[3], double qd[3])
{
    const double *gx = p->gx;
    double G4 = gx[1], G5 = 0.0;
    if (p->transmission != FS_SH_GEAR_ONLY) {
        rope_geom g;
        double lt, ld;
        rope_row(p, q, psi_cs, &g, &lt, &ld, &G4, &G5);
    }
    qd[0] = gx[0] * wm[0];
    qd[1] = G4 * wm[1] + G5 * wm[2];
    qd[2] = gx[2] * wm[2];
}

void fs_sh_motor_angles(const fs_shovel_params *p, const double q[3], double th_m[3])
{
    th_m[0] = q[0] / p->gx[0];
    th_m[2] = q[2] / p->gx[2];
    if (p->transmission == FS_SH_GEAR_ONLY)
        th_m[1] = q[1] / p->gx[1];
    else
        th_m[1] = fs_sh_rope_length(p, q[1], q[2], NULL, NULL) / p->gx[1];
}
