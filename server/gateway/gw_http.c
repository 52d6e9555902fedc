/* gw_http.c — plain HTTP on the gateway's port: the station's static files
 * from web_root, the operator mapping files at /mappings/<machine>.json,
 * /healthz and /metrics. */
#include "gw_directory.h"
#include "gw_internal.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct http_pss {
    unsigned char *body; /* LWS_PRE headroom + len bytes */
    size_t len;
} http_pss;

static const char *mime_of(const char *path)
{
    static const struct {
        const char *ext, *mime;
    } T[] = {{".html", "text/html; charset=utf-8"},
             {".js", "text/javascript; charset=utf-8"},
             {".mjs", "text/javascript; charset=utf-8"},
             {".css", "text/css; charset=utf-8"},
             {".json", "application/json"},
             {".svg", "image/svg+xml"},
             {".png", "image/png"},
             {".ico", "image/x-icon"}};
    const char *dot = strrchr(path, '.');
    for (size_t i = 0; dot && i < sizeof T / sizeof T[0]; i++)
        if (strcmp(dot, T[i].ext) == 0)
            return T[i].mime;
    return "application/octet-stream";
}

static int respond(struct lws *wsi, http_pss *pss, int status, const char *ctype, const char *body,
                   size_t len)
{
    pss->body = malloc(LWS_PRE + len + 1);
    if (!pss->body)
        return -1;
    memcpy(pss->body + LWS_PRE, body, len);
    pss->len = len;
    unsigned char hb[LWS_PRE + 512], *start = hb + LWS_PRE, *p = start, *end = hb + sizeof hb - 1;
    if (lws_add_http_common_headers(wsi, (unsigned)status, ctype, len, &p, end) ||
        lws_add_http_header_by_name(wsi, (const unsigned char *)"cache-control:",
                                    (const unsigned char *)"no-store", 8, &p, end) ||
        lws_finalize_write_http_header(wsi, start, &p, end))
        return -1;
    lws_callback_on_writable(wsi);
    return 0;
}

size_t gw_metrics_text(fs_gateway *gw, char *buf, size_t cap)
{
    /* Cheap on purpose: anyone who reaches the port may ask, as often as
     * they like. The per-instance figures (steps, sim time) change every
     * step, so the directory kept for clients (refreshed on changes only)
     * would show them stale: /metrics lists the instances itself, but at
     * most once a second, whatever the request rate. The rest is counters
     * and one pass over the bounded session list. */
    double now = gw_now();
    if (!gw->metrics_dir || now - gw->metrics_dir_t >= 1.0) {
        json_t *fresh = gw_directory_instances(&gw->be);
        if (fresh) {
            json_decref(gw->metrics_dir);
            gw->metrics_dir = fresh;
            gw->metrics_dir_t = now;
        }
    }
    unsigned subs = 0;
    for (gw_session *s = gw->sessions; s; s = s->next)
        subs += s->n_subs;
    gw_metrics_view v = {
        .role = gw->cfg.metrics_only ? "server" : "gateway",
        .clients = gw->n_conns,
        .sessions = gw->n_sessions,
        .subscriptions = subs,
        .queued_bytes = gw->queued.used,
        .directory = gw->metrics_dir ? gw->metrics_dir : gw->directory,
        .late_steps = gw_metrics_late_steps(&gw->m, gw->be.ops->late_steps(gw->be.impl)),
    };
    size_t len = gw_metrics_render(&gw->m, &v, buf, cap);
    size_t n_held = 0;
    for (size_t i = 0; i < json_array_size(v.directory); i++) /* a hold_reason in its row */
        n_held += json_is_string(json_object_get(json_array_get(v.directory, i), "hold_reason"));
    uint64_t holds[FS_HOLD_N] = {0};
    if (gw->be.ops->hold_counts)
        gw->be.ops->hold_counts(gw->be.impl, holds);
    return len + gw_metrics_render_holds(buf + len, cap - len, holds, n_held);
}

static int metrics(struct lws *wsi, fs_gateway *gw, http_pss *pss)
{
    /* one series per instance: the text grows with the directory */
    size_t cap = 16384;
    for (;;) {
        char *buf = malloc(cap);
        if (!buf)
            return -1;
        size_t len = gw_metrics_text(gw, buf, cap);
        if (len < cap) {
            int rc = respond(wsi, pss, HTTP_STATUS_OK, "text/plain; version=0.0.4", buf, len);
            free(buf);
            return rc;
        }
        free(buf);
        cap = len + 1024;
    }
}

static int serve_file(struct lws *wsi, fs_gateway *gw, const char *uri)
{
    if (strstr(uri, "..") || strchr(uri, '\\') || uri[0] != '/')
        return lws_return_http_status(wsi, HTTP_STATUS_FORBIDDEN, NULL), -1;
    if (!gw->cfg.web_root[0]) /* no station installed: never serve from "/" */
        return lws_return_http_status(wsi, HTTP_STATUS_NOT_FOUND, NULL), -1;
    char path[1280];
    const char *rel = strcmp(uri, "/") == 0 ? "/index.html" : uri;
    if ((size_t)snprintf(path, sizeof path, "%s%s", gw->cfg.web_root, rel) >= sizeof path)
        return lws_return_http_status(wsi, HTTP_STATUS_NOT_FOUND, NULL), -1;
    int n = lws_serve_http_file(wsi, path, mime_of(path), NULL, 0);
    if (n < 0 || (n > 0 && lws_http_transaction_completed(wsi)))
        return -1;
    return 0;
}

/* GET /mappings/<machine>.json -> mappings_dir/joystick-<machine>.json: the
 * one mapping file both stations use (docs/rigs.md). The machine name is
 * checked character by character, so no path can be smuggled in. */
static int serve_mapping(struct lws *wsi, fs_gateway *gw, const char *uri)
{
    static const char prefix[] = "/mappings/", suffix[] = ".json";
    const char *name = uri + sizeof prefix - 1;
    size_t n = strlen(name);
    if (n <= sizeof suffix - 1 || n - (sizeof suffix - 1) > 40 ||
        strcmp(name + n - (sizeof suffix - 1), suffix) != 0 || !gw->cfg.mappings_dir[0])
        return lws_return_http_status(wsi, HTTP_STATUS_NOT_FOUND, NULL), -1;
    size_t len = n - (sizeof suffix - 1);
    for (size_t i = 0; i < len; i++)
        if (!((name[i] >= 'a' && name[i] <= 'z') || (name[i] >= '0' && name[i] <= '9') ||
              name[i] == '_' || name[i] == '-'))
            return lws_return_http_status(wsi, HTTP_STATUS_NOT_FOUND, NULL), -1;
    char path[1280];
    if ((size_t)snprintf(path, sizeof path, "%s/joystick-%.*s.json", gw->cfg.mappings_dir, (int)len,
                         name) >= sizeof path)
        return lws_return_http_status(wsi, HTTP_STATUS_NOT_FOUND, NULL), -1;
    int rc = lws_serve_http_file(wsi, path, "application/json", NULL, 0);
    if (rc < 0 || (rc > 0 && lws_http_transaction_completed(wsi)))
        return -1;
    return 0;
}

int gw_http(struct lws *wsi, enum lws_callback_reasons reason, void *user, void *in, size_t len)
{
    http_pss *pss = user;
    fs_gateway *gw = lws_context_user(lws_get_context(wsi));
    switch (reason) {
    case LWS_CALLBACK_HTTP: {
        const char *uri = in;
        pss->body = NULL;
        if (strcmp(uri, "/healthz") == 0)
            return respond(wsi, pss, HTTP_STATUS_OK, "text/plain", "ok\n", 3);
        if (strcmp(uri, "/metrics") == 0)
            return metrics(wsi, gw, pss);
        if (gw->cfg.metrics_only)
            return lws_return_http_status(wsi, HTTP_STATUS_NOT_FOUND, NULL), -1;
        if (strncmp(uri, "/mappings/", 10) == 0)
            return serve_mapping(wsi, gw, uri);
        return serve_file(wsi, gw, uri);
    }
    case LWS_CALLBACK_HTTP_WRITEABLE:
        if (!pss || !pss->body)
            break;
        if (lws_write(wsi, pss->body + LWS_PRE, pss->len, LWS_WRITE_HTTP_FINAL) != (int)pss->len) {
            free(pss->body);
            pss->body = NULL;
            return -1;
        }
        free(pss->body);
        pss->body = NULL;
        if (lws_http_transaction_completed(wsi))
            return -1;
        return 0;
    case LWS_CALLBACK_CLOSED_HTTP:
        if (pss) {
            free(pss->body);
            pss->body = NULL;
        }
        break;
    default:
        break;
    }
    return lws_callback_http_dummy(wsi, reason, user, in, len);
}
