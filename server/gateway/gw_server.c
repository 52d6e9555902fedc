/* gw_server.c — the libwebsockets context, its service thread, and the
 * WebSocket callback (connection lifecycle, receive, writeable, wake-ups).
 * The public functions of gateway.h live here. */
#include "gw_internal.h"
#include "gw_foxglove.h"
#include "fs_thread.h"

#include <errno.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>

/* The longest Origin (or Host) compared; a longer one is refused. */
#define GW_ORIGIN_MAX 1024

/* "scheme://host[:port]" of the page that opened this WebSocket, against the
 * allow list. An Origin that is present but cannot be read whole (too long,
 * out of memory) is refused: only a request without one (not a browser,
 * so no cross-site risk) goes through unchecked. */
static int origin_allowed(fs_gateway *gw, struct lws *wsi)
{
    int n = lws_hdr_total_length(wsi, WSI_TOKEN_ORIGIN);
    if (n <= 0)
        return 1;
    if (gw->cfg.any_origin)
        return 1;
    if (n > GW_ORIGIN_MAX) {
        lwsl_user("gateway: refused WebSocket with a %d-byte Origin\n", n);
        return 0;
    }
    char origin[GW_ORIGIN_MAX + 1];
    if (lws_hdr_copy(wsi, origin, (int)sizeof origin, WSI_TOKEN_ORIGIN) != n) {
        lwsl_user("gateway: refused WebSocket with an unreadable Origin\n");
        return 0;
    }
    for (unsigned i = 0; i < gw->cfg.n_origins; i++)
        if (strcmp(origin, gw->cfg.origins[i]) == 0)
            return 1;
    if (gw->cfg.n_origins == 0) {
        for (unsigned i = 0; i < 4; i++)
            if (strcmp(origin, gw->origin_defaults[i]) == 0)
                return 1;
        /* The gateway's own origin is whatever host name the browser used to
         * load the station: Origin == scheme://Host. Not in local mode, where
         * a DNS-rebinding page (its own name, our address) would pass this
         * and be admin; with tokens such a page still has none. */
        char host[GW_ORIGIN_MAX + 1], own[GW_ORIGIN_MAX + 16];
        int hn = lws_hdr_total_length(wsi, WSI_TOKEN_HOST);
        if (!gw->cfg.local_mode && hn > 0 && hn <= GW_ORIGIN_MAX &&
            lws_hdr_copy(wsi, host, (int)sizeof host, WSI_TOKEN_HOST) == hn) {
            snprintf(own, sizeof own, "%s://%s", gw->cfg.tls_cert[0] ? "https" : "http", host);
            if (strcmp(origin, own) == 0)
                return 1;
        }
    }
    /* Logged cut short and with non-printable bytes replaced: it is the
     * peer's text. */
    char shown[81];
    size_t k = 0;
    for (; origin[k] && k < sizeof shown - 1; k++)
        shown[k] = origin[k] >= 0x20 && origin[k] < 0x7f ? origin[k] : '?';
    shown[k] = 0;
    lwsl_user("gateway: refused WebSocket from origin %s%s\n", shown, origin[k] ? "..." : "");
    return 0;
}

/* Whether wsi speaks foxglove.websocket.v1 (lws copies the protocol table
 * into the vhost, so by name, not by address). */
static int is_foxglove(struct lws *wsi)
{
    const struct lws_protocols *p = lws_get_protocol(wsi);
    return p && p->name && strcmp(p->name, GW_FOX_SUBPROTOCOL) == 0;
}

static int on_receive(gw_conn *c, struct lws *wsi, const void *in, size_t len)
{
    fs_gateway *gw = c->gw;
    if (lws_is_first_fragment(wsi)) {
        c->rx_len = 0;
        c->rx_binary = lws_frame_is_binary(wsi);
        if (gw->trace)
            c->rx_ns = gw_trace_now_ns();
    }
    if (c->rx_len + len > gw->cfg.max_message_bytes) {
        gw->m.closed_too_large++;
        static const char why[] = "message too large";
        lws_close_reason(wsi, LWS_CLOSE_STATUS_MESSAGE_TOO_LARGE, (unsigned char *)why,
                         sizeof why - 1);
        return -1;
    }
    if (c->rx_len + len > c->rx_cap) {
        size_t cap = c->rx_cap ? c->rx_cap : 1024;
        while (cap < c->rx_len + len)
            cap *= 2;
        unsigned char *b = realloc(c->rx, cap);
        if (!b)
            return -1;
        c->rx = b;
        c->rx_cap = cap;
    }
    memcpy(c->rx + c->rx_len, in, len);
    c->rx_len += len;
    if (!lws_is_final_fragment(wsi) || lws_remaining_packet_payload(wsi))
        return 0;
    if (is_foxglove(wsi)) { /* also one refused at ESTABLISHED: never to gw_dispatch */
        gw_fox_receive(c, c->rx, c->rx_len, c->rx_binary);
        gw->m.bytes_in += c->rx_len;
    } else if (c->rx_binary) {
        gw_error e;
        gw_fail(&e, GW_E_UNSUPPORTED, "binary frames are not part of %s", GW_SUBPROTOCOL);
        gw->m.msgs_in++;
        gw_conn_error(c, NULL, GW_OP_COUNT, &e);
    } else {
        gw_dispatch(c, (const char *)c->rx, c->rx_len);
    }
    c->rx_len = 0;
    return 0;
}

static void service_wakeup(fs_gateway *gw)
{
    atomic_store(&gw->wake_pending, 0);
    gw_reload_apply(gw);
    gw_async_complete(gw);
    if (atomic_exchange(&gw->dir_dirty, 0))
        gw_directory_refresh(gw);
    gw_fanout(gw);
    gw_exercise_poll(gw);
}

static int gw_ws(struct lws *wsi, enum lws_callback_reasons reason, void *user, void *in,
                 size_t len)
{
    struct lws_context *ctx = lws_get_context(wsi);
    fs_gateway *gw = lws_context_user(ctx);
    gw_conn **pc = user;
    gw_conn *c = pc ? *pc : NULL;
    switch (reason) {
    case LWS_CALLBACK_FILTER_PROTOCOL_CONNECTION:
        if (gw->cfg.metrics_only) /* a sim host's metrics port: no WebSocket */
            return 1;
        if (!origin_allowed(gw, wsi))
            return 1;
        if (is_foxglove(wsi) && !gw_fox_upgrade_allowed(gw, wsi))
            return 1;
        return 0;
    case LWS_CALLBACK_ESTABLISHED: {
        c = gw_conn_open(gw, wsi);
        if (!c)
            return -1;
        *pc = c;
        if (is_foxglove(wsi) && gw_fox_open(c, wsi) != 0)
            gw_conn_close(c, LWS_CLOSE_STATUS_POLICY_VIOLATION, "not authenticated");
        /* Small frames, latency matters: no Nagle (lws sets it too; be sure). */
        int one = 1;
        setsockopt(lws_get_socket_fd(wsi), IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
        setsockopt(lws_get_socket_fd(wsi), SOL_SOCKET, SO_SNDBUF, &gw->cfg.socket_send_buffer,
                   sizeof gw->cfg.socket_send_buffer);
        return 0;
    }
    case LWS_CALLBACK_RECEIVE:
        return c ? on_receive(c, wsi, in, len) : -1;
    case LWS_CALLBACK_RECEIVE_PONG: /* lws restarts its validity timer on a pong only */
        if (c)
            c->last_pong = gw_now();
        return 0;
    case LWS_CALLBACK_WS_PEER_INITIATED_CLOSE:
        if (c)
            c->peer_closed = 1;
        return 0;
    case LWS_CALLBACK_SERVER_WRITEABLE:
        return c ? gw_conn_writeable(c) : -1;
    case LWS_CALLBACK_CLOSED:
        if (c) {
            gw_conn_closed(gw, c);
            *pc = NULL;
        }
        return 0;
    default:
        return 0;
    }
}

/* Wake-ups from other threads arrive on every protocol; handle them once,
 * on the http protocol, which also serves plain HTTP. */
static int gw_http_and_wake(struct lws *wsi, enum lws_callback_reasons reason, void *user, void *in,
                            size_t len)
{
    if (reason == LWS_CALLBACK_EVENT_WAIT_CANCELLED) {
        fs_gateway *gw = lws_context_user(lws_get_context(wsi));
        service_wakeup(gw);
        return 0;
    }
    if (reason == LWS_CALLBACK_FILTER_PROTOCOL_CONNECTION)
        return 1; /* a WebSocket without our subprotocol */
    return gw_http(wsi, reason, user, in, len);
}

static void sweep(lws_sorted_usec_list_t *sul)
{
    fs_gateway *gw = lws_container_of(sul, fs_gateway, sweep_sul);
    gw_session_sweep(gw);
    gw_close_silent(gw, gw_now());
    if (gw->be.ops->tick)
        gw->be.ops->tick(gw->be.impl);
    if (gw->trace && ++gw->trace_sweeps % 4 == 0) /* about once a second */
        fflush(gw->trace);
    lws_sul_schedule(gw->ctx, 0, &gw->sweep_sul, sweep, 250 * LWS_US_PER_MS);
}

static void *service_main(void *arg)
{
    fs_gateway *gw = arg;
    lws_sul_schedule(gw->ctx, 0, &gw->sweep_sul, sweep, 250 * LWS_US_PER_MS);
    atomic_store(&gw->dir_dirty, 1);
    while (!atomic_load(&gw->stop))
        if (lws_service(gw->ctx, 0) < 0)
            return NULL;
    /* Going away: tell every client (1001), then give the close handshakes
     * up to half a second before the context is torn down. */
    for (gw_conn *c = gw->conns; c; c = c->next)
        gw_conn_close(c, LWS_CLOSE_STATUS_GOINGAWAY, "server shutting down");
    double deadline = gw_now() + 0.5;
    while (gw->conns && gw_now() < deadline)
        if (lws_service(gw->ctx, 0) < 0)
            break;
    return NULL;
}

/* ---- public API -------------------------------------------------------- */

fs_gateway *fs_gateway_create(struct fs_engine *engine, struct fs_dds_client *dds_client,
                              const json_t *cfg, char *err, size_t errlen)
{
    fs_gateway *gw = calloc(1, sizeof *gw);
    if (!gw) {
        snprintf(err, errlen, "gateway: out of memory");
        return NULL;
    }
    if (gw_config_parse(cfg, &gw->cfg, err, errlen) != 0) {
        free(gw);
        return NULL;
    }
    pthread_mutex_init(&gw->async.mu, NULL);
    pthread_cond_init(&gw->async.cv, NULL);
    pthread_rwlock_init(&gw->wake_mu, NULL);
    gw_sink sink = {gw, gw_sink_on_state, gw_sink_on_directory, gw_sink_on_flush};
    gw_error e = {0};
    int rc = -1;
    if (engine && dds_client)
#ifdef FS_GW_HAVE_DDS
        rc = gw_backend_multi_init(&gw->be, engine, dds_client, &sink, &e);
#else
        rc = gw_backend_engine_init(&gw->be, engine, &sink, &e);
#endif
    else if (engine)
        rc = gw_backend_engine_init(&gw->be, engine, &sink, &e);
    else if (dds_client)
#ifdef FS_GW_HAVE_DDS
        rc = gw_backend_dds_init(&gw->be, dds_client, &sink, &e);
#else
        gw_fail(&e, GW_E_UNSUPPORTED, "this build has no DDS backend (use a local engine)");
#endif
    else
        gw_fail(&e, GW_E_BAD_REQUEST, "needs an engine or a DDS client");
    if (rc != 0) {
        snprintf(err, errlen, "gateway: %s", e.message);
        pthread_mutex_destroy(&gw->async.mu);
        pthread_cond_destroy(&gw->async.cv);
        pthread_rwlock_destroy(&gw->wake_mu);
        free(gw);
        return NULL;
    }
    gw->queued.limit = gw->cfg.send_queue_total_bytes;
    gw->port = -1;
    return gw;
}

int fs_gateway_start(fs_gateway *gw, char *err, size_t errlen)
{
    if (gw->thread_started)
        return 0;
    if (gw->cfg.trace_hops[0] && !gw->trace && !(gw->trace = gw_trace_open(gw->cfg.trace_hops))) {
        snprintf(err, errlen, "gateway: cannot write the trace file %s", gw->cfg.trace_hops);
        return -1;
    }
    lws_set_log_level(LLL_ERR | LLL_WARN | LLL_USER, NULL);
    gw->protocols[0] = (struct lws_protocols){"http", gw_http_and_wake, sizeof(void *) * 4, 0};
    gw->protocols[1] =
        (struct lws_protocols){GW_SUBPROTOCOL, gw_ws, sizeof(gw_conn *), 4096, 0, NULL, 0};
    gw->protocols[2] =
        (struct lws_protocols){GW_FOX_SUBPROTOCOL, gw_ws, sizeof(gw_conn *), 4096, 0, NULL, 0};
    gw->retry.secs_since_valid_ping = (uint16_t)gw->cfg.ping_s;
    gw->retry.secs_since_valid_hangup = (uint16_t)gw->cfg.hangup_s;

    struct lws_context_creation_info info;
    memset(&info, 0, sizeof info);
    info.port = gw->cfg.port;
    info.iface = gw->cfg.bind;
    info.protocols = gw->protocols;
    info.user = gw;
    info.retry_and_idle_policy = &gw->retry;
    info.options = LWS_SERVER_OPTION_VALIDATE_UTF8;
    info.server_string = "fieldsimd";
    if (gw->cfg.tls_cert[0]) {
        info.options |= LWS_SERVER_OPTION_DO_SSL_GLOBAL_INIT;
        info.ssl_cert_filepath = gw->cfg.tls_cert;
        info.ssl_private_key_filepath = gw->cfg.tls_key;
    }
    if (!strchr(gw->cfg.bind, ':'))
        info.options |= LWS_SERVER_OPTION_DISABLE_IPV6;
    gw->ctx = lws_create_context(&info);
    if (!gw->ctx) {
        snprintf(err, errlen, "gateway: cannot listen on %s:%d%s", gw->cfg.bind, gw->cfg.port,
                 gw->cfg.tls_cert[0] ? " (or TLS files unusable)" : "");
        return -1;
    }
    pthread_rwlock_wrlock(&gw->wake_mu);
    gw->wake_ctx = gw->ctx;
    pthread_rwlock_unlock(&gw->wake_mu);
    gw->vhost = lws_get_vhost_by_name(gw->ctx, "default");
    gw->port = gw->vhost ? lws_get_vhost_listen_port(gw->vhost) : gw->cfg.port;
    const char *sch = gw->cfg.tls_cert[0] ? "https" : "http";
    snprintf(gw->origin_defaults[0], 96, "%s://127.0.0.1:%d", sch, gw->port);
    snprintf(gw->origin_defaults[1], 96, "%s://localhost:%d", sch, gw->port);
    snprintf(gw->origin_defaults[2], 96, "%s://[::1]:%d", sch, gw->port);
    snprintf(gw->origin_defaults[3], 96, "%s://%s:%d", sch, gw->cfg.bind, gw->port);
    int started =
        gw_async_start(gw) == 0 && pthread_create(&gw->thread, NULL, service_main, gw) == 0;
    int sched_err = 0;
    if (started) {
        fs_thread_name(gw->thread, "fs-gateway");
        if ((sched_err = fs_thread_set_rt_priority(gw->thread, gw->cfg.rt_priority)) != 0) {
            atomic_store(&gw->stop, 1);
            lws_cancel_service(gw->ctx);
            pthread_join(gw->thread, NULL);
            atomic_store(&gw->stop, 0);
            started = 0;
        }
    }
    if (!started) {
        gw_async_stop(gw);
        pthread_rwlock_wrlock(&gw->wake_mu);
        gw->wake_ctx = NULL;
        pthread_rwlock_unlock(&gw->wake_mu);
        lws_context_destroy(gw->ctx);
        gw->ctx = NULL;
        if (sched_err)
            snprintf(err, errlen, "gateway: service thread SCHED_FIFO %d not permitted: %s%s",
                     gw->cfg.rt_priority, strerror(sched_err),
                     sched_err == EPERM ? " (needs CAP_SYS_NICE)" : "");
        else
            snprintf(err, errlen, "gateway: cannot start the service thread");
        return -1;
    }
    gw->thread_started = 1;
    fprintf(stderr, "gateway: station at %s://%s:%d/ (WebSocket subprotocol %s)\n", sch,
            gw->cfg.bind, gw->port, GW_SUBPROTOCOL);
    if (gw->trace)
        fprintf(stderr, "gateway: per-hop trace of operators' commands to %s\n",
                gw->cfg.trace_hops);
    if (gw->cfg.local_mode)
        fprintf(stderr, "gateway: no tokens configured: local mode, every client on this "
                        "machine is admin (loopback only)\n");
    else
        fprintf(stderr, "gateway: %u token(s) configured\n", gw->cfg.n_tokens);
    return 0;
}

int fs_gateway_port(const fs_gateway *gw)
{
    return gw && gw->thread_started ? gw->port : -1;
}

void fs_gateway_stop(fs_gateway *gw)
{
    if (!gw || !gw->thread_started)
        return;
    atomic_store(&gw->stop, 1);
    lws_cancel_service(gw->ctx);
    pthread_join(gw->thread, NULL);
    gw->thread_started = 0;
    /* Finish queued backend requests (lease hand-backs) before the states
     * stop and the sessions go; their answers have nobody left to go to. */
    gw_async_stop(gw);
    /* Stop states from arriving before tearing down what they point at. */
    for (gw_inst *in = gw->insts; in; in = in->next) {
        gw_error e;
        if (in->watched)
            gw->be.ops->watch(gw->be.impl, in->iid, 0, in->pub, &e);
        in->watched = 0;
    }
    lws_sul_cancel(&gw->sweep_sul);
    /* Engine events (a create or destroy by DDS, a worker's last state) keep
     * coming from other threads: none may reach the context from here on. */
    pthread_rwlock_wrlock(&gw->wake_mu);
    gw->wake_ctx = NULL;
    pthread_rwlock_unlock(&gw->wake_mu);
    lws_context_destroy(gw->ctx); /* closes every connection (CLOSED callbacks) */
    gw->ctx = NULL;
    while (gw->sessions)
        gw_session_free(gw, gw->sessions, FS_HOLD_CLIENT_GONE); /* releases leases */
    json_decref(gw->directory);
    gw->directory = NULL;
    if (gw->trace)
        fclose(gw->trace);
    gw->trace = NULL;
}

void fs_gateway_destroy(fs_gateway *gw)
{
    if (!gw)
        return;
    fs_gateway_stop(gw);
    if (gw->trace) /* opened by a start that failed later */
        fclose(gw->trace);
    free(atomic_exchange(&gw->reload_pending, NULL));
    json_decref(gw->metrics_dir);
    while (gw->insts) {
        gw_inst *in = gw->insts;
        gw->insts = in->next;
        for (unsigned i = 0; i < in->n_cache; i++)
            gw_msg_unref(in->cache[i].msg);
        gw_msg_unref(in->fox_state);
        gw_msg_unref(in->fox_tf);
        free(in->fox_params);
        pthread_mutex_destroy(&in->pub->mu);
        free(in->pub->obs);
        free(in->pub);
        free(in->obs);
        free(in->subs);
        free(in);
    }
    if (gw->be.ops)
        gw->be.ops->destroy_backend(gw->be.impl);
    pthread_mutex_destroy(&gw->async.mu);
    pthread_cond_destroy(&gw->async.cv);
    pthread_rwlock_destroy(&gw->wake_mu);
    free(gw);
}
