/* test_gw_parts.c — the gateway's pure parts against independent
 * expectations: the id map against a plain array (a second implementation),
 * the send queue's byte bound, command decoding against the values encoded
 * back out, and the config rules. */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "gw_config.h"
#include "gw_fields.h"
#include "gw_idmap.h"
#include "gw_msg.h"
#include "gw_sendq.h"
#include "test_cart.h"

/* Random insert/replace/delete on a small key range, checked after every
 * operation against a direct-indexed array; enough churn to force rebuilds. */
static void test_idmap_matches_reference(void **state)
{
    (void)state;
    enum { KEYS = 5000, OPS = 200000 };
    gw_idmap *m = calloc(1, sizeof *m);
    void **ref = calloc(KEYS + 1, sizeof *ref);
    unsigned n = 0;
    uint64_t rng = 88172645463325252ull;
    for (int i = 0; i < OPS; i++) {
        rng ^= rng << 13, rng ^= rng >> 7, rng ^= rng << 17;
        uint64_t k = 1 + rng % KEYS;
        uint64_t id = k * 0x100000001ull; /* DDS-style ids: server << 32 | local */
        if ((rng >> 40) % 3) {
            void *v = (void *)(uintptr_t)(i + 1);
            int rc = gw_idmap_put(m, id, v);
            if (rc == 0) {
                n += ref[k] == NULL;
                ref[k] = v;
            } else {
                assert_true(ref[k] == NULL && n >= GW_IDMAP_CAP / 2); /* full only when full */
            }
        } else {
            gw_idmap_del(m, id);
            n -= ref[k] != NULL;
            ref[k] = NULL;
        }
        uint64_t probe = 1 + (rng >> 20) % KEYS;
        assert_ptr_equal(gw_idmap_get(m, probe * 0x100000001ull), ref[probe]);
        assert_int_equal(m->used, n);
    }
    for (uint64_t k = 1; k <= KEYS; k++)
        assert_ptr_equal(gw_idmap_get(m, k * 0x100000001ull), ref[k]);
    assert_int_equal(gw_idmap_put(m, 0, ref), -1); /* 0 is never an id */
    free(ref);
    free(m);
}

/* {"a":"xxx…"}: compact JSON of exactly len bytes (len >= 8). */
static gw_msg *msg_of_len(size_t len)
{
    char text[256];
    memset(text, 'x', sizeof text);
    json_t *o = json_pack("{s:s%}", "a", text, len - 8);
    gw_msg *m = gw_msg_from_json(o);
    json_decref(o);
    return m;
}

static void test_sendq_is_bounded_fifo(void **state)
{
    (void)state;
    gw_sendq q;
    gw_sendq_init(&q, 1000);
    gw_msg *m[20];
    size_t total = 0;
    unsigned pushed = 0;
    for (unsigned i = 0; i < 20; i++) {
        m[i] = msg_of_len(40 + 10 * i);
        assert_int_equal(m[i]->len, 40 + 10 * i);
        if (total + m[i]->len <= 1000) {
            assert_int_equal(gw_sendq_push(&q, m[i]), 0);
            total += m[i]->len;
            pushed++;
        } else {
            assert_int_equal(gw_sendq_push(&q, m[i]), -1);
        }
        assert_int_equal(q.bytes, total);
    }
    assert_true(total <= 1000);
    assert_int_equal(q.count, pushed);
    for (unsigned i = 0; i < pushed; i++) {
        gw_msg *x = gw_sendq_pop(&q);
        assert_ptr_equal(x, m[i]); /* FIFO, and shared, not copied */
        gw_msg_unref(x);
    }
    assert_null(gw_sendq_pop(&q));
    assert_int_equal(q.bytes, 0);
    /* An empty queue takes one message even above the bound. */
    gw_msg *big = msg_of_len(250);
    gw_sendq_init(&q, 100);
    assert_int_equal(gw_sendq_push(&q, big), 0);
    assert_int_equal(gw_sendq_push(&q, m[0]), -1);
    gw_sendq_clear(&q);
    gw_msg_unref(big);
    for (unsigned i = 0; i < 20; i++)
        gw_msg_unref(m[i]);
}

static void test_command_decode_roundtrip(void **state)
{
    (void)state;
    const fs_model *md = &test_cart_model;
    test_cart_command c;
    memset(&c, 0, sizeof c);
    gw_error e;
    json_t *vals =
        json_pack("{s:f, s:[f,f], s:i}", "force", -12.5, "target", 0.25, 1e-3, "brake", 7);
    json_t *ev = json_pack("[s, s]", "brake", "brake");
    assert_int_equal(
        gw_decode_command(md->command_fields, md->n_command_fields, sizeof c, vals, ev, &c, &e), 0);
    assert_true(c.force == -12.5 && c.target[0] == 0.25 && c.target[1] == 1e-3);
    assert_int_equal(c.brake, 9); /* set to 7, then two events */
    /* Encoding the command back through the same table gives the input. */
    gw_mask all;
    assert_int_equal(gw_mask_select(md->command_fields, md->n_command_fields, NULL, &all, &e), 0);
    json_t *out = gw_encode_fields(md->command_fields, md->n_command_fields, &c, &all);
    assert_true(json_real_value(json_object_get(out, "force")) == -12.5);
    assert_true(json_real_value(json_array_get(json_object_get(out, "target"), 1)) == 1e-3);
    assert_int_equal(json_integer_value(json_object_get(out, "brake")), 9);
    json_decref(out);
    /* All or nothing: a bad second field leaves the first unapplied. */
    test_cart_command before = c;
    json_t *bad = json_pack("{s:f, s:s}", "force", 99.0, "target", "x");
    assert_int_equal(
        gw_decode_command(md->command_fields, md->n_command_fields, sizeof c, bad, NULL, &c, &e),
        -1);
    assert_int_equal(e.code, GW_E_BAD_REQUEST);
    assert_memory_equal(&c, &before, sizeof c);
    json_decref(bad);
    json_decref(vals);
    json_decref(ev);
}

static void test_config_rules(void **state)
{
    (void)state;
    gw_config c;
    char err[200];
    assert_int_equal(gw_config_parse(NULL, &c, err, sizeof err), 0);
    assert_true(c.local_mode && c.port == 8080 && strcmp(c.bind, "127.0.0.1") == 0);
    json_t *open_lan = json_pack("{s:s}", "bind", "0.0.0.0");
    assert_int_equal(gw_config_parse(open_lan, &c, err, sizeof err), -1);
    json_t *lan = json_pack("{s:s, s:[{s:s, s:s}]}", "bind", "0.0.0.0", "tokens", "token", "t1",
                            "role", "operator");
    assert_int_equal(gw_config_parse(lan, &c, err, sizeof err), 0);
    assert_false(c.local_mode);
    assert_int_equal(c.n_tokens, 1);
    assert_int_equal(c.tokens[0].role, GW_ROLE_OPERATOR);
    json_t *typo = json_pack("{s:i}", "prot", 1);
    assert_int_equal(gw_config_parse(typo, &c, err, sizeof err), -1);
    json_t *badrole = json_pack("{s:[{s:s, s:s}]}", "tokens", "token", "t", "role", "root");
    assert_int_equal(gw_config_parse(badrole, &c, err, sizeof err), -1);
    json_decref(open_lan);
    json_decref(lan);
    json_decref(typo);
    json_decref(badrole);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_idmap_matches_reference),
        cmocka_unit_test(test_sendq_is_bounded_fifo),
        cmocka_unit_test(test_command_decode_roundtrip),
        cmocka_unit_test(test_config_rules),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
