/* gw_conn.c — what goes out to one client, in which order, and when it is
 * closed. Order at each writeable: replies/errors/events (FIFO, never
 * dropped), then the directory snapshot, then states round-robin over the
 * subscriptions. One lws_write per writeable callback, as lws requires. */
#include "gw_internal.h"

#include <string.h>

static void want_write(gw_conn *c)
{
    if (c->wsi)
        lws_callback_on_writable(c->wsi);
}

/* A socket whose peer reads nothing never becomes writeable, so the close
 * frame may never go out: lws closes it by itself this long after. */
#define GW_CLOSE_GRACE_S 2

void gw_conn_close(gw_conn *c, int code, const char *reason)
{
    if (c->close_code)
        return;
    c->close_code = code;
    snprintf(c->close_reason, sizeof c->close_reason, "%s", reason);
    if (code == LWS_CLOSE_STATUS_MESSAGE_TOO_LARGE)
        c->gw->m.closed_too_large++;
    else if (code == LWS_CLOSE_STATUS_POLICY_VIOLATION)
        c->gw->m.closed_policy++;
    /* Nothing more will be sent: give its bytes back to the shared budget now. */
    gw_sendq_clear(&c->q);
    if (c->wsi)
        lws_set_timeout(c->wsi, PENDING_TIMEOUT_USER_OK, GW_CLOSE_GRACE_S);
    want_write(c);
}

void gw_conn_close_after_replies(gw_conn *c, int code, const char *reason)
{
    if (c->close_code || c->linger_code)
        return;
    c->linger_code = code;
    snprintf(c->close_reason, sizeof c->close_reason, "%s", reason);
    if (c->wsi)
        lws_set_timeout(c->wsi, PENDING_TIMEOUT_USER_OK, GW_CLOSE_GRACE_S);
    want_write(c);
}

/* The client with the most bytes queued: when the shared budget runs out, it
 * is the one that reads least, so it goes rather than the one asking now. */
static gw_conn *largest_queue(fs_gateway *gw)
{
    gw_conn *big = NULL;
    for (gw_conn *x = gw->conns; x; x = x->next)
        if (!x->close_code && (!big || x->q.bytes > big->q.bytes))
            big = x;
    return big;
}

void gw_conn_send(gw_conn *c, json_t *j)
{
    if (!j)
        return;
    if (c->close_code) { /* closing: nothing more goes out */
        json_decref(j);
        return;
    }
    gw_msg *m = gw_msg_from_json(j);
    json_decref(j);
    if (!m) {
        gw_conn_close(c, LWS_CLOSE_STATUS_UNEXPECTED_CONDITION, "out of memory");
        return;
    }
    gw_sendq_rc rc;
    while ((rc = gw_sendq_push(&c->q, m)) == GW_SENDQ_BUDGET) {
        gw_conn *hog = largest_queue(c->gw);
        if (!hog || hog == c || hog->q.bytes <= c->q.bytes)
            break;
        c->gw->m.closed_overflow++;
        gw_conn_close(hog, LWS_CLOSE_STATUS_POLICY_VIOLATION, "server send budget exhausted");
    }
    if (rc != GW_SENDQ_OK) {
        /* Replies are never dropped: a client that does not read them is
         * closed instead, which bounds what it costs. */
        c->gw->m.closed_overflow++;
        gw_conn_close(c, LWS_CLOSE_STATUS_POLICY_VIOLATION,
                      rc == GW_SENDQ_BUDGET ? "server send budget exhausted"
                                            : "send queue overflow");
    }
    gw_msg_unref(m);
    want_write(c);
}

static void put_id(json_t *o, const gw_request *r)
{
    if (r && r->id)
        json_object_set(o, "id", (json_t *)r->id);
}

json_t *gw_answer_reply(const gw_request *r, json_t *body)
{
    json_t *o = body ? body : json_object();
    json_object_set_new(o, "type", json_string("reply"));
    json_object_set_new(o, "op", json_string(gw_op_name(r->op)));
    put_id(o, r);
    return o;
}

json_t *gw_answer_error(const gw_request *r, gw_op op, const gw_error *e)
{
    json_t *o = json_pack("{s:s, s:s, s:s}", "type", "error", "code", gw_code_name(e->code),
                          "message", e->message);
    if (!o) /* a message that does not encode must not cost the answer */
        o = json_pack("{s:s, s:s, s:s}", "type", "error", "code", gw_code_name(e->code), "message",
                      "(the reason could not be encoded)");
    if (!o)
        return NULL;
    if (op < GW_OP_COUNT)
        json_object_set_new(o, "op", json_string(gw_op_name(op)));
    put_id(o, r);
    return o;
}

void gw_conn_reply(gw_conn *c, const gw_request *r, json_t *body)
{
    gw_conn_send(c, gw_answer_reply(r, body));
}

void gw_conn_error(gw_conn *c, const gw_request *r, gw_op op, const gw_error *e)
{
    json_t *o = gw_answer_error(r, op, e);
    if (!o) {
        gw_conn_close(c, LWS_CLOSE_STATUS_UNEXPECTED_CONDITION, "out of memory");
        return;
    }
    c->gw->m.errors_out++;
    gw_conn_send(c, o);
}

static int write_msg(gw_conn *c, gw_msg *m)
{
    int n =
        lws_write(c->wsi, gw_msg_payload(m), m->len, m->binary ? LWS_WRITE_BINARY : LWS_WRITE_TEXT);
    if (n < (int)m->len)
        return -1;
    c->gw->m.msgs_out++;
    c->gw->m.bytes_out += m->len;
    return 0;
}

static gw_sub *next_pending_state(gw_conn *c)
{
    gw_session *s = c->s;
    if (!s || c->n_state_pending == 0)
        return NULL;
    for (unsigned k = 0; k < s->n_subs; k++) {
        unsigned i = (c->rr + k) % s->n_subs;
        if (s->subs[i]->pending) {
            c->rr = i + 1;
            return s->subs[i];
        }
    }
    c->n_state_pending = 0; /* defensive: the count drifted */
    return NULL;
}

int gw_conn_writeable(gw_conn *c)
{
    if (c->linger_code && !c->close_code && c->q.count == 0) {
        c->close_code = c->linger_code;
        if (c->close_code == LWS_CLOSE_STATUS_POLICY_VIOLATION)
            c->gw->m.closed_policy++;
    }
    if (c->close_code) {
        lws_close_reason(c->wsi, (enum lws_close_status)c->close_code,
                         (unsigned char *)c->close_reason, strlen(c->close_reason));
        return -1;
    }
    gw_msg *m = gw_sendq_pop(&c->q);
    int rc = 0;
    if (m) {
        rc = write_msg(c, m);
        gw_msg_unref(m);
    } else if (c->dir_pending) {
        rc = write_msg(c, c->dir_pending);
        gw_msg_unref(c->dir_pending);
        c->dir_pending = NULL;
    } else {
        gw_sub *sub = next_pending_state(c);
        if (sub) {
            /* Stamped before the write: on loopback the peer can read the
             * frame before lws_write() has returned to us. */
            int64_t t_write = c->gw->trace && sub->trace.seq ? gw_trace_now_ns() : 0;
            rc = write_msg(c, sub->pending);
            if (t_write && rc == 0) {
                sub->trace.t[GW_HOP_WRITE] = t_write;
                gw_trace_write(c->gw->trace, sub->inst->id, &sub->trace);
                sub->trace.seq = 0;
            }
            gw_msg_unref(sub->pending);
            sub->pending = NULL;
            sub->sent++;
            c->n_state_pending--;
            c->gw->m.states_out++;
        }
    }
    if (rc)
        return -1;
    if (c->q.count || c->dir_pending || c->n_state_pending || c->linger_code)
        want_write(c);
    return 0;
}
