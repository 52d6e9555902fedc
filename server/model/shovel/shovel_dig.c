/* shovel_dig.c — friction, teeth, lip, payload and impact forces (thesis Ch. 6, Eq. 6.1–6.46,
 * docs/models.md S6). */
#include "shovel_dig.h"

#include <math.h>

void fs_sh_dig_terms_eval(const fs_sh_soil *s, double g, double lambda, double cphi, double sphi,
                          fs_sh_dig_terms *o)
{
    double lam = lambda < 0 ? 0 : (lambda > 1 ? 1 : lambda);
    double H = s->Hf * lam; /* current depth (Hf/D)·s = Hf λ */
    double mp = s->Mp * lam;
    o->f1 = (s->Mb + mp) * g * s->mu * cphi;
    o->f2 = mp * g * s->mu * cphi;
    o->f3 = 0.5 * s->gamma * s->kp * H * H * s->mu;
    o->f4 = o->f3;
    /* T and L without μ: the thesis's numbers (6.39)–(6.40) omit it (docs/models.md S6). */
    o->T = s->n_teeth * s->gamma * s->wT * s->kr * H * H;
    o->L = s->n_teeth * s->gamma * s->wL * s->kr * H * H;
    o->fpx = mp * g * sphi;
    o->fpz = mp * g * cphi;
    o->Fx5 = -(o->f1 + o->f2 + o->f3 + o->f4 + o->T + o->L + o->fpx);
    o->Fz5 = o->fpz;
}

void fs_sh_impact_const(const fs_sh_soil *s, fs_sh_impact mode, double dir_x, double dir_z,
                        double F5[2])
{
    if (mode == FS_SH_IMPACT_ADD) {
        F5[0] += s->FI;
        F5[1] += s->FII;
    } else if (mode == FS_SH_IMPACT_OPPOSE) {
        F5[0] -= s->FI * dir_x;
        F5[1] -= s->FII * dir_z;
    }
}

double fs_sh_hertz_K2(double E_star, double R)
{
    return 4.0 / 3.0 * E_star * sqrt(R);
}

void fs_sh_hertz_eval(double M1, double M2, double K2, double V, fs_sh_hertz *o)
{
    o->K1 = 1.0 / M1 + 1.0 / M2;
    double base = 5.0 * V * V / (4.0 * o->K1 * K2);
    o->alpha_max = pow(base, 0.4);
    o->F_max = K2 * pow(base, 0.6);
    o->eta = K2 * pow(5.0 / (4.0 * o->K1 * K2), 0.6);
    /* Hertz contact duration ≈ 2.94 α_max / V. */
    o->duration = V > 0 ? 2.94 * o->alpha_max / V : 0.0;
}

int fs_sh_in_pile(const fs_sh_soil *s, const double p6[3])
{
    if (p6[0] < 0.0)
        return 0;
    /* tan β is constant; recomputed here only for callers that edit beta. */
    double tb = s->tan_beta_beta == s->beta ? s->tan_beta : tan(s->beta);
    double h = -p6[1], top = p6[0] * tb;
    if (top > s->Hb)
        top = s->Hb;
    return h <= top;
}
