/* test_fw_bogie.c — base (bogie) kinematics, thesis Sec. 2.2.1.
 *
 * Hand case: a link position (d, θ) chosen here gives the gauge readings by
 * Eq. 2.5/2.6 written out below; the cubic route must return it. The cubic's
 * root against a direct numerical solve: Newton on Eq. 2.5/2.6 themselves
 * (written in this test), for readings the forward map never produced. The
 * bogie angles close the side link (Eq. 2.30 and its mirror, Eq. 2.40, as
 * coordinates), counter-rotate, and are zero at home. */
#include "fs_test.h"

#include "forwarder/fw_bogie.h"

static const fs_fw_bogie_geom G = {0.946, 0.40, 0.25};

/* Eq. 2.5 / 2.6 */
static void gauges(double d, double th, double *d1, double *d2)
{
    const double hb = G.b / 2, u = hb * (1 - cos(th));
    *d2 = sqrt(u * u + (d - hb * sin(th)) * (d - hb * sin(th)));
    *d1 = sqrt(u * u + (d + hb * sin(th)) * (d + hb * sin(th)));
}

static void hand_case(void **st)
{
    (void)st;
    const double d = 0.30, th = 0.08;
    double d1, d2, dd, tt;
    gauges(d, th, &d1, &d2);
    /* by hand: u = 0.473 (1 − cos 0.08) = 0.473 · 0.00319829 = 1.51279e-3,
     * 0.473 sin 0.08 = 0.473 · 0.07991469 = 0.03779965 */
    assert_close_abs(d1, sqrt(1.51279e-3 * 1.51279e-3 + 0.33779965 * 0.33779965), 1e-7);
    assert_int_equal(fs_fw_bogie_from_gauges(&G, d1, d2, &dd, &tt), 0);
    assert_close_abs(dd, d, 1e-10);
    assert_close_abs(tt, th, 1e-10);
    /* Eq. 2.15–2.17: equal readings, θ = 0 and d = the reading. */
    assert_int_equal(fs_fw_bogie_from_gauges(&G, 0.25, 0.25, &dd, &tt), 0);
    assert_close_abs(dd, 0.25, 1e-12);
    assert_close_abs(tt, 0.0, 1e-12);
}

static void cubic_against_direct_solve(void **st)
{
    (void)st;
    const double cases[][2] = {{0.31, 0.27}, {0.20, 0.24}, {0.45, 0.40}, {0.12, 0.13}};
    for (unsigned k = 0; k < sizeof cases / sizeof cases[0]; k++) {
        const double d1 = cases[k][0], d2 = cases[k][1];
        /* Newton on r(d, θ) = (gauges(d, θ) − (d1, d2)) from (mean, 0). */
        double x[2] = {(d1 + d2) / 2, 0.0};
        for (int it = 0; it < 50; it++) {
            double g1, g2, J[4], h = 1e-7;
            gauges(x[0], x[1], &g1, &g2);
            const double r1 = g1 - d1, r2 = g2 - d2;
            for (int j = 0; j < 2; j++) {
                double y[2] = {x[0], x[1]}, a, b;
                y[j] += h;
                gauges(y[0], y[1], &a, &b);
                J[j] = (a - g1) / h, J[2 + j] = (b - g2) / h;
            }
            const double det = J[0] * J[3] - J[1] * J[2];
            x[0] -= (J[3] * r1 - J[1] * r2) / det;
            x[1] -= (-J[2] * r1 + J[0] * r2) / det;
        }
        double d, th;
        assert_int_equal(fs_fw_bogie_from_gauges(&G, d1, d2, &d, &th), 0);
        assert_close_abs(d, x[0], 1e-8);
        assert_close_abs(th, x[1], 1e-8);
    }
}

static void bogie_angles_close_the_links(void **st)
{
    (void)st;
    double p1, p2;
    assert_int_equal(fs_fw_bogie_angles(&G, 0.0, &p1, &p2), 0);
    assert_close_abs(p1, 0.0, 1e-12);
    assert_close_abs(p2, 0.0, 1e-12);
    const double hb = G.b / 2, l = G.l, r = G.r;
    for (double th = -0.2; th <= 0.2001; th += 0.05) {
        assert_int_equal(fs_fw_bogie_angles(&G, th, &p1, &p2), 0);
        const double u = hb - hb * cos(th);
        /* A–E and B–F at length l (Eq. 2.30, 2.40 as distances). */
        double e1 = u * u + pow(-l - hb * sin(th) + r * sin(p1), 2) + pow(r * (1 - cos(p1)), 2);
        double e2 = u * u + pow(-l + hb * sin(th) + r * sin(p2), 2) + pow(r * (1 - cos(p2)), 2);
        assert_close_abs(e1, l * l, 1e-12);
        assert_close_abs(e2, l * l, 1e-12);
        assert_true(fabs(p1) < M_PI / 2 && fabs(p2) < M_PI / 2); /* acute */
        if (fabs(th) > 1e-9) {
            assert_true(p1 * p2 < 0.0); /* counter-rotation */
            /* small θ: Eq. 2.30 to first order is −l − (b/2)θ + r φ1 = −l,
             * so φ1 ≈ (b/2)θ/r (and φ2 ≈ −(b/2)θ/r) */
            if (fabs(th) <= 0.05 + 1e-9) {
                assert_close_rel(p1, hb * th / r, 0.1, 1e-12);
                assert_close_rel(p2, -hb * th / r, 0.1, 1e-12);
            }
        }
    }
    assert_int_equal(fs_fw_bogie_angles(&G, 3.0, &p1, &p2), -1); /* cannot close */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(hand_case),
        cmocka_unit_test(cubic_against_direct_solve),
        cmocka_unit_test(bogie_angles_close_the_links),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
