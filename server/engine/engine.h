/* engine.h — the simulation host: instances, worker threads, pacing, time
 * control, command mailboxes, control leases and state publication.
 *
 * The engine knows machines only through `fs_model` (server/model/model.h).
 * Transports (DDS, the WebSocket gateway) know the engine only through this
 * header.
 *
 * Threads
 *   - A fixed pool of worker threads (fs_engine_config.n_workers) steps the
 *     instances. Every instance lives on exactly one worker; that worker is the
 *     only thread that touches the instance's model state.
 *   - Every other function here may be called from any thread, concurrently,
 *     unless its comment says otherwise ("control threads"). None of them ever
 *     makes a worker wait: requests are posted through atomics and applied by
 *     the worker at its next step boundary (see docs/engine.md). Control
 *     calls do take short engine locks (the registry's read lock, the
 *     instance's mutex for a memcpy) that workers never take, so control
 *     threads may briefly wait for each other, never for a step.
 *   - Calls that change the set of instances or listeners (create, destroy,
 *     remove_listener, stop, destroy engine) may wait for a worker to pass a
 *     step boundary (bounded by one worker pass, typically < 1 ms). They must
 *     never be called from inside a listener callback; on a worker thread
 *     they refuse (FS_ESTATE, or nothing for the void ones) rather than
 *     deadlock.
 *
 * Units: SI. Times are seconds (double) unless a name ends in _ns, in which
 * case it is nanoseconds of CLOCK_MONOTONIC. Rates are Hz.
 *
 * Ownership
 *   - fs_engine_create_instance() COPIES the params block (model->params_size
 *     bytes); the caller may free its block as soon as the call returns.
 *     Instances of one model created with byte-identical params share one
 *     immutable engine copy (the forwarder's is 20 kB: a private copy each
 *     would keep every step's params out of the caches); the engine frees it
 *     with the last of them. memory_bytes counts each instance's share.
 *     Padding counts: build params in zeroed memory (as the catalog does) or
 *     equal params may not be recognised as such (which costs memory and
 *     cache, never correctness).
 *   - `const fs_model *` descriptors must outlive the engine (they are static
 *     `const fs_model fs_forwarder_model` etc.).
 *   - Records passed to listeners point into engine memory valid only for the
 *     duration of the callback: copy what you keep.
 *
 * Stability: this header is used by server/dds and server/gateway. Additions
 * are made at the end of structs/enums, so existing callers keep compiling;
 * the history of changes is the git log of this file.
 */
#ifndef FS_ENGINE_H
#define FS_ENGINE_H

#include <stddef.h>
#include <stdint.h>

#include "model.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- Results ------------------------------------------------------------ */

enum {
    FS_OK = 0,
    FS_ENOINST = -1,    /* no instance with that id */
    FS_EINVAL = -2,     /* bad argument (out-of-range value, wrong size, NULL) */
    FS_ELEASE = -3,     /* the control lease is held by another client */
    FS_ENOTHOLDER = -4, /* command or release from a client that does not hold the lease */
    FS_EFULL = -5,      /* max_instances / max_listeners reached */
    FS_ESTATE = -6,     /* not allowed in the current mode (e.g. step N while running) */
    FS_ENOMEM = -7,     /* allocation failed */
    FS_EPARAMS = -8,    /* model->params_finalize rejected the params (reason in err) */
    FS_EPERM = -9       /* not permitted (e.g. real-time scheduling without privilege) */
};
/* A short English text for a result code ("no such instance", ...). */
const char *fs_engine_strerror(int result);

/* ---- Identifiers -------------------------------------------------------- */

/* Instance ids are > 0 and are not reused while the engine lives (until the
 * 32-bit space wraps). 0 is never a valid id. */
typedef uint32_t fs_instance_id;

/* Client ids identify command producers for leases and for the "last command
 * applied" echo. 0 means "nobody". Ids must be unique across transports:
 * build them with FS_CLIENT_ID(transport, n), n < 2^56. */
typedef uint64_t fs_client_id;
#define FS_CLIENT_ID(transport, n)                                                                 \
    (((uint64_t)(transport) << 56) | ((uint64_t)(n)&0x00FFFFFFFFFFFFFFull))
#define FS_TRANSPORT_LOCAL   1u /* in-process callers, tests, benchmarks */
#define FS_TRANSPORT_DDS     2u
#define FS_TRANSPORT_GATEWAY 3u

/* ---- Engine ------------------------------------------------------------- */

typedef struct fs_engine fs_engine;

typedef struct fs_engine_config {
    unsigned n_workers;     /* worker threads; 0 = one per online core (DEFAULT) */
    unsigned max_instances; /* registry capacity, fixed at create; 0 = 4096 (DEFAULT) */
    unsigned max_listeners; /* 0 = 8 (DEFAULT) */
    /* A running instance that is more than max_backlog steps behind its
     * deadline slips: its pacing clock jumps to "now" (sim time does not jump;
     * it falls behind wall time) and the slip is counted. Up to max_backlog
     * overdue steps are caught up per pass. 0 = 10 (DEFAULT [P]). */
    unsigned max_backlog;
    /* Wall time an as-fast-as-possible (rtf 0) instance may step in one pass
     * before the worker serves the others; 0 = 0.0005 s (DEFAULT [P]). */
    double afap_slice_s;
    /* 0 = normal scheduling (DEFAULT). 1..99 = run the workers SCHED_FIFO at
     * this priority, so compilers and other busy processes on the host cannot
     * delay a deadline (needs CAP_SYS_NICE; fs_engine_start returns FS_EPERM
     * otherwise). The kernel's RT throttling still leaves other processes 5 %. */
    int rt_priority;
    /* Nonzero: pin worker i to the i-th CPU (wrapping) of the affinity set
     * the process has when fs_engine_start is called, so a worker's instances
     * stay in one core's caches and two workers never share a core. 0 =
     * leave placement to the kernel (DEFAULT). fs_worker_info.cpu says where
     * each worker went. Threads the process starts later (transports) keep
     * the whole set. */
    int pin_workers;
    /* For comparison runs only (the defaults are what the engine is tuned
     * for): nonzero = each instance keeps its own params copy instead of
     * sharing one immutable copy with every instance created with identical
     * params of the same model ... */
    int private_params;
    /* ... and nonzero = a worker steps its instances in the order they
     * arrived instead of grouped by machine and params (then by id). Either
     * way every instance is stepped once per deadline and results are the
     * same: instances are independent. */
    int ungrouped;
} fs_engine_config;

/* Fill with the defaults above (all zeros means the same). */
void fs_engine_config_default(fs_engine_config *config);

/* Allocate the engine (registry, worker structures); threads are not started.
 * Returns NULL on a bad config (reason in err) or out of memory. */
fs_engine *fs_engine_create(const fs_engine_config *config, char *err, size_t errlen);
/* Start the worker threads. Instances created before start begin stepping
 * now. Returns FS_OK, FS_EPERM (rt_priority not permitted) or FS_ENOMEM
 * (thread creation failed). Control threads. */
int fs_engine_start(fs_engine *e);
/* Stop gracefully: each worker finishes its current step and exits; joins all
 * threads. Instances stay (frozen) and can be listed; start() resumes them.
 * Idempotent. Control threads; never from a listener. */
void fs_engine_stop(fs_engine *e);
/* Stop if running, destroy every instance (lifecycle events are delivered),
 * free everything. NULL is accepted. */
void fs_engine_destroy(fs_engine *e);

unsigned fs_engine_n_workers(const fs_engine *e);
/* CLOCK_MONOTONIC now, in ns (the clock of every *_ns field). */
int64_t fs_engine_now_ns(void);

/* ---- Instances ---------------------------------------------------------- */

typedef enum {
    /* When a lock-step controller sends no step request within the timeout: */
    FS_LOCKSTEP_FALLBACK_RUN = 0,  /* leave lock-step and run at the instance's rtf (DEFAULT) */
    FS_LOCKSTEP_FALLBACK_PAUSE = 1 /* leave lock-step and pause */
} fs_lockstep_fallback;

typedef struct fs_instance_options {
    double dt;         /* fixed step, s; 0 = 0.001 (DEFAULT); must be in (0, 1] */
    double rtf;        /* real-time factor: 1 = wall clock, any positive value,
                          0 = as fast as possible (without starving others) */
    double publish_hz; /* state publication rate in wall-clock Hz (DEFAULT 50);
                          0 or any value >= the step rate = every step;
                          < 0 = only on demand (reset, end of a step-N batch).
                          Whatever the rate, the initial state (step 0) is
                          published once when the instance starts on its worker. */
    int start_paused;  /* nonzero: created paused */
    int lockstep;      /* nonzero: created in lock-step mode (advances only on fs_engine_step) */
    double lockstep_timeout_s;              /* 0 = 1.0 s (DEFAULT [P]); must be > 0 */
    fs_lockstep_fallback lockstep_fallback; /* DEFAULT FS_LOCKSTEP_FALLBACK_RUN */
    /* Nonzero: commands are applied only while some client holds the lease.
     * Zero (DEFAULT): with no lease held, any client's commands are applied;
     * once a lease is taken only the holder's are. */
    int require_lease;
    /* Replay (server/record): begin from recorded states instead of
     * model->state_init. initial_state is what a reset returns to,
     * start_state the state the instance begins in (NULL: initial_state);
     * model->state_size bytes each, copied during create. NULL (DEFAULT):
     * state_init. Never set from the network. */
    const void *initial_state, *start_state;
} fs_instance_options;

/* dt 0.001, rtf 1, publish 50 Hz, running, not lock-step, timeout 1 s, fallback run. */
void fs_instance_options_default(fs_instance_options *opt);

/* The one rule for options that come from outside the process — config-file
 * defaults and boot instances, DDS create requests, gateway creates — after
 * each transport has filled in its own defaults: dt in [1e-5, 1] s; rtf 0
 * or in [FS_RTF_MIN, 1000]; publish_hz 0 (every step) or in [0.01, 10000]
 * Hz; lockstep_timeout_s 0 (default) or in [0.001, 3600] s; a known
 * fallback. Stricter than fs_engine_create_instance, which code in this
 * process may call with more (on-demand publication, faster rates).
 * Returns FS_OK, or FS_EINVAL with one sentence in why. Pure. */
#define FS_OPT_DT_MIN               1e-5
#define FS_OPT_DT_MAX               1.0
#define FS_OPT_RTF_MAX              1000.0
#define FS_OPT_PUBLISH_HZ_MIN       0.01
#define FS_OPT_PUBLISH_HZ_MAX       10000.0
#define FS_OPT_LOCKSTEP_TIMEOUT_MIN 1e-3
#define FS_OPT_LOCKSTEP_TIMEOUT_MAX 3600.0
int fs_instance_options_check(const fs_instance_options *opt, char *why, size_t whylen);

/* Create an instance of `model` with a copy of `params` (already finalized by
 * the caller with model->params_finalize; the engine does not finalize).
 * The model must have every entry, hold() included (FS_EINVAL otherwise).
 * Its state is model->state_init(params), remembered for fs_engine_reset; its
 * command starts as model->command_neutral. Placement: the worker with the
 * least measured load. opt NULL = defaults. Allowed before and after start.
 * On success stores the id, delivers FS_EVENT_CREATED to listeners (on this
 * thread) and returns FS_OK; otherwise FS_EINVAL / FS_EFULL / FS_ENOMEM. */
int fs_engine_create_instance(fs_engine *e, const fs_model *model, const void *params,
                              const fs_instance_options *opt, fs_instance_id *id_out);
/* Remove an instance without disturbing the others: it stops being stepped at
 * the next step boundary of its worker, then its memory is freed by the
 * calling thread (after the worker has let go of it). Delivers
 * FS_EVENT_DESTROYED. Returns FS_OK or FS_ENOINST. Never from a listener. */
int fs_engine_destroy_instance(fs_engine *e, fs_instance_id id);

/* ---- Time control ------------------------------------------------------- */
/* All take effect at the instance's next step boundary; none waits for the
 * worker. They return FS_OK, FS_ENOINST, FS_EINVAL or FS_ESTATE. */

int fs_engine_pause(fs_engine *e, fs_instance_id id);
int fs_engine_resume(fs_engine *e, fs_instance_id id); /* also leaves lock-step */
/* Advance exactly n steps (n >= 1) as fast as possible, then hold. Allowed
 * while paused or in lock-step (where it is the controller's advance request
 * and restarts the lock-step timeout); FS_ESTATE while running. Requests
 * accumulate: two step(3) calls give 6 steps. The last step of a batch is
 * always published. */
int fs_engine_step(fs_engine *e, fs_instance_id id, uint32_t n);
/* Back to the initial state: step 0, sim time 0, model state as created.
 * Keeps mode, rates, lease and the latest command. Publishes the reset state
 * once. Counters (late steps, commands, ...) are kept. */
int fs_engine_reset(fs_engine *e, fs_instance_id id);
/* rtf = 0 (as fast as possible) or FS_RTF_MIN <= rtf <= FS_RTF_MAX;
 * anything else is FS_EINVAL. Same rule for fs_instance_options.rtf. */
#define FS_RTF_MIN 1e-3
#define FS_RTF_MAX 1e6
int fs_engine_set_rtf(fs_engine *e, fs_instance_id id, double rtf);
/* Same meaning as fs_instance_options.publish_hz. */
int fs_engine_set_publish_hz(fs_engine *e, fs_instance_id id, double hz);
/* Lock-step on/off. timeout_s <= 0 keeps the current timeout. Turning it off
 * returns to running (paused instances stay paused). */
int fs_engine_set_lockstep(fs_engine *e, fs_instance_id id, int on, double timeout_s,
                           fs_lockstep_fallback fallback);

/* ---- Commands and control lease ---------------------------------------- */

/* Post a command (model->command_size bytes, copied). Never blocks the
 * worker; producers of the same instance serialize on a short per-instance
 * mutex (a memcpy). Latest wins: the worker applies the newest command at its
 * next step boundary; discrete events are counters inside the command struct
 * so nothing is lost when an intermediate command is overwritten.
 * `seq` is the client's sequence number, echoed as cmd_seq in the state
 * records of steps that used this command.
 * Returns FS_OK, FS_ENOTHOLDER (another client holds the lease, or
 * require_lease and nobody does; counted in commands_rejected, not applied),
 * FS_ENOINST, FS_EINVAL (size mismatch, client 0). */
int fs_engine_command(fs_engine *e, fs_instance_id id, fs_client_id client, uint64_t seq,
                      const void *command, size_t size);

/* Take the control lease. FS_OK if free or already held by `client`;
 * FS_ELEASE if held by another client, unless force (admin takeover). */
int fs_engine_take_control(fs_engine *e, fs_instance_id id, fs_client_id client, int force);
/* Release it. FS_OK, or FS_ENOTHOLDER if `client` does not hold it. */
int fs_engine_release_control(fs_engine *e, fs_instance_id id, fs_client_id client);
/* The transport reports a client gone (disconnect, liveliness lost): every
 * lease it holds ends and the instance holds (fs_engine_hold, with reason,
 * an fs_hold_reason); an instance in lock-step whose lease it held applies
 * its lock-step fallback at once. Returns the number of leases released. */
unsigned fs_engine_client_gone(fs_engine *e, fs_client_id client, int reason);

/* ---- Hold ------------------------------------------------------------------ */

/* Why an instance was put on hold: the route by which its controller went
 * away (docs/protocol.md and docs/dds.md, "When the controller goes away"). */
typedef enum {
    FS_HOLD_NONE = 0,
    FS_HOLD_CONNECTION_CLOSED, /* the controller's WebSocket closed (close frame) */
    FS_HOLD_CONNECTION_LOST,   /* its TCP connection ended without a close frame */
    FS_HOLD_PING_TIMEOUT,      /* it stopped answering the gateway's pings */
    FS_HOLD_SESSION_EXPIRED,   /* its session's grace period ran out: the lease ends */
    FS_HOLD_SESSION_RESUMED,   /* its session was resumed on another connection */
    FS_HOLD_LEASE_FORCED,      /* an admin took the lease over */
    FS_HOLD_LEASE_RELEASED,    /* the holder released the lease */
    FS_HOLD_CONTROLLER_LOST,   /* a DDS controller's writer / participant is gone */
    FS_HOLD_LOCKSTEP_TIMEOUT,  /* a lock-step controller sent no step within the timeout */
    FS_HOLD_CLIENT_GONE,       /* another transport reported its client gone */
    FS_HOLD_N
} fs_hold_reason;
/* "connection_closed", "lease_released", ... ("" for FS_HOLD_NONE). */
const char *fs_hold_reason_name(fs_hold_reason reason);

/* The hold command of an instance (model->hold, see model.h): computed from
 * its own params, its state and the command in effect as of its last
 * publication or last applied command, whichever is newer (a copy the
 * worker refreshes without waiting; at most one worker pass old, plus a
 * command posted but not applied yet). cmd_out: model->command_size bytes.
 * For a transport that patches commands field by field, this is where a new
 * lease starts. FS_OK, FS_ENOINST or FS_EINVAL (size). Any thread. */
int fs_engine_hold_command(fs_engine *e, fs_instance_id id, void *cmd_out, size_t size);
/* Put the instance on hold: what a transport does when the controller of an
 * instance goes away but keeps its lease (a gateway session detached from
 * its connection). The worker, at its next step boundary, drops any command
 * still pending from that controller and makes model->hold() of the state AT
 * THAT BOUNDARY the command in effect (keeping the seq and client of the
 * command it replaces, so the echo never goes back); the instance info then
 * shows hold_reason and held_since until a controller's next command is
 * applied. `from` is the client whose control ended (0: whoever). The engine
 * itself holds on every lease change: release_control (lease_released),
 * take_control with force from another holder (lease_forced),
 * client_gone (its reason) and a lock-step timeout (lockstep_timeout).
 * Each request counts once in fs_engine_hold_counts. FS_OK, FS_ENOINST,
 * FS_EINVAL (reason out of range). Any thread but a worker. */
int fs_engine_hold(fs_engine *e, fs_instance_id id, fs_hold_reason reason, fs_client_id from);
/* The largest command (bytes) a transport needs a fixed buffer for. */
#define FS_HOLD_MAX_COMMAND 4096
/* Holds requested since the engine was created, by reason (for /metrics). */
void fs_engine_hold_counts(fs_engine *e, uint64_t counts[FS_HOLD_N]);

/* ---- Faults ---------------------------------------------------------------- */

/* Inject or clear a fault of the instance's model (model.h, fs_fault) at
 * its next step boundary, paused or not: the worker applies it to the
 * model state with model->fault and reports it to the recording tap
 * (FS_TAP_FAULT), so a replay applies it at the same step. A reset clears
 * every fault (it returns to the initial state). FS_OK, FS_ENOINST,
 * FS_EINVAL (fs_fault_check refused it; the model has no faults),
 * FS_EFULL (FS_FAULT_QUEUE faults still waiting for the worker). Any
 * thread; never waits for a worker. */
#define FS_FAULT_QUEUE 8
int fs_engine_fault(fs_engine *e, fs_instance_id id, const fs_fault *fault);

/* ---- Publication -------------------------------------------------------- */

typedef enum {
    FS_STATUS_RUNNING = 0,
    FS_STATUS_PAUSED = 1,
    FS_STATUS_STEPPING = 2, /* executing a step-N batch (paused or lock-step) */
    FS_STATUS_LOCKSTEP = 3  /* lock-step, waiting for the controller's request */
} fs_instance_status;
const char *fs_instance_status_name(fs_instance_status s); /* "running", ... */

/* What a listener receives after each step due for publication. */
typedef struct fs_state_record {
    fs_instance_id id;
    const fs_model *model;
    uint64_t step;           /* steps taken since create/reset */
    double sim_time;         /* s = step * dt */
    uint64_t cmd_seq;        /* seq of the last command applied (0: none yet) */
    fs_client_id cmd_client; /* client that sent it (0: none yet) */
    int64_t wall_ns;         /* CLOCK_MONOTONIC when the step finished */
    const void *obs;         /* model->obs_size bytes from model->observe; valid
                                only during the callback */
    size_t obs_size;
    /* Added 08:45 — the instance's mode at this publication, so a transport
     * need not look the instance up on the worker thread: */
    fs_instance_status status; /* the end of a step-N batch shows the held state */
    int lockstep;
    fs_client_id lease_holder; /* 0: nobody */
    /* CLOCK_MONOTONIC ns at which the worker took cmd_seq from the mailbox,
     * just before the step that first applied it (0: none yet). For
     * per-hop latency tracing (docs/benchmarks.md). */
    int64_t cmd_taken_ns;
    /* 1 on the first publication after the worker applied a new command (its
     * controller may be waiting to see it), else 0. A listener that batches
     * the wake-ups of its own thread (on_pass_end) wakes it at once for this
     * one. */
    int cmd_fresh;
} fs_state_record;

typedef enum {
    FS_EVENT_CREATED = 0,   /* on the creating thread, after the instance is listed */
    FS_EVENT_DESTROYED = 1, /* on the destroying thread, after it is gone */
    FS_EVENT_CHANGED = 2    /* mode, rate, lease or lock-step changed; on the thread
                               that changed it, which may be a worker (lock-step
                               fallback) */
} fs_lifecycle_event;

typedef struct fs_instance_info fs_instance_info;

typedef struct fs_listener {
    /* Called on a worker thread after a step due for publication. MUST NOT
     * BLOCK (no blocking locks, no I/O waits): copy what you need into your
     * own buffer and wake your own thread. May call fs_engine_command and
     * fs_engine_instance_info / fs_engine_snapshot (short locks shared with
     * control threads only); avoid time control from here (it delivers
     * FS_EVENT_CHANGED on this thread); nothing else.
     * NULL = not interested. */
    void (*on_state)(void *user, const fs_state_record *rec);
    /* Lifecycle; `info` is valid during the call. Must not block for long;
     * must not create/destroy instances or (un)register listeners. NULL ok. */
    void (*on_event)(void *user, fs_lifecycle_event ev, const fs_instance_info *info);
    void *user;
    /* Called on a worker thread at the end of each pass of that worker in
     * which it called on_state, after every instance due in the pass was
     * stepped and published; the same rules as on_state. A listener may
     * leave its own thread asleep for ordinary states (cmd_fresh 0) and wake
     * it here: one wake-up per pass instead of one per state, and the thread
     * does not take a core from the worker in the middle of its pass.
     * NULL = not interested. */
    void (*on_pass_end)(void *user);
} fs_listener;

/* Register a listener (copied). Any time. Returns a handle >= 0, or
 * FS_EFULL / FS_EINVAL. */
int fs_engine_add_listener(fs_engine *e, const fs_listener *listener);
/* Unregister; when it returns no worker is inside its callbacks and none will
 * call it again. Never from a listener. */
void fs_engine_remove_listener(fs_engine *e, int handle);

/* Copy the most recently published observation of an instance (for a late
 * subscriber). obs_out must hold model->obs_size bytes; rec->obs is set to
 * obs_out. FS_OK, FS_ENOINST, or FS_ESTATE if nothing was published yet. */
int fs_engine_snapshot(fs_engine *e, fs_instance_id id, fs_state_record *rec, void *obs_out,
                       size_t obs_size);

/* ---- Inspection --------------------------------------------------------- */

struct fs_instance_info {
    fs_instance_id id;
    const fs_model *model; /* model->name is the machine */
    fs_instance_status status;
    unsigned worker; /* index of the worker stepping it */
    uint64_t step;
    double sim_time; /* s */
    double dt;       /* s */
    double rtf;
    double publish_hz; /* as set (see fs_instance_options) */
    int lockstep;
    double lockstep_timeout_s;
    fs_lockstep_fallback lockstep_fallback;
    uint64_t lockstep_timeouts; /* times the fallback was applied */
    fs_client_id lease_holder;  /* 0: nobody */
    fs_hold_reason hold_reason; /* FS_HOLD_NONE unless on hold (fs_engine_hold) */
    double held_since;          /* sim time (s) the hold took effect; valid while held */
    uint64_t holds;             /* times this instance was put on hold */
    uint64_t cmd_seq;           /* last command applied */
    fs_client_id cmd_client;
    uint64_t commands_received; /* accepted into the mailbox */
    uint64_t commands_rejected; /* from non-holders */
    uint64_t commands_applied;  /* distinct commands the worker took from the mailbox */
    uint64_t publications;
    /* Lateness: a step is late when it starts more than one step period
     * (dt / rtf of wall time) after its deadline. rtf-0 steps have no deadline. */
    uint64_t late_steps;
    double worst_lateness_s;
    uint64_t slips;      /* times the backlog exceeded max_backlog and pacing skipped ahead */
    double slipped_s;    /* total wall time skipped by slips */
    double step_cost_s;  /* smoothed wall cost of one model step (EWMA) */
    size_t memory_bytes; /* its own block plus its share of a shared params copy */
};

/* Info of one instance. FS_OK or FS_ENOINST. */
int fs_engine_instance_info(fs_engine *e, fs_instance_id id, fs_instance_info *out);
/* Fill up to cap infos (in id order); returns the number of instances
 * (which may exceed cap). out may be NULL with cap 0 to count. */
size_t fs_engine_list(fs_engine *e, fs_instance_info *out, size_t cap);

typedef struct fs_worker_info {
    unsigned index;
    unsigned n_instances;
    double load; /* fraction of wall time spent stepping (smoothed, 0..1+) */
    uint64_t steps;
    uint64_t late_steps; /* sum over its instances, including ones since destroyed */
    double worst_lateness_s;
    uint64_t slips;
    uint64_t passes; /* scheduling passes (wake-ups) */
    int cpu;         /* the CPU it is pinned to (pin_workers), -1 = not pinned */
} fs_worker_info;

/* FS_OK or FS_EINVAL (index out of range). */
int fs_engine_worker_info(fs_engine *e, unsigned index, fs_worker_info *out);

/* ---- Recording tap ------------------------------------------------------ */
/* What a recorder needs to reproduce an instance bit for bit, reported by the
 * instance's worker at its step boundaries, in order. Added for
 * server/record; nothing else should need it. */

typedef enum {
    FS_TAP_BEGIN = 0,   /* the tap is live from here; state = the state now,
                           command = the command in force, client = lease holder */
    FS_TAP_COMMAND = 1, /* a new command is applied from step `step` + 1 on */
    FS_TAP_STEPPED = 2, /* step `step` is done; state = the state after it */
    FS_TAP_RESET = 3,   /* back to the initial state (step 0); state = it */
    FS_TAP_MODE = 4,    /* paused / lockstep / rtf as the worker applied them */
    FS_TAP_BATCH = 5,   /* n more steps requested (step N, lock-step advance) */
    FS_TAP_LEASE = 6,   /* the lease holder seen at this boundary changed */
    FS_TAP_FAULT = 7    /* a fault was injected or cleared before step `step` + 1 */
} fs_tap_kind;

typedef struct fs_tap_event {
    fs_tap_kind kind;
    fs_instance_id id;
    uint64_t step;         /* steps since create/reset when the event happened */
    int64_t wall_ns;       /* CLOCK_MONOTONIC */
    const void *state;     /* BEGIN, STEPPED, RESET: model->state_size bytes */
    const void *command;   /* COMMAND, BEGIN: model->command_size bytes */
    uint64_t seq;          /* COMMAND: the client's sequence number */
    fs_client_id client;   /* COMMAND: its sender; LEASE: the new holder (0: none) */
    int paused, lockstep;  /* MODE */
    double rtf;            /* MODE */
    uint64_t n;            /* BATCH: steps requested; RESET: steps taken before it */
    const fs_fault *fault; /* FAULT: what was injected or cleared (model.h) */
} fs_tap_event;

typedef struct fs_tap {
    /* On the instance's worker thread. MUST NOT BLOCK and must not call the
     * engine: copy what you need (pointers are valid during the call). */
    void (*on_event)(void *user, const fs_tap_event *ev);
    void *user;
} fs_tap;

/* Attach a tap to an instance (NULL detaches). The tap struct is not copied:
 * it must stay valid until a later fs_engine_set_tap on the same instance
 * returns or the instance is destroyed; when either returns the worker no
 * longer calls it. One tap per instance (a second replaces the first).
 * FS_OK, FS_ENOINST, FS_ESTATE (from a worker thread). Control threads. */
int fs_engine_set_tap(fs_engine *e, fs_instance_id id, const fs_tap *tap);

/* Copy an instance's params block and initial state (both immutable after
 * create); either out pointer may be NULL. FS_OK, FS_ENOINST, FS_EINVAL (a
 * size that is not model->params_size / state_size). */
int fs_engine_instance_setup(fs_engine *e, fs_instance_id id, void *params_out, size_t params_size,
                             void *state0_out, size_t state_size);

#ifdef __cplusplus
}
#endif

#endif
