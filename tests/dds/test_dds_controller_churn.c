/* test_dds_controller_churn.c — DDS controllers in another process create,
 * lease and command instances and go; the server then destroys the
 * instances. Once they are gone, nothing of their keys may stay in the
 * server's process.
 *
 * An instance's key (its 64-bit id) is the key of three topics: its
 * InstanceInfo, its State and its Command. Cyclone keeps one entry per key
 * in the domain's instance map (ddsi_tkmap, shared by every topic whose key
 * has the same bytes), referenced by each writer history and reader cache
 * that holds the key; the entry goes when the last reference does. So a
 * key still in the map after its instance is destroyed and its controller
 * has gone is held by some entity of the server.
 *
 * The witness: dds_lookup_instance on a probe writer of this process (a
 * writer of the InstanceInfo type on a topic of its own, which never writes
 * and so holds no key) finds a key only while the map has it. Exact, and
 * the same under the sanitizers. Before the fix every key stayed (40 of 40
 * per child, directory alone or whole controller): Cyclone 0.x's writer
 * history forgets the map reference of a key it unregisters, and the
 * directory writer (transient-local) indexes every key (dds_keyref.c).
 *
 * glibc's count of bytes in use is printed per child, not judged: it
 * cannot resolve 280 bytes per instance here. Sample writes drain the
 * free lists the server filled at start-up (a state subscriber's child
 * frees 300-400 KB of them), and a departed participant leaves a few KB of
 * its own that do not grow with its instances (+13 KB per child of 10
 * instances, +5 KB per child of 40, the directory alone).
 *
 * The child (this binary run again with --control-as NAME N DOMAIN WHAT)
 * is one participant, one client: for each of N instances it creates a
 * forwarder, and as WHAT says (letters) takes its lease (l), sends one
 * command (c) and waits for a state showing it (s: subscribes to states),
 * then releases every lease and leaves, as the soak's DDS controller does. */
#include "fs_test.h"

#include <stdbool.h>
#include <stdlib.h>
#include <string.h>

#include "dds_client.h"
#include "dds_qos.h"
#include "dds_server_test.h"
#include "dds_test.h"
#include "engine.h"

#define SERVER_ID 11u
#define TIMEOUT   20.0
#define N_INST    40 /* instances per child */
#define CHILDREN  2  /* one after another: nothing may pile up either */

static fs_engine *g_engine;
static fs_dds_server *g_server;
static int g_domain;
static const char *g_self;
static int g_n_inst = N_INST;
static dds_entity_t g_probe_pp, g_probe;

static int setup(void **st)
{
    (void)st;
    g_domain = fs_test_domain();
    if (fs_test_dds_up(g_domain, SERVER_ID, 1, &g_engine, &g_server) != 0)
        return -1;
    /* The probe shares the server's domain (one instance map per domain
     * and process); its topic name is its own, so it matches nobody. */
    g_probe = fs_test_key_probe(g_domain, &fieldsim_InstanceInfo_desc, &g_probe_pp);
    return g_probe > 0 ? 0 : -1;
}

static int teardown(void **st)
{
    (void)st;
    if (g_probe_pp > 0)
        dds_delete(g_probe_pp);
    fs_test_dds_down(g_engine, g_server);
    return 0;
}

/* ---- the child ---------------------------------------------------------- */

typedef union {
    fieldsim_ForwarderCommand f;
    fieldsim_ShovelCommand s;
} any_command;

typedef union {
    fieldsim_ForwarderState f;
    fieldsim_ShovelState s;
} any_state;

static int control_as(const char *name, int n, int domain, const char *what)
{
    if (n < 1 || n > N_INST)
        return 2;
    bool lease = strchr(what, 'l'), command = strchr(what, 'c'), state = strchr(what, 's');
    char err[256];
    fs_dds_client *c = fs_dds_client_create(domain, name, state, err, sizeof err);
    if (!c || fs_dds_wait_servers(c, 1, TIMEOUT) != 0)
        return 1;
    const fs_wire_types *t = &fs_wire_machines[FS_WIRE_FORWARDER];
    uint64_t ids[N_INST];
    int rc = 0;
    for (int k = 0; k < n && rc == 0; k++) {
        fs_dds_reply rep;
        /* 100 Hz steps, 20 Hz states: the test is about keys, not load */
        if (fs_dds_create(c, SERVER_ID, "forwarder", NULL, 0.01, -1, 20, TIMEOUT, &ids[k], &rep) !=
            0) {
            rc = 1;
            break;
        }
        if (lease && fs_dds_simple(c, fieldsim_OP_TAKE_CONTROL, ids[k], TIMEOUT, &rep) != 0)
            rc = 1;
        if (rc || !command)
            continue;
        any_command cmd;
        memset(&cmd, 0, sizeof cmd);
        *fs_wire_command_instance(t, &cmd) = ids[k];
        uint64_t seq = fs_dds_next_seq(c);
        fs_wire_command_hdr(t, &cmd)->seq = seq;
        if (fs_dds_send_command(c, FS_WIRE_FORWARDER, &cmd) != 0)
            rc = 1;
        double end = fs_test_now() + TIMEOUT;
        any_state s;
        while (state && rc == 0) {
            double left = end - fs_test_now();
            if (left <= 0)
                rc = 1;
            else if (fs_dds_wait_state(c, FS_WIRE_FORWARDER, ids[k], left, &s) == 0 &&
                     fs_wire_state_hdr(t, &s)->cmd_seq >= seq)
                break;
        }
    }
    for (int k = 0; lease && rc == 0 && k < n; k++) {
        fs_dds_reply rep;
        if (fs_dds_simple(c, fieldsim_OP_RELEASE_CONTROL, ids[k], TIMEOUT, &rep) != 0)
            rc = 1;
    }
    fs_dds_client_destroy(c);
    return rc;
}

/* ---- the server's side ---------------------------------------------------- */

/* How many of ids' keys the domain's instance map still has. */
static int keys_left(const uint64_t *ids, int n)
{
    int left = 0;
    for (int k = 0; k < n; k++) {
        fieldsim_InstanceInfo key;
        memset(&key, 0, sizeof key);
        key.instance = ids[k];
        key.overrides = (char *)"";
        if (dds_lookup_instance(g_probe, &key) != DDS_HANDLE_NIL)
            left++;
    }
    return left;
}

/* Run one child; once it has gone, destroy what it made (in the engine,
 * as the gateway or an instructor would) and wait for the server's
 * directory sync and unregisters. ids gets the N_INST instance ids;
 * returns how many instances there were. */
static int one_child(const char *name, const char *what, uint64_t *ids)
{
    char domain[16], n[16];
    snprintf(domain, sizeof domain, "%d", g_domain);
    snprintf(n, sizeof n, "%d", g_n_inst);
    const char *argv[] = {g_self, "--control-as", name, n, domain, what, NULL};
    fflush(stdout);
    pid_t child = fs_test_spawn(argv, 1);
    assert_true(child > 0);
    assert_int_equal(fs_test_wait_exit(child, 4 * TIMEOUT), 0);
    fs_instance_info list[N_INST + 1];
    size_t count = fs_engine_list(g_engine, list, N_INST + 1);
    assert_int_equal(count, g_n_inst);
    for (size_t i = 0; i < count; i++) {
        ids[i] = FS_DDS_GID(SERVER_ID, list[i].id);
        assert_int_equal(fs_engine_destroy_instance(g_engine, list[i].id), FS_OK);
    }
    fs_test_sleep(1.5); /* directory every 0.2 s, liveness every 0.2 s */
    return (int)count;
}

static void churn(const char *what)
{
    uint64_t ids[N_INST];
    int n = 0, left = 0;
    for (int k = 0; k < CHILDREN; k++) {
        char name[32];
        snprintf(name, sizeof name, "churn%d-%s", k, what);
        size_t before = fs_test_heap_bytes();
        n += one_child(name, what, ids);
        left += keys_left(ids, g_n_inst);
        printf("  child %d (\"%s\"): heap %+ld B (glibc's count, not judged)\n", k, what,
               (long)fs_test_heap_bytes() - (long)before);
    }
    printf("controller doing \"%s\": %d of %d destroyed instances' keys left in the instance "
           "map\n",
           what, left, n);
    assert_int_equal(left, 0);
}

/* The directory alone: created over DDS, destroyed in the engine. */
static void test_created_instances_leave_nothing(void **st)
{
    (void)st;
    churn("-");
}

/* The whole controller: lease, command, state, release, leave. */
static void test_commanded_instances_leave_nothing(void **st)
{
    (void)st;
    churn("lcs");
}

int main(int argc, char **argv)
{
    /* one mix and count by hand (investigation): --only WHAT N */
    if (argc == 4 && strcmp(argv[1], "--only") == 0) {
        g_self = argv[0];
        g_n_inst = atoi(argv[3]);
        if (g_n_inst < 1 || g_n_inst > N_INST || setup(NULL) != 0)
            return 1;
        churn(argv[2]);
        teardown(NULL);
        return 0;
    }
    if (argc == 6 && strcmp(argv[1], "--control-as") == 0)
        return control_as(argv[2], atoi(argv[3]), atoi(argv[4]), argv[5]);
    g_self = argv[0];
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_created_instances_leave_nothing),
        cmocka_unit_test(test_commanded_instances_leave_nothing),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
