/* gw_backend_multi.c — a local engine and the DDS domain behind one backend,
 * so the gateway inside fieldsimd reaches the instances of every server:
 * ids below 2^32 are local engine ids; DDS ids are (server_id << 32) | local
 * id and so always above. This process's own server (when it also publishes
 * on DDS) is recognised in the DDS directory by host and pid, and its
 * instances are listed once, under their local ids.
 *
 * Creates go to the local engine unless options.server names another
 * server. Threading and blocking as in the two backends: blocks() says 1
 * for what goes to the DDS side, so only those calls move off the service
 * thread. */
#include "gw_backend.h"

#include <stdlib.h>
#include <string.h>
#include <unistd.h>

typedef struct multi_be {
    gw_backend local, remote;
} multi_be;

static gw_backend *route(multi_be *b, const char *id)
{
    char *end;
    unsigned long long v = strtoull(id, &end, 10);
    return (*end == 0 && v > 0xffffffffull) ? &b->remote : &b->local;
}

/* The DDS server name of this very process, or "" if it is not on DDS. */
static void own_server(multi_be *b, json_t *servers, char *out, size_t cap)
{
    char host[64] = "";
    gethostname(host, sizeof host - 1);
    out[0] = 0;
    (void)b;
    size_t i;
    json_t *s;
    json_array_foreach(servers, i, s)
    {
        const char *h = json_string_value(json_object_get(s, "host"));
        const char *name = json_string_value(json_object_get(s, "name"));
        if (json_integer_value(json_object_get(s, "pid")) == (json_int_t)getpid() && h && name &&
            strcmp(h, host) == 0)
            snprintf(out, cap, "%s", name);
    }
}

static json_t *list_servers(void *impl)
{
    multi_be *b = impl;
    json_t *remote = b->remote.ops->list_servers(b->remote.impl);
    char own[32];
    own_server(b, remote, own, sizeof own);
    if (own[0])
        return remote; /* we are in it, with our DDS server id */
    json_t *all = b->local.ops->list_servers(b->local.impl);
    json_array_extend(all, remote);
    json_decref(remote);
    return all;
}

static json_t *list_instances(void *impl)
{
    multi_be *b = impl;
    json_t *all = b->local.ops->list_instances(b->local.impl);
    json_t *servers = b->remote.ops->list_servers(b->remote.impl);
    char own[32];
    own_server(b, servers, own, sizeof own);
    json_decref(servers);
    json_t *remote = b->remote.ops->list_instances(b->remote.impl);
    size_t i;
    json_t *o;
    json_array_foreach(remote, i, o)
    {
        const char *srv = json_string_value(json_object_get(o, "server"));
        if (!own[0] || !srv || strcmp(srv, own) != 0)
            json_array_append(all, o);
    }
    json_decref(remote);
    if (own[0]) { /* our own instances: name the server as DDS knows it */
        json_array_foreach(all, i, o)
        {
            const char *srv = json_string_value(json_object_get(o, "server"));
            if (srv && strcmp(srv, "local") == 0)
                json_object_set_new(o, "server", json_string(own));
        }
    }
    return all;
}

#define R(b, id) route((b), (id))

/* Whether a create with these options goes to another server over DDS. */
static int create_is_remote(multi_be *b, const json_t *options)
{
    const char *server = json_string_value(json_object_get(options, "server"));
    if (!server || strcmp(server, "local") == 0)
        return 0;
    json_t *servers = b->remote.ops->list_servers(b->remote.impl);
    char own[32];
    own_server(b, servers, own, sizeof own);
    json_decref(servers);
    return !(own[0] && strcmp(own, server) == 0); /* "create on server N" where N is us */
}

static const fs_model *model_of(void *impl, const char *id)
{
    gw_backend *x = R(impl, id);
    return x->ops->model_of(x->impl, id);
}

static const fs_model *model_named(void *impl, const char *name)
{
    multi_be *b = impl;
    return b->local.ops->model_named(b->local.impl, name);
}

static int create(void *impl, const char *model, const json_t *params, const json_t *options,
                  char id_out[GW_ID_MAX], gw_error *err)
{
    multi_be *b = impl;
    const char *server = json_string_value(json_object_get(options, "server"));
    gw_backend *x = create_is_remote(b, options) ? &b->remote : &b->local;
    if (x == &b->local && server) {
        json_t *opt = json_deep_copy(options);
        json_object_del(opt, "server");
        int rc = x->ops->create(x->impl, model, params, opt, id_out, err);
        json_decref(opt);
        return rc;
    }
    return x->ops->create(x->impl, model, params, options, id_out, err);
}

static int destroy(void *impl, const char *id, gw_error *err)
{
    gw_backend *x = R(impl, id);
    return x->ops->destroy(x->impl, id, err);
}

static int time_control(void *impl, const char *id, gw_time_op op, double arg, gw_error *err)
{
    gw_backend *x = R(impl, id);
    return x->ops->time_control(x->impl, id, op, arg, err);
}

static int take_lease(void *impl, const char *id, uint64_t client, int force, gw_error *err)
{
    gw_backend *x = R(impl, id);
    return x->ops->take_lease(x->impl, id, client, force, err);
}

static int release_lease(void *impl, const char *id, uint64_t client, gw_error *err)
{
    gw_backend *x = R(impl, id);
    return x->ops->release_lease(x->impl, id, client, err);
}

static int command(void *impl, const char *id, uint64_t client, uint64_t seq, const void *cmd,
                   gw_error *err)
{
    gw_backend *x = R(impl, id);
    return x->ops->command(x->impl, id, client, seq, cmd, err);
}

static void neutral_command(void *impl, const char *id, void *cmd)
{
    gw_backend *x = R(impl, id);
    x->ops->neutral_command(x->impl, id, cmd);
}

static int watch(void *impl, const char *id, int on, void *cookie, gw_error *err)
{
    gw_backend *x = R(impl, id);
    return x->ops->watch(x->impl, id, on, cookie, err);
}

static void want_rate(void *impl, const char *id, double hz)
{
    gw_backend *x = R(impl, id);
    x->ops->want_rate(x->impl, id, hz);
}

static void snapshot(void *impl, const char *id, void *cookie)
{
    gw_backend *x = R(impl, id);
    x->ops->snapshot(x->impl, id, cookie);
}

static uint64_t late_steps(void *impl)
{
    multi_be *b = impl;
    return b->local.ops->late_steps(b->local.impl); /* remote servers report their own */
}

static void client_gone(void *impl, uint64_t client)
{
    multi_be *b = impl;
    if (b->local.ops->client_gone)
        b->local.ops->client_gone(b->local.impl, client);
    if (b->remote.ops->client_gone)
        b->remote.ops->client_gone(b->remote.impl, client);
}

static void tick(void *impl)
{
    multi_be *b = impl;
    if (b->remote.ops->tick)
        b->remote.ops->tick(b->remote.impl);
}

static int blocks(void *impl, const char *id, const json_t *options)
{
    multi_be *b = impl;
    gw_backend *x = id ? R(b, id) : create_is_remote(b, options) ? &b->remote : &b->local;
    return x->ops->blocks && x->ops->blocks(x->impl, id, options);
}

static void destroy_backend(void *impl)
{
    multi_be *b = impl;
    b->remote.ops->destroy_backend(b->remote.impl);
    b->local.ops->destroy_backend(b->local.impl);
    free(b);
}

static const gw_backend_ops MULTI_OPS = {
    .list_servers = list_servers,
    .list_instances = list_instances,
    .model_of = model_of,
    .model_named = model_named,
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
    .tick = tick,
    .blocks = blocks,
    .destroy_backend = destroy_backend,
};

int gw_backend_multi_init(gw_backend *be, struct fs_engine *engine, void *dds_client,
                          const gw_sink *sink, gw_error *err)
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
