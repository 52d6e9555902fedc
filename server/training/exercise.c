/* exercise.c — reading and validating exercise files (exercise.h). */
#include "exercise.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "catalog.h"

static const char *const METRIC_NAMES[FS_MET_N_KINDS] = {
    "value",
    "min",
    "max",
    "max_abs",
    "work",
    "contacts",
    "amplitude",
    "active",
    "idle_time",
    "cycles",
    "cycle_time",
    "payload_per_pass",
    "payload_moved",
    "productivity",
    "ratio",
    "zones",
    "dumps_off_truck",
    "truck_contacts",
};
static const char *const TRIGGER_NAMES[FS_TRIG_N] = {"greater",     "smaller",     "equal",
                                                     "greater_for", "smaller_for", "rises"};
static const char *const TASK_NAMES[] = {"zones", "targets", "passes"};

const char *fs_metric_kind_name(fs_metric_kind k)
{
    return k < FS_MET_N_KINDS ? METRIC_NAMES[k] : "?";
}
const char *fs_trigger_kind_name(fs_trigger_kind k)
{
    return k < FS_TRIG_N ? TRIGGER_NAMES[k] : "?";
}
const char *fs_task_kind_name(fs_task_kind k)
{
    return (unsigned)k < 3 ? TASK_NAMES[k] : "?";
}

/* Which parameter keys belong to the terrain and to the initial state of
 * each machine: the exercise keeps them in their own sections so a reader
 * sees the ground and the start pose apart from the machine's build. */
static const char *const FW_TERRAIN[] = {
    "ground",        "terrain_slope", "terrain_heading", "terrain_cell",
    "terrain_scale", "terrain_grid",  "place_x",         "place_y",
    "place_yaw",     "wheel_depth",   "contact",         "tool_contact",
    "tool_k",        "tool_b",        "tool_mu",         NULL};
static const char *const FW_INITIAL[] = {"q0", "q0_pin_hanging", "qd", "tree_mass", NULL};
static const char *const NONE[] = {NULL};

static int key_in(const char *key, const char *const *list, const char *prefix)
{
    if (prefix && !strncmp(key, prefix, strlen(prefix)))
        return 1;
    size_t len = strcspn(key, "[");
    for (; *list; list++)
        if (strlen(*list) == len && !strncmp(*list, key, len))
            return 1;
    return 0;
}

typedef struct sect {
    const char *const *keys;
    const char *prefix; /* any key starting with it belongs too */
} sect;

static sect terrain_keys(const char *machine)
{
    if (!strcmp(machine, "forwarder"))
        return (sect){FW_TERRAIN, NULL};
    if (!strcmp(machine, "shovel"))
        return (sect){NONE, "soil."};
    return (sect){NONE, NULL};
}
static sect initial_keys(const char *machine)
{
    if (!strcmp(machine, "forwarder"))
        return (sect){FW_INITIAL, NULL};
    return (sect){NONE, NULL};
}

static int fail(char *err, size_t errlen, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, errlen, fmt, ap);
    va_end(ap);
    return -1;
}

/* Only the keys in allowed (NULL-terminated) may appear in obj. */
static int only_keys(const json_t *obj, const char *path, const char *const *allowed, char *err,
                     size_t errlen)
{
    const char *k;
    json_t *v;
    json_object_foreach((json_t *)obj, k, v)
    {
        const char *const *a = allowed;
        while (*a && strcmp(*a, k))
            a++;
        if (!*a)
            return fail(err, errlen, "%s%s%s: unknown key", path, *path ? "." : "", k);
    }
    return 0;
}

static int get_string(const json_t *obj, const char *path, const char *key, int required, char *out,
                      size_t outlen, char *err, size_t errlen)
{
    json_t *v = json_object_get(obj, key);
    if (!v) {
        if (required)
            return fail(err, errlen, "%s%s%s: missing", path, *path ? "." : "", key);
        return 0;
    }
    if (!json_is_string(v))
        return fail(err, errlen, "%s%s%s: must be a string", path, *path ? "." : "", key);
    if (strlen(json_string_value(v)) >= outlen)
        return fail(err, errlen, "%s%s%s: longer than %zu characters", path, *path ? "." : "", key,
                    outlen - 1);
    snprintf(out, outlen, "%s", json_string_value(v));
    return 0;
}

/* A finite number in [lo, hi]; *out keeps its default when absent and not
 * required. */
static int get_number(const json_t *obj, const char *path, const char *key, int required, double lo,
                      double hi, double *out, char *err, size_t errlen)
{
    json_t *v = json_object_get(obj, key);
    if (!v) {
        if (required)
            return fail(err, errlen, "%s%s%s: missing", path, *path ? "." : "", key);
        return 0;
    }
    if (!json_is_number(v) || !isfinite(json_number_value(v)))
        return fail(err, errlen, "%s%s%s: must be a number", path, *path ? "." : "", key);
    double d = json_number_value(v);
    if (d < lo || d > hi)
        return fail(err, errlen, "%s%s%s: %g is outside [%g, %g]", path, *path ? "." : "", key, d,
                    lo, hi);
    *out = d;
    return 0;
}

static int get_bool(const json_t *obj, const char *path, const char *key, int *out, char *err,
                    size_t errlen)
{
    json_t *v = json_object_get(obj, key);
    if (!v)
        return 0;
    if (!json_is_boolean(v))
        return fail(err, errlen, "%s.%s: must be true or false", path, key);
    *out = json_is_true(v);
    return 0;
}

static int get_field(const fs_model *m, const json_t *obj, const char *path, const char *key,
                     int required, int want_count, fs_fieldref *ref, int *present, char *err,
                     size_t errlen)
{
    char text[FS_EX_NAME], why[200];
    text[0] = 0;
    if (get_string(obj, path, key, required, text, sizeof text, err, errlen))
        return -1;
    if (present)
        *present = text[0] != 0;
    if (!text[0])
        return 0;
    if (fs_fieldref_parse(m, text, ref, why, sizeof why))
        return fail(err, errlen, "%s.%s: %s", path, key, why);
    if (want_count && fs_fieldref_count(ref) != (unsigned)want_count)
        return fail(err, errlen, "%s.%s: \"%s\" has %u values, want %d", path, key, text,
                    fs_fieldref_count(ref), want_count);
    return 0;
}

/* Copy the keys of section obj into merged, checking they belong to it. */
static int merge_section(json_t *merged, const json_t *obj, const char *path, const sect *s,
                         int restricted, const char *other_sections, char *err, size_t errlen)
{
    if (!obj)
        return 0;
    if (!json_is_object(obj))
        return fail(err, errlen, "%s: must be an object of parameter overrides", path);
    const char *k;
    json_t *v;
    json_object_foreach((json_t *)obj, k, v)
    {
        if (restricted && !key_in(k, s->keys, s->prefix))
            return fail(err, errlen, "%s.%s: not a %s key of this machine", path, k,
                        other_sections);
        if (json_object_get(merged, k))
            return fail(err, errlen,
                        "%s.%s: set twice (params, terrain and initial.params "
                        "must not overlap)",
                        path, k);
        json_object_set(merged, k, v);
    }
    return 0;
}

static int parse_params(const json_t *doc, fs_exercise *ex, char *err, size_t errlen)
{
    sect t = terrain_keys(ex->machine), in = initial_keys(ex->machine), none = {NONE, NULL};
    json_t *merged = json_object();
    const json_t *initial = json_object_get(doc, "initial");
    int rc = 0;
    {
        /* A terrain or initial key under params is a misplaced key: say so. */
        const char *k;
        json_t *v;
        const json_t *p = json_object_get(doc, "params");
        json_object_foreach((json_t *)p, k, v)
        {
            if (key_in(k, t.keys, t.prefix)) {
                rc = fail(err, errlen, "params.%s: a terrain key; put it under \"terrain\"", k);
                break;
            }
            if (key_in(k, in.keys, in.prefix)) {
                rc = fail(err, errlen,
                          "params.%s: an initial-state key; put it under \"initial.params\"", k);
                break;
            }
        }
    }
    if (!rc)
        rc = merge_section(merged, json_object_get(doc, "params"), "params", &none, 0, "", err,
                           errlen);
    if (!rc)
        rc = merge_section(merged, json_object_get(doc, "terrain"), "terrain", &t, 1, "terrain",
                           err, errlen);
    if (!rc && initial)
        rc = merge_section(merged, json_object_get(initial, "params"), "initial.params", &in, 1,
                           "initial-state", err, errlen);
    if (!rc) {
        char why[300];
        void *params = fs_catalog_params(ex->model, merged, why, sizeof why);
        if (!params)
            rc = fail(err, errlen, "params: %s", why);
        free(params);
    }
    if (!rc) {
        ex->params_json = json_dumps(merged, JSON_SORT_KEYS | JSON_COMPACT);
        if (!ex->params_json)
            rc = fail(err, errlen, "params: out of memory");
    }
    json_decref(merged);
    return rc;
}

static int parse_initial(const json_t *doc, fs_exercise *ex, char *err, size_t errlen)
{
    const json_t *initial = json_object_get(doc, "initial");
    if (!initial)
        return 0;
    static const char *const keys[] = {"params", "command", NULL};
    if (!json_is_object(initial))
        return fail(err, errlen, "initial: must be an object");
    if (only_keys(initial, "initial", keys, err, errlen))
        return -1;
    const json_t *cmd = json_object_get(initial, "command");
    if (!cmd)
        return 0;
    if (!json_is_object(cmd))
        return fail(err, errlen, "initial.command: must be an object {\"field\": number}");
    const char *k;
    json_t *v;
    json_object_foreach((json_t *)cmd, k, v)
    {
        char why[200], name[FS_EX_NAME + 8];
        snprintf(name, sizeof name, "cmd.%s", k);
        if (ex->n_init == FS_EX_MAX_INIT)
            return fail(err, errlen, "initial.command: more than %d values", FS_EX_MAX_INIT);
        fs_ex_init *in = &ex->init[ex->n_init];
        if (strlen(k) >= FS_EX_NAME ||
            fs_fieldref_parse(ex->model, name, &in->field, why, sizeof why))
            return fail(err, errlen, "initial.command.%s: %s", k, why);
        if (fs_fieldref_count(&in->field) != 1)
            return fail(err, errlen, "initial.command.%s: name one element (%s[i])", k, k);
        if (in->field.index < 0)
            in->field.index = 0; /* a one-value field named without [0] */
        if (!json_is_number(v) || !isfinite(json_number_value(v)))
            return fail(err, errlen, "initial.command.%s: must be a number", k);
        in->value = json_number_value(v);
        if (in->field.field->type == FS_FIELD_U32 &&
            (in->value < 0 || in->value > 4294967295.0 || in->value != floor(in->value)))
            return fail(err, errlen, "initial.command.%s: must be a whole number >= 0", k);
        ex->n_init++;
    }
    return 0;
}

static int parse_task(const json_t *doc, fs_exercise *ex, char *err, size_t errlen)
{
    const json_t *task = json_object_get(doc, "task");
    fs_ex_task *t = &ex->task;
    char kind[32];
    if (!task)
        return fail(err, errlen, "task: missing");
    if (!json_is_object(task))
        return fail(err, errlen, "task: must be an object");
    if (get_string(task, "task", "kind", 1, kind, sizeof kind, err, errlen) ||
        get_string(task, "task", "text", 1, t->text, sizeof t->text, err, errlen))
        return -1;
    if (!strcmp(kind, "zones")) {
        static const char *const keys[] = {"kind", "text", "point", "zones", NULL};
        t->kind = FS_TASK_ZONES;
        if (only_keys(task, "task", keys, err, errlen) ||
            get_field(ex->model, task, "task", "point", 1, 3, &t->point, NULL, err, errlen))
            return -1;
        const json_t *zones = json_object_get(task, "zones");
        if (!json_is_array(zones) || json_array_size(zones) == 0)
            return fail(err, errlen, "task.zones: must be a non-empty array");
        if (json_array_size(zones) > FS_EX_MAX_ZONES)
            return fail(err, errlen, "task.zones: more than %d zones", FS_EX_MAX_ZONES);
        for (size_t i = 0; i < json_array_size(zones); i++) {
            const json_t *z = json_array_get(zones, i);
            char path[48];
            static const char *const zkeys[] = {"center", "radius", NULL};
            snprintf(path, sizeof path, "task.zones[%zu]", i);
            if (!json_is_object(z))
                return fail(err, errlen, "%s: must be an object", path);
            if (only_keys(z, path, zkeys, err, errlen) ||
                get_number(z, path, "radius", 1, 1e-3, 1e3, &t->zones[i].radius, err, errlen))
                return -1;
            const json_t *c = json_object_get(z, "center");
            if (!json_is_array(c) || json_array_size(c) != 3)
                return fail(err, errlen, "%s.center: must be [x, y, z] in m", path);
            for (size_t j = 0; j < 3; j++) {
                const json_t *cj = json_array_get(c, j);
                if (!json_is_number(cj) || !isfinite(json_number_value(cj)))
                    return fail(err, errlen, "%s.center[%zu]: must be a number", path, j);
                t->zones[i].center[j] = json_number_value(cj);
            }
        }
        t->n_zones = (unsigned)json_array_size(zones);
    } else if (!strcmp(kind, "targets")) {
        static const char *const keys[] = {"kind", "text", "targets", "hold_s", NULL};
        t->kind = FS_TASK_TARGETS;
        if (only_keys(task, "task", keys, err, errlen) ||
            get_number(task, "task", "hold_s", 1, 0, 1e4, &t->hold_s, err, errlen))
            return -1;
        const json_t *tg = json_object_get(task, "targets");
        if (!json_is_array(tg) || json_array_size(tg) == 0)
            return fail(err, errlen, "task.targets: must be a non-empty array");
        if (json_array_size(tg) > FS_EX_MAX_TARGETS)
            return fail(err, errlen, "task.targets: more than %d targets", FS_EX_MAX_TARGETS);
        for (size_t i = 0; i < json_array_size(tg); i++) {
            const json_t *o = json_array_get(tg, i);
            char path[48];
            static const char *const tkeys[] = {"field", "value", "tolerance", NULL};
            snprintf(path, sizeof path, "task.targets[%zu]", i);
            if (!json_is_object(o))
                return fail(err, errlen, "%s: must be an object", path);
            if (only_keys(o, path, tkeys, err, errlen) ||
                get_field(ex->model, o, path, "field", 1, 1, &t->targets[i].field, NULL, err,
                          errlen) ||
                get_number(o, path, "value", 1, -1e9, 1e9, &t->targets[i].value, err, errlen) ||
                get_number(o, path, "tolerance", 1, 0, 1e9, &t->targets[i].tolerance, err, errlen))
                return -1;
        }
        t->n_targets = (unsigned)json_array_size(tg);
    } else if (!strcmp(kind, "passes")) {
        static const char *const keys[] = {"kind", "text", "passes", "truck", NULL};
        double n = 0;
        t->kind = FS_TASK_PASSES;
        if (only_keys(task, "task", keys, err, errlen) ||
            get_number(task, "task", "passes", 1, 1, 1000, &n, err, errlen))
            return -1;
        if (n != floor(n))
            return fail(err, errlen, "task.passes: must be a whole number");
        t->passes = (unsigned)n;
        const json_t *truck = json_object_get(task, "truck");
        if (truck) {
            static const char *const tk[] = {"swing_field",  "swing", "tolerance",
                                             "height_field", "rim",   NULL};
            if (!json_is_object(truck))
                return fail(err, errlen, "task.truck: must be an object");
            t->has_truck = 1;
            if (only_keys(truck, "task.truck", tk, err, errlen) ||
                get_field(ex->model, truck, "task.truck", "swing_field", 1, 1, &t->truck_field,
                          NULL, err, errlen) ||
                get_number(truck, "task.truck", "swing", 1, -2 * M_PI, 2 * M_PI, &t->truck_swing,
                           err, errlen) ||
                get_number(truck, "task.truck", "tolerance", 1, 0, M_PI, &t->truck_tolerance, err,
                           errlen) ||
                get_field(ex->model, truck, "task.truck", "height_field", 1, 1, &t->truck_height,
                          NULL, err, errlen) ||
                get_number(truck, "task.truck", "rim", 1, -100, 100, &t->truck_rim, err, errlen))
                return -1;
        }
        if (!ex->has_cycle)
            return fail(err, errlen, "scoring.cycle: missing (a passes task counts cycles)");
    } else {
        return fail(err, errlen, "task.kind: unknown kind \"%s\" (zones, targets, passes)", kind);
    }
    return 0;
}

static int find_metric(const fs_exercise *ex, const char *name, unsigned before)
{
    for (unsigned i = 0; i < before; i++)
        if (!strcmp(ex->metrics[i].name, name))
            return (int)i;
    return -1;
}

/* Which kinds read a field, and which need the cycle or a task. */
static int kind_needs_field(fs_metric_kind k)
{
    return k <= FS_MET_IDLE_TIME;
}
static int kind_needs_cycle(fs_metric_kind k)
{
    return k >= FS_MET_CYCLES && k <= FS_MET_PRODUCTIVITY;
}

static int parse_metric(const json_t *o, const char *path, fs_exercise *ex, unsigned idx, char *err,
                        size_t errlen)
{
    static const char *const keys[] = {"name",     "kind", "field", "times", "threshold",
                                       "window_s", "num",  "den",   "unit",  NULL};
    fs_ex_metric *m = &ex->metrics[idx];
    char kind[32], ref[FS_EX_NAME];
    if (!json_is_object(o))
        return fail(err, errlen, "%s: must be an object", path);
    if (only_keys(o, path, keys, err, errlen) ||
        get_string(o, path, "name", 1, m->name, sizeof m->name, err, errlen) ||
        get_string(o, path, "kind", 1, kind, sizeof kind, err, errlen) ||
        get_string(o, path, "unit", 0, m->unit, sizeof m->unit, err, errlen))
        return -1;
    if (find_metric(ex, m->name, idx) >= 0)
        return fail(err, errlen, "%s.name: \"%s\" is used twice", path, m->name);
    unsigned k = 0;
    while (k < FS_MET_N_KINDS && strcmp(METRIC_NAMES[k], kind))
        k++;
    if (k == FS_MET_N_KINDS)
        return fail(err, errlen, "%s.kind: unknown metric kind \"%s\"", path, kind);
    m->kind = (fs_metric_kind)k;
    if (get_field(ex->model, o, path, "field", kind_needs_field(m->kind), 0, &m->field,
                  &m->has_field, err, errlen) ||
        get_field(ex->model, o, path, "times", 0, 0, &m->times, &m->has_times, err, errlen))
        return -1;
    if (m->has_field && !kind_needs_field(m->kind))
        return fail(err, errlen, "%s.field: a %s metric reads no field", path, kind);
    if (m->has_times && m->kind != FS_MET_WORK)
        return fail(err, errlen, "%s.times: only a work metric has a second factor", path);
    if (m->has_times && fs_fieldref_count(&m->times) != fs_fieldref_count(&m->field))
        return fail(err, errlen, "%s.times: must have as many values as field", path);
    int needs_threshold =
        m->kind == FS_MET_CONTACTS || m->kind == FS_MET_ACTIVE || m->kind == FS_MET_IDLE_TIME;
    if (get_number(o, path, "threshold", needs_threshold, 0, 1e12, &m->threshold, err, errlen) ||
        get_number(o, path, "window_s", m->kind == FS_MET_AMPLITUDE, 1e-3, 1e5, &m->window_s, err,
                   errlen))
        return -1;
    if (m->kind == FS_MET_RATIO) {
        const char *which[2] = {"num", "den"};
        int *slot[2] = {&m->num, &m->den};
        for (int i = 0; i < 2; i++) {
            if (get_string(o, path, which[i], 1, ref, sizeof ref, err, errlen))
                return -1;
            *slot[i] = find_metric(ex, ref, idx);
            if (*slot[i] < 0)
                return fail(err, errlen, "%s.%s: no earlier metric named \"%s\"", path, which[i],
                            ref);
        }
    }
    if (kind_needs_cycle(m->kind) && !ex->has_cycle)
        return fail(err, errlen, "%s.kind: a %s metric needs scoring.cycle", path, kind);
    if (m->kind == FS_MET_ZONES && ex->task.kind != FS_TASK_ZONES)
        return fail(err, errlen, "%s.kind: a zones metric needs a zones task", path);
    if ((m->kind == FS_MET_DUMPS_OFF_TRUCK || m->kind == FS_MET_TRUCK_CONTACTS) &&
        !(ex->task.kind == FS_TASK_PASSES && ex->task.has_truck))
        return fail(err, errlen, "%s.kind: a %s metric needs a passes task with a truck", path,
                    kind);
    if (m->kind == FS_MET_DUMPS_OFF_TRUCK && !ex->has_cycle)
        return fail(err, errlen, "%s.kind: a dumps_off_truck metric needs scoring.cycle", path);
    return 0;
}

static int parse_rule(const json_t *o, const char *path, fs_exercise *ex, fs_ex_rule *r, char *err,
                      size_t errlen)
{
    static const char *const keys[] = {"metric", "when",   "value", "tolerance", "window_s",
                                       "points", "repeat", "at",    "message",   NULL};
    char metric[FS_EX_NAME], when[32], at[16] = "live";
    if (!json_is_object(o))
        return fail(err, errlen, "%s: must be an object", path);
    if (only_keys(o, path, keys, err, errlen) ||
        get_string(o, path, "metric", 1, metric, sizeof metric, err, errlen) ||
        get_string(o, path, "when", 1, when, sizeof when, err, errlen) ||
        get_string(o, path, "message", 1, r->message, sizeof r->message, err, errlen) ||
        get_string(o, path, "at", 0, at, sizeof at, err, errlen) ||
        get_number(o, path, "points", 1, -1e6, 1e6, &r->points, err, errlen) ||
        get_bool(o, path, "repeat", &r->repeat, err, errlen))
        return -1;
    r->metric = find_metric(ex, metric, ex->n_metrics);
    if (r->metric < 0)
        return fail(err, errlen, "%s.metric: no metric named \"%s\"", path, metric);
    unsigned k = 0;
    while (k < FS_TRIG_N && strcmp(TRIGGER_NAMES[k], when))
        k++;
    if (k == FS_TRIG_N)
        return fail(err, errlen,
                    "%s.when: unknown trigger \"%s\" (greater, smaller, equal, greater_for, "
                    "smaller_for, rises)",
                    path, when);
    r->when = (fs_trigger_kind)k;
    if (r->when == FS_TRIG_RISES && (json_object_get(o, "value") || r->repeat))
        return fail(err, errlen, "%s.when: a rises rule takes no value and always repeats", path);
    if (r->when != FS_TRIG_RISES &&
        get_number(o, path, "value", 1, -1e12, 1e12, &r->value, err, errlen))
        return -1;
    int windowed = r->when == FS_TRIG_GREATER_FOR || r->when == FS_TRIG_SMALLER_FOR;
    if (get_number(o, path, "tolerance", r->when == FS_TRIG_EQUAL, 0, 1e12, &r->tolerance, err,
                   errlen) ||
        get_number(o, path, "window_s", windowed, 1e-3, 1e5, &r->window_s, err, errlen))
        return -1;
    if (!strcmp(at, "end"))
        r->at_end = 1;
    else if (strcmp(at, "live"))
        return fail(err, errlen, "%s.at: must be \"live\" or \"end\"", path);
    if (r->at_end && (r->when >= FS_TRIG_GREATER_FOR || r->repeat))
        return fail(err, errlen, "%s.at: an end rule is a plain greater/smaller/equal, once", path);
    if (r->points == 0)
        return fail(err, errlen, "%s.points: must not be 0 (a deduction < 0 or a bonus > 0)", path);
    return 0;
}

static int parse_scoring(const json_t *doc, fs_exercise *ex, int pass, char *err, size_t errlen)
{
    const json_t *sc = json_object_get(doc, "scoring");
    static const char *const keys[] = {"base", "cycle", "metrics", "rules", NULL};
    if (!sc)
        return fail(err, errlen, "scoring: missing");
    if (!json_is_object(sc))
        return fail(err, errlen, "scoring: must be an object");
    if (pass == 0) { /* the cycle first: the task may need it */
        if (only_keys(sc, "scoring", keys, err, errlen))
            return -1;
        ex->base_score = 100;
        if (get_number(sc, "scoring", "base", 0, 0, 1e6, &ex->base_score, err, errlen))
            return -1;
        const json_t *cyc = json_object_get(sc, "cycle");
        if (cyc) {
            static const char *const ck[] = {"field", "above", "load", NULL};
            if (!json_is_object(cyc))
                return fail(err, errlen, "scoring.cycle: must be an object");
            if (only_keys(cyc, "scoring.cycle", ck, err, errlen) ||
                get_field(ex->model, cyc, "scoring.cycle", "field", 1, 1, &ex->cycle_field, NULL,
                          err, errlen) ||
                get_number(cyc, "scoring.cycle", "above", 1, -1e12, 1e12, &ex->cycle_above, err,
                           errlen) ||
                get_field(ex->model, cyc, "scoring.cycle", "load", 1, 1, &ex->load_field, NULL, err,
                          errlen))
                return -1;
            ex->has_cycle = 1;
        }
        return 0;
    }
    const json_t *ms = json_object_get(sc, "metrics");
    if (!json_is_array(ms) || json_array_size(ms) == 0)
        return fail(err, errlen, "scoring.metrics: must be a non-empty array");
    if (json_array_size(ms) > FS_EX_MAX_METRICS)
        return fail(err, errlen, "scoring.metrics: more than %d metrics", FS_EX_MAX_METRICS);
    for (size_t i = 0; i < json_array_size(ms); i++) {
        char path[48];
        snprintf(path, sizeof path, "scoring.metrics[%zu]", i);
        if (parse_metric(json_array_get(ms, i), path, ex, (unsigned)i, err, errlen))
            return -1;
        ex->n_metrics++;
    }
    const json_t *rs = json_object_get(sc, "rules");
    if (!json_is_array(rs))
        return fail(err, errlen, "scoring.rules: must be an array");
    if (json_array_size(rs) > FS_EX_MAX_RULES)
        return fail(err, errlen, "scoring.rules: more than %d rules", FS_EX_MAX_RULES);
    for (size_t i = 0; i < json_array_size(rs); i++) {
        char path[48];
        snprintf(path, sizeof path, "scoring.rules[%zu]", i);
        if (parse_rule(json_array_get(rs, i), path, ex, &ex->rules[i], err, errlen))
            return -1;
        ex->n_rules++;
    }
    return 0;
}

int fs_exercise_parse(const json_t *doc, fs_exercise *ex, char *err, size_t errlen)
{
    static const char *const keys[] = {"schema",       "name",    "title",       "machine",
                                       "params",       "terrain", "initial",     "task",
                                       "time_limit_s", "scoring", "description", NULL};
    char schema[64];
    memset(ex, 0, sizeof *ex);
    int rc = -1;
    if (!json_is_object(doc)) {
        fail(err, errlen, "(top level): must be a JSON object");
        goto out;
    }
    if (only_keys(doc, "", keys, err, errlen) ||
        get_string(doc, "", "schema", 1, schema, sizeof schema, err, errlen))
        goto out;
    if (strcmp(schema, "fieldsim-exercise/1")) {
        fail(err, errlen, "schema: \"%s\" is not \"fieldsim-exercise/1\"", schema);
        goto out;
    }
    if (get_string(doc, "", "name", 1, ex->name, sizeof ex->name, err, errlen) ||
        get_string(doc, "", "title", 1, ex->title, sizeof ex->title, err, errlen) ||
        get_string(doc, "", "machine", 1, ex->machine, sizeof ex->machine, err, errlen))
        goto out;
    const json_t *desc = json_object_get(doc, "description");
    if (desc && !json_is_string(desc)) {
        fail(err, errlen, "description: must be a string");
        goto out;
    }
    ex->model = fs_catalog_find(ex->machine);
    if (!ex->model) {
        fail(err, errlen, "machine: unknown machine \"%s\" (%s)", ex->machine, fs_catalog_names());
        goto out;
    }
    if (get_number(doc, "", "time_limit_s", 1, 1, 86400, &ex->time_limit_s, err, errlen) ||
        parse_params(doc, ex, err, errlen) || parse_initial(doc, ex, err, errlen) ||
        parse_scoring(doc, ex, 0, err, errlen) || parse_task(doc, ex, err, errlen) ||
        parse_scoring(doc, ex, 1, err, errlen))
        goto out;
    rc = 0;
out:
    if (rc)
        fs_exercise_free(ex);
    return rc;
}

int fs_exercise_load(const char *path, fs_exercise *ex, char *err, size_t errlen)
{
    json_error_t je;
    json_t *doc = json_load_file(path, JSON_REJECT_DUPLICATES, &je);
    if (!doc) {
        memset(ex, 0, sizeof *ex);
        return fail(err, errlen, "%s:%d:%d: %s", path, je.line, je.column, je.text);
    }
    int rc = fs_exercise_parse(doc, ex, err, errlen);
    json_decref(doc);
    return rc;
}

void fs_exercise_free(fs_exercise *ex)
{
    free(ex->params_json);
    memset(ex, 0, sizeof *ex);
}

void *fs_exercise_params(const fs_exercise *ex, char *err, size_t errlen)
{
    return fs_catalog_params_text(ex->model, ex->params_json, err, errlen);
}

void fs_exercise_start_command(const fs_exercise *ex, const void *params, void *command)
{
    ex->model->command_neutral(params, command);
    for (unsigned i = 0; i < ex->n_init; i++) {
        const fs_ex_init *in = &ex->init[i];
        unsigned char *p = (unsigned char *)command + in->field.field->offset;
        if (in->field.field->type == FS_FIELD_U32) {
            uint32_t u = (uint32_t)in->value;
            memcpy(p + (size_t)in->field.index * sizeof u, &u, sizeof u);
        } else {
            memcpy(p + (size_t)in->field.index * sizeof in->value, &in->value, sizeof in->value);
        }
    }
}
