/* gw_fields.h — commands and observations to and from JSON, generically
 * through a model's field tables (model.h), so a new field in a machine needs
 * no gateway code. Pure functions; any thread. */
#ifndef FS_GW_FIELDS_H
#define FS_GW_FIELDS_H

#include <stdint.h>
#include <jansson.h>

#include "model.h"
#include "gw_error.h"

#define GW_MAX_FIELDS 256

/* A set of fields of one table, by index. */
typedef struct gw_mask {
    uint64_t bits[GW_MAX_FIELDS / 64];
} gw_mask;

static inline int gw_mask_has(const gw_mask *m, unsigned i)
{
    return (int)((m->bits[i / 64] >> (i % 64)) & 1u);
}
static inline int gw_mask_equal(const gw_mask *a, const gw_mask *b)
{
    for (unsigned i = 0; i < GW_MAX_FIELDS / 64; i++)
        if (a->bits[i] != b->bits[i])
            return 0;
    return 1;
}

/* The index of a field by name, or -1. */
int gw_field_find(const fs_field *fields, unsigned n, const char *name);

/* names: NULL (every field) or a JSON array of field names. Fills mask.
 * Returns 0, or -1 (bad_request / bad_field) with err. */
int gw_mask_select(const fs_field *fields, unsigned n, const json_t *names, gw_mask *mask,
                   gw_error *err);

/* {"name": number | [numbers], ...} for the fields in mask. NULL on OOM. */
json_t *gw_encode_fields(const fs_field *fields, unsigned n, const void *rec, const gw_mask *mask);

/* Apply a partial command: values ({"name": number | [numbers]}) set fields,
 * events (["name", ...], U32 counters) increment them by one. Either may be
 * NULL. All or nothing: on error cmd is untouched. Numbers must be finite;
 * U32 values integers in [0, 2^32). Returns 0 or -1 with err. */
int gw_decode_command(const fs_field *fields, unsigned n, size_t cmd_size, const json_t *values,
                      const json_t *events, void *cmd, gw_error *err);

/* The field table as JSON [{"name","type","count","unit","doc"}] (for the
 * "models" reply and the station's mapping). */
json_t *gw_describe_fields(const fs_field *fields, unsigned n);

#endif
