/* engine.c — the public API: engine lifetime, the instance registry, time
 * control, commands and leases. Everything here runs on control threads
 * (transports, tests); requests reach the workers through atomics in
 * fs_instance.ctl and the workers' inboxes, never by making a worker wait.
 *
 * Locks (in this order): e->ctl_mu (create / destroy / start / stop /
 * listeners) → e->reg_lock (the registry; read-locked by every lookup,
 * write-locked only to insert or remove) → inst->mu (producers and control
 * requests of one instance). No worker takes any of them.
 */
#include "engine_internal.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#define ALIGN64(n) (((n) + 63u) & ~(size_t)63u)

/* ---- Results and names -------------------------------------------------- */

const char *fs_engine_strerror(int result)
{
    switch (result) {
    case FS_OK:
        return "ok";
    case FS_ENOINST:
        return "no such instance";
    case FS_EINVAL:
        return "invalid argument";
    case FS_ELEASE:
        return "control lease held by another client";
    case FS_ENOTHOLDER:
        return "client does not hold the control lease";
    case FS_EFULL:
        return "capacity reached";
    case FS_ESTATE:
        return "not allowed in the current mode";
    case FS_ENOMEM:
        return "out of memory";
    case FS_EPARAMS:
        return "parameters rejected";
    default:
        return "unknown error";
    }
}

const char *fs_instance_status_name(fs_instance_status s)
{
    switch (s) {
    case FS_STATUS_RUNNING:
        return "running";
    case FS_STATUS_PAUSED:
        return "paused";
    case FS_STATUS_STEPPING:
        return "stepping";
    case FS_STATUS_LOCKSTEP:
        return "lockstep";
    }
    return "unknown";
}

/* ---- Engine lifetime ---------------------------------------------------- */

void fs_engine_config_default(fs_engine_config *c)
{
    memset(c, 0, sizeof *c);
}

static void config_resolve(fs_engine_config *c)
{
    if (c->n_workers == 0) {
        long n = sysconf(_SC_NPROCESSORS_ONLN);
        c->n_workers = n > 0 ? (unsigned)n : 1;
    }
    if (c->max_instances == 0)
        c->max_instances = 4096;
    if (c->max_listeners == 0)
        c->max_listeners = 8;
    if (c->max_backlog == 0)
        c->max_backlog = 10;
    if (c->afap_slice_s == 0)
        c->afap_slice_s = 0.0005;
    c->pin_workers = c->pin_workers != 0;
    c->private_params = c->private_params != 0;
    c->ungrouped = c->ungrouped != 0;
}

fs_engine *fs_engine_create(const fs_engine_config *config, char *err, size_t errlen)
{
    fs_engine_config c;
    if (config)
        c = *config;
    else
        fs_engine_config_default(&c);
    config_resolve(&c);
    const char *bad = NULL;
    if (c.n_workers > 256)
        bad = "n_workers must be at most 256";
    else if (c.max_instances > (1u << 20))
        bad = "max_instances must be at most 1048576";
    else if (c.max_listeners > 64)
        bad = "max_listeners must be at most 64";
    else if (c.max_backlog > 100000)
        bad = "max_backlog must be at most 100000";
    else if (!(c.afap_slice_s > 0 && c.afap_slice_s <= 1.0))
        bad = "afap_slice_s must be in (0, 1] s";
    else if (c.rt_priority < 0 || c.rt_priority > 99)
        bad = "rt_priority must be 0 (normal) or 1..99 (SCHED_FIFO)";
    if (bad) {
        if (err && errlen)
            snprintf(err, errlen, "engine config: %s", bad);
        return NULL;
    }
    fs_engine *e = calloc(1, sizeof *e);
    if (!e)
        goto oom;
    e->cfg = c;
    pthread_mutex_init(&e->ctl_mu, NULL);
    pthread_rwlock_init(&e->reg_lock, NULL);
    pthread_rwlock_init(&e->ls_lock, NULL);
    pthread_mutex_init(&e->cost_mu, NULL);
    pthread_mutex_init(&e->params_mu, NULL);
    e->slots = calloc(c.max_instances, sizeof *e->slots);
    e->slot_gen = calloc(c.max_instances, sizeof *e->slot_gen);
    e->listeners = calloc(c.max_listeners, sizeof *e->listeners);
    /* Aligned: no two workers share a cache line (fs_worker). */
    e->workers = aligned_alloc(FS_CACHE_LINE, c.n_workers * sizeof *e->workers);
    if (!e->slots || !e->slot_gen || !e->listeners || !e->workers)
        goto oom;
    memset(e->workers, 0, c.n_workers * sizeof *e->workers);
    for (unsigned i = 0; i < c.n_workers; i++) {
        e->n_workers = i + 1;
        if (fs_worker_init(&e->workers[i], e, i) != 0)
            goto oom;
    }
    return e;
oom:
    if (err && errlen)
        snprintf(err, errlen, "engine: out of memory");
    fs_engine_destroy(e);
    return NULL;
}

int fs_engine_start(fs_engine *e)
{
    if (!e)
        return FS_EINVAL;
    if (fs_on_worker_thread(e))
        return FS_ESTATE;
    int rc = FS_OK;
    pthread_mutex_lock(&e->ctl_mu);
    if (!e->running) {
        for (unsigned i = 0; i < e->n_workers; i++) {
            int err = fs_worker_start(&e->workers[i]);
            if (err != 0) {
                for (unsigned j = 0; j < i; j++)
                    fs_worker_stop(&e->workers[j]);
                rc = err == EPERM ? FS_EPERM : FS_ENOMEM;
                break;
            }
        }
        e->running = rc == FS_OK;
    }
    pthread_mutex_unlock(&e->ctl_mu);
    return rc;
}

void fs_engine_stop(fs_engine *e)
{
    if (!e || fs_on_worker_thread(e))
        return;
    pthread_mutex_lock(&e->ctl_mu);
    if (e->running) {
        for (unsigned i = 0; i < e->n_workers; i++)
            fs_worker_stop(&e->workers[i]);
        e->running = 0;
    }
    pthread_mutex_unlock(&e->ctl_mu);
}

void fs_engine_destroy(fs_engine *e)
{
    if (!e || fs_on_worker_thread(e))
        return; /* from a listener: refusing beats freeing the running worker */
    if (e->workers)
        fs_engine_stop(e);
    for (unsigned s = 0; e->slots && s < e->cfg.max_instances; s++) {
        fs_instance_id id = 0;
        pthread_rwlock_rdlock(&e->reg_lock);
        if (e->slots[s])
            id = e->slots[s]->id;
        pthread_rwlock_unlock(&e->reg_lock);
        if (id)
            fs_engine_destroy_instance(e, id);
    }
    for (unsigned i = 0; e->workers && i < e->n_workers; i++)
        fs_worker_fini(&e->workers[i]);
    free(e->workers);
    free(e->listeners);
    free(e->slot_gen);
    free(e->slots);
    pthread_mutex_destroy(&e->cost_mu);
    pthread_mutex_destroy(&e->params_mu);
    pthread_rwlock_destroy(&e->ls_lock);
    pthread_rwlock_destroy(&e->reg_lock);
    pthread_mutex_destroy(&e->ctl_mu);
    free(e);
}

unsigned fs_engine_n_workers(const fs_engine *e)
{
    return e ? e->n_workers : 0;
}

/* ---- Registry ----------------------------------------------------------- */

/* Caller holds reg_lock. Ids are gen * capacity + slot + 1. */
static fs_instance *lookup(fs_engine *e, fs_instance_id id)
{
    if (id == 0)
        return NULL;
    fs_instance *in = e->slots[(id - 1) % e->cfg.max_instances];
    return in && in->id == id ? in : NULL;
}

static fs_instance_id make_id(fs_engine *e, unsigned slot)
{
    uint64_t cap = e->cfg.max_instances;
    uint64_t id = (uint64_t)e->slot_gen[slot] * cap + slot + 1;
    if (id > UINT32_MAX) { /* the id space wrapped: start this slot over */
        e->slot_gen[slot] = 0;
        id = slot + 1;
    }
    e->slot_gen[slot]++;
    return (fs_instance_id)id;
}

/* 0 (as fast as possible) or a factor in [FS_RTF_MIN, FS_RTF_MAX]: outside
 * that range the pacing period dt·1e9/rtf overflows int64 nanoseconds (a DDS
 * peer once sent 1e-320) or rounds to zero. */
static int rtf_valid(double rtf)
{
    return rtf == 0.0 || (isfinite(rtf) && rtf >= FS_RTF_MIN && rtf <= FS_RTF_MAX);
}

static int options_valid(fs_instance_options *o)
{
    if (o->dt == 0)
        o->dt = 0.001;
    if (o->lockstep_timeout_s == 0)
        o->lockstep_timeout_s = 1.0;
    /* dt below FS_OPT_DT_MIN makes the placement cost (cost / dt) overflow. */
    return isfinite(o->dt) && o->dt >= FS_OPT_DT_MIN && o->dt <= 1.0 && rtf_valid(o->rtf) &&
           !isnan(o->publish_hz) && isfinite(o->lockstep_timeout_s) && o->lockstep_timeout_s > 0 &&
           o->lockstep_timeout_s < 1e6 &&
           (o->lockstep_fallback == FS_LOCKSTEP_FALLBACK_RUN ||
            o->lockstep_fallback == FS_LOCKSTEP_FALLBACK_PAUSE);
}

/* One block per instance: the struct, then state, initial state,
 * observation, snapshot observation, snapshot state and command (for the
 * hold), the worker's hold scratch and the mailbox slots, 64-byte aligned.
 * The params are the shared copy `pb` (params.c). */
static fs_instance *instance_alloc(const fs_model *m, fs_params_block *pb,
                                   const fs_instance_options *o)
{
    size_t off_state = ALIGN64(sizeof(fs_instance));
    size_t off_state0 = off_state + ALIGN64(m->state_size);
    size_t off_obs = off_state0 + ALIGN64(m->state_size);
    size_t off_snap = off_obs + ALIGN64(m->obs_size);
    size_t off_snap_state = off_snap + ALIGN64(m->obs_size);
    size_t off_snap_cmd = off_snap_state + ALIGN64(m->state_size);
    size_t off_hold_cmd = off_snap_cmd + ALIGN64(m->command_size);
    size_t off_mbox = off_hold_cmd + ALIGN64(m->command_size);
    size_t total = off_mbox + ALIGN64(fs_mailbox_bytes(m->command_size));
    unsigned char *block = aligned_alloc(64, total);
    void *neutral = malloc(m->command_size ? m->command_size : 1);
    if (!block || !neutral) {
        free(block);
        free(neutral);
        return NULL;
    }
    memset(block, 0, total);
    fs_instance *in = (fs_instance *)block;
    in->model = m;
    in->dt = o->dt;
    in->require_lease = o->require_lease;
    in->memory_bytes = total;
    in->pblock = pb;
    in->params = pb->data;
    in->state = block + off_state;
    in->state0 = block + off_state0;
    in->obs = block + off_obs;
    in->snap_obs = block + off_snap;
    in->snap_state = block + off_snap_state;
    in->snap_cmd = block + off_snap_cmd;
    in->hold_cmd = block + off_hold_cmd;
    if (o->initial_state)
        memcpy(in->state0, o->initial_state, m->state_size);
    else
        m->state_init(in->params, in->state0);
    memcpy(in->state, in->state0, m->state_size);
    memcpy(in->snap_state, in->state0, m->state_size);
    m->command_neutral(in->params, neutral);
    memcpy(in->snap_cmd, neutral, m->command_size);
    fs_mailbox_init(&in->mbox, block + off_mbox, m->command_size, neutral);
    free(neutral);
    pthread_mutex_init(&in->mu, NULL);
    pthread_mutex_init(&in->snap_mu, NULL);

    atomic_store(&in->ctl.paused, o->start_paused ? 1 : 0);
    atomic_store(&in->ctl.lockstep, o->lockstep ? 1 : 0);
    atomic_store(&in->ctl.fallback, (int)o->lockstep_fallback);
    atomic_store(&in->ctl.rtf, fs_dbits(o->rtf));
    atomic_store(&in->ctl.pub_hz, fs_dbits(o->publish_hz));
    atomic_store(&in->ctl.ls_timeout_ns, (int64_t)llround(o->lockstep_timeout_s * 1e9));
    atomic_store(&in->ctl.gen, 1u); /* the worker's first pass reads it all */
    in->run.rtf = -1;               /* forces a pacing rebase on that pass */
    in->run.fresh = 1;
    atomic_store(&in->st.status, o->lockstep       ? FS_STATUS_LOCKSTEP
                                 : o->start_paused ? FS_STATUS_PAUSED
                                                   : FS_STATUS_RUNNING);
    return in;
}

/* A model never measured yet: time a few steps of this instance from its
 * initial state (on this control thread, before it goes live; the state is
 * restored after) so that a burst of creates is placed by real costs instead
 * of a guess. Workers refine the estimate from then on. */
static void calibrate_cost(fs_instance *in)
{
    enum { N = 16 };
    if (!in->cost_entry || atomic_load(&in->cost_entry->cost_ns) > 0)
        return;
    const void *cmd = fs_mailbox_front(&in->mbox, NULL, NULL);
    int64_t t0 = fs_engine_now_ns();
    for (int i = 0; i < N; i++)
        in->model->step(in->params, in->state, cmd, in->dt);
    int64_t cost = (fs_engine_now_ns() - t0) / N;
    memcpy(in->state, in->state0, in->model->state_size);
    int64_t zero = 0;
    atomic_compare_exchange_strong(&in->cost_entry->cost_ns, &zero, cost > 0 ? cost : 1);
}

static void instance_free(fs_engine *e, fs_instance *in)
{
    fs_params_block *pb = in->pblock;
    pthread_mutex_destroy(&in->mu);
    pthread_mutex_destroy(&in->snap_mu);
    free(in);
    fs_params_release(e, pb);
}

/* Least estimated load; ties go to the worker with fewer instances. */
static unsigned pick_worker(fs_engine *e)
{
    unsigned best = 0;
    for (unsigned i = 1; i < e->n_workers; i++) {
        fs_worker *a = &e->workers[i], *b = &e->workers[best];
        int64_t la = atomic_load_explicit(&a->load_est, memory_order_relaxed);
        int64_t lb = atomic_load_explicit(&b->load_est, memory_order_relaxed);
        if (la < lb || (la == lb && atomic_load(&a->n_inst) < atomic_load(&b->n_inst)))
            best = i;
    }
    return best;
}

static void deliver(fs_engine *e, fs_lifecycle_event ev, const fs_instance_info *info)
{
    fs_publish_event(e, ev, info, 0);
}

int fs_engine_create_instance(fs_engine *e, const fs_model *model, const void *params,
                              const fs_instance_options *opt, fs_instance_id *id_out)
{
    if (!e || !model || !params || !model->step || !model->observe || !model->state_init ||
        !model->command_neutral || !model->hold)
        return FS_EINVAL;
    if (fs_on_worker_thread(e))
        return FS_ESTATE; /* from a listener: ctl_mu may be held by a thread waiting for us */
    fs_instance_options o;
    if (opt)
        o = *opt;
    else
        fs_instance_options_default(&o);
    if (!options_valid(&o))
        return FS_EINVAL;
    fs_params_block *pb = fs_params_acquire(e, model, params);
    fs_instance *in = pb ? instance_alloc(model, pb, &o) : NULL;
    if (!in) {
        fs_params_release(e, pb);
        return FS_ENOMEM;
    }
    in->cost_entry = fs_model_cost_entry(e, model);
    in->model_ord = in->cost_entry ? (unsigned)(in->cost_entry - e->costs) : FS_MAX_MODELS;
    calibrate_cost(in);
    if (o.start_state) /* after the calibration, which restores state0 */
        memcpy(in->state, o.start_state, model->state_size);
    if (o.start_paused || o.lockstep)
        in->placement_cost = 1000; /* not stepping yet: a token cost spreads them by count */
    else if (o.rtf == 0)
        in->placement_cost = 1000000000;
    else
        in->placement_cost =
            (int64_t)((double)fs_model_cost_estimate(in->cost_entry) * o.rtf / o.dt);

    pthread_mutex_lock(&e->ctl_mu);
    pthread_rwlock_wrlock(&e->reg_lock);
    unsigned slot = e->cfg.max_instances;
    for (unsigned s = 0; s < e->cfg.max_instances; s++) {
        if (!e->slots[s]) {
            slot = s;
            break;
        }
    }
    if (slot == e->cfg.max_instances) {
        pthread_rwlock_unlock(&e->reg_lock);
        pthread_mutex_unlock(&e->ctl_mu);
        instance_free(e, in);
        return FS_EFULL;
    }
    in->id = make_id(e, slot);
    fs_worker *w = &e->workers[pick_worker(e)];
    in->worker = w->index;
    atomic_fetch_add(&w->load_est, in->placement_cost);
    e->slots[slot] = in;
    e->n_instances++;
    pthread_rwlock_unlock(&e->reg_lock);

    pthread_mutex_lock(&w->inbox_mu);
    w->add_q[w->n_add++] = in;
    atomic_store_explicit(&w->inbox_dirty, 1, memory_order_release);
    if (!e->running)
        fs_worker_apply_inbox(w, fs_engine_now_ns());
    pthread_mutex_unlock(&w->inbox_mu);
    if (e->running)
        fs_worker_kick(w);
    pthread_mutex_unlock(&e->ctl_mu);

    if (id_out)
        *id_out = in->id;
    fs_instance_info info;
    if (fs_engine_instance_info(e, in->id, &info) == FS_OK)
        deliver(e, FS_EVENT_CREATED, &info);
    return FS_OK;
}

int fs_engine_destroy_instance(fs_engine *e, fs_instance_id id)
{
    if (!e)
        return FS_EINVAL;
    if (fs_on_worker_thread(e))
        return FS_ESTATE; /* it would wait for the very worker calling it */
    pthread_mutex_lock(&e->ctl_mu);
    pthread_rwlock_wrlock(&e->reg_lock);
    fs_instance *in = lookup(e, id);
    if (!in) {
        pthread_rwlock_unlock(&e->reg_lock);
        pthread_mutex_unlock(&e->ctl_mu);
        return FS_ENOINST;
    }
    /* Unlisted: no producer, control thread or reader can reach it now, and
     * none still holds it (they hold reg_lock for reading while they do). */
    e->slots[(id - 1) % e->cfg.max_instances] = NULL;
    e->n_instances--;
    pthread_rwlock_unlock(&e->reg_lock);

    fs_worker *w = &e->workers[in->worker];
    pthread_mutex_lock(&w->inbox_mu);
    w->del_q[w->n_del++] = in;
    atomic_store_explicit(&w->inbox_dirty, 1, memory_order_release);
    if (!e->running)
        fs_worker_apply_inbox(w, fs_engine_now_ns());
    pthread_mutex_unlock(&w->inbox_mu);
    if (e->running) {
        /* Deferred reclamation: the worker lets go at its next step boundary. */
        struct timespec ts = {0, 100000};
        fs_worker_kick(w);
        while (!atomic_load_explicit(&in->unlinked, memory_order_acquire))
            nanosleep(&ts, NULL);
    }
    atomic_fetch_sub(&w->load_est, in->placement_cost);
    pthread_mutex_unlock(&e->ctl_mu);

    fs_instance_info info;
    fs_instance_fill_info(in, &info);
    deliver(e, FS_EVENT_DESTROYED, &info);
    instance_free(e, in);
    return FS_OK;
}

/* ---- Time control ------------------------------------------------------- */

/* Look up and lock one instance for a control request; on success the caller
 * must finish with ctl_end. */
static fs_instance *ctl_begin(fs_engine *e, fs_instance_id id)
{
    if (!e)
        return NULL;
    pthread_rwlock_rdlock(&e->reg_lock);
    fs_instance *in = lookup(e, id);
    if (!in) {
        pthread_rwlock_unlock(&e->reg_lock);
        return NULL;
    }
    pthread_mutex_lock(&in->mu);
    return in;
}

/* Publish the change to the worker, wake it, unlock; optionally tell the
 * listeners (after unlocking, so they may call back into the engine). */
static void ctl_end(fs_engine *e, fs_instance *in, int changed, int event)
{
    if (changed)
        atomic_fetch_add_explicit(&in->ctl.gen, 1, memory_order_release);
    fs_instance_info info;
    if (event)
        fs_instance_fill_info(in, &info);
    pthread_mutex_unlock(&in->mu);
    if (changed)
        fs_worker_kick(&e->workers[in->worker]);
    pthread_rwlock_unlock(&e->reg_lock);
    if (event)
        deliver(e, FS_EVENT_CHANGED, &info);
}

int fs_engine_fault(fs_engine *e, fs_instance_id id, const fs_fault *fault)
{
    if (!fault)
        return FS_EINVAL;
    fs_instance *in = ctl_begin(e, id);
    if (!in)
        return FS_ENOINST;
    const char *why;
    int rc = FS_OK;
    uint64_t req = atomic_load_explicit(&in->ctl.fault_req, memory_order_relaxed);
    if (fs_fault_check(in->model, fault, &why) != 0)
        rc = FS_EINVAL;
    else if (req - atomic_load_explicit(&in->ctl.fault_seen, memory_order_acquire) >=
             FS_FAULT_QUEUE)
        rc = FS_EFULL;
    if (rc == FS_OK) {
        in->ctl.faults[req % FS_FAULT_QUEUE] = *fault;
        atomic_store_explicit(&in->ctl.fault_req, req + 1, memory_order_release);
    }
    ctl_end(e, in, rc == FS_OK, 0);
    return rc;
}

int fs_engine_pause(fs_engine *e, fs_instance_id id)
{
    fs_instance *in = ctl_begin(e, id);
    if (!in)
        return FS_ENOINST;
    atomic_store_explicit(&in->ctl.paused, 1, memory_order_relaxed);
    ctl_end(e, in, 1, 1);
    return FS_OK;
}

int fs_engine_resume(fs_engine *e, fs_instance_id id)
{
    fs_instance *in = ctl_begin(e, id);
    if (!in)
        return FS_ENOINST;
    atomic_store_explicit(&in->ctl.paused, 0, memory_order_relaxed);
    atomic_store_explicit(&in->ctl.lockstep, 0, memory_order_relaxed);
    ctl_end(e, in, 1, 1);
    return FS_OK;
}

int fs_engine_step(fs_engine *e, fs_instance_id id, uint32_t n)
{
    if (n == 0)
        return FS_EINVAL;
    fs_instance *in = ctl_begin(e, id);
    if (!in)
        return FS_ENOINST;
    int rc = FS_OK;
    if (!atomic_load_explicit(&in->ctl.paused, memory_order_relaxed) &&
        !atomic_load_explicit(&in->ctl.lockstep, memory_order_relaxed))
        rc = FS_ESTATE;
    else
        atomic_fetch_add_explicit(&in->ctl.step_req, n, memory_order_release);
    pthread_mutex_unlock(&in->mu);
    if (rc == FS_OK)
        fs_worker_kick(&e->workers[in->worker]);
    pthread_rwlock_unlock(&e->reg_lock);
    return rc;
}

int fs_engine_reset(fs_engine *e, fs_instance_id id)
{
    fs_instance *in = ctl_begin(e, id);
    if (!in)
        return FS_ENOINST;
    atomic_fetch_add_explicit(&in->ctl.reset_req, 1, memory_order_relaxed);
    ctl_end(e, in, 1, 0);
    return FS_OK;
}

int fs_engine_set_rtf(fs_engine *e, fs_instance_id id, double rtf)
{
    if (!rtf_valid(rtf))
        return FS_EINVAL;
    fs_instance *in = ctl_begin(e, id);
    if (!in)
        return FS_ENOINST;
    atomic_store_explicit(&in->ctl.rtf, fs_dbits(rtf), memory_order_relaxed);
    ctl_end(e, in, 1, 1);
    return FS_OK;
}

int fs_engine_set_publish_hz(fs_engine *e, fs_instance_id id, double hz)
{
    if (isnan(hz))
        return FS_EINVAL;
    fs_instance *in = ctl_begin(e, id);
    if (!in)
        return FS_ENOINST;
    atomic_store_explicit(&in->ctl.pub_hz, fs_dbits(hz), memory_order_relaxed);
    ctl_end(e, in, 1, 1);
    return FS_OK;
}

int fs_engine_set_lockstep(fs_engine *e, fs_instance_id id, int on, double timeout_s,
                           fs_lockstep_fallback fallback)
{
    if (isnan(timeout_s) || timeout_s >= 1e6 ||
        (fallback != FS_LOCKSTEP_FALLBACK_RUN && fallback != FS_LOCKSTEP_FALLBACK_PAUSE))
        return FS_EINVAL;
    fs_instance *in = ctl_begin(e, id);
    if (!in)
        return FS_ENOINST;
    if (timeout_s > 0)
        atomic_store_explicit(&in->ctl.ls_timeout_ns, (int64_t)llround(timeout_s * 1e9),
                              memory_order_relaxed);
    atomic_store_explicit(&in->ctl.fallback, (int)fallback, memory_order_relaxed);
    atomic_store_explicit(&in->ctl.lockstep, on ? 1 : 0, memory_order_relaxed);
    ctl_end(e, in, 1, 1);
    return FS_OK;
}

/* ---- Commands and leases ------------------------------------------------ */

int fs_engine_command(fs_engine *e, fs_instance_id id, fs_client_id client, uint64_t seq,
                      const void *command, size_t size)
{
    if (!e || client == 0 || !command)
        return FS_EINVAL;
    pthread_rwlock_rdlock(&e->reg_lock);
    fs_instance *in = lookup(e, id);
    int rc = FS_OK;
    if (!in) {
        rc = FS_ENOINST;
    } else if (size != in->model->command_size) {
        rc = FS_EINVAL;
    } else {
        pthread_mutex_lock(&in->mu);
        uint64_t lease = atomic_load_explicit(&in->lease, memory_order_relaxed);
        if (lease ? lease != client : in->require_lease) {
            atomic_fetch_add_explicit(&in->cmds_rejected, 1, memory_order_relaxed);
            rc = FS_ENOTHOLDER;
        } else {
            fs_mailbox_post(&in->mbox, seq, client, command);
            atomic_fetch_add_explicit(&in->cmds_received, 1, memory_order_relaxed);
        }
        pthread_mutex_unlock(&in->mu);
    }
    pthread_rwlock_unlock(&e->reg_lock);
    return rc;
}

int fs_engine_take_control(fs_engine *e, fs_instance_id id, fs_client_id client, int force)
{
    if (client == 0)
        return FS_EINVAL;
    fs_instance *in = ctl_begin(e, id);
    if (!in)
        return FS_ENOINST;
    uint64_t lease = atomic_load_explicit(&in->lease, memory_order_relaxed);
    int rc = FS_OK, changed = 0;
    if (lease == 0 || lease == client || force) {
        changed = lease != client;
        atomic_store_explicit(&in->lease, client, memory_order_relaxed);
        /* Taken from another holder: that controller's control ended; the
         * machine holds until the new holder's first command. */
        if (lease != 0 && lease != client)
            fs_hold_request(e, in, FS_HOLD_LEASE_FORCED, lease);
    } else {
        rc = FS_ELEASE;
    }
    ctl_end(e, in, changed, changed);
    return rc;
}

int fs_engine_release_control(fs_engine *e, fs_instance_id id, fs_client_id client)
{
    fs_instance *in = ctl_begin(e, id);
    if (!in)
        return FS_ENOINST;
    int rc = FS_ENOTHOLDER;
    if (client != 0 && atomic_load_explicit(&in->lease, memory_order_relaxed) == client) {
        atomic_store_explicit(&in->lease, 0, memory_order_relaxed);
        fs_hold_request(e, in, FS_HOLD_LEASE_RELEASED, client);
        rc = FS_OK;
    }
    ctl_end(e, in, rc == FS_OK, rc == FS_OK);
    return rc;
}

unsigned fs_engine_client_gone(fs_engine *e, fs_client_id client, int reason)
{
    if (!e || client == 0)
        return 0;
    if (reason <= FS_HOLD_NONE || reason >= FS_HOLD_N)
        reason = FS_HOLD_CLIENT_GONE;
    unsigned released = 0;
    for (unsigned s = 0; s < e->cfg.max_instances; s++) {
        pthread_rwlock_rdlock(&e->reg_lock);
        fs_instance *in = e->slots[s];
        if (!in || atomic_load_explicit(&in->lease, memory_order_relaxed) != client) {
            pthread_rwlock_unlock(&e->reg_lock);
            continue;
        }
        pthread_mutex_lock(&in->mu);
        int mine = atomic_load_explicit(&in->lease, memory_order_relaxed) == client;
        if (mine) {
            atomic_store_explicit(&in->lease, 0, memory_order_relaxed);
            fs_hold_request(e, in, reason, client);
            released++;
            if (atomic_load_explicit(&in->ctl.lockstep, memory_order_relaxed))
                atomic_fetch_add_explicit(&in->ctl.fallback_req, 1, memory_order_relaxed);
        }
        ctl_end(e, in, mine, mine);
    }
    return released;
}

/* ---- Snapshot and inspection -------------------------------------------- */

int fs_engine_snapshot(fs_engine *e, fs_instance_id id, fs_state_record *rec, void *obs_out,
                       size_t obs_size)
{
    if (!e || !rec || !obs_out)
        return FS_EINVAL;
    pthread_rwlock_rdlock(&e->reg_lock);
    fs_instance *in = lookup(e, id);
    int rc = FS_OK;
    if (!in) {
        rc = FS_ENOINST;
    } else if (obs_size != in->model->obs_size) {
        rc = FS_EINVAL;
    } else {
        pthread_mutex_lock(&in->snap_mu);
        if (!in->snap_valid) {
            rc = FS_ESTATE;
        } else {
            memcpy(obs_out, in->snap_obs, obs_size);
            *rec = in->snap;
            rec->obs = obs_out;
        }
        pthread_mutex_unlock(&in->snap_mu);
    }
    pthread_rwlock_unlock(&e->reg_lock);
    return rc;
}

/* ---- Hold ---------------------------------------------------------------- */

/* The hold of `in` from its snapshot state and command; caller holds the
 * registry's read lock. The worker only try-locks snap_mu, so computing the
 * hold here never makes it wait. */
static void hold_of(fs_instance *in, void *cmd_out, uint64_t *seq, uint64_t *client)
{
    pthread_mutex_lock(&in->snap_mu);
    in->model->hold(in->params, in->snap_state, in->snap_cmd, cmd_out);
    *seq = in->snap_cmd_seq;
    *client = in->snap_cmd_client;
    pthread_mutex_unlock(&in->snap_mu);
}

int fs_engine_hold_command(fs_engine *e, fs_instance_id id, void *cmd_out, size_t size)
{
    if (!e || !cmd_out)
        return FS_EINVAL;
    pthread_rwlock_rdlock(&e->reg_lock);
    fs_instance *in = lookup(e, id);
    int rc = !in ? FS_ENOINST : size != in->model->command_size ? FS_EINVAL : FS_OK;
    if (rc == FS_OK) {
        uint64_t seq, client;
        hold_of(in, cmd_out, &seq, &client);
    }
    pthread_rwlock_unlock(&e->reg_lock);
    return rc;
}

int fs_engine_hold(fs_engine *e, fs_instance_id id, fs_hold_reason reason, fs_client_id from)
{
    if (reason <= FS_HOLD_NONE || reason >= FS_HOLD_N)
        return FS_EINVAL;
    fs_instance *in = ctl_begin(e, id);
    if (!in)
        return FS_ENOINST;
    fs_hold_request(e, in, (int)reason, from);
    ctl_end(e, in, 1, 0); /* the worker tells the listeners once it holds */
    return FS_OK;
}

void fs_engine_hold_counts(fs_engine *e, uint64_t counts[FS_HOLD_N])
{
    for (int i = 0; i < FS_HOLD_N; i++)
        counts[i] = e ? atomic_load_explicit(&e->hold_counts[i], memory_order_relaxed) : 0;
}

int fs_engine_instance_info(fs_engine *e, fs_instance_id id, fs_instance_info *out)
{
    if (!e || !out)
        return FS_EINVAL;
    pthread_rwlock_rdlock(&e->reg_lock);
    fs_instance *in = lookup(e, id);
    if (in)
        fs_instance_fill_info(in, out);
    pthread_rwlock_unlock(&e->reg_lock);
    return in ? FS_OK : FS_ENOINST;
}

static int by_id(const void *a, const void *b)
{
    fs_instance_id x = ((const fs_instance_info *)a)->id, y = ((const fs_instance_info *)b)->id;
    return (x > y) - (x < y);
}

size_t fs_engine_list(fs_engine *e, fs_instance_info *out, size_t cap)
{
    if (!e)
        return 0;
    size_t n = 0, filled = 0;
    pthread_rwlock_rdlock(&e->reg_lock);
    for (unsigned s = 0; s < e->cfg.max_instances; s++) {
        fs_instance *in = e->slots[s];
        if (!in)
            continue;
        if (out && filled < cap)
            fs_instance_fill_info(in, &out[filled++]);
        n++;
    }
    pthread_rwlock_unlock(&e->reg_lock);
    if (out && filled > 1)
        qsort(out, filled, sizeof *out, by_id);
    return n;
}
