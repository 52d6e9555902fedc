/* config.c — parse and validate config/fieldsimd.json (schema in config.h). */
#include "config.h"
#include "engine.h"

#include <stdio.h>
#include <string.h>
#include <math.h>
#include <errno.h>
#include <stdlib.h>

/* Reject any key of obj not in the NULL-terminated list. */
static int only_keys(const json_t *obj, const char *where, const char *const *keys, char *err,
                     size_t errlen)
{
    const char *key;
    json_t *val;
    json_object_foreach((json_t *)obj, key, val)
    {
        int ok = 0;
        for (const char *const *k = keys; *k; k++)
            if (strcmp(*k, key) == 0)
                ok = 1;
        if (!ok) {
            snprintf(err, errlen, "%s: unknown key \"%s\"", where, key);
            return -1;
        }
    }
    return 0;
}

/* Read an optional number in [lo, hi]; leaves *out alone when absent. */
static int get_num(const json_t *obj, const char *where, const char *key, double lo, double hi,
                   double *out, char *err, size_t errlen)
{
    const json_t *v = json_object_get(obj, key);
    if (!v)
        return 0;
    if (!json_is_number(v)) {
        snprintf(err, errlen, "%s.%s: expected a number", where, key);
        return -1;
    }
    double x = json_number_value(v);
    if (!isfinite(x) || x < lo || x > hi) {
        snprintf(err, errlen, "%s.%s: %g is outside [%g, %g]", where, key, x, lo, hi);
        return -1;
    }
    *out = x;
    return 0;
}

static int get_uint(const json_t *obj, const char *where, const char *key, double hi,
                    unsigned long long *out, char *err, size_t errlen)
{
    const json_t *v = json_object_get(obj, key);
    if (!v)
        return 0;
    if (!json_is_integer(v) || json_integer_value(v) < 0 || (double)json_integer_value(v) > hi) {
        snprintf(err, errlen, "%s.%s: expected an integer in [0, %.0f]", where, key, hi);
        return -1;
    }
    *out = (unsigned long long)json_integer_value(v);
    return 0;
}

static int get_bool(const json_t *obj, const char *where, const char *key, bool *out, char *err,
                    size_t errlen)
{
    const json_t *v = json_object_get(obj, key);
    if (!v)
        return 0;
    if (!json_is_boolean(v)) {
        snprintf(err, errlen, "%s.%s: expected true or false", where, key);
        return -1;
    }
    *out = json_is_true(v);
    return 0;
}

/* An object member that must be an object when present. */
static int get_obj(const json_t *root, const char *key, const json_t **out, char *err,
                   size_t errlen)
{
    *out = json_object_get(root, key);
    if (*out && !json_is_object(*out)) {
        snprintf(err, errlen, "%s: expected an object", key);
        return -1;
    }
    return 0;
}

static int parse_server(fs_config *c, const json_t *o, char *err, size_t errlen)
{
    static const char *const keys[] = {"id",          "workers",     "max_instances",
                                       "rt_priority", "pin_workers", NULL};
    unsigned long long id = 0, workers = 0, maxi = c->max_instances, rt = 0;
    if (only_keys(o, "server", keys, err, errlen) ||
        get_uint(o, "server", "id", 4294967295.0, &id, err, errlen) ||
        get_uint(o, "server", "workers", 256, &workers, err, errlen) ||
        get_uint(o, "server", "max_instances", 1000000, &maxi, err, errlen) ||
        get_uint(o, "server", "rt_priority", 99, &rt, err, errlen) ||
        get_bool(o, "server", "pin_workers", &c->pin_workers, err, errlen))
        return -1;
    c->rt_priority = (int)rt;
    c->server_id = (uint32_t)id;
    c->workers = (unsigned)workers;
    c->max_instances = (unsigned)maxi;
    return 0;
}

/* dt, rtf (the real-time factor) and publish_hz of the defaults or of a boot
 * entry, checked by the rule every create path shares
 * (fs_instance_options_check); absent keys keep *dt, *rate, *pub. "rate" is
 * the old spelling of "rtf" (accepted, not both; docs/protocol.md,
 * "Deprecated spellings"). */
static int parse_timing(const json_t *o, const char *where, double *dt, double *rate, double *pub,
                        char *err, size_t errlen)
{
    if (json_object_get(o, "rtf") && json_object_get(o, "rate")) {
        snprintf(err, errlen, "%s: give \"rtf\" only (\"rate\" is its old name)", where);
        return -1;
    }
    const char *rtf_key = json_object_get(o, "rate") ? "rate" : "rtf";
    if (get_num(o, where, "dt", -HUGE_VAL, HUGE_VAL, dt, err, errlen) ||
        get_num(o, where, rtf_key, -HUGE_VAL, HUGE_VAL, rate, err, errlen) ||
        get_num(o, where, "publish_hz", -HUGE_VAL, HUGE_VAL, pub, err, errlen))
        return -1;
    fs_instance_options opt;
    fs_instance_options_default(&opt);
    if (json_object_get(o, "dt"))
        opt.dt = *dt;
    if (json_object_get(o, rtf_key))
        opt.rtf = *rate;
    if (json_object_get(o, "publish_hz"))
        opt.publish_hz = *pub;
    char why[120];
    if (fs_instance_options_check(&opt, why, sizeof why) != FS_OK) {
        snprintf(err, errlen, "%s: %s", where, why);
        return -1;
    }
    return 0;
}

static int parse_record(fs_config *c, const json_t *o, char *err, size_t errlen)
{
    static const char *const keys[] = {"enabled",     "dir",      "all", "state_hz",
                                       "queue_bytes", "compress", NULL};
    unsigned long long queue = c->record_queue_bytes;
    if (only_keys(o, "record", keys, err, errlen) ||
        get_bool(o, "record", "enabled", &c->record_enabled, err, errlen) ||
        get_bool(o, "record", "all", &c->record_all, err, errlen) ||
        get_num(o, "record", "state_hz", 0.0, 1e6, &c->record_state_hz, err, errlen) ||
        get_uint(o, "record", "queue_bytes", 1073741824.0, &queue, err, errlen) ||
        get_bool(o, "record", "compress", &c->record_compress, err, errlen))
        return -1;
    c->record_queue_bytes = (size_t)queue;
    const json_t *dir = json_object_get(o, "dir");
    if (dir &&
        (!json_is_string(dir) || json_string_length(dir) == 0 || json_string_length(dir) > 300)) {
        snprintf(err, errlen, "record.dir: expected a directory name (1..300 characters)");
        return -1;
    }
    c->record_dir = dir ? json_string_value(dir) : ".";
    return 0;
}

static int parse_dds(fs_config *c, const json_t *o, char *err, size_t errlen)
{
    static const char *const keys[] = {
        "enabled", "domain", "accept_any_create", "directory_period_s", "rt_priority", NULL};
    unsigned long long dom = (unsigned long long)c->dds_domain, rt = 0;
    if (only_keys(o, "dds", keys, err, errlen) ||
        get_bool(o, "dds", "enabled", &c->dds_enabled, err, errlen) ||
        get_uint(o, "dds", "domain", 230, &dom, err, errlen) ||
        get_bool(o, "dds", "accept_any_create", &c->accept_any_create, err, errlen) ||
        get_num(o, "dds", "directory_period_s", 0.05, 60.0, &c->directory_period_s, err, errlen) ||
        get_uint(o, "dds", "rt_priority", 99, &rt, err, errlen))
        return -1;
    c->dds_domain = (int)dom;
    c->dds_rt_priority = (int)rt;
    return 0;
}

static int parse_boot(fs_config *c, const json_t *arr, char *err, size_t errlen)
{
    static const char *const keys[] = {"machine", "count", "overrides",  "dt",
                                       "rtf",     "rate",  "publish_hz", NULL};
    if (!json_is_array(arr)) {
        snprintf(err, errlen, "instances: expected an array");
        return -1;
    }
    if (json_array_size(arr) > FS_CONFIG_MAX_BOOT) {
        snprintf(err, errlen, "instances: at most %d entries", FS_CONFIG_MAX_BOOT);
        return -1;
    }
    size_t i;
    json_t *e;
    json_array_foreach(arr, i, e)
    {
        char where[32];
        snprintf(where, sizeof where, "instances[%zu]", i);
        if (!json_is_object(e)) {
            snprintf(err, errlen, "%s: expected an object", where);
            return -1;
        }
        fs_config_boot *b = &c->boot[c->n_boot];
        unsigned long long count = 1;
        b->dt = b->rate = b->publish_hz = -1.0;
        const json_t *m = json_object_get(e, "machine");
        if (only_keys(e, where, keys, err, errlen) ||
            get_uint(e, where, "count", 100000, &count, err, errlen) ||
            parse_timing(e, where, &b->dt, &b->rate, &b->publish_hz, err, errlen))
            return -1;
        if (!json_is_string(m)) {
            snprintf(err, errlen, "%s.machine: expected \"forwarder\" or \"shovel\"", where);
            return -1;
        }
        b->machine = json_string_value(m);
        b->count = (unsigned)count;
        b->overrides = json_object_get(e, "overrides");
        if (b->overrides && !json_is_object(b->overrides)) {
            snprintf(err, errlen, "%s.overrides: expected an object", where);
            return -1;
        }
        c->n_boot++;
    }
    return 0;
}

int fs_config_parse(fs_config *cfg, const char *text, const char *source, char *err, size_t errlen)
{
    static const char *const keys[] = {"server",  "defaults", "dds",     "instances",
                                       "gateway", "record",   "comment", NULL};
    memset(cfg, 0, sizeof *cfg);
    cfg->max_instances = 4096;
    cfg->dt = 0.001;
    cfg->rate = 1.0;
    cfg->publish_hz = 50.0;
    cfg->dds_enabled = true;
    cfg->accept_any_create = true;
    cfg->directory_period_s = 1.0;
    cfg->record_enabled = true;
    cfg->record_dir = ".";
    cfg->record_state_hz = 50.0;
    cfg->record_compress = true;

    json_error_t je;
    json_t *root = json_loads(text, JSON_REJECT_DUPLICATES, &je);
    if (!root) {
        snprintf(err, errlen, "%s:%d:%d: %s", source, je.line, je.column, je.text);
        return -1;
    }
    cfg->root = root;
    char sub[200] = "";
    const json_t *server, *defaults, *dds, *record;
    if (!json_is_object(root)) {
        snprintf(sub, sizeof sub, "top level: expected an object");
        goto fail;
    }
    if (only_keys(root, "top level", keys, sub, sizeof sub) ||
        get_obj(root, "server", &server, sub, sizeof sub) ||
        get_obj(root, "defaults", &defaults, sub, sizeof sub) ||
        get_obj(root, "dds", &dds, sub, sizeof sub) ||
        get_obj(root, "gateway", &cfg->gateway, sub, sizeof sub) ||
        get_obj(root, "record", &record, sub, sizeof sub))
        goto fail;
    if (record && parse_record(cfg, record, sub, sizeof sub))
        goto fail;
    if (server && parse_server(cfg, server, sub, sizeof sub))
        goto fail;
    if (defaults) {
        static const char *const dkeys[] = {"dt", "rtf", "rate", "publish_hz", NULL};
        if (only_keys(defaults, "defaults", dkeys, sub, sizeof sub) ||
            parse_timing(defaults, "defaults", &cfg->dt, &cfg->rate, &cfg->publish_hz, sub,
                         sizeof sub))
            goto fail;
    }
    if (dds && parse_dds(cfg, dds, sub, sizeof sub))
        goto fail;
    const json_t *boot = json_object_get(root, "instances");
    if (boot && parse_boot(cfg, boot, sub, sizeof sub))
        goto fail;
    return 0;
fail:
    snprintf(err, errlen, "%s: %s", source, sub);
    fs_config_free(cfg);
    return -1;
}

int fs_config_load(fs_config *cfg, const char *path, char *err, size_t errlen)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        snprintf(err, errlen, "%s: cannot open: %s", path, strerror(errno));
        return -1;
    }
    char *buf = NULL;
    size_t len = 0, cap = 0;
    for (;;) {
        if (len + 4096 + 1 > cap) {
            cap = cap ? 2 * cap : 8192;
            if (cap > (16u << 20)) {
                free(buf);
                fclose(f);
                snprintf(err, errlen, "%s: larger than 16 MB", path);
                return -1;
            }
            char *nb = realloc(buf, cap);
            if (!nb) {
                free(buf);
                fclose(f);
                snprintf(err, errlen, "%s: out of memory", path);
                return -1;
            }
            buf = nb;
        }
        size_t n = fread(buf + len, 1, 4096, f);
        len += n;
        if (n < 4096)
            break;
    }
    fclose(f);
    buf[len] = '\0';
    int rc = fs_config_parse(cfg, buf, path, err, errlen);
    free(buf);
    return rc;
}

void fs_config_free(fs_config *cfg)
{
    if (cfg->root)
        json_decref(cfg->root);
    memset(cfg, 0, sizeof *cfg);
}
