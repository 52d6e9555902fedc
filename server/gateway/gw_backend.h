/* gw_backend.h — what the gateway needs from "the simulations", and nothing
 * more, in plain C structs. Two implementations: gw_backend_engine.c (a local
 * fs_engine, the default inside fieldsimd) and, where built, a DDS one
 * (gw_backend_dds.c, --gateway-only); gw_backend_multi.c puts both behind
 * one table, merging their rows by server id.
 *
 * Instance ids are 64-bit numbers (gw_iid), parsed once from the wire at the
 * protocol edge (gw_proto.c): a local engine's ids are < 2^32, DDS ids are
 * (server_id << 32) | local id. Rows carry the id as a number and the model
 * as its descriptor; the gateway's one encoder (gw_directory.c) writes them
 * as JSON. 0 is never an instance (a malformed id on the wire reads as 0 and
 * is "not found").
 *
 * Threading: every function of the ops table is called on the gateway's
 * service thread and must not block, except that for an instance (or a
 * create) for which blocks() says 1, create, destroy, time_control,
 * take_lease, release_lease and want_rate are called on the gateway's one
 * request thread instead (gw_async.c), concurrently with the service
 * thread's calls: such a backend guards its own state. The sink callbacks
 * are called by the backend from any thread (engine workers, DDS listeners,
 * the request thread); they copy and return at once.
 */
#ifndef FS_GW_BACKEND_H
#define FS_GW_BACKEND_H

#include <stddef.h>
#include <stdint.h>
#include <jansson.h>

#include "engine.h"
#include "model.h"
#include "gw_error.h"

/* Room for an instance id in decimal (20 digits) as the wire shows it. */
#define GW_ID_MAX 48

typedef uint64_t gw_iid;

typedef enum {
    GW_TIME_PAUSE,
    GW_TIME_RESUME,
    GW_TIME_STEP,      /* arg = number of steps (>= 1) */
    GW_TIME_RESET,     /* back to the initial state, step 0 */
    GW_TIME_RATE,      /* arg = real-time factor (0 = as fast as possible) */
    GW_TIME_LOCK_STEP, /* arg = timeout s (> 0), -1 = on with the default, 0 = off */
} gw_time_op;

/* One instance as the directory lists it. */
typedef struct gw_instance_row {
    gw_iid id;
    const fs_model *model;
    uint32_t server_id; /* 0: this gateway's own engine, not on DDS ("local") */
    const char *status; /* static: "running", "paused", "stepping", "lockstep" */
    uint64_t step;
    double sim_time, dt; /* s */
    double rtf;          /* real-time factor */
    double publish_hz;   /* Hz, as set (0 every step, < 0 on demand) */
    int lockstep, leased;
    uint64_t late_steps;
    double worst_lateness_s;
    /* Known only for a local engine (a DDS directory entry has none of it):
     * written as null otherwise. */
    int have_engine_detail;
    uint64_t cmd_seq;
    double lockstep_timeout_s;
    uint64_t lockstep_timeouts;
    double step_cost_s; /* smoothed wall time of one model step (s, EWMA; engine.h) */
    /* On hold (its controller went away, docs/protocol.md): the route's name
     * (static, fs_hold_reason_name) and the sim time (s) it took effect.
     * NULL while a controller drives it or where unknown (written as null). */
    const char *hold_reason;
    double held_since;
} gw_instance_row;

#define GW_MAX_WORKER_LOADS 64

/* One simulation server. */
typedef struct gw_server_row {
    uint32_t server_id; /* 0: this gateway's own engine, not on DDS ("local") */
    char host[64];
    int pid;
    char version[16]; /* "" unknown */
    unsigned workers, instances;
    double load; /* mean worker load, 0..1+ */
    uint64_t late_steps, slips;
    double uptime_s; /* < 0 unknown */
    unsigned n_worker_load;
    double worker_load[GW_MAX_WORKER_LOADS]; /* per worker (a local engine) */
} gw_server_row;

/* create's "options", checked and typed at the protocol edge. */
typedef struct gw_create_opts {
    /* Over the engine's defaults, checked by the rule every path shares
     * (fs_instance_options_check): what a local engine creates with. */
    fs_instance_options engine;
    /* Which of them the client gave (a remote server fills the others with
     * its own configured defaults). */
    int has_dt, has_rtf, has_publish_hz, has_lockstep_timeout;
    int has_server;
    uint32_t server_id; /* with has_server: 0 = "local" (this gateway's engine) */
} gw_create_opts;

/* One state record as handed over by the backend: obs points to
 * model->obs_size bytes valid only during the call. */
typedef struct gw_state_in {
    uint64_t step;
    double sim_time; /* s */
    uint64_t seq;    /* sequence of the last command applied, 0 = none */
    const void *obs;
    /* CLOCK_MONOTONIC ns: when the command seq was taken from the mailbox,
     * and when this state was published; 0 where the backend cannot tell
     * (the per-hop trace, gw_trace.h). */
    int64_t cmd_taken_ns, published_ns;
    /* 1: the backend calls sink.on_flush when its batch (a worker's pass) is
     * over, so this state need not wake the service thread by itself; 0:
     * wake it now (a state showing a new command, or a backend that does not
     * batch). */
    int defer_wake;
} gw_state_in;

/* Implemented by the gateway; called by the backend from any thread. */
typedef struct gw_sink {
    void *ctx;
    /* A new state of a watched instance; cookie is the one given to watch(). */
    void (*on_state)(void *cookie, const gw_state_in *st);
    /* Something in the directory changed (instance created/destroyed, lease,
     * paused...). The gateway re-lists on its own thread. */
    void (*on_directory)(void *ctx);
    /* The end of a batch of states handed over with defer_wake: wake the
     * service thread if any of them was. Any thread. */
    void (*on_flush)(void *ctx);
} gw_sink;

typedef struct gw_backend_ops {
    /* Fill up to cap rows; return how many there are (may exceed cap). */
    size_t (*list_servers)(void *impl, gw_server_row *out, size_t cap);
    size_t (*list_instances)(void *impl, gw_instance_row *out, size_t cap);
    /* The model of an instance, or NULL if there is no such instance. */
    const fs_model *(*model_of)(void *impl, gw_iid id);
    /* Whether this backend can create machines of model (a catalog entry). */
    int (*can_create)(void *impl, const fs_model *model);

    int (*create)(void *impl, const fs_model *model, const json_t *params,
                  const gw_create_opts *opt, gw_iid *id_out, gw_error *err);
    int (*destroy)(void *impl, gw_iid id, gw_error *err);
    int (*time_control)(void *impl, gw_iid id, gw_time_op op, double arg, gw_error *err);

    /* Control lease on behalf of client (a gateway session number). */
    int (*take_lease)(void *impl, gw_iid id, uint64_t client, int force, gw_error *err);
    int (*release_lease)(void *impl, gw_iid id, uint64_t client, gw_error *err);
    /* A full command struct of model (the instance's, which the caller
     * already knows: model->command_size bytes). */
    int (*command)(void *impl, gw_iid id, const fs_model *model, uint64_t client, uint64_t seq,
                   const void *cmd, gw_error *err);

    /* Fill cmd (model->command_size bytes) with the instance's hold command
     * (model.h, hold: its own params and, where the backend has it, its
     * current state). */
    void (*neutral_command)(void *impl, gw_iid id, const fs_model *model, void *cmd);

    /* Start (on = 1) or stop delivering states of id to sink.on_state with
     * cookie. After watch(off) returns no call with that cookie is running
     * or will start. Returns 0 or -1 (no such instance). */
    int (*watch)(void *impl, gw_iid id, int on, void *cookie, gw_error *err);

    /* Ask that the instance publish at least hz (0 = every step). */
    void (*want_rate)(void *impl, gw_iid id, double hz);
    /* Deliver the latest published state once to on_state with cookie (for
     * a new subscriber of a paused instance). No-op if none yet. */
    void (*snapshot)(void *impl, gw_iid id, void *cookie);

    /* Stats for /metrics: late steps summed over local instances. */
    uint64_t (*late_steps)(void *impl);

    /* A session ended for good (grace period over or gateway stopping): end
     * whatever the backend still attributes to that client (an engine holds
     * the instances it controlled, for `reason`, an fs_hold_reason, and
     * applies their lock-step fallback). May be NULL. */
    void (*client_gone)(void *impl, uint64_t client, int reason);

    /* The controller of id (client, which keeps its lease) went away: put
     * the instance on hold for `reason` (an fs_hold_reason; engine.h,
     * fs_engine_hold). NULL: the gateway commands neutral_command instead. */
    int (*hold)(void *impl, gw_iid id, uint64_t client, int reason, gw_error *err);
    /* Holds requested by reason (fs_engine_hold_counts) of the instances it
     * runs itself, for /metrics. NULL: none of its own. */
    void (*hold_counts)(void *impl, uint64_t *counts /* FS_HOLD_N entries */);

    /* Called every 250 ms on the service thread (a backend without change
     * notifications polls its directory here). May be NULL. */
    void (*tick)(void *impl);

    /* Whether requests about instance id (opt != NULL: a create with these
     * options instead) may wait on the network, so the gateway makes them
     * from its request thread. NULL = never (a local engine answers at once). */
    int (*blocks)(void *impl, gw_iid id, const gw_create_opts *opt);

    /* Copy the instance's params block (model->params_size bytes) into out,
     * or with out NULL only say whether it could: 0, or -1 (no such
     * instance, or one whose params this gateway cannot see, such as another
     * server's over DDS). NULL: params are never known here. */
    int (*instance_params)(void *impl, gw_iid id, void *out, size_t size);

    /* Inject or clear a fault (model.h fs_fault) at the instance's next
     * step boundary (engine.h, fs_engine_fault). NULL: this backend's
     * instances take no faults (unsupported). */
    int (*fault)(void *impl, gw_iid id, const fs_fault *fault, gw_error *err);

    void (*destroy_backend)(void *impl);
} gw_backend_ops;

typedef struct gw_backend {
    const gw_backend_ops *ops;
    void *impl;
} gw_backend;

struct fs_engine;
/* The local-engine backend. Returns 0 or -1 with err. */
int gw_backend_engine_init(gw_backend *be, struct fs_engine *engine, const gw_sink *sink,
                           gw_error *err);

struct fs_dds_client;
/* The DDS backend over fs_dds_client (server/dds/dds_client.h); only in
 * builds with DDS (FS_GW_HAVE_DDS). Returns 0 or -1 with err. */
int gw_backend_dds_init(gw_backend *be, struct fs_dds_client *dds_client, const gw_sink *sink,
                        gw_error *err);
/* Both: local instances through the engine, other servers' through DDS
 * (gw_backend_multi.c; DDS builds only). */
int gw_backend_multi_init(gw_backend *be, struct fs_engine *engine,
                          struct fs_dds_client *dds_client, const gw_sink *sink, gw_error *err);

#endif
