/* hold.c — the hold: when an instance's controller goes away, the command
 * in effect becomes model->hold() of the state at that step boundary
 * (model.h: rates zero, set-points where the machine is, event counters as
 * the state last acted on, overrides kept). Requested by control threads
 * (fs_engine_hold, lease changes), applied by the instance's worker, which
 * owns the state, so the hold is exact: no snapshot, no race with a step. */
#include "engine_internal.h"

#include <string.h>

static const char *const NAMES[FS_HOLD_N] = {
    [FS_HOLD_NONE] = "",
    [FS_HOLD_CONNECTION_CLOSED] = "connection_closed",
    [FS_HOLD_CONNECTION_LOST] = "connection_lost",
    [FS_HOLD_PING_TIMEOUT] = "ping_timeout",
    [FS_HOLD_SESSION_EXPIRED] = "session_expired",
    [FS_HOLD_SESSION_RESUMED] = "session_resumed",
    [FS_HOLD_LEASE_FORCED] = "lease_forced",
    [FS_HOLD_LEASE_RELEASED] = "lease_released",
    [FS_HOLD_CONTROLLER_LOST] = "controller_lost",
    [FS_HOLD_LOCKSTEP_TIMEOUT] = "lockstep_timeout",
    [FS_HOLD_CLIENT_GONE] = "client_gone",
};

const char *fs_hold_reason_name(fs_hold_reason reason)
{
    return (unsigned)reason < FS_HOLD_N ? NAMES[reason] : "?";
}

void fs_hold_request(struct fs_engine *e, fs_instance *in, int reason, uint64_t from)
{
    atomic_store_explicit(&in->ctl.hold_reason, reason, memory_order_relaxed);
    atomic_store_explicit(&in->ctl.hold_from, from, memory_order_relaxed);
    atomic_fetch_add_explicit(&in->ctl.hold_req, 1, memory_order_release);
    atomic_fetch_add_explicit(&e->hold_counts[reason], 1, memory_order_relaxed);
}

/* A recorder (tap) sees every command that becomes the command in effect,
 * the hold included, so a replay steps under the same commands. */
static void tap_command(fs_instance *in)
{
    if (!in->run.tap)
        return;
    uint64_t seq, client;
    const void *cmd = fs_mailbox_front(&in->mbox, &seq, &client);
    fs_tap_event ev = {
        .kind = FS_TAP_COMMAND, .step = in->run.step, .command = cmd, .seq = seq, .client = client};
    fs_tap_emit(in, &ev);
}

void fs_hold_apply(fs_worker *w, fs_instance *in, int reason, uint64_t from, int event)
{
    fs_instance_run *r = &in->run;
    /* A command still in the mailbox: the last one of the controller that
     * went away is dropped (the hold replaces it), but one from the client
     * that holds the lease now — a handover raced the hold — is its first
     * command and wins: that machine has a controller again. */
    if (fs_mailbox_take(&in->mbox)) {
        uint64_t seq, client;
        (void)fs_mailbox_front(&in->mbox, &seq, &client);
        atomic_fetch_add_explicit(&in->st.applied, 1, memory_order_relaxed);
        atomic_store_explicit(&in->st.cmd_seq, seq, memory_order_relaxed);
        atomic_store_explicit(&in->st.cmd_client, client, memory_order_relaxed);
        uint64_t lease = atomic_load_explicit(&in->lease, memory_order_relaxed);
        if (lease != 0 && client == lease && client != from) {
            r->hold_pending = 1;
            tap_command(in);
            fs_hold_end(w, in); /* if it was still held from before */
            return;
        }
        r->held = 0; /* a command came in since the last hold: hold anew */
    }
    /* Already held and nobody commanded since (a second route for the same
     * departure, e.g. the grace period ending after the connection was
     * lost): the hold in effect stays — recomputing it from a machine still
     * settling would move a set-point for no reason. Only the route and its
     * time are recorded. */
    if (!r->held) {
        void *cmd = fs_mailbox_front_mut(&in->mbox);
        in->model->hold(in->params, in->state, cmd, in->hold_cmd);
        memcpy(cmd, in->hold_cmd, in->model->command_size);
        tap_command(in);
    }
    r->held = 1;
    r->hold_pending = 1; /* fs_engine_hold_command starts a new lease from it */
    atomic_store_explicit(&in->st.held_since_step, r->step, memory_order_relaxed);
    atomic_store_explicit(&in->st.hold_reason, reason, memory_order_relaxed);
    atomic_fetch_add_explicit(&in->st.holds, 1, memory_order_relaxed);
    if (event) {
        fs_instance_info info;
        fs_instance_fill_info(in, &info);
        fs_publish_event(w->e, FS_EVENT_CHANGED, &info, 1);
    }
}

void fs_hold_end(fs_worker *w, fs_instance *in)
{
    if (!in->run.held)
        return;
    in->run.held = 0;
    atomic_store_explicit(&in->st.hold_reason, FS_HOLD_NONE, memory_order_relaxed);
    fs_instance_info info;
    fs_instance_fill_info(in, &info);
    fs_publish_event(w->e, FS_EVENT_CHANGED, &info, 1);
}
