/* shovel_signal.h — small signal blocks for the shovel: a seeded random
 * generator (reproducible noise), a 2nd-order Butterworth low-pass for the
 * reported voltages and currents (thesis Sec. 9.3–9.4, docs/models.md S5), the diggability index
 * accumulator (thesis Sec. 9.9, Eq. 9.75–9.76, docs/models.md S9) and the discrete transition of a
 * lightly damped structural mode (thesis Ch. 8, docs/models.md S8). Pure functions over
 * caller-owned state.
 */
#ifndef FS_SHOVEL_SIGNAL_H
#define FS_SHOVEL_SIGNAL_H

#include <stdint.h>

#include "shovel_types.h"

/* xorshift64* step; returns a uniform in [0, 1). The state must be nonzero. */
double fs_sh_rand_uniform(uint64_t *s);
/* Standard normal (Box–Muller, one value per call). */
double fs_sh_rand_normal(uint64_t *s);
/* A nonzero generator state from a seed (splitmix64). */
uint64_t fs_sh_rand_seed(uint32_t seed);

/* Butterworth low-pass at fc for step dt: b[3], a[2] (a0 = 1). */
void fs_sh_butter2(double fc, double dt, double b[3], double a[2]);
/* One sample through the biquad (transposed direct form II, st[2]). */
static inline double fs_sh_biquad(const double b[3], const double a[2], double st[2], double x)
{
    double y = b[0] * x + st[0];
    st[0] = b[1] * x - a[0] * y + st[1];
    st[1] = b[2] * x - a[1] * y;
    return y;
}

/* Exact zero-order-hold transition of x'' + 2ζω x' + ω² x = ω² u over dt:
 * x⁺ = phi x + gam u, phi row-major 2x2, gam[2]. */
void fs_sh_mode_zoh(double hz, double zeta, double dt, double phi[4], double gam[2]);

/* Diggability accumulator (9.75)–(9.76). */
void fs_sh_dig_acc_reset(fs_sh_dig_acc *a);
void fs_sh_dig_acc_add(fs_sh_dig_acc *a, double x, double S);
/* Σ|Δx| / Σ|S x| (0 with fewer than two samples). */
double fs_sh_dig_acc_index(const fs_sh_dig_acc *a);

#endif
