/* lws_echo.c — a plain libwebsockets echo server (subprotocol "echo") on a
 * free loopback port: the floor for the gateway's latency figures. Prints
 * "PORT <n>", runs until stdin closes or 600 s. */
#include <libwebsockets.h>
#include <poll.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

typedef struct {
    unsigned char buf[LWS_PRE + 4096];
    size_t len;
    int have;
} pss_t;

static atomic_int stop;

static int cb(struct lws *wsi, enum lws_callback_reasons reason, void *user, void *in, size_t len)
{
    pss_t *p = user;
    switch (reason) {
    case LWS_CALLBACK_RECEIVE:
        if (len > sizeof p->buf - LWS_PRE)
            return -1;
        memcpy(p->buf + LWS_PRE, in, len);
        p->len = len;
        p->have = 1;
        lws_callback_on_writable(wsi);
        break;
    case LWS_CALLBACK_SERVER_WRITEABLE:
        if (p->have) {
            lws_write(wsi, p->buf + LWS_PRE, p->len, LWS_WRITE_TEXT);
            p->have = 0;
        }
        break;
    default:
        break;
    }
    return 0;
}

static void *watch_stdin(void *ctx)
{
    for (int i = 0; i < 6000; i++) {
        struct pollfd pf = {0, POLLIN, 0};
        char b[16];
        if (poll(&pf, 1, 100) > 0 && read(0, b, sizeof b) <= 0)
            break;
    }
    atomic_store(&stop, 1);
    lws_cancel_service(ctx);
    return NULL;
}

int main(void)
{
    static const struct lws_protocols protos[] = {{"echo", cb, sizeof(pss_t), 4096, 0, NULL, 0},
                                                  {NULL, NULL, 0, 0, 0, NULL, 0}};
    struct lws_context_creation_info info;
    memset(&info, 0, sizeof info);
    info.port = 0;
    info.iface = "127.0.0.1";
    info.protocols = protos;
    info.options = LWS_SERVER_OPTION_DISABLE_IPV6;
    lws_set_log_level(LLL_ERR, NULL);
    struct lws_context *ctx = lws_create_context(&info);
    if (!ctx)
        return 1;
    printf("PORT %d\n", lws_get_vhost_listen_port(lws_get_vhost_by_name(ctx, "default")));
    fflush(stdout);
    pthread_t t;
    pthread_create(&t, NULL, watch_stdin, ctx);
    while (!atomic_load(&stop))
        lws_service(ctx, 0);
    pthread_join(t, NULL);
    lws_context_destroy(ctx);
    return 0;
}
