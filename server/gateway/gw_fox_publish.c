/* gw_fox_publish.c — commands through Foxglove client publishing
 * (gw_fox_publish.h). Each client channel names one instance; the lease is
 * the session's, exactly as if it had sent take_control, so the rules of
 * fieldsim.v1 (one holder, hold when the controller goes, lease-holder
 * checks in the backend) apply unchanged. */
#include "gw_fox_publish.h"
#include "gw_internal.h"

#include <stdlib.h>
#include <string.h>

enum { ST_WARNING = 1, ST_ERROR = 2 };
/* Client channels per connection: a few per instance driven is plenty. */
#define FOX_MAX_CLIENT_CHANNELS 64

typedef struct client_chan {
    uint32_t id;
    gw_iid iid;
} client_chan;

struct gw_fox_clients {
    client_chan chans[FOX_MAX_CLIENT_CHANNELS];
    unsigned n;
};

static client_chan *find(gw_fox_clients *cl, uint32_t id)
{
    for (unsigned i = 0; cl && i < cl->n; i++)
        if (cl->chans[i].id == id)
            return &cl->chans[i];
    return NULL;
}

static int uses_instance(const gw_fox_clients *cl, gw_iid iid)
{
    for (unsigned i = 0; cl && i < cl->n; i++)
        if (cl->chans[i].iid == iid)
            return 1;
    return 0;
}

/* "/fieldsim/<decimal id>/command" -> id, else 0. */
static gw_iid command_topic(const char *topic)
{
    static const char pre[] = "/fieldsim/", post[] = "/command";
    if (!topic || strncmp(topic, pre, sizeof pre - 1) != 0)
        return 0;
    const char *d = topic + sizeof pre - 1;
    size_t n = strspn(d, "0123456789");
    if (n == 0 || n > 20 || strcmp(d + n, post) != 0)
        return 0;
    char digits[24];
    memcpy(digits, d, n);
    digits[n] = 0;
    return strtoull(digits, NULL, 10);
}

/* Take the lease of iid for c's session (take_control without force). */
static int take(gw_conn *c, gw_iid iid, gw_error *e)
{
    fs_gateway *gw = c->gw;
    gw_session *s = c->s;
    if (gw_session_lease(s, iid))
        return 0;
    if (s->n_leases == GW_MAX_LEASES)
        return gw_fail(e, GW_E_LIMIT, "a session holds at most %d leases", GW_MAX_LEASES);
    if (gw_async_blocks(gw, iid, NULL))
        return gw_fail(e, GW_E_BAD_REQUEST,
                       "instance %llu runs on another server: command it over fieldsim.v1",
                       (unsigned long long)iid);
    gw_inst *in = gw_inst_get(gw, iid, e);
    if (!in)
        return -1;
    unsigned char *cmd = calloc(1, in->model->command_size + 1);
    if (!cmd) {
        gw_inst_release(gw, in);
        return gw_fail(e, GW_E_INTERNAL, "out of memory");
    }
    if (gw->be.ops->take_lease(gw->be.impl, iid, s->num, 0, e) != 0) {
        free(cmd);
        gw_inst_release(gw, in);
        return -1;
    }
    gw_session_add_lease(gw, s, in, cmd);
    return 0;
}

static void advertise_one(gw_conn *c, gw_fox_clients *cl, const json_t *o)
{
    const json_t *jid = json_object_get(o, "id");
    const char *topic = json_string_value(json_object_get(o, "topic"));
    const char *enc = json_string_value(json_object_get(o, "encoding"));
    if (!json_is_integer(jid) || json_integer_value(jid) < 0 ||
        json_integer_value(jid) > UINT32_MAX || !topic || !enc) {
        gw_fox_status(c, ST_ERROR,
                      "advertise: each channel needs an id (u32), a topic and an "
                      "encoding");
        return;
    }
    uint32_t id = (uint32_t)json_integer_value(jid);
    gw_iid iid = command_topic(topic);
    if (find(cl, id)) {
        gw_fox_status(c, ST_ERROR, "advertise: client channel %u is in use", id);
        return;
    }
    if (!iid) {
        gw_fox_status(c, ST_ERROR,
                      "advertise: %.80s: only /fieldsim/<instance>/command topics "
                      "take messages",
                      topic);
        return;
    }
    if (strcmp(enc, "json") != 0) {
        gw_fox_status(c, ST_ERROR, "advertise: encoding %.40s: only json is supported", enc);
        return;
    }
    if (c->s->role < GW_ROLE_OPERATOR) {
        gw_fox_status(c, ST_ERROR, "advertise: commands need the operator role (you are %s)",
                      gw_role_name(c->s->role));
        return;
    }
    if (cl->n == FOX_MAX_CLIENT_CHANNELS) {
        gw_fox_status(c, ST_ERROR, "advertise: at most %d client channels",
                      FOX_MAX_CLIENT_CHANNELS);
        return;
    }
    gw_error e = {0};
    if (take(c, iid, &e) != 0) {
        gw_fox_status(c, ST_ERROR, "advertise: %s: %s", topic, e.message);
        return;
    }
    cl->chans[cl->n++] = (client_chan){id, iid};
}

void gw_fox_client_advertise(gw_conn *c, gw_fox_clients **cl, const json_t *msg)
{
    const json_t *chans = json_object_get(msg, "channels");
    if (!json_is_array(chans)) {
        gw_fox_status(c, ST_ERROR, "advertise: \"channels\" must be an array");
        return;
    }
    if (!*cl && !(*cl = calloc(1, sizeof **cl))) {
        gw_fox_status(c, ST_ERROR, "advertise: out of memory");
        return;
    }
    size_t i;
    const json_t *o;
    json_array_foreach(chans, i, o) advertise_one(c, *cl, o);
}

void gw_fox_client_unadvertise(gw_conn *c, gw_fox_clients **cl, const json_t *msg)
{
    const json_t *ids = json_object_get(msg, "channelIds");
    if (!json_is_array(ids)) {
        gw_fox_status(c, ST_ERROR, "unadvertise: \"channelIds\" must be an array");
        return;
    }
    size_t i;
    const json_t *v;
    json_array_foreach(ids, i, v)
    {
        json_int_t n = json_is_integer(v) ? json_integer_value(v) : -1;
        client_chan *ch = n >= 0 && n <= UINT32_MAX ? find(*cl, (uint32_t)n) : NULL;
        if (!ch) {
            gw_fox_status(c, ST_WARNING, "unadvertise: no such client channel");
            continue;
        }
        gw_iid iid = ch->iid;
        *ch = (*cl)->chans[--(*cl)->n];
        gw_lease *l = gw_session_lease(c->s, iid);
        if (l && !uses_instance(*cl, iid)) /* the last channel on it: release */
            gw_session_drop_lease(c->gw, c->s, l, 1);
    }
}

void gw_fox_client_data(gw_conn *c, gw_fox_clients *cl, const unsigned char *data, size_t len)
{
    fs_gateway *gw = c->gw;
    if (len < 5) {
        gw_fox_status(c, ST_ERROR, "client message data: a frame is opcode, channel id, payload");
        return;
    }
    uint32_t id = (uint32_t)data[1] | (uint32_t)data[2] << 8 | (uint32_t)data[3] << 16 |
                  (uint32_t)data[4] << 24;
    client_chan *ch = find(cl, id);
    if (!ch) {
        gw_fox_status(c, ST_ERROR, "client message data: channel %u is not advertised", id);
        return;
    }
    gw_lease *l = gw_session_lease(c->s, ch->iid);
    if (!l) {
        gw_fox_status(c, ST_ERROR, "client message data: instance %llu is no longer yours",
                      (unsigned long long)ch->iid);
        return;
    }
    json_error_t je;
    json_t *msg = json_loadb((const char *)data + 5, len - 5, JSON_REJECT_DUPLICATES, &je);
    const json_t *fields = json_object_get(msg, "fields"), *events = json_object_get(msg, "events");
    gw_error e = {0};
    const fs_model *m = l->inst->model;
    if (!json_is_object(msg) || (fields && !json_is_object(fields)) ||
        (events && !json_is_array(events))) {
        gw_fox_status(c, ST_ERROR,
                      "client message data: the payload must be a JSON object "
                      "{\"fields\": {...}, \"events\": [...]}");
    } else if (gw_decode_command(m->command_fields, m->n_command_fields, m->command_size, fields,
                                 events, l->cmd, &e) != 0 ||
               gw->be.ops->command(gw->be.impl, ch->iid, m, c->s->num, l->seq + 1, l->cmd, &e) !=
                   0) {
        gw_fox_status(c, ST_ERROR, "client message data: %s", e.message);
    } else {
        l->seq++;
        l->inst->lat_seq = l->seq;
        l->inst->lat_t0 = gw_now();
        gw->m.commands++;
    }
    json_decref(msg);
}

void gw_fox_clients_free(gw_fox_clients *cl)
{
    free(cl);
}
