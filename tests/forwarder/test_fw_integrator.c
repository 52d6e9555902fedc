/* test_fw_integrator.c — the accuracy budget of the fast integrators
 * (docs/models.md F8): the same scenario stepped with the full integrator
 * (M, its factor and the bias V + G at every stage) and with a fast one —
 * `held` (M once per step at the predicted mid-step pose) or `midstep` (M
 * and V + G once per step at the predicted mid-step state) — must agree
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

static fs_fw_params make(scenario sc, fs_fw_integrator in)
{
    fs_fw_params p;
    char err[256];
    fs_fw_params_default(&p);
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

/* Steps scenario sc for `seconds` at step h with `full` and with `fast`
 * side by side; the worst differences over the run. With rerun, steps the
 * fast path once more and requires the same final state, bit for bit. */
static difference compare(scenario sc, fs_fw_integrator fast, double seconds, double h, int rerun)
{
    fs_fw_params pf = make(sc, FS_FW_INTEGRATOR_FULL), ph = make(sc, fast);
    fs_fw_state a, b;
    fs_fw_command c;
    fs_fw_state_init(&pf, &a);
    fs_fw_state_init(&ph, &b);
    fs_fw_command_neutral(&pf, &c);
    fs_fw_obs oa, ob;
    fs_fw_observe(&pf, &a, &oa);
    const double g0[3] = {oa.grapple[0], oa.grapple[1], oa.grapple[2]};
    difference d = {0, 0, 0};
    const long steps = lround(seconds / h), every = lround(0.1 / h);
    for (long k = 0; k < steps; k++) {
        command_at(sc, &pf, k * h, lround(k * h / DT), &c);
        fs_fw_step(&pf, &a, &c, h);
        fs_fw_step(&ph, &b, &c, h);
        for (int i = 1; i < pf.n; i++)
            d.dq = fmax(d.dq, fabs(a.q[i] - b.q[i]));
        d.dx = fmax(d.dx, fabs(a.q[0] - b.q[0]));
        if (k % every == every - 1) {
            fs_fw_observe(&pf, &a, &oa);
            fs_fw_observe(&ph, &b, &ob);
            double e[3], m[3];
            fs_v3_sub(e, oa.grapple, ob.grapple);
            fs_v3_sub(m, oa.grapple, g0);
            d.dx = fmax(d.dx, fs_v3_norm(e));
            d.moved = fmax(d.moved, fs_v3_norm(m));
        }
    }
    assert_int_equal(a.fault, 0);
    assert_int_equal(b.fault, 0);
    if (rerun) {
        fs_fw_state r;
        fs_fw_state_init(&ph, &r);
        fs_fw_command_neutral(&ph, &c);
        for (long k = 0; k < steps; k++) {
            command_at(sc, &ph, k * h, lround(k * h / DT), &c);
            fs_fw_step(&ph, &r, &c, h);
        }
        assert_memory_equal(&r, &b, sizeof r);
    }
    return d;
}

static void budget(scenario sc, fs_fw_integrator fast, double rad)
{
    const difference d = compare(sc, fast, SECONDS, DT, 1);
    print_message("%-9s %-7s vs full over %.0f s: %.3g rad, %.3g m (grapple moved %.2f m)\n",
                  scenario_name[sc], fast == FS_FW_INTEGRATOR_HELD ? "held" : "midstep", SECONDS,
                  d.dq, d.dx, d.moved);
    assert_true(d.moved > 0.5); /* the scenario really moved the crane */
    assert_true(d.dq < rad);
    assert_true(d.dx < BUDGET_M);
}

static void held_budget_joystick(void **s)
{
    (void)s;
    budget(SC_JOYSTICK, FS_FW_INTEGRATOR_HELD, BUDGET_RAD);
}

static void held_budget_setpoint(void **s)
{
    (void)s;
    budget(SC_SETPOINT, FS_FW_INTEGRATOR_HELD, BUDGET_RAD);
}

static void held_budget_standard_trajectory(void **s)
{
    (void)s;
    budget(SC_STANDARD, FS_FW_INTEGRATOR_HELD, BUDGET_RAD);
}

static void held_budget_hydraulic(void **s)
{
    (void)s;
    budget(SC_HYDRAULIC, FS_FW_INTEGRATOR_HELD, BUDGET_HYD_RAD);
}

static void midstep_budget_joystick(void **s)
{
    (void)s;
    budget(SC_JOYSTICK, FS_FW_INTEGRATOR_MIDSTEP, BUDGET_MIDSTEP_RAD);
}

static void midstep_budget_setpoint(void **s)
{
    (void)s;
    budget(SC_SETPOINT, FS_FW_INTEGRATOR_MIDSTEP, BUDGET_MIDSTEP_RAD);
}

static void midstep_budget_standard_trajectory(void **s)
{
    (void)s;
    budget(SC_STANDARD, FS_FW_INTEGRATOR_MIDSTEP, BUDGET_MIDSTEP_RAD);
}

/* In hydraulic mode `midstep` holds M only (fw_model.c, hold_rigid_terms):
 * it steps bit for bit as `held`, whose budget is tested above. */
static void midstep_hydraulic_is_held(void **s)
{
    (void)s;
    fs_fw_params ph = make(SC_HYDRAULIC, FS_FW_INTEGRATOR_HELD);
    fs_fw_params pm = make(SC_HYDRAULIC, FS_FW_INTEGRATOR_MIDSTEP);
    fs_fw_state a, b;
    fs_fw_command c;
    fs_fw_state_init(&ph, &a);
    fs_fw_state_init(&pm, &b);
    fs_fw_command_neutral(&ph, &c);
    const double swing0 = a.q[ph.nb];
    for (long k = 0; k < 5000; k++) {
        session(k * DT, &c);
        fs_fw_step(&ph, &a, &c, DT);
        fs_fw_step(&pm, &b, &c, DT);
    }
    assert_true(fabs(a.q[ph.nb] - swing0) > 0.01); /* the crane swung */
    assert_memory_equal(&a, &b, sizeof a);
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
    const difference d1 = compare(SC_JOYSTICK, FS_FW_INTEGRATOR_MIDSTEP, 10.0, 4e-3, 0);
    const difference d2 = compare(SC_JOYSTICK, FS_FW_INTEGRATOR_MIDSTEP, 10.0, 2e-3, 0);
    print_message("midstep vs full, 10 s joystick: h = 4 ms %.3g rad, 2 ms %.3g rad (ratio %.2f)\n",
                  d1.dq, d2.dq, d1.dq / d2.dq);
    assert_true(d1.dq / d2.dq > 3.0 && d1.dq / d2.dq < 6.0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(held_budget_joystick),
        cmocka_unit_test(held_budget_setpoint),
        cmocka_unit_test(held_budget_standard_trajectory),
        cmocka_unit_test(held_budget_hydraulic),
        cmocka_unit_test(midstep_budget_joystick),
        cmocka_unit_test(midstep_budget_setpoint),
        cmocka_unit_test(midstep_budget_standard_trajectory),
        cmocka_unit_test(midstep_hydraulic_is_held),
        cmocka_unit_test(midstep_second_order),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
