/* test_joy_map.c — the pure gamepad -> command mapping (clients/joystick/joy_map.h)
 * and the mapping files in config/, checked against the machines' own
 * command field tables. */
#include "fs_test.h"

#include <stdlib.h>
#include <string.h>

#include "joy_map.h"
#include "joy_mapfile.h"
#include "catalog.h"

static joy_mapping one_axis(double deadband, double expo, double rate_limit)
{
    joy_mapping m;
    memset(&m, 0, sizeof m);
    strcpy(m.machine, "test");
    m.n_axes = 1;
    strcpy(m.axes[0].field, "axis");
    m.axes[0].source = JOY_AXIS_LEFTX;
    m.axes[0].minus = JOY_NONE;
    m.axes[0].deadband = deadband;
    m.axes[0].expo = expo;
    m.axes[0].scale = 1;
    m.axes[0].rate_limit = rate_limit;
    return m;
}

/* The dead band: zero inside, continuous at its edge, full scale at full
 * deflection, odd symmetry, and linear in between (without expo) with slope
 * 1/(1-db), which is the definition of the rescaled band. */
static void test_deadband_shape(void **st)
{
    (void)st;
    const double db = 0.1;
    assert_close_abs(joy_shape(0.0, db, 0), 0, 0);
    assert_close_abs(joy_shape(0.0999, db, 0), 0, 0);
    assert_close_abs(joy_shape(-0.0999, db, 0), 0, 0);
    assert_close_abs(joy_shape(db + 1e-9, db, 0), 0, 1e-8);
    assert_close_abs(joy_shape(1.0, db, 0), 1.0, 1e-15);
    assert_close_abs(joy_shape(-1.0, db, 0), -1.0, 1e-15);
    for (double x = 0.2; x <= 1.0; x += 0.1) {
        assert_close_abs(joy_shape(x, db, 0), (x - db) / (1 - db), 1e-15);
        assert_close_abs(joy_shape(-x, db, 0), -joy_shape(x, db, 0), 0);
    }
    /* Out of range and non-finite input cannot produce more than full scale. */
    assert_close_abs(joy_shape(7.0, db, 0), 1.0, 0);
    assert_close_abs(joy_shape(NAN, db, 0), 0.0, 0);
}

/* Expo keeps the end points and bends the middle: y = (1-e)u + e u^3. At
 * u = 0.5, e = 1 that is 0.125. Monotonic over the range. */
static void test_expo(void **st)
{
    (void)st;
    assert_close_abs(joy_shape(0.5, 0, 1), 0.125, 1e-15);
    assert_close_abs(joy_shape(1.0, 0, 0.7), 1.0, 1e-15);
    double prev = -2;
    for (double x = -1; x <= 1.0001; x += 0.01) {
        double y = joy_shape(x, 0.05, 0.4);
        assert_true(y >= prev);
        prev = y;
    }
}

/* The rate limit: the output never changes by more than rate*dt per tick,
 * and reaches the target in ceil(|target|/(rate*dt)) ticks. */
static void test_rate_limit(void **st)
{
    (void)st;
    joy_mapping m = one_axis(0, 0, 2.0); /* full scale in 0.5 s (docs/models.md S10) */
    joy_map_state s;
    joy_map_reset(&s);
    joy_input in = {0};
    joy_output out;
    const double dt = 0.02;
    joy_map_step(&m, &in, dt, &s, &out); /* centred */
    in.axis[JOY_AXIS_LEFTX] = 1.0;
    double prev = out.value[0];
    int ticks = 0;
    while (out.value[0] < 1.0 && ticks < 1000) {
        joy_map_step(&m, &in, dt, &s, &out);
        assert_true(out.value[0] - prev <= 2.0 * dt + 1e-12);
        prev = out.value[0];
        ticks++;
    }
    assert_int_equal(ticks, (int)ceil(1.0 / (2.0 * dt) - 1e-9));
    /* Back down is limited too. */
    in.axis[JOY_AXIS_LEFTX] = -1.0;
    joy_map_step(&m, &in, dt, &s, &out);
    assert_close_abs(out.value[0], 1.0 - 2.0 * dt, 1e-12);
}

/* Neutral: every output at its neutral value at once, regardless of the
 * rate limit (a lost pad must stop the machine now); the limiter then
 * restarts from neutral. */
static void test_neutral_bypasses_rate_limit(void **st)
{
    (void)st;
    joy_mapping m = one_axis(0, 0, 1.0);
    m.axes[0].neutral = 0.25;
    joy_map_state s;
    joy_map_reset(&s);
    joy_input in = {0};
    in.axis[JOY_AXIS_LEFTX] = 0.5;
    joy_output out;
    joy_map_step(&m, &in, 0.01, &s, &out); /* first tick: not limited from 0 */
    assert_close_abs(out.value[0], 0.75, 1e-15);
    joy_map_neutral(&m, &s, &out);
    assert_close_abs(out.value[0], 0.25, 0);
    in.axis[JOY_AXIS_LEFTX] = 1.0;
    joy_map_step(&m, &in, 0.01, &s, &out);
    assert_close_abs(out.value[0], 0.25 + 0.01, 1e-12);
}

/* Two triggers make one bipolar axis; invert and scale. */
static void test_triggers_invert_scale(void **st)
{
    (void)st;
    joy_mapping m = one_axis(0, 0, 0);
    m.axes[0].source = JOY_AXIS_TRIGGERRIGHT;
    m.axes[0].minus = JOY_AXIS_TRIGGERLEFT;
    m.axes[0].scale = 0.5;
    m.axes[0].invert = 1;
    joy_map_state s;
    joy_map_reset(&s);
    joy_input in = {0};
    joy_output out;
    in.axis[JOY_AXIS_TRIGGERRIGHT] = 0.8;
    in.axis[JOY_AXIS_TRIGGERLEFT] = 0.2;
    joy_map_step(&m, &in, 0.01, &s, &out);
    assert_close_abs(out.value[0], -0.5 * 0.6, 1e-15);
    in.axis[JOY_AXIS_TRIGGERRIGHT] = 0;
    in.axis[JOY_AXIS_TRIGGERLEFT] = 1;
    joy_map_step(&m, &in, 0.01, &s, &out);
    assert_close_abs(out.value[0], 0.5, 1e-15);
}

/* Buttons: an event counts press edges (holding is one press, a button held
 * at start-up is none), a toggle flips on each press, hold follows the
 * button. Two bindings on one button see the same edge. */
static void test_buttons(void **st)
{
    (void)st;
    joy_mapping m;
    memset(&m, 0, sizeof m);
    m.n_buttons = 3;
    m.buttons[0] = (joy_button_binding){.field = "trip", .button = 0, .kind = JOY_BTN_EVENT};
    m.buttons[1] = (joy_button_binding){.field = "cartesian", .button = 0, .kind = JOY_BTN_TOGGLE};
    m.buttons[2] = (joy_button_binding){.field = "brake", .button = 3, .kind = JOY_BTN_HOLD};
    joy_map_state s;
    joy_map_reset(&s);
    joy_input in = {0};
    joy_output out;
    in.button[0] = 1; /* held at start */
    joy_map_step(&m, &in, 0.02, &s, &out);
    assert_int_equal(out.events[0], 0);
    assert_int_equal(out.level[1], 0);
    static const uint8_t seq[] = {0, 1, 1, 1, 0, 1, 0, 0, 1};
    unsigned presses = 0, toggles = 0;
    for (size_t k = 0; k < sizeof seq; k++) {
        in.button[0] = seq[k];
        in.button[3] = (uint8_t)(k & 1);
        joy_map_step(&m, &in, 0.02, &s, &out);
        presses += out.events[0];
        toggles = out.level[1];
        assert_int_equal(out.level[2], k & 1);
    }
    /* Rising edges of seq: at indices 1, 5, 8. */
    assert_int_equal(presses, 3);
    assert_int_equal(toggles, 1); /* flipped three times from 0 */
}

/* The mapping files parse, and each binding matches its machine's command
 * field table (name, type, index) — the model is the independent authority. */
static void check_file(const char *name, const char *machine)
{
    char path[512], err[256];
    snprintf(path, sizeof path, "%s/config/%s", FS_SOURCE_DIR, name);
    joy_config cfg;
    if (joy_config_load(path, &cfg, err, sizeof err) != 0)
        fail_msg("%s", err);
    assert_string_equal(cfg.map.machine, machine);
    assert_true(cfg.map.n_axes >= 3);
    const fs_model *mdl = fs_catalog_find(machine);
    if (!mdl) {
        print_message("(%s model not in this build: field check skipped)\n", machine);
        return;
    }
    if (joy_mapping_check(&cfg.map, mdl->command_fields, mdl->n_command_fields, err, sizeof err) !=
        0)
        fail_msg("%s: %s", name, err);
    /* Applying full deflection writes exactly the bound elements of a
     * neutral command and nothing else. */
    unsigned char *p = malloc(mdl->params_size), *c0 = malloc(mdl->command_size),
                  *c1 = malloc(mdl->command_size);
    mdl->params_default(p);
    assert_int_equal(mdl->params_finalize(p, err, sizeof err), 0);
    mdl->command_neutral(p, c0);
    memcpy(c1, c0, mdl->command_size);
    joy_output out;
    memset(&out, 0, sizeof out);
    for (unsigned i = 0; i < cfg.map.n_axes; i++)
        out.value[i] = 0.5 + i;
    joy_apply_to_command(&cfg.map, &out, mdl->command_fields, mdl->n_command_fields, c1);
    size_t changed = 0;
    for (size_t b = 0; b + sizeof(double) <= mdl->command_size; b += sizeof(double))
        changed += memcmp(c0 + b, c1 + b, sizeof(double)) != 0;
    assert_int_equal(changed, cfg.map.n_axes);
    free(p);
    free(c0);
    free(c1);
}

static void test_mapping_files(void **st)
{
    (void)st;
    check_file("joystick-forwarder.json", "forwarder");
    check_file("joystick-shovel.json", "shovel");
}

/* Typos are errors, not silently unmapped sticks. */
static void test_mapping_errors(void **st)
{
    (void)st;
    joy_config cfg;
    char err[256];
    assert_int_equal(joy_config_parse("{\"machine\":\"x\",\"axes\":[{\"field\":\"axis\","
                                      "\"source\":\"leftz\"}]}",
                                      &cfg, err, sizeof err),
                     -1);
    assert_non_null(strstr(err, "leftz"));
    assert_int_equal(joy_config_parse("{\"machine\":\"x\",\"axis\":[]}", &cfg, err, sizeof err),
                     -1);
    assert_int_equal(joy_config_parse("{\"machine\":\"x\",\"axes\":[{\"field\":\"axis\","
                                      "\"source\":\"leftx\",\"deadband\":1.5}]}",
                                      &cfg, err, sizeof err),
                     -1);
    /* A field table that lacks the bound element is caught. */
    static const fs_field fields[] = {{"axis", FS_FIELD_F64, 0, 2, "1", ""},
                                      {"trip", FS_FIELD_U32, 16, 1, "", ""}};
    assert_int_equal(joy_config_parse("{\"machine\":\"x\",\"axes\":[{\"field\":\"axis\","
                                      "\"index\":2,\"source\":\"leftx\"}]}",
                                      &cfg, err, sizeof err),
                     0);
    assert_int_equal(joy_mapping_check(&cfg.map, fields, 2, err, sizeof err), -1);
    assert_int_equal(joy_config_parse("{\"machine\":\"x\",\"buttons\":[{\"field\":\"axis\","
                                      "\"button\":\"a\"}]}",
                                      &cfg, err, sizeof err),
                     0);
    assert_int_equal(joy_mapping_check(&cfg.map, fields, 2, err, sizeof err), -1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_deadband_shape),
        cmocka_unit_test(test_expo),
        cmocka_unit_test(test_rate_limit),
        cmocka_unit_test(test_neutral_bypasses_rate_limit),
        cmocka_unit_test(test_triggers_invert_scale),
        cmocka_unit_test(test_buttons),
        cmocka_unit_test(test_mapping_files),
        cmocka_unit_test(test_mapping_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
