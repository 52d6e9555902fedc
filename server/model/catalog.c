/* catalog.c — the machine list and the override rules (catalog.h). */
#include "catalog.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "forwarder/forwarder.h"
#include "shovel/shovel.h"

/* Written only by fs_catalog_add() before threads start; read-only after. */
static const fs_model *machines[FS_CATALOG_MAX] = {&fs_forwarder_model, &fs_shovel_model};
static unsigned n_machines = 2;

unsigned fs_catalog_count(void)
{
    return n_machines;
}

const fs_model *fs_catalog_at(unsigned i)
{
    return i < n_machines ? machines[i] : NULL;
}

const fs_model *fs_catalog_find(const char *name)
{
    for (unsigned i = 0; name && i < n_machines; i++)
        if (strcmp(machines[i]->name, name) == 0)
            return machines[i];
    return NULL;
}

int fs_catalog_add(const fs_model *model)
{
    const fs_model *same = fs_catalog_find(model->name);
    if (same)
        return same == model ? 0 : -1;
    if (n_machines >= FS_CATALOG_MAX)
        return -1;
    machines[n_machines++] = model;
    return 0;
}

const char *fs_catalog_names(void)
{
    /* Built per call into a static buffer: the list changes only before
     * threads start (fs_catalog_add), so readers after that see one text. */
    static char names[256];
    size_t used = 0;
    names[0] = '\0';
    for (unsigned i = 0; i < n_machines && used < sizeof names; i++)
        used += (size_t)snprintf(names + used, sizeof names - used, "%s%s", i ? ", " : "",
                                 machines[i]->name);
    return names;
}

/* One scalar: a finite number or a boolean. */
static int scalar(const json_t *v, double *out)
{
    if (json_is_boolean(v)) {
        *out = json_is_true(v) ? 1.0 : 0.0;
        return 0;
    }
    if (!json_is_number(v))
        return -1;
    *out = json_number_value(v);
    return isfinite(*out) ? 0 : -1;
}

static int set_one(fs_params_set_fn set, void *params, const char *key, double x, const char *text,
                   char *err, size_t errlen)
{
    char why[200];
    why[0] = '\0';
    if (set(params, key, x, text, why, sizeof why) == 0)
        return 0;
    snprintf(err, errlen, "override \"%.60s\": %s", key, why[0] ? why : "rejected");
    return -1;
}

int fs_catalog_apply(fs_params_set_fn set, void *params, const json_t *overrides, char *err,
                     size_t errlen)
{
    if (!overrides)
        return 0;
    if (!json_is_object(overrides)) {
        snprintf(err, errlen, "overrides: expected a JSON object");
        return -1;
    }
    const char *key;
    json_t *v;
    json_object_foreach((json_t *)overrides, key, v)
    {
        double x = 0.0;
        if (json_is_string(v)) {
            if (set_one(set, params, key, 0.0, json_string_value(v), err, errlen))
                return -1;
        } else if (json_is_array(v)) {
            for (size_t i = 0; i < json_array_size(v); i++) {
                char name[96];
                snprintf(name, sizeof name, "%.60s[%zu]", key, i);
                if (scalar(json_array_get(v, i), &x) != 0) {
                    snprintf(err, errlen, "override \"%s\": expected a finite number", name);
                    return -1;
                }
                if (set_one(set, params, name, x, NULL, err, errlen))
                    return -1;
            }
        } else if (scalar(v, &x) == 0) {
            if (set_one(set, params, key, x, NULL, err, errlen))
                return -1;
        } else {
            snprintf(err, errlen,
                     json_is_number(v)
                         ? "override \"%.60s\": not a finite number"
                         : "override \"%.60s\": expected a number, boolean, string or array",
                     key);
            return -1;
        }
    }
    return 0;
}

void *fs_catalog_params(const fs_model *model, const json_t *overrides, char *err, size_t errlen)
{
    void *p = calloc(1, model->params_size ? model->params_size : 1);
    if (!p) {
        snprintf(err, errlen, "out of memory");
        return NULL;
    }
    model->params_default(p);
    if (fs_catalog_apply(model->params_set, p, overrides, err, errlen) != 0) {
        free(p);
        return NULL;
    }
    char why[200];
    why[0] = '\0';
    if (model->params_finalize(p, why, sizeof why) != 0) {
        snprintf(err, errlen, "parameters rejected: %s", why[0] ? why : "(no reason given)");
        free(p);
        return NULL;
    }
    return p;
}

void *fs_catalog_params_text(const fs_model *model, const char *overrides_json, char *err,
                             size_t errlen)
{
    if (!overrides_json || !overrides_json[0])
        return fs_catalog_params(model, NULL, err, errlen);
    json_error_t je;
    json_t *o = json_loads(overrides_json, JSON_REJECT_DUPLICATES, &je);
    if (!o) {
        snprintf(err, errlen, "overrides: bad JSON at %d:%d: %s", je.line, je.column, je.text);
        return NULL;
    }
    void *p = fs_catalog_params(model, o, err, errlen);
    json_decref(o);
    return p;
}

int fs_catalog_start_command(const fs_model *model, const char *overrides_json, void *command,
                             char *err, size_t errlen)
{
    void *p = fs_catalog_params_text(model, overrides_json, err, errlen);
    if (!p)
        return -1;
    model->command_neutral(p, command);
    free(p);
    return 0;
}
