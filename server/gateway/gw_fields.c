/* gw_fields.c — generic field-table (de)serialization. */
#include "gw_fields.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

int gw_field_find(const fs_field *fields, unsigned n, const char *name)
{
    for (unsigned i = 0; i < n; i++)
        if (strcmp(fields[i].name, name) == 0)
            return (int)i;
    return -1;
}

int gw_mask_select(const fs_field *fields, unsigned n, const json_t *names, gw_mask *mask,
                   gw_error *err)
{
    memset(mask, 0, sizeof *mask);
    if (n > GW_MAX_FIELDS)
        return gw_fail(err, GW_E_INTERNAL, "model has more than %d fields", GW_MAX_FIELDS);
    if (!names) {
        for (unsigned i = 0; i < n; i++)
            mask->bits[i / 64] |= 1ull << (i % 64);
        return 0;
    }
    if (!json_is_array(names))
        return gw_fail(err, GW_E_BAD_REQUEST, "\"fields\" must be an array of field names");
    size_t k;
    json_t *v;
    json_array_foreach(names, k, v)
    {
        if (!json_is_string(v))
            return gw_fail(err, GW_E_BAD_REQUEST, "\"fields\"[%zu] is not a string", k);
        int i = gw_field_find(fields, n, json_string_value(v));
        if (i < 0)
            return gw_fail(err, GW_E_BAD_FIELD, "no state field \"%.60s\"", json_string_value(v));
        mask->bits[i / 64] |= 1ull << (i % 64);
    }
    return 0;
}

static json_t *encode_value(const fs_field *f, const unsigned char *base, unsigned j)
{
    if (f->type == FS_FIELD_F64) {
        double d;
        memcpy(&d, base + f->offset + j * sizeof(double), sizeof d);
        /* JSON has no NaN/Inf: send null so a diverged model stays visible. */
        return isfinite(d) ? json_real(d) : json_null();
    }
    uint32_t u;
    memcpy(&u, base + f->offset + j * sizeof(uint32_t), sizeof u);
    return json_integer((json_int_t)u);
}

json_t *gw_encode_fields(const fs_field *fields, unsigned n, const void *rec, const gw_mask *mask)
{
    const unsigned char *base = rec;
    json_t *o = json_object();
    if (!o)
        return NULL;
    for (unsigned i = 0; i < n && i < GW_MAX_FIELDS; i++) {
        if (!gw_mask_has(mask, i))
            continue;
        const fs_field *f = &fields[i];
        json_t *v;
        if (f->count == 1) {
            v = encode_value(f, base, 0);
        } else {
            v = json_array();
            for (unsigned j = 0; v && j < f->count; j++)
                json_array_append_new(v, encode_value(f, base, j));
        }
        if (!v || json_object_set_new(o, f->name, v) != 0) {
            json_decref(o);
            return NULL;
        }
    }
    return o;
}

static int decode_one(const fs_field *f, const json_t *v, unsigned char *base, unsigned j,
                      gw_error *err)
{
    if (!json_is_number(v))
        return gw_fail(err, GW_E_BAD_REQUEST, "field \"%s\" needs numbers", f->name);
    double d = json_number_value(v);
    if (!isfinite(d))
        return gw_fail(err, GW_E_BAD_REQUEST, "field \"%s\" is not finite", f->name);
    if (f->type == FS_FIELD_F64) {
        memcpy(base + f->offset + j * sizeof(double), &d, sizeof d);
        return 0;
    }
    if (d < 0 || d > 4294967295.0 || d != floor(d))
        return gw_fail(err, GW_E_BAD_REQUEST, "field \"%s\" needs an integer in [0, 2^32)",
                       f->name);
    uint32_t u = (uint32_t)d;
    memcpy(base + f->offset + j * sizeof(uint32_t), &u, sizeof u);
    return 0;
}

static int fits(const fs_field *f, size_t cmd_size)
{
    size_t elem = f->type == FS_FIELD_F64 ? sizeof(double) : sizeof(uint32_t);
    return f->offset + (size_t)f->count * elem <= cmd_size;
}

int gw_decode_command(const fs_field *fields, unsigned n, size_t cmd_size, const json_t *values,
                      const json_t *events, void *cmd, gw_error *err)
{
    if (values && !json_is_object(values))
        return gw_fail(err, GW_E_BAD_REQUEST, "\"fields\" must be an object");
    if (events && !json_is_array(events))
        return gw_fail(err, GW_E_BAD_REQUEST, "\"events\" must be an array of field names");
    /* Work on a copy so a bad field anywhere leaves the command untouched. */
    unsigned char *tmp = malloc(cmd_size ? cmd_size : 1);
    if (!tmp)
        return gw_fail(err, GW_E_INTERNAL, "out of memory");
    memcpy(tmp, cmd, cmd_size);
    int rc = 0;
    const char *key;
    json_t *v;
    if (values) {
        json_object_foreach((json_t *)values, key, v)
        {
            int i = gw_field_find(fields, n, key);
            if (i < 0) {
                rc = gw_fail(err, GW_E_BAD_FIELD, "no command field \"%.60s\"", key);
                break;
            }
            const fs_field *f = &fields[i];
            if (!fits(f, cmd_size)) {
                rc = gw_fail(err, GW_E_INTERNAL, "field table of \"%s\" is inconsistent", key);
                break;
            }
            if (json_is_array(v)) {
                if (json_array_size(v) != f->count) {
                    rc = gw_fail(err, GW_E_BAD_REQUEST, "field \"%s\" needs %u values", key,
                                 f->count);
                    break;
                }
                for (unsigned j = 0; rc == 0 && j < f->count; j++)
                    rc = decode_one(f, json_array_get(v, j), tmp, j, err);
            } else if (f->count == 1) {
                rc = decode_one(f, v, tmp, 0, err);
            } else {
                rc = gw_fail(err, GW_E_BAD_REQUEST, "field \"%s\" needs an array of %u", key,
                             f->count);
            }
            if (rc)
                break;
        }
    }
    size_t k;
    if (rc == 0 && events) {
        json_array_foreach(events, k, v)
        {
            int i = json_is_string(v) ? gw_field_find(fields, n, json_string_value(v)) : -1;
            if (i < 0 || fields[i].type != FS_FIELD_U32 || !fits(&fields[i], cmd_size)) {
                rc = gw_fail(err, GW_E_BAD_FIELD, "events[%zu] is not an event counter", k);
                break;
            }
            uint32_t u;
            memcpy(&u, tmp + fields[i].offset, sizeof u);
            u++;
            memcpy(tmp + fields[i].offset, &u, sizeof u);
        }
    }
    if (rc == 0)
        memcpy(cmd, tmp, cmd_size);
    free(tmp);
    return rc;
}

json_t *gw_describe_fields(const fs_field *fields, unsigned n)
{
    json_t *a = json_array();
    for (unsigned i = 0; a && i < n; i++) {
        const fs_field *f = &fields[i];
        json_array_append_new(a, json_pack("{s:s, s:s, s:i, s:s, s:s}", "name", f->name, "type",
                                           f->type == FS_FIELD_F64 ? "f64" : "u32", "count",
                                           (int)f->count, "unit", f->unit ? f->unit : "", "doc",
                                           f->doc ? f->doc : ""));
    }
    return a;
}
