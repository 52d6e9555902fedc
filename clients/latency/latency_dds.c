/* latency_dds.c — the DDS transport of fieldsim-latency: N controllers
 * share one participant (fs_dds_client); each creates its own
 * instance, takes control, and writes commands; one state callback stamps,
 * per controller, when the first state showing its pending command applied
 * arrived — so the figure does not include the controller thread's wake-up. */
#include <errno.h>
#include <stdio.h>
#include <time.h>
#include <stdlib.h>
#include <string.h>

#include "dds_client.h"
#include "catalog.h"
#include "latency_rig.h"
#include "wire.h"

typedef union {
    fieldsim_ForwarderCommand f;
    fieldsim_ShovelCommand s;
} any_command;

static fs_dds_client *g_client;
static const opts *g_o;
static fs_wire_map g_map[FS_WIRE_N_MACHINES];
static unsigned char g_neutral[FS_WIRE_N_MACHINES][1024];

/* instance id -> controller, for the state callback (which sees every state
 * of the domain: at 100 instances x 1 kHz a linear scan per sample would make
 * the callback thread the bottleneck). Open addressing; slots are claimed
 * with a CAS by the controllers as they create their instances and read
 * lock-free by the callback. */
#define SLOTS 4096
static _Atomic uint64_t g_slot_key[SLOTS];
static ctl *_Atomic g_slot_ctl[SLOTS];

static unsigned slot_of(uint64_t id)
{
    return (unsigned)((id * 0x9E3779B97F4A7C15ull) >> 52);
}

static void slot_put(uint64_t id, ctl *c)
{
    for (unsigned i = slot_of(id), k = 0; k < SLOTS; k++, i = (i + 1) % SLOTS) {
        uint64_t zero = 0;
        if (atomic_compare_exchange_strong(&g_slot_key[i], &zero, id) || zero == id) {
            atomic_store(&g_slot_ctl[i], c);
            return;
        }
    }
}

static ctl *slot_get(uint64_t id)
{
    for (unsigned i = slot_of(id), k = 0; k < SLOTS; k++, i = (i + 1) % SLOTS) {
        uint64_t key = atomic_load(&g_slot_key[i]);
        if (key == id)
            return atomic_load(&g_slot_ctl[i]);
        if (key == 0)
            return NULL;
    }
    return NULL;
}

static void on_state(void *user, fs_wire_machine machine, const void *sample)
{
    (void)user;
    int64_t now = fs_dds_now_ns();
    const fs_wire_types *t = &fs_wire_machines[machine];
    uint64_t inst = *fs_wire_state_instance(t, (void *)sample);
    uint64_t seq = fs_wire_state_hdr(t, (void *)sample)->cmd_seq;
    ctl *c = slot_get(inst);
    if (!c || atomic_load(&c->dds_instance) != inst)
        return;
    if (seq > atomic_load(&c->seen_seq)) {
        /* Stamp first, then publish the new seq: a controller that sees
         * seen_seq >= its command reads the stamp of that very jump (only
         * one command is outstanding per controller). */
        atomic_store(&c->t_seen_ns, now);
        atomic_store(&c->seen_seq, seq);
        sem_post(&c->seen); /* never blocks */
    }
}

int lat_dds_init(const opts *o, char *err, size_t errlen)
{
    g_o = o;
    /* A new run: forget the previous run's controllers. */
    for (unsigned i = 0; i < SLOTS; i++) {
        atomic_store(&g_slot_ctl[i], NULL);
        atomic_store(&g_slot_key[i], 0);
    }
    if (!g_client) {
        g_client = fs_dds_client_create(o->domain, NULL, true, err, errlen);
        if (!g_client)
            return -1;
        for (int m = 0; m < FS_WIRE_N_MACHINES; m++) {
            const fs_wire_types *t = &fs_wire_machines[m];
            const fs_model *mdl = fs_catalog_find(t->machine);
            if (!mdl || mdl->command_size > sizeof g_neutral[m])
                continue;
            char e2[256];
            fs_wire_map_build(&g_map[m], mdl, t, e2, sizeof e2);
            /* The rig creates its instances without overrides. */
            if (fs_catalog_start_command(mdl, NULL, g_neutral[m], e2, sizeof e2) != 0)
                return -1;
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
    sem_init(&c->seen, 0, 0);
    fs_dds_reply rep;
    uint64_t id = 0;
    if (fs_dds_create(g_client, 0, g_o->machine, NULL, 0, -1, g_o->publish_hz, 10, &id, &rep)) {
        snprintf(err, errlen, "create: %s", rep.reason);
        return -1;
    }
    atomic_store(&c->dds_instance, id);
    slot_put(id, c);
    snprintf(c->instance, sizeof c->instance, "%llu", (unsigned long long)id);
    if (fs_dds_simple(g_client, fieldsim_OP_TAKE_CONTROL, id, 10, &rep) != 0) {
        snprintf(err, errlen, "take control: %s", rep.reason);
        return -1;
    }
    return 0;
}

int lat_dds_wait(ctl *c, double deadline)
{
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts); /* sem_timedwait takes CLOCK_REALTIME */
    double left = deadline - fs_wsc_now();
    if (left < 0)
        left = 0;
    ts.tv_sec += (time_t)left;
    ts.tv_nsec += (long)((left - (double)(time_t)left) * 1e9);
    if (ts.tv_nsec >= 1000000000L) {
        ts.tv_sec++;
        ts.tv_nsec -= 1000000000L;
    }
    while (atomic_load(&c->seen_seq) < atomic_load(&c->pending))
        if (sem_timedwait(&c->seen, &ts) != 0 && errno != EINTR)
            return -1;
    return 0;
}

int lat_dds_send(ctl *c, uint64_t seq)
{
    while (sem_trywait(&c->seen) == 0)
        ; /* a late post of an earlier command */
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

static uint64_t *g_load;
static int g_n_load;

int lat_dds_load(int k, char *err, size_t errlen)
{
    g_load = calloc((size_t)k, sizeof *g_load);
    if (!g_load)
        return snprintf(err, errlen, "out of memory"), -1;
    for (int i = 0; i < k; i++) {
        fs_dds_reply rep;
        if (fs_dds_create(g_client, 0, i % 2 ? "shovel" : "forwarder", NULL, 0, -1, 50, 10,
                          &g_load[i], &rep)) {
            snprintf(err, errlen, "create: %s", rep.reason);
            return -1;
        }
        g_n_load++;
    }
    return 0;
}

void lat_dds_unload(void)
{
    fs_dds_reply rep;
    for (int i = 0; i < g_n_load; i++)
        fs_dds_simple(g_client, fieldsim_OP_DESTROY, g_load[i], 5, &rep);
    free(g_load);
    g_load = NULL;
    g_n_load = 0;
}
