/* latency_dds.c — the DDS transport of fieldsim-latency-ws: N controllers
 * share one participant (H5's fs_dds_client); each creates its own
 * instance, takes control, and writes commands; one state callback stamps,
 * per controller, when the first state showing its pending command applied
 * arrived — so the figure does not include the controller thread's wake-up. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dds_client.h"
#include "joy_models.h"
#include "latency_rig.h"
#include "wire.h"

typedef union {
    fieldsim_ForwarderCommand f;
    fieldsim_ShovelCommand s;
} any_command;

static fs_dds_client *g_client;
static ctl *g_ctls;
static int g_n;
static const opts *g_o;
static fs_wire_map g_map[FS_WIRE_N_MACHINES];
static unsigned char g_neutral[FS_WIRE_N_MACHINES][1024];

static void on_state(void *user, fs_wire_machine machine, const void *sample)
{
    (void)user;
    int64_t now = fs_dds_now_ns();
    const fs_wire_types *t = &fs_wire_machines[machine];
    uint64_t inst = *fs_wire_state_instance(t, (void *)sample);
    uint64_t seq = fs_wire_state_hdr(t, (void *)sample)->cmd_seq;
    for (int i = 0; i < g_n; i++) {
        ctl *c = &g_ctls[i];
        if (atomic_load(&c->dds_instance) != inst)
            continue;
        if (seq > atomic_load(&c->seen_seq)) {
            uint64_t p = atomic_load(&c->pending);
            int64_t zero = 0;
            if (p && seq >= p)
                atomic_compare_exchange_strong(&c->t_seen_ns, &zero, now);
            atomic_store(&c->seen_seq, seq);
        }
        return;
    }
}

int lat_dds_init(const opts *o, ctl *ctls, int n, char *err, size_t errlen)
{
    g_o = o;
    g_ctls = ctls;
    g_n = n;
    if (!g_client) {
        g_client = fs_dds_client_create(o->domain, NULL, true, err, errlen);
        if (!g_client)
            return -1;
        for (int m = 0; m < FS_WIRE_N_MACHINES; m++) {
            const fs_wire_types *t = &fs_wire_machines[m];
            const fs_model *mdl = joy_model_named(t->machine);
            if (!mdl || mdl->command_size > sizeof g_neutral[m])
                continue;
            char e2[256];
            fs_wire_map_build(&g_map[m], mdl, t, e2, sizeof e2);
            unsigned char *p = malloc(mdl->params_size);
            if (!p)
                return -1;
            mdl->params_default(p);
            mdl->params_finalize(p, e2, sizeof e2);
            mdl->command_neutral(p, g_neutral[m]);
            free(p);
        }
        if (fs_dds_wait_servers(g_client, 1, 10) != 0) {
            snprintf(err, errlen, "no fieldsimd on DDS domain %d", o->domain);
            return -1;
        }
    }
    return fs_dds_client_on_state(g_client, on_state, NULL);
}

void lat_dds_fini(void)
{
    fs_dds_client_destroy(g_client);
    g_client = NULL;
}

int lat_dds_setup(ctl *c, char *err, size_t errlen)
{
    const fs_wire_types *t = fs_wire_find(g_o->machine);
    if (!t || !g_map[t == &fs_wire_machines[FS_WIRE_SHOVEL]].model) {
        snprintf(err, errlen, "machine \"%s\" is not in this build", g_o->machine);
        return -1;
    }
    c->dds_machine = t == &fs_wire_machines[FS_WIRE_SHOVEL] ? FS_WIRE_SHOVEL : FS_WIRE_FORWARDER;
    fs_dds_reply rep;
    uint64_t id = 0;
    if (fs_dds_create(g_client, 0, g_o->machine, NULL, 0, -1, g_o->publish_hz, 10, &id, &rep)) {
        snprintf(err, errlen, "create: %s", rep.reason);
        return -1;
    }
    atomic_store(&c->dds_instance, id);
    snprintf(c->instance, sizeof c->instance, "%llu", (unsigned long long)id);
    if (fs_dds_simple(g_client, fieldsim_OP_TAKE_CONTROL, id, 10, &rep) != 0) {
        snprintf(err, errlen, "take control: %s", rep.reason);
        return -1;
    }
    return 0;
}

int lat_dds_send(ctl *c, uint64_t seq)
{
    const fs_wire_types *t = &fs_wire_machines[c->dds_machine];
    any_command s;
    memset(&s, 0, sizeof s);
    /* The neutral command: latency does not depend on what is commanded. */
    fs_wire_command_to_wire(&g_map[c->dds_machine], g_neutral[c->dds_machine], &s);
    *fs_wire_command_instance(t, &s) = atomic_load(&c->dds_instance);
    fs_wire_command_hdr(t, &s)->seq = seq;
    return fs_dds_send_command(g_client, (fs_wire_machine)c->dds_machine, &s);
}

void lat_dds_teardown(ctl *c)
{
    uint64_t id = atomic_load(&c->dds_instance);
    fs_dds_reply rep;
    if (id)
        fs_dds_simple(g_client, fieldsim_OP_DESTROY, id, 5, &rep);
}
