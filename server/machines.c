/* machines.c — built-in machine registry and parameter building (machines.h). */
#include "machines.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifdef FS_HAVE_FORWARDER
extern const fs_model fs_forwarder_model;
#endif
#ifdef FS_HAVE_SHOVEL
extern const fs_model fs_shovel_model;
#endif

const fs_model *const fs_machines[] = {
#ifdef FS_HAVE_FORWARDER
    &fs_forwarder_model,
#endif
#ifdef FS_HAVE_SHOVEL
    &fs_shovel_model,
#endif
    NULL};

const fs_model *fs_machines_find(const char *name)
{
    if (!name)
        return NULL;
    for (const fs_model *const *m = fs_machines; *m; m++)
        if (strcmp((*m)->name, name) == 0)
            return *m;
    return NULL;
}

const char *fs_machines_names(void)
{
    static char names[128];
    if (!names[0]) {
        size_t used = 0;
        for (const fs_model *const *m = fs_machines; *m; m++)
            used += (size_t)snprintf(names + used, sizeof names - used, "%s%s", used ? ", " : "",
                                     (*m)->name);
        if (!used)
            snprintf(names, sizeof names, "(none built)");
    }
    return names;
}

void *fs_machines_params(const fs_model *model, const json_t *overrides, char *err, size_t errlen)
{
    if (overrides && !json_is_object(overrides)) {
        snprintf(err, errlen, "overrides: expected a JSON object");
        return NULL;
    }
    void *p = calloc(1, model->params_size);
    if (!p) {
        snprintf(err, errlen, "out of memory");
        return NULL;
    }
    model->params_default(p);
    const char *key;
    json_t *v;
    char why[200];
    json_object_foreach((json_t *)overrides, key, v)
    {
        double num = 0.0;
        const char *text = NULL;
        if (json_is_number(v))
            num = json_number_value(v);
        else if (json_is_boolean(v))
            num = json_is_true(v) ? 1.0 : 0.0;
        else if (json_is_string(v))
            text = json_string_value(v);
        else {
            snprintf(err, errlen, "override \"%s\": expected a number, string or boolean", key);
            free(p);
            return NULL;
        }
        if (!text && !isfinite(num)) {
            snprintf(err, errlen, "override \"%s\": not a finite number", key);
            free(p);
            return NULL;
        }
        why[0] = '\0';
        if (model->params_set(p, key, num, text, why, sizeof why) != 0) {
            snprintf(err, errlen, "override \"%s\": %s", key, why[0] ? why : "rejected");
            free(p);
            return NULL;
        }
    }
    why[0] = '\0';
    if (model->params_finalize(p, why, sizeof why) != 0) {
        snprintf(err, errlen, "parameters rejected: %s", why[0] ? why : "(no reason given)");
        free(p);
        return NULL;
    }
    return p;
}

void *fs_machines_params_text(const fs_model *model, const char *overrides_json, char *err,
                              size_t errlen)
{
    if (!overrides_json || !overrides_json[0])
        return fs_machines_params(model, NULL, err, errlen);
    json_error_t je;
    json_t *o = json_loads(overrides_json, JSON_REJECT_DUPLICATES, &je);
    if (!o) {
        snprintf(err, errlen, "overrides: bad JSON at %d:%d: %s", je.line, je.column, je.text);
        return NULL;
    }
    void *p = fs_machines_params(model, o, err, errlen);
    json_decref(o);
    return p;
}
