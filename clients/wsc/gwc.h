/* gwc.h — a client of the fieldsim.v1 WebSocket protocol (docs/protocol.md)
 * over wsc.h: hello, request/reply correlated by id, and the asynchronous
 * messages (state, event, directory) handed to a callback.
 *
 * Ownership: fs_gwc_call returns the reply object, owned by the caller
 * (json_decref). Messages passed to the callback are borrowed for the call.
 * Requests passed in are stolen (the function decrefs them).
 * Threading: one thread per fs_gwc. Times in seconds.
 */
#ifndef FS_GWC_H
#define FS_GWC_H

#include <stddef.h>
#include <stdint.h>
#include <jansson.h>

#include "wsc.h"

typedef struct fs_gwc fs_gwc;

/* Every message that is not the reply awaited by fs_gwc_call: type "state",
 * "event", "directory", and replies/errors nobody waits for. */
typedef void (*fs_gwc_msg_cb)(void *user, const json_t *msg);

/* Connect, say hello with token (NULL ok) and optionally a session id to
 * resume (NULL = new session). NULL with a reason in err. */
fs_gwc *fs_gwc_open(const char *host, int port, const char *token, const char *session,
                    double timeout_s, char *err, size_t errlen);
void fs_gwc_close(fs_gwc *g);
/* Drop the socket without a close frame (a vanished client). */
void fs_gwc_abort(fs_gwc *g);

void fs_gwc_on_message(fs_gwc *g, fs_gwc_msg_cb cb, void *user);

/* The session id and role the hello reply gave. */
const char *fs_gwc_session(const fs_gwc *g);
const char *fs_gwc_role(const fs_gwc *g);

/* Send req with a fresh "id" and wait for its reply (returned) or error
 * (NULL; err gets "code: message"; a closed connection also gives NULL).
 * Other messages arriving meanwhile go to the callback. */
json_t *fs_gwc_call(fs_gwc *g, json_t *req, double timeout_s, char *err, size_t errlen);

/* Send without waiting (commands). 0 or -1. */
int fs_gwc_send(fs_gwc *g, json_t *msg);

/* Read and dispatch messages for up to timeout_s (returns after the first
 * batch that arrives). Returns the number dispatched, or -1 when closed. */
int fs_gwc_poll(fs_gwc *g, double timeout_s);

/* The underlying connection (fd for poll(), raw sends for fault injection). */
fs_wsc *fs_gwc_ws(fs_gwc *g);

/* Convenience wrappers over fs_gwc_call. 0, or -1 with err. */
int fs_gwc_create(fs_gwc *g, const char *model, const char *params_json, const char *options_json,
                  char *instance, size_t cap, double timeout_s, char *err, size_t errlen);
int fs_gwc_simple(fs_gwc *g, const char *op, const char *instance, double timeout_s, char *err,
                  size_t errlen);
int fs_gwc_subscribe(fs_gwc *g, const char *instance, double rate_hz, const char *fields_json,
                     double timeout_s, char *err, size_t errlen);

/* One field of a machine's command or state, as the server announces it in
 * list_models (the model's field table: docs/protocol.md). */
#define FS_GWC_MAX_FIELDS 96
typedef struct fs_gwc_field {
    char name[48];
    int is_u32; /* "u32" (else "f64") */
    unsigned count;
} fs_gwc_field;

/* What the server says machine `model` carries. Clients learn the fields
 * here rather than from the model library, so they need none of the physics
 * and follow the server's version of each machine. */
typedef struct fs_gwc_model {
    fs_gwc_field command[FS_GWC_MAX_FIELDS], state[FS_GWC_MAX_FIELDS];
    unsigned n_command, n_state;
} fs_gwc_model;

/* list_models, then the entry named `model`. 0, or -1 with err (unknown
 * machine, malformed entry, more than FS_GWC_MAX_FIELDS fields). */
int fs_gwc_model_fields(fs_gwc *g, const char *model, fs_gwc_model *out, double timeout_s,
                        char *err, size_t errlen);
/* The field of the table named `name`, or NULL. */
const fs_gwc_field *fs_gwc_find_field(const fs_gwc_field *tab, unsigned n, const char *name);

#endif
