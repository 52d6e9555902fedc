/* engine_internal.h — the engine's private structures, shared by engine.c
 * (registry, public API: control threads), worker.c (the stepping threads),
 * publish.c (listeners) and stats.c (info). Not for transports.
 *
 * Who writes what:
 *   fs_instance.ctl      control threads, under inst->mu; the worker reads it
 *                        with atomics at step boundaries (never locks mu);
 *   fs_instance.run      the worker only;
 *   fs_instance.st       the worker writes (relaxed atomics), anyone reads;
 *   fs_worker.list       the worker only (or a control thread while the
 *                        worker thread is not running, under e->ctl_mu);
 *   fs_worker.inbox      control threads under inbox_mu; the worker only
 *                        try-locks it.
 */
#ifndef FS_ENGINE_INTERNAL_H
#define FS_ENGINE_INTERNAL_H

#include <pthread.h>
#include <semaphore.h>
#include <stdatomic.h>
#include <stdint.h>

#include "engine.h"
#include "mailbox.h"

#define FS_MAX_MODELS 16
/* Bytes per cache line (x86-64, arm64): the unit of the layouts below. */
#define FS_CACHE_LINE 64

/* Requests from control threads. Each field is a whole value; ctl.gen is
 * bumped (release) after any change so the worker rereads only then. The
 * worker polls gen, hold_req and fault_req (and fault_seen) on every serve:
 * they come first, on one cache line. */
typedef struct fs_instance_ctl {
    atomic_uint gen;
    atomic_int hold_reason;          /* fs_hold_reason of the latest request */
    atomic_uint_least64_t hold_req;  /* holds requested, monotonic */
    atomic_uint_least64_t hold_from; /* the client whose control ended (0: any) */
    /* Faults (fault.c): control threads write slot fault_req % FS_FAULT_QUEUE
     * under mu, then bump fault_req (release); the worker applies up to it
     * and publishes how far it got in fault_seen (release), so a slot is
     * rewritten only after the worker has read it. */
    atomic_uint_least64_t fault_req, fault_seen;
    atomic_uint_least64_t step_req; /* total steps requested, monotonic */
    atomic_int paused;
    atomic_int lockstep;
    atomic_int fallback;          /* fs_lockstep_fallback */
    atomic_uint_least64_t rtf;    /* double bits */
    atomic_uint_least64_t pub_hz; /* double bits */
    atomic_int_least64_t ls_timeout_ns;
    atomic_uint_least64_t reset_req;    /* total resets requested, monotonic */
    atomic_uint_least64_t fallback_req; /* lease holder gone: apply lock-step fallback */
    fs_fault faults[FS_FAULT_QUEUE];
} fs_instance_ctl;

/* The worker's own view (copied from ctl at a boundary) and pacing state.
 * What a paced step reads or writes comes first (two cache lines); the rest
 * changes with the mode, a command or a publication. */
typedef struct fs_instance_run {
    unsigned ctl_seen;
    int paused, lockstep;
    int fresh;             /* not published yet: publish the initial state once */
    int snap_pending;      /* the last publication is not in the snapshot yet */
    int hold_pending;      /* a new command was applied: state + command not in it yet */
    int cmd_unpublished;   /* a command was applied since the last publication */
    int held;              /* on hold: the next command a controller posts ends it */
    double period_ns;      /* wall ns per step (dt / rtf); 0 for rtf 0 */
    int64_t pub_period_ns; /* 0 every step, < 0 never */
    int64_t pace_base_ns;  /* pacing restarts here ... */
    uint64_t pace_steps;   /* ... with this many steps since */
    int64_t next_pub_ns;
    uint64_t step;
    double cost_ns;       /* EWMA of one step's wall cost */
    uint64_t served_pass; /* the worker's pass that served it last (fs_worker.passes) */
    uint64_t hold_done;
    double rtf;
    const fs_tap *tap; /* the tap this worker has reported BEGIN to */
    /* On changes only: */
    int fallback;
    double pub_hz;
    int64_t ls_timeout_ns;
    double pace_phase;  /* this worker's offset on the period grid, in periods [0, 1) */
    uint64_t step_done; /* step requests served */
    uint64_t reset_done, fallback_done;
    int64_t idle_since_ns;    /* lock-step: waiting since */
    int64_t cmd_taken_ns;     /* when the command in effect was taken from the mailbox */
    uint64_t tap_step_req;    /* step requests already reported to it */
    fs_client_id tap_lease;   /* lease holder already reported to it */
    fs_state_record last_rec; /* the last publication (its obs is fs_instance.obs) */
} fs_instance_run;

/* Written by the worker: step, cost_ns and status on every step, first. */
typedef struct fs_instance_stats {
    atomic_uint_least64_t step, cost_ns;
    atomic_int status;
    atomic_int hold_reason; /* FS_HOLD_NONE unless held */
    atomic_uint_least64_t late, slips, slipped_ns, worst_late_ns, applied, pubs, ls_timeouts;
    atomic_uint_least64_t cmd_seq, cmd_client;
    atomic_uint_least64_t held_since_step, holds; /* step the hold took effect; count */
} fs_instance_stats;

/* One immutable params copy, shared by every instance of `model` created
 * with byte-identical params (unless config.private_params). Listed in
 * e->params_list; created, found and released under e->params_mu. */
typedef struct fs_params_block {
    struct fs_params_block *next;
    const fs_model *model;
    uint64_t hash;       /* FNV-1a of the bytes: cheap refusal before memcmp */
    unsigned serial;     /* creation order: the workers' grouping key */
    atomic_uint sharers; /* instances using it (read without the lock for memory_bytes) */
    size_t bytes;        /* the whole allocation */
    void *data;          /* model->params_size bytes, 64-byte aligned, inside this block */
} fs_params_block;

/* One 64-byte aligned block (engine.c instance_alloc). What the worker
 * touches on every paced step comes first and together — the model, its
 * params and state, the mailbox, the pacing state, the per-step counters and
 * the control words it polls: 5 of the struct's cache lines (they were 12
 * when spread over it; test_engine_threads checks) — then what changes on
 * requests, commands and publications. */
typedef struct fs_instance {
    const fs_model *model;
    const void *params; /* pblock->data: shared, never written after create */
    void *state;
    double dt;
    _Atomic(const fs_tap *) tap; /* set by control threads (fs_engine_set_tap) */
    fs_mailbox mbox;             /* posts under mu; the worker takes */
    fs_instance_stats st;
    fs_instance_run run;
    /* Control threads write it: a line of its own, after the worker's. */
    _Alignas(FS_CACHE_LINE) fs_instance_ctl ctl;

    fs_instance_id id;
    fs_params_block *pblock; /* in->params == pblock->data */
    unsigned model_ord;      /* the model's index in e->costs: the first grouping key */
    unsigned worker;
    int require_lease;
    size_t memory_bytes;
    void *state0, *obs, *snap_obs;

    pthread_mutex_t mu;          /* producers and control threads; never the worker */
    atomic_uint_least64_t lease; /* written under mu */
    atomic_uint_least64_t cmds_received, cmds_rejected;

    pthread_mutex_t snap_mu; /* the worker only try-locks it */
    fs_state_record snap;
    int snap_valid;
    /* What the hold is computed from (fs_engine_hold_command): the state and
     * the command in effect as of the last publication or applied command,
     * under snap_mu. Valid from create (the initial state and command). */
    void *snap_state, *snap_cmd;
    void *hold_cmd; /* the worker's scratch for model->hold() */
    uint64_t snap_cmd_seq, snap_cmd_client;

    atomic_int unlinked;              /* set by the worker once it will never touch it again */
    struct fs_model_cost *cost_entry; /* this model's shared step-cost estimate */
    int64_t placement_cost;           /* ns of CPU per s of wall, added to the worker's estimate */
} fs_instance;

/* Three groups, each on cache lines of its own (the struct is 64-byte
 * aligned and so is e->workers): what is set up before the thread runs and
 * only read by it after; what control threads write (inbox, wake-up, kick);
 * what the worker writes on every pass and step (epoch, counters). Two
 * workers' counters never share a line, and a kick or a create does not
 * take away the line a worker counts its steps on. */
typedef struct fs_worker {
    struct fs_engine *e;
    unsigned index;
    pthread_t thread;
    int thread_started;
    atomic_int stop;
    atomic_int cpu; /* pinned to this CPU, -1 = not pinned (set by fs_worker_start) */

    /* The instances it steps (worker-owned), in stepping order: grouped by
     * (model_ord, params serial, id), or arrival order when ungrouped. */
    fs_instance **list;
    unsigned n;
    fs_instance **greedy; /* scratch: rtf-0 and step-batch instances of this pass */

    _Alignas(FS_CACHE_LINE) pthread_mutex_t inbox_mu;
    fs_instance **add_q, **del_q;
    unsigned n_add, n_del;
    atomic_int inbox_dirty;

    sem_t wake;
    atomic_int sleeping;
    atomic_uint_least64_t kick;

    /* stats (worker writes) */
    _Alignas(FS_CACHE_LINE) atomic_uint_least64_t epoch; /* odd while inside a pass (QSBR) */
    atomic_uint n_inst;
    atomic_uint_least64_t steps, late, slips, worst_late_ns, passes, load_ppm;
    atomic_int_least64_t load_est; /* placement: ns of CPU per s of wall */
    int64_t window_start_ns, window_busy_ns;
} fs_worker;

typedef struct fs_listener_slot {
    atomic_int active;
    fs_listener l;
} fs_listener_slot;

typedef struct fs_model_cost {
    _Atomic(const fs_model *) model;
    atomic_int_least64_t cost_ns;
} fs_model_cost;

struct fs_engine {
    fs_engine_config cfg;
    fs_worker *workers;
    unsigned n_workers;

    pthread_mutex_t ctl_mu; /* create / destroy / start / stop / listeners */
    int running;

    pthread_rwlock_t reg_lock; /* registry: slots[] and their contents' lifetime */
    fs_instance **slots;
    uint32_t *slot_gen;
    unsigned n_instances;

    pthread_rwlock_t ls_lock; /* control-thread event delivery vs remove */
    fs_listener_slot *listeners;

    pthread_mutex_t cost_mu;
    fs_model_cost costs[FS_MAX_MODELS];

    pthread_mutex_t params_mu; /* params_list; a leaf lock, taken alone */
    fs_params_block *params_list;
    unsigned params_serial;

    atomic_uint_least64_t hold_counts[FS_HOLD_N];
};

/* publish.c: at the end of a pass, on the worker thread, inside the pass
 * (before the epoch turns even): listeners' on_pass_end, if this thread
 * published since the last call. */
void fs_publish_pass_end(struct fs_engine *e);

/* worker.c */
int fs_worker_init(fs_worker *w, struct fs_engine *e, unsigned index);
void fs_worker_fini(fs_worker *w);
int fs_worker_start(fs_worker *w); /* 0 or an errno value */
void fs_worker_stop(fs_worker *w);
void fs_worker_kick(fs_worker *w);
/* Nonzero on a worker thread of e (inside a listener callback, say): calls
 * that could wait for a worker refuse instead of deadlocking. */
int fs_on_worker_thread(const struct fs_engine *e);
/* Apply queued adds/removes; caller holds inbox_mu (worker: try-locked). */
void fs_worker_apply_inbox(fs_worker *w, int64_t now);
/* Pacing restarts from `now` (start, mode change), on the instance's
 * worker's grid (run.pace_phase). */
void fs_instance_rebase(fs_instance *in, int64_t now);
/* The first point of the grid {k * period_ns + phase * period_ns} at or
 * after now (ns, CLOCK_MONOTONIC); now itself for periods under 1 us.
 * Pure. */
int64_t fs_pace_base(int64_t now, double period_ns, double phase);
/* Worker i of n: i / n (its grid's offset in periods); 0 with one worker. */
double fs_worker_phase(const fs_worker *w);
/* Copy the control requests into the worker's view (at a boundary). */
void fs_instance_read_ctl(fs_instance *in, int64_t now);

/* tap.c */
/* Worker: notice an attached / replaced / detached tap (BEGIN) and lease
 * changes; then report to run.tap. Cheap when no tap is attached. */
void fs_tap_poll(fs_instance *in);
void fs_tap_emit(fs_instance *in, fs_tap_event *ev);

/* publish.c */
void fs_publish_state(struct fs_engine *e, fs_instance *in, int64_t now);
/* Copy the last publication into the snapshot if its lock is free; returns
 * nonzero while it is still pending (the worker retries next pass). */
int fs_snapshot_update(fs_instance *in);
/* Deliver a lifecycle event; from_worker: listeners are QSBR-protected
 * instead of taking ls_lock. */
void fs_publish_event(struct fs_engine *e, fs_lifecycle_event ev, const fs_instance_info *info,
                      int from_worker);
void fs_engine_grace_period(struct fs_engine *e);

/* hold.c: make the hold of the state now the command in effect (worker);
 * `from` is the client whose control ended. Delivers FS_EVENT_CHANGED when
 * `event`. */
void fs_hold_apply(fs_worker *w, fs_instance *in, int reason, uint64_t from, int event);
/* A command from a controller was just applied: end the hold (worker). */
void fs_hold_end(fs_worker *w, fs_instance *in);
/* Control threads, under in->mu: ask the worker for a hold. */
void fs_hold_request(struct fs_engine *e, fs_instance *in, int reason, uint64_t from);

/* fault.c: apply the faults posted since the last boundary (worker). */
void fs_fault_poll(fs_instance *in);

/* params.c: the shared params copy for `params` of model m (found or made;
 * the caller's instance becomes one of its sharers), or NULL out of memory.
 * Control threads. */
fs_params_block *fs_params_acquire(struct fs_engine *e, const fs_model *m, const void *params);
/* The instance using it is gone; frees it with the last sharer. */
void fs_params_release(struct fs_engine *e, fs_params_block *b);

/* stats.c */
void fs_instance_fill_info(const fs_instance *in, fs_instance_info *out);
/* The shared step-cost entry of a model (created on first use; NULL when the
 * table is full). Control threads. */
fs_model_cost *fs_model_cost_entry(struct fs_engine *e, const fs_model *m);
/* Measured cost of one step of this model, or a DEFAULT guess before any. */
int64_t fs_model_cost_estimate(const fs_model_cost *c);

static inline uint64_t fs_dbits(double d)
{
    union {
        double d;
        uint64_t u;
    } x = {.d = d};
    return x.u;
}
static inline double fs_bitsd(uint64_t u)
{
    union {
        uint64_t u;
        double d;
    } x = {.u = u};
    return x.d;
}

#endif
