/* Integrators against analytic solutions, including their order of accuracy. */
#include "fs_test.h"
#include "core/integrate.h"

static void oscillator(void *ctx, double t, const double *q, const double *qd, double *qdd)
{
    (void)ctx, (void)t, (void)qd;
    qdd[0] = -q[0]; /* ω = 1 */
}

static double rkn_error(double h)
{
    double q = 1.0, qd = 0.0, t = 0.0;
    int n = (int)(2.0 / h + 0.5);
    for (int i = 0; i < n; i++, t += h)
        fs_rkn4_step(oscillator, NULL, 1, t, h, &q, &qd);
    return fabs(q - cos(2.0));
}

static void test_rkn4_fourth_order(void **st)
{
    (void)st;
    double e1 = rkn_error(0.02), e2 = rkn_error(0.01);
    assert_true(e1 < 1e-7);
    /* Halving h divides a 4th-order global error by about 16. */
    assert_in_range((long)(e1 / e2 + 0.5), 14, 18);
}

static void decay(void *ctx, double t, const double *y, double *yd)
{
    (void)t;
    double k = *(double *)ctx;
    yd[0] = -k * y[0];
    yd[1] = cos(t); /* ẏ = cos t: y = sin t */
}

static void test_rk4_analytic(void **st)
{
    (void)st;
    double k = 3.0, y[2] = {1.0, 0.0}, t = 0.0, h = 0.001;
    for (int i = 0; i < 1000; i++, t += h)
        fs_rk4_step(decay, &k, 2, t, h, y);
    assert_close_rel(y[0], exp(-3.0), 1e-11, 0);
    assert_close_abs(y[1], sin(1.0), 1e-13);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_rkn4_fourth_order),
        cmocka_unit_test(test_rk4_analytic),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
