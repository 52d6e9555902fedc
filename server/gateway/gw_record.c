/* gw_record.c — the record op: an admin starts or stops an MCAP recording
 * of one of this process's engine instances (server/record/recorder.h).
 * Files go only into the recorder's directory, under a name the request
 * may choose (checked in gw_proto.c: a plain *.mcap name, never a path).
 *
 * Runs on the service thread: starting attaches the engine's recording tap
 * (one worker pass) and creates the file; stopping waits for the writer
 * thread to complete the file (one writer period, ~10 ms). Both are short
 * and bounded, like the engine's own control calls. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "catalog.h"
#include "gw_internal.h"
#include "recorder.h"

void fs_gateway_set_recorder(fs_gateway *gw, struct fs_recorder *recorder)
{
    if (gw)
        gw->recorder = recorder;
}

static int recorder_error(gw_error *e, int rc, const char *why)
{
    switch (rc) {
    case FS_ENOINST:
        return gw_fail(e, GW_E_NOT_FOUND, "%.150s", why);
    case FS_ESTATE:
    case FS_EINVAL:
        return gw_fail(e, GW_E_BAD_REQUEST, "%.150s", why);
    default:
        return gw_fail(e, GW_E_BACKEND, "recording: %.150s", why);
    }
}

int gw_op_record(gw_conn *c, const gw_request *r, gw_error *e)
{
    fs_gateway *gw = c->gw;
    if (!gw->recorder)
        return gw_fail(e, GW_E_UNSUPPORTED, "recording is not available on this gateway");
    /* This process's engine instances have ids below 2^32 (gw_backend.h). */
    fs_instance_id id = r->iid <= UINT32_MAX ? (fs_instance_id)r->iid : 0;
    if (!id || !gw->be.ops->model_of(gw->be.impl, r->iid))
        return gw_fail(e, GW_E_NOT_FOUND,
                       "no instance \"%.40s\" of this server (recording is per server)",
                       r->instance);
    char why[200];
    fs_recording_info info;
    if (strcmp(r->action, "start") == 0) {
        char path[600];
        if (r->name)
            snprintf(path, sizeof path, "%s/%s", fs_recorder_dir(gw->recorder), r->name);
        uint32_t rec = 0;
        char used[600] = "";
        int rc = fs_recorder_start(gw->recorder, &id, 1, r->name ? path : NULL, r->state_hz, &rec,
                                   used, sizeof used, why, sizeof why);
        if (rc != FS_OK)
            return recorder_error(e, rc, why);
        gw_conn_reply(c, r,
                      json_pack("{s:s,s:s,s:i,s:s}", "instance", r->instance, "action", "start",
                                "recording", (json_int_t)rec, "path", used));
        return 0;
    }
    uint32_t rec = fs_recorder_find(gw->recorder, id);
    if (!rec)
        return gw_fail(e, GW_E_NOT_FOUND, "instance \"%.40s\" is not being recorded", r->instance);
    if (fs_recorder_stop(gw->recorder, rec, &info) != FS_OK)
        return gw_fail(e, GW_E_NOT_FOUND, "instance \"%.40s\" is not being recorded", r->instance);
    gw_conn_reply(c, r,
                  json_pack("{s:s,s:s,s:i,s:s,s:I,s:I,s:I,s:s}", "instance", r->instance, "action",
                            "stop", "recording", (json_int_t)rec, "path", info.path, "messages",
                            (json_int_t)info.messages, "bytes", (json_int_t)info.bytes, "dropped",
                            (json_int_t)info.dropped, "error", info.error));
    return 0;
}

/* replay: play a recording of the recording directory into a new instance
 * (observable like any other; the replay holds its lease); replay_seek:
 * jump to a recorded step. */
int gw_op_replay(gw_conn *c, const gw_request *r, gw_error *e)
{
    fs_gateway *gw = c->gw;
    if (!gw->recorder)
        return gw_fail(e, GW_E_UNSUPPORTED, "replay is not available on this gateway");
    char why[200] = "";
    if (r->op == GW_OP_REPLAY) {
        fs_instance_id id = 0;
        int rc = fs_recorder_replay(gw->recorder, r->name, r->source, r->rtf, fs_catalog_find, &id,
                                    why, sizeof why);
        if (rc != FS_OK)
            return rc == FS_EFULL ? gw_fail(e, GW_E_LIMIT, "%.150s", why)
                                  : gw_fail(e, GW_E_BAD_REQUEST, "%.150s", why);
        char text[24];
        snprintf(text, sizeof text, "%u", id);
        atomic_store(&gw->dir_dirty, 1);
        gw_conn_reply(c, r,
                      json_pack("{s:s,s:s,s:f}", "instance", text, "name", r->name, "rtf", r->rtf));
        return 0;
    }
    fs_instance_id id = r->iid <= UINT32_MAX ? (fs_instance_id)r->iid : 0;
    int rc = fs_recorder_replay_seek(gw->recorder, id, r->step, why, sizeof why);
    if (rc == FS_ENOINST)
        return gw_fail(e, GW_E_NOT_FOUND, "%.150s", why);
    if (rc != FS_OK)
        return gw_fail(e, GW_E_BAD_REQUEST, "%.150s", why);
    gw_conn_reply(c, r,
                  json_pack("{s:s,s:I}", "instance", r->instance, "step", (json_int_t)r->step));
    return 0;
}
