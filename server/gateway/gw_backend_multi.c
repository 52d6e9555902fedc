/* gw_backend_multi.c — a local engine and the DDS domain behind one backend,
 * so the gateway inside fieldsimd reaches the instances of every server:
 * ids below 2^32 are local engine ids; DDS ids are (server_id << 32) | local
 * id and so always above. This process's own server (when it also publishes
 * on DDS) is recognised in the DDS directory by host and pid, and its
 * instances are listed once, under their local ids.
 *
 * Rows are merged by server id: the local engine's rows carry this
 * process's DDS server id, and the DDS rows of that same server are dropped.
 * Creates go to the local engine unless options.server names another
 * server. Threading and blocking as in the two backends: blocks() says 1
 * for what goes to the DDS side, so only those calls move off the service
 * thread. */
#include "gw_backend.h"
#include "gw_directory.h"

#include <stdlib.h>
#include <string.h>
#include <unistd.h>

typedef struct multi_be {
    gw_backend local, remote;
} multi_be;

static gw_backend *route(multi_be *b, gw_iid id)
{
    return id > 0xffffffffull ? &b->remote : &b->local;
}

/* The DDS server id of this very process, or 0 if it is not on DDS: the
 * server row with our host and pid. */
static uint32_t own_server(multi_be *b)
{
    char host[64] = "";
    gethostname(host, sizeof host - 1);
    size_t n;
    gw_server_row *rows = gw_list_servers(&b->remote, &n);
    uint32_t own = 0;
    for (size_t i = 0; rows && i < n; i++)
        if (rows[i].pid == (int)getpid() && strcmp(rows[i].host, host) == 0)
            own = rows[i].server_id;
    free(rows);
    return own;
}

/* Our own server is listed once: by DDS when we are on it (with our DDS
 * server id), else as the local engine's row. */
static size_t list_servers(void *impl, gw_server_row *out, size_t cap)
{
    multi_be *b = impl;
    size_t n_local = own_server(b) ? 0 : b->local.ops->list_servers(b->local.impl, out, cap);
    size_t used = n_local < cap ? n_local : cap;
    return n_local +
           b->remote.ops->list_servers(b->remote.impl, out ? out + used : NULL, cap - used);
}

/* Merged by server id: the local engine's rows, under our DDS server id
 * when we have one, and the other servers' rows from DDS. */
static size_t list_instances(void *impl, gw_instance_row *out, size_t cap)
{
    multi_be *b = impl;
    uint32_t own = own_server(b);
    size_t n_local = b->local.ops->list_instances(b->local.impl, out, cap);
    size_t k = n_local < cap ? n_local : cap;
    for (size_t i = 0; i < k; i++)
        out[i].server_id = own;
    size_t n;
    gw_instance_row *remote = gw_list_instances(&b->remote, &n);
    size_t total = n_local;
    for (size_t i = 0; remote && i < n; i++) {
        if (own && remote[i].server_id == own)
            continue; /* ourselves, already listed under local ids */
        if (k < cap)
            out[k++] = remote[i];
        total++;
    }
    free(remote);
    return total;
}

/* Whether a create with these options goes to another server over DDS. */
static int create_is_remote(multi_be *b, const gw_create_opts *o)
{
    if (!o->has_server || o->server_id == 0)
        return 0;
    return o->server_id != own_server(b); /* "create on server N" where N is us: local */
}

static const fs_model *model_of(void *impl, gw_iid id)
{
    gw_backend *x = route(impl, id);
    return x->ops->model_of(x->impl, id);
}

static int can_create(void *impl, const fs_model *model)
{
    multi_be *b = impl;
    return b->local.ops->can_create(b->local.impl, model) ||
           b->remote.ops->can_create(b->remote.impl, model);
}

static int create(void *impl, const fs_model *model, const json_t *params, const gw_create_opts *o,
                  gw_iid *id_out, gw_error *err)
{
    multi_be *b = impl;
    if (create_is_remote(b, o))
        return b->remote.ops->create(b->remote.impl, model, params, o, id_out, err);
    gw_create_opts here = *o;
    here.has_server = 0; /* ours, whatever name it was given */
    return b->local.ops->create(b->local.impl, model, params, &here, id_out, err);
}

static int destroy(void *impl, gw_iid id, gw_error *err)
{
    gw_backend *x = route(impl, id);
    return x->ops->destroy(x->impl, id, err);
}

static int time_control(void *impl, gw_iid id, gw_time_op op, double arg, gw_error *err)
{
    gw_backend *x = route(impl, id);
    return x->ops->time_control(x->impl, id, op, arg, err);
}

static int take_lease(void *impl, gw_iid id, uint64_t client, int force, gw_error *err)
{
    gw_backend *x = route(impl, id);
    return x->ops->take_lease(x->impl, id, client, force, err);
}

static int release_lease(void *impl, gw_iid id, uint64_t client, gw_error *err)
{
    gw_backend *x = route(impl, id);
    return x->ops->release_lease(x->impl, id, client, err);
}

static int command(void *impl, gw_iid id, const fs_model *model, uint64_t client, uint64_t seq,
                   const void *cmd, gw_error *err)
{
    gw_backend *x = route(impl, id);
    return x->ops->command(x->impl, id, model, client, seq, cmd, err);
}

static void neutral_command(void *impl, gw_iid id, const fs_model *model, void *cmd)
{
    gw_backend *x = route(impl, id);
    x->ops->neutral_command(x->impl, id, model, cmd);
}

static int watch(void *impl, gw_iid id, int on, void *cookie, gw_error *err)
{
    gw_backend *x = route(impl, id);
    return x->ops->watch(x->impl, id, on, cookie, err);
}

static void want_rate(void *impl, gw_iid id, double hz)
{
    gw_backend *x = route(impl, id);
    x->ops->want_rate(x->impl, id, hz);
}

static void snapshot(void *impl, gw_iid id, void *cookie)
{
    gw_backend *x = route(impl, id);
    x->ops->snapshot(x->impl, id, cookie);
}

static uint64_t late_steps(void *impl)
{
    multi_be *b = impl;
    return b->local.ops->late_steps(b->local.impl); /* remote servers report their own */
}

static void client_gone(void *impl, uint64_t client, int reason)
{
    multi_be *b = impl;
    if (b->local.ops->client_gone)
        b->local.ops->client_gone(b->local.impl, client, reason);
    if (b->remote.ops->client_gone)
        b->remote.ops->client_gone(b->remote.impl, client, reason);
}

static int hold(void *impl, gw_iid id, uint64_t client, int reason, gw_error *err)
{
    gw_backend *x = route(impl, id);
    if (!x->ops->hold)
        return gw_fail(err, GW_E_INTERNAL, "no hold for \"%llu\" on its backend",
                       (unsigned long long)id);
    return x->ops->hold(x->impl, id, client, reason, err);
}

static void hold_counts(void *impl, uint64_t *counts)
{
    multi_be *b = impl; /* remote servers report their own */
    if (b->local.ops->hold_counts)
        b->local.ops->hold_counts(b->local.impl, counts);
}

static void tick(void *impl)
{
    multi_be *b = impl;
    if (b->remote.ops->tick)
        b->remote.ops->tick(b->remote.impl);
}

static int blocks(void *impl, gw_iid id, const gw_create_opts *opt)
{
    multi_be *b = impl;
    gw_backend *x = opt ? (create_is_remote(b, opt) ? &b->remote : &b->local) : route(b, id);
    return x->ops->blocks && x->ops->blocks(x->impl, id, opt);
}

static void destroy_backend(void *impl)
{
    multi_be *b = impl;
    b->remote.ops->destroy_backend(b->remote.impl);
    b->local.ops->destroy_backend(b->local.impl);
    free(b);
}

static int fault(void *impl, gw_iid id, const fs_fault *f, gw_error *err)
{
    gw_backend *x = route(impl, id);
    if (!x->ops->fault)
        return gw_fail(err, GW_E_UNSUPPORTED, "faults reach only this server's own instances");
    return x->ops->fault(x->impl, id, f, err);
}

static int instance_params(void *impl, gw_iid id, void *out, size_t size)
{
    gw_backend *x = route(impl, id);
    return x->ops->instance_params ? x->ops->instance_params(x->impl, id, out, size) : -1;
}

static const gw_backend_ops MULTI_OPS = {
    .list_servers = list_servers,
    .list_instances = list_instances,
    .model_of = model_of,
    .can_create = can_create,
    .create = create,
    .destroy = destroy,
    .time_control = time_control,
    .take_lease = take_lease,
    .release_lease = release_lease,
    .command = command,
    .neutral_command = neutral_command,
    .watch = watch,
    .want_rate = want_rate,
    .snapshot = snapshot,
    .late_steps = late_steps,
    .client_gone = client_gone,
    .hold = hold,
    .hold_counts = hold_counts,
    .tick = tick,
    .blocks = blocks,
    .instance_params = instance_params,
    .fault = fault,
    .destroy_backend = destroy_backend,
};

int gw_backend_multi_init(gw_backend *be, struct fs_engine *engine,
                          struct fs_dds_client *dds_client, const gw_sink *sink, gw_error *err)
{
    multi_be *b = calloc(1, sizeof *b);
    if (!b)
        return gw_fail(err, GW_E_INTERNAL, "out of memory");
    if (gw_backend_engine_init(&b->local, engine, sink, err) != 0) {
        free(b);
        return -1;
    }
    if (gw_backend_dds_init(&b->remote, dds_client, sink, err) != 0) {
        b->local.ops->destroy_backend(b->local.impl);
        free(b);
        return -1;
    }
    be->ops = &MULTI_OPS;
    be->impl = b;
    return 0;
}
