/* Trajectory planning (thesis Eq. 5.1–5.19; Eq. 5.33–5.48, docs/models.md F5) against worked
 * examples (docs/models.md F5) T11–T13, plus integration consistency (x is the integral of ẋ, ẋ of
 * ẍ) and the joint/piston-level equivalence through the cylinder geometry. */
#include "fs_test.h"
#include "forwarder/trajectory.h"

#include <string.h>

static const double DEG = M_PI / 180.0;

/* T11: stick piston 1.49 → 2.41 m, tf = 12 s: a = 0.034074 m/s²,
 * ẋ_max = 0.10222 m/s, x(3) = 1.64333 m, x(9) = 2.25667 m. The reference prints
 * 5 significant digits; the exact values are 16Δx/(3tf²), 4Δx/(3tf),
 * x0 + Δx/6 and x1 − Δx/6, checked to 1e-9 (T11's tolerance). */
static void test_t11_trapezoid(void **st)
{
    (void)st;
    fs_traj tr = {FS_TRAJ_TRAPEZOID, 1.49, 2.41, 12.0};
    double dx = 0.92, a = fs_traj_trapezoid_accel(dx, 12.0);
    assert_close_abs(a, 16.0 * dx / 432.0, 1e-12);
    assert_close_abs(a, 0.034074, 5e-7);
    assert_close_abs(fs_traj_peak_speed(&tr), 0.10222, 5e-6);
    double x, xd, xdd;
    fs_traj_eval(&tr, 3.0, &x, &xd, &xdd);
    assert_close_abs(x, 1.49 + dx / 6.0, 1e-9);
    assert_close_abs(x, 1.64333, 5e-6);
    assert_close_abs(xd, fs_traj_peak_speed(&tr), 1e-12);
    fs_traj_eval(&tr, 9.0, &x, &xd, &xdd);
    assert_close_abs(x, 2.41 - dx / 6.0, 1e-9);
    assert_close_abs(x, 2.25667, 5e-6);
    fs_traj_eval(&tr, 6.0, &x, &xd, &xdd);
    assert_close_abs(xd, 4.0 * dx / 36.0, 1e-12);
    assert_close_abs(xdd, 0.0, 0.0);
    fs_traj_eval(&tr, 1.0, NULL, NULL, &xdd);
    assert_close_abs(xdd, a, 1e-15);
    fs_traj_eval(&tr, 11.0, NULL, NULL, &xdd);
    assert_close_abs(xdd, -a, 1e-15);
    fs_traj_eval(&tr, 12.0, &x, &xd, NULL);
    assert_close_abs(x, 2.41, 1e-12);
    assert_close_abs(xd, 0.0, 1e-12);
}

/* T12: boom piston 1.38 → 2.21 m, tf = 12 s: a2 = 0.0172917, a3 = −9.6065e−4,
 * ẋ_max = 0.10375 m/s at 6 s, ẍ(0) = 0.034583 m/s². */
static void test_t12_cubic(void **st)
{
    (void)st;
    fs_traj tr = {FS_TRAJ_CUBIC, 1.38, 2.21, 12.0};
    double c[6];
    fs_traj_coeffs(&tr, c);
    assert_close_abs(c[0], 1.38, 0);
    assert_close_abs(c[1], 0.0, 0);
    assert_close_abs(c[2], 0.0172917, 5e-8);
    assert_close_abs(c[3], -9.6065e-4, 5e-9);
    double x, xd, xdd;
    fs_traj_eval(&tr, 6.0, &x, &xd, &xdd);
    assert_close_abs(xd, 0.10375, 1e-9);
    assert_close_abs(xd, fs_traj_peak_speed(&tr), 1e-12);
    assert_close_abs(xdd, 0.0, 1e-12);
    fs_traj_eval(&tr, 1e-12, NULL, NULL, &xdd);
    assert_close_abs(xdd, 0.034583, 5e-7);
    assert_close_abs(xdd, 6.0 * 0.83 / 144.0, 1e-9);
    /* The polynomial coefficients reproduce the evaluated curve. */
    for (int i = 1; i < 12; i++) {
        double t = i, p = c[0] + t * (c[1] + t * (c[2] + t * c[3]));
        fs_traj_eval(&tr, t, &x, NULL, NULL);
        assert_close_abs(x, p, 1e-12);
    }
}

/* T13: quintic swing 0 → 90°, tf = 12 s: ẋ_max = 14.0625 °/s at 6 s;
 * |ẍ|max = 3.608 °/s² at 2.536 s and 9.464 s; ẍ(0) = ẍ(tf) = 0. */
static void test_t13_quintic(void **st)
{
    (void)st;
    fs_traj tr = {FS_TRAJ_QUINTIC, 0.0, 90.0 * DEG, 12.0};
    double x, xd, xdd;
    fs_traj_eval(&tr, 6.0, &x, &xd, &xdd);
    assert_close_abs(xd / DEG, 14.0625, 1e-9);
    assert_close_abs(x / DEG, 45.0, 1e-9);
    double ts[2] = {12.0 * (0.5 - sqrt(3.0) / 6.0), 12.0 * (0.5 + sqrt(3.0) / 6.0)};
    assert_close_abs(ts[0], 2.536, 5e-4);
    assert_close_abs(ts[1], 9.464, 5e-4);
    for (int k = 0; k < 2; k++) {
        fs_traj_eval(&tr, ts[k], NULL, NULL, &xdd);
        assert_close_abs(fabs(xdd) / DEG, 3.608, 5e-4);
        assert_close_rel(fabs(xdd), fs_traj_peak_accel(&tr), 1e-9, 1e-9);
    }
    /* No sample exceeds the analytic peak. */
    for (int i = 0; i <= 1200; i++) {
        fs_traj_eval(&tr, i * 0.01, NULL, &xd, &xdd);
        assert_true(fabs(xdd) <= fs_traj_peak_accel(&tr) * (1 + 1e-12));
        assert_true(fabs(xd) <= fs_traj_peak_speed(&tr) * (1 + 1e-12));
    }
    fs_traj_eval(&tr, 1e-12, NULL, NULL, &xdd);
    assert_close_abs(xdd, 0.0, 1e-9);
    fs_traj_eval(&tr, 12.0 - 1e-12, NULL, NULL, &xdd);
    assert_close_abs(xdd, 0.0, 1e-9);
}

/* For every kind, x(t) − x(0) equals the midpoint-rule integral of ẋ, and ẋ
 * that of ẍ, to the rule's accuracy (the midpoint rule also copes with the
 * cubic's acceleration jump at the ends); the profile ends at rest. */
static void test_integrals(void **st)
{
    (void)st;
    for (int k = 0; k < 3; k++) {
        fs_traj tr = {(fs_traj_kind)k, -0.3, 1.1, 7.0};
        int n = 7000;
        double h = tr.tf / n, ix = 0, iv = 0, v, a;
        for (int i = 0; i < n; i++) {
            fs_traj_eval(&tr, (i + 0.5) * h, NULL, &v, &a);
            ix += h * v;
            iv += h * a;
            if (i + 1 == n / 2) {
                double x_half, v_half;
                fs_traj_eval(&tr, (i + 1) * h, &x_half, &v_half, NULL);
                assert_close_abs(x_half - tr.x0, ix, 1e-7);
                assert_close_abs(v_half, iv, 1e-7);
            }
        }
        assert_close_abs(ix, tr.x1 - tr.x0, 1e-7);
        assert_close_abs(iv, 0.0, 1e-7);
        double x, xd;
        fs_traj_eval(&tr, 100.0, &x, &xd, NULL);
        assert_close_abs(x, tr.x1, 0);
        assert_close_abs(xd, 0, 0);
        fs_traj_kind back;
        assert_int_equal(fs_traj_kind_parse(fs_traj_kind_name(tr.kind), &back), 0);
        assert_int_equal(back, tr.kind);
    }
    fs_traj_kind dummy;
    assert_int_equal(fs_traj_kind_parse("septic", &dummy), -1);
}

/* thesis Sec. 5.2–5.3, docs/models.md F5 standard trajectory: the joint angles at t = 0, 6, 12 s of
 * R5: (0°, −13.134°, −134.811°), (45°, 31.550°, −104.644°), (90°, 82.917°, −70.403°); peak piston
 * speeds 0.12969 (boom) and 0.14375 (stick) m/s and swing rate 0.24544 rad/s at 6 s. */
static void test_standard_trajectory(void **st)
{
    (void)st;
    fs_cylinder b = fs_cylinder_boom_default(50 * DEG), s = fs_cylinder_stick_default();
    fs_arm_traj tr = fs_arm_traj_standard(&b, &s);
    char err[128];
    fs_swing_motor m = fs_swing_motor_default();
    assert_int_equal(fs_arm_traj_check(&tr, &m, err, sizeof err), 0);
    const double want[3][3] = {
        {0, -13.134, -134.811}, {45, 31.550, -104.644}, {90, 82.917, -70.403}};
    for (int k = 0; k < 3; k++) {
        fs_arm_sample smp;
        assert_int_equal(fs_arm_traj_eval(&tr, 6.0 * k, &smp), 0);
        for (int j = 0; j < 3; j++)
            assert_close_abs(smp.q[j] / DEG, want[k][j], 0.0005);
        if (k == 1) {
            assert_close_abs(smp.xd[0], 0.12969, 5e-6);
            assert_close_abs(smp.xd[1], 0.14375, 5e-6);
            assert_close_abs(smp.qd[0], 0.24544, 5e-6);
        }
    }
    /* Joint-level replanning of the same end points is a different curve
     * in between but meets the same ends; its piston values follow the
     * geometry exactly. */
    fs_arm_traj jt = tr;
    jt.piston_level = 0;
    for (int i = 1; i < 3; i++) {
        const fs_cylinder *c = i == 1 ? &b : &s;
        jt.start[i] = fs_cylinder_angle(c, tr.start[i]);
        jt.end[i] = fs_cylinder_angle(c, tr.end[i]);
    }
    assert_int_equal(fs_arm_traj_check(&jt, &m, err, sizeof err), 0);
    fs_arm_sample a, p;
    fs_arm_traj_eval(&jt, 12.0, &a);
    fs_arm_traj_eval(&tr, 12.0, &p);
    for (int i = 0; i < 2; i++)
        assert_close_abs(a.x[i], p.x[i], 1e-12);
    fs_arm_traj_eval(&jt, 4.0, &a);
    double h = 1e-4;
    fs_arm_sample ap, am;
    fs_arm_traj_eval(&jt, 4.0 + h, &ap);
    fs_arm_traj_eval(&jt, 4.0 - h, &am);
    for (int i = 0; i < 2; i++) {
        assert_close_abs(a.xd[i], (ap.x[i] - am.x[i]) / (2 * h), 1e-8);
        assert_close_abs(a.xdd[i], (ap.xd[i] - am.xd[i]) / (2 * h), 1e-7);
    }
    /* Out of stroke or non-finite end points are rejected with a reason. */
    fs_arm_traj bad = tr;
    bad.end[2] = 2.5;
    assert_int_equal(fs_arm_traj_check(&bad, &m, err, sizeof err), -1);
    assert_non_null(strstr(err, "stick"));
    bad = tr;
    bad.end[0] = 100 * DEG;
    assert_int_equal(fs_arm_traj_check(&bad, &m, err, sizeof err), -1);
    assert_non_null(strstr(err, "swing"));
    bad = tr;
    bad.tf = NAN;
    assert_int_equal(fs_arm_traj_check(&bad, &m, err, sizeof err), -1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_t11_trapezoid),       cmocka_unit_test(test_t12_cubic),
        cmocka_unit_test(test_t13_quintic),         cmocka_unit_test(test_integrals),
        cmocka_unit_test(test_standard_trajectory),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
