/* gw_bench.c — WebSocket benchmark client (libwebsockets, one thread, many
 * connections). Prints figures; asserts nothing.
 *
 *   gw_bench --port P latency --clients N [--commands 500] [--hz 50] [--sub-hz 50]
 *       Client 0 creates a testcart publishing every step, takes its lease
 *       and subscribes at --sub-hz; clients 1..N-1 subscribe at --sub-hz.
 *       Client 0 sends --commands commands at --hz; latency = first state
 *       with seq >= s received - command s sent (CLOCK_MONOTONIC).
 *   gw_bench --port P fanout --clients N [--sub-hz 30] [--seconds 5]
 *       N subscribers at --sub-hz on one instance (all fields); prints the
 *       delivered rate per subscriber.
 *   gw_bench --port P echo [--commands 500] [--hz 50]
 *       Round trip of a 64-byte text message to a plain echo server
 *       (tests/gateway/lws_echo.c): the floor for the latency figures.
 */
#include <libwebsockets.h>
#include <jansson.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define MAXQ 8

typedef struct bconn {
    struct lws *wsi;
    int idx, established, closed;
    char q[MAXQ][1024];
    size_t qlen[MAXQ];
    int qh, qn;
    unsigned long states;
} bconn;

static struct {
    int port, n, commands;
    double hz, sub_hz, seconds;
    const char *mode;
    struct lws_context *ctx;
    bconn *c;
    int n_ready; /* subscribed (or echo connected) */
    char instance[64];
    int phase; /* 0 setup, 1 measuring, 2 done */
    uint64_t seq, waiting_seq;
    double t_sent, t_start, next_send;
    double *lat;
    int n_lat;
    unsigned long states_at_start;
    lws_sorted_usec_list_t sul;
} B;

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void send_text(bconn *c, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void send_text(bconn *c, const char *fmt, ...)
{
    if (c->qn == MAXQ)
        return;
    int slot = (c->qh + c->qn) % MAXQ;
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(c->q[slot] + LWS_PRE, sizeof c->q[slot] - LWS_PRE, fmt, ap);
    va_end(ap);
    c->qlen[slot] = (size_t)n;
    c->qn++;
    lws_callback_on_writable(c->wsi);
}

static void connect_one(int i)
{
    struct lws_client_connect_info ci;
    memset(&ci, 0, sizeof ci);
    ci.context = B.ctx;
    ci.address = "127.0.0.1";
    ci.port = B.port;
    ci.path = "/";
    ci.host = "127.0.0.1";
    ci.protocol = strcmp(B.mode, "echo") == 0 ? "echo" : "fieldsim.v1";
    ci.userdata = &B.c[i];
    ci.pwsi = &B.c[i].wsi;
    B.c[i].idx = i;
    lws_client_connect_via_info(&ci);
}

static int cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static void report(void)
{
    if (strcmp(B.mode, "fanout") == 0) {
        unsigned long total = 0;
        for (int i = 0; i < B.n; i++)
            total += B.c[i].states;
        double dt = now_s() - B.t_start;
        printf("fanout subscribers %d at %g Hz: delivered %.1f Hz each, %.0f msg/s total\n", B.n,
               B.sub_hz, (double)(total - B.states_at_start) / dt / B.n,
               (double)(total - B.states_at_start) / dt);
        return;
    }
    qsort(B.lat, (size_t)B.n_lat, sizeof(double), cmp_d);
    if (B.n_lat == 0) {
        printf("%s: no samples\n", B.mode);
        return;
    }
    double p50 = B.lat[B.n_lat / 2], p99 = B.lat[(int)(0.99 * (B.n_lat - 1))],
           mx = B.lat[B.n_lat - 1];
    if (strcmp(B.mode, "echo") == 0)
        printf("echo round trip: n %d p50 %.3f ms p99 %.3f ms max %.3f ms\n", B.n_lat, 1e3 * p50,
               1e3 * p99, 1e3 * mx);
    else
        printf("latency clients %d (subscriptions %g Hz): n %d p50 %.3f ms p99 %.3f ms max %.3f "
               "ms\n",
               B.n, B.sub_hz, B.n_lat, 1e3 * p50, 1e3 * p99, 1e3 * mx);
}

static void tick(lws_sorted_usec_list_t *sul)
{
    (void)sul;
    double t = now_s();
    if (B.phase == 1 && strcmp(B.mode, "fanout") == 0 && t - B.t_start >= B.seconds)
        B.phase = 2;
    if (B.phase == 1 && strcmp(B.mode, "fanout") != 0 && t >= B.next_send && !B.waiting_seq) {
        if ((int)B.seq >= B.commands) {
            B.phase = 2;
        } else {
            B.seq++;
            B.waiting_seq = B.seq;
            B.t_sent = now_s();
            if (strcmp(B.mode, "echo") == 0)
                send_text(&B.c[0], "%-64llu", (unsigned long long)B.seq);
            else
                send_text(&B.c[0],
                          "{\"op\":\"command\",\"instance\":\"%s\",\"seq\":%llu,"
                          "\"fields\":{\"force\":%s}}",
                          B.instance, (unsigned long long)B.seq, B.seq % 2 ? "1.0" : "-1.0");
            B.next_send += 1.0 / B.hz;
            if (B.next_send < t)
                B.next_send = t + 1.0 / B.hz;
        }
    }
    if (B.phase == 1 && B.waiting_seq && t - B.t_sent > 5.0)
        B.waiting_seq = 0; /* lost: skip it (counted as absent from the samples) */
    lws_sul_schedule(B.ctx, 0, &B.sul, tick, 500); /* 0.5 ms */
}

static void all_ready(void)
{
    B.phase = 1;
    B.t_start = now_s();
    B.next_send = B.t_start + 0.5; /* let subscriptions settle before commanding */
    unsigned long total = 0;
    for (int i = 0; i < B.n; i++)
        total += B.c[i].states;
    B.states_at_start = total;
}

static void on_json(bconn *c, const char *text, size_t len)
{
    json_t *m = json_loadb(text, len, 0, NULL);
    if (!m)
        return;
    const char *type = json_string_value(json_object_get(m, "type"));
    const char *op = json_string_value(json_object_get(m, "op"));
    if (type && strcmp(type, "error") == 0) {
        fprintf(stderr, "gw_bench: client %d: error %s: %s\n", c->idx,
                json_string_value(json_object_get(m, "code")),
                json_string_value(json_object_get(m, "message")));
        B.phase = 2;
    } else if (op && strcmp(op, "hello") == 0) {
        if (c->idx == 0 && !B.instance[0])
            send_text(c,
                      "{\"op\":\"create\",\"model\":\"testcart\",\"options\":{\"publish_hz\":%s}}",
                      strcmp(B.mode, "fanout") == 0 ? "100" : "0");
        else
            send_text(c, "{\"op\":\"subscribe\",\"instance\":\"%s\",\"rate\":%g%s}", B.instance,
                      B.sub_hz, strcmp(B.mode, "fanout") == 0 ? "" : ",\"fields\":[\"x\"]");
    } else if (op && strcmp(op, "create") == 0) {
        snprintf(B.instance, sizeof B.instance, "%s",
                 json_string_value(json_object_get(m, "instance")));
        if (strcmp(B.mode, "latency") == 0)
            send_text(c, "{\"op\":\"take_control\",\"instance\":\"%s\"}", B.instance);
        send_text(c, "{\"op\":\"subscribe\",\"instance\":\"%s\",\"rate\":%g%s}", B.instance,
                  B.sub_hz, strcmp(B.mode, "fanout") == 0 ? "" : ",\"fields\":[\"x\"]");
        for (int i = 1; i < B.n; i++)
            connect_one(i);
    } else if (op && strcmp(op, "subscribe") == 0) {
        if (++B.n_ready == B.n)
            all_ready();
    }
    json_decref(m);
}

static void on_message(bconn *c, const char *text, size_t len)
{
    static const char state_prefix[] = "{\"type\":\"state\"";
    if (strcmp(B.mode, "echo") == 0) {
        if (B.waiting_seq && strtoull(text, NULL, 10) == B.waiting_seq) {
            B.lat[B.n_lat++] = now_s() - B.t_sent;
            B.waiting_seq = 0;
        }
        return;
    }
    if (len > sizeof state_prefix && memcmp(text, state_prefix, sizeof state_prefix - 1) == 0) {
        c->states++;
        if (c->idx == 0 && B.waiting_seq) {
            const char *p = strstr(text, "\"seq\":");
            if (p && strtoull(p + 6, NULL, 10) >= B.waiting_seq) {
                B.lat[B.n_lat++] = now_s() - B.t_sent;
                B.waiting_seq = 0;
            }
        }
        return;
    }
    on_json(c, text, len);
}

static int cb(struct lws *wsi, enum lws_callback_reasons reason, void *user, void *in, size_t len)
{
    bconn *c = user;
    (void)wsi;
    switch (reason) {
    case LWS_CALLBACK_CLIENT_ESTABLISHED:
        c->established = 1;
        if (strcmp(B.mode, "echo") == 0) {
            B.n_ready = 1;
            all_ready();
        } else {
            send_text(c, "{\"op\":\"hello\"}");
        }
        break;
    case LWS_CALLBACK_CLIENT_RECEIVE: {
        /* Messages here are small: lws hands each over whole. */
        on_message(c, in, len);
        break;
    }
    case LWS_CALLBACK_CLIENT_WRITEABLE:
        if (c->qn) {
            int s = c->qh;
            lws_write(wsi, (unsigned char *)c->q[s] + LWS_PRE, c->qlen[s], LWS_WRITE_TEXT);
            c->qh = (c->qh + 1) % MAXQ;
            c->qn--;
            if (c->qn)
                lws_callback_on_writable(wsi);
        }
        break;
    case LWS_CALLBACK_CLIENT_CONNECTION_ERROR:
        fprintf(stderr, "gw_bench: client %d: connection error: %s\n", c ? c->idx : -1,
                in ? (const char *)in : "?");
        B.phase = 2;
        break;
    case LWS_CALLBACK_CLIENT_CLOSED:
        if (c)
            c->closed = 1;
        break;
    default:
        break;
    }
    return 0;
}

int main(int argc, char **argv)
{
    B.hz = 50;
    B.sub_hz = 50;
    B.commands = 500;
    B.seconds = 5;
    B.n = 1;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : "0";
        if (strcmp(a, "--port") == 0)
            B.port = atoi(v), i++;
        else if (strcmp(a, "--clients") == 0)
            B.n = atoi(v), i++;
        else if (strcmp(a, "--commands") == 0)
            B.commands = atoi(v), i++;
        else if (strcmp(a, "--hz") == 0)
            B.hz = atof(v), i++;
        else if (strcmp(a, "--sub-hz") == 0)
            B.sub_hz = atof(v), i++;
        else if (strcmp(a, "--seconds") == 0)
            B.seconds = atof(v), i++;
        else
            B.mode = a;
    }
    if (!B.port || !B.mode || B.n < 1) {
        fprintf(stderr, "usage: gw_bench --port P latency|fanout|echo [--clients N] ...\n");
        return 2;
    }
    if (strcmp(B.mode, "sub-hz") == 0 || strcmp(B.mode, "echo") == 0)
        B.n = 1;
    B.c = calloc((size_t)B.n, sizeof *B.c);
    B.lat = calloc((size_t)B.commands + 1, sizeof(double));
    lws_set_log_level(LLL_ERR, NULL);
    static const struct lws_protocols protos[] = {{"fieldsim.v1", cb, 0, 65536, 0, NULL, 0},
                                                  {"echo", cb, 0, 4096, 0, NULL, 0},
                                                  {NULL, NULL, 0, 0, 0, NULL, 0}};
    struct lws_context_creation_info info;
    memset(&info, 0, sizeof info);
    info.port = CONTEXT_PORT_NO_LISTEN;
    info.protocols = protos;
    info.fd_limit_per_thread = (unsigned)(B.n + 64);
    B.ctx = lws_create_context(&info);
    if (!B.ctx)
        return 1;
    connect_one(0);
    lws_sul_schedule(B.ctx, 0, &B.sul, tick, 1000);
    double deadline = now_s() + 120;
    while (B.phase != 2 && now_s() < deadline)
        lws_service(B.ctx, 0);
    report();
    lws_sul_cancel(&B.sul);
    lws_context_destroy(B.ctx);
    free(B.c);
    free(B.lat);
    return 0;
}
