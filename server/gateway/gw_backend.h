/* gw_backend.h — what the gateway needs from "the simulations", and nothing
 * more. Two implementations: gw_backend_engine.c (a local fs_engine, the
 * default inside fieldsimd) and, where built, a DDS one (--gateway-only).
 *
 * Instance ids are strings on the wire and here (a local engine's numeric id
 * printed in decimal); a backend parses them back.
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

#include "model.h"
#include "gw_error.h"

#define GW_ID_MAX 48

typedef enum {
    GW_TIME_PAUSE,
    GW_TIME_RESUME,
    GW_TIME_STEP,      /* arg = number of steps (>= 1) */
    GW_TIME_RESET,     /* back to the initial state, step 0 */
    GW_TIME_RATE,      /* arg = real-time factor (0 = as fast as possible) */
    GW_TIME_LOCK_STEP, /* arg = 1 on, 0 off */
} gw_time_op;

/* One state record as handed over by the backend: obs points to
 * model->obs_size bytes valid only during the call. */
typedef struct gw_state_in {
    uint64_t step;
    double sim_time; /* s */
    uint64_t seq;    /* sequence of the last command applied, 0 = none */
    const void *obs;
} gw_state_in;

/* Implemented by the gateway; called by the backend from any thread. */
typedef struct gw_sink {
    void *ctx;
    /* A new state of a watched instance; cookie is the one given to watch(). */
    void (*on_state)(void *cookie, const gw_state_in *st);
    /* Something in the directory changed (instance created/destroyed, lease,
     * paused...). The gateway re-lists on its own thread. */
    void (*on_directory)(void *ctx);
} gw_sink;

typedef struct gw_backend_ops {
    /* JSON array of server objects {"name", "instances", "late_steps", ...}. */
    json_t *(*list_servers)(void *impl);
    /* JSON array of instance objects {"id", "model", "server", "step",
     * "sim_time", "paused", "rate", "lock_step", "leased", "late_steps"}. */
    json_t *(*list_instances)(void *impl);
    /* The model of an instance, or NULL if there is no such instance. */
    const fs_model *(*model_of)(void *impl, const char *id);
    /* The model of a given name (for create), or NULL. */
    const fs_model *(*model_named)(void *impl, const char *name);

    int (*create)(void *impl, const char *model, const json_t *params, const json_t *options,
                  char id_out[GW_ID_MAX], gw_error *err);
    int (*destroy)(void *impl, const char *id, gw_error *err);
    int (*time_control)(void *impl, const char *id, gw_time_op op, double arg, gw_error *err);

    /* Control lease on behalf of client (a gateway session number). */
    int (*take_lease)(void *impl, const char *id, uint64_t client, int force, gw_error *err);
    int (*release_lease)(void *impl, const char *id, uint64_t client, gw_error *err);
    /* A full command struct (model->command_size bytes). */
    int (*command)(void *impl, const char *id, uint64_t client, uint64_t seq, const void *cmd,
                   gw_error *err);

    /* Fill cmd (model->command_size bytes) with the instance's neutral
     * command (all axes still). */
    void (*neutral_command)(void *impl, const char *id, void *cmd);

    /* Start (on = 1) or stop delivering states of id to sink.on_state with
     * cookie. After watch(off) returns no call with that cookie is running
     * or will start. Returns 0 or -1 (no such instance). */
    int (*watch)(void *impl, const char *id, int on, void *cookie, gw_error *err);

    /* The publication rate the gateway's subscribers need now (Hz; 0 = none
     * beyond the instance's own). The backend raises the instance's rate to
     * hz when it publishes slower, remembers the rate it had, and goes back
     * to it when a later call asks for less. An instance that publishes every
     * step, or only on demand, is left alone. */
    void (*want_rate)(void *impl, const char *id, double hz);
    /* Deliver the latest published state once to on_state with cookie (for
     * a new subscriber of a paused instance). No-op if none yet. */
    void (*snapshot)(void *impl, const char *id, void *cookie);

    /* Stats for /metrics: late steps summed over local instances. */
    uint64_t (*late_steps)(void *impl);

    /* A session ended for good (grace period over or gateway stopping): end
     * whatever the backend still attributes to that client (an engine applies
     * the lock-step fallback of instances it controlled). May be NULL. */
    void (*client_gone)(void *impl, uint64_t client);

    /* Called every 250 ms on the service thread (a backend without change
     * notifications polls its directory here). May be NULL. */
    void (*tick)(void *impl);

    /* Whether requests about instance id (id == NULL: a create with these
     * options) may wait on the network, so the gateway makes them from its
     * request thread. NULL = never (a local engine answers at once). */
    int (*blocks)(void *impl, const char *id, const json_t *create_options);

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

/* The DDS backend over fs_dds_client (server/dds/dds_client.h); only in
 * builds with DDS (FS_GW_HAVE_DDS). Returns 0 or -1 with err. */
int gw_backend_dds_init(gw_backend *be, void *dds_client, const gw_sink *sink, gw_error *err);
/* Both: local instances through the engine, other servers' through DDS
 * (gw_backend_multi.c; DDS builds only). */
int gw_backend_multi_init(gw_backend *be, struct fs_engine *engine, void *dds_client,
                          const gw_sink *sink, gw_error *err);

#endif
