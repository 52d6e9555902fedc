/* catalog.h — the machines this build knows, and the one set of rules that
 * turns JSON parameter overrides into a machine's params.
 *
 * Every program that creates instances from a machine name uses this: the
 * fieldsimd config (instances), the DDS create request, the gateway's create
 * and list_models, the modeltool (fieldsim-model --params), fieldsim-joy and
 * the latency rig. The built-in machines are the forwarder and the shovel;
 * a test may add its own test machine with fs_catalog_add().
 *
 * Override rules (fs_catalog_apply), the same wherever overrides come from:
 *   - the overrides are one JSON object {"key": value, ...}; NULL = none;
 *   - a number must be finite; it goes to params_set(key, number);
 *   - a boolean is the number 1 or 0;
 *   - a string is an enumeration's name (params_set(key, text));
 *   - an array of numbers / booleans sets key[0], key[1], ... in order (its
 *     length is checked by the machine: key[i] past the end is refused);
 *   - anything else (null, an object, an array of anything else) is refused;
 *   - an unknown key, a value out of range or a wrong type is refused with
 *     the key's name in the message; nothing is applied past the first error.
 *
 * The hold command itself is each machine's hold() (model.h); the catalog
 * only lists the machines.
 *
 * Threading: fs_catalog_add() only before any thread uses the catalog
 * (program start, test set-up); everything else is read-only and may be
 * called from any thread. Ownership: models are static descriptors; params
 * blocks returned here are malloc'ed and the caller free()s them.
 */
#ifndef FS_CATALOG_H
#define FS_CATALOG_H

#include <stddef.h>
#include <jansson.h>

#include "model.h"

#define FS_CATALOG_MAX 16

/* The model named `name` ("forwarder", "shovel", or an added test machine),
 * or NULL. */
const fs_model *fs_catalog_find(const char *name);
/* The i-th machine (0 <= i < fs_catalog_count()), in listing order. */
unsigned fs_catalog_count(void);
const fs_model *fs_catalog_at(unsigned i);
/* "forwarder, shovel" — for error messages and --help. */
const char *fs_catalog_names(void);
/* Add a machine (tests: a small test machine). Same descriptor twice is a
 * no-op. Returns 0, or -1 when the catalog is full or the name is taken by
 * another descriptor. Not thread-safe: call before starting threads. */
int fs_catalog_add(const fs_model *model);

typedef int (*fs_params_set_fn)(void *params, const char *key, double number, const char *text,
                                char *err, size_t errlen);

/* Apply overrides to an existing params block through set (a model's
 * params_set) under the rules above. Returns 0, or -1 with a one-line reason
 * naming the key in err. */
int fs_catalog_apply(fs_params_set_fn set, void *params, const json_t *overrides, char *err,
                     size_t errlen);

/* Params for model: defaults, then the overrides (rules above), then
 * params_finalize. Returns a malloc'ed block of model->params_size bytes
 * (free() it), or NULL with a one-line reason in err. */
void *fs_catalog_params(const fs_model *model, const json_t *overrides, char *err, size_t errlen);
/* The same from JSON text ("" or NULL = no overrides; duplicate keys are
 * refused). */
void *fs_catalog_params_text(const fs_model *model, const char *overrides_json, char *err,
                             size_t errlen);

/* The command an instance of model created with these overrides (JSON
 * text, "" or NULL = none) starts under: model->command_neutral of its own
 * params, i.e. the hold of its initial state. For a remote client (DDS) that
 * knows an instance only by its directory entry, whose overrides it
 * carries; a local engine computes the hold from the live state instead
 * (fs_engine_hold_command). command: model->command_size bytes. Returns 0,
 * or -1 with the reason in err (the overrides no longer apply). */
int fs_catalog_start_command(const fs_model *model, const char *overrides_json, void *command,
                             char *err, size_t errlen);

#endif
