/* gw_directory.c — the one encoder of the directory (list_instances,
 * list_servers and the "directory" message; docs/protocol.md): backend rows
 * (gw_backend.h) in, JSON out. Every backend lists plain rows; only this
 * file knows the keys. */
#include "gw_directory.h"

#include <stdio.h>
#include <stdlib.h>

static void server_name(uint32_t server_id, char out[16])
{
    if (server_id)
        snprintf(out, 16, "%u", server_id);
    else
        snprintf(out, 16, "local");
}

json_t *gw_encode_instance(const gw_instance_row *r)
{
    char id[24], server[16];
    snprintf(id, sizeof id, "%llu", (unsigned long long)r->id);
    server_name(r->server_id, server);
    json_t *o = json_pack("{s:s, s:s, s:s, s:s, s:I, s:f, s:f, s:f, s:f, s:b, s:b, s:I, s:f}", "id",
                          id, "model", r->model ? r->model->name : "", "server", server, "status",
                          r->status ? r->status : "", "step", (json_int_t)r->step, "sim_time",
                          r->sim_time, "dt", r->dt, "rtf", r->rtf, "publish_hz", r->publish_hz,
                          "lockstep", r->lockstep, "leased", r->leased, "late_steps",
                          (json_int_t)r->late_steps, "worst_lateness_s", r->worst_lateness_s);
    if (!o)
        return NULL;
    /* The fieldsim.v1 spelling of "lockstep", until the next version. */
    json_object_set_new(o, "lock_step", json_boolean(r->lockstep));
    int d = r->have_engine_detail;
    json_object_set_new(o, "cmd_seq", d ? json_integer((json_int_t)r->cmd_seq) : json_null());
    json_object_set_new(o, "lockstep_timeout_s",
                        d ? json_real(r->lockstep_timeout_s) : json_null());
    json_object_set_new(o, "lockstep_timeouts",
                        d ? json_integer((json_int_t)r->lockstep_timeouts) : json_null());
    json_object_set_new(o, "step_cost_s", d ? json_real(r->step_cost_s) : json_null());
    json_object_set_new(o, "held_since", r->hold_reason ? json_real(r->held_since) : json_null());
    json_object_set_new(o, "hold_reason",
                        r->hold_reason ? json_string(r->hold_reason) : json_null());
    return o;
}

json_t *gw_encode_instances(const gw_instance_row *rows, size_t n)
{
    json_t *a = json_array();
    for (size_t i = 0; a && i < n; i++)
        json_array_append_new(a, gw_encode_instance(&rows[i]));
    return a;
}

json_t *gw_encode_servers(const gw_server_row *rows, size_t n)
{
    json_t *a = json_array();
    for (size_t i = 0; a && i < n; i++) {
        const gw_server_row *r = &rows[i];
        char name[16];
        server_name(r->server_id, name);
        json_t *o = json_pack("{s:s, s:s, s:i, s:i, s:i, s:f, s:I, s:I}", "name", name, "host",
                              r->host, "pid", r->pid, "workers", (int)r->workers, "instances",
                              (int)r->instances, "load", r->load, "late_steps",
                              (json_int_t)r->late_steps, "slips", (json_int_t)r->slips);
        if (!o)
            continue;
        json_object_set_new(o, "version", r->version[0] ? json_string(r->version) : json_null());
        json_object_set_new(o, "uptime_s", r->uptime_s >= 0 ? json_real(r->uptime_s) : json_null());
        if (r->n_worker_load) {
            json_t *load = json_array();
            for (unsigned w = 0; w < r->n_worker_load && w < GW_MAX_WORKER_LOADS; w++)
                json_array_append_new(load, json_real(r->worker_load[w]));
            json_object_set_new(o, "worker_load", load);
        }
        json_array_append_new(a, o);
    }
    return a;
}

/* Count, allocate with room for a few created meanwhile, list again. */
#define LIST_SLACK 16

gw_instance_row *gw_list_instances(const gw_backend *be, size_t *n)
{
    size_t cap = be->ops->list_instances(be->impl, NULL, 0) + LIST_SLACK;
    gw_instance_row *rows = calloc(cap, sizeof *rows);
    *n = 0;
    if (!rows)
        return NULL;
    size_t got = be->ops->list_instances(be->impl, rows, cap);
    *n = got < cap ? got : cap;
    return rows;
}

gw_server_row *gw_list_servers(const gw_backend *be, size_t *n)
{
    size_t cap = be->ops->list_servers(be->impl, NULL, 0) + LIST_SLACK;
    gw_server_row *rows = calloc(cap, sizeof *rows);
    *n = 0;
    if (!rows)
        return NULL;
    size_t got = be->ops->list_servers(be->impl, rows, cap);
    *n = got < cap ? got : cap;
    return rows;
}

json_t *gw_directory_instances(const gw_backend *be)
{
    size_t n;
    gw_instance_row *rows = gw_list_instances(be, &n);
    json_t *a = gw_encode_instances(rows, n);
    free(rows);
    return a;
}

json_t *gw_directory_servers(const gw_backend *be)
{
    size_t n;
    gw_server_row *rows = gw_list_servers(be, &n);
    json_t *a = gw_encode_servers(rows, n);
    free(rows);
    return a;
}
