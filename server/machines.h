/* machines.h — the machines this fieldsimd was built with, and building a
 * parameter block for one from JSON overrides.
 *
 * Shared by main.c (instances in the config), the DDS request service and
 * anyone else that creates instances from a machine name. A machine whose
 * model library has not landed in the tree is simply absent (CMake defines
 * FS_HAVE_FORWARDER / FS_HAVE_SHOVEL when the model descriptor exists).
 *
 * Threading: pure functions over their arguments; any thread.
 */
#ifndef FS_MACHINES_H
#define FS_MACHINES_H

#include <stddef.h>
#include <jansson.h>

#include "model.h"

/* The model named `name` ("forwarder", "shovel"), or NULL. */
const fs_model *fs_machines_find(const char *name);

/* NULL-terminated list of the built-in models. */
extern const fs_model *const fs_machines[];

/* "forwarder, shovel" — for error messages. */
const char *fs_machines_names(void);

/* Allocate params for model: defaults, then each member of overrides (a JSON
 * object of number / string / boolean values; NULL = none) through
 * params_set, then params_finalize. Returns the malloc'ed block (free() it),
 * or NULL with a one-line reason naming the offending key in err. */
void *fs_machines_params(const fs_model *model, const json_t *overrides, char *err, size_t errlen);

/* Same from JSON text ("" or NULL = no overrides). */
void *fs_machines_params_text(const fs_model *model, const char *overrides_json, char *err,
                              size_t errlen);

#endif
