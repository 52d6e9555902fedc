/* test_hold.c — each machine's hold() (model.h) in each control mode.
 *
 * The reference is the machine's own coast-down: the same state stepped
 * under an explicit "stop" command written here by hand (the last command
 * with its rate inputs zeroed and every other value as the operator left
 * it). Stepping the held copy, the actuated joints may move no more than
 * under that explicit stop; event counters never change (no reset restarts
 * the forwarder, no trip dumps the dipper); a tree_mass override stays in
 * effect. A hold built the old way (from default params, counters zeroed)
 * fails these checks: the reset fires, the dipper dumps, tree_mass drops.
 */
#include <stdlib.h>
#include <string.h>

#include "catalog.h"
#include "forwarder/forwarder.h"
#include "fs_test.h"
#include "shovel/shovel.h"
#include "shovel/shovel_params.h"
#include "shovel/shovel_step.h"

#define DT     0.001
#define TREE   300.0 /* kg: a parameter override each forwarder case carries */
#define HOLD_S 2.0

typedef struct fw_case {
    const char *control;
    fs_fw_params *p;
} fw_case;

static fs_fw_params *fw_params(const char *control)
{
    char json[128], err[256];
    snprintf(json, sizeof json, "{\"control\": \"%s\", \"tree_mass\": %g}", control, TREE);
    fs_fw_params *p = fs_catalog_params_text(&fs_forwarder_model, json, err, sizeof err);
    if (!p)
        fail_msg("params: %s", err);
    return p;
}

static void fw_run(const fs_fw_params *p, fs_fw_state *s, const fs_fw_command *c, double secs)
{
    for (int k = 0; k < (int)(secs / DT + 0.5); k++)
        fs_fw_step(p, s, c, DT);
}

/* Largest |q_i(t) - q_i(0)| of the three actuated joints while stepping
 * HOLD_S seconds under c; checks on the way that no reset restarted the
 * state (time runs on) and the counter and tree mass stay. */
static double fw_excursion(const fs_fw_params *p, fs_fw_state s, const fs_fw_command *c)
{
    const double q0[3] = {s.q[p->nb], s.q[p->nb + 1], s.q[p->nb + 2]};
    const uint32_t reset0 = s.last_reset;
    const double t0 = s.t;
    double worst = 0.0;
    for (int k = 0; k < (int)(HOLD_S / DT + 0.5); k++) {
        fs_fw_step(p, &s, c, DT);
        for (int i = 0; i < 3; i++)
            worst = fmax(worst, fabs(s.q[p->nb + i] - q0[i]));
        if (s.last_reset != reset0 || !(s.t > t0))
            fail_msg("a reset fired under the command (counter %u -> %u)", reset0, s.last_reset);
    }
    assert_close_abs(s.tree_mass, TREE, 0);
    assert_int_equal(s.fault, 0);
    return worst;
}

/* Operate the forwarder the way an operator would: two resets (events
 * used), then 1 s of `drive`. Leaves the last command in *last. */
static void fw_operate(const fs_fw_params *p, fs_fw_state *s, const fs_fw_command *drive,
                       fs_fw_command *last)
{
    fs_fw_state_init(p, s);
    fs_fw_command c;
    fs_fw_command_neutral(p, &c);
    for (uint32_t r = 1; r <= 2; r++) {
        c.reset = r;
        fw_run(p, s, &c, 0.05);
    }
    *last = *drive;
    last->reset = 2;
    last->tree_mass = TREE;
    fw_run(p, s, last, 1.0);
    assert_int_equal(s->last_reset, 2);
}

/* Rate-like modes: the hold may move the joints no more than the explicit
 * stop (axes 0, the rest as left). */
static void fw_rate_mode(const char *control, uint32_t cartesian)
{
    fs_fw_params *p = fw_params(control);
    fs_fw_command drive = {.axis = {0.6, 0.4, -0.4}, .cartesian = cartesian};
    fs_fw_state s;
    fs_fw_command last, hold, stop;
    fw_operate(p, &s, &drive, &last);
    fs_fw_hold(p, &s, &last, &hold);
    stop = last;
    stop.axis[0] = stop.axis[1] = stop.axis[2] = 0.0;
    double moved_hold = fw_excursion(p, s, &hold);
    double moved_stop = fw_excursion(p, s, &stop);
    if (!(moved_hold <= moved_stop + 1e-9))
        fail_msg("%s: held joints moved %.6g rad, the explicit stop %.6g rad", control, moved_hold,
                 moved_stop);
    /* The machine was moving: the coast-down is real, not zero. */
    assert_true(moved_stop > 0.0);
    free(p);
}

static void test_forwarder_joystick(void **st)
{
    (void)st;
    fw_rate_mode("joystick", 0);
}

static void test_forwarder_cartesian(void **st)
{
    (void)st;
    fw_rate_mode("joystick", 1);
}

static void test_forwarder_hydraulic(void **st)
{
    (void)st;
    fw_rate_mode("hydraulic", 0);
}

/* Set-point mode: the hold is the pose reached, not the set-point last
 * commanded: an arm sent far away whose controller goes away stops where it
 * is instead of finishing the move by itself. The explicit stop written
 * here is the operator's "stop here": the last command with the set-point
 * put on the joint angles now. */
static void test_forwarder_setpoint(void **st)
{
    (void)st;
    fs_fw_params *p = fw_params("setpoint");
    fs_fw_command drive = {.setpoint = {0.3, 1.0, -1.8}}; /* the head stays clear of the ground */
    fs_fw_state s;
    fs_fw_command last, hold, stop;
    fw_operate(p, &s, &drive, &last);
    fs_fw_hold(p, &s, &last, &hold);
    stop = last;
    for (int i = 0; i < 3; i++) {
        stop.setpoint[i] = s.q[p->nb + i]; /* inside the limits here: no clamp needed */
        assert_close_abs(hold.setpoint[i], stop.setpoint[i], 0);
    }
    double moved_hold = fw_excursion(p, s, &hold);
    double moved_stop = fw_excursion(p, s, &stop);
    assert_close_abs(moved_hold, moved_stop, 1e-12);
    assert_true(moved_stop > 0.0); /* it was moving: a real coast-down */
    /* The swing was still on its way (lightly damped, slow): under the hold
     * it settles near where it was, far from the operator's target. */
    const double q_swing = s.q[p->nb];
    assert_true(fabs(drive.setpoint[0] - q_swing) > 0.05);
    fs_fw_state h = s;
    fw_run(p, &h, &hold, 6.0);
    assert_true(fabs(h.q[p->nb] - q_swing) <= moved_hold + 1e-9);
    assert_true(fabs(h.q[p->nb] - drive.setpoint[0]) > 0.05);
    free(p);
}

/* Set-point mode, an arm at rest with its head pressed on the ground: the
 * start set-point lies below what the ground lets the boom reach, so the arm
 * comes to rest with the tool in contact and the PD pressing it down. An
 * operator who keeps still keeps commanding that set-point; the hold must
 * move the arm no more than that. Putting the set-point on the pose reached
 * (the rule for a moving arm) lets go of the press, and the ground pushes
 * the arm away: that is measured here too, as the reason for the rule. */
static void fw_pressed(const fs_fw_params *p, fs_fw_state *s, fs_fw_command *last)
{
    fs_fw_command drive;
    fs_fw_command_neutral(p, &drive); /* the start set-point (qd) */
    fw_operate(p, s, &drive, last);
    fw_run(p, s, last, 7.0); /* settle on the ground */
    const double *f = s->tool_force;
    assert_true(sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]) > 5e3); /* the head presses */
    for (int i = 0; i < 3; i++)
        assert_true(fabs(s->qd[p->nb + i]) < 0.01);      /* at rest: under 0.6 deg/s */
    assert_true(fabs(s->qs[1] - s->q[p->nb + 1]) > 0.1); /* the PD's press, in rad */
}

static void test_forwarder_setpoint_head_on_ground(void **st)
{
    (void)st;
    fs_fw_params *p = fw_params("setpoint");
    fs_fw_state s;
    fs_fw_command last, hold, reached;
    fw_pressed(p, &s, &last);
    fs_fw_hold(p, &s, &last, &hold);
    const double moved_keep = fw_excursion(p, s, &last);
    const double moved_hold = fw_excursion(p, s, &hold);
    reached = last;
    for (int i = 0; i < 3; i++)
        reached.setpoint[i] = s.q[p->nb + i];
    (void)fs_fw_clamp_setpoint(p, reached.setpoint);
    const double moved_reached = fw_excursion(p, s, &reached);
    if (!(moved_hold <= moved_keep + 1e-9))
        fail_msg("held joints moved %.6g rad; the arm kept under its own set-point %.6g rad "
                 "(the pose reached as set-point: %.6g rad)",
                 moved_hold, moved_keep, moved_reached);
    /* What the pose reached would have done: the ground shoves the arm by
     * tens of milliradians, many times its creep under the press. */
    assert_true(moved_reached > 0.02 && moved_reached > 10.0 * moved_keep);
    free(p);
}

/* An arm at rest in the air, one step after its controller sent the swing
 * 0.3 rad aside (and went away). Its joints are still slower than at rest,
 * but the set-point changed within the loops' settling time: a command the
 * arm has not answered yet, so the hold is the pose reached. Held, the swing
 * stays where it was; kept, the new set-point would carry the command out. */
static void test_forwarder_setpoint_just_sent(void **st)
{
    (void)st;
    fs_fw_params *p = fw_params("setpoint");
    fs_fw_command drive = {.setpoint = {0.3, 1.0, -1.8}}; /* the head clear of the ground */
    fs_fw_state s;
    fs_fw_command last, hold;
    fw_operate(p, &s, &drive, &last);
    fw_run(p, &s, &last, 14.0); /* at rest under it */
    const double swing0 = s.q[p->nb], aside = 0.3;
    last.setpoint[0] += aside; /* inside the swing's limits */
    fw_run(p, &s, &last, DT);
    assert_close_abs(s.qs[0], last.setpoint[0], 0);
    for (int i = 0; i < 3; i++)
        assert_true(fabs(s.qd[p->nb + i]) < 0.01);
    fs_fw_hold(p, &s, &last, &hold);
    double pose[3];
    for (int i = 0; i < 3; i++)
        pose[i] = s.q[p->nb + i];
    (void)fs_fw_clamp_setpoint(p, pose);
    for (int i = 0; i < 3; i++)
        assert_close_abs(hold.setpoint[i], pose[i], 0);
    fs_fw_state held = s, kept = s;
    fw_run(p, &held, &hold, 20.0);
    fw_run(p, &kept, &last, 20.0);
    const double went_held = held.q[p->nb] - swing0, went_kept = kept.q[p->nb] - swing0;
    if (!(went_kept > 0.9 * aside && fabs(went_held) < 0.01 * aside))
        fail_msg("swing went %.4g rad held, %.4g rad under the new set-point (%.4g aside)",
                 went_held, went_kept, aside);
    free(p);
}

/* Torque mode: the hold is the gravity torque at the current pose, so an
 * arm at rest stays at rest; with no torque at all the same arm falls. */
static void test_forwarder_torque(void **st)
{
    (void)st;
    fs_fw_params *p = fw_params("torque");
    fs_fw_state s;
    fs_fw_state_init(p, &s);
    fs_fw_command start, hold, limp;
    fs_fw_command_neutral(p, &start);
    fw_run(p, &s, &start, 0.5); /* settle on the tires */
    fs_fw_hold(p, &s, &start, &hold);
    assert_close_abs(hold.tree_mass, TREE, 0);
    limp = hold;
    limp.torque[0] = limp.torque[1] = limp.torque[2] = 0.0;
    double moved_hold = fw_excursion(p, s, &hold);
    double moved_limp = fw_excursion(p, s, &limp);
    if (!(moved_hold < 1e-3 && moved_hold < 0.01 * moved_limp))
        fail_msg("held arm moved %.6g rad; a limp one %.6g rad", moved_hold, moved_limp);
    free(p);
}

/* ---- shovel ---- */

static double sh_excursion(const fs_shovel_params *p, fs_shovel_state s, const fs_shovel_command *c,
                           double *speed_end)
{
    const double q0[3] = {s.q[0], s.q[1], s.q[2]};
    const uint32_t trip0 = s.last_trip, phase0 = s.phase;
    const double payload0 = s.payload;
    double worst = 0.0;
    for (int k = 0; k < (int)(HOLD_S / DT + 0.5); k++) {
        fs_shovel_step(p, &s, c, DT);
        for (int i = 0; i < 3; i++)
            worst = fmax(worst, fabs(s.q[i] - q0[i]));
    }
    assert_int_equal(s.last_trip, trip0);
    if (phase0 == FS_SH_PHASE_LOADED) { /* the dipper did not trip */
        assert_int_equal(s.phase, FS_SH_PHASE_LOADED);
        assert_close_abs(s.payload, payload0, 0);
    }
    double w = 0.0;
    for (int j = 0; j < 3; j++)
        w = fmax(w, fabs(s.wm[j]) / p->motor[j].w_rated);
    *speed_end = w;
    return worst;
}

/* Drive the shovel under `drive` for 1 s after three trips (events used),
 * then load the dipper so that a trip would dump it. */
static void sh_operate(const fs_shovel_params *p, fs_shovel_state *s,
                       const fs_shovel_command *drive, fs_shovel_command *last)
{
    memset(s, 0, sizeof *s);
    fs_shovel_state_init(p, s);
    *last = *drive;
    last->trip = 3;
    for (int k = 0; k < 1000; k++)
        fs_shovel_step(p, s, last, DT);
    assert_int_equal(s->last_trip, 3);
    s->phase = FS_SH_PHASE_LOADED;
    s->payload = 0.5 * p->soil.Mp;
}

static void sh_case(uint32_t mode, const double axis[3], const double direct[3])
{
    fs_shovel_params p;
    char err[256];
    fs_shovel_params_default(&p);
    assert_int_equal(fs_shovel_params_finalize(&p, err, sizeof err), 0);
    fs_shovel_command drive = {.mode = mode}, last, hold, stop;
    for (int j = 0; j < 3; j++)
        drive.axis[j] = axis[j], drive.direct[j] = direct[j] * p.motor[j].w_rated;
    fs_shovel_state s;
    sh_operate(&p, &s, &drive, &last);
    fs_shovel_hold(&p, &s, &last, &hold);
    assert_int_equal(hold.mode, FS_SH_CMD_JOYSTICK);
    /* The explicit stop: joystick, sticks centred, counter as left. */
    memset(&stop, 0, sizeof stop);
    stop.mode = FS_SH_CMD_JOYSTICK;
    stop.trip = last.trip;
    stop.digging = last.digging;
    double w_hold, w_stop;
    double moved_hold = sh_excursion(&p, s, &hold, &w_hold);
    double moved_stop = sh_excursion(&p, s, &stop, &w_stop);
    if (!(moved_hold <= moved_stop + 1e-9))
        fail_msg("mode %u: held joints moved %.6g, the explicit stop %.6g", mode, moved_hold,
                 moved_stop);
    /* Drives at (near) zero speed by the end: the ramp is 0.5 s full scale. */
    assert_true(w_hold < 0.05);
}

static void test_shovel_joystick(void **st)
{
    (void)st;
    const double axis[3] = {0.7, 0.6, 0.6}, none[3] = {0};
    sh_case(FS_SH_CMD_JOYSTICK, axis, none);
}

static void test_shovel_speed(void **st)
{
    (void)st;
    const double none[3] = {0}, direct[3] = {0.5, 0.4, 0.4};
    sh_case(FS_SH_CMD_SPEED, none, direct);
}

static void test_shovel_autopilot(void **st)
{
    (void)st;
    const double none[3] = {0};
    sh_case(FS_SH_CMD_AUTOPILOT, none, none);
}

/* The start command of a fresh instance is the hold of its initial state:
 * with it, nothing moves and nothing fires. */
static void test_neutral_is_the_initial_hold(void **st)
{
    (void)st;
    fs_fw_params *p = fw_params("joystick");
    fs_fw_state s;
    fs_fw_state_init(p, &s);
    fs_fw_command n, h;
    fs_fw_command_neutral(p, &n);
    fs_fw_hold(p, &s, NULL, &h);
    assert_memory_equal(&n, &h, sizeof n);
    assert_close_abs(n.tree_mass, TREE, 0);
    free(p);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_forwarder_joystick),
        cmocka_unit_test(test_forwarder_cartesian),
        cmocka_unit_test(test_forwarder_hydraulic),
        cmocka_unit_test(test_forwarder_setpoint),
        cmocka_unit_test(test_forwarder_setpoint_head_on_ground),
        cmocka_unit_test(test_forwarder_setpoint_just_sent),
        cmocka_unit_test(test_forwarder_torque),
        cmocka_unit_test(test_shovel_joystick),
        cmocka_unit_test(test_shovel_speed),
        cmocka_unit_test(test_shovel_autopilot),
        cmocka_unit_test(test_neutral_is_the_initial_hold),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
