/* shovel_ctrl.c — pole placement and feed-forward of thesis Sec. 9.2, docs/models.md S7. */
#include "shovel_ctrl.h"

void fs_sh_char_poly(const double k[5], double k_w, double k_i, double k_I, double c[3])
{
    double a22 = k[0], a23 = k[1], a32 = k[2], a33 = k[3], b3 = k[4];
    c[2] = a22 + a33 + b3 * k_i;
    c[1] = a22 * a33 + a23 * a32 + a22 * b3 * k_i + a23 * b3 * k_w;
    c[0] = a23 * b3 * k_I;
}

void fs_sh_place_poles(const double k[5], double p2, double p1, double p0, double *k_w, double *k_i,
                       double *k_I)
{
    double a22 = k[0], a23 = k[1], a32 = k[2], a33 = k[3], b3 = k[4];
    *k_i = (p2 - a22 - a33) / b3;
    *k_w = (p1 - a22 * a33 - a23 * a32 - a22 * b3 * *k_i) / (a23 * b3);
    *k_I = p0 / (a23 * b3);
}

void fs_sh_ctrb(const double k[5], double q[9])
{
    /* Â = [[−a22, a23, 0], [−a32, −a33, 0], [1, 0, 0]], B̂ = (0, b3, 0). */
    double a[9] = {-k[0], k[1], 0, -k[2], -k[3], 0, 1, 0, 0};
    double c0[3] = {0, k[4], 0}, c1[3], c2[3];
    for (int r = 0; r < 3; r++)
        c1[r] = a[3 * r] * c0[0] + a[3 * r + 1] * c0[1] + a[3 * r + 2] * c0[2];
    for (int r = 0; r < 3; r++)
        c2[r] = a[3 * r] * c1[0] + a[3 * r + 1] * c1[1] + a[3 * r + 2] * c1[2];
    for (int r = 0; r < 3; r++) {
        q[3 * r] = c0[r];
        q[3 * r + 1] = c1[r];
        q[3 * r + 2] = c2[r];
    }
}

void fs_sh_feedforward(const double k[5], double d, double *c_w, double *c_d)
{
    *c_w = (k[2] + k[3] * k[0] / k[1]) / k[4];
    *c_d = (k[3] / k[1]) * d / k[4];
}

/* (9.24), (9.32), (9.40), (9.57), (9.65), (9.74); empirical crowd c_d is
 * illegible in the thesis, 0.0389 is a derived [D] value (docs/models.md S7); empirical swing
 * k_I partly illegible (1577.04 [D]); hoist E k_w = 1416.9 (?) as printed. */
static const double GAINS_A[3][5] = {
    {466.58, 0.3529, 12547.466, 39.4077, 0.1729},
    {2112.0213, 0.587, 50390.726, 20.1921, 0.046},
    {198.0116, 0.4191, 5634.7675, 19.574, 0.0553},
};
static const double GAINS_E[3][5] = {
    {51.9224, 3.5098, 1577.04, 8.3631, 0.0937},
    {1416.9, 7.067, 35214.44, 8.84, 0.0294},
    {52.2124, 1.1258, 1487.5491, 6.7893, 0.0389},
};

int fs_sh_thesis_gains(fs_sh_motor_set set, int motor, double g[5])
{
    const double(*t)[5] = set == FS_SH_MOTORS_ANALYTICAL  ? GAINS_A
                          : set == FS_SH_MOTORS_EMPIRICAL ? GAINS_E
                                                          : 0;
    if (!t || motor < 0 || motor > 2)
        return -1;
    for (int i = 0; i < 5; i++)
        g[i] = t[motor][i];
    return 0;
}
