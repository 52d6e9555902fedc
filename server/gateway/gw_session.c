/* gw_session.c — a session outlives its connection by the grace period, so
 * a client that reconnects with its session id gets its subscriptions and
 * leases back. While detached its leased machines are commanded neutral
 * (hold still) but the lease is kept. */
#include "gw_internal.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/random.h>

static void make_sid(char out[40])
{
    unsigned char r[16];
    if (getrandom(r, sizeof r, 0) != (ssize_t)sizeof r) {
        /* Fallback: unique, if guessable; only the resume feature is weaker. */
        uint64_t t = (uint64_t)(gw_now() * 1e9);
        memcpy(r, &t, 8);
        memcpy(r + 8, &t, 8);
    }
    for (int i = 0; i < 16; i++)
        snprintf(out + 2 * i, 3, "%02x", r[i]);
}

gw_session *gw_session_new(fs_gateway *gw, gw_role role, const char *name, const char *token)
{
    gw_session *s = calloc(1, sizeof *s);
    if (!s)
        return NULL;
    make_sid(s->sid);
    s->num = ++gw->next_session_num;
    s->role = role;
    snprintf(s->name, sizeof s->name, "%s", name);
    snprintf(s->token, sizeof s->token, "%s", token);
    s->next = gw->sessions;
    gw->sessions = s;
    gw->n_sessions++;
    return s;
}

gw_session *gw_session_find(fs_gateway *gw, const char *sid)
{
    for (gw_session *s = gw->sessions; s; s = s->next)
        if (strcmp(s->sid, sid) == 0)
            return s;
    return NULL;
}

void gw_session_attach(gw_session *s, gw_conn *c)
{
    s->conn = c;
    c->s = s;
    c->rr = 0;
    c->n_state_pending = 0;
}

/* The machine holds through the backend's hold (exact: the engine's worker
 * computes it at its step boundary). A backend without one (a remote
 * instance over DDS: the gateway cannot see its model state, and a command
 * built from its initial state would drive it back there) gets its lease
 * released instead, and the server that runs it holds it (lease_released):
 * the session then has to take control again after a resume. */
static void hold_lease(fs_gateway *gw, gw_session *s, gw_lease *l, int reason)
{
    gw_error e;
    if (gw->be.ops->hold && gw->be.ops->hold(gw->be.impl, l->inst->iid, s->num, reason, &e) == 0)
        return;
    gw_session_drop_lease(gw, s, l, 1);
}

void gw_session_detach(gw_session *s, int reason)
{
    fs_gateway *gw = s->conn ? s->conn->gw : NULL;
    for (unsigned i = 0; i < s->n_subs; i++) {
        gw_msg_unref(s->subs[i]->pending);
        s->subs[i]->pending = NULL;
    }
    s->conn = NULL;
    s->detached_at = gw_now();
    if (!gw)
        return;
    /* Hold the machines still while nobody drives them. */
    for (unsigned i = s->n_leases; i-- > 0;) /* backwards: a lease may be dropped */
        hold_lease(gw, s, &s->leases[i], reason);
}

void gw_session_deliver_parked(gw_session *s)
{
    if (!s->conn || !s->parked)
        return;
    size_t i;
    json_t *a;
    json_array_foreach(s->parked, i, a) gw_conn_send(s->conn, json_incref(a));
    json_decref(s->parked);
    s->parked = NULL;
}

gw_lease *gw_session_lease(gw_session *s, gw_iid id)
{
    for (unsigned i = 0; i < s->n_leases; i++)
        if (s->leases[i].inst->iid == id)
            return &s->leases[i];
    return NULL;
}

void gw_session_add_lease(fs_gateway *gw, gw_session *s, gw_inst *in, unsigned char *cmd)
{
    gw->be.ops->neutral_command(gw->be.impl, in->iid, in->model, cmd);
    gw_lease *l = &s->leases[s->n_leases++];
    l->inst = in;
    l->cmd = cmd;
    l->seq = 0;
    gw_sub *sub = gw_session_sub(s, in->iid);
    if (sub)
        sub->seq_sent = 0; /* our seqs start afresh: echo from the first */
}

void gw_session_drop_lease(fs_gateway *gw, gw_session *s, gw_lease *l, int tell_backend)
{
    gw_job *j;
    if (tell_backend && gw_async_blocks(gw, l->inst->iid, NULL) &&
        (j = gw_job_new(GW_JOB_RELEASE, l->inst->iid, s->num)) != NULL) {
        gw_async_submit(gw, NULL, j); /* in order with any later take of it */
    } else if (tell_backend) {
        gw_error e;
        gw->be.ops->release_lease(gw->be.impl, l->inst->iid, s->num, &e);
    }
    gw_inst *in = l->inst;
    free(l->cmd);
    *l = s->leases[--s->n_leases];
    gw_inst_release(gw, in);
}

gw_sub *gw_session_add_sub(fs_gateway *gw, gw_session *s, gw_inst *in, double rate_hz,
                           const gw_mask *mask, gw_error *e)
{
    if (s->n_subs >= gw->cfg.max_subscriptions) {
        gw_fail(e, GW_E_LIMIT, "at most %u subscriptions", gw->cfg.max_subscriptions);
        return NULL;
    }
    if (s->n_subs == s->cap_subs) {
        unsigned cap = s->cap_subs ? 2 * s->cap_subs : 4;
        gw_sub **a = realloc(s->subs, cap * sizeof *a);
        if (!a) {
            gw_fail(e, GW_E_INTERNAL, "out of memory");
            return NULL;
        }
        s->subs = a;
        s->cap_subs = cap;
    }
    gw_sub *sub = calloc(1, sizeof *sub);
    if (!sub) {
        gw_fail(e, GW_E_INTERNAL, "out of memory");
        return NULL;
    }
    sub->inst = in;
    sub->s = s;
    sub->rate = rate_hz;
    sub->period = rate_hz > 0 ? 1.0 / rate_hz : 0;
    sub->mask = *mask;
    if (gw_inst_add_sub(gw, in, sub, e) != 0) {
        free(sub);
        return NULL;
    }
    s->subs[s->n_subs++] = sub;
    return sub;
}

gw_sub *gw_session_sub(gw_session *s, gw_iid id)
{
    for (unsigned i = 0; i < s->n_subs; i++)
        if (s->subs[i]->inst->iid == id)
            return s->subs[i];
    return NULL;
}

void gw_session_drop_sub(fs_gateway *gw, gw_session *s, gw_sub *sub)
{
    for (unsigned i = 0; i < s->n_subs; i++) {
        if (s->subs[i] != sub)
            continue;
        s->subs[i] = s->subs[--s->n_subs];
        break;
    }
    if (sub->pending && s->conn && s->conn->n_state_pending)
        s->conn->n_state_pending--;
    gw_msg_unref(sub->pending);
    gw_inst_remove_sub(gw, sub->inst, sub);
    free(sub);
}

void gw_session_free(fs_gateway *gw, gw_session *s, int reason)
{
    while (s->n_subs)
        gw_session_drop_sub(gw, s, s->subs[s->n_subs - 1]);
    free(s->subs);
    /* Gone for good first (an engine then applies the lock-step fallback of
     * what it controlled), then release what a backend without that keeps. */
    if (gw->be.ops->client_gone)
        gw->be.ops->client_gone(gw->be.impl, s->num, reason);
    while (s->n_leases)
        gw_session_drop_lease(gw, s, &s->leases[s->n_leases - 1], 1);
    /* Instances created for this session whose answer never reached it. */
    size_t i;
    json_t *a;
    json_array_foreach(s->parked, i, a)
    {
        const char *op = json_string_value(json_object_get(a, "op"));
        const char *type = json_string_value(json_object_get(a, "type"));
        const char *id = json_string_value(json_object_get(a, "instance"));
        if (op && type && id && strcmp(op, "create") == 0 && strcmp(type, "reply") == 0)
            gw_destroy_orphan(gw, strtoull(id, NULL, 10)); /* we printed it from a gw_iid */
    }
    json_decref(s->parked);
    if (s->conn)
        s->conn->s = NULL;
    for (gw_session **p = &gw->sessions; *p; p = &(*p)->next) {
        if (*p == s) {
            *p = s->next;
            break;
        }
    }
    gw->n_sessions--;
    free(s);
}

void gw_session_sweep(fs_gateway *gw)
{
    double now = gw_now();
    gw_session *s = gw->sessions;
    while (s) {
        gw_session *next = s->next;
        if (!s->conn && now - s->detached_at >= gw->cfg.session_grace_s) {
            gw->m.sessions_expired++;
            gw_session_free(gw, s, FS_HOLD_SESSION_EXPIRED);
        }
        s = next;
    }
}

int gw_session_token_is(const gw_session *s, const char *token)
{
    size_t n = strlen(s->token);
    if (strlen(token) != n)
        return 0;
    unsigned char d = 0;
    for (size_t i = 0; i < n; i++)
        d |= (unsigned char)(s->token[i] ^ token[i]);
    return d == 0;
}

int gw_session_room_for_token(fs_gateway *gw, const char *token)
{
    if (gw->cfg.local_mode)
        return 1; /* one "token" for everyone on this machine: the global bound holds */
    unsigned n = 0;
    gw_session *oldest = NULL;
    for (gw_session *s = gw->sessions; s; s = s->next) {
        if (!gw_session_token_is(s, token))
            continue;
        n++;
        if (!s->conn && (!oldest || s->detached_at < oldest->detached_at))
            oldest = s;
    }
    if (n < gw->cfg.max_sessions_per_token)
        return 1;
    if (!oldest)
        return 0; /* every one of them is in use */
    /* A connect/hello/close loop must not fill the table for the grace
     * period: its oldest detached session gives way (its machines hold
     * still, as when the grace period ends). */
    gw->m.sessions_expired++;
    gw_session_free(gw, oldest, FS_HOLD_SESSION_EXPIRED);
    return 1;
}
