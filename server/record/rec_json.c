/* rec_json.c — JSON Schemas and records from field tables (rec_json.h).
 * Hand-written emitters rather than jansson trees: this runs for every
 * recorded state on the recorder's thread, and building a tree per record
 * costs several times the text. Schemas (once per channel) use jansson. */
#include "rec_json.h"
#include "fmt_double.h"

#include <jansson.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

static void sep(fs_buf *b, int *first)
{
    if (!*first)
        fs_buf_u8(b, ',');
    *first = 0;
}

static void put_key(fs_buf *b, const char *key, int *first)
{
    sep(b, first);
    fs_buf_u8(b, '"');
    fs_buf_put(b, key, strlen(key));
    fs_buf_put(b, "\":", 2);
}

static void put_double(fs_buf *b, double v)
{
    if (!isfinite(v)) {
        fs_buf_put(b, "null", 4);
        return;
    }
    char t[FS_FMT_DOUBLE_MAX];
    int n = fs_fmt_double(v, t);
    fs_buf_put(b, t, (size_t)n);
}

void fs_rec_put_num(fs_buf *b, const char *key, double v, int *first)
{
    put_key(b, key, first);
    put_double(b, v);
}

void fs_rec_put_u64(fs_buf *b, const char *key, uint64_t v, int *first)
{
    put_key(b, key, first);
    char t[24];
    int n = fs_fmt_u64(v, t);
    fs_buf_put(b, t, (size_t)n);
}

void fs_rec_put_id(fs_buf *b, const char *key, uint64_t v, int *first)
{
    char t[24];
    snprintf(t, sizeof t, "%llu", (unsigned long long)v);
    fs_rec_put_str(b, key, t, first);
}

void fs_rec_put_str(fs_buf *b, const char *key, const char *text, int *first)
{
    put_key(b, key, first);
    fs_buf_u8(b, '"');
    for (const unsigned char *p = (const unsigned char *)text; *p; p++) {
        if (*p == '"' || *p == '\\') {
            fs_buf_u8(b, '\\');
            fs_buf_u8(b, *p);
        } else if (*p < 0x20) {
            char t[8];
            snprintf(t, sizeof t, "\\u%04x", *p);
            fs_buf_put(b, t, 6);
        } else {
            fs_buf_u8(b, *p);
        }
    }
    fs_buf_u8(b, '"');
}

void fs_rec_put_fields(fs_buf *b, const fs_field *fields, unsigned n, const void *base, int *first)
{
    const unsigned char *p = base;
    for (unsigned i = 0; i < n; i++) {
        const fs_field *f = &fields[i];
        put_key(b, f->name, first);
        if (f->count > 1)
            fs_buf_u8(b, '[');
        for (unsigned k = 0; k < f->count; k++) {
            if (k)
                fs_buf_u8(b, ',');
            if (f->type == FS_FIELD_F64) {
                double v;
                memcpy(&v, p + f->offset + k * sizeof v, sizeof v);
                put_double(b, v);
            } else {
                uint32_t v;
                memcpy(&v, p + f->offset + k * sizeof v, sizeof v);
                char t[24];
                int m = fs_fmt_u64(v, t);
                fs_buf_put(b, t, (size_t)m);
            }
        }
        if (f->count > 1)
            fs_buf_u8(b, ']');
    }
}

static const char B64[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

void fs_rec_put_b64(fs_buf *b, const char *key, const void *data, size_t len, int *first)
{
    put_key(b, key, first);
    fs_buf_u8(b, '"');
    const unsigned char *p = data;
    for (size_t i = 0; i < len; i += 3) {
        uint32_t v = (uint32_t)p[i] << 16;
        if (i + 1 < len)
            v |= (uint32_t)p[i + 1] << 8;
        if (i + 2 < len)
            v |= p[i + 2];
        char t[4] = {B64[(v >> 18) & 63], B64[(v >> 12) & 63],
                     i + 1 < len ? B64[(v >> 6) & 63] : '=', i + 2 < len ? B64[v & 63] : '='};
        fs_buf_put(b, t, 4);
    }
    fs_buf_u8(b, '"');
}

static int b64_value(char c)
{
    const char *q = c ? strchr(B64, c) : NULL;
    return q ? (int)(q - B64) : -1;
}

int fs_rec_b64_decode(const char *text, void *out, size_t len)
{
    size_t tl = strlen(text);
    if (tl != (len + 2) / 3 * 4)
        return -1;
    unsigned char *o = out;
    size_t w = 0;
    for (size_t i = 0; i < tl; i += 4) {
        uint32_t v = 0;
        for (int k = 0; k < 4; k++) {
            char c = text[i + (size_t)k];
            int d = c == '=' ? 0 : b64_value(c);
            if (d < 0)
                return -1;
            v = v << 6 | (uint32_t)d;
        }
        for (int k = 0; k < 3 && w < len; k++)
            o[w++] = (unsigned char)(v >> (16 - 8 * k));
    }
    return w == len ? 0 : -1;
}

uint64_t fs_rec_hash(const void *data, size_t len)
{
    const unsigned char *p = data;
    uint64_t h = 1469598103934665603ull;
    for (size_t i = 0; i < len; i++) {
        h ^= p[i];
        h *= 1099511628211ull;
    }
    return h;
}

char *fs_rec_schema(const char *title, const char *description, const fs_field *fields,
                    unsigned n_fields, const char *const *int_props, const char *const *str_props,
                    int all_required)
{
    json_t *props = json_object();
    for (const char *const *k = int_props; k && *k; k++)
        json_object_set_new(props, *k, json_pack("{s:s}", "type", "integer"));
    for (const char *const *k = str_props; k && *k; k++)
        json_object_set_new(props, *k, json_pack("{s:s}", "type", "string"));
    for (unsigned i = 0; i < n_fields; i++) {
        const fs_field *f = &fields[i];
        char desc[512];
        snprintf(desc, sizeof desc, "%s%s%s%s", f->doc ? f->doc : "",
                 f->unit && f->unit[0] ? " [" : "", f->unit && f->unit[0] ? f->unit : "",
                 f->unit && f->unit[0] ? "]" : "");
        /* A non-finite double is written as null, so numbers admit null. */
        json_t *scalar = f->type == FS_FIELD_F64 ? json_pack("{s:[s,s]}", "type", "number", "null")
                                                 : json_pack("{s:s}", "type", "integer");
        json_t *p;
        if (f->count > 1) {
            p = json_pack("{s:s,s:o,s:i,s:i}", "type", "array", "items", scalar, "minItems",
                          (int)f->count, "maxItems", (int)f->count);
        } else {
            p = scalar;
        }
        json_object_set_new(p, "description", json_string(desc));
        json_object_set_new(props, f->name, p);
    }
    json_t *root =
        json_pack("{s:s,s:s,s:O}", "title", title, "type", "object", "properties", props);
    if (root && description)
        json_object_set_new(root, "description", json_string(description));
    if (root && all_required) {
        json_t *req = json_array();
        const char *key;
        json_t *value;
        json_object_foreach(props, key, value)
        {
            json_array_append_new(req, json_string(key));
        }
        json_object_set_new(root, "required", req);
    }
    char *text = root ? json_dumps(root, JSON_COMPACT | JSON_PRESERVE_ORDER) : NULL;
    json_decref(root);
    json_decref(props);
    return text;
}
