/* test_create_rule.c — one rule for instance options from outside the
 * process: the gateway's create options (gw_create_options) and the config
 * file's defaults (fs_config_parse) accept and refuse exactly what
 * fs_instance_options_check does, and that is the table below, written out
 * by hand from the documented bounds (docs/protocol.md, "Security and
 * limits"). The DDS create request uses the same function (dds_requests.c;
 * its refusals are in tests/dds). */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>

#include "config.h"
#include "engine.h"
#include "gw_proto.h"

typedef struct {
    double dt, rtf, publish_hz;
    int ok;
} row;

static const row TABLE[] = {
    {0.001, 1, 50, 1},      {1e-5, 1, 50, 1},      {1.0, 1, 50, 1},          {0.99e-5, 1, 50, 0},
    {1e-300, 1, 50, 0},     {1.0000001, 1, 50, 0}, {-0.001, 1, 50, 0},       {0.001, 0, 50, 1},
    {0.001, 0.001, 50, 1},  {0.001, 1000, 50, 1},  {0.001, 0.000999, 50, 0}, {0.001, 1e-320, 50, 0},
    {0.001, 1000.5, 50, 0}, {0.001, -1, 50, 0},    {0.001, 1, 0, 1},         {0.001, 1, 0.01, 1},
    {0.001, 1, 10000, 1},   {0.001, 1, 0.009, 0},  {0.001, 1, 1e-300, 0},    {0.001, 1, 10000.5, 0},
    {0.001, 1, -3, 0},
};

static void test_check_gateway_and_config_agree_with_the_table(void **state)
{
    (void)state;
    for (size_t i = 0; i < sizeof TABLE / sizeof TABLE[0]; i++) {
        const row *t = &TABLE[i];
        fs_instance_options o;
        fs_instance_options_default(&o);
        o.dt = t->dt, o.rtf = t->rtf, o.publish_hz = t->publish_hz;
        char why[120] = "";
        int ok = fs_instance_options_check(&o, why, sizeof why) == FS_OK;
        if (ok != t->ok)
            fail_msg("row %zu: check says %d", i, ok);
        if (!ok)
            assert_true(why[0] != 0);

        json_t *j =
            json_pack("{s:f, s:f, s:f}", "dt", t->dt, "rtf", t->rtf, "publish_hz", t->publish_hz);
        gw_error e;
        fs_instance_options g;
        int gok = gw_create_options(j, &g, &e) == 0;
        json_decref(j);
        if (gok != t->ok)
            fail_msg("row %zu: gateway says %d", i, gok);
        if (!gok)
            assert_int_equal(e.code, GW_E_BAD_REQUEST);

        char text[256], err[256];
        snprintf(text, sizeof text,
                 "{\"defaults\": {\"dt\": %.17g, \"rate\": %.17g, "
                 "\"publish_hz\": %.17g}}",
                 t->dt, t->rtf, t->publish_hz);
        fs_config cfg;
        int cok = fs_config_parse(&cfg, text, "test", err, sizeof err) == 0;
        if (cok)
            fs_config_free(&cfg);
        if (cok != t->ok)
            fail_msg("row %zu: config says %d (%s)", i, cok, err);
    }
}

static void test_lockstep_timeout_and_fallback(void **state)
{
    (void)state;
    fs_instance_options o;
    fs_instance_options_default(&o);
    const double timeouts[] = {0, 1e-3, 3600, 0.9e-3, 3600.5, -1, 1e9};
    const int ok[] = {1, 1, 1, 0, 0, 0, 0};
    for (size_t i = 0; i < 7; i++) {
        o.lockstep_timeout_s = timeouts[i];
        assert_int_equal(fs_instance_options_check(&o, NULL, 0) == FS_OK, ok[i]);
    }
    o.lockstep_timeout_s = 1;
    o.lockstep_fallback = (fs_lockstep_fallback)7;
    assert_int_equal(fs_instance_options_check(&o, NULL, 0), FS_EINVAL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_check_gateway_and_config_agree_with_the_table),
        cmocka_unit_test(test_lockstep_timeout_and_fallback),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
