/* gw_lifecycle.c — a connection's start and end (the WebSocket callback in
 * gw_server.c calls these; the dispatcher fuzzer calls them without lws),
 * the hello deadline, the clock, and waking the service thread. */
#include "gw_internal.h"
#include "gw_foxglove.h"

#include <stdlib.h>
#include <time.h>

double gw_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

void gw_wake(fs_gateway *gw)
{
    pthread_rwlock_rdlock(&gw->wake_mu);
    if (gw->wake_ctx)
        lws_cancel_service(gw->wake_ctx);
    pthread_rwlock_unlock(&gw->wake_mu);
}

static void conn_unlink(fs_gateway *gw, gw_conn *c)
{
    for (gw_conn **p = &gw->conns; *p; p = &(*p)->next) {
        if (*p == c) {
            *p = c->next;
            break;
        }
    }
    gw->n_conns--;
    if (c->authed)
        gw->n_authed--;
}

/* Too many connections that have not said hello: the oldest goes, so idle
 * sockets cannot keep a real client (who says hello at once) out. */
static void evict_oldest_unauthenticated(fs_gateway *gw)
{
    unsigned pending = 0;
    gw_conn *oldest = NULL;
    for (gw_conn *x = gw->conns; x; x = x->next) {
        if (x->authed || x->close_code)
            continue;
        pending++;
        if (!oldest || x->opened_at <= oldest->opened_at)
            oldest = x;
    }
    if (pending > gw->cfg.max_unauthenticated && oldest)
        gw_conn_close(oldest, 1013 /* try again later */, "too many connections without hello");
}

/* Connections that have not said hello within the deadline are closed. */
void gw_close_silent(fs_gateway *gw, double now)
{
    for (gw_conn *x = gw->conns; x; x = x->next)
        if (!x->authed && !x->close_code && now - x->opened_at > gw->cfg.hello_timeout_s)
            gw_conn_close(x, LWS_CLOSE_STATUS_POLICY_VIOLATION, "no hello in time");
}

/* Which route took the connection away: a close frame (either side's),
 * the hang-up of a peer that did not answer the pings, or the TCP
 * connection ending without a close frame. lws pings ping_s after the
 * upgrade or the last pong (data frames do not count) and hangs up at
 * hangup_s after it: only a close that late is the hang-up. A close
 * between the two, while a ping is merely unanswered yet, is the
 * connection ending (a reset, a cable), not a ping timeout: a busy but
 * live peer's pong is often in flight for a while. The slack covers our
 * stamp being taken just after lws's own. */
#define GW_HANGUP_SLACK_S 0.5
static int close_route(const fs_gateway *gw, const gw_conn *c)
{
    if (c->peer_closed || c->close_code)
        return FS_HOLD_CONNECTION_CLOSED;
    if (gw_now() - c->last_pong >= (double)gw->cfg.hangup_s - GW_HANGUP_SLACK_S)
        return FS_HOLD_PING_TIMEOUT;
    return FS_HOLD_CONNECTION_LOST;
}

void gw_conn_closed(fs_gateway *gw, gw_conn *c)
{
    if (c->s) {
        gw_session *s = c->s;
        int route = close_route(gw, c);
        gw_session_detach(s, route);
        c->s = NULL;
        /* A Foxglove session has no resume: it goes with its connection. */
        if (gw->cfg.session_grace_s <= 0 || c->fox)
            gw_session_free(gw, s, route);
    }
    gw_fox_free(c);
    gw_sendq_clear(&c->q);
    gw_msg_unref(c->dir_pending);
    free(c->rx);
    conn_unlink(gw, c);
    free(c);
}

gw_conn *gw_conn_open(fs_gateway *gw, struct lws *wsi)
{
    gw_conn *c = calloc(1, sizeof *c);
    if (!c)
        return NULL;
    c->wsi = wsi;
    c->gw = gw;
    c->serial = ++gw->next_conn_serial;
    c->opened_at = c->last_pong = gw_now();
    gw_sendq_init(&c->q, gw->cfg.send_queue_bytes, &gw->queued);
    c->tokens = gw->cfg.burst;
    c->last_refill = c->opened_at;
    c->next = gw->conns;
    gw->conns = c;
    gw->n_conns++;
    evict_oldest_unauthenticated(gw);
    return c;
}
