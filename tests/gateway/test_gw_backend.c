/* test_gw_backend.c — the typed edge of the gateway's backend: instance ids
 * parsed once from the wire (gw_proto.c), create options typed there, and
 * the one directory encoder (gw_directory.c) writing every backend's rows
 * with the same keys. Expectations are the rules docs/protocol.md states,
 * written out here by hand. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>
#include <cmocka.h>

#include "gw_directory.h"
#include "gw_proto.h"
#include "test_cart.h"

static gw_iid iid_of(const char *msg)
{
    gw_request r;
    gw_error e;
    memset(&r, 0, sizeof r);
    int rc = gw_request_parse(msg, strlen(msg), &r, &e);
    gw_iid id = rc == 0 ? r.iid : (gw_iid)-1;
    gw_request_free(&r);
    return id;
}

static void test_instance_ids_parsed_once(void **st)
{
    (void)st;
    assert_int_equal(iid_of("{\"op\":\"destroy\",\"instance\":\"42\"}"), 42);
    assert_int_equal(iid_of("{\"op\":\"destroy\",\"instance\":42}"), 42);
    /* A DDS id: server 7, local id 3. */
    assert_true(iid_of("{\"op\":\"destroy\",\"instance\":\"30064771075\"}") ==
                ((gw_iid)7 << 32 | 3));
    assert_true(iid_of("{\"op\":\"destroy\",\"instance\":\"18446744073709551615\"}") == UINT64_MAX);
    /* Not a canonical number: names no instance (0, later "not found"). */
    assert_int_equal(iid_of("{\"op\":\"destroy\",\"instance\":\"18446744073709551616\"}"), 0);
    assert_int_equal(iid_of("{\"op\":\"destroy\",\"instance\":\"0042\"}"), 0);
    assert_int_equal(iid_of("{\"op\":\"destroy\",\"instance\":\"4x\"}"), 0);
    assert_int_equal(iid_of("{\"op\":\"destroy\",\"instance\":\"-1\"}"), 0);
}

static void test_create_options_typed(void **st)
{
    (void)st;
    const char *msg = "{\"op\":\"create\",\"model\":\"testcart\",\"options\":{\"dt\":0.002,"
                      "\"paused\":true,\"server\":\"7\"}}";
    gw_request r;
    gw_error e;
    memset(&r, 0, sizeof r);
    assert_int_equal(gw_request_parse(msg, strlen(msg), &r, &e), 0);
    assert_true(r.copts.has_dt && !r.copts.has_rtf && !r.copts.has_publish_hz);
    assert_true(r.copts.engine.dt == 0.002);
    assert_true(r.copts.engine.rtf == 1.0); /* the engine's default */
    assert_int_equal(r.copts.engine.start_paused, 1);
    assert_true(r.copts.has_server && r.copts.server_id == 7);
    gw_request_free(&r);
    msg = "{\"op\":\"create\",\"model\":\"testcart\",\"options\":{\"server\":\"local\"}}";
    assert_int_equal(gw_request_parse(msg, strlen(msg), &r, &e), 0);
    assert_true(r.copts.has_server && r.copts.server_id == 0);
    gw_request_free(&r);
    msg = "{\"op\":\"create\",\"model\":\"testcart\",\"options\":{\"server\":\"elsewhere\"}}";
    assert_int_equal(gw_request_parse(msg, strlen(msg), &r, &e), -1);
    assert_int_equal(e.code, GW_E_NOT_FOUND);
    gw_request_free(&r);
}

static void keys_of(const json_t *o, char *out, size_t cap)
{
    out[0] = 0;
    const char *k;
    json_t *v;
    json_object_foreach((json_t *)o, k, v)
    {
        strncat(out, k, cap - strlen(out) - 1);
        strncat(out, ",", cap - strlen(out) - 1);
    }
}

/* A local engine's row and a DDS directory row come out with the same keys;
 * what a DDS entry does not carry is null, not a made-up 0. */
static void test_one_encoder_same_keys(void **st)
{
    (void)st;
    gw_instance_row rows[2] = {
        {.id = 3,
         .model = &test_cart_model,
         .status = "running",
         .rtf = 1,
         .leased = 1,
         .have_engine_detail = 1,
         .cmd_seq = 9,
         .lockstep_timeout_s = 1.0,
         .step_cost_s = 2.5e-5},
        {.id = (gw_iid)7 << 32 | 3, .model = &test_cart_model, .server_id = 7, .status = "paused"},
    };
    json_t *a = gw_encode_instances(rows, 2);
    assert_int_equal(json_array_size(a), 2);
    char k0[512], k1[512];
    keys_of(json_array_get(a, 0), k0, sizeof k0);
    keys_of(json_array_get(a, 1), k1, sizeof k1);
    assert_string_equal(k0, k1);
    /* 16 + lock_step + step_cost_s + held_since, hold_reason */
    assert_int_equal(json_object_size(json_array_get(a, 0)), 20);
    assert_true(json_is_null(json_object_get(json_array_get(a, 0), "hold_reason")));
    json_t *o = json_array_get(a, 0);
    assert_string_equal(json_string_value(json_object_get(o, "id")), "3");
    assert_string_equal(json_string_value(json_object_get(o, "server")), "local");
    assert_string_equal(json_string_value(json_object_get(o, "model")), "testcart");
    assert_int_equal(json_integer_value(json_object_get(o, "cmd_seq")), 9);
    assert_true(json_real_value(json_object_get(o, "step_cost_s")) == 2.5e-5);
    o = json_array_get(a, 1);
    assert_string_equal(json_string_value(json_object_get(o, "id")), "30064771075");
    assert_string_equal(json_string_value(json_object_get(o, "server")), "7");
    assert_true(json_is_null(json_object_get(o, "cmd_seq")));
    assert_true(json_is_null(json_object_get(o, "step_cost_s"))); /* DDS carries none */
    json_decref(a);

    gw_server_row s[2] = {{.server_id = 0,
                           .host = "h",
                           .pid = 1,
                           .workers = 2,
                           .uptime_s = -1,
                           .n_worker_load = 2,
                           .worker_load = {0.1, 0.2}},
                          {.server_id = 7, .host = "h", .pid = 2, .version = "1", .uptime_s = 5}};
    a = gw_encode_servers(s, 2);
    assert_string_equal(json_string_value(json_object_get(json_array_get(a, 0), "name")), "local");
    assert_string_equal(json_string_value(json_object_get(json_array_get(a, 1), "name")), "7");
    assert_int_equal(json_array_size(json_object_get(json_array_get(a, 0), "worker_load")), 2);
    assert_true(json_is_null(json_object_get(json_array_get(a, 0), "uptime_s")));
    json_decref(a);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_instance_ids_parsed_once),
        cmocka_unit_test(test_create_options_typed),
        cmocka_unit_test(test_one_encoder_same_keys),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
