/* gw_proto.h — parsing and validating one client message of protocol
 * fieldsim.v1 (docs/protocol.md). Pure: no I/O, no global state; this is the
 * function the fuzzer drives (tests/gateway/fuzz_proto.c).
 *
 * Everything the dispatcher later reads has been type-checked here, so the
 * dispatcher never meets a wrong type. */
#ifndef FS_GW_PROTO_H
#define FS_GW_PROTO_H

#include <stddef.h>
#include <stdint.h>
#include <jansson.h>

#include "gw_error.h"
#include "gw_backend.h"
#include "engine.h"

#define GW_SUBPROTOCOL "fieldsim.v1"

typedef enum { GW_ROLE_NONE = 0, GW_ROLE_OBSERVER, GW_ROLE_OPERATOR, GW_ROLE_ADMIN } gw_role;
const char *gw_role_name(gw_role r);
/* "observer" / "operator" / "admin" -> role, else GW_ROLE_NONE. */
gw_role gw_role_parse(const char *s);

typedef enum {
    GW_OP_HELLO,
    GW_OP_PING,
    GW_OP_LIST_SERVERS,
    GW_OP_LIST_INSTANCES,
    GW_OP_LIST_MODELS,
    GW_OP_WATCH,
    GW_OP_CREATE,
    GW_OP_DESTROY,
    GW_OP_PAUSE,
    GW_OP_RESUME,
    GW_OP_STEP,
    GW_OP_RESET,
    GW_OP_SET_RATE,
    GW_OP_LOCK_STEP,
    GW_OP_TAKE_CONTROL,
    GW_OP_RELEASE_CONTROL,
    GW_OP_COMMAND,
    GW_OP_SUBSCRIBE,
    GW_OP_UNSUBSCRIBE,
    GW_OP_RECORD,
    GW_OP_REPLAY,
    GW_OP_REPLAY_SEEK,
    GW_OP_EXERCISE_START, /* gw_exercise.c */
    GW_OP_EXERCISE_STOP,
    GW_OP_EXERCISE_LIST,
    GW_OP_FAULT, /* gw_instructor.c */
    GW_OP_FREEZE,
    GW_OP_UNFREEZE,
    GW_OP_REPORT,
    GW_OP_COUNT
} gw_op;

/* The wire name of an op and the least role it needs (GW_ROLE_NONE for hello). */
const char *gw_op_name(gw_op op);
/* The op a wire name (or a deprecated spelling of it) names; GW_OP_COUNT if
 * none. */
gw_op gw_op_parse(const char *name);
gw_role gw_op_role(gw_op op);

typedef struct gw_request {
    json_t *root; /* owned; borrowed pointers below point into it */
    gw_op op;
    const json_t *id;         /* string or integer, echoed; NULL if absent */
    char instance[GW_ID_MAX]; /* as given, for replies; "" if the op takes none */
    gw_iid iid;               /* the same as a number, parsed here once; 0 = names none */

    const char *token, *session; /* hello (either may be NULL) */
    const char *model;           /* create */
    const json_t *params;        /* create: object or NULL */
    const json_t *options;       /* create: object or NULL (already checked) */
    gw_create_opts copts;        /* create: the options, typed */
    uint32_t n;                  /* step */
    double rtf;                  /* set_rtf: real-time factor (0 = as fast as possible) */
    double rate_hz;              /* subscribe: Hz (0 = every publication) */
    int on;                      /* watch, lockstep */
    double timeout;              /* lockstep: s, 0 = keep */
    int force;                   /* take_control */
    uint64_t seq;                /* command */
    const json_t *fields;        /* command: object; subscribe: array; or NULL */
    const json_t *events;        /* command: array or NULL */
    double t;                    /* ping: echoed client time, or 0 */
    const char *action;          /* record: "start" or "stop" */
    const char *name;            /* record: file name in the recording directory, or NULL */
    double state_hz;             /* record: state sample rate, -1 = the server's */
    uint32_t source;             /* replay: instance id in the file, 0 = the first */
    uint64_t step;               /* replay_seek: recorded step */
    const char *station;         /* hello, exercise_start: a station name (checked), or NULL */
    const json_t *exercise;      /* exercise_start: a name (string) or the exercise (object) */
    const char *fault, *target;  /* fault: the fault's and its target's names */
    double value;                /* fault: its size (the fault's unit) */
} gw_request;

/* Parse len bytes of text (need not be NUL-terminated). Returns 0 with req
 * filled, or -1 with err; in both cases req->id is set when the message had a
 * usable id, and gw_request_free() must be called. */
int gw_request_parse(const char *text, size_t len, gw_request *req, gw_error *err);

/* A create's "options" object (NULL = none; keys and types already checked
 * by gw_request_parse) -> engine options over the defaults, checked by the
 * rule every path shares (fs_instance_options_check). Returns 0, or -1 with
 * a bad_request error. Pure. */
int gw_create_options(const json_t *options, fs_instance_options *out, gw_error *err);
void gw_request_free(gw_request *req);

#endif
