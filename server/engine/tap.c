/* tap.c — the recording tap: a recorder attached to an instance hears, from
 * the instance's worker and in step order, everything that decides its
 * trajectory (the state when recording begins, every command as applied
 * with its step, every step's state, resets) and the time-control events
 * (mode, step requests, lease). Attach/detach follow the listeners' QSBR
 * rule (publish.c): the worker picks a new tap up at its next pass and a
 * control thread waits one grace period before the old one may go. */
#include "engine_internal.h"

#include <string.h>

void fs_tap_emit(fs_instance *in, fs_tap_event *ev)
{
    const fs_tap *tap = in->run.tap;
    if (!tap)
        return;
    ev->id = in->id;
    if (!ev->wall_ns)
        ev->wall_ns = fs_engine_now_ns();
    tap->on_event(tap->user, ev);
}

void fs_tap_poll(fs_instance *in)
{
    fs_instance_run *r = &in->run;
    const fs_tap *tap = atomic_load_explicit(&in->tap, memory_order_acquire);
    if (tap != r->tap) {
        r->tap = tap;
        if (!tap)
            return;
        r->tap_step_req = r->step_done;
        r->tap_lease = atomic_load_explicit(&in->lease, memory_order_relaxed);
        uint64_t seq = 0, client = 0;
        const void *cmd = fs_mailbox_front(&in->mbox, &seq, &client);
        fs_tap_event ev = {.kind = FS_TAP_BEGIN,
                           .step = r->step,
                           .state = in->state,
                           .command = cmd,
                           .seq = seq,
                           .client = r->tap_lease,
                           .paused = r->paused,
                           .lockstep = r->lockstep,
                           .rtf = r->rtf};
        fs_tap_emit(in, &ev);
        return;
    }
    if (!tap)
        return;
    fs_client_id lease = atomic_load_explicit(&in->lease, memory_order_relaxed);
    if (lease != r->tap_lease) {
        r->tap_lease = lease;
        fs_tap_event ev = {.kind = FS_TAP_LEASE, .step = r->step, .client = lease};
        fs_tap_emit(in, &ev);
    }
}

int fs_engine_set_tap(fs_engine *e, fs_instance_id id, const fs_tap *tap)
{
    if (!e || (tap && !tap->on_event))
        return FS_EINVAL;
    if (fs_on_worker_thread(e))
        return FS_ESTATE; /* the grace period would wait for this very worker */
    pthread_rwlock_rdlock(&e->reg_lock);
    fs_instance *in = NULL;
    if (id != 0) {
        fs_instance *c = e->slots[(id - 1) % e->cfg.max_instances];
        in = c && c->id == id ? c : NULL;
    }
    if (in) {
        atomic_store_explicit(&in->tap, tap, memory_order_release);
        fs_worker_kick(&e->workers[in->worker]);
    }
    pthread_rwlock_unlock(&e->reg_lock);
    if (!in)
        return FS_ENOINST;
    fs_engine_grace_period(e); /* a pass that still used the old tap has ended */
    return FS_OK;
}

int fs_engine_instance_setup(fs_engine *e, fs_instance_id id, void *params_out, size_t params_size,
                             void *state0_out, size_t state_size)
{
    if (!e || id == 0)
        return FS_EINVAL;
    pthread_rwlock_rdlock(&e->reg_lock);
    fs_instance *in = e->slots[(id - 1) % e->cfg.max_instances];
    int rc = FS_OK;
    if (!in || in->id != id)
        rc = FS_ENOINST;
    else if ((params_out && params_size != in->model->params_size) ||
             (state0_out && state_size != in->model->state_size))
        rc = FS_EINVAL;
    else {
        if (params_out)
            memcpy(params_out, in->params, params_size);
        if (state0_out)
            memcpy(state0_out, in->state0, state_size);
    }
    pthread_rwlock_unlock(&e->reg_lock);
    return rc;
}
