/* test_fw_integrator.c — the accuracy budget of the held integrator
 * (docs/models.md F8): the same scenario stepped with the full integrator
 * (M and its factor at every stage) and with the held one (M once per step
 * at the predicted mid-step pose) must agree within a stated bound over
 * 60 s, in each control mode, and the held path must be deterministic. */
#include "fs_test.h"

#include <string.h>

#include "core/linalg.h"
#include "forwarder/forwarder.h"

#define SECONDS 60.0
#define DT      1e-3
/* The budget (docs/models.md F8): angles [rad] and lengths [m] over 60 s.
 * The hydraulic mode's pressures make the arm stiffer and faster, and its
 * passive pendulum joints take the held M's error largest (3.5e-6 rad when
 * this was written), so its angle budget is 1e-5 rad. */
#define BUDGET_RAD     1e-6
#define BUDGET_HYD_RAD 1e-5
#define BUDGET_M       1e-5

static fs_fw_params make(fs_fw_control c, fs_fw_integrator in)
{
    fs_fw_params p;
    char err[256];
    fs_fw_params_default(&p);
    p.control = c, p.integrator = in;
    assert_int_equal(fs_fw_params_finalize(&p, err, sizeof err), 0);
    return p;
}

/* A joystick (or spool) session: the three axes swept by slow sinusoids of
 * different periods, with pauses where they all rest at 0. */
static void session(double t, fs_fw_command *c)
{
    const double on = fmod(t, 20.0) < 15.0 ? 1.0 : 0.0;
    c->axis[0] = on * 0.6 * sin(2.0 * M_PI * t / 7.0);
    c->axis[1] = on * 0.5 * sin(2.0 * M_PI * t / 11.0);
    c->axis[2] = on * 0.5 * sin(2.0 * M_PI * t / 5.0);
}

/* Worst joint-angle difference [rad] (arm joints, roll, pitch) and worst
 * distance between the grapple points and base heights [m] of the two
 * integrators over the run; *moved: how far the grapple travelled. */
static void compare(fs_fw_control ctrl, double *dq, double *dx, double *moved)
{
    fs_fw_params pf = make(ctrl, FS_FW_INTEGRATOR_FULL), ph = make(ctrl, FS_FW_INTEGRATOR_HELD);
    fs_fw_state a, b;
    fs_fw_command c;
    fs_fw_state_init(&pf, &a);
    fs_fw_state_init(&ph, &b);
    fs_fw_command_neutral(&pf, &c);
    fs_fw_obs oa, ob;
    fs_fw_observe(&pf, &a, &oa);
    const double g0[3] = {oa.grapple[0], oa.grapple[1], oa.grapple[2]};
    *dq = *dx = *moved = 0.0;
    const double setpoints[3][3] = {{0.4, 0.9, -1.6}, {-0.5, 0.6, -1.3}, {0.0, 1.0, -1.9}};
    for (long k = 0; k < (long)(SECONDS / DT); k++) {
        const double t = k * DT;
        session(t, &c);
        if (ctrl == FS_FW_CTRL_SETPOINT) /* a new target every 20 s */
            memcpy(c.setpoint, setpoints[(k / 20000) % 3], sizeof c.setpoint);
        fs_fw_step(&pf, &a, &c, DT);
        fs_fw_step(&ph, &b, &c, DT);
        for (int i = 1; i < pf.n; i++)
            *dq = fmax(*dq, fabs(a.q[i] - b.q[i]));
        *dx = fmax(*dx, fabs(a.q[0] - b.q[0]));
        if (k % 100 == 99) {
            fs_fw_observe(&pf, &a, &oa);
            fs_fw_observe(&ph, &b, &ob);
            double d[3], m[3];
            fs_v3_sub(d, oa.grapple, ob.grapple);
            fs_v3_sub(m, oa.grapple, g0);
            *dx = fmax(*dx, fs_v3_norm(d));
            *moved = fmax(*moved, fs_v3_norm(m));
        }
    }
    assert_int_equal(a.fault, 0);
    assert_int_equal(b.fault, 0);
    /* The held path reruns bit-identically. */
    fs_fw_state r;
    fs_fw_state_init(&ph, &r);
    fs_fw_command_neutral(&ph, &c);
    for (long k = 0; k < (long)(SECONDS / DT); k++) {
        session(k * DT, &c);
        if (ctrl == FS_FW_CTRL_SETPOINT)
            memcpy(c.setpoint, setpoints[(k / 20000) % 3], sizeof c.setpoint);
        fs_fw_step(&ph, &r, &c, DT);
    }
    assert_memory_equal(&r, &b, sizeof r);
}

static void budget(fs_fw_control ctrl, const char *name, double rad)
{
    double dq, dx, moved;
    compare(ctrl, &dq, &dx, &moved);
    print_message("%-9s held vs full over %.0f s: %.3g rad, %.3g m (grapple moved %.2f m)\n", name,
                  SECONDS, dq, dx, moved);
    assert_true(moved > 0.5); /* the session really moved the crane */
    assert_true(dq < rad);
    assert_true(dx < BUDGET_M);
}

static void held_budget_joystick(void **s)
{
    (void)s;
    budget(FS_FW_CTRL_JOYSTICK, "joystick", BUDGET_RAD);
}

static void held_budget_setpoint(void **s)
{
    (void)s;
    budget(FS_FW_CTRL_SETPOINT, "setpoint", BUDGET_RAD);
}

static void held_budget_hydraulic(void **s)
{
    (void)s;
    budget(FS_FW_CTRL_HYDRAULIC, "hydraulic", BUDGET_HYD_RAD);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(held_budget_joystick),
        cmocka_unit_test(held_budget_setpoint),
        cmocka_unit_test(held_budget_hydraulic),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
