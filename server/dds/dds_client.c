/* dds_client.c — the fieldsim DDS client library (dds_client.h). */
#include "dds_client.h"

#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/random.h>
#include <time.h>
#include <unistd.h>

#include "dds_peers.h"

/* Which participant announced a server id first (reply_from_server). */
typedef struct server_binding {
    uint32_t server_id;
    dds_guid_t participant;
    dds_instance_handle_t writer; /* its ServerInfo writer */
} server_binding;

#define MAX_BINDINGS 64

struct fs_dds_client {
    char id[fieldsim_CLIENT_ID_LEN + 1];
    dds_entity_t participant;
    dds_entity_t request_writer, reply_reader, reply_ws, reply_cond;
    dds_entity_t info_reader, server_reader;
    dds_entity_t command_writer[FS_WIRE_N_MACHINES];
    dds_entity_t state_reader[FS_WIRE_N_MACHINES];
    dds_entity_t state_ws[FS_WIRE_N_MACHINES], state_cond[FS_WIRE_N_MACHINES];
    pthread_mutex_t request_lock;
    uint64_t next_request;
    fs_dds_role role;                   /* what the request writer's partition allows */
    server_binding bound[MAX_BINDINGS]; /* under request_lock */
    atomic_uint_fast64_t seq;
    fs_dds_state_cb cb;
    void *cb_user;
    /* State filter (fs_dds_client_create_skipping): the argument of each
     * state topic's filter. */
    struct state_filter {
        /* Written before the reader exists and read in Cyclone's delivery
         * path on other threads: atomics (release/acquire) make that order
         * visible to the tools too, not only through Cyclone's own locks. */
        _Atomic(const fs_wire_types *) types;
        atomic_uint skip_server_id; /* 0: none */
    } filter[FS_WIRE_N_MACHINES];
};

int64_t fs_dds_now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

static double now_s(void)
{
    return (double)fs_dds_now_ns() * 1e-9;
}

static void sleep_s(double s)
{
    struct timespec ts = {(time_t)s, (long)((s - (double)(time_t)s) * 1e9)};
    nanosleep(&ts, NULL);
}

const char *fs_dds_status_name(fieldsim_Status st)
{
    static const char *const names[] = {"ok",
                                        "bad request",
                                        "unknown machine",
                                        "unknown instance",
                                        "bad overrides",
                                        "not the holder",
                                        "server full",
                                        "internal error",
                                        "not permitted"};
    return (unsigned)st < sizeof names / sizeof names[0] ? names[st] : "?";
}

const char *fs_dds_op_name(fieldsim_Op op)
{
    static const char *const names[] = {
        "create",  "destroy", "pause",   "resume",   "step", "reset",        "rate",
        "publish", "take",    "release", "lockstep", "ping", "record-start", "record-stop"};
    return (unsigned)op < sizeof names / sizeof names[0] ? names[op] : "?";
}

static uint64_t random_u64(void)
{
    uint64_t r = 0;
    if (getrandom(&r, sizeof r, 0) != (ssize_t)sizeof r)
        r = (uint64_t)fs_dds_now_ns() * 0x9E3779B97F4A7C15ull ^ (uint64_t)getpid();
    return r;
}

void fs_dds_random_client_id(const char *prefix, char *out, size_t len)
{
    uint64_t r = random_u64();
    snprintf(out, len, "%.14s-%016llx", prefix && prefix[0] ? prefix : "client",
             (unsigned long long)r);
}

/* The Request writer in the partition of the strongest role this
 * participant may take: admin, else operator (dds_peers.h). Without DDS
 * Security the first always succeeds; with it, the access-control plugin
 * refuses a partition the identity's permissions do not grant. */
static dds_entity_t create_request_writer(fs_dds_client *c, dds_entity_t topic, const dds_qos_t *qr)
{
    static const struct {
        const char *partition;
        fs_dds_role role;
    } tries[] = {{FS_DDS_PARTITION_ADMIN, FS_DDS_ROLE_ADMIN},
                 {FS_DDS_PARTITION_OPERATOR, FS_DDS_ROLE_OPERATOR}};
    dds_entity_t w = DDS_RETCODE_NOT_ALLOWED_BY_SECURITY;
    for (size_t i = 0; i < sizeof tries / sizeof tries[0]; i++) {
        dds_qos_t *q = dds_create_qos();
        dds_copy_qos(q, qr);
        const char *p = tries[i].partition;
        dds_qset_partition(q, 1, &p);
        w = dds_create_writer(c->participant, topic, q, NULL);
        dds_delete_qos(q);
        if (w != DDS_RETCODE_NOT_ALLOWED_BY_SECURITY) {
            c->role = tries[i].role;
            return w;
        }
    }
    c->role = FS_DDS_ROLE_OBSERVER;
    return w;
}

#define CHECK(e, what)                                                                             \
    do {                                                                                           \
        if ((e) < 0) {                                                                             \
            snprintf(err, errlen, "DDS: cannot create %s: %s", what, dds_strretcode(e));           \
            goto fail;                                                                             \
        }                                                                                          \
    } while (0)

/* Runs in Cyclone's delivery path (for a local writer, on the writing
 * thread): one comparison, no lock, no allocation. */
static bool state_wanted(const void *sample, void *arg)
{
    struct state_filter *f = arg;
    uint32_t skip = atomic_load_explicit(&f->skip_server_id, memory_order_acquire);
    const fs_wire_types *t = atomic_load_explicit(&f->types, memory_order_relaxed);
    uint64_t instance = *fs_wire_state_instance(t, (void *)sample);
    return (uint32_t)(instance >> 32) != skip;
}

static fs_dds_client *create_client(int domain, const char *client_id, bool subscribe_state,
                                    uint32_t skip_server_id, char *err, size_t errlen)
{
    fs_dds_client *c = calloc(1, sizeof *c);
    if (!c) {
        snprintf(err, errlen, "out of memory");
        return NULL;
    }
    pthread_mutex_init(&c->request_lock, NULL);
    if (client_id && client_id[0]) {
        if (strlen(client_id) > fieldsim_CLIENT_ID_LEN) {
            snprintf(err, errlen, "client id longer than %d characters", fieldsim_CLIENT_ID_LEN);
            goto fail;
        }
        snprintf(c->id, sizeof c->id, "%s", client_id);
    } else
        fs_dds_random_client_id("client", c->id, sizeof c->id);
    /* Request ids start at random (62 bits: no wrap in any lifetime): the
     * server keeps them per participant, so a restarted client starts
     * afresh anyway, and two clients that share a name (replies are keyed by
     * name) never take each other's replies for their own. */
    c->next_request = random_u64() >> 2;
    atomic_store(&c->seq, (uint64_t)fs_dds_now_ns());

    fs_dds_default_uri();
    c->participant = dds_create_participant((dds_domainid_t)domain, NULL, NULL);
    CHECK(c->participant, "participant (check CYCLONEDDS_URI and the domain id)");
    dds_qos_t *qr = fs_dds_qos_request(), *qd = fs_dds_qos_directory(), *qc = fs_dds_qos_command(),
              *qs = fs_dds_qos_state();
    /* Beside a server in this process (the skipping client), the states of
     * that server are never wanted: not matching its writer at all spares
     * the writer's thread the local delivery and the filter call for every
     * state, and leaves the writer without a reader when no other process
     * subscribes (the server then skips the write: dds_server.c). The
     * filter below still drops the server's states should they arrive by
     * the network (another process of the same server id cannot exist). */
    if (skip_server_id)
        dds_qset_ignorelocal(qs, DDS_IGNORELOCAL_PROCESS);
    dds_entity_t treq =
        dds_create_topic(c->participant, &fieldsim_Request_desc, FS_DDS_TOPIC_REQUEST, NULL, NULL);
    dds_entity_t trep =
        dds_create_topic(c->participant, &fieldsim_Reply_desc, FS_DDS_TOPIC_REPLY, NULL, NULL);
    dds_entity_t tii = dds_create_topic(c->participant, &fieldsim_InstanceInfo_desc,
                                        FS_DDS_TOPIC_INSTANCE_INFO, NULL, NULL);
    dds_entity_t tsi = dds_create_topic(c->participant, &fieldsim_ServerInfo_desc,
                                        FS_DDS_TOPIC_SERVER_INFO, NULL, NULL);
    /* Every client receives every Reply and keeps its own (await_reply);
     * replies are few, and a reader-side content filter would run client code
     * on whichever thread writes the reply. */
    c->request_writer = treq < 0 ? treq : create_request_writer(c, treq, qr);
    c->reply_reader = trep < 0 ? trep : dds_create_reader(c->participant, trep, qr, NULL);
    c->info_reader = tii < 0 ? tii : dds_create_reader(c->participant, tii, qd, NULL);
    c->server_reader = tsi < 0 ? tsi : dds_create_reader(c->participant, tsi, qd, NULL);
    for (int i = 0; i < FS_WIRE_N_MACHINES; i++) {
        const fs_wire_types *t = &fs_wire_machines[i];
        dds_entity_t tc =
            dds_create_topic(c->participant, t->command_desc, t->command_topic, NULL, NULL);
        /* under DDS Security an observer may not write commands: no writer */
        c->command_writer[i] = tc < 0 ? tc : dds_create_writer(c->participant, tc, qc, NULL);
        if (c->command_writer[i] == DDS_RETCODE_NOT_ALLOWED_BY_SECURITY)
            c->command_writer[i] = 0;
        if (subscribe_state) {
            dds_entity_t ts =
                dds_create_topic(c->participant, t->state_desc, t->state_topic, NULL, NULL);
            if (ts >= 0 && skip_server_id) {
                /* Set before the reader exists, as Cyclone requires; this
                 * topic entity is this client's own. */
                atomic_store_explicit(&c->filter[i].types, t, memory_order_relaxed);
                atomic_store_explicit(&c->filter[i].skip_server_id, skip_server_id,
                                      memory_order_release);
                struct dds_topic_filter f = {
                    DDS_TOPIC_FILTER_SAMPLE_ARG, {.sample_arg = state_wanted}, &c->filter[i]};
                if (dds_set_topic_filter_extended(ts, &f) != DDS_RETCODE_OK)
                    ts = DDS_RETCODE_ERROR;
            }
            c->state_reader[i] = ts < 0 ? ts : dds_create_reader(c->participant, ts, qs, NULL);
        }
    }
    dds_delete_qos(qr);
    dds_delete_qos(qd);
    dds_delete_qos(qc);
    dds_delete_qos(qs);
    if (c->request_writer == DDS_RETCODE_NOT_ALLOWED_BY_SECURITY)
        c->request_writer = 0; /* an observer: requests answer "not permitted" locally */
    CHECK(c->request_writer, "request writer");
    CHECK(c->reply_reader, "reply reader");
    CHECK(c->info_reader, "InstanceInfo reader");
    CHECK(c->server_reader, "ServerInfo reader");
    c->reply_ws = dds_create_waitset(c->participant);
    CHECK(c->reply_ws, "waitset");
    c->reply_cond = dds_create_readcondition(c->reply_reader, DDS_ANY_STATE);
    CHECK(c->reply_cond, "read condition");
    dds_waitset_attach(c->reply_ws, c->reply_cond, 0);
    for (int i = 0; i < FS_WIRE_N_MACHINES; i++) {
        CHECK(c->command_writer[i], "command writer");
        if (!subscribe_state)
            continue;
        CHECK(c->state_reader[i], "state reader");
        c->state_ws[i] = dds_create_waitset(c->participant);
        CHECK(c->state_ws[i], "waitset");
        c->state_cond[i] = dds_create_readcondition(c->state_reader[i], DDS_ANY_STATE);
        CHECK(c->state_cond[i], "read condition");
        dds_waitset_attach(c->state_ws[i], c->state_cond[i], 0);
    }
    return c;
fail:
    fs_dds_client_destroy(c);
    return NULL;
}

fs_dds_client *fs_dds_client_create(int domain, const char *client_id, bool subscribe_state,
                                    char *err, size_t errlen)
{
    return create_client(domain, client_id, subscribe_state, 0, err, errlen);
}

fs_dds_client *fs_dds_client_create_skipping(int domain, const char *client_id,
                                             uint32_t skip_server_id, char *err, size_t errlen)
{
    return create_client(domain, client_id, true, skip_server_id, err, errlen);
}

void fs_dds_client_destroy(fs_dds_client *c)
{
    if (!c)
        return;
    if (c->participant > 0)
        dds_delete(c->participant);
    pthread_mutex_destroy(&c->request_lock);
    free(c);
}

const char *fs_dds_client_id(const fs_dds_client *c)
{
    return c->id;
}

dds_entity_t fs_dds_client_participant(const fs_dds_client *c)
{
    return c->participant;
}

dds_entity_t fs_dds_client_reply_reader(const fs_dds_client *c)
{
    return c->reply_reader;
}

/* Under request_lock, no request in flight: whatever the reader holds is
 * stale (other clients' replies, or ours after a timeout). Taking them also
 * lets the reader drop the instance of a client the server has forgotten
 * (unregistered, autodisposed, empty). */
static int drop_replies_locked(fs_dds_client *c)
{
    /* Our own buffers, not a loan: Debian's Cyclone 0.10.2 has crashed in
     * takes and reads on loan on readers with disposed instances (see
     * purge_dead), and a forgotten client's reply instance is disposed.
     * Cyclone reuses the buffers' strings from take to take; freed once. */
    enum { N = 16 };
    void *ptrs[N];
    dds_sample_info_t si[N];
    for (int i = 0; i < N; i++)
        ptrs[i] = dds_alloc(fieldsim_Reply_desc.m_size);
    int total = 0, n;
    while ((n = dds_take(c->reply_reader, ptrs, si, N, N)) > 0)
        total += n;
    for (int i = 0; i < N; i++)
        dds_sample_free(ptrs[i], &fieldsim_Reply_desc, DDS_FREE_ALL);
    return total;
}

int fs_dds_client_drop_replies(fs_dds_client *c)
{
    if (!c || c->reply_reader <= 0 || pthread_mutex_trylock(&c->request_lock) != 0)
        return 0;
    int n = drop_replies_locked(c);
    pthread_mutex_unlock(&c->request_lock);
    return n;
}

/* ---- request / reply ---- */

void fs_dds_request_init(fieldsim_Request *req, fieldsim_Op op, uint64_t instance)
{
    memset(req, 0, sizeof *req);
    req->op = op;
    req->instance = instance;
    req->rate = -1.0;
    req->record_state_hz = -1.0;
    req->overrides = "";
}

static bool same_guid(const dds_guid_t *a, const dds_guid_t *b)
{
    return memcmp(a->v, b->v, sizeof a->v) == 0;
}

/* The participant that announces server_id in the directory. The first
 * participant seen announcing an id keeps it while its ServerInfo writer is
 * matched: a peer that later writes a ServerInfo with the same id does not
 * take it over. Under request_lock. */
static bool server_participant(fs_dds_client *c, uint32_t server_id, dds_guid_t *out)
{
    server_binding *b = NULL, *free_slot = NULL;
    for (int i = 0; i < MAX_BINDINGS; i++) {
        if (c->bound[i].server_id == server_id && server_id != 0)
            b = &c->bound[i];
        else if (!free_slot && c->bound[i].server_id == 0)
            free_slot = &c->bound[i];
    }
    if (b) {
        dds_builtintopic_endpoint_t *ep =
            dds_get_matched_publication_data(c->server_reader, b->writer);
        if (ep) {
            dds_builtintopic_free_endpoint(ep);
            *out = b->participant;
            return true;
        }
        b->server_id = 0; /* that server's writer is gone: learn the id anew */
        free_slot = b;
    }
    /* the latest ServerInfo of that id, in our own buffer (see purge_dead) */
    fieldsim_ServerInfo key;
    memset(&key, 0, sizeof key);
    key.server_id = server_id;
    dds_instance_handle_t ih = dds_lookup_instance(c->server_reader, &key);
    if (ih == DDS_HANDLE_NIL)
        return false;
    fieldsim_ServerInfo sample;
    memset(&sample, 0, sizeof sample);
    void *ptrs[1] = {&sample};
    dds_sample_info_t si[1];
    int n = dds_read_instance_mask(c->server_reader, ptrs, si, 1, 1, ih,
                                   DDS_ANY_SAMPLE_STATE | DDS_ANY_VIEW_STATE |
                                       DDS_ALIVE_INSTANCE_STATE);
    dds_sample_free(&sample, &fieldsim_ServerInfo_desc, DDS_FREE_CONTENTS);
    if (n <= 0 || !si[0].valid_data)
        return false;
    dds_builtintopic_endpoint_t *ep =
        dds_get_matched_publication_data(c->server_reader, si[0].publication_handle);
    if (!ep)
        return false;
    *out = ep->participant_key;
    dds_builtintopic_free_endpoint(ep);
    if (!free_slot) /* every slot taken: reuse the first */
        free_slot = &c->bound[0];
    *free_slot = (server_binding){server_id, *out, si[0].publication_handle};
    return true;
}

/* Is this reply from the server it names, and the one we asked? Without
 * this, any writer on the domain could answer for any server (a forged OK
 * with a made-up instance id). expect_server 0 = any server. */
static bool reply_from_server(fs_dds_client *c, const fieldsim_Reply *r,
                              const dds_sample_info_t *si, uint32_t expect_server)
{
    if (expect_server != 0 && r->server_id != expect_server)
        return false;
    dds_builtintopic_endpoint_t *ep =
        dds_get_matched_publication_data(c->reply_reader, si->publication_handle);
    if (!ep)
        return false;
    dds_guid_t writer_pp = ep->participant_key, server_pp;
    dds_builtintopic_free_endpoint(ep);
    return server_participant(c, r->server_id, &server_pp) && same_guid(&writer_pp, &server_pp);
}

/* Take replies until the one for request_id shows up or the deadline. */
static int await_reply(fs_dds_client *c, uint64_t request_id, uint32_t expect_server,
                       double deadline, fs_dds_reply *out)
{
    for (;;) {
        void *ptrs[8] = {0};
        dds_sample_info_t si[8];
        int n;
        while ((n = dds_take(c->reply_reader, ptrs, si, 8, 8)) > 0) {
            int found = 0;
            for (int i = 0; i < n; i++) {
                const fieldsim_Reply *r = ptrs[i];
                if (!si[i].valid_data || found || r->request_id != request_id ||
                    strcmp(r->client_id, c->id) != 0 ||
                    !reply_from_server(c, r, &si[i], expect_server))
                    continue;
                out->status = r->status;
                out->server_id = r->server_id;
                out->instance = r->instance;
                snprintf(out->reason, sizeof out->reason, "%s", r->reason ? r->reason : "");
                out->recording = r->recording;
                snprintf(out->record_path, sizeof out->record_path, "%s",
                         r->record_path ? r->record_path : "");
                out->record_messages = r->record_messages;
                out->record_bytes = r->record_bytes;
                out->record_dropped = r->record_dropped;
                snprintf(out->record_error, sizeof out->record_error, "%s",
                         r->record_error ? r->record_error : "");
                out->start_count =
                    r->start_count <= fieldsim_START_MAX ? r->start_count : 0; /* a bad peer's */
                memcpy(out->start_command, r->start_command, sizeof out->start_command);
                found = 1;
            }
            dds_return_loan(c->reply_reader, ptrs, n);
            memset(ptrs, 0, sizeof ptrs);
            if (found)
                return 0;
        }
        double left = deadline - now_s();
        if (left <= 0)
            return -1;
        dds_attach_t trig;
        dds_waitset_wait(c->reply_ws, &trig, 1, (dds_duration_t)(left * 1e9));
    }
}

/* The server a request is for: the one it names, or its instance's owner
 * (0 = any, an unaddressed create or ping). */
static uint32_t addressed_server(const fieldsim_Request *req)
{
    if (req->server_id != 0)
        return req->server_id;
    return req->op == fieldsim_OP_CREATE || req->op == fieldsim_OP_PING
               ? 0
               : FS_DDS_GID_SERVER(req->instance);
}

int fs_dds_request(fs_dds_client *c, fieldsim_Request *req, double timeout_s, fs_dds_reply *out)
{
    memset(out, 0, sizeof *out);
    if (c->request_writer <= 0) {
        out->status = fieldsim_STATUS_NOT_PERMITTED;
        snprintf(out->reason, sizeof out->reason,
                 "this DDS identity may not send requests (observer permissions)");
        return -1;
    }
    const double deadline = now_s() + timeout_s;
    /* Until the request writer has matched a server's reader, a request
     * would go nowhere: wait for discovery (bounded by the timeout). */
    dds_publication_matched_status_t pm;
    while (dds_get_publication_matched_status(c->request_writer, &pm) == DDS_RETCODE_OK &&
           pm.current_count == 0 && now_s() < deadline)
        sleep_s(0.01);
    pthread_mutex_lock(&c->request_lock);
    (void)drop_replies_locked(c); /* what came since our last request is not for this one */
    snprintf(req->client_id, sizeof req->client_id, "%s", c->id);
    req->request_id = ++c->next_request;
    if (!req->overrides)
        req->overrides = "";
    int rc = -1;
    /* Resend the same request id until a reply comes: the server answers a
     * repeat from its cache, so a retry never acts twice. */
    double resend = 0.25;
    while (now_s() < deadline) {
        dds_return_t w = dds_write(c->request_writer, req);
        if (w != DDS_RETCODE_OK) {
            snprintf(out->reason, sizeof out->reason, "DDS write failed: %s", dds_strretcode(w));
            break;
        }
        double until = now_s() + resend;
        if (until > deadline)
            until = deadline;
        if (await_reply(c, req->request_id, addressed_server(req), until, out) == 0) {
            rc = 0;
            break;
        }
        resend *= 2;
    }
    pthread_mutex_unlock(&c->request_lock);
    if (rc != 0 && !out->reason[0])
        snprintf(out->reason, sizeof out->reason,
                 "no reply within %.1f s (no server on this domain, or the instance's server "
                 "is gone)",
                 timeout_s);
    return rc;
}

int fs_dds_create(fs_dds_client *c, uint32_t server_id, const char *machine,
                  const char *overrides_json, double dt, double rate, double publish_hz,
                  double timeout_s, uint64_t *instance, fs_dds_reply *reply)
{
    const double deadline = now_s() + timeout_s;
    if (server_id == 0) {
        /* the least loaded server that the directory shows */
        fs_dds_wait_servers(c, 1, timeout_s < 2.0 ? timeout_s : 2.0);
        fieldsim_ServerInfo si[64];
        int n = fs_dds_list_servers(c, si, 64);
        double best = 1e300;
        for (int i = 0; i < n && i < 64; i++) {
            double score = si[i].load + 1e-6 * si[i].instances;
            if (score < best) {
                best = score;
                server_id = si[i].server_id;
            }
        }
    }
    fieldsim_Request q;
    fs_dds_request_init(&q, fieldsim_OP_CREATE, 0);
    q.server_id = server_id;
    snprintf(q.machine, sizeof q.machine, "%s", machine ? machine : "");
    q.overrides = (char *)(overrides_json ? overrides_json : "");
    q.dt = dt;
    q.rate = rate;
    q.publish_hz = publish_hz;
    double left = deadline - now_s();
    if (fs_dds_request(c, &q, left > 0.5 ? left : 0.5, reply) != 0)
        return -1;
    if (reply->status != fieldsim_STATUS_OK)
        return -1;
    *instance = reply->instance;
    return 0;
}

int fs_dds_record(fs_dds_client *c, uint64_t instance, bool start, const char *name,
                  double state_hz, double timeout_s, fs_dds_reply *reply)
{
    fieldsim_Request q;
    fs_dds_request_init(&q, start ? fieldsim_OP_RECORD_START : fieldsim_OP_RECORD_STOP, instance);
    if (start && name)
        snprintf(q.record_name, sizeof q.record_name, "%s", name);
    if (start)
        q.record_state_hz = state_hz;
    if (fs_dds_request(c, &q, timeout_s, reply) != 0)
        return -1;
    return reply->status == fieldsim_STATUS_OK ? 0 : -1;
}

int fs_dds_simple(fs_dds_client *c, fieldsim_Op op, uint64_t instance, double timeout_s,
                  fs_dds_reply *reply)
{
    fieldsim_Request q;
    fs_dds_request_init(&q, op, instance);
    if (fs_dds_request(c, &q, timeout_s, reply) != 0)
        return -1;
    return reply->status == fieldsim_STATUS_OK ? 0 : -1;
}

/* ---- directory ---- */

#define LIST_MAX 8192

/* Take what the directory says is gone (disposed, or its writer lost), so
 * the reader does not grow with every instance ever created. Directory reads
 * use our own buffers, never loans: Cyclone 0.10.2 (Debian) crashed in
 * dds_take_mask_wl, in a take on a read condition and in
 * dds_read_instance_mask_wl on this reader once instances had been disposed. */
static void purge_dead(dds_entity_t reader, const dds_topic_descriptor_t *desc)
{
    enum { N = 16 };
    void *ptrs[N];
    dds_sample_info_t si[N];
    for (int i = 0; i < N; i++)
        ptrs[i] = dds_alloc(desc->m_size);
    int n;
    while ((n = dds_take_mask(reader, ptrs, si, N, N,
                              DDS_ANY_SAMPLE_STATE | DDS_ANY_VIEW_STATE |
                                  DDS_NOT_ALIVE_DISPOSED_INSTANCE_STATE |
                                  DDS_NOT_ALIVE_NO_WRITERS_INSTANCE_STATE)) > 0)
        ;
    for (int i = 0; i < N; i++)
        dds_sample_free(ptrs[i], desc, DDS_FREE_ALL);
}

/* Read every alive sample into our own buffers (not a loan: see
 * purge_dead); calls fn for each valid one. */
static int read_alive(dds_entity_t reader, const dds_topic_descriptor_t *desc,
                      bool (*valid)(const void *), void (*fn)(const void *, int, void *, int),
                      void *out, int cap)
{
    purge_dead(reader, desc);
    void **ptrs = calloc(LIST_MAX, sizeof *ptrs);
    dds_sample_info_t *si = calloc(LIST_MAX, sizeof *si);
    char *samples = calloc(LIST_MAX, desc->m_size);
    int count = 0;
    if (ptrs && si && samples) {
        for (int i = 0; i < LIST_MAX; i++)
            ptrs[i] = samples + (size_t)i * desc->m_size;
        int n = dds_read_mask(reader, ptrs, si, LIST_MAX, LIST_MAX,
                              DDS_ANY_SAMPLE_STATE | DDS_ANY_VIEW_STATE | DDS_ALIVE_INSTANCE_STATE);
        for (int i = 0; i < n; i++) {
            if (si[i].valid_data && (!valid || valid(ptrs[i]))) {
                if (count < cap)
                    fn(ptrs[i], count, out, cap);
                count++;
            }
            dds_sample_free(ptrs[i], desc, DDS_FREE_CONTENTS);
        }
    }
    free(samples);
    free(ptrs);
    free(si);
    return count;
}

/* A ServerInfo a real fieldsimd could have written (dds_directory.c): a
 * peer's fake with a negative or non-finite load would otherwise win every
 * "least loaded" choice and swallow the creates. */
static bool server_info_plausible(const fieldsim_ServerInfo *si)
{
    return si->server_id != 0 && si->workers >= 1 && si->workers <= 4096 && isfinite(si->load) &&
           si->load >= 0.0 && si->load <= 1e3 && isfinite(si->uptime) && si->uptime >= 0.0 &&
           isfinite(si->worst_late) && si->worst_late >= 0.0;
}

static void copy_server(const void *s, int i, void *out, int cap)
{
    (void)cap;
    ((fieldsim_ServerInfo *)out)[i] = *(const fieldsim_ServerInfo *)s;
}

static void copy_instance(const void *s, int i, void *out, int cap)
{
    (void)cap;
    fs_dds_instance_entry *e = &((fs_dds_instance_entry *)out)[i];
    const fieldsim_InstanceInfo *ii = s;
    e->info = *ii;
    snprintf(e->overrides, sizeof e->overrides, "%s", ii->overrides ? ii->overrides : "");
    e->info.overrides = e->overrides;
}

static bool server_valid(const void *sample)
{
    return server_info_plausible(sample);
}

int fs_dds_list_servers(fs_dds_client *c, fieldsim_ServerInfo *out, int cap)
{
    return read_alive(c->server_reader, &fieldsim_ServerInfo_desc, server_valid, copy_server, out,
                      cap);
}

int fs_dds_list_instances(fs_dds_client *c, fs_dds_instance_entry *out, int cap)
{
    return read_alive(c->info_reader, &fieldsim_InstanceInfo_desc, NULL, copy_instance, out, cap);
}

int fs_dds_wait_servers(fs_dds_client *c, int n, double timeout_s)
{
    const double deadline = now_s() + timeout_s;
    fieldsim_ServerInfo tmp[1];
    for (;;) {
        if (fs_dds_list_servers(c, tmp, 0) >= n)
            return 0;
        if (now_s() >= deadline)
            return -1;
        sleep_s(0.02);
    }
    (void)tmp;
}

/* The live InstanceInfo of one instance, by key (no full listing). */
static int read_one_instance(fs_dds_client *c, uint64_t instance, fs_dds_instance_entry *out)
{
    fieldsim_InstanceInfo key;
    memset(&key, 0, sizeof key);
    key.instance = instance;
    key.overrides = "";
    dds_instance_handle_t ih = dds_lookup_instance(c->info_reader, &key);
    if (ih == DDS_HANDLE_NIL)
        return 0;
    /* our own buffer, not a loan (see purge_dead) */
    fieldsim_InstanceInfo sample;
    memset(&sample, 0, sizeof sample);
    void *ptrs[1] = {&sample};
    dds_sample_info_t si[1];
    int n = dds_read_instance_mask(c->info_reader, ptrs, si, 1, 1, ih,
                                   DDS_ANY_SAMPLE_STATE | DDS_ANY_VIEW_STATE |
                                       DDS_ALIVE_INSTANCE_STATE);
    int found = n > 0 && si[0].valid_data;
    if (found && out)
        copy_instance(&sample, 0, out, 1);
    dds_sample_free(&sample, &fieldsim_InstanceInfo_desc, DDS_FREE_CONTENTS);
    return found;
}

int fs_dds_wait_instance(fs_dds_client *c, uint64_t instance, bool present, double timeout_s,
                         fs_dds_instance_entry *out)
{
    const double deadline = now_s() + timeout_s;
    for (;;) {
        if ((read_one_instance(c, instance, out) != 0) == present)
            return 0;
        if (now_s() >= deadline)
            return -1;
        sleep_s(0.02);
    }
}

/* ---- commands and state ---- */

uint64_t fs_dds_next_seq(fs_dds_client *c)
{
    return atomic_fetch_add(&c->seq, 1) + 1;
}

int fs_dds_send_command(fs_dds_client *c, fs_wire_machine machine, void *sample)
{
    if ((unsigned)machine >= FS_WIRE_N_MACHINES || c->command_writer[machine] <= 0)
        return -1; /* no such machine, or an observer identity */
    const fs_wire_types *t = &fs_wire_machines[machine];
    fieldsim_CommandHeader *h = fs_wire_command_hdr(t, sample);
    snprintf(h->client_id, sizeof h->client_id, "%s", c->id);
    return dds_write(c->command_writer[machine], sample) == DDS_RETCODE_OK ? 0 : -1;
}

typedef union {
    fieldsim_ForwarderState f;
    fieldsim_ShovelState s;
} any_state;

#define STATE_BATCH 16

int fs_dds_wait_state(fs_dds_client *c, fs_wire_machine machine, uint64_t instance,
                      double timeout_s, void *out)
{
    if ((unsigned)machine >= FS_WIRE_N_MACHINES || c->state_reader[machine] <= 0)
        return -1;
    const fs_wire_types *t = &fs_wire_machines[machine];
    const double deadline = now_s() + timeout_s;
    any_state buf[STATE_BATCH];
    void *ptrs[STATE_BATCH];
    dds_sample_info_t si[STATE_BATCH];
    for (int i = 0; i < STATE_BATCH; i++)
        ptrs[i] = &buf[i];
    for (;;) {
        int n, found = 0;
        while ((n = dds_take(c->state_reader[machine], ptrs, si, STATE_BATCH, STATE_BATCH)) > 0)
            for (int i = 0; i < n; i++)
                if (si[i].valid_data && *fs_wire_state_instance(t, &buf[i]) == instance) {
                    memcpy(out, &buf[i], t->state_size);
                    found = 1;
                }
        if (found)
            return 0;
        double left = deadline - now_s();
        if (left <= 0)
            return -1;
        dds_attach_t trig;
        dds_waitset_wait(c->state_ws[machine], &trig, 1, (dds_duration_t)(left * 1e9));
    }
}

static void on_state_data(dds_entity_t reader, void *arg)
{
    fs_dds_client *c = arg;
    int machine = reader == c->state_reader[0] ? 0 : 1;
    any_state buf[STATE_BATCH];
    void *ptrs[STATE_BATCH];
    dds_sample_info_t si[STATE_BATCH];
    for (int i = 0; i < STATE_BATCH; i++)
        ptrs[i] = &buf[i];
    int n;
    while ((n = dds_take(reader, ptrs, si, STATE_BATCH, STATE_BATCH)) > 0)
        for (int i = 0; i < n; i++)
            if (si[i].valid_data && c->cb)
                c->cb(c->cb_user, (fs_wire_machine)machine, &buf[i]);
}

int fs_dds_client_on_state(fs_dds_client *c, fs_dds_state_cb cb, void *user)
{
    for (int i = 0; i < FS_WIRE_N_MACHINES; i++)
        if (c->state_reader[i] <= 0)
            return -1;
    c->cb = cb;
    c->cb_user = user;
    dds_listener_t *l = NULL;
    if (cb) {
        l = dds_create_listener(c);
        dds_lset_data_available(l, on_state_data);
    }
    for (int i = 0; i < FS_WIRE_N_MACHINES; i++)
        dds_set_listener(c->state_reader[i], l);
    if (l)
        dds_delete_listener(l);
    return 0;
}
