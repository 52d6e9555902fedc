/* integrate.c — RKN4 (forwarder thesis Eq. 6.1–6.7) and RK4. */
#include "integrate.h"

void fs_rkn4_step(fs_accel_fn f, void *ctx, int n, double t, double h, double *q, double *qd)
{
    double k1[FS_INT_MAX], k2[FS_INT_MAX], k3[FS_INT_MAX], k4[FS_INT_MAX];
    double qs[FS_INT_MAX], qds[FS_INT_MAX], a[FS_INT_MAX];
    const double hh = 0.5 * h;

    /* k1 = (h/2) f(t, q, q̇) */
    f(ctx, t, q, qd, a);
    for (int i = 0; i < n; i++)
        k1[i] = hh * a[i];
    /* k2 = (h/2) f(t + h/2, q + (h/2)(q̇ + k1/2), q̇ + k1) */
    for (int i = 0; i < n; i++) {
        qs[i] = q[i] + hh * (qd[i] + 0.5 * k1[i]);
        qds[i] = qd[i] + k1[i];
    }
    f(ctx, t + hh, qs, qds, a);
    for (int i = 0; i < n; i++)
        k2[i] = hh * a[i];
    /* k3 = (h/2) f(t + h/2, same q, q̇ + k2) */
    for (int i = 0; i < n; i++)
        qds[i] = qd[i] + k2[i];
    f(ctx, t + hh, qs, qds, a);
    for (int i = 0; i < n; i++)
        k3[i] = hh * a[i];
    /* k4 = (h/2) f(t + h, q + h(q̇ + k3), q̇ + 2 k3) */
    for (int i = 0; i < n; i++) {
        qs[i] = q[i] + h * (qd[i] + k3[i]);
        qds[i] = qd[i] + 2.0 * k3[i];
    }
    f(ctx, t + h, qs, qds, a);
    for (int i = 0; i < n; i++)
        k4[i] = hh * a[i];

    for (int i = 0; i < n; i++) {
        q[i] += h * (qd[i] + (k1[i] + k2[i] + k3[i]) / 3.0);
        qd[i] += (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]) / 3.0;
    }
}

void fs_rk4_step(fs_deriv_fn f, void *ctx, int n, double t, double h, double *y)
{
    double k1[FS_INT_MAX], k2[FS_INT_MAX], k3[FS_INT_MAX], k4[FS_INT_MAX], ys[FS_INT_MAX];
    f(ctx, t, y, k1);
    for (int i = 0; i < n; i++)
        ys[i] = y[i] + 0.5 * h * k1[i];
    f(ctx, t + 0.5 * h, ys, k2);
    for (int i = 0; i < n; i++)
        ys[i] = y[i] + 0.5 * h * k2[i];
    f(ctx, t + 0.5 * h, ys, k3);
    for (int i = 0; i < n; i++)
        ys[i] = y[i] + h * k3[i];
    f(ctx, t + h, ys, k4);
    for (int i = 0; i < n; i++)
        y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
}
