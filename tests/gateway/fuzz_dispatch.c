/* fuzz_dispatch.c — libFuzzer target for the gateway's dispatcher with
 * sessions and leases: a script of messages on four connections, closes,
 * session expiry and directory refreshes runs against a real (unstarted)
 * engine through the engine backend, with the gateway's own session, lease,
 * subscription and send-queue code. No lws: connections are made with
 * gw_conn_open(gw, NULL) and their queues drained here.
 *
 * Script (text, one step per line):
 *   0..3<json>   the message <json> on connection 0..3 (opened if needed)
 *   c0..c3       connection 0..3 closes (its session detaches)
 *   x            every detached session's grace period ends
 *   d            directory refresh and state fan-out
 *
 * Invariants checked (abort = finding), besides ASan/UBSan:
 *   - every message with a usable id gets exactly one reply or error with
 *     that id; every message the gateway queues is a JSON object with a type;
 *   - no instance is leased by two sessions; an observer holds no lease;
 *   - the shared send budget equals the bytes in the queues; the counts of
 *     connections, authenticated connections and sessions match the lists.
 * The session tokens are the harness's own (one per role). */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "catalog.h"
#include "engine.h"
#include "gw_internal.h"
#include "test_cart.h"

#define N_CONN 4

static fs_engine *engine;
static fs_gateway *gw;
static gw_conn *conns[N_CONN];

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc, (void)argv;
    fs_catalog_add(&test_cart_model);
    fs_engine_config ec;
    fs_engine_config_default(&ec);
    ec.n_workers = 1;
    ec.max_instances = 64;
    char err[256];
    engine = fs_engine_create(&ec, err, sizeof err); /* not started: no threads */
    gw = calloc(1, sizeof *gw);
    json_t *cfg =
        json_pack("{s:i, s:f, s:[{s:s, s:s, s:s}, {s:s, s:s, s:s}, {s:s, s:s, s:s}], s:{s:i, s:i}}",
                  "port", 0, "session_grace_s", 3600.0, "tokens", "token", "observer-token-0123",
                  "role", "observer", "name", "obs", "token", "operator-token-0123", "role",
                  "operator", "name", "op", "token", "admin-token-01234567", "role", "admin",
                  "name", "adm", "limits", "max_sessions_per_token", 3, "max_subscriptions", 4);
    if (!engine || !gw || gw_config_parse(cfg, &gw->cfg, err, sizeof err) != 0)
        abort();
    json_decref(cfg);
    pthread_mutex_init(&gw->async.mu, NULL);
    pthread_cond_init(&gw->async.cv, NULL);
    pthread_rwlock_init(&gw->wake_mu, NULL);
    gw->queued.limit = gw->cfg.send_queue_total_bytes;
    gw_sink sink = {gw, gw_sink_on_state, gw_sink_on_directory, gw_sink_on_flush};
    gw_error e;
    if (gw_backend_engine_init(&gw->be, engine, &sink, &e) != 0)
        abort();
    return 0;
}

/* The gateway's own rule for an id it echoes (gw_proto.c). */
static json_t *usable_id(const char *text, size_t len, json_t **root)
{
    *root = json_loadb(text, len, JSON_REJECT_DUPLICATES, NULL);
    json_t *id = json_is_object(*root) ? json_object_get(*root, "id") : NULL;
    if (id && ((json_is_string(id) && json_string_length(id) <= 64) || json_is_integer(id)))
        return id;
    return NULL;
}

static void closed(unsigned k)
{
    if (conns[k])
        gw_conn_closed(gw, conns[k]);
    conns[k] = NULL;
}

/* Take what the gateway queued for connection k; count the answers to id. */
static unsigned drain(unsigned k, const json_t *id)
{
    gw_conn *c = conns[k];
    unsigned answers = 0;
    gw_msg *m;
    while ((m = gw_sendq_pop(&c->q))) {
        json_t *j = json_loadb((const char *)gw_msg_payload(m), m->len, 0, NULL);
        const char *type = json_string_value(json_object_get(j, "type"));
        if (!type)
            abort(); /* not an object with a type */
        const json_t *mid = json_object_get(j, "id");
        if (id && mid && json_equal(id, mid) &&
            (strcmp(type, "reply") == 0 || strcmp(type, "error") == 0))
            answers++;
        json_decref(j);
        gw_msg_unref(m);
    }
    gw_msg_unref(c->dir_pending);
    c->dir_pending = NULL;
    if (c->s)
        for (unsigned i = 0; i < c->s->n_subs; i++) {
            gw_msg_unref(c->s->subs[i]->pending);
            c->s->subs[i]->pending = NULL;
        }
    c->n_state_pending = 0;
    return answers;
}

static void check_invariants(void)
{
    size_t bytes = 0;
    unsigned n = 0, authed = 0, sessions = 0;
    for (gw_conn *c = gw->conns; c; c = c->next)
        bytes += c->q.bytes, n++, authed += c->authed != 0;
    if (bytes != gw->queued.used || n != gw->n_conns || authed != gw->n_authed)
        abort();
    for (gw_session *s = gw->sessions; s; s = s->next) {
        sessions++;
        if (s->role == GW_ROLE_OBSERVER && s->n_leases)
            abort();
        for (unsigned i = 0; i < s->n_leases; i++)
            for (gw_session *t = s->next; t; t = t->next)
                if (gw_session_lease(t, s->leases[i].inst->iid))
                    abort(); /* two holders */
    }
    if (sessions != gw->n_sessions)
        abort();
}

static void step(const char *line, size_t len)
{
    if (len == 0)
        return;
    if (line[0] >= '0' && line[0] <= '3') {
        unsigned k = (unsigned)(line[0] - '0');
        if (!conns[k])
            conns[k] = gw_conn_open(gw, NULL);
        json_t *root;
        const json_t *id = usable_id(line + 1, len - 1, &root);
        gw_dispatch(conns[k], line + 1, len - 1);
        int was_closing = conns[k]->close_code != 0;
        unsigned a = drain(k, id);
        /* Exactly one answer; a connection closed for what it did (flooding,
         * a reply queue over its bound) gets none after the close. */
        if (id && !was_closing && a != 1)
            abort();
        if (id && a > 1)
            abort();
        json_decref(root);
        if (conns[k]->close_code || (conns[k]->linger_code && conns[k]->q.count == 0))
            closed(k);
    } else if (line[0] == 'c' && len >= 2 && line[1] >= '0' && line[1] <= '3') {
        closed((unsigned)(line[1] - '0'));
    } else if (line[0] == 'x') {
        for (gw_session *s = gw->sessions; s; s = s->next)
            if (!s->conn)
                s->detached_at = -1e9;
        gw_session_sweep(gw);
    } else if (line[0] == 'd') {
        gw_directory_refresh(gw);
        gw_fanout(gw);
        for (unsigned k = 0; k < N_CONN; k++)
            if (conns[k])
                drain(k, NULL);
    }
    check_invariants();
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    const char *p = (const char *)data, *end = p + size;
    while (p < end) {
        const char *nl = memchr(p, '\n', (size_t)(end - p));
        size_t n = nl ? (size_t)(nl - p) : (size_t)(end - p);
        step(p, n);
        p += n + 1;
    }
    /* Back to empty for the next input: connections, sessions, instances. */
    for (unsigned k = 0; k < N_CONN; k++)
        closed(k);
    while (gw->sessions)
        gw_session_free(gw, gw->sessions, FS_HOLD_CLIENT_GONE);
    fs_instance_info info[64];
    size_t n = fs_engine_list(engine, info, 64);
    for (size_t i = 0; i < n && i < 64; i++)
        fs_engine_destroy_instance(engine, info[i].id);
    gw_directory_refresh(gw);
    if (gw->insts || gw->queued.used || gw->n_conns || gw->n_authed)
        abort(); /* something outlived its users */
    return 0;
}
