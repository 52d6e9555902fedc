/* joy_mapfile.c — mapping files (JSON) -> joy_config, and the field check. */
#include "joy_mapfile.h"

#include <jansson.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

static int fail(char *err, size_t errlen, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(err, errlen, fmt, ap);
    va_end(ap);
    return -1;
}

static int only_keys(const json_t *o, const char *const *keys, size_t n, const char *where,
                     char *err, size_t errlen)
{
    const char *k;
    json_t *v;
    json_object_foreach((json_t *)o, k, v)
    {
        int ok = 0;
        for (size_t i = 0; i < n; i++)
            ok |= strcmp(k, keys[i]) == 0;
        if (!ok)
            return fail(err, errlen, "%s: unknown key \"%.40s\"", where, k);
    }
    return 0;
}

static int get_number(const json_t *o, const char *key, double lo, double hi, double *out,
                      const char *where, char *err, size_t errlen)
{
    const json_t *v = json_object_get(o, key);
    if (!v)
        return 0; /* keep the default */
    if (!json_is_number(v))
        return fail(err, errlen, "%s: \"%s\" must be a number", where, key);
    double d = json_number_value(v);
    if (!isfinite(d) || d < lo || d > hi)
        return fail(err, errlen, "%s: \"%s\" must be in [%g, %g]", where, key, lo, hi);
    *out = d;
    return 0;
}

static int get_string(const json_t *o, const char *key, int required, char *out, size_t cap,
                      const char *where, char *err, size_t errlen)
{
    const json_t *v = json_object_get(o, key);
    if (!v)
        return required ? fail(err, errlen, "%s: \"%s\" is missing", where, key) : 0;
    if (!json_is_string(v) || json_string_length(v) == 0 || json_string_length(v) >= cap)
        return fail(err, errlen, "%s: \"%s\" must be a string of 1..%zu characters", where, key,
                    cap - 1);
    memcpy(out, json_string_value(v), json_string_length(v) + 1);
    return 0;
}

static int parse_axis(const json_t *o, joy_axis_binding *b, const char *where, char *err,
                      size_t errlen)
{
    static const char *const keys[] = {"field", "index",   "source", "minus",      "deadband",
                                       "expo",  "scale",   "invert", "rate_limit", "neutral",
                                       "label", "comment", "keys"};
    if (!json_is_object(o))
        return fail(err, errlen, "%s: must be an object", where);
    if (only_keys(o, keys, sizeof keys / sizeof keys[0], where, err, errlen))
        return -1;
    memset(b, 0, sizeof *b);
    b->deadband = 0.08; /* DEFAULT [P]: covers the centring slop of common pads */
    b->scale = 1;
    b->minus = JOY_NONE;
    char src[JOY_FIELD_MAX] = "", minus[JOY_FIELD_MAX] = "";
    double index = 0;
    if (get_string(o, "field", 1, b->field, sizeof b->field, where, err, errlen) ||
        get_string(o, "source", 1, src, sizeof src, where, err, errlen) ||
        get_string(o, "minus", 0, minus, sizeof minus, where, err, errlen) ||
        get_string(o, "label", 0, b->label, sizeof b->label, where, err, errlen) ||
        get_number(o, "index", 0, 255, &index, where, err, errlen) ||
        get_number(o, "deadband", 0, 0.95, &b->deadband, where, err, errlen) ||
        get_number(o, "expo", 0, 1, &b->expo, where, err, errlen) ||
        get_number(o, "scale", -1e9, 1e9, &b->scale, where, err, errlen) ||
        get_number(o, "rate_limit", 0, 1e9, &b->rate_limit, where, err, errlen) ||
        get_number(o, "neutral", -1e9, 1e9, &b->neutral, where, err, errlen))
        return -1;
    if (index != floor(index))
        return fail(err, errlen, "%s: \"index\" must be an integer", where);
    b->index = (unsigned)index;
    if ((b->source = joy_axis_from_name(src)) == JOY_NONE)
        return fail(err, errlen, "%s: unknown axis \"%s\"", where, src);
    if (minus[0] && (b->minus = joy_axis_from_name(minus)) == JOY_NONE)
        return fail(err, errlen, "%s: unknown axis \"%s\"", where, minus);
    /* The browser station's keyboard keys: fieldsim-joy has no keyboard,
     * but the one mapping file serves both, so the shape is checked here. */
    const json_t *kk = json_object_get(o, "keys");
    if (kk && (!json_is_array(kk) || json_array_size(kk) != 2 ||
               !json_is_string(json_array_get(kk, 0)) || !json_is_string(json_array_get(kk, 1))))
        return fail(err, errlen, "%s: \"keys\" must be [key for -1, key for +1]", where);
    const json_t *inv = json_object_get(o, "invert");
    if (inv && !json_is_boolean(inv))
        return fail(err, errlen, "%s: \"invert\" must be true or false", where);
    b->invert = inv && json_is_true(inv);
    if (!b->label[0])
        snprintf(b->label, sizeof b->label, "%.20s[%u]", b->field, b->index);
    return 0;
}

static int parse_button(const json_t *o, joy_button_binding *b, const char *where, char *err,
                        size_t errlen)
{
    static const char *const keys[] = {"button", "field", "kind", "label", "comment", "key"};
    if (!json_is_object(o))
        return fail(err, errlen, "%s: must be an object", where);
    if (only_keys(o, keys, sizeof keys / sizeof keys[0], where, err, errlen))
        return -1;
    memset(b, 0, sizeof *b);
    char btn[JOY_FIELD_MAX] = "", kind[JOY_FIELD_MAX] = "event";
    if (get_string(o, "button", 1, btn, sizeof btn, where, err, errlen) ||
        get_string(o, "field", 1, b->field, sizeof b->field, where, err, errlen) ||
        get_string(o, "kind", 0, kind, sizeof kind, where, err, errlen) ||
        get_string(o, "label", 0, b->label, sizeof b->label, where, err, errlen))
        return -1;
    const json_t *key = json_object_get(o, "key"); /* the browser station's key */
    if (key && (!json_is_string(key) || json_string_length(key) == 0))
        return fail(err, errlen, "%s: \"key\" must be a key name", where);
    if ((b->button = joy_button_from_name(btn)) == JOY_NONE)
        return fail(err, errlen, "%s: unknown button \"%s\"", where, btn);
    if (strcmp(kind, "event") == 0)
        b->kind = JOY_BTN_EVENT;
    else if (strcmp(kind, "toggle") == 0)
        b->kind = JOY_BTN_TOGGLE;
    else if (strcmp(kind, "hold") == 0)
        b->kind = JOY_BTN_HOLD;
    else
        return fail(err, errlen, "%s: \"kind\" must be event, toggle or hold", where);
    if (!b->label[0])
        snprintf(b->label, sizeof b->label, "%s", b->field);
    return 0;
}

/* "arm": {"button": ..., "key": ... (the browser station's), "comment"}:
 * the button that arms the station; absent = start. It may bind nothing
 * else: a press that arms must not also command. */
static int parse_arm(const json_t *o, joy_mapping *m, char *err, size_t errlen)
{
    static const char *const keys[] = {"button", "key", "comment"};
    char btn[JOY_FIELD_MAX] = "start";
    if (o && (!json_is_object(o) ||
              only_keys(o, keys, sizeof keys / sizeof keys[0], "arm", err, errlen) ||
              get_string(o, "button", 1, btn, sizeof btn, "arm", err, errlen)))
        return json_is_object(o) ? -1 : fail(err, errlen, "mapping: \"arm\" must be an object");
    const json_t *key = o ? json_object_get(o, "key") : NULL;
    if (key && (!json_is_string(key) || json_string_length(key) == 0))
        return fail(err, errlen, "arm: \"key\" must be a key name");
    if ((m->arm_button = joy_button_from_name(btn)) == JOY_NONE)
        return fail(err, errlen, "arm: unknown button \"%s\"", btn);
    for (unsigned i = 0; i < m->n_buttons; i++)
        if (m->buttons[i].button == m->arm_button)
            return fail(err, errlen, "buttons[%u] uses the arm button \"%s\"", i, btn);
    return 0;
}

static int parse_root(const json_t *root, joy_config *cfg, char *err, size_t errlen)
{
    static const char *const keys[] = {"machine", "rate_hz", "create_params", "axes",
                                       "buttons", "arm",     "comment"};
    if (!json_is_object(root))
        return fail(err, errlen, "a mapping file is a JSON object");
    if (only_keys(root, keys, sizeof keys / sizeof keys[0], "mapping", err, errlen))
        return -1;
    memset(cfg, 0, sizeof *cfg);
    cfg->rate_hz = 50; /* DEFAULT [P]: the engine's default publication rate */
    if (get_string(root, "machine", 1, cfg->map.machine, sizeof cfg->map.machine, "mapping", err,
                   errlen) ||
        get_number(root, "rate_hz", 1, 1000, &cfg->rate_hz, "mapping", err, errlen))
        return -1;
    const json_t *cp = json_object_get(root, "create_params");
    if (cp && !json_is_object(cp))
        return fail(err, errlen, "mapping: \"create_params\" must be an object");
    json_t *empty = json_object();
    char *dump = json_dumps(cp ? cp : empty, JSON_COMPACT);
    json_decref(empty);
    if (!dump)
        return fail(err, errlen, "mapping: out of memory");
    size_t dl = strlen(dump);
    if (dl >= sizeof cfg->create_params) {
        free(dump);
        return fail(err, errlen, "mapping: \"create_params\" longer than %d bytes",
                    JOY_PARAMS_MAX - 1);
    }
    memcpy(cfg->create_params, dump, dl + 1);
    free(dump);
    const json_t *axes = json_object_get(root, "axes"), *buttons = json_object_get(root, "buttons");
    if ((axes && !json_is_array(axes)) || (buttons && !json_is_array(buttons)))
        return fail(err, errlen, "mapping: \"axes\" and \"buttons\" must be arrays");
    if (json_array_size(axes) > JOY_MAX_BINDINGS || json_array_size(buttons) > JOY_MAX_BINDINGS)
        return fail(err, errlen, "mapping: at most %d axes and %d buttons", JOY_MAX_BINDINGS,
                    JOY_MAX_BINDINGS);
    size_t i;
    json_t *v;
    char where[48];
    json_array_foreach(axes, i, v)
    {
        snprintf(where, sizeof where, "axes[%zu]", i);
        if (parse_axis(v, &cfg->map.axes[i], where, err, errlen))
            return -1;
        cfg->map.n_axes++;
    }
    json_array_foreach(buttons, i, v)
    {
        snprintf(where, sizeof where, "buttons[%zu]", i);
        if (parse_button(v, &cfg->map.buttons[i], where, err, errlen))
            return -1;
        cfg->map.n_buttons++;
    }
    return parse_arm(json_object_get(root, "arm"), &cfg->map, err, errlen);
}

int joy_config_parse(const char *text, joy_config *cfg, char *err, size_t errlen)
{
    json_error_t je;
    json_t *root = json_loads(text, JSON_REJECT_DUPLICATES, &je);
    if (!root)
        return fail(err, errlen, "not JSON: %s (line %d)", je.text, je.line);
    int rc = parse_root(root, cfg, err, errlen);
    json_decref(root);
    return rc;
}

int joy_config_load(const char *path, joy_config *cfg, char *err, size_t errlen)
{
    json_error_t je;
    json_t *root = json_load_file(path, JSON_REJECT_DUPLICATES, &je);
    if (!root)
        return fail(err, errlen, "%s: %s (line %d)", path, je.text, je.line);
    int rc = parse_root(root, cfg, err, errlen);
    json_decref(root);
    return rc;
}

static const fs_field *field_named(const fs_field *f, unsigned n, const char *name)
{
    for (unsigned i = 0; i < n; i++)
        if (strcmp(f[i].name, name) == 0)
            return &f[i];
    return NULL;
}

int joy_mapping_check(const joy_mapping *m, const fs_field *fields, unsigned n, char *err,
                      size_t errlen)
{
    for (unsigned i = 0; i < m->n_axes; i++) {
        const joy_axis_binding *b = &m->axes[i];
        const fs_field *f = field_named(fields, n, b->field);
        if (!f)
            return fail(err, errlen, "axes[%u]: %s has no command field \"%s\"", i, m->machine,
                        b->field);
        if (f->type != FS_FIELD_F64)
            return fail(err, errlen, "axes[%u]: \"%s\" is not a continuous field", i, b->field);
        if (b->index >= f->count)
            return fail(err, errlen, "axes[%u]: \"%s\" has %u elements, index %u", i, b->field,
                        f->count, b->index);
        for (unsigned j = 0; j < i; j++)
            if (strcmp(m->axes[j].field, b->field) == 0 && m->axes[j].index == b->index)
                return fail(err, errlen, "axes[%u] and axes[%u] both drive %s[%u]", j, i, b->field,
                            b->index);
    }
    for (unsigned i = 0; i < m->n_buttons; i++) {
        const joy_button_binding *b = &m->buttons[i];
        const fs_field *f = field_named(fields, n, b->field);
        if (!f)
            return fail(err, errlen, "buttons[%u]: %s has no command field \"%s\"", i, m->machine,
                        b->field);
        if (f->type != FS_FIELD_U32 || f->count != 1)
            return fail(err, errlen, "buttons[%u]: \"%s\" is not a counter/flag field", i,
                        b->field);
        /* Two level bindings on one flag would fight; several event buttons
         * on one counter are fine (both add). */
        for (unsigned j = 0; j < i; j++)
            if (strcmp(m->buttons[j].field, b->field) == 0 &&
                (b->kind != JOY_BTN_EVENT || m->buttons[j].kind != JOY_BTN_EVENT))
                return fail(err, errlen, "buttons[%u] and buttons[%u] both set \"%s\"", j, i,
                            b->field);
    }
    return 0;
}

void joy_apply_to_command(const joy_mapping *m, const joy_output *out, const fs_field *fields,
                          unsigned n, void *cmd)
{
    unsigned char *base = cmd;
    for (unsigned i = 0; i < m->n_axes; i++) {
        const fs_field *f = field_named(fields, n, m->axes[i].field);
        if (!f || f->type != FS_FIELD_F64 || m->axes[i].index >= f->count)
            continue;
        memcpy(base + f->offset + m->axes[i].index * sizeof(double), &out->value[i],
               sizeof(double));
    }
    for (unsigned i = 0; i < m->n_buttons; i++) {
        const fs_field *f = field_named(fields, n, m->buttons[i].field);
        if (!f || f->type != FS_FIELD_U32)
            continue;
        uint32_t u;
        memcpy(&u, base + f->offset, sizeof u);
        u = m->buttons[i].kind == JOY_BTN_EVENT ? u + out->events[i] : out->level[i];
        memcpy(base + f->offset, &u, sizeof u);
    }
}
