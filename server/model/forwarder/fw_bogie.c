/* fw_bogie.c — gauge readings to bogie angles (fw_bogie.h). */
#include "fw_bogie.h"

#include <gsl/gsl_poly.h>
#include <math.h>

int fs_fw_bogie_from_gauges(const fs_fw_bogie_geom *g, double d1, double d2, double *d,
                            double *theta)
{
    const double b = g->b, b2 = b * b, D = d1 * d1 + d2 * d2, E = d1 * d1 - d2 * d2;
    if (!(b > 0.0) || !(d1 >= 0.0) || !(d2 >= 0.0) || !isfinite(D))
        return -1;
    /* (2.14) expanded and divided by 16:
     *   x³ + (b² − D) x² + ((b² − D)² − b⁴)/4 x + b² E²/16 = 0 */
    double x[3];
    const int n = gsl_poly_solve_cubic(b2 - D, ((b2 - D) * (b2 - D) - b2 * b2) / 4.0,
                                       b2 * E * E / 16.0, &x[0], &x[1], &x[2]);
    int found = 0;
    double best_c = -2.0;
    for (int i = 0; i < n; i++) {
        if (!(x[i] > 0.0))
            continue;
        const double c = 1.0 - (D - 2.0 * x[i]) / b2;         /* (2.11) */
        const double dd = sqrt(x[i]), s = E / (2.0 * dd * b); /* (2.9) */
        if (c < 0.0 || fabs(s) > 1.0 + 1e-9 || c <= best_c)
            continue;
        best_c = c, found = 1;
        *d = dd;
        *theta = atan2(s, c);
    }
    return found ? 0 : -1;
}

/* sin φ from Q + S k = √(1 − k²): the acute root nearest φ = 0. */
static int bogie_root(double Q, double S, double *phi)
{
    const double a = 1.0 + S * S, disc = S * S + 1.0 - Q * Q;
    if (!(disc >= 0.0))
        return -1;
    const double sq = sqrt(disc);
    const double k[2] = {(-Q * S + sq) / a, (-Q * S - sq) / a};
    int found = 0;
    for (int i = 0; i < 2; i++) {
        if (fabs(k[i]) > 1.0 || Q + S * k[i] < 0.0)
            continue;
        const double ph = asin(k[i]);
        if (!found || fabs(ph) < fabs(*phi))
            *phi = ph, found = 1;
    }
    return found ? 0 : -1;
}

int fs_fw_bogie_angles(const fs_fw_bogie_geom *g, double theta, double *phi1, double *phi2)
{
    const double hb = g->b / 2.0, l = g->l, r = g->r;
    if (!(r > 0.0) || !(l > 0.0) || !isfinite(theta))
        return -1;
    const double st = sin(theta), ct = cos(theta), u = hb - hb * ct;
    const double P[2] = {-l - hb * st, -l + hb * st};
    double phi[2];
    for (int i = 0; i < 2; i++) {
        const double Q = (u * u - l * l + P[i] * P[i] + 2.0 * r * r) / (2.0 * r * r);
        if (bogie_root(Q, P[i] / r, &phi[i]) != 0)
            return -1;
    }
    *phi1 = phi[0], *phi2 = phi[1];
    return 0;
}
