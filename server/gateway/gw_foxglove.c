/* gw_foxglove.c — the Foxglove WebSocket protocol v1 on the gateway's port
 * (gw_foxglove.h): authentication at the upgrade, serverInfo, per instance
 * a state channel (JSON, with the JSON Schema generated from the model's
 * field table by the recorder's generator) and, where the model has link
 * frames, a foxglove.FrameTransforms channel (gw_fox_frames.c),
 * subscribe/unsubscribe, messageData frames, status messages for errors;
 * commands through client publishing (gw_fox_publish.c). */
#include "gw_foxglove.h"
#include "gw_fox_frames.h"
#include "gw_fox_publish.h"
#include "gw_internal.h"
#include "rec_json.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* Status levels of the protocol. */
enum { FOX_INFO = 0, FOX_WARNING = 1, FOX_ERROR = 2 };
/* Binary opcodes of the protocol. */
enum { FOX_OP_MESSAGE_DATA = 0x01 };
/* Binary opcodes from the client. */
enum { FOX_OP_CLIENT_MESSAGE_DATA = 0x01 };
/* The longest header read for credentials; a longer one is refused. */
#define FOX_HDR_MAX 1024

typedef struct fox_chan {
    uint32_t id;
    gw_iid iid;
    int tf; /* the frames channel (else the state channel) */
} fox_chan;

typedef struct gw_fox {
    fox_chan *chans;
    unsigned n_chans, cap_chans;
    uint32_t next_chan;
    gw_fox_clients *clients; /* the client's advertised channels (gw_fox_publish.c) */
} gw_fox;

/* ---- Credentials ----------------------------------------------------- */

static const gw_token *find_token(const gw_config *cfg, const char *t, size_t len, unsigned *index)
{
    for (unsigned i = 0; i < cfg->n_tokens; i++) {
        const char *k = cfg->tokens[i].token;
        if (strlen(k) != len)
            continue;
        unsigned char d = 0; /* every byte compared: timing tells little */
        for (size_t j = 0; j < len; j++)
            d |= (unsigned char)(k[j] ^ t[j]);
        if (d == 0) {
            *index = i;
            return &cfg->tokens[i];
        }
    }
    return NULL;
}

/* The token of the upgrade request: an "Authorization: Bearer <token>"
 * header, else a "fieldsim-token.<token>" entry of Sec-WebSocket-Protocol.
 * Never the query string (it ends up in logs and browser history). */
static const gw_token *upgrade_token(fs_gateway *gw, struct lws *wsi, unsigned *index)
{
    char h[FOX_HDR_MAX + 1];
    int n = lws_hdr_total_length(wsi, WSI_TOKEN_HTTP_AUTHORIZATION);
    if (n > 0 && n <= FOX_HDR_MAX &&
        lws_hdr_copy(wsi, h, (int)sizeof h, WSI_TOKEN_HTTP_AUTHORIZATION) == n &&
        strncmp(h, "Bearer ", 7) == 0)
        return find_token(&gw->cfg, h + 7, strlen(h + 7), index);
    n = lws_hdr_total_length(wsi, WSI_TOKEN_PROTOCOL);
    if (n <= 0 || n > FOX_HDR_MAX || lws_hdr_copy(wsi, h, (int)sizeof h, WSI_TOKEN_PROTOCOL) != n)
        return NULL;
    static const char prefix[] = GW_FOX_TOKEN_PREFIX;
    for (char *p = h; *p;) {
        while (*p == ' ' || *p == ',')
            p++;
        size_t len = strcspn(p, " ,");
        if (len > sizeof prefix - 1 && strncmp(p, prefix, sizeof prefix - 1) == 0)
            return find_token(&gw->cfg, p + sizeof prefix - 1, len - (sizeof prefix - 1), index);
        p += len;
    }
    return NULL;
}

int gw_fox_upgrade_allowed(fs_gateway *gw, struct lws *wsi)
{
    unsigned ti;
    if (gw->cfg.local_mode || upgrade_token(gw, wsi, &ti))
        return 1;
    lwsl_user("gateway: refused a %s upgrade without a known token\n", GW_FOX_SUBPROTOCOL);
    return 0;
}

/* ---- Sending ------------------------------------------------------------ */

static void send_status(gw_conn *c, int level, const char *message)
{
    if (level == FOX_ERROR)
        c->gw->m.errors_out++;
    gw_conn_send(c,
                 json_pack("{s:s, s:i, s:s}", "op", "status", "level", level, "message", message));
}

void gw_fox_status(gw_conn *c, int level, const char *fmt, ...)
{
    char text[256];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(text, sizeof text, fmt, ap);
    va_end(ap);
    send_status(c, level, text);
}

/* The JSON Schema of an instance's live state: step and seq, sim_time, then
 * every observation field (units and doc lines from the field table). */
static char *state_schema(const fs_model *m, char *name, size_t cap)
{
    snprintf(name, cap, "fieldsim.%s.LiveState", m->name);
    fs_field *sf = malloc((m->n_obs_fields + 1u) * sizeof *sf);
    if (!sf)
        return NULL;
    sf[0] = (fs_field){"sim_time", FS_FIELD_F64, 0, 1, "s", "simulated time"};
    memcpy(sf + 1, m->obs_fields, m->n_obs_fields * sizeof *sf);
    static const char *const ints[] = {"step", "seq", NULL};
    char *text = fs_rec_schema(name, "observation fields by name (live)", sf, m->n_obs_fields + 1u,
                               ints, NULL, 1);
    free(sf);
    return text;
}

static json_t *channel_json(const fox_chan *ch, const fs_model *m)
{
    char name[128], topic[64];
    char *schema;
    if (ch->tf)
        snprintf(name, sizeof name, "%s", GW_FOX_TF_SCHEMA_NAME), schema = gw_fox_tf_schema();
    else
        schema = state_schema(m, name, sizeof name);
    if (!schema)
        return NULL;
    snprintf(topic, sizeof topic, "/fieldsim/%llu/%s", (unsigned long long)ch->iid,
             ch->tf ? "tf" : "state");
    json_t *o = json_pack("{s:I, s:s, s:s, s:s, s:s, s:s}", "id", (json_int_t)ch->id, "topic",
                          topic, "encoding", "json", "schemaName", name, "schema", schema,
                          "schemaEncoding", "jsonschema");
    free(schema);
    return o;
}

static fox_chan *chan_by_iid(gw_fox *f, gw_iid iid)
{
    for (unsigned i = 0; i < f->n_chans; i++)
        if (f->chans[i].iid == iid)
            return &f->chans[i];
    return NULL;
}

/* The session's subscription of instance iid's state (tf 0) or frames
 * (tf 1) channel. */
static gw_sub *fox_sub(gw_session *s, gw_iid iid, int tf)
{
    for (unsigned i = 0; i < s->n_subs; i++)
        if (s->subs[i]->inst->iid == iid && s->subs[i]->fox_tf == tf)
            return s->subs[i];
    return NULL;
}

static fox_chan *chan_by_id(gw_fox *f, uint32_t id)
{
    for (unsigned i = 0; i < f->n_chans; i++)
        if (f->chans[i].id == id)
            return &f->chans[i];
    return NULL;
}

static gw_iid dir_iid(const json_t *row)
{
    const char *id = json_string_value(json_object_get(row, "id"));
    return id ? strtoull(id, NULL, 10) : 0;
}

/* Advertise every listed instance c has not been told of yet. */
static void advertise_new(gw_conn *c)
{
    fs_gateway *gw = c->gw;
    gw_fox *f = c->fox;
    json_t *chans = json_array();
    size_t i;
    json_t *row;
    json_array_foreach(gw->directory, i, row)
    {
        gw_iid iid = dir_iid(row);
        const fs_model *m = iid ? gw->be.ops->model_of(gw->be.impl, iid) : NULL;
        if (!m || chan_by_iid(f, iid))
            continue;
        if (f->n_chans + 2 > f->cap_chans) { /* room for both channels */
            unsigned cap = f->cap_chans ? 2 * f->cap_chans : 8;
            fox_chan *a = realloc(f->chans, cap * sizeof *a);
            if (!a)
                break;
            f->chans = a;
            f->cap_chans = cap;
        }
        int n_kinds = gw_fox_tf_available(gw, iid, m) ? 2 : 1;
        for (int tf = 0; tf < n_kinds; tf++) {
            fox_chan ch = {++f->next_chan, iid, tf};
            json_t *o = channel_json(&ch, m);
            if (!o)
                break;
            f->chans[f->n_chans++] = ch;
            json_array_append_new(chans, o);
        }
    }
    if (chans && json_array_size(chans))
        gw_conn_send(c, json_pack("{s:s, s:o}", "op", "advertise", "channels", chans));
    else
        json_decref(chans);
}

/* Unadvertise the channels of instances no longer listed. */
static void unadvertise_gone(gw_conn *c)
{
    fs_gateway *gw = c->gw;
    gw_fox *f = c->fox;
    json_t *ids = json_array();
    for (unsigned k = 0; k < f->n_chans;) {
        int listed = 0;
        size_t i;
        json_t *row;
        json_array_foreach(gw->directory, i, row) if (dir_iid(row) == f->chans[k].iid) listed = 1;
        if (listed) {
            k++;
            continue;
        }
        gw_sub *sub = c->s ? fox_sub(c->s, f->chans[k].iid, f->chans[k].tf) : NULL;
        if (sub)
            gw_session_drop_sub(gw, c->s, sub);
        json_array_append_new(ids, json_integer(f->chans[k].id));
        f->chans[k] = f->chans[--f->n_chans];
    }
    if (ids && json_array_size(ids))
        gw_conn_send(c, json_pack("{s:s, s:o}", "op", "unadvertise", "channelIds", ids));
    else
        json_decref(ids);
}

void gw_fox_directory_changed(fs_gateway *gw)
{
    for (gw_conn *c = gw->conns; c; c = c->next) {
        if (!c->fox || c->close_code || !gw->directory)
            continue;
        unadvertise_gone(c);
        advertise_new(c);
    }
}

static uint64_t wall_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    return (uint64_t)ts.tv_sec * 1000000000u + (uint64_t)ts.tv_nsec;
}

gw_msg *gw_fox_state_msg(gw_inst *in, const gw_sub *sub)
{
    if (sub->fox_tf && !in->fox_tf && !(in->fox_tf = gw_fox_tf_payload(in, wall_ns())))
        return NULL;
    if (!sub->fox_tf && !in->fox_state) {
        fs_buf b = {0};
        int first = 1;
        fs_buf_u8(&b, '{');
        fs_rec_put_u64(&b, "step", in->step, &first);
        fs_rec_put_u64(&b, "seq", in->seq, &first);
        fs_rec_put_num(&b, "sim_time", in->t, &first);
        fs_rec_put_fields(&b, in->model->obs_fields, in->model->n_obs_fields, in->obs, &first);
        fs_buf_u8(&b, '}');
        gw_msg *m = b.oom ? NULL : malloc(sizeof *m + GW_MSG_PRE + b.n);
        if (m) {
            m->refs = 1;
            m->binary = 0;
            m->len = b.n;
            memcpy(gw_msg_payload(m), b.p, b.n);
        }
        fs_buf_free(&b);
        if (!m)
            return NULL;
        in->fox_state = m;
    }
    gw_msg *payload = sub->fox_tf ? in->fox_tf : in->fox_state;
    /* opcode, subscription id (u32 LE), receive time (u64 LE, ns), payload */
    size_t len = 13 + payload->len;
    gw_msg *m = malloc(sizeof *m + GW_MSG_PRE + len);
    if (!m)
        return NULL;
    m->refs = 1;
    m->binary = 1;
    m->len = len;
    unsigned char *p = gw_msg_payload(m);
    p[0] = FOX_OP_MESSAGE_DATA;
    for (int i = 0; i < 4; i++)
        p[1 + i] = (unsigned char)(sub->fox_id >> (8 * i));
    uint64_t ts = wall_ns();
    for (int i = 0; i < 8; i++)
        p[5 + i] = (unsigned char)(ts >> (8 * i));
    memcpy(p + 13, gw_msg_payload(payload), payload->len);
    return m;
}

/* ---- Connection --------------------------------------------------------- */

int gw_fox_open(gw_conn *c, struct lws *wsi)
{
    fs_gateway *gw = c->gw;
    gw_role role = GW_ROLE_ADMIN;
    const char *name = "local";
    const char *token = ""; /* local mode: one "token" for everyone */
    unsigned ti = 0;
    /* First: even a connection refused below is a Foxglove one, whose
     * messages must never reach the fieldsim.v1 dispatcher (and its hello). */
    c->fox = calloc(1, sizeof *c->fox);
    if (!c->fox)
        return -1;
    if (!gw->cfg.local_mode) {
        const gw_token *t = wsi ? upgrade_token(gw, wsi, &ti) : NULL;
        if (!t)
            return -1;
        role = t->role;
        name = t->name;
        token = t->token;
    }
    if (gw->n_authed >= gw->cfg.max_clients || !gw_session_room_for_token(gw, token) ||
        gw->n_sessions >= gw->cfg.max_clients * 2u) {
        send_status(c, FOX_ERROR, "too many clients");
        gw_conn_close_after_replies(c, 1013 /* try again later */, "too many clients");
        return 0;
    }
    gw_session *s = gw_session_new(gw, role, name, token);
    if (!s)
        return -1;
    c->authed = 1;
    gw->n_authed++;
    gw_session_attach(s, c);
    json_t *info =
        json_pack("{s:s, s:s, s:[s], s:[s], s:{s:s, s:s, s:b}, s:s}", "op", "serverInfo", "name",
                  "fieldsimd", "capabilities", "clientPublish", "supportedEncodings", "json",
                  "metadata", "role", gw_role_name(role), "token_name", name, "local_mode",
                  gw->cfg.local_mode, "sessionId", s->sid);
    gw_conn_send(c, info);
    if (gw->directory)
        advertise_new(c);
    return 0;
}

void gw_fox_free(gw_conn *c)
{
    if (!c->fox)
        return;
    free(c->fox->chans);
    gw_fox_clients_free(c->fox->clients);
    free(c->fox);
    c->fox = NULL;
}

/* ---- Receiving ---------------------------------------------------------- */

static int json_u32(const json_t *v, uint32_t *out)
{
    if (!json_is_integer(v) || json_integer_value(v) < 0 || json_integer_value(v) > UINT32_MAX)
        return -1;
    *out = (uint32_t)json_integer_value(v);
    return 0;
}

static gw_sub *sub_by_fox_id(gw_session *s, uint32_t id)
{
    for (unsigned i = 0; i < s->n_subs; i++)
        if (s->subs[i]->fox_id == id)
            return s->subs[i];
    return NULL;
}

static void subscribe_one(gw_conn *c, const json_t *o)
{
    fs_gateway *gw = c->gw;
    gw_session *s = c->s;
    uint32_t id, chan_id;
    if (json_u32(json_object_get(o, "id"), &id) ||
        json_u32(json_object_get(o, "channelId"), &chan_id)) {
        send_status(c, FOX_ERROR, "subscribe: each subscription needs an id and a channelId (u32)");
        return;
    }
    fox_chan *ch = chan_by_id(c->fox, chan_id);
    if (!ch) {
        gw_fox_status(c, FOX_ERROR, "subscribe: no channel %u", chan_id);
        return;
    }
    if (sub_by_fox_id(s, id)) {
        gw_fox_status(c, FOX_ERROR, "subscribe: subscription id %u is in use", id);
        return;
    }
    if (fox_sub(s, ch->iid, ch->tf)) {
        gw_fox_status(c, FOX_ERROR, "subscribe: channel %u is already subscribed", chan_id);
        return;
    }
    gw_error e = {0};
    gw_inst *in = gw_inst_get(gw, ch->iid, &e);
    gw_mask all;
    if (!in || gw_mask_select(in->model->obs_fields, in->model->n_obs_fields, NULL, &all, &e)) {
        if (in)
            gw_inst_release(gw, in);
        gw_fox_status(c, FOX_ERROR, "subscribe: %s", e.message);
        return;
    }
    if (ch->tf && gw_fox_tf_load_params(gw, in) != 0) {
        gw_inst_release(gw, in);
        gw_fox_status(c, FOX_ERROR, "subscribe: channel %u: the frames are not known here",
                      chan_id);
        return;
    }
    double hz = GW_FOX_RATE_HZ < gw->cfg.max_rate_hz ? GW_FOX_RATE_HZ : gw->cfg.max_rate_hz;
    gw_sub *sub = gw_session_add_sub(gw, s, in, hz, &all, &e);
    if (!sub) {
        gw_inst_release(gw, in);
        gw_fox_status(c, FOX_ERROR, "subscribe: %s", e.message);
        return;
    }
    sub->fox_id = id;
    sub->fox_tf = ch->tf;
}

static void on_subscribe(gw_conn *c, const json_t *msg)
{
    const json_t *subs = json_object_get(msg, "subscriptions");
    if (!json_is_array(subs)) {
        send_status(c, FOX_ERROR, "subscribe: \"subscriptions\" must be an array");
        return;
    }
    size_t i;
    const json_t *o;
    json_array_foreach(subs, i, o) subscribe_one(c, o);
}

static void on_unsubscribe(gw_conn *c, const json_t *msg)
{
    const json_t *ids = json_object_get(msg, "subscriptionIds");
    if (!json_is_array(ids)) {
        send_status(c, FOX_ERROR, "unsubscribe: \"subscriptionIds\" must be an array");
        return;
    }
    size_t i;
    const json_t *v;
    json_array_foreach(ids, i, v)
    {
        uint32_t id;
        gw_sub *sub = json_u32(v, &id) ? NULL : sub_by_fox_id(c->s, id);
        if (sub)
            gw_session_drop_sub(c->gw, c->s, sub);
        else
            send_status(c, FOX_WARNING, "unsubscribe: no such subscription");
    }
}

void gw_fox_receive(gw_conn *c, const unsigned char *data, size_t len, int binary)
{
    fs_gateway *gw = c->gw;
    gw->m.msgs_in++;
    if (!c->s || c->close_code || c->linger_code)
        return;
    if (!gw_conn_rate_ok(c)) {
        gw->m.rate_limited++;
        /* A client that keeps flooding is cut off after `burst` of these. */
        if (++c->strikes > (unsigned)gw->cfg.burst)
            gw_conn_close_after_replies(c, LWS_CLOSE_STATUS_POLICY_VIOLATION, "rate limit");
        else
            send_status(c, FOX_ERROR, "rate limit: message dropped");
        return;
    }
    if (binary && len && data[0] == FOX_OP_CLIENT_MESSAGE_DATA) {
        gw_fox_client_data(c, c->fox->clients, data, len);
        return;
    }
    if (binary) {
        gw_fox_status(c, FOX_ERROR, "binary opcode 0x%02x is not supported by this server",
                      len ? data[0] : 0);
        return;
    }
    json_error_t je;
    json_t *msg = json_loadb((const char *)data, len, JSON_REJECT_DUPLICATES, &je);
    const char *op = json_string_value(json_object_get(msg, "op"));
    if (!op)
        send_status(c, FOX_ERROR, "a text message must be a JSON object with an \"op\"");
    else if (strcmp(op, "subscribe") == 0)
        on_subscribe(c, msg);
    else if (strcmp(op, "unsubscribe") == 0)
        on_unsubscribe(c, msg);
    else if (strcmp(op, "advertise") == 0)
        gw_fox_client_advertise(c, &c->fox->clients, msg);
    else if (strcmp(op, "unadvertise") == 0)
        gw_fox_client_unadvertise(c, &c->fox->clients, msg);
    else
        send_status(c, FOX_ERROR, "this server does not support that op");
    json_decref(msg);
}
