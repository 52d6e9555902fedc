/* gwc.c — the fieldsim.v1 protocol client of gwc.h. */
#include "gwc.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

struct fs_gwc {
    fs_wsc *ws;
    fs_gwc_msg_cb cb;
    void *user;
    json_int_t next_id;
    char session[128];
    char role[32];
};

static int fail(char *err, size_t errlen, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, errlen, fmt, ap);
    va_end(ap);
    return -1;
}

fs_wsc *fs_gwc_ws(fs_gwc *g)
{
    return g->ws;
}
const char *fs_gwc_session(const fs_gwc *g)
{
    return g->session;
}
const char *fs_gwc_role(const fs_gwc *g)
{
    return g->role;
}

void fs_gwc_on_message(fs_gwc *g, fs_gwc_msg_cb cb, void *user)
{
    g->cb = cb;
    g->user = user;
}

int fs_gwc_send(fs_gwc *g, json_t *msg)
{
    char *s = json_dumps(msg, JSON_COMPACT);
    json_decref(msg);
    if (!s)
        return -1;
    int rc = fs_wsc_send_text(g->ws, s, strlen(s));
    free(s);
    return rc;
}

static void dispatch(fs_gwc *g, const json_t *m)
{
    if (g->cb)
        g->cb(g->user, m);
}

json_t *fs_gwc_call(fs_gwc *g, json_t *req, double timeout_s, char *err, size_t errlen)
{
    json_int_t id = ++g->next_id;
    json_object_set_new(req, "id", json_integer(id));
    char op[32];
    snprintf(op, sizeof op, "%s", json_string_value(json_object_get(req, "op")));
    if (fs_gwc_send(g, req) != 0) {
        fail(err, errlen, "%s: send failed", op);
        return NULL;
    }
    double deadline = fs_wsc_now() + timeout_s;
    for (;;) {
        double left = deadline - fs_wsc_now();
        if (left <= 0) {
            fail(err, errlen, "%s: no reply within %.1f s", op, timeout_s);
            return NULL;
        }
        const char *text;
        size_t len;
        int r = fs_wsc_recv(g->ws, left, &text, &len);
        if (r < 0) {
            fail(err, errlen, "%s: connection closed (code %d)", op, fs_wsc_close_code(g->ws));
            return NULL;
        }
        if (r == 0)
            continue;
        json_t *m = json_loadb(text, len, 0, NULL);
        if (!m)
            continue; /* the server only sends JSON; ignore anything else */
        const json_t *mid = json_object_get(m, "id");
        const char *type = json_string_value(json_object_get(m, "type"));
        if (mid && json_is_integer(mid) && json_integer_value(mid) == id && type) {
            if (strcmp(type, "reply") == 0)
                return m;
            const char *code = json_string_value(json_object_get(m, "code"));
            const char *msg = json_string_value(json_object_get(m, "message"));
            fail(err, errlen, "%s: %s: %s", op, code ? code : "?", msg ? msg : "");
            json_decref(m);
            return NULL;
        }
        dispatch(g, m);
        json_decref(m);
    }
}

int fs_gwc_poll(fs_gwc *g, double timeout_s)
{
    int n = 0;
    const char *text;
    size_t len;
    int r = fs_wsc_recv(g->ws, timeout_s, &text, &len);
    while (r == 1) {
        json_t *m = json_loadb(text, len, 0, NULL);
        if (m) {
            dispatch(g, m);
            json_decref(m);
        }
        n++;
        r = fs_wsc_recv(g->ws, 0, &text, &len);
    }
    return r < 0 ? -1 : n;
}

fs_gwc *fs_gwc_open(const char *host, int port, const char *token, const char *session,
                    double timeout_s, char *err, size_t errlen)
{
    fs_gwc *g = calloc(1, sizeof *g);
    if (!g) {
        fail(err, errlen, "out of memory");
        return NULL;
    }
    g->ws = fs_wsc_open(host, port, "/", "fieldsim.v1", timeout_s, err, errlen);
    if (!g->ws) {
        free(g);
        return NULL;
    }
    json_t *hello = json_pack("{s:s}", "op", "hello");
    if (token)
        json_object_set_new(hello, "token", json_string(token));
    if (session)
        json_object_set_new(hello, "session", json_string(session));
    json_t *r = fs_gwc_call(g, hello, timeout_s, err, errlen);
    if (!r) {
        fs_gwc_abort(g);
        return NULL;
    }
    const char *sid = json_string_value(json_object_get(r, "session"));
    const char *role = json_string_value(json_object_get(r, "role"));
    snprintf(g->session, sizeof g->session, "%s", sid ? sid : "");
    snprintf(g->role, sizeof g->role, "%s", role ? role : "");
    json_decref(r);
    return g;
}

void fs_gwc_close(fs_gwc *g)
{
    if (!g)
        return;
    fs_wsc_close(g->ws);
    free(g);
}

void fs_gwc_abort(fs_gwc *g)
{
    if (!g)
        return;
    fs_wsc_abort(g->ws);
    free(g);
}

static json_t *parse_obj(const char *text)
{
    if (!text)
        return NULL;
    return json_loads(text, 0, NULL);
}

int fs_gwc_create(fs_gwc *g, const char *model, const char *params_json, const char *options_json,
                  char *instance, size_t cap, double timeout_s, char *err, size_t errlen)
{
    json_t *req = json_pack("{s:s, s:s}", "op", "create", "model", model);
    json_t *p = parse_obj(params_json), *o = parse_obj(options_json);
    if (p)
        json_object_set_new(req, "params", p);
    if (o)
        json_object_set_new(req, "options", o);
    json_t *r = fs_gwc_call(g, req, timeout_s, err, errlen);
    if (!r)
        return -1;
    const char *id = json_string_value(json_object_get(r, "instance"));
    int rc = id ? 0 : fail(err, errlen, "create: reply without an instance");
    if (id)
        snprintf(instance, cap, "%s", id);
    json_decref(r);
    return rc;
}

int fs_gwc_simple(fs_gwc *g, const char *op, const char *instance, double timeout_s, char *err,
                  size_t errlen)
{
    json_t *r = fs_gwc_call(g, json_pack("{s:s, s:s}", "op", op, "instance", instance), timeout_s,
                            err, errlen);
    json_decref(r);
    return r ? 0 : -1;
}

int fs_gwc_subscribe(fs_gwc *g, const char *instance, double rate_hz, const char *fields_json,
                     double timeout_s, char *err, size_t errlen)
{
    json_t *req =
        json_pack("{s:s, s:s, s:f}", "op", "subscribe", "instance", instance, "rate_hz", rate_hz);
    json_t *f = parse_obj(fields_json);
    if (f)
        json_object_set_new(req, "fields", f);
    json_t *r = fs_gwc_call(g, req, timeout_s, err, errlen);
    json_decref(r);
    return r ? 0 : -1;
}

/* One "command_fields" / "state_fields" array of a list_models entry. */
static int read_fields(const json_t *arr, fs_gwc_field *out, unsigned *n, char *err, size_t errlen)
{
    *n = 0;
    if (!json_is_array(arr))
        return snprintf(err, errlen, "list_models: a field list is missing"), -1;
    size_t i;
    json_t *f;
    json_array_foreach(arr, i, f)
    {
        const char *name = json_string_value(json_object_get(f, "name"));
        const char *type = json_string_value(json_object_get(f, "type"));
        json_int_t count = json_integer_value(json_object_get(f, "count"));
        if (!name || !type || count < 1 || strlen(name) >= sizeof out->name)
            return snprintf(err, errlen, "list_models: malformed field %zu", i), -1;
        if (*n >= FS_GWC_MAX_FIELDS)
            return snprintf(err, errlen, "list_models: more than %d fields", FS_GWC_MAX_FIELDS), -1;
        fs_gwc_field *d = &out[(*n)++];
        snprintf(d->name, sizeof d->name, "%s", name);
        d->is_u32 = strcmp(type, "u32") == 0;
        d->count = (unsigned)count;
    }
    return 0;
}

int fs_gwc_model_fields(fs_gwc *g, const char *model, fs_gwc_model *out, double timeout_s,
                        char *err, size_t errlen)
{
    json_t *r = fs_gwc_call(g, json_pack("{s:s}", "op", "list_models"), timeout_s, err, errlen);
    if (!r)
        return -1;
    int rc = -1;
    size_t i;
    json_t *m;
    snprintf(err, errlen, "the server has no machine \"%s\"", model);
    json_array_foreach(json_object_get(r, "models"), i, m)
    {
        const char *name = json_string_value(json_object_get(m, "name"));
        if (!name || strcmp(name, model) != 0)
            continue;
        rc = read_fields(json_object_get(m, "command_fields"), out->command, &out->n_command, err,
                         errlen) ||
                     read_fields(json_object_get(m, "state_fields"), out->state, &out->n_state, err,
                                 errlen)
                 ? -1
                 : 0;
        break;
    }
    json_decref(r);
    return rc;
}

const fs_gwc_field *fs_gwc_find_field(const fs_gwc_field *tab, unsigned n, const char *name)
{
    for (unsigned i = 0; i < n; i++)
        if (strcmp(tab[i].name, name) == 0)
            return &tab[i];
    return NULL;
}
