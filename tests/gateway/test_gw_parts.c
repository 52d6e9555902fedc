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
#include <unistd.h>
#include <cmocka.h>

#include "gw_config.h"
#include "gw_error.h"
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
    gw_sendq_init(&q, 1000, NULL);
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
    gw_sendq_init(&q, 100, NULL);
    assert_int_equal(gw_sendq_push(&q, big), 0);
    assert_int_equal(gw_sendq_push(&q, m[0]), -1);
    gw_sendq_clear(&q);
    gw_msg_unref(big);
    for (unsigned i = 0; i < 20; i++)
        gw_msg_unref(m[i]);
}

/* Two queues on one shared budget: the budget holds across both, a queue
 * over it is refused even when empty, and popping gives the bytes back. */
static void test_sendq_shared_budget(void **state)
{
    (void)state;
    gw_sendq_budget b = {0, 300};
    gw_sendq q1, q2;
    gw_sendq_init(&q1, 1000, &b);
    gw_sendq_init(&q2, 1000, &b);
    gw_msg *m = msg_of_len(100);
    assert_int_equal(gw_sendq_push(&q1, m), GW_SENDQ_OK);
    assert_int_equal(gw_sendq_push(&q2, m), GW_SENDQ_OK);
    assert_int_equal(gw_sendq_push(&q1, m), GW_SENDQ_OK);
    assert_int_equal(b.used, 300);
    gw_sendq q3;
    gw_sendq_init(&q3, 1000, &b);
    assert_int_equal(gw_sendq_push(&q3, m), GW_SENDQ_BUDGET); /* empty, but over budget */
    assert_int_equal(gw_sendq_push(&q2, m), GW_SENDQ_BUDGET);
    gw_msg_unref(gw_sendq_pop(&q1));
    assert_int_equal(b.used, 200);
    assert_int_equal(gw_sendq_push(&q3, m), GW_SENDQ_OK);
    gw_sendq_clear(&q1);
    gw_sendq_clear(&q2);
    gw_sendq_clear(&q3);
    assert_int_equal(b.used, 0);
    gw_msg_unref(m);
}

/* Every cut of a text with 1-4 byte characters, after repair, is valid UTF-8
 * by jansson's own check (a second implementation), and what was whole is
 * kept byte for byte. */
static void test_utf8_repair_makes_any_cut_encodable(void **state)
{
    (void)state;
    const char *text = "a\xc3\xa9"
                       "b\xe2\x82\xac"
                       "c\xf0\x9f\x98\x80"
                       "d";
    size_t n = strlen(text);
    for (size_t cut = 0; cut <= n; cut++) {
        char buf[64];
        memcpy(buf, text, cut);
        buf[cut] = 0;
        gw_utf8_repair(buf);
        json_t *j = json_string(buf);
        assert_non_null(j);
        json_decref(j);
        assert_int_equal(strlen(buf), cut); /* replaced, not removed */
    }
    char whole[] = "caf\xc3\xa9 \xe2\x82\xac";
    assert_int_equal(gw_utf8_repair(whole), 0);
    assert_string_equal(whole, "caf\xc3\xa9 \xe2\x82\xac");
    /* overlong, surrogate, above U+10FFFF, stray continuation: each replaced */
    char bad[] = "\xc0\xaf|\xed\xa0\x80|\xf4\x90\x80\x80|\x80";
    assert_int_equal(gw_utf8_repair(bad), 2 + 3 + 4 + 1);
    assert_string_equal(bad, "??|???|????|?");
    /* the error filler repairs what it formats: 39 a + a cut e-acute */
    gw_error e;
    gw_fail(&e, GW_E_UNKNOWN_OP, "unknown op \"%.40s\"",
            "aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa\xc3\xa9");
    json_t *j = json_string(e.message);
    assert_non_null(j);
    json_decref(j);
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
    json_t *lan = json_pack("{s:s, s:[{s:s, s:s}]}", "bind", "0.0.0.0", "tokens", "token",
                            "k7Qp2vXe9LmZr4Tw", "role", "operator");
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

    /* Beyond loopback: no short tokens, no example tokens, no "*" origin;
     * on loopback the same tokens are fine (tests, a single machine). */
    const char *refused[] = {"short-token", "example-admin-token", "change-me-1-and-more"};
    for (size_t i = 0; i < 3; i++) {
        json_t *x = json_pack("{s:s, s:[{s:s, s:s, s:s}]}", "bind", "::", "tokens", "token",
                              refused[i], "role", "admin", "name", "the-name");
        assert_int_equal(gw_config_parse(x, &c, err, sizeof err), -1);
        assert_null(strstr(err, refused[i])); /* named, never shown */
        assert_non_null(strstr(err, "the-name"));
        json_object_set_new(x, "bind", json_string("127.0.0.1"));
        assert_int_equal(gw_config_parse(x, &c, err, sizeof err), 0);
        json_decref(x);
    }
    json_t *star = json_pack("{s:[s]}", "origins", "*");
    assert_int_equal(gw_config_parse(star, &c, err, sizeof err), -1); /* local mode: admin */
    json_decref(star);
    json_t *dup = json_pack("{s:[{s:s, s:s}, {s:s, s:s}]}", "tokens", "token", "same-one", "role",
                            "admin", "token", "same-one", "role", "observer");
    assert_int_equal(gw_config_parse(dup, &c, err, sizeof err), -1);
    json_decref(dup);

    /* The hang-up must come after the ping (libwebsockets would hang up on
     * every client before pinging it): equal or earlier is refused by name,
     * also when one of the two is the default (ping_s 10, hangup_s 30). */
    const int pings[][2] = {{10, 10}, {20, 10}, {40, -1}, {-1, 5}};
    for (size_t i = 0; i < sizeof pings / sizeof pings[0]; i++) {
        json_t *x = json_object();
        if (pings[i][0] >= 0)
            json_object_set_new(x, "ping_s", json_integer(pings[i][0]));
        if (pings[i][1] >= 0)
            json_object_set_new(x, "hangup_s", json_integer(pings[i][1]));
        assert_int_equal(gw_config_parse(x, &c, err, sizeof err), -1);
        assert_non_null(strstr(err, "hangup_s"));
        assert_non_null(strstr(err, "ping_s"));
        json_decref(x);
    }
    json_t *ping_ok = json_pack("{s:i, s:i}", "ping_s", 10, "hangup_s", 11);
    assert_int_equal(gw_config_parse(ping_ok, &c, err, sizeof err), 0);
    assert_true(c.ping_s == 10 && c.hangup_s == 11);
    json_decref(ping_ok);

    /* tokens_file: an array or {"tokens": [...]}; not both with "tokens". */
    char path[] = "/tmp/gw_tokens_XXXXXX";
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    const char *body = "{\"tokens\": [{\"token\": \"k7Qp2vXe9LmZr4Tw-file\", "
                       "\"role\": \"observer\", \"name\": \"from-file\"}]}";
    assert_int_equal(write(fd, body, strlen(body)), (ssize_t)strlen(body));
    close(fd);
    json_t *tf = json_pack("{s:s, s:s}", "bind", "0.0.0.0", "tokens_file", path);
    assert_int_equal(gw_config_parse(tf, &c, err, sizeof err), 0);
    assert_int_equal(c.n_tokens, 1);
    assert_string_equal(c.tokens[0].name, "from-file");
    assert_int_equal(c.tokens[0].role, GW_ROLE_OBSERVER);
    json_object_set_new(tf, "tokens", json_array());
    assert_int_equal(gw_config_parse(tf, &c, err, sizeof err), -1);
    json_decref(tf);
    unlink(path);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_idmap_matches_reference),
        cmocka_unit_test(test_sendq_is_bounded_fifo),
        cmocka_unit_test(test_sendq_shared_budget),
        cmocka_unit_test(test_utf8_repair_makes_any_cut_encodable),
        cmocka_unit_test(test_command_decode_roundtrip),
        cmocka_unit_test(test_config_rules),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
