/* sim_util.c — JSON → command, observation → CSV, via the field tables. */
#include "sim_util.h"

#include <math.h>
#include <stdint.h>
#include <string.h>

#include "json_util.h"

static const fs_field *find(const fs_field *t, unsigned n, const char *name)
{
    for (unsigned i = 0; i < n; i++)
        if (!strcmp(t[i].name, name))
            return &t[i];
    return NULL;
}

double fs_sim_field_value(const fs_field *fld, const void *base, unsigned i)
{
    const char *p = (const char *)base + fld->offset;
    if (fld->type == FS_FIELD_U32)
        return ((const uint32_t *)p)[i];
    return ((const double *)p)[i];
}

int fs_sim_command_from_json(const fs_model *model, void *command, const json_t *obj,
                             const char *const *ignore, char *err, size_t errlen)
{
    if (!json_is_object(obj)) {
        snprintf(err, errlen, "a command must be a JSON object");
        return -1;
    }
    const char *key;
    json_t *v;
    json_object_foreach((json_t *)obj, key, v)
    {
        int skip = 0;
        for (int k = 0; ignore && ignore[k]; k++)
            skip |= !strcmp(ignore[k], key);
        if (skip)
            continue;
        const fs_field *f = find(model->command_fields, model->n_command_fields, key);
        if (!f) {
            snprintf(err, errlen, "unknown %s command field \"%s\"", model->name, key);
            return -1;
        }
        double x[64];
        if (f->count > 64) {
            snprintf(err, errlen, "command field \"%s\" is too long", key);
            return -1;
        }
        int rc = f->count == 1 && !json_is_array(v)
                     ? fs_json_number(v, key, x, err, errlen)
                     : fs_json_numbers(v, key, (int)f->count, x, err, errlen);
        if (rc)
            return -1;
        char *base = (char *)command + f->offset;
        for (unsigned i = 0; i < f->count; i++) {
            if (f->type == FS_FIELD_U32) {
                if (x[i] < 0 || x[i] > 4294967295.0 || x[i] != floor(x[i])) {
                    snprintf(err, errlen, "command field \"%s\" needs whole numbers >= 0", key);
                    return -1;
                }
                ((uint32_t *)base)[i] = (uint32_t)x[i];
            } else {
                ((double *)base)[i] = x[i];
            }
        }
    }
    return 0;
}

int fs_sim_select_fields(const fs_model *model, const char *list, unsigned char *mask, char *err,
                         size_t errlen)
{
    unsigned n = model->n_obs_fields;
    memset(mask, list && *list ? 0 : 1, n);
    if (!list || !*list)
        return 0;
    const char *s = list;
    while (*s) {
        size_t len = strcspn(s, ",");
        int found = 0;
        for (unsigned i = 0; i < n; i++)
            if (strlen(model->obs_fields[i].name) == len &&
                !strncmp(model->obs_fields[i].name, s, len))
                mask[i] = 1, found = 1;
        if (!found) {
            snprintf(err, errlen, "unknown %s observation field \"%.*s\"", model->name, (int)len,
                     s);
            return -1;
        }
        s += len;
        if (*s == ',')
            s++;
    }
    return 0;
}

void fs_sim_csv_header(const fs_model *model, const unsigned char *mask, FILE *f)
{
    fputs("t", f);
    for (unsigned i = 0; i < model->n_obs_fields; i++) {
        const fs_field *fld = &model->obs_fields[i];
        if (!mask[i])
            continue;
        if (fld->count == 1)
            fprintf(f, ",%s", fld->name);
        else
            for (unsigned k = 0; k < fld->count; k++)
                fprintf(f, ",%s[%u]", fld->name, k);
    }
    fputc('\n', f);
}

void fs_sim_csv_row(const fs_model *model, const unsigned char *mask, double t, const void *obs,
                    FILE *f)
{
    fprintf(f, "%.6f", t);
    for (unsigned i = 0; i < model->n_obs_fields; i++) {
        const fs_field *fld = &model->obs_fields[i];
        if (!mask[i])
            continue;
        for (unsigned k = 0; k < fld->count; k++) {
            if (fld->type == FS_FIELD_U32)
                fprintf(f, ",%.0f", fs_sim_field_value(fld, obs, k));
            else
                fprintf(f, ",%.10g", fs_sim_field_value(fld, obs, k));
        }
    }
    fputc('\n', f);
}
