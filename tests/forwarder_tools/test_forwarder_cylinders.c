/* Cylinder and swing-motor geometry (thesis Fig. 5.11, Eq. 5.66–5.73; Eq. 5.51, 5.65, 5.82,
 * docs/models.md F4) against the documented limit angles, and against independent computations:
 * finite differences for the moment arm and the piston acceleration, the round trip piston ↔ joint,
 * and virtual work (f·ẋ = τ·q̇). */
#include "fs_test.h"
#include "forwarder/cylinders.h"

static const double DEG = M_PI / 180.0;

/* Spec thesis Fig. 5.11, Eq. 5.66–5.73, docs/models.md F4: x_s = 1.49 m → α_s = 47.69°, q3 =
 * −134.81°; 2.41 m → 112.10°, −70.40°. The reference values have two decimals, so the tolerance is
 * half a unit of the last digit. */
static void test_stick_limits(void **st)
{
    (void)st;
    fs_cylinder s = fs_cylinder_stick_default();
    assert_int_equal(fs_cylinder_check(&s), 0);
    assert_close_abs(fs_cylinder_q_min(&s) / DEG, -134.81, 0.005);
    assert_close_abs(fs_cylinder_q_max(&s) / DEG, -70.40, 0.005);
    assert_close_abs((fs_cylinder_q_min(&s) + s.offset) / DEG, 47.69, 0.005);
    assert_close_abs((fs_cylinder_q_max(&s) + s.offset) / DEG, 112.10, 0.005);
    /* R5: the same limits to three decimals at t = 0 and t_f. */
    assert_close_abs(fs_cylinder_q_min(&s) / DEG, -134.811, 0.0005);
    assert_close_abs(fs_cylinder_q_max(&s) / DEG, -70.403, 0.0005);
}

/* Spec thesis Fig. 5.12, Eq. 5.74–5.79, docs/models.md F4: x_b = 1.38 → α_b = 37.18°, 2.21 →
 * 133.22°; q2 ∈ [−13.13°, 82.91°] for δ = 50° (R5: −13.134°, 82.917°; thesis Fig. 5.12,
 * Eq. 5.74–5.79, docs/models.md F4 "82.91" is truncated). */
static void test_boom_limits(void **st)
{
    (void)st;
    fs_cylinder b = fs_cylinder_boom_default(FS_BOOM_DELTA_DEG_DEFAULT * DEG);
    assert_int_equal(fs_cylinder_check(&b), 0);
    /* thesis Fig. 5.12, Eq. 5.74–5.79, docs/models.md F4 truncates rather than rounds (133.2268° is
     * printed 133.22°), so these two get one unit of the last digit. */
    assert_close_abs((fs_cylinder_q_min(&b) + b.offset) / DEG, 37.18, 0.01);
    assert_close_abs((fs_cylinder_q_max(&b) + b.offset) / DEG, 133.22, 0.01);
    assert_close_abs(fs_cylinder_q_min(&b) / DEG, -13.134, 0.0005);
    assert_close_abs(fs_cylinder_q_max(&b) / DEG, 82.917, 0.0005);
    /* The q2 range moves rigidly with δ. */
    fs_cylinder b40 = fs_cylinder_boom_default(40.0 * DEG);
    assert_close_abs(fs_cylinder_q_min(&b40) - fs_cylinder_q_min(&b), 10.0 * DEG, 1e-12);
}

/* The DEFAULT areas (thesis Sec. 5.2.1–5.3.1, Table 5.1, docs/models.md F2): boom 0.01449 m², stick
 * 0.00976 m². */
static void test_default_areas(void **st)
{
    (void)st;
    fs_cylinder b = fs_cylinder_boom_default(50 * DEG), s = fs_cylinder_stick_default();
    assert_close_abs(b.area, 0.01449, 5e-6);
    assert_close_abs(s.area, 0.00976, 5e-6);
}

static void test_round_trip_and_arm(void **st)
{
    (void)st;
    fs_cylinder cyl[2] = {fs_cylinder_stick_default(), fs_cylinder_boom_default(50 * DEG)};
    for (int k = 0; k < 2; k++) {
        const fs_cylinder *c = &cyl[k];
        for (int i = 0; i <= 20; i++) {
            double x = c->x_min + (c->x_max - c->x_min) * i / 20.0;
            double q = fs_cylinder_angle(c, x);
            assert_close_abs(fs_cylinder_length(c, q), x, 1e-12);
            /* moment arm = central difference of x(q) */
            double h = 1e-6;
            double fd = (fs_cylinder_length(c, q + h) - fs_cylinder_length(c, q - h)) / (2 * h);
            assert_close_rel(fs_cylinder_arm(c, q), fd, 1e-8, 1e-3);
            assert_true(fs_cylinder_arm(c, q) > 0);
        }
    }
}

/* ẍ from the closed form vs a second difference of x(q(t)) along a smooth
 * joint motion, and the piston → joint conversion as its exact inverse. */
static void test_accel_and_inverse(void **st)
{
    (void)st;
    fs_cylinder cyl[2] = {fs_cylinder_stick_default(), fs_cylinder_boom_default(50 * DEG)};
    for (int k = 0; k < 2; k++) {
        const fs_cylinder *c = &cyl[k];
        double qm = 0.5 * (fs_cylinder_q_min(c) + fs_cylinder_q_max(c));
        for (int i = 0; i < 7; i++) {
            double t = 0.3 * i, w = 0.9, A = 0.3;
            /* q(t) = qm + A sin(w t) */
            double q = qm + A * sin(w * t), qd = A * w * cos(w * t), qdd = -A * w * w * sin(w * t);
            double h = 1e-4;
            double xp = fs_cylinder_length(c, qm + A * sin(w * (t + h)));
            double x0 = fs_cylinder_length(c, q);
            double xm = fs_cylinder_length(c, qm + A * sin(w * (t - h)));
            double xdd = fs_cylinder_accel(c, q, qd, qdd);
            assert_close_abs(xdd, (xp - 2 * x0 + xm) / (h * h), 1e-6);
            assert_close_abs(fs_cylinder_speed(c, q, qd), (xp - xm) / (2 * h), 1e-8);
            double q2, qd2, qdd2;
            assert_int_equal(
                fs_cylinder_to_joint(c, x0, fs_cylinder_speed(c, q, qd), xdd, &q2, &qd2, &qdd2), 0);
            assert_close_abs(q2, q, 1e-12);
            assert_close_abs(qd2, qd, 1e-12);
            assert_close_abs(qdd2, qdd, 1e-10);
        }
        assert_int_equal(fs_cylinder_to_joint(c, c->l1 + c->l2 + 0.1, 0, 0, NULL, NULL, NULL), -1);
        assert_true(isnan(fs_cylinder_angle(c, 0.0)));
    }
}

/* The cylinder triangle written here from the thesis's dimensions (Table 5.1,
 * Fig. 5.11/5.12): x(q) = √(l1² + l2² − 2 l1 l2 cos α), α = q + offset, with
 * offset = δ + ψ_b (boom) or π + ψ_s (stick). The model's length, lever arm,
 * piston speed and force are checked against this geometry and its central
 * finite differences (h = 1e-6 rad: truncation ~1e-12, round-off ~1e-10),
 * not against each other. */
static double x_by_hand(double l1, double l2, double offset, double q)
{
    return sqrt(l1 * l1 + l2 * l2 - 2 * l1 * l2 * cos(q + offset));
}

static void test_force_torque_power(void **st)
{
    (void)st;
    const struct {
        fs_cylinder c;
        double l1, l2, offset, q;
    } cases[] = {
        {fs_cylinder_boom_default(50 * DEG), 0.563, 1.786, (50 + 0.31) * DEG, 0.4},
        {fs_cylinder_stick_default(), 1.934, 0.884, M_PI + 2.5 * DEG, -1.6},
    };
    for (int k = 0; k < 2; k++) {
        const fs_cylinder *c = &cases[k].c;
        const double l1 = cases[k].l1, l2 = cases[k].l2, off = cases[k].offset, q = cases[k].q;
        const double h = 1e-6, qd = 0.13, tau = 110341.0;
        const double x = x_by_hand(l1, l2, off, q);
        const double dxdq =
            (x_by_hand(l1, l2, off, q + h) - x_by_hand(l1, l2, off, q - h)) / (2 * h);
        assert_close_rel(fs_cylinder_length(c, q), x, 1e-12, 1);
        assert_close_rel(fs_cylinder_speed(c, q, qd), dxdq * qd, 1e-8, 1e-12);
        /* virtual work: τ q̇ = f ẋ = f (dx/dq) q̇ */
        assert_close_rel(fs_cylinder_force(c, q, tau), tau / dxdq, 1e-8, 1e-12);
        assert_close_rel(fs_cylinder_torque(c, q, tau / dxdq), tau, 1e-8, 1e-12);
        /* hydraulic power p·Q is the mechanical power f·ẋ */
        const double f = tau / dxdq;
        assert_close_rel(fs_cylinder_pressure(c, f) * fs_cylinder_flow(c, dxdq * qd), tau * qd,
                         1e-8, 1e-12);
    }
}

/* Swing motor: R5b peak swing flow 93.6 L/min at the peak rate 0.24544 rad/s;
 * the hydraulic power Δp·Q equals the mechanical power τ·q̇1; inverses. */
static void test_swing_motor(void **st)
{
    (void)st;
    fs_swing_motor m = fs_swing_motor_default();
    double qd = 0.24544;
    assert_close_abs(fs_swing_motor_flow(&m, qd) * 60000.0, 93.6, 0.05);
    double tau = 29286.0;
    double dp = fs_swing_motor_pressure(&m, tau);
    assert_close_rel(dp * fs_swing_motor_flow(&m, qd), tau * qd, 1e-14, 1);
    assert_close_rel(fs_swing_motor_torque_of_pressure(&m, dp), tau, 1e-14, 1);
    assert_close_rel(fs_swing_motor_rate_of_flow(&m, fs_swing_motor_flow(&m, qd)), qd, 1e-14, 1);
    assert_close_rel(fs_swing_motor_shaft_torque(&m, tau), tau / 221.778, 1e-15, 1);
    assert_close_abs(m.q_min / DEG, -131.21, 1e-12);
    assert_close_abs(m.q_max / DEG, 94.54, 1e-12);
}

static void test_check_rejects(void **st)
{
    (void)st;
    fs_cylinder c = fs_cylinder_stick_default();
    c.x_max = 3.0; /* beyond l1 + l2 = 2.818 */
    assert_int_equal(fs_cylinder_check(&c), -1);
    c = fs_cylinder_stick_default();
    c.area = NAN;
    assert_int_equal(fs_cylinder_check(&c), -1);
    c = fs_cylinder_stick_default();
    c.x_min = c.x_max;
    assert_int_equal(fs_cylinder_check(&c), -1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_stick_limits),      cmocka_unit_test(test_boom_limits),
        cmocka_unit_test(test_default_areas),     cmocka_unit_test(test_round_trip_and_arm),
        cmocka_unit_test(test_accel_and_inverse), cmocka_unit_test(test_force_torque_power),
        cmocka_unit_test(test_swing_motor),       cmocka_unit_test(test_check_rejects),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
