/* publish.c — handing state records and lifecycle events to listeners.
 *
 * Listener slots are fixed (max_listeners). A slot's contents are written
 * only while it is inactive; `active` is published with release. Workers read
 * slots without locks; removal clears `active` and then waits for a grace
 * period (every worker has passed a quiescent point, QSBR) so no worker is
 * still inside the removed callbacks. Control threads deliver lifecycle
 * events under ls_lock (read), which removal takes for writing.
 */
#include "engine_internal.h"

#include <string.h>
#include <time.h>

/* This worker thread published since its last pass end. */
static _Thread_local int tl_published;

void fs_publish_state(struct fs_engine *e, fs_instance *in, int64_t now)
{
    const fs_model *m = in->model;
    m->observe(in->params, in->state, in->obs);
    uint64_t seq, client;
    (void)fs_mailbox_front(&in->mbox, &seq, &client);
    fs_state_record rec = {
        .id = in->id,
        .model = m,
        .step = in->run.step,
        .sim_time = (double)in->run.step * in->dt,
        .cmd_seq = seq,
        .cmd_client = client,
        .wall_ns = now,
        .cmd_taken_ns = in->run.cmd_taken_ns,
        .cmd_fresh = in->run.cmd_unpublished,
        .obs = in->obs,
        .obs_size = m->obs_size,
        .status = (fs_instance_status)atomic_load_explicit(&in->st.status, memory_order_relaxed),
        .lockstep = in->run.lockstep,
        .lease_holder = atomic_load_explicit(&in->lease, memory_order_relaxed),
    };
    for (unsigned i = 0; i < e->cfg.max_listeners; i++) {
        fs_listener_slot *s = &e->listeners[i];
        if (atomic_load_explicit(&s->active, memory_order_acquire) && s->l.on_state)
            s->l.on_state(s->l.user, &rec);
    }
    atomic_store_explicit(&in->st.pubs,
                          atomic_load_explicit(&in->st.pubs, memory_order_relaxed) + 1,
                          memory_order_relaxed);
    in->run.cmd_unpublished = 0;
    tl_published = 1;
    in->run.last_rec = rec;
    in->run.snap_pending = 1;
    (void)fs_snapshot_update(in);
}

void fs_publish_pass_end(struct fs_engine *e)
{
    if (!tl_published)
        return;
    tl_published = 0;
    for (unsigned i = 0; i < e->cfg.max_listeners; i++) {
        fs_listener_slot *s = &e->listeners[i];
        if (atomic_load_explicit(&s->active, memory_order_acquire) && s->l.on_pass_end)
            s->l.on_pass_end(s->l.user);
    }
}

/* The snapshot for late subscribers. The worker never waits for a reader:
 * if one holds the lock, the copy is retried on the next pass (in->obs keeps
 * the observation until the next publication). */
int fs_snapshot_update(fs_instance *in)
{
    fs_instance_run *r = &in->run;
    if (!r->snap_pending && !r->hold_pending)
        return 0;
    if (pthread_mutex_trylock(&in->snap_mu) != 0)
        return 1;
    const fs_model *m = in->model;
    if (r->snap_pending) {
        memcpy(in->snap_obs, in->obs, m->obs_size);
        in->snap = r->last_rec;
        in->snap.obs = NULL;
        in->snap_valid = 1;
    }
    /* The hold's inputs: the state now and the command in effect. */
    memcpy(in->snap_state, in->state, m->state_size);
    memcpy(in->snap_cmd, fs_mailbox_front(&in->mbox, &in->snap_cmd_seq, &in->snap_cmd_client),
           m->command_size);
    pthread_mutex_unlock(&in->snap_mu);
    r->snap_pending = r->hold_pending = 0;
    return 0;
}

void fs_publish_event(struct fs_engine *e, fs_lifecycle_event ev, const fs_instance_info *info,
                      int from_worker)
{
    if (!from_worker)
        pthread_rwlock_rdlock(&e->ls_lock);
    for (unsigned i = 0; i < e->cfg.max_listeners; i++) {
        fs_listener_slot *s = &e->listeners[i];
        if (atomic_load_explicit(&s->active, memory_order_acquire) && s->l.on_event)
            s->l.on_event(s->l.user, ev, info);
    }
    if (!from_worker)
        pthread_rwlock_unlock(&e->ls_lock);
}

void fs_engine_grace_period(struct fs_engine *e)
{
    for (unsigned i = 0; i < e->n_workers; i++) {
        fs_worker *w = &e->workers[i];
        if (!w->thread_started)
            continue;
        uint64_t e0 = atomic_load_explicit(&w->epoch, memory_order_acquire);
        if (!(e0 & 1))
            continue;
        struct timespec ts = {0, 50000};
        while (atomic_load_explicit(&w->epoch, memory_order_acquire) == e0)
            nanosleep(&ts, NULL);
    }
}

int fs_engine_add_listener(fs_engine *e, const fs_listener *listener)
{
    if (!e || !listener)
        return FS_EINVAL;
    if (fs_on_worker_thread(e))
        return FS_ESTATE;
    int handle = FS_EFULL;
    pthread_mutex_lock(&e->ctl_mu);
    pthread_rwlock_wrlock(&e->ls_lock);
    for (unsigned i = 0; i < e->cfg.max_listeners; i++) {
        fs_listener_slot *s = &e->listeners[i];
        if (!atomic_load_explicit(&s->active, memory_order_relaxed)) {
            s->l = *listener;
            atomic_store_explicit(&s->active, 1, memory_order_release);
            handle = (int)i;
            break;
        }
    }
    pthread_rwlock_unlock(&e->ls_lock);
    pthread_mutex_unlock(&e->ctl_mu);
    return handle;
}

void fs_engine_remove_listener(fs_engine *e, int handle)
{
    if (!e || handle < 0 || (unsigned)handle >= e->cfg.max_listeners || fs_on_worker_thread(e))
        return;
    pthread_mutex_lock(&e->ctl_mu);
    pthread_rwlock_wrlock(&e->ls_lock);
    atomic_store_explicit(&e->listeners[handle].active, 0, memory_order_release);
    pthread_rwlock_unlock(&e->ls_lock);
    fs_engine_grace_period(e);
    pthread_mutex_unlock(&e->ctl_mu);
}
