/* dds_directory.c — InstanceInfo and ServerInfo of the DDS adapter, written
 * by the service thread. The directory mirrors fs_engine_list(): so
 * instances created by any transport (gateway, config) are listed too. */
#include "dds_server_int.h"
#include "fs_version.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define OVERRIDES_MAX 4096

static void fill_info(fs_dds_server *s, const fs_instance_info *ii, fieldsim_InstanceInfo *out,
                      char *controller_buf, char *overrides_buf)
{
    memset(out, 0, sizeof *out);
    out->instance = FS_DDS_GID(s->server_id, ii->id);
    out->server_id = s->server_id;
    snprintf(out->machine, sizeof out->machine, "%s", ii->model->name);
    out->dt = ii->dt;
    out->rate = ii->rtf;
    out->publish_hz = ii->publish_hz;
    out->paused = ii->status == FS_STATUS_PAUSED;
    out->lockstep = ii->lockstep != 0;
    fs_dds_client_name(s, ii->lease_holder, controller_buf, 64);
    memcpy(out->controller, controller_buf, sizeof out->controller - 1);
    out->controller[sizeof out->controller - 1] = '\0';
    out->step = ii->step;
    out->sim_time = ii->sim_time;
    out->late_steps = ii->late_steps;
    out->worst_late = ii->worst_lateness_s;
    out->commands_ignored = ii->commands_rejected;
    fs_dds_overrides_get(s, ii->id, overrides_buf, OVERRIDES_MAX);
    out->overrides = overrides_buf;
    if (ii->hold_reason != FS_HOLD_NONE) {
        snprintf(out->hold_reason, sizeof out->hold_reason, "%s",
                 fs_hold_reason_name(ii->hold_reason));
        out->held_since = ii->held_since;
    }
}

static bool changed(const fs_dds_published *p, const fs_instance_info *ii)
{
    return p->status != ii->status || p->lockstep != ii->lockstep || p->rtf != ii->rtf ||
           p->publish_hz != ii->publish_hz || p->holder != ii->lease_holder ||
           p->hold_reason != ii->hold_reason ||
           (ii->hold_reason != FS_HOLD_NONE && p->held_since != ii->held_since);
}

static void dispose_gid(fs_dds_server *s, fs_instance_id id)
{
    fieldsim_InstanceInfo key;
    memset(&key, 0, sizeof key);
    key.instance = FS_DDS_GID(s->server_id, id);
    key.overrides = "";
    /* Then let go of the key: this writer is transient-local, and a key it
     * still has registered keeps its last (dispose) sample in the writer's
     * history and an instance in every reader for the life of the server,
     * so the directory's memory grew with every instance ever created. The
     * readers already saw the dispose; a late joiner has nothing to learn
     * about an instance that is long gone. A dispose that was written is in
     * the history's index (transient-local keeps every key), so the
     * unregister also hands back the key's instance-map entry, which
     * Cyclone 0.x forgets there (dds_keyref.c; ~280 bytes per instance ever
     * created, test_dds_controller_churn). */
    if (dds_writedispose(s->info_writer, &key) == DDS_RETCODE_OK)
        fs_dds_unregister_indexed(&s->keyref, s->info_writer, &key);
    else
        dds_unregister_instance(s->info_writer, &key);
}

static void write_server_info(fs_dds_server *s, size_t n_instances)
{
    fieldsim_ServerInfo si;
    memset(&si, 0, sizeof si);
    si.server_id = s->server_id;
    snprintf(si.host, sizeof si.host, "%s", s->host);
    si.pid = (uint32_t)getpid();
    snprintf(si.version, sizeof si.version, "%s", FS_VERSION); /* fs_version.h */
    si.workers = fs_engine_n_workers(s->engine);
    si.instances = (uint32_t)n_instances;
    double load = 0;
    for (unsigned w = 0; w < si.workers; w++) {
        fs_worker_info wi;
        if (fs_engine_worker_info(s->engine, w, &wi) != FS_OK)
            continue;
        load += wi.load;
        si.late_steps += wi.late_steps;
        si.slips += wi.slips;
        if (wi.worst_lateness_s > si.worst_late)
            si.worst_late = wi.worst_lateness_s;
    }
    si.load = si.workers ? load / si.workers : 0.0;
    si.uptime = (double)(fs_engine_now_ns() - s->start_ns) * 1e-9;
    dds_write(s->server_writer, &si);
}

void fs_dds_directory_sync(fs_dds_server *s, bool all)
{
    /* snapshot the engine's instances (id order) */
    size_t n = fs_engine_list(s->engine, s->list, s->cap_list);
    if (n > s->cap_list) {
        size_t cap = n + n / 2 + 16;
        fs_instance_info *l = realloc(s->list, cap * sizeof *l);
        if (!l)
            return;
        s->list = l;
        s->cap_list = cap;
        n = fs_engine_list(s->engine, s->list, s->cap_list);
        if (n > s->cap_list)
            n = s->cap_list;
    }
    fs_dds_published *next = malloc((n ? n : 1) * sizeof *next);
    if (!next)
        return;
    static char overrides_buf[OVERRIDES_MAX]; /* service thread only */
    char controller[64];
    /* merge the sorted old and new lists */
    size_t j = 0;
    for (size_t i = 0; i < n; i++) {
        const fs_instance_info *ii = &s->list[i];
        while (j < s->n_published && s->published[j].id < ii->id)
            dispose_gid(s, s->published[j++].id);
        bool known = j < s->n_published && s->published[j].id == ii->id;
        if (all || !known || changed(&s->published[j], ii)) {
            fieldsim_InstanceInfo info;
            fill_info(s, ii, &info, controller, overrides_buf);
            dds_write(s->info_writer, &info);
        }
        if (known)
            j++;
        next[i] =
            (fs_dds_published){ii->id,         ii->status,       ii->lockstep,    ii->rtf,
                               ii->publish_hz, ii->lease_holder, ii->hold_reason, ii->held_since};
    }
    while (j < s->n_published)
        dispose_gid(s, s->published[j++].id);
    free(s->published);
    s->published = next;
    s->n_published = n;
    s->cap_published = n;
    write_server_info(s, n);
}

void fs_dds_directory_dispose_all(fs_dds_server *s)
{
    for (size_t j = 0; j < s->n_published; j++)
        dispose_gid(s, s->published[j].id);
    s->n_published = 0;
    fieldsim_ServerInfo key;
    memset(&key, 0, sizeof key);
    key.server_id = s->server_id;
    dds_writedispose(s->server_writer, &key);
}
