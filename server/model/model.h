/* model.h — the one interface between a machine model and everything else.
 *
 * Modelled on MuJoCo's mjModel/mjData split:
 *   params  immutable after fs_model.params_finalize(); shared read-only by
 *           every instance of that configuration (any thread may read it);
 *   state   a plain struct of numbers, copyable with memcpy, owned by one
 *           instance and touched only by the thread stepping it;
 *   command a plain struct: continuous values (latest wins) plus discrete
 *           events as monotonically increasing counters, so a transport that
 *           keeps only the latest command never loses an event (the model
 *           remembers the last counter it acted on in its state);
 *   obs     the published record, filled by observe().
 *
 * step() and observe() are pure: same inputs, same bits out; they never
 * allocate, lock, log or touch globals. Commands apply at step boundaries.
 *
 * Transports serialize commands and observations generically through the
 * field tables below (the WebSocket gateway reads them at run time; the DDS
 * machine types are generated from them at build time, server/dds/wire_gen.c),
 * so adding a field to a machine needs no transport code.
 * Nothing under server/model/ depends on the engine or on any transport.
 */
#ifndef FS_MODEL_H
#define FS_MODEL_H

#include <stddef.h>
#include <stdint.h>

typedef enum { FS_FIELD_F64 = 0, FS_FIELD_U32 = 1 } fs_field_type;

/* One named field of a command or observation struct: `count` consecutive
 * values of `type` at `offset`. */
typedef struct fs_field {
    const char *name; /* snake_case, stable on the wire */
    fs_field_type type;
    size_t offset;
    unsigned count;
    const char *unit; /* SI unit, "1" for dimensionless, "" for counters */
    const char *doc;  /* one line for docs/protocol.md and --help */
} fs_field;

/* One frame of a machine's links, for 3D views (the gateway publishes them as
 * Foxglove FrameTransforms): where a link frame sits in its parent frame. */
typedef struct fs_link_frame {
    const char *name; /* static, unique within the machine, e.g. "boom" */
    int parent;       /* index of the parent frame in the same list; -1: the machine's world */
    double r[9];      /* orientation in the parent frame, row-major (columns: child axes) */
    double p[3];      /* origin in the parent frame [m] */
} fs_link_frame;

/* Room link_frames() may fill. */
#define FS_MAX_LINK_FRAMES 12

/* A fault an instructor injects into a running machine (docs/training.md,
 * "Faults"): `kind` indexes the model's fault table, `target` the function
 * or drive it hits (the kind's targets), `value` its size in the kind's
 * unit. clear != 0 removes that fault (value unused). Plain value. */
typedef struct fs_fault {
    uint32_t kind, target, clear;
    double value;
} fs_fault;

/* One kind of fault a model represents. */
typedef struct fs_fault_kind {
    const char *name;           /* snake_case, stable on the wire ("stuck_spool") */
    const char *const *targets; /* what it may hit ("swing", ...) */
    unsigned n_targets;
    double lo, hi; /* range of value; lo == hi: value unused (give lo) */
    const char *unit;
    const char *doc; /* one line for docs and the instructor page */
} fs_fault_kind;

typedef struct fs_model {
    const char *name; /* "forwarder", "shovel" */
    size_t params_size, state_size, command_size, obs_size;

    /* Fill params with the documented defaults. */
    void (*params_default)(void *params);
    /* Set one named parameter from a number or (for enumerations) a string;
     * exactly one of text / number is meaningful (text != NULL wins).
     * Returns 0, or -1 with a one-line reason in err. */
    int (*params_set)(void *params, const char *key, double number, const char *text, char *err,
                      size_t errlen);
    /* Validate ranges and precompute derived quantities. Returns 0 or -1. */
    int (*params_finalize)(void *params, char *err, size_t errlen);

    /* Initial state (at rest, equilibrium where the model has one). */
    void (*state_init)(const void *params, void *state);
    /* The command a new instance starts under: the hold of its initial
     * state (hold(params, state_init(params), NULL)), so a machine nobody
     * commands yet stays where it starts. */
    void (*command_neutral)(const void *params, void *command);
    /* The command that holds the machine still from where it is NOW, for
     * when its controller goes away or control changes hands. Computed from
     * the instance's own params, its current state and last_command (the
     * command in effect; NULL = none yet). Rules every model follows:
     *   - rate-like inputs (joystick axes, spools, drive speeds) are zero;
     *     position-like inputs (set-points) stay where the state has them;
     *     force-like inputs hold the load (gravity torques at the current
     *     pose) — the model says which in its own hold;
     *   - every event counter equals the one the state last acted on, so
     *     stepping under the hold never fires an event;
     *   - per-instance values carried by the command (e.g. a load mass that
     *     started as a parameter override) keep their current value.
     * Pure, like step(); any thread, as long as state is not being stepped
     * at the same time. */
    void (*hold)(const void *params, const void *state, const void *last_command, void *command);
    /* Advance one fixed step of dt seconds under command. */
    void (*step)(const void *params, void *state, const void *command, double dt);
    /* Fill the observation record from the state. */
    void (*observe)(const void *params, const void *state, void *obs);

    /* Optional (NULL: the machine shows no link frames). Fill out (room for
     * FS_MAX_LINK_FRAMES) with the link frames at the pose obs shows, parents
     * before children, by the model's own forward kinematics; returns how
     * many. Pure, like observe(); any thread. */
    unsigned (*link_frames)(const void *params, const void *obs, fs_link_frame *out);

    const fs_field *command_fields;
    unsigned n_command_fields;
    const fs_field *obs_fields;
    unsigned n_obs_fields;

    /* Faults (optional; NULL / 0: the model has none). The fault state is
     * part of the model state (so a reset, which returns to the initial
     * state, clears every fault, and a recording's state hash covers it).
     * fault() injects or clears one fault that fs_fault_check accepted;
     * pure like step(), on the thread that steps the state. */
    const fs_fault_kind *fault_kinds;
    unsigned n_fault_kinds;
    void (*fault)(const void *params, void *state, const fs_fault *f);
} fs_model;

/* Whether f names a fault of m with a value in range: 0, or -1 with a
 * one-line reason in why. Pure. */
static inline int fs_fault_check(const fs_model *m, const fs_fault *f, const char **why)
{
    if (!m->fault || f->kind >= m->n_fault_kinds)
        return *why = "no such fault for this machine", -1;
    const fs_fault_kind *k = &m->fault_kinds[f->kind];
    if (f->target >= k->n_targets)
        return *why = "no such target for this fault", -1;
    if (!f->clear && !(f->value >= k->lo && f->value <= k->hi))
        return *why = "fault value out of range", -1;
    return 0;
}

/* The index of the fault kind named `name` in m, or -1. */
static inline int fs_fault_kind_find(const fs_model *m, const char *name)
{
    for (unsigned i = 0; name && i < m->n_fault_kinds; i++) {
        const char *a = m->fault_kinds[i].name, *b = name;
        while (*a && *a == *b)
            a++, b++;
        if (*a == *b)
            return (int)i;
    }
    return -1;
}

#endif
