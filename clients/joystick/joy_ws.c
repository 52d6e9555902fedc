/* joy_ws.c — fieldsim-joy over the WebSocket gateway (protocol fieldsim.v1).
 * On a reconnect the station offers the old session id, so within the
 * gateway's grace period it gets its lease and subscription back.
 * The machine's command fields come from the server's list_models reply at
 * each attach (the mapping is checked against them there), not from the
 * model library: this transport links none of the physics. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gwc.h"
#include "joy_mapfile.h"
#include "joy_transport.h"

typedef struct joy_ws {
    char host[128];
    int port;
    char token[128];
    int has_token;
    fs_gwc *g;
    fs_gwc_model model;       /* the attached machine, as the server has it */
    const joy_mapping *check; /* checked against `model` at attach, or NULL */
    char session[128];
    char instance[64];
    joy_seen seen;
} joy_ws;

static void on_msg(void *user, const json_t *m)
{
    joy_ws *w = user;
    const char *type = json_string_value(json_object_get(m, "type"));
    if (!type || strcmp(type, "state") != 0)
        return;
    const char *inst = json_string_value(json_object_get(m, "instance"));
    if (!inst || strcmp(inst, w->instance) != 0)
        return;
    uint64_t seq = (uint64_t)json_integer_value(json_object_get(m, "seq"));
    w->seen.states++;
    if (seq >= w->seen.seq) {
        w->seen.seq = seq;
        w->seen.step = (uint64_t)json_integer_value(json_object_get(m, "step"));
        w->seen.sim_time = json_number_value(json_object_get(m, "t"));
    }
}

static int ws_instance_exists(joy_ws *w, const char *id, char *err, size_t errlen)
{
    json_t *r = fs_gwc_call(w->g, json_pack("{s:s}", "op", "list_instances"), 5, err, errlen);
    if (!r)
        return -1;
    int found = 0;
    size_t i;
    json_t *v;
    json_array_foreach(json_object_get(r, "instances"), i, v)
    {
        const char *x = json_string_value(json_object_get(v, "id"));
        found |= x && strcmp(x, id) == 0;
    }
    json_decref(r);
    return found;
}

static int ws_attach(void *impl, const char *machine, const char *create_params, int may_create,
                     int force, double rate_hz, char *instance, size_t cap, char *err,
                     size_t errlen)
{
    joy_ws *w = impl;
    if (!w->g) {
        w->g = fs_gwc_open(w->host, w->port, w->has_token ? w->token : NULL,
                           w->session[0] ? w->session : NULL, 3, err, errlen);
        if (!w->g)
            return -1;
        snprintf(w->session, sizeof w->session, "%s", fs_gwc_session(w->g));
        fs_gwc_on_message(w->g, on_msg, w);
    }
    memset(&w->seen, 0, sizeof w->seen);
    if (fs_gwc_model_fields(w->g, machine, &w->model, 5, err, errlen))
        goto bad;
    if (w->check) {
        fs_field tab[FS_GWC_MAX_FIELDS];
        for (unsigned i = 0; i < w->model.n_command; i++)
            tab[i] = (fs_field){w->model.command[i].name,
                                w->model.command[i].is_u32 ? FS_FIELD_U32 : FS_FIELD_F64,
                                0,
                                w->model.command[i].count,
                                "",
                                ""};
        char why[200];
        if (joy_mapping_check(w->check, tab, w->model.n_command, why, sizeof why)) {
            snprintf(err, errlen, "the mapping does not fit the server's %s: %s", machine, why);
            goto bad;
        }
    }
    int exists = instance[0] ? ws_instance_exists(w, instance, err, errlen) : 0;
    if (exists < 0)
        goto bad;
    if (!exists) {
        if (!may_create) {
            snprintf(err, errlen, "instance %s not found", instance);
            goto bad;
        }
        if (fs_gwc_create(w->g, machine, create_params, NULL, instance, cap, 5, err, errlen))
            goto bad;
    }
    snprintf(w->instance, sizeof w->instance, "%s", instance);
    json_t *take =
        json_pack("{s:s, s:s, s:b}", "op", "take_control", "instance", instance, "force", force);
    json_t *r = fs_gwc_call(w->g, take, 5, err, errlen);
    if (!r)
        goto bad;
    json_decref(r);
    /* Only what the status line shows: the echo fields are always sent. */
    if (fs_gwc_subscribe(w->g, instance, rate_hz, "[]", 5, err, errlen))
        goto bad;
    return 0;
bad:
    fs_gwc_close(w->g);
    w->g = NULL;
    return -1;
}

/* Elements of a command field, as the server announced it, and at least
 * `fallback`. */
static unsigned field_count(const joy_ws *w, const char *field, unsigned fallback)
{
    const fs_gwc_field *f = fs_gwc_find_field(w->model.command, w->model.n_command, field);
    return f && f->count > fallback ? f->count : fallback;
}

static int ws_send(void *impl, const joy_mapping *m, const joy_output *out, uint64_t seq)
{
    joy_ws *w = impl;
    if (!w->g)
        return -1;
    json_t *fields = json_object(), *events = json_array();
    for (unsigned i = 0; i < m->n_axes; i++) {
        const joy_axis_binding *b = &m->axes[i];
        json_t *arr = json_object_get(fields, b->field);
        if (!arr) {
            /* The gateway takes a multi-element field as a whole array:
             * unbound elements are sent at 0 (every bound field of both
             * machines is an axis vector whose neutral is 0). */
            arr = json_array();
            json_object_set_new(fields, b->field, arr);
        }
        unsigned count = field_count(w, b->field, b->index + 1);
        while (json_array_size(arr) < count)
            json_array_append_new(arr, json_real(0));
        json_array_set_new(arr, b->index, json_real(out->value[i]));
    }
    for (unsigned i = 0; i < m->n_buttons; i++) {
        const joy_button_binding *b = &m->buttons[i];
        if (b->kind == JOY_BTN_EVENT)
            for (uint32_t k = 0; k < out->events[i]; k++)
                json_array_append_new(events, json_string(b->field));
        else
            json_object_set_new(fields, b->field, json_integer(out->level[i]));
    }
    json_t *msg = json_pack("{s:s, s:s, s:I, s:o}", "op", "command", "instance", w->instance, "seq",
                            (json_int_t)seq, "fields", fields);
    if (json_array_size(events))
        json_object_set_new(msg, "events", events);
    else
        json_decref(events);
    return fs_gwc_send(w->g, msg);
}

static int ws_poll(void *impl, double timeout_s, joy_seen *seen)
{
    joy_ws *w = impl;
    if (!w->g)
        return -1;
    w->seen.states = 0;
    int r = fs_gwc_poll(w->g, timeout_s);
    *seen = w->seen;
    if (r < 0) {
        fs_gwc_abort(w->g);
        w->g = NULL;
        return -1;
    }
    return 0;
}

static void ws_detach(void *impl)
{
    joy_ws *w = impl;
    if (!w->g)
        return;
    char err[128];
    if (w->instance[0])
        fs_gwc_simple(w->g, "release_control", w->instance, 1, err, sizeof err);
    fs_gwc_close(w->g);
    w->g = NULL;
    w->session[0] = 0;
}

static void ws_destroy(void *impl)
{
    ws_detach(impl);
    free(impl);
}

static const joy_transport_ops WS_OPS = {ws_attach, ws_send, ws_poll, ws_detach, ws_destroy, "ws"};

int joy_transport_ws(joy_transport *t, const char *host, int port, const char *token)
{
    joy_ws *w = calloc(1, sizeof *w);
    if (!w)
        return -1;
    snprintf(w->host, sizeof w->host, "%s", host);
    w->port = port;
    if (token) {
        snprintf(w->token, sizeof w->token, "%s", token);
        w->has_token = 1;
    }
    t->ops = &WS_OPS;
    t->impl = w;
    return 0;
}

void joy_transport_ws_drop(joy_transport *t)
{
    joy_ws *w = t->impl;
    if (t->ops != &WS_OPS || !w->g)
        return;
    fs_gwc_abort(w->g);
    w->g = NULL;
}

void joy_transport_ws_check(joy_transport *t, const joy_mapping *m)
{
    if (t->ops == &WS_OPS)
        ((joy_ws *)t->impl)->check = m;
}
