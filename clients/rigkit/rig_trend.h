/* rig_trend.h — is a memory series growing? The soak's verdict on the
 * server's heap after warm-up.
 *
 * A heap series is not a straight line plus white noise: clients come and
 * go, so it steps up and down for seconds at a time, and neighbouring
 * samples are far from independent. A least-squares slope over raw
 * one-second samples therefore has a standard error that is much too
 * small. rig_trend() instead cuts the series into equal time windows, takes
 * each window's median (robust to one client's burst), and fits a line
 * through the window medians (at each window's median time); the standard error comes from the
 * scatter of the medians about that line (n_windows - 2 degrees of freedom).
 *
 * Units: whatever the caller gives (the soak: t in s, y in MB; slopes are
 * per second — multiply by 3600 for per hour). Threading: pure.
 */
#ifndef FS_RIG_TREND_H
#define FS_RIG_TREND_H

#include <stddef.h>

typedef struct rig_trend_fit {
    unsigned windows; /* how many window medians the line went through */
    double slope;     /* y per unit t */
    double slope_se;  /* its standard error (NAN with fewer than 3 windows) */
} rig_trend_fit;

/* Fit t[0..n) (non-decreasing), y[0..n) with n_windows windows of equal
 * duration (empty windows are skipped). 0, or -1 when fewer than 2
 * non-empty windows (or out of memory). */
int rig_trend(const double *t, const double *y, size_t n, unsigned n_windows, rig_trend_fit *out);

/* The window count the soak uses for n one-second samples: one per 10
 * samples, between 4 and 24. */
unsigned rig_trend_windows(size_t n);

/* Whether the fit says "growing faster than limit" with confidence: the
 * slope minus k standard errors is above limit. With fewer than 3 windows
 * (no standard error) the slope alone is compared. */
int rig_trend_exceeds(const rig_trend_fit *f, double limit, double k);

#endif
