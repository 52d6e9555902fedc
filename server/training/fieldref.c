/* fieldref.c — field references by name (fieldref.h). */
#include "fieldref.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const fs_field *find_field(const fs_field *table, unsigned n, const char *name, size_t len)
{
    for (unsigned i = 0; i < n; i++)
        if (strlen(table[i].name) == len && !strncmp(table[i].name, name, len))
            return &table[i];
    return NULL;
}

int fs_fieldref_parse(const fs_model *model, const char *text, fs_fieldref *ref, char *err,
                      size_t errlen)
{
    memset(ref, 0, sizeof *ref);
    ref->index = -1;
    const char *name = text;
    if (!strncmp(name, "cmd.", 4)) {
        ref->command = 1;
        name += 4;
    }
    const char *bracket = strchr(name, '[');
    size_t len = bracket ? (size_t)(bracket - name) : strlen(name);
    if (len == 0) {
        snprintf(err, errlen, "field \"%s\": no name", text);
        return -1;
    }
    const fs_field *table = ref->command ? model->command_fields : model->obs_fields;
    unsigned n = ref->command ? model->n_command_fields : model->n_obs_fields;
    ref->field = find_field(table, n, name, len);
    if (!ref->field) {
        snprintf(err, errlen, "field \"%s\": %s has no %s field \"%.*s\"", text, model->name,
                 ref->command ? "command" : "observation", (int)len, name);
        return -1;
    }
    if (bracket) {
        char *end;
        long i = strtol(bracket + 1, &end, 10);
        if (end == bracket + 1 || strcmp(end, "]") != 0 || i < 0) {
            snprintf(err, errlen, "field \"%s\": malformed index (want name[i])", text);
            return -1;
        }
        if (i >= (long)ref->field->count) {
            snprintf(err, errlen, "field \"%s\": index %ld past the end (%u values)", text, i,
                     ref->field->count);
            return -1;
        }
        ref->index = (int)i;
    }
    return 0;
}

unsigned fs_fieldref_count(const fs_fieldref *ref)
{
    return ref->index >= 0 ? 1u : ref->field->count;
}

double fs_fieldref_value(const fs_fieldref *ref, const void *obs, const void *cmd, unsigned i)
{
    const unsigned char *base = ref->command ? cmd : obs;
    unsigned k = ref->index >= 0 ? (unsigned)ref->index : i;
    if (ref->field->type == FS_FIELD_U32) {
        uint32_t u;
        memcpy(&u, base + ref->field->offset + k * sizeof u, sizeof u);
        return (double)u;
    }
    double d;
    memcpy(&d, base + ref->field->offset + k * sizeof d, sizeof d);
    return d;
}

double fs_fieldref_norm(const fs_fieldref *ref, const void *obs, const void *cmd)
{
    unsigned n = fs_fieldref_count(ref);
    if (n == 1)
        return fabs(fs_fieldref_value(ref, obs, cmd, 0));
    double s = 0;
    for (unsigned i = 0; i < n; i++) {
        double v = fs_fieldref_value(ref, obs, cmd, i);
        s += v * v;
    }
    return sqrt(s);
}
