/* T18 / R10: the inverse-dynamics torques of thesis Sec. 5.2–5.3, docs/models.md F5 trajectory, fed
 * open-loop into the forward dynamics (RKN, h = 0.01 s), reproduce the
 * trajectory: < 1e-3° over 12 s (T18), and the reference's deviations
 * 7.3e-6°, 4.3e-6°, 1.3e-5° (R10, two significant digits printed). Halving
 * h must shrink the deviation by about 2⁴ (a fourth-order scheme), which
 * shows the residual is integration error and not a model mismatch. */
#include "fs_test.h"
#include "forwarder/profile.h"

static const double DEG = M_PI / 180.0;

static double replay(fs_profile_case c, double h)
{
    fs_fw_params p;
    fs_fw_params_default(&p);
    fs_profile_setup s;
    char err[160];
    if (fs_profile_setup_case(&s, &p, c, err, sizeof err))
        fail_msg("%s", err);
    fs_arm_traj tr = fs_arm_traj_standard(&s.boom, &s.stick);
    double e = -1;
    assert_int_equal(fs_profile_replay(&s, &tr, h, &e), 0);
    return e;
}

static void test_t18_r10(void **st)
{
    (void)st;
    const double r10_deg[3] = {7.3e-6, 4.3e-6, 1.3e-5};
    const double half_unit[3] = {0.05e-6, 0.05e-6, 0.05e-5};
    for (int c = 0; c < 3; c++) {
        double e = replay((fs_profile_case)c, 0.01) / DEG;
        assert_true(e < 1e-3); /* T18 */
        assert_close_abs(e, r10_deg[c], half_unit[c] + 1e-12);
    }
}

static void test_fourth_order(void **st)
{
    (void)st;
    double e1 = replay(FS_PROFILE_LOADED, 0.02), e2 = replay(FS_PROFILE_LOADED, 0.01);
    double ratio = e1 / e2;
    assert_true(ratio > 10.0 && ratio < 24.0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_t18_r10),
        cmocka_unit_test(test_fourth_order),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
