/* gw_exercise.c — live exercises over fieldsim.v1 (docs/protocol.md,
 * "Exercises"): exercise_start, exercise_stop, exercise_list (admin) over
 * this process's live exercise service (server/training/live.h); the
 * station a session names in hello; and the service's events, routed to
 * the trainee's station and to every admin.
 *
 * A station is a name for a trainee's seat: what the session gave as
 * "station" in hello, else its token's name ("local" in local mode). An
 * exercise started for a station hands its lease to the one session of
 * that name that is connected with at least the operator role.
 *
 * Service thread only (the ops, the hello hook, the poll); the live
 * service's calls are short (its mutex is held for one scoring pass;
 * exercise_stop completes the recording, ~10 ms, as the record op does). */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gw_internal.h"
#include "live.h"

static void live_notify(void *ctx)
{
    fs_gateway *gw = ctx;
    if (!atomic_exchange(&gw->wake_pending, 1))
        gw_wake(gw);
}

void fs_gateway_set_exercises(fs_gateway *gw, struct fs_live *live)
{
    if (!gw)
        return;
    gw->live = live;
    if (live)
        fs_live_set_notify(live, live_notify, gw);
}

void gw_exercise_hello(gw_session *s, const gw_request *r, json_t *reply)
{
    if (r->station)
        snprintf(s->station, sizeof s->station, "%s", r->station);
    else if (!s->station[0])
        snprintf(s->station, sizeof s->station, "%s", s->name);
    json_object_set_new(reply, "station", json_string(s->station));
}

/* The one connected session of that station that may command. */
static gw_session *station_session(fs_gateway *gw, const char *station, gw_error *e)
{
    gw_session *found = NULL;
    unsigned n = 0;
    for (gw_session *s = gw->sessions; s; s = s->next)
        if (s->conn && !s->conn->fox && s->role >= GW_ROLE_OPERATOR &&
            strcmp(s->station, station) == 0) {
            found = s;
            n++;
        }
    if (n == 0) {
        gw_fail(e, GW_E_NOT_FOUND, "no station \"%s\" is connected (with the operator role)",
                station);
        return NULL;
    }
    if (n > 1) {
        gw_fail(e, GW_E_BAD_REQUEST, "%u connected sessions call themselves station \"%s\"", n,
                station);
        return NULL;
    }
    if (found->n_leases == GW_MAX_LEASES) {
        gw_fail(e, GW_E_LIMIT, "station \"%s\" holds %d leases already", station, GW_MAX_LEASES);
        return NULL;
    }
    return found;
}

static json_t *load_exercise(fs_gateway *gw, const json_t *ex, gw_error *e)
{
    if (json_is_object(ex))
        return json_incref((json_t *)ex);
    char path[700], why[200];
    if (fs_live_exercise_path(gw->live, json_string_value(ex), path, sizeof path, why,
                              sizeof why) != 0) {
        gw_fail(e, GW_E_BAD_REQUEST, "%.180s", why);
        return NULL;
    }
    json_error_t jerr;
    json_t *doc = json_load_file(path, JSON_REJECT_DUPLICATES, &jerr);
    if (!doc) {
        if (jerr.line < 0 || jerr.position == 0)
            gw_fail(e, GW_E_NOT_FOUND, "no exercise \"%.64s\" on this server",
                    json_string_value(ex));
        else
            gw_fail(e, GW_E_BAD_REQUEST, "exercise \"%.64s\": line %d column %d: %.100s",
                    json_string_value(ex), jerr.line, jerr.column, jerr.text);
    }
    return doc;
}

/* The trainee's session takes the lease of the new instance; its command
 * starts at the exercise's start command. */
static int hand_over(fs_gateway *gw, gw_session *s, const fs_live_started *st, gw_error *e)
{
    gw_inst *in = gw_inst_get(gw, st->instance, e);
    if (!in)
        return -1;
    unsigned char *cmd = calloc(1, in->model->command_size + 1);
    if (!cmd) {
        gw_inst_release(gw, in);
        return gw_fail(e, GW_E_INTERNAL, "out of memory");
    }
    if (gw->be.ops->take_lease(gw->be.impl, st->instance, s->num, 1, e) != 0) {
        free(cmd);
        gw_inst_release(gw, in);
        return -1;
    }
    gw_session_add_lease(gw, s, in, cmd);
    memcpy(cmd, st->command, st->command_size);
    return 0;
}

static int op_start(gw_conn *c, const gw_request *r, gw_error *e)
{
    fs_gateway *gw = c->gw;
    gw_session *trainee = NULL;
    if (r->station && !(trainee = station_session(gw, r->station, e)))
        return -1;
    json_t *doc = load_exercise(gw, r->exercise, e);
    if (!doc)
        return -1;
    fs_live_started *st = malloc(sizeof *st);
    if (!st) {
        json_decref(doc);
        return gw_fail(e, GW_E_INTERNAL, "out of memory");
    }
    char why[400];
    int bad = 0;
    int rc = fs_live_start(gw->live, doc, r->station, st, &bad, why, sizeof why);
    json_decref(doc);
    if (rc != 0) {
        free(st);
        return gw_fail(e, bad ? GW_E_BAD_REQUEST : GW_E_BACKEND, "%.300s", why);
    }
    if (trainee && hand_over(gw, trainee, st, e) != 0) {
        fs_live_stop(gw->live, st->instance, NULL);
        gw->be.ops->destroy(gw->be.impl, st->instance, NULL);
        free(st);
        return -1;
    }
    fs_live_go(gw->live, st->instance);
    atomic_store(&gw->dir_dirty, 1);
    char id[16];
    snprintf(id, sizeof id, "%u", st->instance);
    gw_conn_reply(c, r,
                  json_pack("{s:s, s:s, s:s, s:o, s:s}", "instance", id, "exercise", st->exercise,
                            "machine", st->machine, "station",
                            r->station ? json_string(r->station) : json_null(), "recording",
                            st->recording));
    free(st);
    return 0;
}

int gw_op_exercise(gw_conn *c, const gw_request *r, gw_error *e)
{
    fs_gateway *gw = c->gw;
    if (!gw->live)
        return gw_fail(e, GW_E_UNSUPPORTED,
                       "live exercises are not available on this gateway (no local engine "
                       "and recorder)");
    switch (r->op) {
    case GW_OP_EXERCISE_START:
        return op_start(c, r, e);
    case GW_OP_EXERCISE_STOP: {
        fs_instance_id id = r->iid <= UINT32_MAX ? (fs_instance_id)r->iid : 0;
        json_t *result = NULL;
        if (!id || fs_live_stop(gw->live, id, &result) != FS_OK)
            return gw_fail(e, GW_E_NOT_FOUND, "no exercise runs on instance \"%.40s\"",
                           r->instance);
        gw_conn_reply(c, r,
                      json_pack("{s:s, s:o}", "instance", r->instance, "result",
                                result ? result : json_null()));
        return 0;
    }
    default:
        gw_conn_reply(c, r, json_pack("{s:o}", "exercises", fs_live_list(gw->live)));
        return 0;
    }
}

/* exercise_end: the service has released the engine lease; the trainee's
 * session lets go of its side without telling the backend again. */
static void end_leases(fs_gateway *gw, const char *instance)
{
    char *end;
    unsigned long long iid = strtoull(instance, &end, 10);
    if (*end || iid == 0)
        return;
    for (gw_session *s = gw->sessions; s; s = s->next) {
        gw_lease *l = gw_session_lease(s, (gw_iid)iid);
        if (l)
            gw_session_drop_lease(gw, s, l, 0);
    }
}

void gw_exercise_poll(fs_gateway *gw)
{
    if (!gw->live)
        return;
    json_t *events = fs_live_take_events(gw->live);
    if (!events)
        return;
    size_t i;
    json_t *ev;
    json_array_foreach(events, i, ev)
    {
        const char *station = json_string_value(json_object_get(ev, "station"));
        for (gw_session *s = gw->sessions; s; s = s->next) {
            if (!s->conn || s->conn->fox)
                continue;
            if (s->role == GW_ROLE_ADMIN || (station && strcmp(s->station, station) == 0))
                gw_conn_send(s->conn, json_incref(ev));
        }
        const char *kind = json_string_value(json_object_get(ev, "event"));
        if (kind && strcmp(kind, "exercise_end") == 0) {
            end_leases(gw, json_string_value(json_object_get(ev, "instance")));
            atomic_store(&gw->dir_dirty, 1);
        }
    }
    json_decref(events);
}
