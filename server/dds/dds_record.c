/* dds_record.c — OP_RECORD_START / OP_RECORD_STOP: an admin starts or stops
 * an MCAP recording of one of this server's instances over DDS, as the
 * WebSocket record op does (server/gateway/gw_record.c, docs/protocol.md):
 * files go only into the recorder's directory, under a plain *.mcap name the
 * request may choose, never a path. The role check (admin only) is
 * role_allows in dds_requests.c.
 *
 * Runs on the DDS service thread: starting attaches the engine's recording
 * tap (one worker pass) and creates the file; stopping waits for the writer
 * thread to complete the file (one writer period, ~10 ms), bounded like the
 * engine's own control calls. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "dds_server_int.h"
#include "recorder.h"

void fs_dds_server_set_recorder(fs_dds_server *s, struct fs_recorder *recorder)
{
    if (s)
        atomic_store(&s->recorder, recorder);
}

/* A recording's file name from the network: 6..100 characters of letters,
 * digits, '-', '_', '.', not starting with '.', ending in ".mcap" (the
 * gateway's rule, gw_proto.c). */
static bool plain_mcap_name(const char *name)
{
    size_t n = strlen(name);
    if (n < 6 || n > 100 || strcmp(name + n - 5, ".mcap") != 0 || name[0] == '.')
        return false;
    for (const char *p = name; *p; p++)
        if (!((*p >= 'a' && *p <= 'z') || (*p >= 'A' && *p <= 'Z') || (*p >= '0' && *p <= '9') ||
              *p == '-' || *p == '_' || *p == '.'))
            return false;
    return true;
}

static fieldsim_Status recorder_status(int rc)
{
    switch (rc) {
    case FS_ENOINST:
        return fieldsim_STATUS_UNKNOWN_INSTANCE;
    case FS_ESTATE:
    case FS_EINVAL:
        return fieldsim_STATUS_BAD_REQUEST;
    default:
        return fieldsim_STATUS_INTERNAL;
    }
}

/* The highest state rate a request may ask for: above a step rate it is
 * every step anyway. */
#define STATE_HZ_MAX 1e6

fieldsim_Status fs_dds_record_op(fs_dds_server *s, const fieldsim_Request *q, fieldsim_Reply *r,
                                 char *path, size_t path_len, char *rec_error, size_t rec_error_len,
                                 char *why, size_t whylen)
{
    path[0] = rec_error[0] = '\0';
    struct fs_recorder *recorder = atomic_load(&s->recorder);
    if (!recorder) {
        snprintf(why, whylen, "recording is not available on this server (record.enabled)");
        return fieldsim_STATUS_BAD_REQUEST;
    }
    fs_instance_id id = FS_DDS_GID_LOCAL(q->instance);
    fs_instance_info ii;
    if (fs_engine_instance_info(s->engine, id, &ii) != FS_OK) {
        snprintf(why, whylen, "no such instance on this server");
        return fieldsim_STATUS_UNKNOWN_INSTANCE;
    }
    if (q->op == fieldsim_OP_RECORD_START) {
        char name[sizeof q->record_name];
        snprintf(name, sizeof name, "%s", q->record_name); /* a peer's may lack its NUL */
        if (name[0] && !plain_mcap_name(name)) {
            snprintf(why, whylen,
                     "record_name must be a plain file name ending in .mcap (letters, digits, "
                     "'-', '_', '.')");
            return fieldsim_STATUS_BAD_REQUEST;
        }
        const double hz = q->record_state_hz;
        if (!(isfinite(hz) && hz <= STATE_HZ_MAX)) {
            snprintf(why, whylen,
                     "record_state_hz must be finite and at most 1e6 (0 = every "
                     "step, < 0 = the server's default)");
            return fieldsim_STATUS_BAD_REQUEST;
        }
        char file[700];
        if (name[0])
            snprintf(file, sizeof file, "%s/%s", fs_recorder_dir(recorder), name);
        uint32_t rec = 0;
        int rc = fs_recorder_start(recorder, &id, 1, name[0] ? file : NULL, hz < 0 ? -1.0 : hz,
                                   &rec, path, path_len, why, whylen);
        if (rc != FS_OK)
            return recorder_status(rc);
        r->recording = rec;
        return fieldsim_STATUS_OK;
    }
    uint32_t rec = fs_recorder_find(recorder, id);
    fs_recording_info info;
    if (!rec || fs_recorder_stop(recorder, rec, &info) != FS_OK) {
        snprintf(why, whylen, "instance is not being recorded");
        return fieldsim_STATUS_BAD_REQUEST;
    }
    r->recording = rec;
    snprintf(path, path_len, "%s", info.path);
    snprintf(rec_error, rec_error_len, "%s", info.error);
    r->record_messages = info.messages;
    r->record_bytes = info.bytes;
    r->record_dropped = info.dropped;
    return fieldsim_STATUS_OK;
}
