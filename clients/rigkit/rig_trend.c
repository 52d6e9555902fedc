/* rig_trend.c — see rig_trend.h. */
#include "rig_trend.h"

#include <math.h>
#include <stdlib.h>

#include "rig_stats.h"

unsigned rig_trend_windows(size_t n)
{
    size_t w = n / 10;
    return (unsigned)(w < 4 ? 4 : w > 24 ? 24 : w);
}

int rig_trend(const double *t, const double *y, size_t n, unsigned n_windows, rig_trend_fit *out)
{
    *out = (rig_trend_fit){0, NAN, NAN};
    if (n < 2 || n_windows < 2)
        return -1;
    double t0 = t[0], span = t[n - 1] - t[0];
    if (!(span > 0))
        return -1;
    double *wt = calloc(n_windows, sizeof *wt), *wy = calloc(n_windows, sizeof *wy);
    rig_samples win = {0}, wint = {0};
    unsigned k = 0;
    size_t i = 0;
    for (unsigned w = 0; wt && wy && w < n_windows; w++) {
        double hi = t0 + span * (double)(w + 1) / n_windows;
        rig_samples_clear(&win);
        rig_samples_clear(&wint);
        for (; i < n && (t[i] <= hi || w == n_windows - 1); i++) {
            rig_samples_add(&win, y[i]);
            rig_samples_add(&wint, t[i]);
        }
        if (win.n == 0)
            continue;
        wt[k] = rig_percentile(&wint, 50); /* the same rank as y's median */
        wy[k] = rig_percentile(&win, 50);
        k++;
    }
    rig_samples_free(&win);
    rig_samples_free(&wint);
    int rc = -1;
    if (wt && wy && k >= 2) {
        double mt = 0, my = 0;
        for (unsigned j = 0; j < k; j++) {
            mt += wt[j] / k;
            my += wy[j] / k;
        }
        double sxx = 0, sxy = 0;
        for (unsigned j = 0; j < k; j++) {
            sxx += (wt[j] - mt) * (wt[j] - mt);
            sxy += (wt[j] - mt) * (wy[j] - my);
        }
        if (sxx > 0) {
            out->windows = k;
            out->slope = sxy / sxx;
            if (k >= 3) {
                double ssr = 0;
                for (unsigned j = 0; j < k; j++) {
                    double e = wy[j] - my - out->slope * (wt[j] - mt);
                    ssr += e * e;
                }
                out->slope_se = sqrt(ssr / (k - 2) / sxx);
            }
            rc = 0;
        }
    }
    free(wt);
    free(wy);
    return rc;
}

int rig_trend_exceeds(const rig_trend_fit *f, double limit, double k)
{
    if (isnan(f->slope))
        return 0;
    double se = isnan(f->slope_se) ? 0 : f->slope_se;
    return f->slope - k * se > limit;
}
