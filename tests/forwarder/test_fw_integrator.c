/* test_fw_integrator.c — the accuracy budget of the fast integrators
 * (docs/models.md F8): the same scenario stepped with the full integrator
 * (M, its factor and the bias V + G at every stage) and with a fast one —
 * `held` (M once per step at the predicted mid-step pose), `midstep` (M
 * and V + G once per step at the predicted mid-step state; in hydraulic
 * mode M held and V + G at three of the four RK4 stages) or `linear`
 * (midstep, and the wheel contacts linearised about the mid-step pose,
 * fw_contact_lin.h; its budget is midstep's) — must agree
 * within a stated bound over 60 s, in each control mode and on the standard
 * test trajectory; the fast paths must rerun bit-identically, and their
 * difference from `full` must shrink as h², the order the mid-step
 * prediction is argued to keep. */
#include "fs_test.h"

#include <string.h>

#include "core/linalg.h"
#include "forwarder/forwarder.h"
#include "forwarder/profile.h"
#include "forwarder/trajectory.h"

#define SECONDS 60.0
#define DT      1e-3
/* The budget (docs/models.md F8): angles [rad] and lengths [m] over 60 s.
 * The hydraulic mode's pressures make the arm stiffer and faster, and its
 * passive pendulum joints take the held terms' error largest (3.5e-6 rad
 * for `held` when this was written), so its angle budget is 1e-5 rad. */
#define BUDGET_RAD     1e-6
#define BUDGET_HYD_RAD 1e-5
#define BUDGET_M       1e-5
/* `midstep` also holds V's velocities, predicted for the mid-step: its
 * passive pendulum joints take 5e-7 to 1e-6 rad (when this was written),
 * ten times `held`'s, so its angle budget is 3e-6 rad. */
#define BUDGET_MIDSTEP_RAD 3e-6

typedef enum {
    SC_JOYSTICK,  /* joystick session */
    SC_SETPOINT,  /* set-point sequence: a new target every 20 s */
    SC_STANDARD,  /* the standard test trajectory as a moving set-point */
    SC_HYDRAULIC, /* spool session */
} scenario;

static const char *const scenario_name[] = {"joystick", "setpoint", "standard", "hydraulic"};

/* The crane variant the scenarios run (the thesis's 8-dof unless a test
 * asks for another, see budget_variants). */
static int g_variant = FS_FW_8DOF;

static fs_fw_params make(scenario sc, fs_fw_integrator in)
{
    fs_fw_params p;
    char err[256];
    fs_fw_params_default(&p);
    p.variant = (uint32_t)g_variant;
    p.control = sc == SC_JOYSTICK    ? FS_FW_CTRL_JOYSTICK
                : sc == SC_HYDRAULIC ? FS_FW_CTRL_HYDRAULIC
                                     : FS_FW_CTRL_SETPOINT;
    p.integrator = in;
    if (sc == SC_STANDARD) {
        /* Start where the trajectory starts. As in the sizing runs
         * (fw_sizing.c), the tool contact is off: the trajectory is planned
         * in free space and its start (boom −13°, stick retracted) has the
         * stick tip below the ground the wheels stand on. */
        fs_cylinder boom, stick;
        fs_swing_motor swing;
        fs_valve_spec valve;
        fs_profile_actuators(&p, &boom, &stick, &swing, &valve);
        fs_arm_traj tr = fs_arm_traj_standard(&boom, &stick);
        fs_arm_sample a;
        assert_int_equal(fs_arm_traj_eval(&tr, 0.0, &a), 0);
        for (int i = 0; i < 3; i++)
            p.q0[i] = a.q[i], p.qd[i] = a.q[i];
        p.tool_contact = 0;
    }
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

/* The command of scenario sc at time t. The standard trajectory (12 s,
 * docs/models.md F5) runs out, rests 3 s, runs back and rests 3 s, twice
 * in a minute: its joint angles are the set-point of every step. */
static void command_at(scenario sc, const fs_fw_params *p, double t, long k, fs_fw_command *c)
{
    static const double setpoints[3][3] = {{0.4, 0.9, -1.6}, {-0.5, 0.6, -1.3}, {0.0, 1.0, -1.9}};
    session(t, c);
    if (sc == SC_SETPOINT)
        memcpy(c->setpoint, setpoints[(k / 20000) % 3], sizeof c->setpoint);
    if (sc == SC_STANDARD) {
        fs_cylinder boom, stick;
        fs_swing_motor swing;
        fs_valve_spec valve;
        fs_profile_actuators(p, &boom, &stick, &swing, &valve);
        fs_arm_traj tr = fs_arm_traj_standard(&boom, &stick);
        const double u = fmod(t, 30.0);
        fs_arm_sample a;
        assert_int_equal(fs_arm_traj_eval(&tr, u < 15.0 ? u : tr.tf - (u - 15.0), &a), 0);
        memcpy(c->setpoint, a.q, sizeof c->setpoint);
    }
}

typedef struct {
    double dq;    /* worst joint-angle difference (arm joints, roll, pitch) [rad] */
    double dx;    /* worst distance of the grapple points and base heights [m] */
    double moved; /* farthest the grapple got from its start [m] */
} difference;

#define NFAST         3   /* fast integrators compared in one run */
#define RERUN_SECONDS 5.0 /* the bit-identical rerun: long enough to cross contacts */

/* Steps scenario sc for `seconds` at step h with `full` and with each of
 * the nf fast integrators side by side; d[j]: the worst differences of
 * fast[j] from `full` over the run. With rerun, steps each fast path once
 * more for RERUN_SECONDS and requires the state it had then, bit for bit.
 * *end (may be NULL): the fast paths' final states. */
static void compare(scenario sc, const fs_fw_integrator *fast, int nf, double seconds, double h,
                    int rerun, difference *d, fs_fw_state *end)
{
    fs_fw_params pf = make(sc, FS_FW_INTEGRATOR_FULL), ph[NFAST];
    fs_fw_state a, b[NFAST], snap[NFAST];
    fs_fw_command c;
    assert_true(nf >= 1 && nf <= NFAST);
    fs_fw_state_init(&pf, &a);
    for (int j = 0; j < nf; j++) {
        ph[j] = make(sc, fast[j]);
        fs_fw_state_init(&ph[j], &b[j]);
        d[j] = (difference){0, 0, 0};
    }
    fs_fw_command_neutral(&pf, &c);
    fs_fw_obs oa, ob;
    fs_fw_observe(&pf, &a, &oa);
    const double g0[3] = {oa.grapple[0], oa.grapple[1], oa.grapple[2]};
    const long steps = lround(seconds / h), every = lround(0.1 / h);
    const long rerun_steps = lround(RERUN_SECONDS / h);
    for (long k = 0; k < steps; k++) {
        command_at(sc, &pf, k * h, lround(k * h / DT), &c);
        fs_fw_step(&pf, &a, &c, h);
        if (k % every == every - 1)
            fs_fw_observe(&pf, &a, &oa);
        for (int j = 0; j < nf; j++) {
            fs_fw_step(&ph[j], &b[j], &c, h);
            if (k == rerun_steps - 1)
                snap[j] = b[j];
            for (int i = 1; i < pf.n; i++)
                d[j].dq = fmax(d[j].dq, fabs(a.q[i] - b[j].q[i]));
            d[j].dx = fmax(d[j].dx, fabs(a.q[0] - b[j].q[0]));
            if (k % every == every - 1) {
                fs_fw_observe(&ph[j], &b[j], &ob);
                double e[3], m[3];
                fs_v3_sub(e, oa.grapple, ob.grapple);
                fs_v3_sub(m, oa.grapple, g0);
                d[j].dx = fmax(d[j].dx, fs_v3_norm(e));
                d[j].moved = fmax(d[j].moved, fs_v3_norm(m));
            }
        }
    }
    assert_int_equal(a.fault, 0);
    for (int j = 0; j < nf; j++) {
        assert_int_equal(b[j].fault, 0);
        if (end)
            end[j] = b[j];
        if (!rerun || steps < rerun_steps)
            continue;
        fs_fw_state r;
        fs_fw_state_init(&ph[j], &r);
        fs_fw_command_neutral(&ph[j], &c);
        for (long k = 0; k < rerun_steps; k++) {
            command_at(sc, &ph[j], k * h, lround(k * h / DT), &c);
            fs_fw_step(&ph[j], &r, &c, h);
        }
        assert_memory_equal(&r, &snap[j], sizeof r);
    }
}

static void check(scenario sc, fs_fw_integrator fast, const difference *d, double rad)
{
    static const char *const name[] = {"full", "held", "midstep", "linear"};
    print_message("%-9s %-7s vs full over %.0f s: %.3g rad, %.3g m (grapple moved %.2f m)\n",
                  scenario_name[sc], name[fast], SECONDS, d->dq, d->dx, d->moved);
    assert_true(d->moved > 0.5); /* the scenario really moved the crane */
    assert_true(d->dq < rad);
    assert_true(d->dx < BUDGET_M);
}

/* One scenario, held and midstep against full in the same run. */
static void budgets(scenario sc)
{
    const fs_fw_integrator fast[NFAST] = {FS_FW_INTEGRATOR_HELD, FS_FW_INTEGRATOR_MIDSTEP,
                                          FS_FW_INTEGRATOR_LINEAR};
    difference d[NFAST];
    fs_fw_state end[NFAST];
    compare(sc, fast, NFAST, SECONDS, DT, 1, d, end);
    if (sc == SC_HYDRAULIC) {
        check(sc, FS_FW_INTEGRATOR_HELD, &d[0], BUDGET_HYD_RAD);
        check(sc, FS_FW_INTEGRATOR_MIDSTEP, &d[1], BUDGET_HYD_RAD);
        check(sc, FS_FW_INTEGRATOR_LINEAR, &d[2], BUDGET_HYD_RAD);
        return;
    }
    check(sc, FS_FW_INTEGRATOR_HELD, &d[0], BUDGET_RAD);
    check(sc, FS_FW_INTEGRATOR_MIDSTEP, &d[1], BUDGET_MIDSTEP_RAD);
    check(sc, FS_FW_INTEGRATOR_LINEAR, &d[2], BUDGET_MIDSTEP_RAD);
}

static void budget_joystick(void **s)
{
    (void)s;
    budgets(SC_JOYSTICK);
}

static void budget_setpoint(void **s)
{
    (void)s;
    budgets(SC_SETPOINT);
}

static void budget_standard_trajectory(void **s)
{
    (void)s;
    budgets(SC_STANDARD);
}

static void budget_hydraulic(void **s)
{
    (void)s;
    budgets(SC_HYDRAULIC);
}

/* The default integrator (midstep) serves every crane variant, so its
 * budget is checked on the 3-, 5- and 6-dof cranes too, in the joystick
 * and spool sessions, over 20 s (the 8-dof runs above take 60 s), against
 * the same stated bounds as the 8-dof crane: BUDGET_MIDSTEP_RAD in joystick
 * mode, BUDGET_HYD_RAD in hydraulic mode (where midstep holds M and takes
 * the bias of three of the four RK4 stages), BUDGET_M for lengths. When
 * this was written the largest were the 5-dof crane's passive pendulum,
 * 5.1e-7 rad in the joystick session and 2.2e-6 rad in the spool session. */
static void variant_budget(int variant, scenario sc)
{
    g_variant = variant;
    const fs_fw_integrator fast = FS_FW_INTEGRATOR_MIDSTEP;
    difference d;
    compare(sc, &fast, 1, 20.0, DT, 0, &d, NULL);
    g_variant = FS_FW_8DOF;
    print_message(
        "%d-dof %-9s midstep vs full over 20 s: %.3g rad, %.3g m (grapple moved %.2f m)\n", variant,
        scenario_name[sc], d.dq, d.dx, d.moved);
    assert_true(d.moved > 0.5); /* the session really moved the crane */
    assert_true(d.dq < (sc == SC_HYDRAULIC ? BUDGET_HYD_RAD : BUDGET_MIDSTEP_RAD));
    assert_true(d.dx < BUDGET_M);
}

static void budget_variants(void **s)
{
    (void)s;
    static const int variants[] = {FS_FW_3DOF, FS_FW_5DOF, FS_FW_6DOF};
    for (int v = 0; v < 3; v++) {
        variant_budget(variants[v], SC_JOYSTICK);
        variant_budget(variants[v], SC_HYDRAULIC);
    }
}

/* The mid-step prediction keeps the method second order (fw_model.c,
 * hold_rigid_terms): halving h must cut the difference from `full` (whose
 * own error is O(h⁴), far below) by about 2² = 4. Predicting the
 * mid-step velocities by q̇ alone instead of q̇ + (h/2) q̈ would leave an
 * O(h) error in V and a ratio near 2. Over the first 10 s of the joystick
 * session at h = 4 ms and 2 ms. */
static void midstep_second_order(void **s)
{
    (void)s;
    const fs_fw_integrator fast = FS_FW_INTEGRATOR_MIDSTEP;
    difference d1, d2;
    compare(SC_JOYSTICK, &fast, 1, 10.0, 4e-3, 0, &d1, NULL);
    compare(SC_JOYSTICK, &fast, 1, 10.0, 2e-3, 0, &d2, NULL);
    print_message("midstep vs full, 10 s joystick: h = 4 ms %.3g rad, 2 ms %.3g rad (ratio %.2f)\n",
                  d1.dq, d2.dq, d1.dq / d2.dq);
    assert_true(d1.dq / d2.dq > 3.0 && d1.dq / d2.dq < 6.0);
}

/* The same in hydraulic mode, where midstep holds M and takes the bias of
 * the first three RK4 stages, extrapolating the fourth's (fw_model.c,
 * hyd_stage_bias): each held or extrapolated term is within O(h²) of its
 * stage's own, so halving h must again cut the difference from `full` by
 * about 4. A zeroth-order stand-in for the fourth stage's bias (the third
 * stage's, say) would leave an O(h) error and a ratio near 2. Over the
 * first 10 s of the spool session at h = 1 ms and 0.5 ms (RK4 on the oil
 * columns is stable only below ~2 ms: docs/models.md, Integration). */
static void hydraulic_second_order(void **s)
{
    (void)s;
    const fs_fw_integrator fast = FS_FW_INTEGRATOR_MIDSTEP;
    difference d1, d2;
    compare(SC_HYDRAULIC, &fast, 1, 10.0, 1e-3, 0, &d1, NULL);
    compare(SC_HYDRAULIC, &fast, 1, 10.0, 5e-4, 0, &d2, NULL);
    print_message(
        "midstep vs full, 10 s spool session: h = 1 ms %.3g rad, 0.5 ms %.3g rad (ratio %.2f)\n",
        d1.dq, d2.dq, d1.dq / d2.dq);
    assert_true(d1.dq / d2.dq > 3.0 && d1.dq / d2.dq < 6.0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(budget_joystick),
        cmocka_unit_test(budget_setpoint),
        cmocka_unit_test(budget_standard_trajectory),
        cmocka_unit_test(budget_hydraulic),
        cmocka_unit_test(midstep_second_order),
        cmocka_unit_test(hydraulic_second_order),
        cmocka_unit_test(budget_variants),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
