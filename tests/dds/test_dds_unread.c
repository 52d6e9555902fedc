/* test_dds_unread.c — the DDS adapter writes states only when a reader can
 * receive them. fieldsimd's own gateway client (fs_dds_client_create_skipping,
 * beside the server in the same process) does not match the server's state
 * writers at all (ignore-local), so a server nobody on the domain
 * subscribes to converts and writes nothing (stats: states_unread counts,
 * states_written stays 0); a client that subscribes then gets states, and
 * the writes start. Before, every state was converted on the worker,
 * queued, serialised and delivered to the gateway's own reader only to be
 * dropped by its filter. */
#include "fs_test.h"

#include <inttypes.h>

#include "catalog.h"
#include "dds_client.h"
#include "dds_server_test.h"
#include "dds_test.h"
#include "engine.h"

#define SERVER_ID 0x5e1f
#define TIMEOUT   10.0

typedef union {
    fieldsim_ForwarderState f;
    fieldsim_ShovelState s;
} any_state;

static void test_states_written_only_with_a_reader(void **st)
{
    (void)st;
    int domain = fs_test_domain();
    char err[256];
    fs_engine *engine;
    fs_dds_server *server;
    assert_int_equal(fs_test_dds_up(domain, SERVER_ID, 1, &engine, &server), 0);
    /* The gateway's client as fieldsimd makes it: requests, no own states. */
    fs_dds_client *own =
        fs_dds_client_create_skipping(domain, "gateway-own", SERVER_ID, err, sizeof err);
    assert_non_null(own);
    const char *machine = fs_catalog_at(0)->name;
    uint64_t inst = 0;
    fs_dds_reply r;
    assert_int_equal(
        fs_dds_create(own, SERVER_ID, machine, NULL, 0.001, 1.0, 200.0, TIMEOUT, &inst, &r), 0);

    /* 200 Hz for 0.5 s: about 100 publications, none of them written. */
    fs_test_sleep(0.5);
    fs_dds_server_stats s0;
    fs_dds_server_stats_get(server, &s0);
    assert_int_equal(s0.states_written, 0);
    assert_true(s0.states_unread > 20);

    /* A subscriber elsewhere on the domain: its states arrive. */
    fs_dds_client *reader = fs_dds_client_create(domain, "subscriber", true, err, sizeof err);
    assert_non_null(reader);
    fs_wire_machine w = (fs_wire_machine)(fs_wire_find(machine) - fs_wire_machines);
    any_state s;
    assert_int_equal(fs_dds_wait_state(reader, w, inst, TIMEOUT, &s), 0);
    /* The publisher counts a write once dds_write has returned, and Cyclone
     * delivers to a reader in the same process inside that call: the state
     * can be here before the count is. Wait for the count (bounded). */
    fs_dds_server_stats s1;
    fs_dds_server_stats_get(server, &s1);
    for (double waited = 0.0; s1.states_written == 0 && waited < TIMEOUT; waited += 0.01) {
        fs_test_sleep(0.01);
        fs_dds_server_stats_get(server, &s1);
    }
    assert_true(s1.states_written > 0);

    /* It leaves: the writes stop again (the last few in flight aside). */
    fs_dds_client_destroy(reader);
    fs_test_sleep(0.5); /* discovery tells the writer its reader is gone */
    fs_dds_server_stats s2, s3;
    fs_dds_server_stats_get(server, &s2);
    fs_test_sleep(0.3);
    fs_dds_server_stats_get(server, &s3);
    assert_int_equal(s3.states_written, s2.states_written);
    assert_true(s3.states_unread > s2.states_unread);

    assert_int_equal(fs_dds_simple(own, fieldsim_OP_DESTROY, inst, TIMEOUT, &r), 0);
    fs_dds_client_destroy(own);
    fs_test_dds_down(engine, server);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_states_written_only_with_a_reader),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
