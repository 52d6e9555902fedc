/* test_gw_server.c — the gateway's lifecycle and its cheap paths, in-process:
 * stopping while engine events keep arriving from other threads (under TSan
 * and ASan a wake-up reaching a destroyed lws context is a finding), and
 * /metrics counting instances without building a listing (a stub backend
 * counts the listings asked of it). */
#include <pthread.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stdatomic.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "catalog.h"
#include "engine.h"
#include "gateway.h"
#include "gw_internal.h"
#include "test_cart.h"

typedef struct churn {
    fs_engine *e;
    atomic_int stop;
    atomic_uint rounds;
} churn;

/* Create and destroy instances as fast as possible: every one is two
 * lifecycle events, delivered on this thread to the gateway's backend,
 * which wakes the gateway's service thread. */
static void *churn_main(void *arg)
{
    churn *c = arg;
    void *params = malloc(test_cart_model.params_size + 1);
    test_cart_model.params_default(params);
    while (!atomic_load(&c->stop)) {
        fs_instance_id id;
        if (fs_engine_create_instance(c->e, &test_cart_model, params, NULL, &id) == FS_OK)
            fs_engine_destroy_instance(c->e, id);
        atomic_fetch_add(&c->rounds, 1);
    }
    free(params);
    return NULL;
}

static void test_stop_while_engine_events_arrive(void **state)
{
    (void)state;
    fs_engine_config ec;
    fs_engine_config_default(&ec);
    ec.n_workers = 1;
    char err[256];
    fs_engine *e = fs_engine_create(&ec, err, sizeof err);
    assert_non_null(e);
    assert_int_equal(fs_engine_start(e), FS_OK);
    churn c = {e, 0, 0};
    pthread_t t;
    assert_int_equal(pthread_create(&t, NULL, churn_main, &c), 0);
    for (int i = 0; i < 20; i++) {
        json_t *cfg = json_pack("{s:i}", "port", 0);
        fs_gateway *gw = fs_gateway_create(e, NULL, cfg, err, sizeof err);
        json_decref(cfg);
        assert_non_null(gw);
        assert_int_equal(fs_gateway_start(gw, err, sizeof err), 0);
        unsigned r0 = atomic_load(&c.rounds);
        while (atomic_load(&c.rounds) < r0 + 20) /* events are flowing into this gateway */
            sched_yield();
        fs_gateway_stop(gw); /* ... and keep flowing while it stops */
        fs_gateway_destroy(gw);
    }
    atomic_store(&c.stop, 1);
    pthread_join(t, NULL);
    assert_true(atomic_load(&c.rounds) > 0);
    fs_engine_destroy(e);
}

/* ---- /metrics on a stub backend ---------------------------------------- */

static unsigned listings;

static size_t stub_instances(void *impl, gw_instance_row *out, size_t cap)
{
    (void)impl, (void)out, (void)cap;
    listings++;
    return 0;
}

static size_t stub_servers(void *impl, gw_server_row *out, size_t cap)
{
    (void)impl, (void)out, (void)cap;
    listings++;
    return 0;
}

static uint64_t stub_late(void *impl)
{
    (void)impl;
    return 7;
}

static const gw_backend_ops STUB = {
    .list_instances = stub_instances, .list_servers = stub_servers, .late_steps = stub_late};

static double metric(const char *text, const char *name)
{
    char key[128];
    snprintf(key, sizeof key, "\n%s ", name);
    const char *p = strstr(text, key);
    return p ? atof(p + strlen(key)) : -1;
}

static void test_metrics_count_without_listing(void **state)
{
    (void)state;
    fs_gateway *gw = calloc(1, sizeof *gw);
    char err[200];
    assert_int_equal(gw_config_parse(NULL, &gw->cfg, err, sizeof err), 0);
    gw->be.ops = &STUB;
    /* The directory the service thread keeps: three instances. */
    gw->directory = json_pack("[{s:s}, {s:s}, {s:s}]", "id", "1", "id", "2", "id", "3");
    /* /metrics' own listing (the stub has none) is made at most once a second */
    gw->queued.used = 1234;
    char *buf = malloc(16384);
    listings = 0;
    for (int i = 0; i < 100; i++) {
        size_t n = gw_metrics_text(gw, buf, 16384);
        assert_true(n > 0 && n < 16384);
    }
    buf[16383] = 0;
    assert_true(listings <= 2); /* 100 scrapes in well under a second: one listing */
    assert_true(metric(buf, "fieldsim_gateway_queued_bytes") == 1234);
    assert_true(metric(buf, "fieldsim_late_steps_total") == 7);
    free(buf);
    json_decref(gw->directory);
    json_decref(gw->metrics_dir);
    free(gw);
}

int main(void)
{
    fs_catalog_add(&test_cart_model);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_stop_while_engine_events_arrive),
        cmocka_unit_test(test_metrics_count_without_listing),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
