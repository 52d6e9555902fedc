/* rec_json.h — the JSON side of a recording: JSON Schemas generated from a
 * model's field tables (so Foxglove can plot every field by name, with its
 * unit and doc line as the description), compact JSON text for a record
 * through the same tables, base64 for raw blocks, and the state hash.
 *
 * Numbers are written with 17 significant digits, which read back to the
 * same double bit for bit; non-finite values are written as null (JSON has
 * no NaN). Threading: pure functions; any thread.
 */
#ifndef FS_REC_JSON_H
#define FS_REC_JSON_H

#include <stddef.h>
#include <stdint.h>

#include "mcap_buf.h"
#include "model.h"

/* A JSON Schema object for a record of `fields`, preceded by the integer
 * properties named in `int_props` (NULL-terminated; e.g. "step") and the
 * string properties in `str_props`; with all_required every property is
 * listed as required. Returns malloc'ed text, or NULL. */
char *fs_rec_schema(const char *title, const char *description, const fs_field *fields,
                    unsigned n_fields, const char *const *int_props, const char *const *str_props,
                    int all_required);

/* Append `"name":value` pairs of every field of the record at `base`
 * (each preceded by a comma unless *first). */
void fs_rec_put_fields(fs_buf *b, const fs_field *fields, unsigned n, const void *base, int *first);
/* Append `"key":<double>` / `"key":<integer>` / `"key":"<text>"` (text is
 * escaped). */
void fs_rec_put_num(fs_buf *b, const char *key, double v, int *first);
void fs_rec_put_u64(fs_buf *b, const char *key, uint64_t v, int *first);
/* A 64-bit identifier (a client id) as a decimal string: ids use all 64
 * bits, which neither jansson (signed 64-bit integers) nor JavaScript readers
 * (53-bit doubles) hold as JSON numbers. */
void fs_rec_put_id(fs_buf *b, const char *key, uint64_t v, int *first);
void fs_rec_put_str(fs_buf *b, const char *key, const char *text, int *first);
/* `"key":"<base64 of len bytes>"`. */
void fs_rec_put_b64(fs_buf *b, const char *key, const void *data, size_t len, int *first);

/* Decode base64 into out (exactly `len` bytes expected). 0 or -1. */
int fs_rec_b64_decode(const char *text, void *out, size_t len);

/* FNV-1a 64 of a block (the state hash a replay compares). */
uint64_t fs_rec_hash(const void *data, size_t len);

#endif
