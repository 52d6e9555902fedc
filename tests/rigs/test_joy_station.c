/* test_joy_station.c — fieldsim-joy end to end, headless: a real fieldsimd on
 * loopback (free port, private DDS domain), the station loop in-process over
 * the WebSocket gateway, an SDL virtual game controller driven by the test,
 * and a second, independent WebSocket observer reading the forwarder's state.
 *
 * What is checked, against the forwarder model's own parameters:
 *   - full left stick right makes the swing set-point move at exactly
 *     rate_max[0] (joystick mode integrates axis * rate_max), and the other
 *     set-points not at all;
 *   - unplugging the pad while the stick is held sends neutral: the set-point
 *     stops;
 *   - a pad plugged back in with the stick held over does nothing until the
 *     stick is centred (arming); then it drives again;
 *   - the reset button (an event counter) restarts the forwarder: the
 *     set-point is back at its initial value;
 *   - a dropped link: the station resumes its session (same instance, lease
 *     back, commands applied again);
 *   - killing the server: the station reports it lost; a server restarted on
 *     the same port is re-attached and commanded again.
 * No timing assertion: waits are bounded loops, checks are on values.
 */
#include "fs_test.h"

#include <SDL2/SDL.h>
#include <errno.h>
#include <string.h>
#include <time.h>

#include "forwarder.h"
#include "gwc.h"
#include "joy_station.h"
#include "rig_server.h"

typedef struct obs {
    fs_gwc *g;
    char instance[64];
    double t, sp[3];
    uint64_t seq;
    unsigned n;
} obs;

static void on_obs(void *user, const json_t *m)
{
    obs *o = user;
    const char *type = json_string_value(json_object_get(m, "type"));
    const char *inst = json_string_value(json_object_get(m, "instance"));
    if (!type || strcmp(type, "state") != 0 || !inst || strcmp(inst, o->instance) != 0)
        return;
    const json_t *sp = json_object_get(json_object_get(m, "fields"), "setpoint");
    if (json_array_size(sp) != 3)
        return;
    o->t = json_number_value(json_object_get(m, "t"));
    o->seq = (uint64_t)json_integer_value(json_object_get(m, "seq"));
    for (int i = 0; i < 3; i++)
        o->sp[i] = json_number_value(json_array_get(sp, (size_t)i));
    o->n++;
}

static rig_server g_srv;
static joy_pad *g_pad;
static joy_transport g_tr;
static joy_station g_st;
static obs g_obs;

static void sleep_s(double s)
{
    struct timespec ts = {(time_t)s, (long)((s - (double)(time_t)s) * 1e9)};
    while (nanosleep(&ts, &ts) != 0 && errno == EINTR)
        ;
}

/* Run the station at its rate for `seconds`, polling the observer too. */
static void run(double seconds)
{
    double dt = 1.0 / g_st.cfg.rate_hz, t_end = fs_wsc_now() + seconds;
    while (fs_wsc_now() < t_end) {
        double next = fs_wsc_now() + dt;
        joy_station_tick(&g_st, fs_wsc_now(), 0.002);
        if (g_obs.g)
            fs_gwc_poll(g_obs.g, 0);
        double left = next - fs_wsc_now();
        if (left > 0)
            sleep_s(left);
    }
}

/* Run (bounded) until the station's first axis output reaches `target`
 * (the mapping's rate limiter ramps per tick, so under load this can take
 * longer in wall time), then a little more so the server has applied it. */
static void until_output(double target)
{
    for (int i = 0; i < 250 && fabs(g_st.out.value[0] - target) > 1e-12; i++)
        run(0.02);
    assert_close_abs(g_st.out.value[0], target, 1e-12);
    run(0.2);
}

/* Wait (bounded) until the observer has two states newer than now. */
static void fresh_state(void)
{
    unsigned n0 = g_obs.n;
    for (int i = 0; i < 100 && g_obs.n < n0 + 2; i++)
        run(0.02);
    assert_true(g_obs.n >= n0 + 2);
}

static void open_observer(void)
{
    char err[256];
    g_obs.g = fs_gwc_open("127.0.0.1", g_srv.port, NULL, NULL, 5, err, sizeof err);
    if (!g_obs.g)
        fail_msg("observer: %s", err);
    snprintf(g_obs.instance, sizeof g_obs.instance, "%s", g_st.st.instance);
    g_obs.n = 0;
    fs_gwc_on_message(g_obs.g, on_obs, &g_obs);
    if (fs_gwc_subscribe(g_obs.g, g_obs.instance, 0, "[\"setpoint\"]", 5, err, sizeof err))
        fail_msg("subscribe: %s", err);
}

static SDL_Joystick *plug(double leftx)
{
    int idx = joy_pad_attach_virtual();
    assert_true(idx >= 0);
    SDL_Joystick *j = SDL_JoystickOpen(idx);
    assert_non_null(j);
    SDL_JoystickSetVirtualAxis(j, SDL_CONTROLLER_AXIS_LEFTX, (Sint16)(leftx * 32767));
    return j;
}

/* A press and release of the mapping's arm button (start). */
static void press_arm(SDL_Joystick *j)
{
    SDL_JoystickSetVirtualButton(j, SDL_CONTROLLER_BUTTON_START, 1);
    run(0.1);
    SDL_JoystickSetVirtualButton(j, SDL_CONTROLLER_BUTTON_START, 0);
    run(0.05);
}

static void unplug(SDL_Joystick *j)
{
    /* The virtual device's index is found by its instance id. */
    SDL_JoystickID id = SDL_JoystickInstanceID(j);
    SDL_JoystickClose(j);
    for (int i = 0; i < SDL_NumJoysticks(); i++)
        if (SDL_JoystickGetDeviceInstanceID(i) == id)
            SDL_JoystickDetachVirtual(i);
}

static int setup(void **st)
{
    (void)st;
    static const char *const extra[] = {"--no-boot", NULL};
    char err[256];
    memset(&g_srv, 0, sizeof g_srv);
    if (rig_server_start(&g_srv, FIELDSIMD, extra, "test_joy_station.server.log", 30, err,
                         sizeof err) != 0) {
        print_error("%s\n", err);
        return -1;
    }
    g_pad = joy_pad_init(err, sizeof err);
    if (!g_pad) {
        print_error("%s\n", err);
        return -1;
    }
    joy_config cfg;
    if (joy_config_load(FS_SOURCE_DIR "/config/joystick-forwarder.json", &cfg, err, sizeof err) !=
        0) {
        print_error("%s\n", err);
        return -1;
    }
    joy_transport_ws(&g_tr, "127.0.0.1", g_srv.port, NULL);
    joy_station_init(&g_st, &cfg, g_pad, &g_tr, "", 1, 0);
    return 0;
}

static int teardown(void **st)
{
    (void)st;
    joy_station_stop(&g_st);
    joy_transport_destroy(&g_tr);
    fs_gwc_close(g_obs.g);
    joy_pad_quit(g_pad);
    rig_server_stop(&g_srv, 5);
    return 0;
}

static void test_station_end_to_end(void **st)
{
    (void)st;
    fs_fw_params p;
    char err[256];
    fs_forwarder_model.params_default(&p);
    fs_forwarder_model.params_set(&p, "control", 0, "joystick", err, sizeof err);
    assert_int_equal(fs_forwarder_model.params_finalize(&p, err, sizeof err), 0);
    const double rate = p.rate_max[0];

    /* Attach with a centred pad: the station creates and leases, and stays
     * disarmed until the mapping's arm button (start) is pressed. */
    SDL_Joystick *j = plug(0.0);
    for (int i = 0; i < 250 && !g_st.st.attached; i++)
        run(0.02);
    assert_true(g_st.st.attached && g_st.st.pad);
    run(0.3);
    assert_false(g_st.st.armed); /* centred is not enough */
    press_arm(j);
    assert_true(g_st.st.armed);
    open_observer();
    fresh_state();
    const double sp0 = g_obs.sp[0]; /* the initial set-point */

    /* Full deflection to the left (swing left, + in the mapping's ISO
     * layout): after the mapping's rate limit has ramped (0.25 s), the swing
     * set-point moves at rate_max[0]; boom and stick stay. */
    SDL_JoystickSetVirtualAxis(j, SDL_CONTROLLER_AXIS_LEFTX, -32768);
    until_output(1.0);
    fresh_state();
    obs a = g_obs;
    run(0.3);
    fresh_state();
    obs b = g_obs;
    assert_true(b.t > a.t + 0.1);
    assert_close_rel((b.sp[0] - a.sp[0]) / (b.t - a.t), rate, 1e-4, 1e-9);
    assert_close_abs(b.sp[1], a.sp[1], 1e-12);
    assert_close_abs(b.sp[2], a.sp[2], 1e-12);
    /* The station measured latency from the echoed sequence numbers. */
    assert_true(g_st.st.applied_seq > 0 && !isnan(g_st.st.latency_s));

    /* Unplug while held: neutral at once; the set-point stops. */
    unplug(j);
    run(0.1);
    assert_false(g_st.st.pad);
    until_output(0.0);
    fresh_state();
    a = g_obs;
    run(0.3);
    fresh_state();
    b = g_obs;
    assert_true(b.t > a.t + 0.1);
    assert_close_abs(b.sp[0], a.sp[0], 1e-12);

    /* Plugged back with the stick held over: not armed, nothing moves. */
    j = plug(1.0);
    run(0.3);
    assert_true(g_st.st.pad);
    assert_false(g_st.st.armed);
    fresh_state();
    a = g_obs;
    run(0.3);
    fresh_state();
    b = g_obs;
    assert_close_abs(b.sp[0], a.sp[0], 1e-12);
    /* The arm button with the stick held over: still not armed. */
    press_arm(j);
    assert_false(g_st.st.armed);
    /* Centre: not armed by itself; then the arm button: armed, and the
     * swing runs the other way. */
    SDL_JoystickSetVirtualAxis(j, SDL_CONTROLLER_AXIS_LEFTX, 0);
    run(0.3);
    assert_false(g_st.st.armed);
    press_arm(j);
    assert_true(g_st.st.armed);
    SDL_JoystickSetVirtualAxis(j, SDL_CONTROLLER_AXIS_LEFTX, 32767);
    until_output(-1.0);
    fresh_state();
    a = g_obs;
    run(0.3);
    fresh_state();
    b = g_obs;
    assert_close_rel((b.sp[0] - a.sp[0]) / (b.t - a.t), -rate, 1e-4, 1e-9);

    /* The reset button (an event counter in the command): the forwarder
     * restarts from its initial state, so the swing set-point is back where
     * it started. */
    SDL_JoystickSetVirtualAxis(j, SDL_CONTROLLER_AXIS_LEFTX, 0);
    until_output(0.0);
    fresh_state();
    assert_true(fabs(g_obs.sp[0] - sp0) > 1e-3);
    SDL_JoystickSetVirtualButton(j, SDL_CONTROLLER_BUTTON_BACK, 1);
    run(0.1);
    SDL_JoystickSetVirtualButton(j, SDL_CONTROLLER_BUTTON_BACK, 0);
    run(0.2);
    fresh_state();
    assert_close_abs(g_obs.sp[0], sp0, 1e-9);

    /* The link drops (no close frame) while the server stays: the station
     * reconnects with its session id, so within the gateway's grace period
     * it gets the same instance and its lease back at once (without the
     * resume, the old session would hold the lease for the whole grace). */
    char inst_before[64];
    snprintf(inst_before, sizeof inst_before, "%s", g_st.st.instance);
    unsigned att = g_st.st.attaches;
    joy_transport_ws_drop(&g_tr);
    for (int i = 0; i < 150 && !(g_st.st.attaches > att && g_st.st.attached); i++)
        run(0.02);
    assert_true(g_st.st.attached);
    assert_true(g_st.st.attaches > att);
    assert_string_equal(g_st.st.instance, inst_before);
    uint64_t applied0 = g_st.st.applied_seq;
    for (int i = 0; i < 100 && g_st.st.applied_seq == applied0; i++)
        run(0.02);
    assert_true(g_st.st.applied_seq > applied0);

    /* Server lost: the station says so and keeps trying. */
    fs_gwc_close(g_obs.g);
    g_obs.g = NULL;
    rig_server_stop(&g_srv, 5);
    for (int i = 0; i < 100 && g_st.st.attached; i++)
        run(0.02);
    assert_false(g_st.st.attached);
    assert_true(g_st.st.error[0] != 0);
    /* Restarted on the same port: re-attached (a new instance, the old one
     * died with the server), commands applied again. */
    static const char *const extra[] = {"--no-boot", NULL};
    assert_int_equal(rig_server_start(&g_srv, FIELDSIMD, extra, "test_joy_station.server.log", 30,
                                      err, sizeof err),
                     0);
    unsigned attaches = g_st.st.attaches;
    uint64_t applied = g_st.st.applied_seq;
    for (int i = 0; i < 300 && !(g_st.st.attached && g_st.st.applied_seq > applied); i++)
        run(0.02);
    assert_true(g_st.st.attached);
    assert_true(g_st.st.attaches > attaches);
    assert_true(g_st.st.applied_seq > applied);
    SDL_JoystickClose(j);
}

/* Over WebSocket the mapping is checked against the command fields the
 * server announces in list_models, at attach: an element past the server's
 * count or a field the server's machine does not have fails the attach with
 * the reason; the shipped mapping attaches. */
static void test_ws_mapping_checked_against_server(void **st)
{
    (void)st;
    char err[256];
    joy_config cfg;
    assert_int_equal(
        joy_config_load(FS_SOURCE_DIR "/config/joystick-forwarder.json", &cfg, err, sizeof err), 0);
    joy_mapping bad_index = cfg.map, bad_name = cfg.map;
    bad_index.axes[0].index = 7; /* "axis" has 3 elements on the server */
    snprintf(bad_name.axes[0].field, sizeof bad_name.axes[0].field, "no_such_field");
    const joy_mapping *cases[] = {&bad_index, &bad_name, &cfg.map};
    for (int k = 0; k < 3; k++) {
        joy_transport t = {0};
        assert_int_equal(joy_transport_ws(&t, "127.0.0.1", g_srv.port, NULL), 0);
        joy_transport_ws_check(&t, cases[k]);
        char inst[64] = "";
        err[0] = 0;
        int rc = t.ops->attach(t.impl, "forwarder", "{\"control\": \"joystick\"}", 1, 0, 10, inst,
                               sizeof inst, err, sizeof err);
        if (k < 2) {
            assert_int_equal(rc, -1);
            assert_non_null(strstr(err, "does not fit the server's forwarder"));
        } else {
            assert_int_equal(rc, 0);
            t.ops->detach(t.impl);
        }
        joy_transport_destroy(&t);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_ws_mapping_checked_against_server),
        cmocka_unit_test(test_station_end_to_end),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
