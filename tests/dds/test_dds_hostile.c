/* test_dds_hostile.c — a DDS domain without DDS Security, and a peer on it
 * that knows the protocol and means harm. fieldsimd runs as its own process
 * (two boot instances); the peer is raw DDS entities in this process, each
 * on a participant of its own. Every attack here worked against the server
 * before the hardening it names:
 *   - default client ids were "<prefix>-<host>-<pid>": guessable, and equal
 *     for two clients of one process;
 *   - a peer using a victim's client id held the victim's lease (commands,
 *     release);
 *   - one Request with the victim's id and request_id = UINT64_MAX made the
 *     server take every later request of the victim for a stale retry;
 *   - a Reply with a matching id was accepted from any writer;
 *   - a ServerInfo with a negative load attracted every "least loaded"
 *     create;
 *   - a departed client kept its leases while a peer used its id;
 *   - 256 names that took and released a lease filled the client table, and
 *     a full table dropped requests without an answer;
 *   - boot instances applied commands from anyone, without a lease.
 */
#include "fs_test.h"

#include <inttypes.h>
#include <stdint.h>
#include <string.h>

#include "dds_client.h"
#include "dds_peers.h"
#include "dds_test.h"

#define SERVER_ID 4343u
#define TIMEOUT   5.0
/* The server's client table (server/dds/dds_server_int.h). */
#define CLIENT_SLOTS 256

static int g_domain;
static pid_t g_server = -1;
static fs_dds_client *g_a; /* the well-behaved client */
static char g_config[64];

static int setup(void **st)
{
    (void)st;
    g_domain = fs_test_domain();
    snprintf(g_config, sizeof g_config, "/tmp/fieldsim-hostile-%d.json", (int)getpid());
    FILE *f = fopen(g_config, "w");
    if (!f)
        return -1;
    fprintf(f,
            "{\"server\": {\"id\": %u, \"workers\": 2, \"max_instances\": 400},\n"
            " \"dds\": {\"domain\": %d, \"directory_period_s\": 0.5},\n"
            " \"gateway\": {\"enabled\": false},\n"
            " \"instances\": [{\"machine\": \"forwarder\", \"publish_hz\": 100},\n"
            "               {\"machine\": \"shovel\", \"publish_hz\": 100}]}\n",
            SERVER_ID, g_domain);
    fclose(f);
    const char *argv[] = {FS_FIELDSIMD, "--config", g_config, "--no-gateway", NULL};
    g_server = fs_test_spawn(argv, 1);
    char err[256];
    g_a = fs_dds_client_create(g_domain, NULL, true, err, sizeof err);
    if (!g_a || fs_dds_wait_servers(g_a, 1, 10.0) != 0)
        return -1;
    return 0;
}

static int teardown(void **st)
{
    (void)st;
    fs_dds_client_destroy(g_a);
    if (g_server > 0) {
        kill(g_server, SIGTERM);
        fs_test_wait_exit(g_server, 10.0);
    }
    unlink(g_config);
    return 0;
}

/* ---- helpers ---------------------------------------------------------------- */

static fs_dds_client *client_named(const char *name)
{
    char err[256];
    fs_dds_client *c = fs_dds_client_create(g_domain, name, true, err, sizeof err);
    if (!c)
        fail_msg("client %s: %s", name ? name : "(default)", err);
    assert_int_equal(fs_dds_wait_servers(c, 1, 10.0), 0);
    return c;
}

static uint64_t boot_instance(const char *machine)
{
    fs_dds_instance_entry e[64];
    for (int tries = 0; tries < 200; tries++) {
        int n = fs_dds_list_instances(g_a, e, 64);
        for (int i = 0; i < n && i < 64; i++)
            if (strcmp(e[i].info.machine, machine) == 0 && e[i].info.server_id == SERVER_ID)
                return e[i].info.instance;
        fs_test_sleep(0.05);
    }
    fail_msg("no %s boot instance listed", machine);
    return 0;
}

static fieldsim_Status ping(fs_dds_client *c, double timeout, int *answered)
{
    fieldsim_Request q;
    fs_dds_reply r;
    fs_dds_request_init(&q, fieldsim_OP_PING, 0);
    q.server_id = SERVER_ID;
    *answered = fs_dds_request(c, &q, timeout, &r) == 0;
    return r.status;
}

/* A raw writer / reader of a fieldsim topic on a hostile participant. */
static dds_entity_t raw_writer(dds_entity_t pp, const dds_topic_descriptor_t *desc,
                               const char *topic, dds_qos_t *qos, const char *partition)
{
    dds_entity_t t = dds_create_topic(pp, desc, topic, NULL, NULL);
    assert_true(t > 0);
    if (partition)
        dds_qset_partition(qos, 1, &partition);
    dds_entity_t w = dds_create_writer(pp, t, qos, NULL);
    dds_delete_qos(qos);
    assert_true(w > 0);
    return w;
}

static dds_entity_t raw_reader(dds_entity_t pp, const dds_topic_descriptor_t *desc,
                               const char *topic, dds_qos_t *qos, const char *partition)
{
    dds_entity_t t = dds_create_topic(pp, desc, topic, NULL, NULL);
    assert_true(t > 0);
    if (partition)
        dds_qset_partition(qos, 1, &partition);
    dds_entity_t r = dds_create_reader(pp, t, qos, NULL);
    dds_delete_qos(qos);
    assert_true(r > 0);
    return r;
}

static void wait_matched_reader(dds_entity_t w, uint32_t n)
{
    dds_publication_matched_status_t pm;
    for (int i = 0; i < 500; i++) {
        if (dds_get_publication_matched_status(w, &pm) == DDS_RETCODE_OK && pm.current_count >= n)
            return;
        fs_test_sleep(0.01);
    }
    fail_msg("writer matched no reader");
}

typedef union {
    fieldsim_ForwarderCommand f;
    fieldsim_ShovelCommand s;
} any_command;

typedef union {
    fieldsim_ForwarderState f;
    fieldsim_ShovelState s;
} any_state;

static void send_command(fs_dds_client *c, uint64_t inst, uint64_t seq)
{
    any_command cmd;
    memset(&cmd, 0, sizeof cmd);
    const fs_wire_types *t = &fs_wire_machines[FS_WIRE_FORWARDER];
    *fs_wire_command_instance(t, &cmd) = inst;
    fs_wire_command_hdr(t, &cmd)->seq = seq;
    assert_int_equal(fs_dds_send_command(c, FS_WIRE_FORWARDER, &cmd), 0);
}

/* Did the forwarder instance apply a command with this seq within `samples`
 * state samples? (StateHeader.cmd_seq echoes the last applied command.) */
static int applied(fs_dds_client *watcher, uint64_t inst, uint64_t seq, int samples)
{
    const fs_wire_types *t = &fs_wire_machines[FS_WIRE_FORWARDER];
    any_state s;
    for (int i = 0; i < samples; i++) {
        if (fs_dds_wait_state(watcher, FS_WIRE_FORWARDER, inst, TIMEOUT, &s) != 0)
            fail_msg("no state from %" PRIu64, inst);
        if (fs_wire_state_hdr(t, &s)->cmd_seq == seq)
            return 1;
    }
    return 0;
}

/* Wait (up to TIMEOUT) until the directory names `who` as the instance's
 * lease holder ("" = nobody); true if it did. The directory follows a
 * change within its coalescing delay, after the reply. */
static bool controller_becomes(uint64_t inst, const char *who)
{
    fs_dds_instance_entry e;
    double end = fs_test_now() + TIMEOUT;
    do {
        if (fs_dds_wait_instance(g_a, inst, true, TIMEOUT, &e) == 0 &&
            strcmp(e.info.controller, who) == 0)
            return true;
        fs_test_sleep(0.02);
    } while (fs_test_now() < end);
    return false;
}

/* ---- the attacks ------------------------------------------------------------ */

static void test_default_client_ids_unguessable(void **st)
{
    (void)st;
    char err[256];
    fs_dds_client *b = fs_dds_client_create(g_domain, NULL, false, err, sizeof err);
    assert_non_null(b);
    const char *ia = fs_dds_client_id(g_a), *ib = fs_dds_client_id(b);
    /* two clients of one process are two clients */
    assert_string_not_equal(ia, ib);
    /* and the id is not made of what a peer can guess: no pid in it, 64
     * random bits (16 hex digits) at its end */
    char pid[16];
    snprintf(pid, sizeof pid, "%d", (int)getpid());
    assert_null(strstr(ia, pid));
    const char *dash = strrchr(ia, '-');
    assert_non_null(dash);
    assert_int_equal(strlen(dash + 1), 16);
    assert_int_equal(strspn(dash + 1, "0123456789abcdef"), 16);
    fs_dds_client_destroy(b);
}

static void test_spoofed_client_id_holds_nothing(void **st)
{
    (void)st;
    uint64_t inst = boot_instance("forwarder");
    fs_dds_client *victim = client_named("victim-ctl");
    fs_dds_client *spoof = client_named("victim-ctl"); /* the id read off the wire */
    fs_dds_reply r;
    if (fs_dds_simple(victim, fieldsim_OP_TAKE_CONTROL, inst, TIMEOUT, &r) != 0)
        fail_msg("take: %s: %s", fs_dds_status_name(r.status), r.reason);
    /* the spoofer's commands are not the holder's */
    send_command(spoof, inst, 0x5f00f);
    assert_false(applied(g_a, inst, 0x5f00f, 40));
    /* nor may it release the victim's lease */
    assert_int_equal(fs_dds_simple(spoof, fieldsim_OP_RELEASE_CONTROL, inst, TIMEOUT, &r), -1);
    assert_int_equal(r.status, fieldsim_STATUS_NOT_HOLDER);
    /* the victim still holds it and its commands apply */
    send_command(victim, inst, 0x600d);
    assert_true(applied(g_a, inst, 0x600d, 200));
    assert_int_equal(fs_dds_simple(victim, fieldsim_OP_RELEASE_CONTROL, inst, TIMEOUT, &r), 0);
    fs_dds_client_destroy(spoof);
    fs_dds_client_destroy(victim);
}

static void test_request_id_poisoning(void **st)
{
    (void)st;
    fs_dds_client *victim = client_named(NULL);
    int answered;
    assert_int_equal(ping(victim, TIMEOUT, &answered), fieldsim_STATUS_OK);
    assert_true(answered);
    /* a peer sends one request with the victim's id and the largest id */
    fs_dds_client *evil = client_named("evil-poison");
    dds_entity_t w = raw_writer(fs_dds_client_participant(evil), &fieldsim_Request_desc,
                                FS_DDS_TOPIC_REQUEST, fs_dds_qos_request(), NULL);
    wait_matched_reader(w, 1);
    fieldsim_Request q;
    fs_dds_request_init(&q, fieldsim_OP_PING, 0);
    q.server_id = SERVER_ID;
    snprintf(q.client_id, sizeof q.client_id, "%s", fs_dds_client_id(victim));
    q.request_id = UINT64_MAX;
    assert_int_equal(dds_write(w, &q), DDS_RETCODE_OK);
    /* the server has handled it once it answered the peer's next request
     * (one reader, taken in order); give the reliable protocol a moment too */
    fs_test_sleep(0.3);
    assert_int_equal(ping(evil, TIMEOUT, &answered), fieldsim_STATUS_OK);
    /* the victim is still served */
    assert_int_equal(ping(victim, TIMEOUT, &answered), fieldsim_STATUS_OK);
    assert_true(answered);
    fs_dds_client_destroy(evil);
    fs_dds_client_destroy(victim);
}

static void test_forged_reply_ignored(void **st)
{
    (void)st;
    fs_dds_client *victim = client_named(NULL);
    fs_dds_client *evil = client_named("evil-forger");
    dds_entity_t pp = fs_dds_client_participant(evil);
    /* the forger reads the victim's requests to learn its ids... */
    dds_qos_t *everywhere = fs_dds_qos_request();
    const char *partitions[] = {"", FS_DDS_PARTITION_ADMIN};
    dds_qset_partition(everywhere, 2, partitions);
    dds_entity_t rq =
        raw_reader(pp, &fieldsim_Request_desc, FS_DDS_TOPIC_REQUEST, everywhere, NULL);
    dds_entity_t wr =
        raw_writer(pp, &fieldsim_Reply_desc, FS_DDS_TOPIC_REPLY, fs_dds_qos_request(), NULL);
    /* (the reader may match the victim's writer only after a first ping: ask
     * again until the forger has seen one) */
    uint64_t last = 0;
    for (int round = 0; round < 10 && !last; round++) {
        int answered;
        assert_int_equal(ping(victim, TIMEOUT, &answered), fieldsim_STATUS_OK);
        for (int tries = 0; tries < 100 && !last; tries++) {
            void *ptrs[8] = {0};
            dds_sample_info_t si[8];
            int n = dds_take(rq, ptrs, si, 8, 8);
            for (int i = 0; i < n; i++) {
                const fieldsim_Request *r = ptrs[i];
                if (si[i].valid_data && strcmp(r->client_id, fs_dds_client_id(victim)) == 0)
                    last = r->request_id;
            }
            if (n > 0)
                dds_return_loan(rq, ptrs, n);
            if (!last)
                fs_test_sleep(0.01);
        }
    }
    assert_true(last != 0);
    /* ...and answers the next ones before they are even asked: "OK" */
    wait_matched_reader(wr, 2);
    for (uint64_t k = 1; k <= 8; k++) {
        fieldsim_Reply f;
        memset(&f, 0, sizeof f);
        snprintf(f.client_id, sizeof f.client_id, "%s", fs_dds_client_id(victim));
        f.request_id = last + k;
        f.server_id = SERVER_ID;
        f.status = fieldsim_STATUS_OK;
        f.reason = "";
        f.instance = FS_DDS_GID(SERVER_ID, 0xbadu);
        assert_int_equal(dds_write(wr, &f), DDS_RETCODE_OK);
    }
    fs_test_sleep(0.3); /* the forgeries sit in the victim's reply reader */
    /* the real server says the instance does not exist */
    fs_dds_reply r;
    int rc =
        fs_dds_simple(victim, fieldsim_OP_DESTROY, FS_DDS_GID(SERVER_ID, 999999u), TIMEOUT, &r);
    assert_int_equal(rc, -1);
    assert_int_equal(r.status, fieldsim_STATUS_UNKNOWN_INSTANCE);
    fs_dds_client_destroy(evil);
    fs_dds_client_destroy(victim);
}

static void test_fake_server_info_attracts_nothing(void **st)
{
    (void)st;
    fs_dds_client *evil = client_named("evil-directory");
    dds_entity_t pp = fs_dds_client_participant(evil);
    dds_entity_t w = raw_writer(pp, &fieldsim_ServerInfo_desc, FS_DDS_TOPIC_SERVER_INFO,
                                fs_dds_qos_directory(), NULL);
    dds_entity_t seen = raw_reader(pp, &fieldsim_ServerInfo_desc, FS_DDS_TOPIC_SERVER_INFO,
                                   fs_dds_qos_directory(), NULL);
    fieldsim_ServerInfo fake;
    memset(&fake, 0, sizeof fake);
    fake.server_id = 0xbad5e7u;
    snprintf(fake.host, sizeof fake.host, "fake");
    fake.workers = 1;
    fake.load = -1e9;
    assert_int_equal(dds_write(w, &fake), DDS_RETCODE_OK);
    /* the fake is on the domain (its own reader sees it)... */
    int there = 0;
    for (int i = 0; i < 300 && !there; i++) {
        void *ptrs[8] = {0};
        dds_sample_info_t si[8];
        int n = dds_read(seen, ptrs, si, 8, 8);
        for (int k = 0; k < n; k++)
            there |= si[k].valid_data && ((fieldsim_ServerInfo *)ptrs[k])->server_id == 0xbad5e7u;
        if (n > 0)
            dds_return_loan(seen, ptrs, n);
        fs_test_sleep(0.01);
    }
    assert_true(there);
    fs_test_sleep(0.3); /* and, transient-local and reliable, at the client too */
    /* ...but a "least loaded" create lands on the real server */
    uint64_t inst = 0;
    fs_dds_reply r;
    assert_int_equal(fs_dds_create(g_a, 0, "shovel", NULL, 0.001, 1.0, 20.0, TIMEOUT, &inst, &r),
                     0);
    assert_int_equal(r.server_id, SERVER_ID);
    fieldsim_ServerInfo listed[16];
    int n = fs_dds_list_servers(g_a, listed, 16);
    for (int i = 0; i < n && i < 16; i++)
        assert_int_not_equal(listed[i].server_id, 0xbad5e7u);
    assert_int_equal(fs_dds_simple(g_a, fieldsim_OP_DESTROY, inst, TIMEOUT, &r), 0);
    fs_dds_client_destroy(evil);
}

static void test_departed_client_loses_leases(void **st)
{
    (void)st;
    uint64_t inst = boot_instance("forwarder");
    fs_dds_client *leaver = client_named("leaving-ctl");
    fs_dds_client *squatter = client_named("leaving-ctl");
    fs_dds_reply r;
    assert_int_equal(fs_dds_simple(leaver, fieldsim_OP_TAKE_CONTROL, inst, TIMEOUT, &r), 0);
    /* the squatter uses the same id while the holder is still there */
    int answered;
    assert_int_equal(ping(squatter, TIMEOUT, &answered), fieldsim_STATUS_OK);
    assert_true(controller_becomes(inst, "leaving-ctl"));
    /* the holder goes: its lease ends, although the squatter stays */
    fs_dds_client_destroy(leaver);
    assert_true(controller_becomes(inst, ""));
    fs_dds_client_destroy(squatter);
}

static void test_boot_instance_needs_a_lease(void **st)
{
    (void)st;
    uint64_t inst = boot_instance("forwarder");
    assert_true(controller_becomes(inst, "")); /* free */
    fs_dds_client *c = client_named(NULL);
    send_command(c, inst, 0xf4ee);
    assert_false(applied(g_a, inst, 0xf4ee, 40));
    fs_dds_reply r;
    assert_int_equal(fs_dds_simple(c, fieldsim_OP_TAKE_CONTROL, inst, TIMEOUT, &r), 0);
    send_command(c, inst, 0x1ea5e);
    assert_true(applied(g_a, inst, 0x1ea5e, 200));
    fs_dds_client_destroy(c);
}

/* Raw requests under many names from one participant; the replies counted
 * by status. */
typedef struct raw_peer {
    fs_dds_client *c;
    dds_entity_t req, rep;
} raw_peer;

static void raw_peer_open(raw_peer *p)
{
    p->c = client_named("evil-table");
    dds_entity_t pp = fs_dds_client_participant(p->c);
    p->req =
        raw_writer(pp, &fieldsim_Request_desc, FS_DDS_TOPIC_REQUEST, fs_dds_qos_request(), NULL);
    p->rep = raw_reader(pp, &fieldsim_Reply_desc, FS_DDS_TOPIC_REPLY, fs_dds_qos_request(), NULL);
    wait_matched_reader(p->req, 1);
}

/* Send op on inst as "<prefix>-<i>" for i < n (request id 1 + round), and
 * wait for n replies; returns how many were OK. */
static int raw_round(raw_peer *p, const char *prefix, int n, fieldsim_Op op, const uint64_t *inst,
                     uint64_t round)
{
    for (int i = 0; i < n; i++) {
        fieldsim_Request q;
        fs_dds_request_init(&q, op, inst[i]);
        snprintf(q.client_id, sizeof q.client_id, "%s-%d", prefix, i);
        q.request_id = 1 + round;
        q.server_id = SERVER_ID;
        assert_int_equal(dds_write(p->req, &q), DDS_RETCODE_OK);
    }
    int got = 0, ok = 0;
    double end = fs_test_now() + 20.0;
    while (got < n && fs_test_now() < end) {
        void *ptrs[16] = {0};
        dds_sample_info_t si[16];
        int k = dds_take(p->rep, ptrs, si, 16, 16);
        for (int i = 0; i < k; i++) {
            const fieldsim_Reply *r = ptrs[i];
            if (si[i].valid_data && strncmp(r->client_id, prefix, strlen(prefix)) == 0 &&
                r->request_id == 1 + round) {
                got++;
                ok += r->status == fieldsim_STATUS_OK;
            }
        }
        if (k > 0)
            dds_return_loan(p->rep, ptrs, k);
        else
            fs_test_sleep(0.005);
    }
    assert_int_equal(got, n);
    return ok;
}

static void test_client_table_exhaustion(void **st)
{
    (void)st;
    raw_peer p;
    raw_peer_open(&p);
    uint64_t one[CLIENT_SLOTS];
    uint64_t inst = boot_instance("shovel");
    for (int i = 0; i < CLIENT_SLOTS; i++)
        one[i] = inst;
    /* names that take a lease and give it back leave no trace that counts */
    for (int i = 0; i < CLIENT_SLOTS; i++) {
        char name[16];
        snprintf(name, sizeof name, "churn%d", i);
        assert_int_equal(raw_round(&p, name, 1, fieldsim_OP_TAKE_CONTROL, &one[i], 0), 1);
        assert_int_equal(raw_round(&p, name, 1, fieldsim_OP_RELEASE_CONTROL, &one[i], 1), 1);
    }
    fs_dds_client *late = client_named(NULL);
    int answered;
    assert_int_equal(ping(late, TIMEOUT, &answered), fieldsim_STATUS_OK);
    assert_true(answered);
    /* a table really full of leases answers newcomers with STATUS_FULL */
    static uint64_t many[CLIENT_SLOTS];
    fs_dds_reply r;
    for (int i = 0; i < CLIENT_SLOTS; i++) {
        fieldsim_Request q;
        fs_dds_request_init(&q, fieldsim_OP_CREATE, 0);
        q.server_id = SERVER_ID;
        snprintf(q.machine, sizeof q.machine, "shovel");
        q.dt = 0.01;
        q.publish_hz = 1.0;
        q.lockstep_on = true; /* steps only when told: 256 of them cost no CPU */
        q.lockstep_timeout = 3600.0;
        q.lockstep_fallback = fieldsim_FALLBACK_PAUSE;
        assert_int_equal(fs_dds_request(g_a, &q, TIMEOUT, &r), 0);
        assert_int_equal(r.status, fieldsim_STATUS_OK);
        many[i] = r.instance;
    }
    /* g_a and `late` hold no lease: the holders evict them */
    assert_int_equal(raw_round(&p, "hold", CLIENT_SLOTS, fieldsim_OP_TAKE_CONTROL, many, 5000),
                     CLIENT_SLOTS);
    fs_dds_client *newcomer = client_named(NULL);
    assert_int_equal(ping(newcomer, TIMEOUT, &answered), fieldsim_STATUS_FULL);
    assert_true(answered);
    /* the holders go, their leases end and their slots free up */
    fs_dds_client_destroy(p.c);
    int served = 0;
    for (int i = 0; i < 100 && !served; i++) {
        served = ping(newcomer, 0.5, &answered) == fieldsim_STATUS_OK && answered;
        if (!served)
            fs_test_sleep(0.05);
    }
    assert_true(served);
    for (int i = 0; i < CLIENT_SLOTS; i++)
        assert_int_equal(fs_dds_simple(g_a, fieldsim_OP_DESTROY, many[i], TIMEOUT, &r), 0);
    fs_dds_client_destroy(newcomer);
    fs_dds_client_destroy(late);
}

int main(void)
{
    signal(SIGPIPE, SIG_IGN);
    /* one attack at a time (e.g. to see each fail against an older server) */
    if (getenv("FS_TEST_FILTER"))
        cmocka_set_test_filter(getenv("FS_TEST_FILTER"));
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_default_client_ids_unguessable),
        cmocka_unit_test(test_spoofed_client_id_holds_nothing),
        cmocka_unit_test(test_request_id_poisoning),
        cmocka_unit_test(test_forged_reply_ignored),
        cmocka_unit_test(test_fake_server_info_attracts_nothing),
        cmocka_unit_test(test_departed_client_loses_leases),
        cmocka_unit_test(test_boot_instance_needs_a_lease),
        cmocka_unit_test(test_client_table_exhaustion),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
