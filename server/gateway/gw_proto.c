/* gw_proto.c — one message in: JSON text -> checked gw_request. */
#include "gw_proto.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

static const struct {
    const char *name;
    gw_role role;
    int needs_instance;
} OPS[GW_OP_COUNT] = {
    [GW_OP_HELLO] = {"hello", GW_ROLE_NONE, 0},
    [GW_OP_PING] = {"ping", GW_ROLE_OBSERVER, 0},
    [GW_OP_LIST_SERVERS] = {"list_servers", GW_ROLE_OBSERVER, 0},
    [GW_OP_LIST_INSTANCES] = {"list_instances", GW_ROLE_OBSERVER, 0},
    [GW_OP_LIST_MODELS] = {"list_models", GW_ROLE_OBSERVER, 0},
    [GW_OP_WATCH] = {"watch", GW_ROLE_OBSERVER, 0},
    [GW_OP_CREATE] = {"create", GW_ROLE_ADMIN, 0},
    [GW_OP_DESTROY] = {"destroy", GW_ROLE_ADMIN, 1},
    [GW_OP_PAUSE] = {"pause", GW_ROLE_ADMIN, 1},
    [GW_OP_RESUME] = {"resume", GW_ROLE_ADMIN, 1},
    /* step: admin, or the operator holding the lease (lock-step controller);
     * the dispatcher checks the lease case. */
    [GW_OP_STEP] = {"step", GW_ROLE_OPERATOR, 1},
    [GW_OP_RESET] = {"reset", GW_ROLE_ADMIN, 1},
    [GW_OP_SET_RATE] = {"set_rtf", GW_ROLE_ADMIN, 1},
    [GW_OP_LOCK_STEP] = {"lockstep", GW_ROLE_ADMIN, 1},
    [GW_OP_TAKE_CONTROL] = {"take_control", GW_ROLE_OPERATOR, 1},
    [GW_OP_RELEASE_CONTROL] = {"release_control", GW_ROLE_OPERATOR, 1},
    [GW_OP_COMMAND] = {"command", GW_ROLE_OPERATOR, 1},
    [GW_OP_SUBSCRIBE] = {"subscribe", GW_ROLE_OBSERVER, 1},
    [GW_OP_UNSUBSCRIBE] = {"unsubscribe", GW_ROLE_OBSERVER, 1},
    [GW_OP_RECORD] = {"record", GW_ROLE_ADMIN, 1},
    [GW_OP_REPLAY] = {"replay", GW_ROLE_ADMIN, 0},
    [GW_OP_REPLAY_SEEK] = {"replay_seek", GW_ROLE_ADMIN, 1},
    [GW_OP_EXERCISE_START] = {"exercise_start", GW_ROLE_ADMIN, 0},
    [GW_OP_EXERCISE_STOP] = {"exercise_stop", GW_ROLE_ADMIN, 1},
    [GW_OP_EXERCISE_LIST] = {"exercise_list", GW_ROLE_ADMIN, 0},
    [GW_OP_FAULT] = {"fault", GW_ROLE_ADMIN, 1},
    [GW_OP_FREEZE] = {"freeze", GW_ROLE_ADMIN, 1},
    [GW_OP_UNFREEZE] = {"unfreeze", GW_ROLE_ADMIN, 1},
    [GW_OP_REPORT] = {"report", GW_ROLE_ADMIN, 0},
};

/* Spellings of protocol fieldsim.v1 that are still accepted and go in the
 * next protocol version (docs/protocol.md, "Deprecated spellings"). */
static const struct {
    const char *name;
    gw_op op;
} OLD_OPS[] = {
    {"set_rate", GW_OP_SET_RATE},
    {"lock_step", GW_OP_LOCK_STEP},
};

gw_op gw_op_parse(const char *name)
{
    for (int i = 0; name && i < GW_OP_COUNT; i++)
        if (strcmp(name, OPS[i].name) == 0)
            return (gw_op)i;
    for (size_t i = 0; name && i < sizeof OLD_OPS / sizeof OLD_OPS[0]; i++)
        if (strcmp(name, OLD_OPS[i].name) == 0)
            return OLD_OPS[i].op;
    return GW_OP_COUNT;
}

const char *gw_op_name(gw_op op)
{
    return op < GW_OP_COUNT ? OPS[op].name : "?";
}
gw_role gw_op_role(gw_op op)
{
    return op < GW_OP_COUNT ? OPS[op].role : GW_ROLE_ADMIN;
}

const char *gw_role_name(gw_role r)
{
    switch (r) {
    case GW_ROLE_OBSERVER:
        return "observer";
    case GW_ROLE_OPERATOR:
        return "operator";
    case GW_ROLE_ADMIN:
        return "admin";
    default:
        return "none";
    }
}

gw_role gw_role_parse(const char *s)
{
    if (!s)
        return GW_ROLE_NONE;
    if (strcmp(s, "observer") == 0)
        return GW_ROLE_OBSERVER;
    if (strcmp(s, "operator") == 0)
        return GW_ROLE_OPERATOR;
    if (strcmp(s, "admin") == 0)
        return GW_ROLE_ADMIN;
    return GW_ROLE_NONE;
}

/* Optional member helpers: absent is fine, present-but-wrong is an error. */
static int opt_string(const json_t *o, const char *key, const char **out, gw_error *err)
{
    const json_t *v = json_object_get(o, key);
    *out = NULL;
    if (!v)
        return 0;
    if (!json_is_string(v))
        return gw_fail(err, GW_E_BAD_REQUEST, "\"%s\" must be a string", key);
    *out = json_string_value(v);
    return 0;
}

static int opt_number(const json_t *o, const char *key, double lo, double hi, double *out,
                      gw_error *err)
{
    const json_t *v = json_object_get(o, key);
    if (!v)
        return 0;
    if (!json_is_number(v))
        return gw_fail(err, GW_E_BAD_REQUEST, "\"%s\" must be a number", key);
    double d = json_number_value(v);
    if (!isfinite(d) || d < lo || d > hi)
        return gw_fail(err, GW_E_BAD_REQUEST, "\"%s\" must be in [%g, %g]", key, lo, hi);
    *out = d;
    return 0;
}

/* A number under its name, or (deprecated) under its old name; both at once
 * is a mistake. */
static int new_or_old_number(const json_t *o, const char *key, const char *old, double lo,
                             double hi, double *out, gw_error *err)
{
    if (json_object_get(o, key) && json_object_get(o, old))
        return gw_fail(err, GW_E_BAD_REQUEST, "give \"%s\" only (\"%s\" is its old name)", key,
                       old);
    return json_object_get(o, key) ? opt_number(o, key, lo, hi, out, err)
                                   : opt_number(o, old, lo, hi, out, err);
}

static int opt_bool(const json_t *o, const char *key, int *out, gw_error *err)
{
    const json_t *v = json_object_get(o, key);
    if (!v)
        return 0;
    if (!json_is_boolean(v))
        return gw_fail(err, GW_E_BAD_REQUEST, "\"%s\" must be true or false", key);
    *out = json_is_true(v);
    return 0;
}

static int opt_kind(const json_t *o, const char *key, json_type type, const json_t **out,
                    gw_error *err)
{
    const json_t *v = json_object_get(o, key);
    *out = NULL;
    if (!v)
        return 0;
    if (json_typeof(v) != type)
        return gw_fail(err, GW_E_BAD_REQUEST, "\"%s\" must be an %s", key,
                       type == JSON_OBJECT ? "object" : "array");
    *out = v;
    return 0;
}

/* A canonical decimal id 1..2^64-1, or 0: a string that names no instance
 * (it is then "not found", as an unknown number is). */
static gw_iid id_number(const char *s)
{
    if (!*s || *s == '0' || strlen(s) > 20)
        return 0;
    gw_iid v = 0;
    for (const char *p = s; *p; p++) {
        if (*p < '0' || *p > '9')
            return 0;
        unsigned d = (unsigned)(*p - '0');
        if (v > (UINT64_MAX - d) / 10)
            return 0;
        v = v * 10 + d;
    }
    return v;
}

static int parse_instance(const json_t *o, char out[GW_ID_MAX], gw_iid *iid, gw_error *err)
{
    const json_t *v = json_object_get(o, "instance");
    if (!v)
        return gw_fail(err, GW_E_BAD_REQUEST, "\"instance\" is missing");
    if (json_is_string(v)) {
        size_t n = json_string_length(v);
        if (n == 0 || n >= GW_ID_MAX || memchr(json_string_value(v), 0, n))
            return gw_fail(err, GW_E_BAD_REQUEST, "\"instance\" must be 1..%d characters",
                           GW_ID_MAX - 1);
        memcpy(out, json_string_value(v), n + 1);
        *iid = id_number(out);
        return 0;
    }
    if (json_is_integer(v) && json_integer_value(v) > 0) {
        snprintf(out, GW_ID_MAX, "%lld", (long long)json_integer_value(v));
        *iid = (gw_iid)json_integer_value(v);
        return 0;
    }
    return gw_fail(err, GW_E_BAD_REQUEST, "\"instance\" must be a string (or a positive integer)");
}

/* The create options; anything else is a typo. Checked and typed here, so
 * no backend reads JSON options. */
static int parse_options(const json_t *opt, gw_create_opts *o, gw_error *err)
{
    static const char *const known[] = {"dt",       "rtf",    "publish_hz",        "paused",
                                        "lockstep", "server", "lockstep_timeout_s"};
    memset(o, 0, sizeof *o);
    const char *key;
    json_t *v;
    json_object_foreach((json_t *)opt, key, v)
    {
        int ok = 0;
        for (size_t i = 0; i < sizeof known / sizeof known[0]; i++)
            ok |= strcmp(key, known[i]) == 0;
        if (!ok)
            return gw_fail(err, GW_E_BAD_REQUEST, "unknown create option \"%.40s\"", key);
        if (strcmp(key, "server") == 0) {
            if (!json_is_string(v))
                return gw_fail(err, GW_E_BAD_REQUEST, "create option \"server\" must be a string");
            /* "local" (this gateway's engine) or a DDS server id. */
            const char *name = json_string_value(v);
            gw_iid sid = strcmp(name, "local") == 0 ? 0 : id_number(name);
            if (strcmp(name, "local") != 0 && (sid == 0 || sid > UINT32_MAX))
                return gw_fail(err, GW_E_NOT_FOUND, "no server \"%.40s\"", name);
            o->has_server = 1;
            o->server_id = (uint32_t)sid;
            continue;
        }
        int is_bool = strcmp(key, "paused") == 0 || strcmp(key, "lockstep") == 0;
        if (is_bool ? !json_is_boolean(v) : !json_is_number(v))
            return gw_fail(err, GW_E_BAD_REQUEST, "create option \"%s\" must be a %s", key,
                           is_bool ? "boolean" : "number");
        o->has_dt |= strcmp(key, "dt") == 0;
        o->has_rtf |= strcmp(key, "rtf") == 0;
        o->has_publish_hz |= strcmp(key, "publish_hz") == 0;
        o->has_lockstep_timeout |= strcmp(key, "lockstep_timeout_s") == 0;
    }
    return gw_create_options(opt, &o->engine, err);
}

static double opt_num(const json_t *o, const char *k, double dflt)
{
    const json_t *v = json_object_get(o, k);
    return json_is_number(v) ? json_number_value(v) : dflt;
}

int gw_create_options(const json_t *options, fs_instance_options *o, gw_error *err)
{
    fs_instance_options_default(o);
    o->dt = opt_num(options, "dt", o->dt);
    o->rtf = opt_num(options, "rtf", o->rtf);
    o->publish_hz = opt_num(options, "publish_hz", o->publish_hz);
    o->lockstep_timeout_s = opt_num(options, "lockstep_timeout_s", o->lockstep_timeout_s);
    o->start_paused = json_is_true(json_object_get(options, "paused"));
    o->lockstep = json_is_true(json_object_get(options, "lockstep"));
    char why[120];
    if (fs_instance_options_check(o, why, sizeof why) != FS_OK)
        return gw_fail(err, GW_E_BAD_REQUEST, "create options: %s", why);
    return 0;
}

/* A recording's file name from the network: a plain name ending in .mcap,
 * never a path (the server writes only into its recording directory). */
static int check_file_name(const char *name, gw_error *err)
{
    size_t n = strlen(name);
    if (n < 6 || n > 100 || strcmp(name + n - 5, ".mcap") != 0 || name[0] == '.')
        return gw_fail(err, GW_E_BAD_REQUEST, "\"name\" must be a file name ending in .mcap");
    for (const char *p = name; *p; p++)
        if (!((*p >= 'a' && *p <= 'z') || (*p >= 'A' && *p <= 'Z') || (*p >= '0' && *p <= '9') ||
              *p == '-' || *p == '_' || *p == '.'))
            return gw_fail(err, GW_E_BAD_REQUEST,
                           "\"name\" may hold only letters, digits, '-', '_' and '.'");
    return 0;
}

/* A station's name (hello, exercise_start): what an instructor calls a
 * trainee's seat, 1..63 letters, digits, '-', '_', '.'. */
static int opt_station(const json_t *o, const char **out, gw_error *err)
{
    if (opt_string(o, "station", out, err))
        return -1;
    if (!*out)
        return 0;
    size_t n = strlen(*out);
    if (n == 0 || n > 63)
        return gw_fail(err, GW_E_BAD_REQUEST, "\"station\" must be 1..63 characters");
    for (const char *p = *out; *p; p++)
        if (!((*p >= 'a' && *p <= 'z') || (*p >= 'A' && *p <= 'Z') || (*p >= '0' && *p <= '9') ||
              *p == '-' || *p == '_' || *p == '.'))
            return gw_fail(err, GW_E_BAD_REQUEST,
                           "\"station\" may hold only letters, digits, '-', '_' and '.'");
    return 0;
}

static int parse_body(const json_t *o, gw_request *r, gw_error *err)
{
    switch (r->op) {
    case GW_OP_HELLO:
        if (opt_string(o, "token", &r->token, err) || opt_string(o, "session", &r->session, err))
            return -1;
        return opt_station(o, &r->station, err);
    case GW_OP_EXERCISE_START:
        r->exercise = json_object_get(o, "exercise");
        if (!r->exercise)
            return gw_fail(err, GW_E_BAD_REQUEST, "\"exercise\" is missing");
        if (!json_is_string(r->exercise) && !json_is_object(r->exercise))
            return gw_fail(err, GW_E_BAD_REQUEST,
                           "\"exercise\" must be a name (string) or an exercise (object)");
        return opt_station(o, &r->station, err);
    case GW_OP_PING:
        return opt_number(o, "t", -1e300, 1e300, &r->t, err);
    case GW_OP_WATCH:
        r->on = 1;
        return opt_bool(o, "on", &r->on, err);
    case GW_OP_CREATE:
        if (opt_string(o, "model", &r->model, err))
            return -1;
        if (!r->model)
            return gw_fail(err, GW_E_BAD_REQUEST, "\"model\" is missing");
        if (opt_kind(o, "params", JSON_OBJECT, &r->params, err) ||
            opt_kind(o, "options", JSON_OBJECT, &r->options, err))
            return -1;
        return parse_options(r->options, &r->copts, err);
    case GW_OP_STEP: {
        double n = 1;
        if (opt_number(o, "n", 1, 1e9, &n, err))
            return -1;
        if (n != floor(n))
            return gw_fail(err, GW_E_BAD_REQUEST, "\"n\" must be an integer");
        r->n = (uint32_t)n;
        return 0;
    }
    case GW_OP_SET_RATE:
        if (!json_object_get(o, "rtf") && !json_object_get(o, "rate"))
            return gw_fail(err, GW_E_BAD_REQUEST, "\"rtf\" is missing");
        return new_or_old_number(o, "rtf", "rate", 0, 1e6, &r->rtf, err);
    case GW_OP_LOCK_STEP:
        if (!json_object_get(o, "on"))
            return gw_fail(err, GW_E_BAD_REQUEST, "\"on\" is missing");
        return opt_bool(o, "on", &r->on, err) ||
               opt_number(o, "timeout", 0, 3600, &r->timeout, err);
    case GW_OP_TAKE_CONTROL:
        return opt_bool(o, "force", &r->force, err);
    case GW_OP_COMMAND: {
        double seq = -1;
        if (opt_number(o, "seq", 1, 9007199254740991.0, &seq, err))
            return -1;
        if (seq < 1 || seq != floor(seq))
            return gw_fail(err, GW_E_BAD_REQUEST, "\"seq\" must be a positive integer");
        r->seq = (uint64_t)seq;
        return opt_kind(o, "fields", JSON_OBJECT, &r->fields, err) ||
               opt_kind(o, "events", JSON_ARRAY, &r->events, err);
    }
    case GW_OP_REPLAY: {
        double source = 0;
        r->rtf = 1;
        if (opt_string(o, "name", &r->name, err) ||
            opt_number(o, "source", 0, 4294967295.0, &source, err) ||
            opt_number(o, "rtf", 0, 1e6, &r->rtf, err))
            return -1;
        if (!r->name)
            return gw_fail(err, GW_E_BAD_REQUEST, "\"name\" (a recording's file name) is missing");
        if (source != floor(source))
            return gw_fail(err, GW_E_BAD_REQUEST, "\"source\" must be an instance id");
        r->source = (uint32_t)source;
        return check_file_name(r->name, err);
    }
    case GW_OP_REPLAY_SEEK: {
        double step = -1;
        if (opt_number(o, "step", 0, 9007199254740991.0, &step, err))
            return -1;
        if (step < 0 || step != floor(step))
            return gw_fail(err, GW_E_BAD_REQUEST, "\"step\" must be a step number");
        r->step = (uint64_t)step;
        return 0;
    }
    case GW_OP_FAULT:
        if (opt_string(o, "fault", &r->fault, err) || opt_string(o, "target", &r->target, err) ||
            opt_string(o, "action", &r->action, err) ||
            opt_number(o, "value", -1e300, 1e300, &r->value, err))
            return -1;
        if (!r->fault || !r->target)
            return gw_fail(err, GW_E_BAD_REQUEST, "\"fault\" and \"target\" are needed");
        if (r->action && strcmp(r->action, "inject") != 0 && strcmp(r->action, "clear") != 0)
            return gw_fail(err, GW_E_BAD_REQUEST, "\"action\" must be \"inject\" or \"clear\"");
        return 0;
    case GW_OP_REPORT:
        if (opt_string(o, "name", &r->name, err))
            return -1;
        if (!r->name)
            return gw_fail(err, GW_E_BAD_REQUEST, "\"name\" (a recording's file name) is missing");
        return check_file_name(r->name, err);
    case GW_OP_RECORD:
        r->state_hz = -1;
        if (opt_string(o, "action", &r->action, err) || opt_string(o, "name", &r->name, err) ||
            opt_number(o, "state_hz", 0, 1e6, &r->state_hz, err))
            return -1;
        if (!r->action || (strcmp(r->action, "start") != 0 && strcmp(r->action, "stop") != 0))
            return gw_fail(err, GW_E_BAD_REQUEST, "\"action\" must be \"start\" or \"stop\"");
        return r->name ? check_file_name(r->name, err) : 0;
    case GW_OP_SUBSCRIBE:
        r->rate_hz = 30; /* DEFAULT [P]: enough for a smooth drawing */
        return new_or_old_number(o, "rate_hz", "rate", 0, 1e6, &r->rate_hz, err) ||
               opt_kind(o, "fields", JSON_ARRAY, &r->fields, err);
    default:
        return 0;
    }
}

int gw_request_parse(const char *text, size_t len, gw_request *r, gw_error *err)
{
    memset(r, 0, sizeof *r);
    json_error_t jerr;
    /* JSON_REJECT_DUPLICATES: "op" twice is ambiguous, so refuse it. */
    r->root = json_loadb(text, len, JSON_REJECT_DUPLICATES, &jerr);
    if (!r->root)
        return gw_fail(err, GW_E_BAD_JSON, "not JSON: %.100s (at %d)", jerr.text, jerr.position);
    if (!json_is_object(r->root))
        return gw_fail(err, GW_E_BAD_JSON, "a message must be a JSON object");
    const json_t *id = json_object_get(r->root, "id");
    if (id) {
        if (!(json_is_string(id) && json_string_length(id) <= 64) && !json_is_integer(id))
            return gw_fail(err, GW_E_BAD_REQUEST, "\"id\" must be an integer or a short string");
        r->id = id;
    }
    const json_t *op = json_object_get(r->root, "op");
    if (!op)
        return gw_fail(err, GW_E_BAD_REQUEST, "\"op\" is missing");
    if (!json_is_string(op))
        return gw_fail(err, GW_E_BAD_REQUEST, "\"op\" must be a string");
    int found = (int)gw_op_parse(json_string_value(op));
    if (found == GW_OP_COUNT)
        return gw_fail(err, GW_E_UNKNOWN_OP, "unknown op \"%.40s\"", json_string_value(op));
    r->op = (gw_op)found;
    if (OPS[found].needs_instance && parse_instance(r->root, r->instance, &r->iid, err))
        return -1;
    return parse_body(r->root, r, err);
}

void gw_request_free(gw_request *r)
{
    json_decref(r->root);
    r->root = NULL;
}
