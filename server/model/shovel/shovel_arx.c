/* shovel_arx.c — ARX data (thesis Sec. 7.2, Eq. 7.1–7.19, docs/models.md S5) and a cubic root
 * finder. */
#include "shovel_arx.h"

#include <math.h>

/* Reconstructions per thesis Sec. 7.2, Eq. 7.1–7.19, docs/models.md S5: swing a0 = −0.8602 rebuilt;
 * crowd b1 = −0.0019 (OCR 0.00019); hoist numerator power of z uncertain. */
const fs_sh_arx fs_sh_arx_models[3] = {
    {{0.0, -0.0011, -0.0024}, {1.0, -0.0694, -0.0699, -0.8602}},
    {{-0.0054, 0.0, 0.0}, {1.0, -0.064, -0.0639, -0.8718}},
    {{0.0002, -0.0019, -0.005}, {1.0, -0.0168, -0.0169, -0.9654}},
};

int fs_sh_cubic_roots(const double c[4], double re[3], double im[3])
{
    if (c[0] == 0.0)
        return -1;
    double a = c[1] / c[0], b = c[2] / c[0], d = c[3] / c[0];
    /* A real root by Newton from a Cauchy bound, safeguarded by bisection. */
    double bound = 1.0 + fmax(fabs(a), fmax(fabs(b), fabs(d)));
    double lo = -bound, hi = bound, x = 0.0;
    for (int it = 0; it < 200; it++) {
        x = 0.5 * (lo + hi);
        double f = ((x + a) * x + b) * x + d;
        if (f > 0)
            hi = x;
        else
            lo = x;
    }
    for (int it = 0; it < 5; it++) {
        double f = ((x + a) * x + b) * x + d, fp = (3 * x + 2 * a) * x + b;
        if (fp != 0)
            x -= f / fp;
    }
    /* Deflate: x² + (a + x) x' + (b + (a + x) x) */
    double p = a + x, q = b + p * x;
    re[0] = x, im[0] = 0.0;
    double disc = p * p - 4 * q;
    if (disc >= 0) {
        double s = sqrt(disc);
        re[1] = (-p + s) / 2, re[2] = (-p - s) / 2;
        im[1] = im[2] = 0.0;
    } else {
        re[1] = re[2] = -p / 2;
        im[1] = sqrt(-disc) / 2;
        im[2] = -im[1];
    }
    return 0;
}
