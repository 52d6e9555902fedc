/* test_dds_reply_churn.c — clients in another process ask once and go:
 * once the server has forgotten them, their replies' history must be gone
 * from the server's process.
 *
 * Why a separate process: Cyclone keeps a reliable writer's history (and
 * the instance index the history hangs on) only while the writer has
 * remote reliable readers; a reader in this process is matched locally and
 * never enters it. A reply written to a remote client enters the reply
 * writer's history with an index entry for the client's key; when the
 * client has gone, no remote reader is left, and Cyclone 0.10 then does not
 * pass the server's unregister to the history at all (q_transmit.c,
 * insert_sample_in_whc), so the entry (with 64 history slots: 568 bytes),
 * the key's instance and its serialized key stayed for the life of the
 * server: about 850 bytes per departed DDS client (heaptrack over client
 * churn, docs/benchmarks.md).
 *
 * The child (this binary run again with --ping-as PREFIX N DOMAIN) is one
 * participant that sends N pings under N client ids (a client is a client
 * id; the server keeps a record and a reply key for each), waits for the N
 * replies and leaves, so one process's discovery (a few KB) stands beside
 * N keys. The witness is glibc's count of bytes in use (mallinfo2) in this
 * process, which holds the server and nothing else, over a second such
 * child after a first one sized the tables: less than 200 bytes per key
 * may stay (before the fix: about 850). Under AddressSanitizer or
 * ThreadSanitizer (their allocators replace glibc's) the clients run but
 * the count is not judged: skipped there, visibly.
 *
 * A second witness, exact and under the sanitizers too: no client id may
 * be left in Cyclone's instance map (dds_lookup_instance on a probe writer
 * of the Reply type on a topic of its own, which holds no key). The map
 * matches keys by their bytes across topics, and a Request has the same
 * key, so the ids are looked up once the child's requests have gone too.
 * Cyclone 0.x's writer history forgets the map reference of a key it
 * unregisters (dds_keyref.c): every id ever answered stayed there, about
 * 280 bytes each, until the server handed the reference back. */
#include "fs_test.h"

#include <stdbool.h>
#include <stdlib.h>
#include <string.h>

#include "dds_client.h"
#include "dds_qos.h"
#include "dds_server_test.h"
#include "dds_test.h"

#define SERVER_ID  9u
#define TIMEOUT    20.0
#define KEYS       200 /* client ids per child (the server keeps 256 records) */
#define FULL_SLOTS 256 /* the server's client records (FS_DDS_MAX_CLIENTS) */
/* What one departed client id may leave, on average: a quarter of what it
 * used to (568 B of history index, a 256-byte key and its instance). */
#define LEFT_PER_KEY_MAX 200.0

static fs_engine *g_engine;
static fs_dds_server *g_server;
static int g_domain;
static const char *g_self;
static dds_entity_t g_probe_pp, g_probe;

static int setup(void **st)
{
    (void)st;
    g_domain = fs_test_domain();
    if (fs_test_dds_up(g_domain, SERVER_ID, 1, &g_engine, &g_server) != 0)
        return -1;
    g_probe = fs_test_key_probe(g_domain, &fieldsim_Reply_desc, &g_probe_pp);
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

static bool matched(dds_entity_t w, dds_entity_t r)
{
    dds_publication_matched_status_t pm;
    dds_subscription_matched_status_t sm;
    return dds_get_publication_matched_status(w, &pm) == DDS_RETCODE_OK && pm.current_count > 0 &&
           dds_get_subscription_matched_status(r, &sm) == DDS_RETCODE_OK && sm.current_count > 0;
}

/* A child's own participant with a request writer and a reply reader,
 * once both have matched the server's (or the deadline end passed): the
 * participant, or < 0. */
static dds_entity_t request_endpoints(int domain, double end, dds_entity_t *w, dds_entity_t *r)
{
    fs_dds_default_uri();
    dds_entity_t pp = dds_create_participant((dds_domainid_t)domain, NULL, NULL);
    if (pp < 0)
        return pp;
    dds_entity_t treq =
        dds_create_topic(pp, &fieldsim_Request_desc, FS_DDS_TOPIC_REQUEST, NULL, NULL);
    dds_entity_t trep = dds_create_topic(pp, &fieldsim_Reply_desc, FS_DDS_TOPIC_REPLY, NULL, NULL);
    dds_qos_t *q = fs_dds_qos_request();
    *w = dds_create_writer(pp, treq, q, NULL);
    *r = dds_create_reader(pp, trep, q, NULL);
    dds_delete_qos(q);
    while (!matched(*w, *r) && fs_test_now() < end)
        fs_test_sleep(0.02);
    return pp;
}

/* The child: N pings under PREFIX-0 .. PREFIX-(N-1), then their N replies,
 * then a clean exit. 0 when every reply came. */
static int ping_as(const char *prefix, int n, int domain)
{
    if (n < 1 || n > KEYS)
        return 2;
    double end = fs_test_now() + TIMEOUT;
    dds_entity_t w, r;
    dds_entity_t pp = request_endpoints(domain, end, &w, &r);
    if (pp < 0)
        return 1;
    for (int k = 0; k < n; k++) {
        fieldsim_Request rq;
        memset(&rq, 0, sizeof rq);
        snprintf(rq.client_id, sizeof rq.client_id, "%s-%d", prefix, k);
        rq.request_id = 1;
        rq.op = fieldsim_OP_PING;
        rq.server_id = SERVER_ID;
        rq.overrides = (char *)"";
        dds_write(w, &rq);
    }
    bool got[KEYS] = {false};
    int n_got = 0;
    size_t plen = strlen(prefix);
    while (n_got < n && fs_test_now() < end) {
        void *ptrs[16] = {NULL};
        dds_sample_info_t si[16];
        int m = dds_take(r, ptrs, si, 16, 16);
        for (int i = 0; i < m; i++) {
            const fieldsim_Reply *rp = ptrs[i];
            if (!si[i].valid_data || strncmp(rp->client_id, prefix, plen) != 0 ||
                rp->client_id[plen] != '-')
                continue;
            int k = atoi(rp->client_id + plen + 1);
            if (k >= 0 && k < n && !got[k] && rp->status == fieldsim_STATUS_OK) {
                got[k] = true;
                n_got++;
            }
        }
        if (m > 0)
            dds_return_loan(r, ptrs, m);
        else
            fs_test_sleep(0.01);
    }
    dds_delete(pp);
    return n_got == n ? 0 : 1;
}

/* Write one request per name PREFIX-0 .. PREFIX-(n-1) (op, request id,
 * instances[k] if given), then collect their n replies: statuses into
 * st[k], created instances into inst[k]. 0 when all n came. */
static int round_of(dds_entity_t w, dds_entity_t r, const char *prefix, int n, fieldsim_Op op,
                    uint64_t request_id, const uint64_t *instances, fieldsim_Status *st,
                    uint64_t *inst)
{
    for (int k = 0; k < n; k++) {
        fieldsim_Request rq;
        memset(&rq, 0, sizeof rq);
        snprintf(rq.client_id, sizeof rq.client_id, "%s-%d", prefix, k);
        rq.request_id = request_id;
        rq.op = op;
        rq.server_id = SERVER_ID;
        rq.instance = instances ? instances[k] : 0;
        rq.overrides = (char *)"";
        if (op == fieldsim_OP_CREATE) {
            /* lock-step: steps only when told, so 256 of them cost nothing */
            snprintf(rq.machine, sizeof rq.machine, "shovel");
            rq.dt = 0.01;
            rq.rate = -1;
            rq.publish_hz = 1;
            rq.lockstep_on = true;
            rq.lockstep_timeout = 3600;
            rq.lockstep_fallback = fieldsim_FALLBACK_PAUSE;
        }
        if (dds_write(w, &rq) != DDS_RETCODE_OK)
            return 1;
    }
    bool got[FULL_SLOTS] = {false};
    int n_got = 0;
    size_t plen = strlen(prefix);
    double end = fs_test_now() + TIMEOUT;
    while (n_got < n && fs_test_now() < end) {
        void *ptrs[16] = {NULL};
        dds_sample_info_t si[16];
        int m = dds_take(r, ptrs, si, 16, 16);
        for (int i = 0; i < m; i++) {
            const fieldsim_Reply *rp = ptrs[i];
            if (!si[i].valid_data || rp->request_id != request_id ||
                strncmp(rp->client_id, prefix, plen) != 0 || rp->client_id[plen] != '-')
                continue;
            int k = atoi(rp->client_id + plen + 1);
            if (k >= 0 && k < n && !got[k]) {
                got[k] = true;
                st[k] = rp->status;
                inst[k] = rp->instance;
                n_got++;
            }
        }
        if (m > 0)
            dds_return_loan(r, ptrs, m);
        else
            fs_test_sleep(0.005);
    }
    return n_got == n ? 0 : 1;
}

/* The child of the full table: FULL_SLOTS names each create a lock-step
 * instance and take its lease (the server's client table is then full of
 * lease holders), then KEYS new names ask and are answered STATUS_FULL;
 * then it leaves. 0 when every answer was as expected. */
static int fill_as(int domain)
{
    double end = fs_test_now() + TIMEOUT;
    dds_entity_t w, r;
    dds_entity_t pp = request_endpoints(domain, end, &w, &r);
    if (pp < 0)
        return 1;
    static fieldsim_Status st[FULL_SLOTS];
    static uint64_t inst[FULL_SLOTS], unused[FULL_SLOTS];
    int rc = round_of(w, r, "hold", FULL_SLOTS, fieldsim_OP_CREATE, 1, NULL, st, inst);
    for (int k = 0; rc == 0 && k < FULL_SLOTS; k++)
        rc = st[k] == fieldsim_STATUS_OK ? 0 : 1;
    if (rc == 0)
        rc = round_of(w, r, "hold", FULL_SLOTS, fieldsim_OP_TAKE_CONTROL, 2, inst, st, unused);
    for (int k = 0; rc == 0 && k < FULL_SLOTS; k++)
        rc = st[k] == fieldsim_STATUS_OK ? 0 : 1;
    if (rc == 0)
        rc = round_of(w, r, "full", KEYS, fieldsim_OP_PING, 1, NULL, st, unused);
    for (int k = 0; rc == 0 && k < KEYS; k++)
        rc = st[k] == fieldsim_STATUS_FULL ? 0 : 1;
    dds_delete(pp);
    return rc;
}

/* One child with KEYS client ids; back once the server has forgotten them
 * (its liveness check runs every 0.2 s and unregisters each reply key). */
static void one_child(const char *prefix)
{
    char domain[16], n[16];
    snprintf(domain, sizeof domain, "%d", g_domain);
    snprintf(n, sizeof n, "%d", KEYS);
    const char *argv[] = {g_self, "--ping-as", prefix, n, domain, NULL};
    pid_t child = fs_test_spawn(argv, 1);
    assert_true(child > 0);
    assert_int_equal(fs_test_wait_exit(child, 2 * TIMEOUT), 0);
    fs_test_sleep(1.5);
}

/* How many of PREFIX-0 .. PREFIX-(n-1) the instance map still has. */
static int keys_left(const char *prefix, int n)
{
    int left = 0;
    for (int k = 0; k < n; k++) {
        fieldsim_Reply key;
        memset(&key, 0, sizeof key);
        snprintf(key.client_id, sizeof key.client_id, "%s-%d", prefix, k);
        key.reason = key.record_path = key.record_error = (char *)"";
        if (dds_lookup_instance(g_probe, &key) != DDS_HANDLE_NIL)
            left++;
    }
    return left;
}

static void test_departed_remote_clients_leave_no_reply_history(void **st)
{
    (void)st;
    one_child("warm");
    size_t before = fs_test_heap_bytes();
    one_child("churn");
    double per_key = ((double)fs_test_heap_bytes() - (double)before) / KEYS;
    int left = keys_left("warm", KEYS) + keys_left("churn", KEYS);
    printf("heap after %d departed remote client ids: %+.0f B per id (at most %.0f); %d of %d ids "
           "left in the instance map\n",
           KEYS, per_key, LEFT_PER_KEY_MAX, left, 2 * KEYS);
    assert_int_equal(left, 0);
#if defined(FS_UNDER_ASAN) || defined(FS_UNDER_TSAN)
    skip(); /* the clients ran; the allocator's count means nothing here */
#endif
    assert_true(per_key < LEFT_PER_KEY_MAX);
}

/* A table full of lease holders answers newcomers STATUS_FULL without a
 * record; their names must not stay registered (before the fix: all 200
 * left in the instance map, each with the reply writer's history entry).
 * Once the holders have gone (their leases end, their records go) and
 * their instances are destroyed, none of the names is left. */
static void test_full_table_answers_leave_no_keys(void **st)
{
    (void)st;
    char domain[16];
    snprintf(domain, sizeof domain, "%d", g_domain);
    const char *argv[] = {g_self, "--fill-as", domain, NULL};
    fflush(stdout);
    pid_t child = fs_test_spawn(argv, 1);
    assert_true(child > 0);
    assert_int_equal(fs_test_wait_exit(child, 4 * TIMEOUT), 0);
    /* liveness every 0.2 s: the leases end, then the records go */
    double end = fs_test_now() + TIMEOUT;
    while (keys_left("hold", FULL_SLOTS) > 0 && fs_test_now() < end)
        fs_test_sleep(0.1);
    static fs_instance_info list[FULL_SLOTS + 1];
    size_t n = fs_engine_list(g_engine, list, FULL_SLOTS + 1);
    for (size_t i = 0; i < n && i <= FULL_SLOTS; i++)
        fs_engine_destroy_instance(g_engine, list[i].id);
    fs_test_sleep(1.0);
    int full = keys_left("full", KEYS), hold = keys_left("hold", FULL_SLOTS);
    printf("after a full table: %d of %d names answered STATUS_FULL and %d of %d lease holders "
           "left in the instance map\n",
           full, KEYS, hold, FULL_SLOTS);
    assert_int_equal(full, 0);
    assert_int_equal(hold, 0);
}

int main(int argc, char **argv)
{
    if (argc == 3 && strcmp(argv[1], "--fill-as") == 0)
        return fill_as(atoi(argv[2]));
    if (argc == 5 && strcmp(argv[1], "--ping-as") == 0)
        return ping_as(argv[2], atoi(argv[3]), atoi(argv[4]));
    g_self = argv[0];
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_departed_remote_clients_leave_no_reply_history),
        cmocka_unit_test(test_full_table_answers_leave_no_keys),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
