/* wire.c — pairing model field tables with IDL member tables (wire.h). */
#include "wire.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

const fs_wire_types *fs_wire_find(const char *machine)
{
    for (int i = 0; i < FS_WIRE_N_MACHINES; i++)
        if (machine && strcmp(fs_wire_machines[i].machine, machine) == 0)
            return &fs_wire_machines[i];
    return NULL;
}

static size_t field_bytes(const fs_field *f)
{
    return f->count * (f->type == FS_FIELD_F64 ? sizeof(double) : sizeof(uint32_t));
}

static const fs_field *find_field(const fs_field *tab, unsigned n, const char *name)
{
    for (unsigned i = 0; i < n; i++)
        if (strcmp(tab[i].name, name) == 0)
            return &tab[i];
    return NULL;
}

/* Append one line to err without overflowing it. */
static void note(char *err, size_t errlen, int *count, const char *fmt, const char *a,
                 const char *b)
{
    (*count)++;
    size_t used = strlen(err);
    if (*count > 4 || used + 2 >= errlen)
        return;
    snprintf(err + used, errlen - used, "%s", used ? "; " : "");
    used = strlen(err);
    snprintf(err + used, errlen - used, fmt, a, b);
}

static unsigned pair_tables(const fs_field *model, unsigned n_model, const fs_field *wire,
                            unsigned n_wire, fs_wire_pair *out, const char *what, char *err,
                            size_t errlen, int *bad)
{
    unsigned n = 0;
    for (unsigned i = 0; i < n_model; i++) {
        const fs_field *w = find_field(wire, n_wire, model[i].name);
        if (!w) {
            note(err, errlen, bad, "%s field \"%s\" has no IDL member", what, model[i].name);
            continue;
        }
        if (w->count != model[i].count || w->type != model[i].type) {
            note(err, errlen, bad, "%s field \"%s\" differs in count or type from the IDL", what,
                 model[i].name);
            continue;
        }
        if (n < FS_WIRE_MAX_FIELDS)
            out[n++] =
                (fs_wire_pair){model[i].offset, w->offset, field_bytes(w), w->type == FS_FIELD_F64};
    }
    for (unsigned i = 0; i < n_wire; i++)
        if (!find_field(model, n_model, wire[i].name))
            note(err, errlen, bad, "%s IDL member \"%s\" is not in the model's table", what,
                 wire[i].name);
    return n;
}

int fs_wire_map_build(fs_wire_map *m, const fs_model *model, const fs_wire_types *types, char *err,
                      size_t errlen)
{
    int bad = 0;
    memset(m, 0, sizeof *m);
    if (errlen)
        err[0] = '\0';
    m->model = model;
    m->types = types;
    m->n_obs = pair_tables(model->obs_fields, model->n_obs_fields, types->state_fields,
                           types->n_state_fields, m->obs, "observation", err, errlen, &bad);
    m->n_cmd = pair_tables(model->command_fields, model->n_command_fields, types->command_fields,
                           types->n_command_fields, m->cmd, "command", err, errlen, &bad);
    return bad;
}

void fs_wire_obs_to_state(const fs_wire_map *m, const void *obs, void *state_sample)
{
    for (unsigned i = 0; i < m->n_obs; i++)
        memcpy((char *)state_sample + m->obs[i].wire_off, (const char *)obs + m->obs[i].model_off,
               m->obs[i].bytes);
}

void fs_wire_state_to_obs(const fs_wire_map *m, const void *state_sample, void *obs)
{
    for (unsigned i = 0; i < m->n_obs; i++)
        memcpy((char *)obs + m->obs[i].model_off, (const char *)state_sample + m->obs[i].wire_off,
               m->obs[i].bytes);
}

void fs_wire_command_from_wire(const fs_wire_map *m, const void *command_sample, void *cmd)
{
    for (unsigned i = 0; i < m->n_cmd; i++) {
        const fs_wire_pair *p = &m->cmd[i];
        const char *src = (const char *)command_sample + p->wire_off;
        char *dst = (char *)cmd + p->model_off;
        if (!p->is_f64) {
            memcpy(dst, src, p->bytes);
            continue;
        }
        for (size_t j = 0; j < p->bytes / sizeof(double); j++) {
            double v;
            memcpy(&v, src + j * sizeof v, sizeof v);
            if (isfinite(v))
                memcpy(dst + j * sizeof v, &v, sizeof v);
        }
    }
}

void fs_wire_command_to_wire(const fs_wire_map *m, const void *cmd, void *command_sample)
{
    for (unsigned i = 0; i < m->n_cmd; i++)
        memcpy((char *)command_sample + m->cmd[i].wire_off, (const char *)cmd + m->cmd[i].model_off,
               m->cmd[i].bytes);
}

/* Reply.start_command: the model's command fields in table order, each value
 * as a double. */
int fs_wire_command_flatten(const fs_model *model, const void *cmd, double *out, unsigned cap)
{
    unsigned n = 0;
    for (unsigned i = 0; i < model->n_command_fields; i++) {
        const fs_field *f = &model->command_fields[i];
        const char *at = (const char *)cmd + f->offset;
        for (unsigned k = 0; k < f->count; k++, n++) {
            if (n >= cap)
                return -1;
            if (f->type == FS_FIELD_F64) {
                double v;
                memcpy(&v, at + k * sizeof v, sizeof v);
                out[n] = v;
            } else {
                uint32_t v;
                memcpy(&v, at + k * sizeof v, sizeof v);
                out[n] = (double)v;
            }
        }
    }
    return (int)n;
}

int fs_wire_command_unflatten(const fs_model *model, const double *v, unsigned n, void *cmd)
{
    unsigned want = 0;
    for (unsigned i = 0; i < model->n_command_fields; i++) {
        const fs_field *f = &model->command_fields[i];
        for (unsigned k = 0; k < f->count; k++, want++) {
            if (want >= n || !isfinite(v[want]))
                return -1;
            if (f->type == FS_FIELD_U32 &&
                !(v[want] >= 0.0 && v[want] <= 4294967295.0 && v[want] == floor(v[want])))
                return -1;
        }
    }
    if (want != n)
        return -1;
    unsigned j = 0;
    for (unsigned i = 0; i < model->n_command_fields; i++) {
        const fs_field *f = &model->command_fields[i];
        char *at = (char *)cmd + f->offset;
        for (unsigned k = 0; k < f->count; k++, j++) {
            if (f->type == FS_FIELD_F64) {
                memcpy(at + k * sizeof(double), &v[j], sizeof(double));
            } else {
                const uint32_t u = (uint32_t)v[j];
                memcpy(at + k * sizeof u, &u, sizeof u);
            }
        }
    }
    return 0;
}
