/* shovel_motor.c — DC drive parameter sets and the thesis's derivations. */
#include "shovel_motor.h"

#include <math.h>

/* Limits thesis Sec. 9.3–9.4, docs/models.md S5 [P] (P&H stall data), rated speeds thesis Sec. 5.2,
 * docs/models.md S3 (k2 operating point), gear ratios (5.56)–(5.58) at full precision. DEVIATION
 * [P]: the hoist current limit is 3534 A, the thesis's 2250 HP peak rating at 475 V (Sec. 9.9), not
 * the 2000 A stall-test point of docs/models.md S5. With 2000 A the rope model cannot hold the
 * thesis's end-of-dig load (docs/models.md S4: 1.5× the 2000 A torque; 2500–3400 A needed anywhere
 * in the pile), so no dig could ever fill the bucket. Set hoist.i_max = 2000 for the stall-test
 * value. */
static const double V_MAX[3] = {600.0, 550.0, 550.0};
static const double I_MAX[3] = {1450.0, 2250.0 * 745.7 / 475.0, 1719.0};
static const double W_RATED[3] = {108.85, 78.5, 87.92};
static const double GEAR[3] = {1.0 / 382.3692, 1.0 / 47.8647, 1.0 / 42.1513};
/* Motor + gear inertia Im (5.35), (5.38), (5.41). */
static const double IM[3] = {24.22, 241.34, 26.0};
const double fs_sh_armature_inertia[3] = {4.22, 39.02, 12.44};

/* Table 7.1 analytical rows: Ra, b, kt, k2, τ1, τ2. */
static const double TAB_A[3][6] = {
    {0.41, 226.31, 2.383, 0.27, 0.024, 0.107},
    {0.28, 363.17, 6.103, 3.44, 0.036, 0.67},
    {0.32, 337.12, 5.726, 0.68, 0.031, 0.077},
};

/* (7.30)–(7.53): a22, a23, a32, a33, b3. */
const double fs_sh_mle_coef[3][5] = {
    {14.2542, 6.6362, 32.5403, 31.3358, 11.9410},
    {3.6061, 0.3142, 53.0812, 4.0743, 11.2947},
    {11.9917, 2.7145, 30.4554, 40.6672, 30.9475},
};

/* Set C [P] (docs/models.md S5): kt from the P&H torque points, k2 = kt, Ra from the
 * operating point, b for ≈3 % friction loss at rated power, τ1 = 0.03 s. */
static const double KT_PH[3] = {2.383, 6.103, 5.726};
static const double OP_V[3] = {275.0, 550.0, 550.0};
static const double OP_I[3] = {600.0, 1000.0, 1000.0};
static const double B_C[3] = {0.9, 5.3, 1.2};
static const double TAU1_C = 0.03;

void fs_sh_motor_load_set(fs_sh_motor m[3], fs_sh_motor_set set)
{
    for (int j = 0; j < 3; j++) {
        fs_sh_motor *x = &m[j];
        x->v_max = V_MAX[j];
        x->i_max = I_MAX[j];
        x->w_rated = W_RATED[j];
        x->r = GEAR[j];
        x->Ia = fs_sh_armature_inertia[j];
        switch (set) {
        case FS_SH_MOTORS_ANALYTICAL:
            /* The thesis's state matrices use the τ-form (5.10)–(5.12);
             * J = b τ2 and La = Ra τ1 keep a22 = b/J, a33 = Ra/La exact. */
            x->Ra = TAB_A[j][0];
            x->b = TAB_A[j][1];
            x->kt = TAB_A[j][2];
            x->k2 = TAB_A[j][3];
            x->La = TAB_A[j][0] * TAB_A[j][4];
            x->J = TAB_A[j][1] * TAB_A[j][5];
            break;
        case FS_SH_MOTORS_EMPIRICAL: {
            const double *c = fs_sh_mle_coef[j];
            x->J = IM[j];
            x->b = c[0] * IM[j];
            x->kt = c[1] * IM[j];
            x->La = 1.0 / c[4];
            x->Ra = c[3] / c[4];
            x->k2 = c[2] / c[4];
            break;
        }
        case FS_SH_MOTORS_CONSISTENT:
        default:
            x->kt = KT_PH[j];
            x->k2 = KT_PH[j];
            x->Ra = (OP_V[j] - KT_PH[j] * W_RATED[j]) / OP_I[j];
            x->La = TAU1_C * x->Ra;
            x->b = B_C[j];
            x->J = IM[j];
            break;
        }
    }
}

void fs_sh_motor_derive(fs_sh_motor *m, int thesis_td_gain)
{
    m->a22 = m->b / m->J;
    m->a23 = m->kt / m->J;
    m->a32 = m->k2 / m->La;
    m->a33 = m->Ra / m->La;
    m->b3 = 1.0 / m->La;
    m->d = thesis_td_gain ? 1.0 / m->Ia : 1.0 / m->J;
}

void fs_sh_motor_deriv(const fs_sh_motor *m, double w, double i, double v, double T, double *wd,
                       double *id)
{
    *wd = -m->a22 * w + m->a23 * i - m->d * T;
    *id = -m->a32 * w - m->a33 * i + m->b3 * v;
}

/* Raw P&H data (thesis Sec. 5.2, docs/models.md S3). */
static const struct {
    double stall_v, stall_i;              /* Ra = V/I (5.14)–(5.17) */
    double ra_printed;                    /* the thesis's rounding, used downstream */
    double ra_for_k2;                     /* erratum 5: crowd uses 0.49 */
    double torque_ftlbf, torque_a;        /* (5.20)–(5.22) */
    double op_v, op_i, op_w;              /* (5.29)–(5.31) */
    double ia_lbft2;                      /* (5.33), (5.36), (5.39) */
    double ig_mass, ig_radius, ig_direct; /* Ig = M R²/2, or a direct value */
    double power;                         /* (5.43)–(5.48) */
} PH[3] = {
    {600, 1450, 0.41, 0.41, 2460, 1400, 275, 600, 108.85, 100, 0, 0, 20.0, 2.7e6},
    {550, 2000, 0.28, 0.28, 9000, 2000, 550, 1000, 78.5, 925, 200, 1.4224, 0, 2.7e6},
    {550, 1719, 0.32, 0.49, 4750, 1125, 550, 1000, 87.92, 295, 100, 0.5207, 0, 2.7e6},
};

void fs_sh_motor_from_phdata(int j, fs_sh_phdata_result *o)
{
    const double ftlbf = 0.3048 * 0.454 * 9.8; /* 1.356116 N·m */
    const double lbft2 = 0.454 * 0.3048 * 0.3048;
    const double La = 0.01; /* (5.49): "taking La = 0.01" */
    o->Ra = PH[j].stall_v / PH[j].stall_i;
    o->kt = PH[j].torque_ftlbf * ftlbf / PH[j].torque_a;
    o->k2 = (PH[j].op_v - PH[j].ra_for_k2 * PH[j].op_i) / PH[j].op_w;
    double ig = PH[j].ig_direct > 0 ? PH[j].ig_direct
                                    : 0.5 * PH[j].ig_mass * PH[j].ig_radius * PH[j].ig_radius;
    o->Im = PH[j].ia_lbft2 * lbft2 + ig;
    /* Downstream the thesis uses its printed roundings: Ra and k2 to two
     * decimals, kt to three. */
    double ra = PH[j].ra_printed;
    o->be = (round(o->kt * 1000.0) / 1000.0) * (round(o->k2 * 100.0) / 100.0) / ra;
    o->b = PH[j].power / (PH[j].op_w * PH[j].op_w) - o->be;
    o->tau1 = La / ra;
    o->tau2 = o->Im / o->b;
    o->r = GEAR[j];
}

void fs_sh_motor_from_mle(const double c[5], double J, fs_sh_mle_result *o)
{
    o->tau2 = 1.0 / c[0];
    o->tau1 = 1.0 / c[3];
    o->Ra = 1.0 / (o->tau1 * c[4]);
    o->k2 = c[2] * o->Ra * o->tau1;
    o->b = J / o->tau2;
    o->kt = c[1] * o->b * o->tau2;
}
