/* Valve sizing over the whole machine and over a recorded session
 * (fw_sizing.h), against expectations computed here by hand:
 *
 *   - the 5- and 8-dof machine following the standard trajectory (thesis
 *     Sec. 5.2–5.3: quintic, tf = 12 s, boom piston 1.38 → 2.21 m, stick
 *     1.49 → 2.41 m) draws at its peak Q = A·v with v the quintic's peak
 *     speed 15/8 · Δx/tf and A the average piston area from the bores and
 *     rods (docs/models.md F2: 150/90 mm, 125/80 mm);
 *   - a recording made by the engine's recorder of the 5-dof machine under a
 *     steady joystick deflection: the peak flows are A·ẋ with ẋ the central
 *     differences of the recorded piston lengths, the peak load pressures
 *     the recorded piston forces over A, and the smallest valve margin the
 *     thesis's valve law c·√(P_op − |Δp| − 2 (Q/k)²) − |Q| (Eq. 5.83–5.88,
 *     Q in L/min, Δp in bar) evaluated here at every recorded state.
 */
#include "fs_test.h"
#include "forwarder/forwarder.h"
#include "fw_sizing.h"
#include "rec_columns.h"
#include "record_run.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static const double LPM = 1.0 / 60000.0, BAR = 1e5;

static double avg_area(double bore, double rod)
{
    return 0.5 * (2.0 * M_PI / 4 * bore * bore - M_PI / 4 * rod * rod);
}

static void sized_machine(fs_fw_variant v)
{
    fs_fw_params p;
    fs_fw_params_default(&p);
    p.variant = v;
    char err[300];
    assert_int_equal(fs_fw_params_finalize(&p, err, sizeof err), 0);
    fs_profile_setup s;
    assert_int_equal(fs_profile_setup_init(&s, &p, 0, 0, 0, err, sizeof err), 0);
    fs_arm_traj tr = fs_arm_traj_standard(&s.boom, &s.stick);
    fs_fw_sizing z;
    assert_int_equal(fs_fw_size_simulated(&p, &tr, 0.0, 1e-3, 5, 2.0, &z, err, sizeof err), 0);
    const double qb = avg_area(0.150, 0.090) * 15.0 / 8.0 * (2.21 - 1.38) / 12.0;
    const double qs = avg_area(0.125, 0.080) * 15.0 / 8.0 * (2.41 - 1.49) / 12.0;
    /* 5 %: the PD controller (F6) tracks the moving set-point with a lag of
     * a few degrees and overshoots its speed by a few percent. */
    printf("%d-dof: peak boom %.2f (hand %.2f) L/min, stick %.2f (hand %.2f) L/min, "
           "tracking %.2f deg\n",
           (int)v, z.v[1].peak_flow / LPM, qb / LPM, z.v[2].peak_flow / LPM, qs / LPM,
           z.track_err_max * 180 / M_PI);
    assert_close_rel(z.v[1].peak_flow, qb, 0.05, 0);
    assert_close_rel(z.v[2].peak_flow, qs, 0.05, 0);
    /* The valve law of the thesis holds this motion (the 3-dof profile's
     * verdict, docs/models.md F7 T16–T17): adequate on every actuator. */
    assert_true(fs_fw_sizing_adequate(&z));
    assert_int_equal(z.samples, (int)lround(14.0 / 5e-3));
}

static void test_sized_5dof_machine(void **st)
{
    (void)st;
    sized_machine(FS_FW_5DOF);
}

static void test_sized_8dof_machine(void **st)
{
    (void)st;
    sized_machine(FS_FW_8DOF);
}

/* Boom up and stick out at a steady joystick deflection, swing still. */
static void steady_boom(void *user, int block, void *command)
{
    (void)user;
    fs_fw_command *c = command;
    c->axis[0] = 0.0;
    c->axis[1] = block == 0 ? 0.8 : 0.6;
    c->axis[2] = -0.7;
}

static void test_sized_recording(void **st)
{
    (void)st;
    fs_fw_params p;
    fs_fw_params_default(&p);
    p.variant = FS_FW_5DOF;
    p.control = FS_FW_CTRL_JOYSTICK;
    char err[300];
    assert_int_equal(fs_fw_params_finalize(&p, err, sizeof err), 0);
    char path[64];
    snprintf(path, sizeof path, "sizing-%d.mcap", (int)getpid());
    int rc = fs_record_run(path, &fs_forwarder_model, &p, 1e-3, 0, 2, 1500, steady_boom, NULL, err,
                           sizeof err);
    if (rc)
        fprintf(stderr, "%s\n", err);
    assert_int_equal(rc, 0);

    fs_fw_sizing z;
    rc = fs_fw_size_recording(path, 0, NULL, &z, err, sizeof err);
    if (rc)
        fprintf(stderr, "%s\n", err);
    assert_int_equal(rc, 0);

    static const char *const names[5] = {"t", "piston[0]", "piston[1]", "actuator_force[1]",
                                         "actuator_force[2]"};
    double *col[5];
    const int n = fs_read_columns(path, 0, names, 5, col, err, sizeof err);
    assert_true(n > 2000);
    assert_int_equal(z.samples, n);
    const double area[2] = {avg_area(0.150, 0.090), avg_area(0.125, 0.080)};
    double qmax[2] = {0, 0}, dpmax[2] = {0, 0}, margin_min[2] = {INFINITY, INFINITY};
    for (int k = 1; k + 1 < n; k++)
        for (int a = 0; a < 2; a++) {
            const double xd =
                (col[1 + a][k + 1] - col[1 + a][k - 1]) / (col[0][k + 1] - col[0][k - 1]);
            const double q = area[a] * xd, dp = col[3 + a][k] / area[a];
            qmax[a] = fmax(qmax[a], fabs(q));
            dpmax[a] = fmax(dpmax[a], fabs(dp));
            const double ql = fabs(q) / LPM;                                             /* L/min */
            const double dpv = 250.0 - fabs(dp) / BAR - 2.0 * (ql / 61.0) * (ql / 61.0); /* bar */
            const double cap = dpv >= 0 ? 16.41 * sqrt(dpv) : -16.41 * sqrt(-dpv);
            margin_min[a] = fmin(margin_min[a], (cap - ql) * LPM);
        }
    for (int a = 0; a < 2; a++) {
        printf("%s: peak Q %.3f L/min (A*dx/dt %.3f), peak dp %.2f bar (%.2f), min margin %.3f "
               "L/min (%.3f)\n",
               a ? "stick" : "boom", z.v[1 + a].peak_flow / LPM, qmax[a] / LPM,
               z.v[1 + a].peak_dp_load / BAR, dpmax[a] / BAR, z.v[1 + a].min_margin / LPM,
               margin_min[a] / LPM);
        assert_true(qmax[a] > 20 * LPM); /* the pistons did move */
        /* central differences of a smooth 1 kHz record: well under 1 % */
        assert_close_rel(z.v[1 + a].peak_flow, qmax[a], 0.01, 0);
        assert_close_rel(z.v[1 + a].peak_dp_load, dpmax[a], 1e-9, 0);
        assert_close_abs(z.v[1 + a].min_margin, margin_min[a], 0.01 * qmax[a]);
    }
    assert_close_abs(z.v[0].peak_flow, 0.0, 1.0 * LPM); /* the swing held still */
    for (int i = 0; i < 5; i++)
        free(col[i]);

    /* Not a forwarder, not a recording: a clear error, no crash. */
    assert_int_equal(fs_fw_size_recording("no-such.mcap", 0, NULL, &z, err, sizeof err), -1);
    assert_int_equal(fs_fw_size_recording(path, 99, NULL, &z, err, sizeof err), -1);
    unlink(path);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sized_5dof_machine),
        cmocka_unit_test(test_sized_8dof_machine),
        cmocka_unit_test(test_sized_recording),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
