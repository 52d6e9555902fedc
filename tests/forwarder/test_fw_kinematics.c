/* test_fw_kinematics.c — crane kinematics: cylinder geometry and joint limits
 * (thesis Fig. 5.11, Eq. 5.66–5.73; Fig. 5.12, Eq. 5.74–5.79, docs/models.md F4), IK ∘ FK round
 * trip (T22), singularity scan and Jacobian (T23), grapple point (thesis Sec. 2.2.3–2.2.7,
 * docs/models.md F1). */
#include "fs_test.h"

#include "fw_thesis_ground.h"

#include "forwarder/fw_kinematics.h"

#define D2R (M_PI / 180.0)

static fs_fw_params defaults(void)
{
    fs_fw_params p;
    char err[128];
    fs_fw_params_default(&p);
    thesis_ground(&p);
    p.variant = FS_FW_3DOF;
    assert_int_equal(fs_fw_params_finalize(&p, err, sizeof err), 0);
    return p;
}

static void cylinder_limits(void **s)
{
    (void)s;
    fs_fw_params p = defaults();
    double lo[3], hi[3];
    fs_fw_joint_limits(&p, lo, hi);
    /* thesis Fig. 5.11, Eq. 5.66–5.73, docs/models.md F4: q3 ≈ −134.81° … −70.40°; thesis
     * Fig. 5.12, Eq. 5.74–5.79, docs/models.md F4 with δ = 50°: q2 ∈ [−13.13°, 82.91°]. */
    assert_close_abs(lo[2] / D2R, -134.81, 5e-3);
    assert_close_abs(hi[2] / D2R, -70.40, 5e-3);
    assert_close_abs(lo[1] / D2R, -13.13, 5e-3);
    assert_close_abs(hi[1] / D2R, 82.917, 5e-4); /* thesis Fig. 5.12, Eq. 5.74–5.79, docs/models.md
                                                    F4 truncates to 82.91; R5: 82.917 */
    assert_close_abs(lo[0] / D2R, -131.21, 1e-12);
    /* Piston <-> joint round trip, and ∂x/∂q against a central difference. */
    for (double q = lo[2]; q <= hi[2]; q += 0.05) {
        fs_fw_piston a = fs_fw_stick_piston(&p, q);
        double o[3];
        assert_int_equal(fs_fw_stick_from_piston(&p, a.x, 0.3, 0.0, o), 0);
        assert_close_abs(o[0], q, 1e-12);
        assert_close_abs(o[1], 0.3 / a.dxdq, 1e-12); /* q̇ = ẋ / (∂x/∂q) */
        double fd =
            (fs_fw_stick_piston(&p, q + 1e-6).x - fs_fw_stick_piston(&p, q - 1e-6).x) / 2e-6;
        assert_close_rel(a.dxdq, fd, 1e-8, 1e-3);
    }
    for (double q = lo[1]; q <= hi[1]; q += 0.05) {
        fs_fw_piston a = fs_fw_boom_piston(&p, q);
        double o[3];
        assert_int_equal(fs_fw_boom_from_piston(&p, a.x, 0.0, 0.0, o), 0);
        assert_close_abs(o[0], q, 1e-12);
    }
    /* Piston acceleration -> joint acceleration: ẍ = ∂²x/∂q² q̇² + ∂x/∂q q̈. */
    double q = 0.5, qd = 0.2, qdd = -0.1, h = 1e-4; /* inside the boom range */
    double x0 = fs_fw_boom_piston(&p, q).x, xp = fs_fw_boom_piston(&p, q + h).x,
           xm = fs_fw_boom_piston(&p, q - h).x;
    double d1 = (xp - xm) / (2 * h), d2 = (xp - 2 * x0 + xm) / (h * h);
    double o[3];
    assert_int_equal(fs_fw_boom_from_piston(&p, x0, d1 * qd, d2 * qd * qd + d1 * qdd, o), 0);
    assert_close_abs(o[1], qd, 1e-9);
    assert_close_abs(o[2], qdd, 1e-5);
}

static void t22_ik_roundtrip(void **s)
{
    (void)s;
    fs_fw_params p = defaults();
    double lo[3], hi[3];
    fs_fw_joint_limits(&p, lo, hi);
    int n = 0;
    for (int i = 0; i <= 10; i++)
        for (int j = 0; j <= 10; j++)
            for (int k = 0; k <= 10; k++) {
                double q[3] = {lo[0] + (hi[0] - lo[0]) * i / 10, lo[1] + (hi[1] - lo[1]) * j / 10,
                               lo[2] + (hi[2] - lo[2]) * k / 10};
                double x[3], r[3];
                fs_fw_tip_position(&p, q, x);
                assert_int_equal(fs_fw_inverse_kinematics(&p, x, r), 0);
                for (int a = 0; a < 3; a++)
                    assert_close_abs(r[a], q[a], 1e-9);
                assert_true(r[2] < 0);
                n++;
            }
    assert_int_equal(n, 1331);
    /* Out of reach. */
    double far[3] = {20, 0, 0}, r[3];
    assert_int_equal(fs_fw_inverse_kinematics(&p, far, r), -1);
}

static void t23_singularities_and_jacobian(void **s)
{
    (void)s;
    fs_fw_params p = defaults();
    double lo[3], hi[3];
    fs_fw_joint_limits(&p, lo, hi);
    double min_axis = INFINITY, min_s3 = INFINITY;
    for (int j = 0; j <= 100; j++)
        for (int k = 0; k <= 100; k++) {
            double q[3] = {0.3, lo[1] + (hi[1] - lo[1]) * j / 100,
                           lo[2] + (hi[2] - lo[2]) * k / 100};
            double s3, ax;
            fs_fw_singularity_margins(&p, q, &s3, &ax);
            min_axis = fmin(min_axis, ax);
            min_s3 = fmin(min_s3, s3);
            assert_true(fabs(fs_fw_tip_jacobian_det(&p, q)) > 0.0);
        }
    /* Spec T23: tip at least 0.58 m from the swing axis; stick never straight. */
    if (!(min_axis >= 0.575 && min_axis < 0.60)) /* documented: "at least 0.58 m" (rounded) */
        fail_msg("closest approach to the swing axis %g m", min_axis);
    assert_close_abs(min_s3, sin(134.81 * D2R), 1e-3); /* folded end: far from s3 = 0 */
    /* J against finite differences of FK, and det J against the 3x3 determinant. */
    double q[3] = {0.4, 0.3, -1.7}, J[9], xp[3], xm[3];
    fs_fw_tip_jacobian(&p, q, J);
    for (int c = 0; c < 3; c++) {
        double a[3] = {q[0], q[1], q[2]}, b[3] = {q[0], q[1], q[2]};
        a[c] += 1e-6, b[c] -= 1e-6;
        fs_fw_tip_position(&p, a, xp);
        fs_fw_tip_position(&p, b, xm);
        for (int r = 0; r < 3; r++)
            assert_close_abs(J[3 * r + c], (xp[r] - xm[r]) / 2e-6, 1e-7);
    }
    double det = J[0] * (J[4] * J[8] - J[5] * J[7]) - J[1] * (J[3] * J[8] - J[5] * J[6]) +
                 J[2] * (J[3] * J[7] - J[4] * J[6]);
    assert_close_rel(fabs(fs_fw_tip_jacobian_det(&p, q)), fabs(det), 1e-12, 1e-9);
    /* Grapple 2.24 m below the stick tip at q = (0, 0, 0, −90°, 0). */
    double q5[5] = {0, 0, 0, -90 * D2R, 0}, g6[3], tip[3];
    fs_fw_grapple_position(&p, q5, g6);
    fs_fw_tip_position(&p, q5, tip);
    assert_close_abs(g6[0] - tip[0], 0, 1e-12);
    assert_close_abs(g6[2] - tip[2], -2.24, 1e-12);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(cylinder_limits),
        cmocka_unit_test(t22_ik_roundtrip),
        cmocka_unit_test(t23_singularities_and_jacobian),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
