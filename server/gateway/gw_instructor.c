/* gw_instructor.c — the instructor's ops over fieldsim.v1 (docs/protocol.md,
 * "Instructor"), all admin:
 *   fault     inject or clear a fault the machine's model represents
 *             (model.h fault table; applied at a step boundary and
 *             recorded, engine.h fs_engine_fault);
 *   freeze    pause a trainee's instance so that nobody resumes, steps or
 *             lock-steps it until unfreeze (a plain pause an operator's
 *             lock-step controller could step on; a freeze holds);
 *   unfreeze  resume it;
 *   report    the HTML report (server/training/report.h) of an exercise run
 *             recorded in the recording directory, scored from the
 *             recording and the exercise file beside it.
 * Each fault and freeze is told, as an event, to every session that
 * subscribes to or holds the instance (the trainee's station) and to every
 * admin. list_models names each machine's faults (gw_describe_faults).
 *
 * Service thread, except the report itself: it re-simulates the recorded
 * run (the offline score), about 0.3 s per minute of a forwarder run at
 * 1 kHz, so it runs on the gateway's request thread (gw_async.c) while the
 * service thread goes on serving every other client. */
#ifndef _GNU_SOURCE
#define _GNU_SOURCE /* open_memstream */
#endif
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gw_internal.h"
#include "recorder.h"
#include "report.h"
#include "run.h"

json_t *gw_describe_faults(const fs_model *m)
{
    json_t *a = json_array();
    for (unsigned i = 0; i < m->n_fault_kinds; i++) {
        const fs_fault_kind *k = &m->fault_kinds[i];
        json_t *t = json_array();
        for (unsigned j = 0; j < k->n_targets; j++)
            json_array_append_new(t, json_string(k->targets[j]));
        json_array_append_new(a, json_pack("{s:s, s:o, s:f, s:f, s:s, s:s}", "name", k->name,
                                           "targets", t, "min", k->lo, "max", k->hi, "unit",
                                           k->unit, "doc", k->doc));
    }
    return a;
}

/* To the instance's subscribers and lease holders and to every admin. */
static void tell(fs_gateway *gw, gw_iid iid, json_t *ev)
{
    for (gw_session *s = gw->sessions; s; s = s->next) {
        if (!s->conn || s->conn->fox)
            continue;
        if (s->role == GW_ROLE_ADMIN || gw_session_sub(s, iid) || gw_session_lease(s, iid))
            gw_conn_send(s->conn, json_incref(ev));
    }
    json_decref(ev);
}

static int frozen_index(fs_gateway *gw, gw_iid iid)
{
    for (unsigned i = 0; i < gw->n_frozen; i++)
        if (gw->frozen[i] == iid)
            return (int)i;
    return -1;
}

static void unfreeze_at(fs_gateway *gw, int i)
{
    gw->frozen[i] = gw->frozen[--gw->n_frozen];
}

int gw_frozen_refuses(gw_conn *c, const gw_request *r, gw_error *e)
{
    if (r->op != GW_OP_RESUME && r->op != GW_OP_STEP && r->op != GW_OP_LOCK_STEP)
        return 0;
    int i = frozen_index(c->gw, r->iid);
    if (i < 0)
        return 0;
    if (!c->gw->be.ops->model_of(c->gw->be.impl, r->iid)) { /* gone: forget it */
        unfreeze_at(c->gw, i);
        return 0;
    }
    return gw_fail(e, GW_E_BAD_REQUEST,
                   "instance \"%.40s\" is frozen by an instructor "
                   "(unfreeze resumes it)",
                   r->instance);
}

static int op_fault(gw_conn *c, const gw_request *r, gw_error *e)
{
    fs_gateway *gw = c->gw;
    const fs_model *m = gw->be.ops->model_of(gw->be.impl, r->iid);
    if (!m)
        return gw_fail(e, GW_E_NOT_FOUND, "no instance \"%.40s\"", r->instance);
    if (!gw->be.ops->fault)
        return gw_fail(e, GW_E_UNSUPPORTED, "faults reach only this server's own instances");
    int k = fs_fault_kind_find(m, r->fault);
    if (k < 0)
        return gw_fail(e, GW_E_BAD_REQUEST, "a %s has no fault \"%.40s\" (list_models names them)",
                       m->name, r->fault);
    const fs_fault_kind *kind = &m->fault_kinds[k];
    fs_fault f = {.kind = (uint32_t)k, .target = kind->n_targets};
    for (unsigned i = 0; i < kind->n_targets; i++)
        if (strcmp(kind->targets[i], r->target) == 0)
            f.target = i;
    if (f.target == kind->n_targets)
        return gw_fail(e, GW_E_BAD_REQUEST, "fault \"%s\" has no target \"%.40s\"", kind->name,
                       r->target);
    f.clear = r->action && strcmp(r->action, "clear") == 0;
    if (kind->lo == kind->hi || f.clear)
        f.value = kind->lo;
    else if (!json_object_get(r->root, "value"))
        return gw_fail(e, GW_E_BAD_REQUEST, "fault \"%s\" needs a \"value\" in [%g, %g]",
                       kind->name, kind->lo, kind->hi);
    else
        f.value = r->value;
    const char *why;
    if (fs_fault_check(m, &f, &why) != 0)
        return gw_fail(e, GW_E_BAD_REQUEST, "%s: \"value\" must be in [%g, %g]", why, kind->lo,
                       kind->hi);
    if (gw->be.ops->fault(gw->be.impl, r->iid, &f, e) != 0)
        return -1;
    const char *action = f.clear ? "clear" : "inject";
    gw_conn_reply(c, r,
                  json_pack("{s:s, s:s, s:s, s:s, s:f}", "instance", r->instance, "fault",
                            kind->name, "target", kind->targets[f.target], "action", action,
                            "value", f.value));
    tell(gw, r->iid,
         json_pack("{s:s, s:s, s:s, s:s, s:s, s:s, s:f, s:s}", "type", "event", "event", "fault",
                   "instance", r->instance, "fault", kind->name, "target", kind->targets[f.target],
                   "action", action, "value", f.value, "by", c->s->name));
    return 0;
}

static int op_freeze(gw_conn *c, const gw_request *r, gw_error *e)
{
    fs_gateway *gw = c->gw;
    if (!gw->be.ops->model_of(gw->be.impl, r->iid))
        return gw_fail(e, GW_E_NOT_FOUND, "no instance \"%.40s\"", r->instance);
    if (gw_async_blocks(gw, r->iid, NULL))
        return gw_fail(e, GW_E_UNSUPPORTED, "freeze reaches only this server's own instances");
    int i = frozen_index(gw, r->iid);
    const int freeze = r->op == GW_OP_FREEZE;
    if (freeze && i < 0) {
        if (gw->n_frozen == GW_MAX_FROZEN) /* drop the ones that are gone */
            for (int k = (int)gw->n_frozen - 1; k >= 0; k--)
                if (!gw->be.ops->model_of(gw->be.impl, gw->frozen[k]))
                    unfreeze_at(gw, k);
        if (gw->n_frozen == GW_MAX_FROZEN)
            return gw_fail(e, GW_E_LIMIT, "%d instances are frozen", GW_MAX_FROZEN);
    }
    if (gw->be.ops->time_control(gw->be.impl, r->iid, freeze ? GW_TIME_PAUSE : GW_TIME_RESUME, 0,
                                 e) != 0)
        return -1;
    if (freeze && i < 0)
        gw->frozen[gw->n_frozen++] = r->iid;
    else if (!freeze && i >= 0)
        unfreeze_at(gw, i);
    gw_conn_reply(c, r, json_pack("{s:s, s:b}", "instance", r->instance, "frozen", freeze));
    tell(gw, r->iid,
         json_pack("{s:s, s:s, s:s, s:s}", "type", "event", "event", freeze ? "frozen" : "unfrozen",
                   "instance", r->instance, "by", c->s->name));
    atomic_store(&gw->dir_dirty, 1); /* its status changed */
    return 0;
}

int gw_instructor_report(const char *path, const char *name, json_t **reply, gw_error *e)
{
    char expath[760], err[256] = "";
    snprintf(expath, sizeof expath, "%s.exercise.json", path);
    fs_exercise ex;
    if (fs_exercise_load(expath, &ex, err, sizeof err) != 0)
        return gw_fail(e, GW_E_NOT_FOUND, "no exercise run \"%.100s\" (%.100s)", name, err);
    fs_scorer *s = malloc(sizeof *s);
    fs_score_log *log = malloc(sizeof *log);
    fs_score_series series = {0};
    char *html = NULL;
    size_t len = 0;
    int rc = -1;
    if (!s || !log) {
        gw_fail(e, GW_E_INTERNAL, "out of memory");
    } else if (fs_score_recording(path, 0, &ex, s, log, &series, 0.1, err, sizeof err) != 0) {
        gw_fail(e, GW_E_BAD_REQUEST, "%.150s", err);
    } else {
        FILE *f = open_memstream(&html, &len);
        if (!f || fs_report_html(f, s, log, &series, NULL, name) != 0 || fclose(f) != 0)
            gw_fail(e, GW_E_INTERNAL, "cannot build the report");
        else
            rc = 0;
    }
    if (rc == 0) {
        *reply = json_pack("{s:s, s:f, s:s%}", "name", name, "score", s->score, "html", html, len);
        if (!*reply)
            rc = gw_fail(e, GW_E_INTERNAL, "out of memory");
    }
    free(html);
    fs_score_series_free(&series);
    free(s);
    free(log);
    fs_exercise_free(&ex);
    return rc;
}

/* On the request thread (gw_async.c): a report re-simulates the run, and
 * the service thread must go on serving every other client meanwhile. */
static int op_report(gw_conn *c, gw_request *r, gw_error *e)
{
    fs_gateway *gw = c->gw;
    if (!gw->recorder)
        return gw_fail(e, GW_E_UNSUPPORTED, "reports need this server's recording directory");
    char path[700];
    snprintf(path, sizeof path, "%s/%s", fs_recorder_dir(gw->recorder), r->name);
    if (!gw->async.running) { /* a gateway without its request thread (the fuzzer's) */
        json_t *reply = NULL;
        if (gw_instructor_report(path, r->name, &reply, e) != 0)
            return -1;
        gw_conn_reply(c, r, reply);
        return 0;
    }
    gw_job *j = gw_job_new(GW_JOB_REPORT, 0, c->s->num);
    if (!j || !(j->path = strdup(path))) {
        free(j);
        return gw_fail(e, GW_E_INTERNAL, "out of memory");
    }
    j->req = *r;
    r->root = NULL; /* the job frees it (r->name points into it) */
    gw_async_submit(gw, c, j);
    return 0;
}

int gw_op_instructor(gw_conn *c, gw_request *r, gw_error *e)
{
    switch (r->op) {
    case GW_OP_FAULT:
        return op_fault(c, r, e);
    case GW_OP_FREEZE:
    case GW_OP_UNFREEZE:
        return op_freeze(c, r, e);
    default:
        return op_report(c, r, e);
    }
}
