/* shovel_signal.c — random numbers, filters, diggability accumulators. */
#include "shovel_signal.h"

#include <math.h>

double fs_sh_rand_uniform(uint64_t *s)
{
    uint64_t x = *s;
    x ^= x >> 12;
    x ^= x << 25;
    x ^= x >> 27;
    *s = x;
    return (double)((x * 0x2545F4914F6CDD1DULL) >> 11) * (1.0 / 9007199254740992.0);
}

double fs_sh_rand_normal(uint64_t *s)
{
    double u1 = fs_sh_rand_uniform(s), u2 = fs_sh_rand_uniform(s);
    if (u1 < 1e-300)
        u1 = 1e-300;
    return sqrt(-2.0 * log(u1)) * cos(2.0 * M_PI * u2);
}

uint64_t fs_sh_rand_seed(uint32_t seed)
{
    uint64_t z = (uint64_t)seed + 0x9E3779B97F4A7C15ULL;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    z ^= z >> 31;
    return z ? z : 0x9E3779B97F4A7C15ULL;
}

void fs_sh_butter2(double fc, double dt, double b[3], double a[2])
{
    double k = tan(M_PI * fc * dt), r2 = sqrt(2.0);
    double n = 1.0 / (1.0 + r2 * k + k * k);
    b[0] = k * k * n;
    b[1] = 2.0 * b[0];
    b[2] = b[0];
    a[0] = 2.0 * (k * k - 1.0) * n;
    a[1] = (1.0 - r2 * k + k * k) * n;
}

void fs_sh_mode_zoh(double hz, double zeta, double dt, double phi[4], double gam[2])
{
    double w = 2.0 * M_PI * hz, sg = zeta * w, wd = w * sqrt(1.0 - zeta * zeta);
    double e = exp(-sg * dt), c = cos(wd * dt), s = sin(wd * dt);
    phi[0] = e * (c + sg / wd * s);
    phi[1] = e * s / wd;
    phi[2] = -e * w * w / wd * s;
    phi[3] = e * (c - sg / wd * s);
    gam[0] = 1.0 - phi[0]; /* unit-step response of x */
    gam[1] = -phi[2];      /* and of x' */
}

void fs_sh_dig_acc_reset(fs_sh_dig_acc *a)
{
    a->sum_abs_diff = a->sum_abs = a->last = 0.0;
    a->n = 0;
}

void fs_sh_dig_acc_add(fs_sh_dig_acc *a, double x, double S)
{
    if (a->n > 0)
        a->sum_abs_diff += fabs(x - a->last);
    a->sum_abs += fabs(S * x);
    a->last = x;
    a->n++;
}

double fs_sh_dig_acc_index(const fs_sh_dig_acc *a)
{
    return (a->n < 2 || a->sum_abs <= 0.0) ? 0.0 : a->sum_abs_diff / a->sum_abs;
}
