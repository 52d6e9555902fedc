/* dds_requests.c — the request/reply service of the DDS adapter: every
 * Request addressed to this server gets exactly one Reply (a retried request
 * gets the same reply again), on the service thread. */
#include "dds_server_int.h"

#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "catalog.h"

#define MAX_STEPS 1000000u
#define DT_MIN    1e-5
#define DT_MAX    1.0
#define RATE_MAX  1000.0
/* A positive rate below this is refused: the engine's pacing period dt/rate
 * overflows its int64 ns clock for tiny rates (found by the hostile-peer
 * test under UBSan with rate = 1e-320). */
#define RATE_MIN         1e-3
#define PUBLISH_MAX      10000.0
#define LOCKSTEP_TIMEOUT 3600.0

typedef struct reply_ctx {
    fieldsim_Reply *r;
    char *reason;
    size_t reason_len;
} reply_ctx;

static void fail(reply_ctx *c, fieldsim_Status st, const char *fmt, const char *a)
{
    c->r->status = st;
    snprintf(c->reason, c->reason_len, fmt, a ? a : "");
}

/* Map an engine result to a reply; returns true when ok. */
static bool engine_result(reply_ctx *c, int rc)
{
    switch (rc) {
    case FS_OK:
        return true;
    case FS_ENOINST:
        fail(c, fieldsim_STATUS_UNKNOWN_INSTANCE, "no such instance on this server%s", NULL);
        break;
    case FS_EFULL:
        fail(c, fieldsim_STATUS_FULL, "server is at its instance limit%s", NULL);
        break;
    case FS_ELEASE:
    case FS_ENOTHOLDER:
        fail(c, fieldsim_STATUS_NOT_HOLDER, "%s", fs_engine_strerror(rc));
        break;
    case FS_ESTATE:
    case FS_EINVAL:
    case FS_EPARAMS:
        fail(c, fieldsim_STATUS_BAD_REQUEST, "%s", fs_engine_strerror(rc));
        break;
    default:
        fail(c, fieldsim_STATUS_INTERNAL, "%s", fs_engine_strerror(rc));
        break;
    }
    return false;
}

static bool same_guid(const dds_guid_t *a, const dds_guid_t *b)
{
    return memcmp(a->v, b->v, sizeof a->v) == 0;
}

/* Unregister the reply key `name` (a reply writer keeps every key it has
 * written registered, with its history, until unregistered). The key is the
 * name, shared by every record of that name: written since its last
 * unregister (by any of them, or just now: written), it is in the
 * history's index, and the unregister hands back its instance-map entry
 * (dds_keyref.c). */
static void reply_key_unregister(fs_dds_server *s, const char *name, bool written)
{
    fieldsim_Reply key;
    memset(&key, 0, sizeof key);
    snprintf(key.client_id, sizeof key.client_id, "%s", name);
    key.reason = key.record_path = key.record_error = "";
    bool indexed = written;
    for (int i = 0; i < FS_DDS_MAX_CLIENTS; i++) {
        fs_dds_client_rec *o = &s->clients[i];
        if (o->used && strcmp(o->name, key.client_id) == 0) {
            indexed |= o->reply_indexed;
            o->reply_indexed = false;
        }
    }
    if (indexed)
        fs_dds_unregister_indexed(&s->keyref, s->reply_writer, &key);
    else
        dds_unregister_instance(s->reply_writer, &key);
}

/* Free a client's record and its reply instance. */
static void client_forget(fs_dds_server *s, fs_dds_client_rec *c)
{
    reply_key_unregister(s, c->name, false);
    memset(c, 0, sizeof *c);
}

/* The record of (participant, name), made if new. A new client takes a free
 * slot or the least recently seen one that holds no lease; NULL when every
 * slot holds a lease (the caller answers STATUS_FULL). */
static fs_dds_client_rec *client_find(fs_dds_server *s, const char *name,
                                      const dds_guid_t *participant)
{
    fs_dds_client_rec *free_slot = NULL, *oldest = NULL;
    for (int i = 0; i < FS_DDS_MAX_CLIENTS; i++) {
        fs_dds_client_rec *c = &s->clients[i];
        if (c->used && strcmp(c->name, name) == 0 && same_guid(&c->participant, participant))
            return c;
        if (!c->used && !free_slot)
            free_slot = c;
        if (c->used && !c->holds_lease && (!oldest || c->last_seen_ns < oldest->last_seen_ns))
            oldest = c;
    }
    fs_dds_client_rec *c = free_slot ? free_slot : oldest;
    if (!c)
        return NULL;
    if (c->used)
        client_forget(s, c);
    memset(c, 0, sizeof *c);
    c->used = true;
    snprintf(c->name, sizeof c->name, "%s", name);
    c->participant = *participant;
    c->id = fs_dds_client_hash(name, participant);
    return c;
}

/* Does `client` still hold a control lease on any instance? */
static bool client_holds_any_lease(fs_dds_server *s, fs_client_id client)
{
    size_t n = fs_engine_list(s->engine, s->list, s->cap_list);
    if (n > s->cap_list)
        return true; /* the snapshot is short: assume it does (liveness re-checks) */
    for (size_t i = 0; i < n; i++)
        if (s->list[i].lease_holder == client)
            return true;
    return false;
}

const char *fs_dds_client_name(fs_dds_server *s, fs_client_id id, char *buf, size_t len)
{
    buf[0] = '\0';
    if (!id)
        return buf;
    for (int i = 0; i < FS_DDS_MAX_CLIENTS; i++)
        if (s->clients[i].used && s->clients[i].id == id) {
            snprintf(buf, len, "%s", s->clients[i].name);
            return buf;
        }
    static const char *const transports[] = {"?", "local", "dds", "gateway"};
    unsigned tr = (unsigned)(id >> 56);
    snprintf(buf, len, "%s:%llx", tr < 4 ? transports[tr] : "?",
             (unsigned long long)(id & 0x00FFFFFFFFFFFFFFull));
    return buf;
}

static bool finite_in(double x, double lo, double hi)
{
    return isfinite(x) && x >= lo && x <= hi;
}

/* 0 (as fast as possible) or a real-time factor in [RATE_MIN, RATE_MAX]. */
static bool valid_rate(double r)
{
    return r == 0.0 || finite_in(r, RATE_MIN, RATE_MAX);
}

static void op_create(fs_dds_server *s, const fieldsim_Request *q, reply_ctx *c)
{
    char machine[sizeof q->machine];
    snprintf(machine, sizeof machine, "%s", q->machine);
    const fs_model *model = fs_catalog_find(machine);
    if (!model) {
        char why[200];
        snprintf(why, sizeof why, "unknown machine \"%s\" (this server has: %s)", machine,
                 fs_catalog_names());
        fail(c, fieldsim_STATUS_UNKNOWN_MACHINE, "%s", why);
        return;
    }
    fs_instance_options opt;
    fs_instance_options_default(&opt);
    opt.require_lease = 1; /* commands only from a lease holder, as on every path */
    opt.dt = q->dt == 0.0 ? s->cfg.default_dt : q->dt;
    opt.rtf = q->rate < 0.0 ? s->cfg.default_rate : q->rate;
    opt.publish_hz = q->publish_hz == 0.0 ? s->cfg.default_publish_hz : q->publish_hz;
    if (q->lockstep_on) {
        opt.lockstep = 1;
        opt.lockstep_timeout_s = q->lockstep_timeout;
        opt.lockstep_fallback = q->lockstep_fallback == fieldsim_FALLBACK_PAUSE
                                    ? FS_LOCKSTEP_FALLBACK_PAUSE
                                : q->lockstep_fallback == fieldsim_FALLBACK_RUN
                                    ? FS_LOCKSTEP_FALLBACK_RUN
                                    : (fs_lockstep_fallback)-1; /* refused below */
    }
    /* The rule the config file and the gateway apply too. */
    char bad[120];
    if (fs_instance_options_check(&opt, bad, sizeof bad) != FS_OK) {
        fail(c, fieldsim_STATUS_BAD_REQUEST, "%s", bad);
        return;
    }
    char why[200] = "";
    void *params = fs_catalog_params_text(model, q->overrides, why, sizeof why);
    if (!params) {
        fail(c, fieldsim_STATUS_BAD_OVERRIDES, "%s", why);
        return;
    }
    fs_instance_id id = 0;
    int rc = fs_engine_create_instance(s->engine, model, params, &opt, &id);
    free(params);
    if (!engine_result(c, rc))
        return;
    fs_dds_server_note_overrides(s, id, q->overrides);
    c->r->instance = FS_DDS_GID(s->server_id, id);
}

/* The command a new lease starts from, into the reply: the instance's hold
 * from its live state (fs_engine_hold_command), flattened (wire.h). None
 * (start_count 0) if the engine has none or it does not fit. */
static void start_command(fs_engine *e, fs_instance_id id, fieldsim_Reply *r)
{
    fs_instance_info ii;
    _Alignas(max_align_t) unsigned char cmd[FS_HOLD_MAX_COMMAND];
    r->start_count = 0;
    if (fs_engine_instance_info(e, id, &ii) != FS_OK || ii.model->command_size > sizeof cmd ||
        fs_engine_hold_command(e, id, cmd, ii.model->command_size) != FS_OK)
        return;
    int n = fs_wire_command_flatten(ii.model, cmd, r->start_command, fieldsim_START_MAX);
    r->start_count = n > 0 ? (uint32_t)n : 0;
}

static void op_instance(fs_dds_server *s, const fieldsim_Request *q, fs_dds_client_rec *cl,
                        reply_ctx *c)
{
    fs_instance_id id = FS_DDS_GID_LOCAL(q->instance);
    fs_engine *e = s->engine;
    c->r->instance = q->instance;
    switch (q->op) {
    case fieldsim_OP_DESTROY:
        engine_result(c, fs_engine_destroy_instance(e, id)); /* overrides: on_event */
        break;
    case fieldsim_OP_PAUSE:
        engine_result(c, fs_engine_pause(e, id));
        break;
    case fieldsim_OP_RESUME:
        engine_result(c, fs_engine_resume(e, id));
        break;
    case fieldsim_OP_STEP:
        if (q->steps < 1 || q->steps > MAX_STEPS) {
            fail(c, fieldsim_STATUS_BAD_REQUEST, "steps must be in [1, 1000000]%s", NULL);
            break;
        }
        if (fs_engine_step(e, id, q->steps) == FS_ESTATE)
            fail(c, fieldsim_STATUS_BAD_REQUEST,
                 "instance is running: pause it or turn lock-step on first%s", NULL);
        else
            engine_result(c, FS_OK);
        break;
    case fieldsim_OP_RESET:
        engine_result(c, fs_engine_reset(e, id));
        break;
    case fieldsim_OP_SET_RATE:
        if (!valid_rate(q->rate))
            fail(c, fieldsim_STATUS_BAD_REQUEST, "rate must be 0 or in [0.001, 1000]%s", NULL);
        else
            engine_result(c, fs_engine_set_rtf(e, id, q->rate));
        break;
    case fieldsim_OP_SET_PUBLISH:
        if (!finite_in(q->publish_hz, 0.01, PUBLISH_MAX))
            fail(c, fieldsim_STATUS_BAD_REQUEST, "publish_hz must be in [0.01, 10000]%s", NULL);
        else
            engine_result(c, fs_engine_set_publish_hz(e, id, q->publish_hz));
        break;
    case fieldsim_OP_TAKE_CONTROL: {
        int rc = fs_engine_take_control(e, id, cl->id, 0);
        if (rc == FS_ELEASE) {
            fs_instance_info ii;
            char who[64] = "another client";
            if (fs_engine_instance_info(e, id, &ii) == FS_OK)
                fs_dds_client_name(s, ii.lease_holder, who, sizeof who);
            fail(c, fieldsim_STATUS_NOT_HOLDER, "control is held by %s", who);
        } else if (engine_result(c, rc)) {
            cl->holds_lease = true;
            start_command(e, id, c->r);
        }
        break;
    }
    case fieldsim_OP_RELEASE_CONTROL:
        /* A client with no lease left frees its slot for eviction: without
         * this, 256 names that each took and released a lease filled the
         * table for good. */
        if (engine_result(c, fs_engine_release_control(e, id, cl->id)))
            cl->holds_lease = client_holds_any_lease(s, cl->id);
        break;
    case fieldsim_OP_LOCKSTEP:
        if (q->lockstep_on && (!finite_in(q->lockstep_timeout, 1e-3, LOCKSTEP_TIMEOUT) ||
                               (q->lockstep_fallback != fieldsim_FALLBACK_PAUSE &&
                                q->lockstep_fallback != fieldsim_FALLBACK_RUN))) {
            fail(c, fieldsim_STATUS_BAD_REQUEST,
                 "lock-step needs lockstep_timeout in [0.001, 3600] s and a valid fallback%s",
                 NULL);
            break;
        }
        engine_result(c, fs_engine_set_lockstep(e, id, q->lockstep_on ? 1 : 0,
                                                q->lockstep_on ? q->lockstep_timeout : 0.0,
                                                q->lockstep_fallback == fieldsim_FALLBACK_PAUSE
                                                    ? FS_LOCKSTEP_FALLBACK_PAUSE
                                                    : FS_LOCKSTEP_FALLBACK_RUN));
        break;
    case fieldsim_OP_RECORD_START:
    case fieldsim_OP_RECORD_STOP: {
        char why[256] = "";
        fieldsim_Status st =
            fs_dds_record_op(s, q, c->r, cl->last_path, sizeof cl->last_path, cl->last_rec_error,
                             sizeof cl->last_rec_error, why, sizeof why);
        if (st != fieldsim_STATUS_OK)
            fail(c, st, "%s", why);
        break;
    }
    default:
        fail(c, fieldsim_STATUS_BAD_REQUEST, "unknown op%s", NULL);
        break;
    }
}

/* Does this request concern this server? */
static bool addressed_to_us(const fs_dds_server *s, const fieldsim_Request *q)
{
    if (q->op == fieldsim_OP_CREATE || q->op == fieldsim_OP_PING)
        return q->server_id == s->server_id || (q->server_id == 0 && s->cfg.accept_any_create);
    uint32_t owner = FS_DDS_GID_SERVER(q->instance);
    if (owner == s->server_id)
        return true;
    /* An id naming no server at all: the addressed server (or, unaddressed,
     * every server that accepts anonymous requests) says it is unknown. */
    return owner == 0 &&
           (q->server_id == s->server_id || (q->server_id == 0 && s->cfg.accept_any_create));
}

/* What a role may ask for (the WebSocket gateway's table, docs/dds.md):
 * observers nothing, operators ping and the lease (and stepping an instance
 * whose lease they hold: a lock-step controller), admins everything. */
static bool role_allows(fs_dds_server *s, fs_dds_role role, const fieldsim_Request *q,
                        const fs_dds_client_rec *cl)
{
    if (role == FS_DDS_ROLE_ADMIN)
        return true;
    if (role != FS_DDS_ROLE_OPERATOR)
        return false;
    switch (q->op) {
    case fieldsim_OP_PING:
    case fieldsim_OP_TAKE_CONTROL:
    case fieldsim_OP_RELEASE_CONTROL:
        return true;
    case fieldsim_OP_STEP: {
        fs_instance_info ii;
        return fs_engine_instance_info(s->engine, FS_DDS_GID_LOCAL(q->instance), &ii) == FS_OK &&
               ii.lease_holder == cl->id;
    }
    default:
        return false;
    }
}

/* An answer from no client record (the table is full): not cached, so a
 * retry is answered again, as it should be while the table stays full. No
 * record will ever unregister its key, so it is unregistered at once (the
 * reply still reaches its reader, then the unregister): before, every name
 * answered STATUS_FULL stayed registered with its history and its key for
 * the life of the server, a growth any peer could drive by asking under new
 * names while the table was full (test_dds_reply_churn). */
static void reply_without_record(fs_dds_server *s, const fieldsim_Request *q, fieldsim_Status st,
                                 const char *reason)
{
    fieldsim_Reply r;
    memset(&r, 0, sizeof r);
    snprintf(r.client_id, sizeof r.client_id, "%s", q->client_id);
    r.request_id = q->request_id;
    r.server_id = s->server_id;
    r.status = st;
    r.instance = q->instance;
    r.reason = (char *)reason;
    r.record_path = r.record_error = "";
    atomic_fetch_add_explicit(&s->n_replies_error, 1, memory_order_relaxed);
    reply_key_unregister(s, r.client_id, dds_write(s->reply_writer, &r) == DDS_RETCODE_OK);
}

static void handle_one(fs_dds_server *s, fieldsim_Request *q, dds_instance_handle_t pub)
{
    if (!addressed_to_us(s, q))
        return;
    fs_dds_peer peer;
    if (!fs_dds_peer_lookup(&s->req_peers, s->request_reader, pub, &peer))
        return; /* its writer is gone: nobody is left to read an answer */
    atomic_fetch_add_explicit(&s->n_requests, 1, memory_order_relaxed);
    q->client_id[sizeof q->client_id - 1] = '\0';
    q->machine[sizeof q->machine - 1] = '\0';
    fs_dds_client_rec *cl = client_find(s, q->client_id, &peer.participant);
    if (!cl) {
        char why[96];
        snprintf(why, sizeof why, "server busy: all %d DDS client slots hold control leases",
                 FS_DDS_MAX_CLIENTS);
        reply_without_record(s, q, fieldsim_STATUS_FULL, why);
        return;
    }
    cl->last_seen_ns = fs_engine_now_ns();
    cl->pub = pub;
    if (cl->have_reply && q->request_id <= cl->last_request) {
        atomic_fetch_add_explicit(&s->n_duplicates, 1, memory_order_relaxed);
        if (q->request_id == cl->last_request &&
            dds_write(s->reply_writer, &cl->last_reply) == DDS_RETCODE_OK)
            cl->reply_indexed = true;
        return;
    }
    fieldsim_Reply *r = &cl->last_reply;
    memset(r, 0, sizeof *r);
    snprintf(r->client_id, sizeof r->client_id, "%s", q->client_id);
    r->request_id = q->request_id;
    r->server_id = s->server_id;
    r->status = fieldsim_STATUS_OK;
    cl->last_reason[0] = cl->last_path[0] = cl->last_rec_error[0] = '\0';
    r->reason = cl->last_reason;
    r->record_path = cl->last_path;
    r->record_error = cl->last_rec_error;
    reply_ctx c = {r, cl->last_reason, sizeof cl->last_reason};

    if ((unsigned)q->op > (unsigned)fieldsim_OP_RECORD_STOP)
        fail(&c, fieldsim_STATUS_BAD_REQUEST, "unknown op%s", NULL);
    else if (!role_allows(s, peer.role, q, cl)) {
        r->instance = q->instance;
        fail(&c, fieldsim_STATUS_NOT_PERMITTED, "not permitted for the %s role",
             fs_dds_role_name(peer.role));
    } else if (q->op == fieldsim_OP_CREATE)
        op_create(s, q, &c);
    else if (q->op == fieldsim_OP_PING)
        ;
    else if (FS_DDS_GID_SERVER(q->instance) != s->server_id) {
        r->instance = q->instance;
        fail(&c, fieldsim_STATUS_UNKNOWN_INSTANCE, "no such instance (bad id)%s", NULL);
    } else
        op_instance(s, q, cl, &c);

    if (r->status != fieldsim_STATUS_OK)
        atomic_fetch_add_explicit(&s->n_replies_error, 1, memory_order_relaxed);
    cl->last_request = q->request_id;
    cl->have_reply = true;
    if (dds_write(s->reply_writer, r) == DDS_RETCODE_OK)
        cl->reply_indexed = true;
    atomic_store(&s->dirty, true); /* the directory shows the change promptly */
}

#define REQ_BATCH 16

void fs_dds_handle_requests(fs_dds_server *s)
{
    void *ptrs[REQ_BATCH];
    dds_sample_info_t infos[REQ_BATCH];
    for (;;) {
        memset(ptrs, 0, sizeof ptrs);
        int n = dds_take(s->request_reader, ptrs, infos, REQ_BATCH, REQ_BATCH);
        if (n <= 0)
            return;
        for (int i = 0; i < n; i++) {
            if (!infos[i].valid_data)
                continue;
            fieldsim_Request *q = ptrs[i];
            char *own = q->overrides;
            if (!q->overrides) /* a peer may send a null string */
                q->overrides = "";
            handle_one(s, q, infos[i].publication_handle);
            q->overrides = own; /* the loan frees what it allocated */
        }
        dds_return_loan(s->request_reader, ptrs, n);
    }
}

/* The Request writers matched now, in a buffer grown to fit (a peer with
 * many writers must not make the check give up). Returns the count, or -1. */
static int matched_request_writers(fs_dds_server *s, dds_instance_handle_t **buf, size_t *cap)
{
    for (;;) {
        int n = dds_get_matched_publications(s->request_reader, *buf, *cap);
        if (n < 0 || (size_t)n <= *cap)
            return n;
        dds_instance_handle_t *b = realloc(*buf, (size_t)n * 2 * sizeof *b);
        if (!b)
            return -1;
        *buf = b;
        *cap = (size_t)n * 2;
    }
}

/* A client whose Request writer is no longer matched has gone (process
 * exited or was killed): end its leases so lock-step falls back at once.
 * A gone client without a lease is forgotten (record and reply instance):
 * before, each departed client's reply instance stayed registered until its
 * slot was reused, and with client churn the reply writer's history grew to
 * FS_DDS_MAX_CLIENTS instances. A record is only forgotten once its request
 * writer has been seen (pub != 0), so a client whose first request is being
 * answered is never mistaken for a gone one. */
void fs_dds_check_liveness(fs_dds_server *s)
{
    int n = -1;
    for (int i = 0; i < FS_DDS_MAX_CLIENTS; i++) {
        fs_dds_client_rec *c = &s->clients[i];
        if (!c->used || !c->pub)
            continue;
        if (!c->holds_lease) {
            if (n < 0)
                n = matched_request_writers(s, &s->alive, &s->cap_alive);
            if (n < 0)
                return;
            bool alive = false;
            for (int k = 0; k < n; k++)
                alive |= s->alive[k] == c->pub;
            if (!alive)
                client_forget(s, c);
            continue;
        }
        if (n < 0)
            n = matched_request_writers(s, &s->alive, &s->cap_alive);
        if (n < 0)
            return; /* cannot tell: keep the leases */
        bool found = false;
        for (int k = 0; k < n; k++)
            if (s->alive[k] == c->pub)
                found = true;
        if (!found) {
            unsigned released = fs_engine_client_gone(s->engine, c->id, FS_HOLD_CONTROLLER_LOST);
            fprintf(stderr,
                    "fieldsimd: dds: client \"%s\" gone, %u lease(s) released, its instance(s) "
                    "held: controller_lost\n",
                    c->name, released);
            c->holds_lease = false;
            atomic_store(&s->dirty, true);
        }
    }
}
