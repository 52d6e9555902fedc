/* Inverse-dynamics profiles and valve sizing of thesis Sec. 5.2–5.3, docs/models.md F5 test
 * trajectory: R5 and R5b (reference values of docs/models.md F7 / forwarder_reference.out, which
 * prints most of them rounded to integers: tolerance half a unit of the last
 * printed digit) and the thesis's qualitative statements T14–T17. */
#include "fs_test.h"
#include "forwarder/profile.h"

#include <string.h>

#define N_SAMPLES 1201 /* the reference samples 12 s at 0.01 s */

typedef struct {
    fs_profile_setup setup;
    fs_arm_traj traj;
    fs_profile_summary sum;
} run_t;

static void run_case(run_t *r, fs_profile_case c, int check_valves, double p_op_bar)
{
    fs_fw_params p;
    fs_fw_params_default(&p);
    p.check_valves = check_valves;
    p.p_supply = p_op_bar * FS_BAR;
    char err[160] = "";
    int rc = fs_profile_setup_case(&r->setup, &p, c, err, sizeof err);
    if (rc)
        fail_msg("setup: %s", err);
    r->traj = fs_arm_traj_standard(&r->setup.boom, &r->setup.stick);
    assert_int_equal(fs_profile_run(&r->setup, &r->traj, N_SAMPLES, NULL, &r->sum), 0);
    assert_int_equal(r->sum.n, N_SAMPLES);
}

/* R5 line of forwarder_reference.out: integers, so ±0.5 (+ a hair). */
#define ROUNDED(got, want) assert_close_abs(got, want, 0.5 + 1e-6)

static void check_r5(const fs_profile_summary *s, const double w[12], double vtip, double ptot)
{
    ROUNDED(s->tau_min[0], w[0]);
    ROUNDED(s->tau_max[0], w[1]);
    ROUNDED(s->tau_min[1], w[2]);
    ROUNDED(s->tau_max[1], w[3]);
    ROUNDED(s->tau_min[2], w[4]);
    ROUNDED(s->tau_max[2], w[5]);
    ROUNDED(s->force_min[0], w[6]);
    ROUNDED(s->force_max[0], w[7]);
    ROUNDED(s->force_min[1], w[8]);
    ROUNDED(s->force_max[1], w[9]);
    assert_close_abs(s->tip_speed_max, vtip, 0.0005 + 1e-9);
    ROUNDED(s->power_total_max, ptot);
}

static void test_r5_no_load(void **st)
{
    (void)st;
    run_t r;
    run_case(&r, FS_PROFILE_NO_LOAD, 0, 250);
    const double w[12] = {-782, 685, 7166, 28650, -4151, 5035, 21439, 57800, -4892, 7623};
    check_r5(&r.sum, w, 2.315, 6717);
}

static void test_r5_loaded(void **st)
{
    (void)st;
    run_t r;
    run_case(&r, FS_PROFILE_LOADED, 0, 250);
    const double w[12] = {-4870, 4334, 31381, 110341, -56893, 65762, 71273, 231582, -67049, 100049};
    check_r5(&r.sum, w, 2.315, 32964);
    /* Spec docs/models.md F7: τ_s −56 893 at t = 0 and +65 762 at t_f; f_b,max at t ≈ 8.5 s. */
    ROUNDED(r.sum.first.tau[2], -56893);
    ROUNDED(r.sum.last.tau[2], 65762);
    assert_close_abs(r.sum.t_force_max[0], 8.5, 0.05 + 1e-9);
}

static void test_r5_tilted(void **st)
{
    (void)st;
    run_t r;
    run_case(&r, FS_PROFILE_TILTED, 0, 250);
    const double w[12] = {-1753, 29286, 29488, 100399, -53462, 63469, 66975, 191054, -63006, 86523};
    check_r5(&r.sum, w, 2.315, 37258);
    /* Spec docs/models.md F7: τ_sw = 12 051 at t = 0 and 0 at t_f (arm points uphill at 90°). */
    ROUNDED(r.sum.first.tau[0], 12051);
    assert_close_abs(r.sum.last.tau[0], 0.0, 0.5);
}

/* R5, all cases: peak piston speeds 0.12969 / 0.14375 m/s and swing rate
 * 0.24544 rad/s at 6 s; tip speed peak 2.315 m/s at t ≈ 7.2 s. And T15: the
 * tip speed does not depend on load or tilt (1e-12). */
static void test_r5_kinematics_t15(void **st)
{
    (void)st;
    static run_t r[3];
    for (int c = 0; c < 3; c++)
        run_case(&r[c], (fs_profile_case)c, 0, 250);
    for (int c = 0; c < 3; c++) {
        assert_close_abs(r[c].sum.xd_abs_max[0], 0.12969, 5e-6);
        assert_close_abs(r[c].sum.xd_abs_max[1], 0.14375, 5e-6);
        assert_close_abs(r[c].sum.qd_abs_max[0], 0.24544, 5e-6);
        assert_close_abs(r[c].sum.t_tip_speed_max, 7.2, 0.05 + 1e-9);
        /* T15: peak ≈ 2.3 m/s ± 10 % */
        assert_close_rel(r[c].sum.tip_speed_max, 2.3, 0.10, 1);
    }
    fs_profile_row a, b;
    for (int k = 0; k <= 120; k++) {
        double t = 0.1 * k;
        fs_profile_eval(&r[0].setup, &r[0].traj, t, &a);
        for (int c = 1; c < 3; c++) {
            fs_profile_eval(&r[c].setup, &r[c].traj, t, &b);
            assert_close_rel(b.tip_speed, a.tip_speed, 1e-12, 1e-12);
        }
    }
}

/* T14: the stick torque goes from negative to positive (the stick passes the
 * vertical), the boom torque never changes sign, the swing torque is 0 at
 * both ends on a level base and not at t = 0 when tilted, and the boom torque
 * is much larger than the stick torque. */
static void test_t14_torque_shapes(void **st)
{
    (void)st;
    for (int c = 0; c < 3; c++) {
        run_t r;
        run_case(&r, (fs_profile_case)c, 0, 250);
        const fs_profile_summary *s = &r.sum;
        assert_true(s->first.tau[2] < 0 && s->last.tau[2] > 0);
        assert_true(s->tau_min[1] > 0); /* boom: one sign throughout */
        double bmax = fmax(fabs(s->tau_min[1]), fabs(s->tau_max[1]));
        double smax = fmax(fabs(s->tau_min[2]), fabs(s->tau_max[2]));
        assert_true(bmax > 1.5 * smax);
        if (c == FS_PROFILE_TILTED) {
            assert_true(fabs(s->first.tau[0]) > 1000.0);
        } else {
            /* At rest on a level base the swing carries no gravity load. */
            assert_close_abs(s->first.tau[0], 0.0, 1e-6);
            assert_close_abs(s->last.tau[0], 0.0, 1e-6);
        }
    }
}

/* T16: total power with no load ≪ loaded (Set A: 6.7 vs 33.0 kW; tilted 37.3). */
static void test_t16_power(void **st)
{
    (void)st;
    run_t r0, r1, r2;
    run_case(&r0, FS_PROFILE_NO_LOAD, 0, 250);
    run_case(&r1, FS_PROFILE_LOADED, 0, 250);
    run_case(&r2, FS_PROFILE_TILTED, 0, 250);
    assert_true(3.0 * r0.sum.power_total_max < r1.sum.power_total_max);
    assert_true(r1.sum.power_total_max < r2.sum.power_total_max);
    /* Virtual work against the geometry, not against the model's own
     * products: the piston lengths x(q) = √(l1² + l2² − 2 l1 l2 cos(q + offset))
     * written here from Table 5.1 (boom: 0.563, 1.786 m, δ + ψ_b = 50.31°;
     * stick: 1.934, 0.884 m, π + 2.5°), differentiated along the trajectory by
     * central differences in time (h = 1e-5 s: error ~1e-9 relative), give
     * ẋ; the model's piston force f must do the joint's work, f ẋ = τ q̇, and
     * its flow must be A ẋ. Every 10th sample of the loaded case. */
    const double l1[2] = {0.563, 1.934}, l2[2] = {1.786, 0.884};
    const double off[2] = {(50 + 0.31) * M_PI / 180, M_PI + 2.5 * M_PI / 180};
    for (int k = 1; k < 120; k++) {
        fs_profile_row row, rp, rm;
        const double t = 0.1 * k, h = 1e-5;
        fs_profile_eval(&r1.setup, &r1.traj, t, &row);
        fs_profile_eval(&r1.setup, &r1.traj, t + h, &rp);
        fs_profile_eval(&r1.setup, &r1.traj, t - h, &rm);
        for (int i = 0; i < 2; i++) {
            const int j = i + 1; /* joint index of boom, stick */
            double xp =
                sqrt(l1[i] * l1[i] + l2[i] * l2[i] - 2 * l1[i] * l2[i] * cos(rp.m.q[j] + off[i]));
            double xm =
                sqrt(l1[i] * l1[i] + l2[i] * l2[i] - 2 * l1[i] * l2[i] * cos(rm.m.q[j] + off[i]));
            const double xd = (xp - xm) / (2 * h);
            assert_close_rel(row.force[i] * xd, row.tau[j] * row.m.qd[j], 1e-6, 1.0);
            const double area = i == 0 ? r1.setup.boom.area : r1.setup.stick.area;
            assert_close_rel(row.flow[j], area * xd, 1e-6, 1e-9);
        }
    }
}

/* R5b: peak flows boom 112.8, stick 84.2, swing 93.6 L/min, total 290.5;
 * loaded max |Δp_b| = 159.8 bar, |Δp_s| = 102.5 bar; tilted |Δp_sw| = 46.1 bar;
 * minimum boom margin (loaded) 61.2 L/min, 56.3 with check valves; at
 * P_op = 207 bar 21.1 (14.8). */
static void test_r5b_flows_pressures_margins(void **st)
{
    (void)st;
    run_t r;
    run_case(&r, FS_PROFILE_LOADED, 0, 250);
    const double L = FS_LPM;
    assert_close_abs(r.sum.flow_abs_max[1] / L, 112.8, 0.05 + 1e-9);
    assert_close_abs(r.sum.flow_abs_max[2] / L, 84.2, 0.05 + 1e-9);
    assert_close_abs(r.sum.flow_abs_max[0] / L, 93.6, 0.05 + 1e-9);
    assert_close_abs(r.sum.flow_total_max / L, 290.5, 0.05 + 1e-9);
    assert_close_abs(r.sum.dp_abs_max[1] / FS_BAR, 159.8, 0.05 + 1e-9);
    assert_close_abs(r.sum.dp_abs_max[2] / FS_BAR, 102.5, 0.05 + 1e-9);
    assert_close_abs(r.sum.valve[1].min_margin / L, 61.2, 0.05 + 1e-9);
    assert_true(r.sum.valve[1].adequate);

    run_case(&r, FS_PROFILE_LOADED, 1, 250);
    assert_close_abs(r.sum.valve[1].min_margin / L, 56.3, 0.05 + 1e-9);
    run_case(&r, FS_PROFILE_LOADED, 0, 207);
    assert_close_abs(r.sum.valve[1].min_margin / L, 21.1, 0.05 + 1e-9);
    run_case(&r, FS_PROFILE_LOADED, 1, 207);
    assert_close_abs(r.sum.valve[1].min_margin / L, 14.8, 0.05 + 1e-9);

    run_case(&r, FS_PROFILE_TILTED, 0, 250);
    assert_close_abs(r.sum.dp_abs_max[0] / FS_BAR, 46.1, 0.05 + 1e-9);
}

/* T17: with c = 16.41, k = 61 and the DEFAULT P_op, areas and δ every
 * |Q|–Δp_v curve lies below Q = c√Δp_v, with and without check valves, in all
 * three cases; the check valves change little (2(Q/61)² ≈ 6.9 bar at
 * 113 L/min). And a valve that is too small is found inadequate. */
static void test_t17_valve_verdict(void **st)
{
    (void)st;
    for (int cv = 0; cv < 2; cv++)
        for (int c = 0; c < 3; c++) {
            run_t r;
            run_case(&r, (fs_profile_case)c, cv, 250);
            for (int i = 0; i < 3; i++) {
                assert_true(r.sum.valve[i].adequate);
                assert_true(r.sum.valve[i].min_margin > 0);
            }
        }
    fs_valve_spec v = fs_valve_spec_default();
    double without = fs_valve_dp(&v, 100 * FS_BAR, 113 * FS_LPM);
    v.check_valves = 1;
    double with = fs_valve_dp(&v, 100 * FS_BAR, 113 * FS_LPM);
    assert_close_abs((without - with) / FS_BAR, 6.9, 0.05);
    /* Halve the valve coefficient: the loaded boom no longer fits. */
    run_t r;
    run_case(&r, FS_PROFILE_LOADED, 1, 250);
    r.setup.valve.c = 16.41 / 2;
    assert_int_equal(fs_profile_run(&r.setup, &r.traj, N_SAMPLES, NULL, &r.sum), 0);
    assert_false(r.sum.valve[1].adequate);
}

/* Valve algebra against its definition: the margin is zero exactly where
 * |Q| = c√Δp_v (found by bisection), negative beyond; the derating scales
 * the pressure left after the load. */
static void test_valve_algebra(void **st)
{
    (void)st;
    fs_valve_spec v = fs_valve_spec_default();
    v.check_valves = 1;
    v.line_derate = FS_VALVE_LINE_LOSS_10PC;
    assert_int_equal(fs_valve_spec_check(&v), 0);
    double dpl = 120 * FS_BAR, lo = 0, hi = 1.0;
    for (int i = 0; i < 200; i++) {
        double mid = 0.5 * (lo + hi);
        if (fs_valve_margin(&v, dpl, mid) > 0)
            lo = mid;
        else
            hi = mid;
    }
    double q = lo;
    double dpv = fs_valve_dp(&v, dpl, q);
    assert_close_rel(v.c * sqrt(dpv / FS_BAR) * FS_LPM, q, 1e-12, 1e-12);
    assert_close_rel(dpv + 2 * pow(q / FS_LPM / v.k_check, 2) * FS_BAR, 0.9 * (v.p_supply - dpl),
                     1e-12, 1);
    assert_true(fs_valve_margin(&v, dpl, 1.01 * q) < 0);
    /* A load above the supply pressure is never adequate, even at rest. */
    assert_true(fs_valve_margin(&v, 300 * FS_BAR, 0.0) < 0);
    v.line_derate = 1.0;
    assert_int_equal(fs_valve_spec_check(&v), -1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_r5_no_load),
        cmocka_unit_test(test_r5_loaded),
        cmocka_unit_test(test_r5_tilted),
        cmocka_unit_test(test_r5_kinematics_t15),
        cmocka_unit_test(test_t14_torque_shapes),
        cmocka_unit_test(test_t16_power),
        cmocka_unit_test(test_r5b_flows_pressures_margins),
        cmocka_unit_test(test_t17_valve_verdict),
        cmocka_unit_test(test_valve_algebra),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
