/* shovel_dig.h — bucket–muck-pile interaction (thesis Ch. 6, Eq. 6.1–6.46, docs/models.md S6): the
 * thesis's friction, teeth, lip and payload terms (6.18)–(6.28), the resultant on the bucket in {5}
 * (6.29)–(6.46), the constant and Hertz impact models (docs/models.md S6) and the engagement
 * geometry of the pile (docs/models.md S6). Forces act ON the bucket; Fx5 < 0 resists hoisting.
 * Pure functions, SI.
 */
#ifndef FS_SHOVEL_DIG_H
#define FS_SHOVEL_DIG_H

#include "shovel_types.h"

typedef struct fs_sh_dig_terms {
    double f1, f2, f3, f4, T, L, fpx, fpz; /* (6.18)–(6.28) [N] */
    double Fx5, Fz5;                       /* thesis resultant without impacts [N] */
} fs_sh_dig_terms;

/* Terms at fill fraction lambda with cos φ, sin φ given (so the thesis's
 * roundings 0.939 / 0.342 can be reproduced). */
void fs_sh_dig_terms_eval(const fs_sh_soil *s, double g, double lambda, double cphi, double sphi,
                          fs_sh_dig_terms *o);

/* Constant impacts (6.45)–(6.46) added to (Fx5, Fz5): mode ADD adds +FI, +FII
 * (thesis); mode OPPOSE subtracts them along the bucket velocity sign
 * (dir_x, dir_z in [-1, 1], +1 = moving along +x5 / +z5). */
void fs_sh_impact_const(const fs_sh_soil *s, fs_sh_impact mode, double dir_x, double dir_z,
                        double F5[2]);

/* Two-body Hertz impact (6.11)–(6.15). */
typedef struct fs_sh_hertz {
    double K1, alpha_max, F_max, eta, duration; /* 1/kg, m, N, N/(m/s)^1.2, s */
} fs_sh_hertz;
double fs_sh_hertz_K2(double E_star, double R); /* (4/3) E* √R */
void fs_sh_hertz_eval(double M1, double M2, double K2, double V, fs_sh_hertz *o);

/* Engagement (docs/models.md S6): 1 when the bucket point p6 (in {6}, y6 down) is inside
 * the pile: x6 ≥ 0 and height −y6 ≤ min(x6 tan β, Hb). */
int fs_sh_in_pile(const fs_sh_soil *s, const double p6[3]);

#endif
