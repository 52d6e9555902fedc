/* json_util.h — small jansson helpers shared by the machine verbs of
 * fieldsim-model: strict reading of finite numbers and number arrays, file
 * or stdin loading, and applying a {"name": value} object to any model's
 * parameter block through its set-by-name function.
 *
 * Errors come back as one line in err ("q[2] is not a number"), never printed
 * here. Ownership: fs_json_load returns a new reference the caller decrefs.
 */
#ifndef FS_JSON_UTIL_H
#define FS_JSON_UTIL_H

#include <jansson.h>

#include "catalog.h"
#include <stddef.h>

/* One finite number (integer, real or boolean as 0/1). Returns 0 or -1. */
int fs_json_number(const json_t *v, const char *what, double *out, char *err, size_t errlen);

/* An array of exactly n finite numbers. Returns 0 or -1. */
int fs_json_numbers(const json_t *v, const char *what, int n, double *out, char *err,
                    size_t errlen);

/* Optional member: absent leaves *out untouched and returns 0. */
int fs_json_opt_number(const json_t *obj, const char *key, double *out, char *err, size_t errlen);

/* Parse a file ("-" = stdin) holding one JSON value. NULL with a reason. */
json_t *fs_json_load(const char *path, char *err, size_t errlen);

/* The signature of fs_model.params_set (model.h). A --params file or a
 * scenario's "params" object goes through the catalog's override rules
 * (catalog.h, fs_catalog_apply), like every other set of overrides. */
typedef fs_params_set_fn fs_json_param_set;

/* "key=value" from the command line: value parsed as a finite number when it
 * is one, else passed as text. Returns 0 or -1. */
int fs_json_apply_assignment(const char *assignment, fs_json_param_set set, void *params, char *err,
                             size_t errlen);

#endif
