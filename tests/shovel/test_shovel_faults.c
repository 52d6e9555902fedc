/* test_shovel_faults.c — a drive's current limit reduced (shovel_faults.h):
 * the drive holds |i| at the reduced limit exactly as it holds i_max, so
 * the peak armature current of a full-stick hoist from rest is
 * value · i_max where the healthy drive needed more, the motor torque k_t i
 * is capped with it, and the hoist gathers speed more slowly; a reset
 * clears it and a fault out of range is refused. */
#include "shovel_test_util.h"

#include <string.h>

#include "shovel/shovel.h"
#include "shovel/shovel_step.h"

static const fs_model *M = &fs_shovel_model;

/* Full hoist and crowd from rest for 1.5 s; the largest |i| of each drive
 * and the hoist motor speed at the end. */
static double hoist_run(const fs_shovel_params *p, double frac, double peak[3])
{
    fs_shovel_state s;
    fs_shovel_command c;
    M->state_init(p, &s);
    M->command_neutral(p, &c);
    if (frac < 1.0) {
        fs_fault f = {.kind = FS_SH_FAULT_CURRENT, .target = 1, .value = frac};
        const char *why = NULL;
        assert_int_equal(fs_fault_check(M, &f, &why), 0);
        M->fault(p, &s, &f);
    }
    c.axis[1] = 1.0, c.axis[2] = 1.0;
    for (int j = 0; j < 3; j++)
        peak[j] = 0;
    for (int k = 0; k < 1500; k++) {
        M->step(p, &s, &c, 1e-3);
        for (int j = 0; j < 3; j++)
            peak[j] = fmax(peak[j], fabs(s.ia[j]));
    }
    return s.wm[1];
}

static void reduced_current_limit_caps_the_drive(void **st)
{
    (void)st;
    fs_shovel_params p;
    sh_params(&p);
    const double imax = p.motor[1].i_max, frac = 0.5;
    double peak0[3], peak1[3];
    double w0 = hoist_run(&p, 1.0, peak0), w1 = hoist_run(&p, frac, peak1);
    print_message("hoist: peak %.0f A healthy (limit %.0f A), %.0f A at half the limit; "
                  "motor speed %.2f vs %.2f rad/s after 1.5 s\n",
                  peak0[1], imax, peak1[1], w0, w1);
    assert_true(peak0[1] > 1.05 * frac * imax); /* the healthy drive needs more than is left */
    assert_close_rel(peak1[1], frac * imax, 1e-12, 0);
    assert_true(w1 < w0);
    /* The crowd drive keeps its own limit. */
    assert_true(peak1[2] <= p.motor[2].i_max);
}

static void reset_clears_and_checks_refuse(void **st)
{
    (void)st;
    fs_shovel_params p;
    sh_params(&p);
    fs_shovel_state s;
    M->state_init(&p, &s);
    fs_fault f = {.kind = FS_SH_FAULT_CURRENT, .target = 0, .value = 0.3};
    M->fault(&p, &s, &f);
    assert_true(s.faults.current_mask == 1u);
    f.clear = 1;
    M->fault(&p, &s, &f);
    assert_true(s.faults.current_mask == 0u);
    M->fault(&p, &s, &(fs_fault){.kind = FS_SH_FAULT_CURRENT, .target = 2, .value = 0.3});
    M->state_init(&p, &s); /* what a reset does */
    assert_true(s.faults.current_mask == 0u);
    const char *why = NULL;
    fs_fault bad[] = {{.kind = 1, .value = 0.5},
                      {.kind = 0, .target = 3, .value = 0.5},
                      {.kind = 0, .value = 0.01},
                      {.kind = 0, .value = 1.01}};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++)
        assert_int_equal(fs_fault_check(M, &bad[i], &why), -1);
    assert_int_equal(fs_fault_kind_find(M, "current_limit"), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(reduced_current_limit_caps_the_drive),
        cmocka_unit_test(reset_clears_and_checks_refuse),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
