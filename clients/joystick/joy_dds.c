/* joy_dds.c — fieldsim-joy over DDS, through the DDS client library
 * (server/dds/dds_client.h). Commands are the machine's IDL command sample,
 * built from a model command struct (neutral + the mapping) with the wire
 * map; the server is "lost" when no state of the instance arrives for
 * JOY_DDS_LOST_S, and attach then re-takes the lease. */
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dds_client.h"
#include "joy_mapfile.h"
#include "catalog.h"
#include "joy_transport.h"
#include "wire.h"

#define JOY_DDS_LOST_S 1.0 /* DEFAULT [P]: 50 missed states at the default 50 Hz */

typedef union {
    fieldsim_ForwarderState f;
    fieldsim_ShovelState s;
} any_state;
typedef union {
    fieldsim_ForwarderCommand f;
    fieldsim_ShovelCommand s;
} any_command;

typedef struct joy_dds {
    int domain;
    fs_dds_client *c;
    const fs_model *model;
    const fs_wire_types *types;
    fs_wire_machine machine;
    fs_wire_map map;
    unsigned char cmd[1024]; /* the model's command struct (events accumulate) */
    uint64_t instance;
    int attached;
    double last_state;
    joy_seen seen;
} joy_dds;

static double now_s(void)
{
    return 1e-9 * (double)fs_dds_now_ns();
}

static int dds_attach(void *impl, const char *machine, const char *create_params, int may_create,
                      int force, double rate_hz, char *instance, size_t cap, char *err,
                      size_t errlen)
{
    joy_dds *d = impl;
    (void)force;   /* the DDS API has no forced takeover */
    (void)rate_hz; /* DDS state comes at the instance's publication rate */
    if (!d->c) {
        d->c = fs_dds_client_create(d->domain, NULL, true, err, errlen);
        if (!d->c)
            return -1;
    }
    d->model = fs_catalog_find(machine);
    d->types = fs_wire_find(machine);
    if (!d->model || !d->types || d->model->command_size > sizeof d->cmd) {
        snprintf(err, errlen, "machine \"%s\" is not in this build", machine);
        return -1;
    }
    d->machine = d->types == &fs_wire_machines[FS_WIRE_SHOVEL] ? FS_WIRE_SHOVEL : FS_WIRE_FORWARDER;
    char e2[256];
    fs_wire_map_build(&d->map, d->model, d->types, e2, sizeof e2);
    fs_dds_reply rep;
    uint64_t id = instance[0] ? strtoull(instance, NULL, 10) : 0;
    if (id && fs_dds_wait_instance(d->c, id, true, 2.0, NULL) != 0)
        id = 0;
    if (!id) {
        if (!may_create) {
            snprintf(err, errlen, "instance %s not found", instance);
            return -1;
        }
        if (fs_dds_create(d->c, 0, machine, create_params, 0, -1, 0, 5, &id, &rep) != 0) {
            snprintf(err, errlen, "create: %s", rep.reason);
            return -1;
        }
        snprintf(instance, cap, "%" PRIu64, id);
    }
    if (fs_dds_simple(d->c, fieldsim_OP_TAKE_CONTROL, id, 5, &rep) != 0) {
        snprintf(err, errlen, "take control: %s", rep.reason[0] ? rep.reason : "no reply");
        return -1;
    }
    /* Start from the hold the lease reply carries (docs/dds.md, "Starting
     * from the hold"), or from an older server the instance's own starting
     * command (its params, from the overrides in its directory entry); the
     * mapping overwrites what it binds, events accumulate in this copy. */
    fs_dds_instance_entry entry;
    if (!(rep.start_count &&
          fs_wire_command_unflatten(d->model, rep.start_command, rep.start_count, d->cmd) == 0) &&
        (fs_dds_wait_instance(d->c, id, true, 2.0, &entry) != 0 ||
         fs_catalog_start_command(d->model, entry.overrides, d->cmd, e2, sizeof e2) != 0)) {
        snprintf(err, errlen, "instance %" PRIu64 ": %s", id, e2);
        return -1;
    }
    d->instance = id;
    d->attached = 1;
    d->last_state = now_s();
    memset(&d->seen, 0, sizeof d->seen);
    return 0;
}

static int dds_send(void *impl, const joy_mapping *m, const joy_output *out, uint64_t seq)
{
    joy_dds *d = impl;
    if (!d->attached)
        return -1;
    joy_apply_to_command(m, out, d->model->command_fields, d->model->n_command_fields, d->cmd);
    any_command sample;
    memset(&sample, 0, sizeof sample);
    fs_wire_command_to_wire(&d->map, d->cmd, &sample);
    *fs_wire_command_instance(d->types, &sample) = d->instance;
    fs_wire_command_hdr(d->types, &sample)->seq = seq;
    return fs_dds_send_command(d->c, d->machine, &sample);
}

static int dds_poll(void *impl, double timeout_s, joy_seen *seen)
{
    joy_dds *d = impl;
    if (!d->attached)
        return -1;
    d->seen.states = 0;
    any_state st;
    double t = timeout_s;
    while (fs_dds_wait_state(d->c, d->machine, d->instance, t, &st) == 0) {
        fieldsim_StateHeader *h = fs_wire_state_hdr(d->types, &st);
        d->seen.states++;
        if (h->cmd_seq >= d->seen.seq) {
            d->seen.seq = h->cmd_seq;
            d->seen.step = h->step;
            d->seen.sim_time = h->sim_time;
        }
        d->last_state = now_s();
        t = 0;
    }
    *seen = d->seen;
    if (now_s() - d->last_state > JOY_DDS_LOST_S) {
        d->attached = 0; /* the next attach re-takes the lease */
        return -1;
    }
    return 0;
}

static void dds_detach(void *impl)
{
    joy_dds *d = impl;
    if (d->attached) {
        fs_dds_reply rep;
        fs_dds_simple(d->c, fieldsim_OP_RELEASE_CONTROL, d->instance, 1, &rep);
    }
    d->attached = 0;
}

static void dds_destroy(void *impl)
{
    joy_dds *d = impl;
    dds_detach(d);
    fs_dds_client_destroy(d->c);
    free(d);
}

static const joy_transport_ops DDS_OPS = {dds_attach, dds_send,    dds_poll,
                                          dds_detach, dds_destroy, "dds"};

int joy_transport_dds(joy_transport *t, int domain, char *err, size_t errlen)
{
    (void)err;
    (void)errlen;
    joy_dds *d = calloc(1, sizeof *d);
    if (!d)
        return -1;
    d->domain = domain;
    t->ops = &DDS_OPS;
    t->impl = d;
    return 0;
}
