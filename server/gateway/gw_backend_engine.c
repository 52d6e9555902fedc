/* gw_backend_engine.c — the gateway's backend over a local fs_engine.
 *
 * One engine listener serves every watched instance: its on_state (on worker
 * threads) looks the instance up in a small open-addressing table under the
 * table's read lock and hands the record to the gateway's sink, which copies
 * it into that instance's own slot.
 *
 * Machines come from the catalog (catalog.h), create's params through its
 * override rules; the neutral command of an instance is the engine's hold of
 * that instance (its own params and current state, fs_engine_hold_command). */
#include "gw_backend.h"
#include "catalog.h"
#include "engine.h"
#include "gw_idmap.h"
#include "gw_proto.h"

#include <errno.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

typedef struct engine_be {
    fs_engine *e;
    gw_sink sink;
    int listener;
    pthread_rwlock_t mu; /* guards table: workers read it, the service thread writes */
    gw_idmap table;      /* watched instance -> gateway cookie */
    gw_idmap raised;     /* instance whose rate want_rate raised -> its own rate
                            (double*); service thread only */
} engine_be;

static fs_client_id client_of(uint64_t n)
{
    return FS_CLIENT_ID(FS_TRANSPORT_GATEWAY, n);
}

/* A gateway id names a local instance when it fits the engine's 32 bits. */
static int local_id(gw_iid id, fs_instance_id *out)
{
    if (id == 0 || id > UINT32_MAX)
        return -1;
    *out = (fs_instance_id)id;
    return 0;
}

static int engine_fail(gw_error *err, int rc, gw_iid id)
{
    unsigned long long n = (unsigned long long)id;
    switch (rc) {
    case FS_ENOINST:
        return gw_fail(err, GW_E_NOT_FOUND, "no instance \"%llu\"", n);
    case FS_ELEASE:
        return gw_fail(err, GW_E_LEASE_HELD, "another client holds the lease of \"%llu\"", n);
    case FS_ENOTHOLDER:
        return gw_fail(err, GW_E_NO_LEASE, "you do not hold the lease of \"%llu\"", n);
    case FS_EINVAL:
        return gw_fail(err, GW_E_BAD_REQUEST, "%s", fs_engine_strerror(rc));
    default:
        return gw_fail(err, GW_E_BACKEND, "%s", fs_engine_strerror(rc));
    }
}

#define ID_OR_FAIL(gid, var)                                                                       \
    fs_instance_id var;                                                                            \
    if (local_id(gid, &var) != 0)                                                                  \
    return gw_fail(err, GW_E_NOT_FOUND, "no instance \"%llu\"", (unsigned long long)gid)

static void on_state(void *user, const fs_state_record *rec)
{
    engine_be *b = user;
    /* A read lock: workers publishing at once never wait for each other. */
    pthread_rwlock_rdlock(&b->mu);
    void *cookie = b->table.used ? gw_idmap_get(&b->table, rec->id) : NULL;
    if (cookie) {
        gw_state_in st = {rec->step,         rec->sim_time, rec->cmd_seq,   rec->obs,
                          rec->cmd_taken_ns, rec->wall_ns,  !rec->cmd_fresh};
        b->sink.on_state(cookie, &st);
    }
    pthread_rwlock_unlock(&b->mu);
}

/* The worker's pass is over: the states it handed over with defer_wake go
 * out now. */
static void on_pass_end(void *user)
{
    engine_be *b = user;
    if (b->sink.on_flush)
        b->sink.on_flush(b->sink.ctx);
}

static void on_event(void *user, fs_lifecycle_event ev, const fs_instance_info *info)
{
    engine_be *b = user;
    (void)ev;
    (void)info;
    b->sink.on_directory(b->sink.ctx);
}

/* ---- ops ----------------------------------------------------------------- */

static void row_of(const fs_instance_info *in, gw_instance_row *r)
{
    *r = (gw_instance_row){
        .id = in->id,
        .model = in->model,
        .server_id = 0,
        .status = fs_instance_status_name(in->status),
        .step = in->step,
        .sim_time = in->sim_time,
        .dt = in->dt,
        .rtf = in->rtf,
        .publish_hz = in->publish_hz,
        .lockstep = in->lockstep,
        .leased = in->lease_holder != 0,
        .late_steps = in->late_steps,
        .worst_lateness_s = in->worst_lateness_s,
        .have_engine_detail = 1,
        .cmd_seq = in->cmd_seq,
        .lockstep_timeout_s = in->lockstep_timeout_s,
        .lockstep_timeouts = in->lockstep_timeouts,
        .step_cost_s = in->step_cost_s,
        /* On hold since (sim time, s) and why; none while a controller drives it. */
        .hold_reason =
            in->hold_reason != FS_HOLD_NONE ? fs_hold_reason_name(in->hold_reason) : NULL,
        .held_since = in->held_since,
    };
}

static size_t list_instances(void *impl, gw_instance_row *out, size_t cap)
{
    engine_be *b = impl;
    if (!out || !cap)
        return fs_engine_list(b->e, NULL, 0);
    fs_instance_info *infos = calloc(cap, sizeof *infos);
    if (!infos)
        return 0;
    size_t n = fs_engine_list(b->e, infos, cap);
    for (size_t i = 0; i < n && i < cap; i++)
        row_of(&infos[i], &out[i]);
    free(infos);
    return n;
}

static uint64_t late_steps(void *impl)
{
    engine_be *b = impl;
    uint64_t sum = 0;
    for (unsigned w = 0; w < fs_engine_n_workers(b->e); w++) {
        fs_worker_info wi;
        if (fs_engine_worker_info(b->e, w, &wi) == FS_OK)
            sum += wi.late_steps;
    }
    return sum;
}

static size_t list_servers(void *impl, gw_server_row *out, size_t cap)
{
    engine_be *b = impl;
    if (!out || !cap)
        return 1;
    gw_server_row *r = out;
    memset(r, 0, sizeof *r);
    snprintf(r->host, sizeof r->host, "localhost");
    gethostname(r->host, sizeof r->host - 1);
    r->pid = (int)getpid();
    r->workers = fs_engine_n_workers(b->e);
    r->instances = (unsigned)fs_engine_list(b->e, NULL, 0);
    r->uptime_s = -1;
    double load = 0;
    for (unsigned w = 0; w < r->workers; w++) {
        fs_worker_info wi;
        if (fs_engine_worker_info(b->e, w, &wi) != FS_OK)
            continue;
        r->late_steps += wi.late_steps;
        r->slips += wi.slips;
        load += wi.load;
        if (r->n_worker_load < GW_MAX_WORKER_LOADS)
            r->worker_load[r->n_worker_load++] = wi.load;
    }
    r->load = r->workers ? load / r->workers : 0;
    return 1;
}

static const fs_model *model_of(void *impl, gw_iid gid)
{
    engine_be *b = impl;
    fs_instance_id id;
    fs_instance_info info;
    if (local_id(gid, &id) != 0 || fs_engine_instance_info(b->e, id, &info) != FS_OK)
        return NULL;
    return info.model;
}

static int can_create(void *impl, const fs_model *model)
{
    (void)impl;
    return model != NULL; /* every machine of the catalog */
}

/* Defaults plus overrides (catalog rules), finalized. Caller frees. */
static void *build_params(const fs_model *m, const json_t *over, gw_error *err)
{
    char why[sizeof err->message];
    void *p = fs_catalog_params(m, over, why, sizeof why);
    if (!p)
        gw_fail(err, GW_E_BAD_REQUEST, "%s", why);
    return p;
}

static int create(void *impl, const fs_model *m, const json_t *params, const gw_create_opts *o,
                  gw_iid *id_out, gw_error *err)
{
    engine_be *b = impl;
    if (o->has_server && o->server_id != 0)
        return gw_fail(err, GW_E_NOT_FOUND, "no server \"%u\" here", o->server_id);
    void *p = build_params(m, params, err);
    if (!p)
        return -1;
    fs_instance_options opt = o->engine; /* checked at the protocol edge */
    /* Over the gateway, only the lease holder drives a machine. */
    opt.require_lease = 1;
    fs_instance_id id;
    int rc = fs_engine_create_instance(b->e, m, p, &opt, &id);
    free(p);
    if (rc != FS_OK)
        return rc == FS_EINVAL ? gw_fail(err, GW_E_BAD_REQUEST, "%s", fs_engine_strerror(rc))
                               : gw_fail(err, GW_E_BACKEND, "%s", fs_engine_strerror(rc));
    *id_out = id;
    return 0;
}

static int destroy(void *impl, gw_iid ids, gw_error *err)
{
    engine_be *b = impl;
    ID_OR_FAIL(ids, id);
    int rc = fs_engine_destroy_instance(b->e, id);
    if (rc != FS_OK)
        return engine_fail(err, rc, ids);
    /* No state of it can arrive any more: forget its listener entry. */
    pthread_rwlock_wrlock(&b->mu);
    gw_idmap_del(&b->table, id);
    pthread_rwlock_unlock(&b->mu);
    return 0;
}

static int time_control(void *impl, gw_iid ids, gw_time_op op, double arg, gw_error *err)
{
    engine_be *b = impl;
    ID_OR_FAIL(ids, id);
    int rc;
    switch (op) {
    case GW_TIME_PAUSE:
        rc = fs_engine_pause(b->e, id);
        break;
    case GW_TIME_RESUME:
        rc = fs_engine_resume(b->e, id);
        break;
    case GW_TIME_STEP:
        rc = fs_engine_step(b->e, id, (uint32_t)arg);
        break;
    case GW_TIME_RESET:
        rc = fs_engine_reset(b->e, id);
        break;
    case GW_TIME_RATE:
        rc = fs_engine_set_rtf(b->e, id, arg);
        break;
    default:
        rc =
            fs_engine_set_lockstep(b->e, id, arg != 0, arg > 0 ? arg : 0, FS_LOCKSTEP_FALLBACK_RUN);
        break;
    }
    if (rc == FS_ESTATE)
        return gw_fail(err, GW_E_BAD_REQUEST,
                       "not allowed now: %s (step needs paused or lock-step)",
                       fs_engine_strerror(rc));
    return rc == FS_OK ? 0 : engine_fail(err, rc, ids);
}

static int take_lease(void *impl, gw_iid ids, uint64_t client, int force, gw_error *err)
{
    engine_be *b = impl;
    ID_OR_FAIL(ids, id);
    int rc = fs_engine_take_control(b->e, id, client_of(client), force);
    return rc == FS_OK ? 0 : engine_fail(err, rc, ids);
}

static int release_lease(void *impl, gw_iid ids, uint64_t client, gw_error *err)
{
    engine_be *b = impl;
    ID_OR_FAIL(ids, id);
    int rc = fs_engine_release_control(b->e, id, client_of(client));
    return rc == FS_OK ? 0 : engine_fail(err, rc, ids);
}

static int command(void *impl, gw_iid ids, const fs_model *m, uint64_t client, uint64_t seq,
                   const void *cmd, gw_error *err)
{
    engine_be *b = impl;
    ID_OR_FAIL(ids, id);
    int rc = fs_engine_command(b->e, id, client_of(client), seq, cmd, m->command_size);
    return rc == FS_OK ? 0 : engine_fail(err, rc, ids);
}

static void neutral_command(void *impl, gw_iid ids, const fs_model *m, void *cmd)
{
    engine_be *b = impl;
    fs_instance_id id;
    if (local_id(ids, &id) == 0)
        (void)fs_engine_hold_command(b->e, id, cmd, m->command_size);
}

static int watch(void *impl, gw_iid ids, int on, void *cookie, gw_error *err)
{
    engine_be *b = impl;
    ID_OR_FAIL(ids, id);
    pthread_rwlock_wrlock(&b->mu);
    int rc = 0;
    if (on)
        rc = gw_idmap_put(&b->table, id, cookie);
    else
        gw_idmap_del(&b->table, id);
    pthread_rwlock_unlock(&b->mu);
    /* Once the table entry is gone (under mu) no on_state can reach the cookie. */
    return rc ? gw_fail(err, GW_E_LIMIT, "too many watched instances") : 0;
}

static void want_rate(void *impl, gw_iid ids, double hz)
{
    engine_be *b = impl;
    fs_instance_id id;
    fs_instance_info info;
    if (local_id(ids, &id) != 0)
        return;
    double *own = gw_idmap_get(&b->raised, id);
    if (fs_engine_instance_info(b->e, id, &info) != FS_OK) {
        gw_idmap_del(&b->raised, id); /* gone */
        free(own);
        return;
    }
    double base = own ? *own : info.publish_hz;
    if (base == 0 || base < 0)
        return; /* every step already, or on-demand by choice of its creator */
    if (hz > base) {
        double *keep = own ? own : malloc(sizeof *keep);
        if (!keep || (!own && gw_idmap_put(&b->raised, id, keep) != 0)) {
            free(keep);
            return; /* cannot remember its own rate: do not raise it */
        }
        *keep = base;
        fs_engine_set_publish_hz(b->e, id, hz);
    } else if (own) {
        /* The subscribers that needed more have left: back to its own rate. */
        fs_engine_set_publish_hz(b->e, id, base);
        gw_idmap_del(&b->raised, id);
        free(own);
    }
}

static void snapshot(void *impl, gw_iid ids, void *cookie)
{
    engine_be *b = impl;
    fs_instance_id id;
    const fs_model *m = model_of(impl, ids);
    if (!m || local_id(ids, &id) != 0)
        return;
    void *obs = malloc(m->obs_size + 1);
    fs_state_record rec;
    if (obs && fs_engine_snapshot(b->e, id, &rec, obs, m->obs_size) == FS_OK) {
        gw_state_in st = {rec.step, rec.sim_time, rec.cmd_seq, obs};
        b->sink.on_state(cookie, &st);
    }
    free(obs);
}

static void client_gone(void *impl, uint64_t client, int reason)
{
    engine_be *b = impl;
    fs_engine_client_gone(b->e, client_of(client), reason);
}

static void hold_counts(void *impl, uint64_t *counts)
{
    engine_be *b = impl;
    fs_engine_hold_counts(b->e, counts);
}

static int hold(void *impl, gw_iid ids, uint64_t client, int reason, gw_error *err)
{
    engine_be *b = impl;
    ID_OR_FAIL(ids, id);
    int rc = fs_engine_hold(b->e, id, (fs_hold_reason)reason, client_of(client));
    return rc == FS_OK ? 0 : engine_fail(err, rc, ids);
}

static void destroy_backend(void *impl)
{
    engine_be *b = impl;
    if (b->listener >= 0)
        fs_engine_remove_listener(b->e, b->listener);
    for (unsigned i = 0; i < GW_IDMAP_CAP; i++)
        if (b->raised.slot[i].id != 0 && b->raised.slot[i].id != UINT64_MAX)
            free(b->raised.slot[i].value);
    pthread_rwlock_destroy(&b->mu);
    free(b);
}

static int fault(void *impl, gw_iid ids, const fs_fault *f, gw_error *err)
{
    engine_be *b = impl;
    ID_OR_FAIL(ids, id);
    int rc = fs_engine_fault(b->e, id, f);
    if (rc == FS_EFULL)
        return gw_fail(err, GW_E_LIMIT, "%d faults are waiting for the simulation", FS_FAULT_QUEUE);
    return rc == FS_OK ? 0 : engine_fail(err, rc, ids);
}

static int instance_params(void *impl, gw_iid gid, void *out, size_t size)
{
    engine_be *b = impl;
    fs_instance_id id;
    fs_instance_info info;
    if (local_id(gid, &id) != 0 || fs_engine_instance_info(b->e, id, &info) != FS_OK)
        return -1;
    if (!out)
        return 0;
    return fs_engine_instance_setup(b->e, id, out, size, NULL, 0) == FS_OK ? 0 : -1;
}

static const gw_backend_ops ENGINE_OPS = {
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
    .instance_params = instance_params,
    .fault = fault,
    .destroy_backend = destroy_backend,
};

int gw_backend_engine_init(gw_backend *be, struct fs_engine *engine, const gw_sink *sink,
                           gw_error *err)
{
    engine_be *b = calloc(1, sizeof *b);
    if (!b)
        return gw_fail(err, GW_E_INTERNAL, "out of memory");
    b->e = engine;
    b->sink = *sink;
    pthread_rwlock_init(&b->mu, NULL);
    fs_listener l = {
        .on_state = on_state, .on_event = on_event, .user = b, .on_pass_end = on_pass_end};
    b->listener = fs_engine_add_listener(engine, &l);
    if (b->listener < 0) {
        int rc = b->listener;
        pthread_rwlock_destroy(&b->mu);
        free(b);
        return gw_fail(err, GW_E_BACKEND, "engine listener: %s", fs_engine_strerror(rc));
    }
    be->ops = &ENGINE_OPS;
    be->impl = b;
    return 0;
}
