/* gw_dispatch.c — one parsed request -> checks (auth, role, lease) -> the
 * backend -> one reply or one error. Nothing reaches the backend before the
 * message has been fully validated (gw_proto.c, gw_fields.c). */
#include "gw_internal.h"
#include "catalog.h"
#include "gw_directory.h"

#include <stdlib.h>
#include <string.h>

int gw_conn_rate_ok(gw_conn *c)
{
    fs_gateway *gw = c->gw;
    double now = gw_now();
    c->tokens += (now - c->last_refill) * gw->cfg.rate_per_s;
    if (c->tokens > gw->cfg.burst)
        c->tokens = gw->cfg.burst;
    c->last_refill = now;
    if (c->tokens < 1)
        return 0;
    c->tokens -= 1;
    c->strikes = 0;
    return 1;
}

static const gw_token *token_lookup(const gw_config *cfg, const char *t)
{
    if (!t)
        return NULL;
    for (unsigned i = 0; i < cfg->n_tokens; i++) {
        /* Compare every byte of equal-length tokens, so timing tells little. */
        const char *k = cfg->tokens[i].token;
        size_t n = strlen(k);
        if (strlen(t) != n)
            continue;
        unsigned char d = 0;
        for (size_t j = 0; j < n; j++)
            d |= (unsigned char)(k[j] ^ t[j]);
        if (d == 0) {
            return &cfg->tokens[i];
        }
    }
    return NULL;
}

static json_t *session_summary(gw_session *s)
{
    json_t *subs = json_array(), *leases = json_array();
    for (unsigned i = 0; i < s->n_subs; i++)
        json_array_append_new(subs, json_string(s->subs[i]->inst->id));
    for (unsigned i = 0; i < s->n_leases; i++)
        json_array_append_new(leases, json_string(s->leases[i].inst->id));
    return json_pack("{s:o, s:o}", "subscriptions", subs, "leases", leases);
}

static int op_hello(gw_conn *c, const gw_request *r, gw_error *e)
{
    fs_gateway *gw = c->gw;
    if (c->s)
        return gw_fail(e, GW_E_BAD_REQUEST, "already authenticated");
    gw_role role = GW_ROLE_ADMIN;
    const char *name = "local";
    const char *token = ""; /* local mode: one "token" for everyone */
    if (!gw->cfg.local_mode) {
        const gw_token *t = token_lookup(&gw->cfg, r->token);
        if (!t) {
            /* Guessing costs a connection every few tries (and the error
             * still goes out first, so the client learns why). */
            if (++c->bad_tokens >= gw->cfg.max_bad_tokens)
                gw_conn_close_after_replies(c, LWS_CLOSE_STATUS_POLICY_VIOLATION,
                                            "too many unknown tokens");
            return gw_fail(e, GW_E_UNAUTHENTICATED, "unknown token");
        }
        role = t->role;
        name = t->name;
        token = t->token;
    }
    if (gw->n_authed >= gw->cfg.max_clients) {
        gw_conn_close_after_replies(c, 1013 /* try again later */, "too many clients");
        return gw_fail(e, GW_E_LIMIT, "too many clients (%u)", gw->cfg.max_clients);
    }
    gw_session *s = NULL;
    int resumed = 0;
    if (r->session) {
        s = gw_session_find(gw, r->session);
        if (s && (!gw_session_token_is(s, token) || s->role != role))
            s = NULL; /* a session resumes only with the token that opened it */
        if (s && s->conn) {
            /* The old connection is probably dead but not yet noticed. */
            gw_conn *old = s->conn;
            gw_session_detach(s, FS_HOLD_SESSION_RESUMED);
            old->s = NULL;
            gw_conn_close(old, 4001, "session resumed elsewhere");
        }
        resumed = s != NULL;
    }
    if (!s) {
        if (!gw_session_room_for_token(gw, token))
            return gw_fail(e, GW_E_LIMIT, "token \"%s\" has %u sessions open", name,
                           gw->cfg.max_sessions_per_token);
        if (gw->n_sessions >= gw->cfg.max_clients * 2u)
            return gw_fail(e, GW_E_LIMIT, "too many sessions");
        s = gw_session_new(gw, role, name, token);
        if (!s)
            return gw_fail(e, GW_E_INTERNAL, "out of memory");
    }
    c->authed = 1;
    gw->n_authed++;
    gw_session_attach(s, c);
    if (resumed) {
        gw->m.sessions_resumed++;
        for (unsigned i = 0; i < s->n_subs; i++)
            s->subs[i]->next_due = 0;
    }
    json_t *b = session_summary(s);
    json_object_set_new(b, "session", json_string(s->sid));
    json_object_set_new(b, "role", json_string(gw_role_name(role)));
    json_object_set_new(b, "name", json_string(name));
    gw_exercise_hello(s, r, b);
    json_object_set_new(b, "resumed", json_boolean(resumed));
    json_object_set_new(b, "protocol", json_string(GW_SUBPROTOCOL));
    json_object_set_new(b, "local_mode", json_boolean(gw->cfg.local_mode));
    json_object_set_new(b, "grace_s", json_real(gw->cfg.session_grace_s));
    json_object_set_new(b, "limits",
                        json_pack("{s:I, s:f, s:f, s:I, s:f}", "max_message_bytes",
                                  (json_int_t)gw->cfg.max_message_bytes, "rate_per_s",
                                  gw->cfg.rate_per_s, "burst", gw->cfg.burst, "max_subscriptions",
                                  (json_int_t)gw->cfg.max_subscriptions, "max_rate_hz",
                                  gw->cfg.max_rate_hz));
    gw_conn_reply(c, r, b);
    if (resumed)
        gw_session_deliver_parked(s);
    return 0;
}

/* A request whose backend call may wait on the network: hand it (and the
 * ownership of r's JSON) to the request thread, which answers it later
 * (gw_async.c). Returns 1 when handed over, 0 to do it here, -1 on error. */
static int go_async(gw_conn *c, gw_request *r, gw_job_kind kind, gw_time_op t, double arg,
                    gw_error *e)
{
    fs_gateway *gw = c->gw;
    gw_iid id = kind == GW_JOB_CREATE ? 0 : r->iid;
    if (!gw_async_blocks(gw, id, kind == GW_JOB_CREATE ? &r->copts : NULL))
        return 0;
    gw_job *j = gw_job_new(kind, id, c->s->num);
    if (!j)
        return gw_fail(e, GW_E_INTERNAL, "out of memory");
    j->req = *r;
    r->root = NULL; /* the job frees it */
    j->time_op = t;
    j->arg = arg;
    gw_async_submit(gw, c, j);
    return 1;
}

json_t *gw_created_reply(gw_iid id, const char *model)
{
    char ids[24];
    snprintf(ids, sizeof ids, "%llu", (unsigned long long)id);
    return json_pack("{s:s, s:s}", "instance", ids, "model", model);
}

static int op_create(gw_conn *c, gw_request *r, gw_error *e)
{
    fs_gateway *gw = c->gw;
    const fs_model *m = fs_catalog_find(r->model);
    if (!m || !gw->be.ops->can_create(gw->be.impl, m))
        return gw_fail(e, GW_E_NOT_FOUND, "no model \"%.40s\"", r->model);
    int a = go_async(c, r, GW_JOB_CREATE, GW_TIME_PAUSE, 0, e);
    if (a != 0)
        return a < 0 ? -1 : 0;
    gw_iid id;
    if (gw->be.ops->create(gw->be.impl, m, r->params, &r->copts, &id, e) != 0)
        return -1;
    gw_conn_reply(c, r, gw_created_reply(id, r->model));
    return 0;
}

static int op_time(gw_conn *c, gw_request *r, gw_error *e)
{
    fs_gateway *gw = c->gw;
    gw_time_op t;
    double arg = 0;
    switch (r->op) {
    case GW_OP_PAUSE:
        t = GW_TIME_PAUSE;
        break;
    case GW_OP_RESUME:
        t = GW_TIME_RESUME;
        break;
    case GW_OP_STEP:
        t = GW_TIME_STEP;
        arg = r->n;
        /* The lock-step controller (lease holder) may step; others need admin. */
        if (c->s->role < GW_ROLE_ADMIN && !gw_session_lease(c->s, r->iid))
            return gw_fail(e, GW_E_FORBIDDEN, "step needs the admin role or the lease");
        break;
    case GW_OP_RESET:
        t = GW_TIME_RESET;
        break;
    case GW_OP_SET_RATE:
        t = GW_TIME_RATE;
        arg = r->rtf;
        break;
    default:
        t = GW_TIME_LOCK_STEP;
        arg = r->on ? (r->timeout > 0 ? r->timeout : -1) : 0;
        break;
    }
    int a = go_async(c, r, GW_JOB_TIME, t, arg, e);
    if (a != 0)
        return a < 0 ? -1 : 0;
    if (gw->be.ops->time_control(gw->be.impl, r->iid, t, arg, e) != 0)
        return -1;
    gw_conn_reply(c, r, json_pack("{s:s}", "instance", r->instance));
    return 0;
}

static int op_take(gw_conn *c, gw_request *r, gw_error *e)
{
    fs_gateway *gw = c->gw;
    gw_session *s = c->s;
    gw_lease *l = gw_session_lease(s, r->iid);
    if (!l) {
        if (s->n_leases == GW_MAX_LEASES)
            return gw_fail(e, GW_E_LIMIT, "a session holds at most %d leases", GW_MAX_LEASES);
        if (r->force && s->role < GW_ROLE_ADMIN)
            return gw_fail(e, GW_E_FORBIDDEN, "force needs the admin role");
        if (gw_async_blocks(gw, r->iid, NULL)) {
            /* The lease is recorded when the backend has granted it. */
            if (!gw->be.ops->model_of(gw->be.impl, r->iid))
                return gw_fail(e, GW_E_NOT_FOUND, "no instance \"%s\"", r->instance);
            int a = go_async(c, r, GW_JOB_TAKE, GW_TIME_PAUSE, 0, e);
            return a < 0 ? -1 : 0;
        }
        gw_inst *in = gw_inst_get(gw, r->iid, e);
        if (!in)
            return -1;
        unsigned char *cmd = calloc(1, in->model->command_size + 1);
        if (!cmd)
            return gw_fail(e, GW_E_INTERNAL, "out of memory");
        if (gw->be.ops->take_lease(gw->be.impl, r->iid, s->num, r->force, e) != 0) {
            free(cmd);
            gw_inst_release(gw, in);
            return -1;
        }
        gw_session_add_lease(gw, s, in, cmd);
    }
    gw_conn_reply(c, r, json_pack("{s:s, s:b}", "instance", r->instance, "lease", 1));
    return 0;
}

static int op_release(gw_conn *c, const gw_request *r, gw_error *e)
{
    gw_lease *l = gw_session_lease(c->s, r->iid);
    if (!l)
        return gw_fail(e, GW_E_NO_LEASE, "you do not hold the lease of \"%s\"", r->instance);
    gw_session_drop_lease(c->gw, c->s, l, 1);
    gw_conn_reply(c, r, json_pack("{s:s, s:b}", "instance", r->instance, "lease", 0));
    return 0;
}

static int op_command(gw_conn *c, const gw_request *r, gw_error *e)
{
    fs_gateway *gw = c->gw;
    int64_t t_dispatch = gw->trace ? gw_trace_now_ns() : 0;
    gw_lease *l = gw_session_lease(c->s, r->iid);
    if (!l)
        return gw_fail(e, GW_E_NO_LEASE, "take_control of \"%s\" before commanding it",
                       r->instance);
    if (r->seq <= l->seq)
        return gw_fail(e, GW_E_BAD_REQUEST, "\"seq\" must increase (last was %llu)",
                       (unsigned long long)l->seq);
    const fs_model *m = l->inst->model;
    if (gw_decode_command(m->command_fields, m->n_command_fields, m->command_size, r->fields,
                          r->events, l->cmd, e) != 0)
        return -1;
    int64_t t_post = gw->trace ? gw_trace_now_ns() : 0;
    if (gw->be.ops->command(gw->be.impl, r->iid, m, c->s->num, r->seq, l->cmd, e) != 0)
        return -1;
    l->seq = r->seq;
    l->inst->lat_seq = r->seq;
    l->inst->lat_t0 = gw_now();
    if (gw->trace) /* follow this command (the newest) to its operator's socket */
        l->inst->trace = (gw_trace_cmd){.seq = r->seq,
                                        .t = {[GW_HOP_RECEIVE] = c->rx_ns,
                                              [GW_HOP_DISPATCH] = t_dispatch,
                                              [GW_HOP_MAILBOX] = t_post}};
    gw->m.commands++;
    /* Joystick traffic is silent on success unless the client asks (an id). */
    if (r->id)
        gw_conn_reply(c, r,
                      json_pack("{s:s, s:I}", "instance", r->instance, "seq", (json_int_t)r->seq));
    return 0;
}

static int op_subscribe(gw_conn *c, const gw_request *r, gw_error *e)
{
    fs_gateway *gw = c->gw;
    gw_session *s = c->s;
    if (r->rate_hz > gw->cfg.max_rate_hz)
        return gw_fail(e, GW_E_LIMIT, "rate above %g Hz", gw->cfg.max_rate_hz);
    /* Every publication, with the instance asked for max_rate_hz: a load
     * lever on a shared simulation, so not for a mere observer. */
    if (r->rate_hz == 0 && s->role < GW_ROLE_OPERATOR)
        return gw_fail(e, GW_E_FORBIDDEN, "rate 0 (every publication) needs the operator role");
    gw_sub *sub = gw_session_sub(s, r->iid);
    gw_inst *in = sub ? sub->inst : gw_inst_get(gw, r->iid, e);
    if (!in)
        return -1;
    gw_mask mask;
    if (gw_mask_select(in->model->obs_fields, in->model->n_obs_fields, r->fields, &mask, e)) {
        if (!sub)
            gw_inst_release(gw, in);
        return -1;
    }
    if (!sub) {
        if (!gw_session_add_sub(gw, s, in, r->rate_hz, &mask, e)) {
            gw_inst_release(gw, in);
            return -1;
        }
    } else {
        sub->rate = r->rate_hz;
        sub->period = r->rate_hz > 0 ? 1.0 / r->rate_hz : 0;
        sub->mask = mask;
        sub->next_due = 0;
        gw_inst_rates_changed(gw, in);
    }
    json_t *names = json_array();
    for (unsigned i = 0; i < in->model->n_obs_fields && i < GW_MAX_FIELDS; i++)
        if (gw_mask_has(&mask, i))
            json_array_append_new(names, json_string(in->model->obs_fields[i].name));
    gw_conn_reply(c, r,
                  json_pack("{s:s, s:s, s:f, s:f, s:o}", "instance", in->id, "model",
                            in->model->name, "rate_hz", r->rate_hz,
                            /* the fieldsim.v1 spelling, until the next version */
                            "rate", r->rate_hz, "fields", names));
    return 0;
}

static int op_unsubscribe(gw_conn *c, const gw_request *r, gw_error *e)
{
    gw_sub *sub = gw_session_sub(c->s, r->iid);
    if (!sub)
        return gw_fail(e, GW_E_NOT_FOUND, "not subscribed to \"%s\"", r->instance);
    gw_session_drop_sub(c->gw, c->s, sub);
    gw_conn_reply(c, r, json_pack("{s:s}", "instance", r->instance));
    return 0;
}

/* list_models: every machine of the catalog with its field tables. */
static json_t *describe_models(void)
{
    json_t *a = json_array();
    for (unsigned i = 0; i < fs_catalog_count(); i++) {
        const fs_model *m = fs_catalog_at(i);
        json_array_append_new(
            a, json_pack("{s:s, s:o, s:o, s:o}", "name", m->name, "command_fields",
                         gw_describe_fields(m->command_fields, m->n_command_fields), "state_fields",
                         gw_describe_fields(m->obs_fields, m->n_obs_fields), "faults",
                         gw_describe_faults(m)));
    }
    return a;
}

static int run(gw_conn *c, gw_request *r, gw_error *e)
{
    fs_gateway *gw = c->gw;
    if (r->op != GW_OP_HELLO && !c->s)
        return gw_fail(e, GW_E_UNAUTHENTICATED, "send hello first");
    if (c->s && c->s->role < gw_op_role(r->op))
        return gw_fail(e, GW_E_FORBIDDEN, "%s needs the %s role (you are %s)", gw_op_name(r->op),
                       gw_role_name(gw_op_role(r->op)), gw_role_name(c->s->role));
    if (c->s && gw_frozen_refuses(c, r, e))
        return -1;
    switch (r->op) {
    case GW_OP_HELLO:
        return op_hello(c, r, e);
    case GW_OP_PING:
        gw_conn_reply(c, r, json_pack("{s:f, s:f}", "t", r->t, "server_time", gw_now()));
        return 0;
    case GW_OP_LIST_SERVERS:
        gw_conn_reply(c, r, json_pack("{s:o}", "servers", gw_directory_servers(&gw->be)));
        return 0;
    case GW_OP_LIST_INSTANCES:
        gw_conn_reply(c, r, json_pack("{s:o}", "instances", gw_directory_instances(&gw->be)));
        return 0;
    case GW_OP_LIST_MODELS:
        gw_conn_reply(c, r, json_pack("{s:o}", "models", describe_models()));
        return 0;
    case GW_OP_WATCH:
        c->s->watching = r->on;
        gw_conn_reply(c, r, json_pack("{s:b}", "on", r->on));
        if (r->on)
            atomic_store(&gw->dir_dirty, 1), gw_wake(gw);
        return 0;
    case GW_OP_CREATE:
        return op_create(c, r, e);
    case GW_OP_DESTROY: {
        int a = go_async(c, r, GW_JOB_DESTROY, GW_TIME_PAUSE, 0, e);
        if (a != 0)
            return a < 0 ? -1 : 0;
        if (gw->be.ops->destroy(gw->be.impl, r->iid, e) != 0)
            return -1;
        gw_conn_reply(c, r, json_pack("{s:s}", "instance", r->instance));
        return 0;
    }
    case GW_OP_PAUSE:
    case GW_OP_RESUME:
    case GW_OP_STEP:
    case GW_OP_RESET:
    case GW_OP_SET_RATE:
    case GW_OP_LOCK_STEP:
        return op_time(c, r, e);
    case GW_OP_TAKE_CONTROL:
        return op_take(c, r, e);
    case GW_OP_RELEASE_CONTROL:
        return op_release(c, r, e);
    case GW_OP_COMMAND:
        return op_command(c, r, e);
    case GW_OP_SUBSCRIBE:
        return op_subscribe(c, r, e);
    case GW_OP_UNSUBSCRIBE:
        return op_unsubscribe(c, r, e);
    case GW_OP_RECORD:
        return gw_op_record(c, r, e);
    case GW_OP_REPLAY:
    case GW_OP_REPLAY_SEEK:
        return gw_op_replay(c, r, e);
    case GW_OP_EXERCISE_START:
    case GW_OP_EXERCISE_STOP:
    case GW_OP_EXERCISE_LIST:
        return gw_op_exercise(c, r, e);
    case GW_OP_FAULT:
    case GW_OP_FREEZE:
    case GW_OP_UNFREEZE:
    case GW_OP_REPORT:
        return gw_op_instructor(c, r, e);
    default:
        return gw_fail(e, GW_E_UNKNOWN_OP, "unknown op");
    }
}

/* The op a message names, also when it failed to parse (for the error). */
static gw_op named_op(const gw_request *r)
{
    const json_t *op = r->root ? json_object_get(r->root, "op") : NULL;
    return gw_op_parse(json_string_value(op));
}

void gw_dispatch(gw_conn *c, const char *text, size_t len)
{
    fs_gateway *gw = c->gw;
    gw->m.msgs_in++;
    gw->m.bytes_in += len;
    gw_error e = {0};
    if (!gw_conn_rate_ok(c)) {
        gw->m.rate_limited++;
        /* A client that keeps flooding after being told is cut off. */
        if (++c->strikes > (unsigned)gw->cfg.burst) {
            gw_conn_close(c, LWS_CLOSE_STATUS_POLICY_VIOLATION, "rate limit");
            return;
        }
        /* Still parsed, for the id: a request with an id gets its answer.
         * Bounded work: the flood is cut off after `burst` of these. */
        gw_request r;
        gw_error pe;
        gw_request_parse(text, len, &r, &pe);
        gw_fail(&e, GW_E_RATE_LIMITED, "more than %g messages/s", gw->cfg.rate_per_s);
        gw_conn_error(c, &r, named_op(&r), &e);
        gw_request_free(&r);
        return;
    }
    gw_request r;
    if (gw_request_parse(text, len, &r, &e) != 0) {
        gw_conn_error(c, &r, named_op(&r), &e);
    } else if (run(c, &r, &e) != 0) {
        gw_conn_error(c, &r, r.op, &e);
    }
    gw_request_free(&r);
}
