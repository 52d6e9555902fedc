/* gw_backend_dds.c — the gateway's backend over the DDS client library, so a
 * gateway without a local engine (fieldsimd --gateway-only) drives the
 * instances of every server in the domain.
 *
 * Leases: DDS leases belong to a DDS client id, and this gateway is one DDS
 * client. So the gateway holds the DDS lease on behalf of one of its
 * sessions and arbitrates among its own sessions here (lease table below);
 * other DDS clients are kept out by the servers as usual.
 *
 * Requests are blocking DDS request/replies with a short timeout
 * (GW_DDS_TIMEOUT_S). blocks() says so, and the gateway makes them from its
 * request thread (gw_async.c), never from the service thread: a dead server
 * delays the requests queued behind it (the DDS client serialises them), not
 * the gateway's clients. The directory copy and the lease table are shared by
 * the two threads under dir_mu, never held across a DDS call.
 *
 * The directory has no change notification: tick() polls it and reports a
 * change (instance set, pause, lock-step, lease, rate, hold) to the sink.
 * States arrive on a Cyclone thread (fs_dds_client_on_state), are converted
 * to the model's observation struct with wire.h and handed to the sink. The
 * latest raw sample of every instance is kept (state topics are volatile, so
 * the servers replay nothing) so that a new subscriber of a paused instance
 * gets it at once (snapshot). An instance that published nothing since this
 * gateway joined has no snapshot until it next publishes. */
#include "gw_backend.h"
#include "catalog.h"
#include "gw_idmap.h"

#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dds_client.h"
#include "engine.h" /* fs_hold_reason_name */

#define GW_DDS_TIMEOUT_S 1.0 /* DEFAULT [P] */
#define MAX_LIST         4096

typedef struct watch_t {
    void *cookie;
    fs_wire_machine machine;
    unsigned char *obs; /* scratch, used under mu */
} watch_t;

/* The latest state sample of one instance, as it came off the wire. */
typedef struct last_t {
    fs_wire_machine machine;
    int listed;             /* seen in the directory (a sample may come first) */
    unsigned char sample[]; /* fs_wire_machines[machine].state_size bytes */
} last_t;

typedef struct dds_be {
    fs_dds_client *c;
    gw_sink sink;
    fs_wire_map maps[FS_WIRE_N_MACHINES];
    int have_map[FS_WIRE_N_MACHINES];
    const fs_model *models[FS_WIRE_N_MACHINES]; /* the catalog's, by wire machine */
    pthread_mutex_t mu;                         /* guards watched and last */
    gw_idmap watched;                           /* instance -> watch_t* */
    gw_idmap last;                              /* instance -> last_t* */
    pthread_mutex_t dir_mu;                     /* guards leases and list */
    gw_idmap leases;                            /* instance -> (void*)session number */
    gw_idmap raised;             /* instance whose rate want_rate raised -> its own (double*) */
    gw_idmap starts;             /* instance -> start_t*: its lease reply's start command */
    fs_dds_instance_entry *list; /* scratch for directory copies */
    uint64_t dir_hash;           /* service thread only */
} dds_be;

/* The start command a server's OP_TAKE_CONTROL reply carried (flattened,
 * wire.h), kept from take_lease until the lease's first command is built
 * (neutral_command). */
typedef struct start_t {
    unsigned n;
    double v[fieldsim_START_MAX];
} start_t;

static uintptr_t lease_holder(dds_be *b, uint64_t id)
{
    pthread_mutex_lock(&b->dir_mu);
    uintptr_t h = (uintptr_t)gw_idmap_get(&b->leases, id);
    pthread_mutex_unlock(&b->dir_mu);
    return h;
}

static int lease_set(dds_be *b, uint64_t id, uintptr_t holder)
{
    pthread_mutex_lock(&b->dir_mu);
    int rc = 0;
    if (holder)
        rc = gw_idmap_put(&b->leases, id, (void *)holder);
    else
        gw_idmap_del(&b->leases, id);
    pthread_mutex_unlock(&b->dir_mu);
    return rc;
}

static int find_machine(const char *name, fs_wire_machine *out)
{
    for (int i = 0; i < FS_WIRE_N_MACHINES; i++)
        if (strcmp(fs_wire_machines[i].machine, name) == 0) {
            *out = (fs_wire_machine)i;
            return 0;
        }
    return -1;
}

static int reply_fail(gw_error *err, const fs_dds_reply *r, int rc)
{
    if (rc != 0)
        return gw_fail(err, GW_E_BACKEND, "DDS: %s", r->reason[0] ? r->reason : "no reply");
    switch (r->status) {
    case fieldsim_STATUS_OK:
        return 0;
    case fieldsim_STATUS_UNKNOWN_INSTANCE:
        return gw_fail(err, GW_E_NOT_FOUND, "no such instance (%s)", r->reason);
    case fieldsim_STATUS_UNKNOWN_MACHINE:
        return gw_fail(err, GW_E_NOT_FOUND, "%s", r->reason);
    case fieldsim_STATUS_NOT_HOLDER:
        return gw_fail(err, GW_E_LEASE_HELD, "another client holds the lease (%s)", r->reason);
    case fieldsim_STATUS_BAD_REQUEST:
    case fieldsim_STATUS_BAD_OVERRIDES:
        return gw_fail(err, GW_E_BAD_REQUEST, "%s", r->reason);
    default:
        return gw_fail(err, GW_E_BACKEND, "%s", r->reason);
    }
}

/* Look one instance up in the directory. 0 if listed. */
static int lookup(dds_be *b, uint64_t id, fs_dds_instance_entry *out)
{
    int rc = -1;
    pthread_mutex_lock(&b->dir_mu);
    int n = fs_dds_list_instances(b->c, b->list, MAX_LIST);
    for (int i = 0; i < n && i < MAX_LIST; i++)
        if (b->list[i].info.instance == id) {
            *out = b->list[i];
            out->info.overrides = out->overrides;
            rc = 0;
            break;
        }
    pthread_mutex_unlock(&b->dir_mu);
    return rc;
}

static void on_state(void *user, fs_wire_machine machine, const void *sample)
{
    dds_be *b = user;
    const fs_wire_types *t = &fs_wire_machines[machine];
    uint64_t id = *fs_wire_state_instance(t, (void *)sample);
    pthread_mutex_lock(&b->mu);
    last_t *l = gw_idmap_get(&b->last, id);
    if (l && l->machine != machine) { /* cannot happen: ids are unique */
        gw_idmap_del(&b->last, id);
        free(l);
        l = NULL;
    }
    if (!l && (l = malloc(sizeof *l + t->state_size)) != NULL) {
        l->machine = machine;
        l->listed = 0;
        if (gw_idmap_put(&b->last, id, l) != 0) {
            free(l); /* directory full: no snapshot for this one */
            l = NULL;
        }
    }
    if (l)
        memcpy(l->sample, sample, t->state_size);
    watch_t *w = b->watched.used ? gw_idmap_get(&b->watched, id) : NULL;
    if (w && w->machine == machine && b->have_map[machine]) {
        const fieldsim_StateHeader *h = fs_wire_state_hdr(t, (void *)sample);
        fs_wire_state_to_obs(&b->maps[machine], sample, w->obs);
        gw_state_in st = {h->step, h->sim_time, h->cmd_seq, w->obs};
        b->sink.on_state(w->cookie, &st);
    }
    pthread_mutex_unlock(&b->mu);
}

static size_t list_servers(void *impl, gw_server_row *out, size_t cap)
{
    dds_be *b = impl;
    fieldsim_ServerInfo si[256];
    int n = fs_dds_list_servers(b->c, si, 256);
    for (int i = 0; i < n && i < 256 && (size_t)i < cap; i++) {
        gw_server_row *r = &out[i];
        memset(r, 0, sizeof *r);
        r->server_id = si[i].server_id;
        snprintf(r->host, sizeof r->host, "%s", si[i].host);
        r->pid = (int)si[i].pid;
        snprintf(r->version, sizeof r->version, "%s", si[i].version);
        r->workers = si[i].workers;
        r->instances = si[i].instances;
        r->load = si[i].load;
        r->late_steps = si[i].late_steps;
        r->slips = si[i].slips;
        r->uptime_s = si[i].uptime;
    }
    return n > 0 ? (size_t)n : 0;
}

/* The static name of a hold reason a directory entry carries (NULL: none,
 * or one this build does not know). */
static const char *hold_reason_of(const char *wire)
{
    for (int k = FS_HOLD_NONE + 1; wire[0] && k < FS_HOLD_N; k++)
        if (strcmp(wire, fs_hold_reason_name((fs_hold_reason)k)) == 0)
            return fs_hold_reason_name((fs_hold_reason)k);
    return NULL;
}

static void row_of(const fieldsim_InstanceInfo *in, gw_instance_row *r)
{
    *r = (gw_instance_row){
        .id = in->instance,
        .model = fs_catalog_find(in->machine),
        .server_id = in->server_id,
        .status = in->lockstep ? "lockstep"
                  : in->paused ? "paused"
                               : "running",
        .step = in->step,
        .sim_time = in->sim_time,
        .dt = in->dt,
        .rtf = in->rate,
        .publish_hz = in->publish_hz,
        .lockstep = in->lockstep,
        .leased = in->controller[0] != 0,
        .late_steps = in->late_steps,
        .worst_lateness_s = in->worst_late,
        .hold_reason = hold_reason_of(in->hold_reason),
        .held_since = in->held_since,
    };
}

static size_t list_instances(void *impl, gw_instance_row *out, size_t cap)
{
    dds_be *b = impl;
    pthread_mutex_lock(&b->dir_mu);
    int n = fs_dds_list_instances(b->c, b->list, MAX_LIST);
    size_t k = 0;
    for (int i = 0; i < n && i < MAX_LIST; i++) {
        if (!fs_catalog_find(b->list[i].info.machine))
            continue; /* a machine this build does not know */
        if (k < cap)
            row_of(&b->list[i].info, &out[k]);
        k++;
    }
    pthread_mutex_unlock(&b->dir_mu);
    return k;
}

static const fs_model *model_of(void *impl, gw_iid id)
{
    dds_be *b = impl;
    fs_dds_instance_entry e;
    if (lookup(b, id, &e))
        return NULL;
    return fs_catalog_find(e.info.machine);
}

/* The wire machine of a catalog model, or -1 (not carried over DDS). */
static int wire_of(const dds_be *b, const fs_model *model)
{
    for (int i = 0; i < FS_WIRE_N_MACHINES; i++)
        if (b->have_map[i] && b->models[i] == model)
            return i;
    return -1;
}

static int can_create(void *impl, const fs_model *model)
{
    return wire_of(impl, model) >= 0;
}

static int create(void *impl, const fs_model *model, const json_t *params, const gw_create_opts *o,
                  gw_iid *id_out, gw_error *err)
{
    dds_be *b = impl;
    char *over = params ? json_dumps(params, JSON_COMPACT) : NULL;
    uint64_t id = 0;
    fs_dds_reply r;
    memset(&r, 0, sizeof r);
    /* No server named: the least loaded (server_id 0 in the request). */
    uint32_t server_id = o->has_server ? o->server_id : 0;
    int rc =
        fs_dds_create(b->c, server_id, model->name, over, o->has_dt ? o->engine.dt : 0,
                      o->has_rtf ? o->engine.rtf : -1, o->has_publish_hz ? o->engine.publish_hz : 0,
                      GW_DDS_TIMEOUT_S * 2, &id, &r);
    free(over);
    if (rc != 0 || r.status != fieldsim_STATUS_OK)
        return reply_fail(err, &r, rc != 0 ? -1 : 0) ? -1 : gw_fail(err, GW_E_BACKEND, "create");
    *id_out = id;
    /* The server answers before it writes the instance's InstanceInfo (its
     * directory goes out on its own thread, within event_coalesce), and the
     * two arrive on different topics. A client that has the id may list,
     * watch or lease the instance at once, and those read the directory: so
     * the create is answered when the entry is here. Past the timeout the
     * create still succeeded (its server said so); a late entry then shows
     * up on the next tick. */
    (void)fs_dds_wait_instance(b->c, id, true, GW_DDS_TIMEOUT_S, NULL);
    if (o->engine.start_paused)
        fs_dds_simple(b->c, fieldsim_OP_PAUSE, id, GW_DDS_TIMEOUT_S, &r);
    if (o->engine.lockstep) {
        fieldsim_Request q;
        fs_dds_request_init(&q, fieldsim_OP_LOCKSTEP, id);
        q.lockstep_on = true;
        q.lockstep_timeout = o->has_lockstep_timeout ? o->engine.lockstep_timeout_s : 1.0;
        q.lockstep_fallback = fieldsim_FALLBACK_RUN;
        fs_dds_request(b->c, &q, GW_DDS_TIMEOUT_S, &r);
    }
    b->sink.on_directory(b->sink.ctx);
    return 0;
}

static int simple(dds_be *b, fieldsim_Op op, gw_iid id, gw_error *err)
{
    fs_dds_reply r;
    memset(&r, 0, sizeof r);
    int rc = fs_dds_simple(b->c, op, id, GW_DDS_TIMEOUT_S, &r);
    if (rc == 0 && r.status == fieldsim_STATUS_OK) {
        b->sink.on_directory(b->sink.ctx);
        return 0;
    }
    return reply_fail(err, &r, rc);
}

static int destroy(void *impl, gw_iid id, gw_error *err)
{
    dds_be *b = impl;
    if (simple(b, fieldsim_OP_DESTROY, id, err) != 0)
        return -1;
    lease_set(b, id, 0);
    return 0;
}

static int time_control(void *impl, gw_iid id, gw_time_op op, double arg, gw_error *err)
{
    dds_be *b = impl;
    fieldsim_Request q;
    switch (op) {
    case GW_TIME_PAUSE:
        return simple(b, fieldsim_OP_PAUSE, id, err);
    case GW_TIME_RESUME:
        return simple(b, fieldsim_OP_RESUME, id, err);
    case GW_TIME_RESET:
        return simple(b, fieldsim_OP_RESET, id, err);
    case GW_TIME_STEP:
        fs_dds_request_init(&q, fieldsim_OP_STEP, id);
        q.steps = (uint32_t)arg;
        break;
    case GW_TIME_RATE:
        fs_dds_request_init(&q, fieldsim_OP_SET_RATE, id);
        q.rate = arg;
        break;
    default:
        fs_dds_request_init(&q, fieldsim_OP_LOCKSTEP, id);
        q.lockstep_on = arg != 0;
        q.lockstep_timeout = arg > 0 ? arg : 1.0;
        q.lockstep_fallback = fieldsim_FALLBACK_RUN;
        break;
    }
    fs_dds_reply r;
    memset(&r, 0, sizeof r);
    int rc = fs_dds_request(b->c, &q, GW_DDS_TIMEOUT_S, &r);
    if (rc == 0 && r.status == fieldsim_STATUS_OK) {
        b->sink.on_directory(b->sink.ctx);
        return 0;
    }
    return reply_fail(err, &r, rc);
}

static int take_lease(void *impl, gw_iid id, uint64_t client, int force, gw_error *err)
{
    dds_be *b = impl;
    /* Leases change on the request thread only, so holder stays valid. */
    uintptr_t holder = lease_holder(b, id);
    if (holder && holder != client && !force)
        return gw_fail(err, GW_E_LEASE_HELD, "another client holds the lease of \"%llu\"",
                       (unsigned long long)id);
    /* Asked of the server even when this gateway already holds the DDS lease
     * (taking it again is a no-op there): the server may have ended it
     * meanwhile, when it lost sight of this participant (a link down longer
     * than the DDS lease), and then drops our commands until we take it
     * again. */
    fs_dds_reply r;
    memset(&r, 0, sizeof r);
    int rc = fs_dds_simple(b->c, fieldsim_OP_TAKE_CONTROL, id, GW_DDS_TIMEOUT_S, &r);
    if (rc != 0 || r.status != fieldsim_STATUS_OK)
        return reply_fail(err, &r, rc);
    b->sink.on_directory(b->sink.ctx);
    start_t *st = r.start_count ? malloc(sizeof *st) : NULL;
    if (st) {
        st->n = r.start_count;
        memcpy(st->v, r.start_command, sizeof st->v);
    }
    pthread_mutex_lock(&b->dir_mu);
    free(gw_idmap_get(&b->starts, id));
    gw_idmap_del(&b->starts, id);
    if (st && gw_idmap_put(&b->starts, id, st) != 0)
        free(st);
    pthread_mutex_unlock(&b->dir_mu);
    if (lease_set(b, id, (uintptr_t)client) != 0)
        return gw_fail(err, GW_E_LIMIT, "too many leases");
    return 0;
}

static int release_lease(void *impl, gw_iid id, uint64_t client, gw_error *err)
{
    dds_be *b = impl;
    if (lease_holder(b, id) != client)
        return gw_fail(err, GW_E_NO_LEASE, "you do not hold the lease of \"%llu\"",
                       (unsigned long long)id);
    lease_set(b, id, 0);
    return simple(b, fieldsim_OP_RELEASE_CONTROL, id, err);
}

static int command(void *impl, gw_iid id, const fs_model *model, uint64_t client, uint64_t seq,
                   const void *cmd, gw_error *err)
{
    dds_be *b = impl;
    if (lease_holder(b, id) != client)
        return gw_fail(err, GW_E_NO_LEASE, "you do not hold the lease of \"%llu\"",
                       (unsigned long long)id);
    int m = wire_of(b, model);
    if (m < 0)
        return gw_fail(err, GW_E_BACKEND, "%s is not carried over DDS", model->name);
    const fs_wire_types *t = &fs_wire_machines[m];
    unsigned char *sample = calloc(1, t->command_size);
    if (!sample)
        return gw_fail(err, GW_E_INTERNAL, "out of memory");
    *fs_wire_command_instance(t, sample) = id;
    fs_wire_command_hdr(t, sample)->seq = seq;
    fs_wire_command_to_wire(&b->maps[m], cmd, sample);
    int rc = fs_dds_send_command(b->c, (fs_wire_machine)m, sample);
    free(sample);
    return rc == 0 ? 0 : gw_fail(err, GW_E_BACKEND, "DDS write failed");
}

/* The command a new lease of a remote instance starts from: the start
 * command its server's lease reply carried — the hold computed from the
 * instance's live state, with the counters it last acted on and its
 * overrides (docs/dds.md, "Starting from the hold") — taken once. Without
 * one (a server that sends none, a reply that does not fit the model) the
 * hold of the instance's initial state under the overrides its directory
 * entry carries (model->command_neutral). */
static void neutral_command(void *impl, gw_iid id, const fs_model *m, void *cmd)
{
    dds_be *b = impl;
    pthread_mutex_lock(&b->dir_mu);
    start_t *st = gw_idmap_get(&b->starts, id);
    gw_idmap_del(&b->starts, id);
    pthread_mutex_unlock(&b->dir_mu);
    int have = st && fs_wire_command_unflatten(m, st->v, st->n, cmd) == 0;
    free(st);
    if (have)
        return;
    fs_dds_instance_entry e;
    char why[200];
    if (lookup(b, id, &e) || fs_catalog_start_command(m, e.info.overrides, cmd, why, sizeof why))
        (void)fs_catalog_start_command(m, NULL, cmd, why, sizeof why);
}

static int watch(void *impl, gw_iid id, int on, void *cookie, gw_error *err)
{
    dds_be *b = impl;
    fs_dds_instance_entry e;
    fs_wire_machine m;
    if (!on) {
        pthread_mutex_lock(&b->mu);
        watch_t *w = gw_idmap_get(&b->watched, id);
        gw_idmap_del(&b->watched, id);
        pthread_mutex_unlock(&b->mu);
        if (w)
            free(w->obs);
        free(w);
        return 0;
    }
    if (lookup(b, id, &e) || find_machine(e.info.machine, &m))
        return gw_fail(err, GW_E_NOT_FOUND, "no instance \"%llu\"", (unsigned long long)id);
    const fs_model *model = fs_catalog_find(e.info.machine);
    watch_t *w = calloc(1, sizeof *w);
    if (!w || !model || !(w->obs = calloc(1, model->obs_size + 1))) {
        free(w);
        return gw_fail(err, GW_E_INTERNAL, "out of memory");
    }
    w->cookie = cookie;
    w->machine = m;
    pthread_mutex_lock(&b->mu);
    watch_t *old = gw_idmap_get(&b->watched, id);
    int rc = gw_idmap_put(&b->watched, id, w);
    pthread_mutex_unlock(&b->mu);
    if (old) {
        free(old->obs);
        free(old);
    }
    if (rc) {
        free(w->obs);
        free(w);
        return gw_fail(err, GW_E_LIMIT, "too many watched instances");
    }
    return 0;
}

static void want_rate(void *impl, gw_iid id, double hz)
{
    dds_be *b = impl;
    fs_dds_instance_entry e;
    pthread_mutex_lock(&b->dir_mu);
    double *own = gw_idmap_get(&b->raised, id);
    pthread_mutex_unlock(&b->dir_mu);
    if (lookup(b, id, &e)) {
        if (own) { /* gone */
            pthread_mutex_lock(&b->dir_mu);
            gw_idmap_del(&b->raised, id);
            pthread_mutex_unlock(&b->dir_mu);
            free(own);
        }
        return;
    }
    double base = own ? *own : e.info.publish_hz;
    double ask;
    if (hz > base) {
        double *keep = own ? own : malloc(sizeof *keep);
        pthread_mutex_lock(&b->dir_mu);
        int ok = keep && (own || gw_idmap_put(&b->raised, id, keep) == 0);
        pthread_mutex_unlock(&b->dir_mu);
        if (!ok) {
            free(keep);
            return; /* cannot remember its own rate: do not raise it */
        }
        *keep = base;
        ask = hz;
    } else if (own) {
        /* The subscribers that needed more have left: back to its own rate. */
        pthread_mutex_lock(&b->dir_mu);
        gw_idmap_del(&b->raised, id);
        pthread_mutex_unlock(&b->dir_mu);
        free(own);
        ask = base;
    } else {
        return;
    }
    fieldsim_Request q;
    fs_dds_request_init(&q, fieldsim_OP_SET_PUBLISH, id);
    q.publish_hz = ask;
    fs_dds_reply r;
    fs_dds_request(b->c, &q, GW_DDS_TIMEOUT_S, &r);
}

static void snapshot(void *impl, gw_iid id, void *cookie)
{
    dds_be *b = impl;
    pthread_mutex_lock(&b->mu);
    last_t *l = gw_idmap_get(&b->last, id);
    watch_t *w = gw_idmap_get(&b->watched, id);
    /* Converted into the watch's scratch (it has the model's size); under mu
     * as on_state does, so the two never share it at once. */
    if (l && w && w->machine == l->machine && b->have_map[l->machine]) {
        const fs_wire_types *t = &fs_wire_machines[l->machine];
        const fieldsim_StateHeader *h = fs_wire_state_hdr(t, l->sample);
        fs_wire_state_to_obs(&b->maps[l->machine], l->sample, w->obs);
        gw_state_in st = {h->step, h->sim_time, h->cmd_seq, w->obs};
        b->sink.on_state(cookie, &st);
    }
    pthread_mutex_unlock(&b->mu);
}

/* Forget the last states of instances that were listed and are no longer
 * (destroyed). One not yet listed is kept: its first state (published at
 * create) can arrive before its InstanceInfo. Service thread. */
static void forget_gone(dds_be *b, int n)
{
    pthread_mutex_lock(&b->mu);
    for (unsigned i = 0; i < GW_IDMAP_CAP && b->last.used; i++) {
        gw_idmap_slot *s = &b->last.slot[i];
        if (!s->id || s->id == UINT64_MAX)
            continue;
        last_t *l = s->value;
        int listed = 0;
        for (int k = 0; k < n && k < MAX_LIST && !listed; k++)
            listed = b->list[k].info.instance == s->id;
        if (listed) {
            l->listed = 1;
        } else if (l->listed) {
            free(l);
            gw_idmap_del(&b->last, s->id);
        }
    }
    pthread_mutex_unlock(&b->mu);
}

static int blocks(void *impl, gw_iid id, const gw_create_opts *options)
{
    (void)impl, (void)id, (void)options;
    return 1; /* every request is a DDS round trip */
}

static uint64_t late_steps(void *impl)
{
    dds_be *b = impl;
    fieldsim_ServerInfo si[256];
    int n = fs_dds_list_servers(b->c, si, 256);
    uint64_t sum = 0;
    for (int i = 0; i < n && i < 256; i++)
        sum += si[i].late_steps;
    return sum;
}

/* FNV-1a over what a directory watcher cares about (not step/sim time). */
static uint64_t fnv(uint64_t h, const void *p, size_t n)
{
    const unsigned char *c = p;
    for (size_t i = 0; i < n; i++)
        h = (h ^ c[i]) * 0x100000001b3ull;
    return h;
}

static void tick(void *impl)
{
    dds_be *b = impl;
    /* The replies to other clients (every client receives every Reply). */
    (void)fs_dds_client_drop_replies(b->c);
    pthread_mutex_lock(&b->dir_mu);
    int n = fs_dds_list_instances(b->c, b->list, MAX_LIST);
    uint64_t h = 0xcbf29ce484222325ull;
    for (int i = 0; i < n && i < MAX_LIST; i++) {
        const fieldsim_InstanceInfo *in = &b->list[i].info;
        h = fnv(h, &in->instance, sizeof in->instance);
        h = fnv(h, &in->paused, sizeof in->paused);
        h = fnv(h, &in->lockstep, sizeof in->lockstep);
        h = fnv(h, &in->rate, sizeof in->rate);
        h = fnv(h, in->controller, strlen(in->controller) + 1);
        h = fnv(h, in->hold_reason, strlen(in->hold_reason) + 1);
        h = fnv(h, &in->held_since, sizeof in->held_since);
    }
    fieldsim_ServerInfo si[256];
    int ns = fs_dds_list_servers(b->c, si, 256);
    for (int i = 0; i < ns && i < 256; i++)
        h = fnv(h, &si[i].server_id, sizeof si[i].server_id);
    int changed = h != b->dir_hash;
    if (changed)
        forget_gone(b, n); /* b->list is still this listing (dir_mu held) */
    pthread_mutex_unlock(&b->dir_mu);
    if (changed) {
        b->dir_hash = h;
        b->sink.on_directory(b->sink.ctx);
    }
}

static void destroy_backend(void *impl)
{
    dds_be *b = impl;
    fs_dds_client_on_state(b->c, NULL, NULL);
    for (unsigned i = 0; i < GW_IDMAP_CAP; i++) {
        gw_idmap_slot *s = &b->watched.slot[i];
        if (s->id && s->id != UINT64_MAX) {
            watch_t *w = s->value;
            free(w->obs);
            free(w);
        }
        s = &b->last.slot[i];
        if (s->id && s->id != UINT64_MAX)
            free(s->value);
        s = &b->raised.slot[i];
        if (s->id && s->id != UINT64_MAX)
            free(s->value);
        s = &b->starts.slot[i];
        if (s->id && s->id != UINT64_MAX)
            free(s->value);
    }
    pthread_mutex_destroy(&b->mu);
    pthread_mutex_destroy(&b->dir_mu);
    free(b->list);
    free(b);
}

static const gw_backend_ops DDS_OPS = {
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
    .tick = tick,
    .blocks = blocks,
    .destroy_backend = destroy_backend,
};

int gw_backend_dds_init(gw_backend *be, fs_dds_client *dds_client, const gw_sink *sink,
                        gw_error *err)
{
    dds_be *b = calloc(1, sizeof *b);
    if (!b || !(b->list = calloc(MAX_LIST, sizeof *b->list))) {
        free(b);
        return gw_fail(err, GW_E_INTERNAL, "out of memory");
    }
    b->c = dds_client;
    b->sink = *sink;
    pthread_mutex_init(&b->mu, NULL);
    pthread_mutex_init(&b->dir_mu, NULL);
    for (int i = 0; i < FS_WIRE_N_MACHINES; i++) {
        const fs_model *m = fs_catalog_find(fs_wire_machines[i].machine);
        char why[256];
        b->models[i] = m;
        if (m && fs_wire_map_build(&b->maps[i], m, &fs_wire_machines[i], why, sizeof why) >= 0)
            b->have_map[i] = 1;
    }
    if (fs_dds_client_on_state(b->c, on_state, b) != 0) {
        pthread_mutex_destroy(&b->mu);
        pthread_mutex_destroy(&b->dir_mu);
        free(b->list);
        free(b);
        return gw_fail(err, GW_E_BACKEND, "cannot follow DDS states");
    }
    be->ops = &DDS_OPS;
    be->impl = b;
    return 0;
}
