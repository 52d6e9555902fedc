/* sim_util.h — running any fs_model (model.h) offline: commands from JSON
 * through the model's command field table, observations to CSV through its
 * observation field table. Generic, so every machine's `simulate` uses it.
 *
 * CSV columns: "t", then one per observation value, named after the field
 * ("tip_speed") or, for a field of several values, "name[i]" ("q[2]").
 * Ownership: the caller owns every buffer. Threading: reentrant.
 */
#ifndef FS_SIM_UTIL_H
#define FS_SIM_UTIL_H

#include <jansson.h>
#include <stdio.h>

#include "model.h"

/* Apply a JSON object {"field": number | [numbers], ...} to a command struct
 * through model->command_fields; keys in `ignore` (NULL-terminated, may be
 * NULL) are skipped. Unknown fields, wrong lengths and non-finite numbers
 * are errors. Returns 0 or -1 with a one-line reason. */
int fs_sim_command_from_json(const fs_model *model, void *command, const json_t *obj,
                             const char *const *ignore, char *err, size_t errlen);

/* Select observation fields by a comma-separated list of names (NULL or ""
 * = all): sets mask[i] for field i. Returns 0 or -1 (unknown name). */
int fs_sim_select_fields(const fs_model *model, const char *list, unsigned char *mask, char *err,
                         size_t errlen);

void fs_sim_csv_header(const fs_model *model, const unsigned char *mask, FILE *f);
void fs_sim_csv_row(const fs_model *model, const unsigned char *mask, double t, const void *obs,
                    FILE *f);

/* Read one value of field fld from a struct (F64 or U32) as a double. */
double fs_sim_field_value(const fs_field *fld, const void *base, unsigned i);

#endif
