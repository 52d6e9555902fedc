/* gw_config.c — "gateway" config section -> gw_config. */
#include "gw_config.h"

#include "fs_paths.h"

#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

static int fail(char *err, size_t errlen, const char *what)
{
    snprintf(err, errlen, "gateway config: %s", what);
    return -1;
}

static int get_string(const json_t *o, const char *key, char *out, size_t cap, char *err,
                      size_t errlen)
{
    const json_t *v = json_object_get(o, key);
    if (!v)
        return 0;
    if (!json_is_string(v) || json_string_length(v) >= cap) {
        char m[96];
        snprintf(m, sizeof m, "\"%s\" must be a string shorter than %zu", key, cap);
        return fail(err, errlen, m);
    }
    memcpy(out, json_string_value(v), json_string_length(v) + 1);
    return 0;
}

static int get_number(const json_t *o, const char *key, double lo, double hi, double *out,
                      char *err, size_t errlen)
{
    const json_t *v = json_object_get(o, key);
    if (!v)
        return 0;
    if (!json_is_number(v) || !(json_number_value(v) >= lo && json_number_value(v) <= hi)) {
        char m[96];
        snprintf(m, sizeof m, "\"%s\" must be a number in [%g, %g]", key, lo, hi);
        return fail(err, errlen, m);
    }
    *out = json_number_value(v);
    return 0;
}

int gw_is_loopback(const char *a)
{
    return strncmp(a, "127.", 4) == 0 || strcmp(a, "::1") == 0 || strcmp(a, "localhost") == 0;
}

static int parse_tokens(const json_t *arr, gw_config *c, char *err, size_t errlen)
{
    if (!json_is_array(arr))
        return fail(err, errlen, "\"tokens\" must be an array");
    size_t i;
    json_t *t;
    json_array_foreach(arr, i, t)
    {
        if (c->n_tokens == GW_MAX_TOKENS)
            return fail(err, errlen, "too many tokens");
        gw_token *k = &c->tokens[c->n_tokens];
        memset(k, 0, sizeof *k);
        char role[16] = "";
        if (!json_is_object(t) || get_string(t, "token", k->token, sizeof k->token, err, errlen) ||
            get_string(t, "name", k->name, sizeof k->name, err, errlen) ||
            get_string(t, "role", role, sizeof role, err, errlen))
            return err[0] ? -1 : fail(err, errlen, "a token must be an object");
        k->role = gw_role_parse(role);
        if (!k->token[0] || k->role == GW_ROLE_NONE)
            return fail(err, errlen,
                        "each token needs \"token\" and a role "
                        "(observer, operator, admin)");
        if (!k->name[0])
            snprintf(k->name, sizeof k->name, "token-%zu", i);
        c->n_tokens++;
    }
    return 0;
}

/* The station's directory: an absolute web_root as given; a relative one
 * (or none: "web") inside fieldsim's data dir (fs_paths.h), never the
 * working directory. Left empty when no data dir exists (every file then
 * answers 404). */
static int resolve_web_root(char *root, size_t cap)
{
    if (root[0] == '/')
        return 0;
    char rel[256], path[PATH_MAX];
    snprintf(rel, sizeof rel, "%s", root[0] ? root : "web");
    if (fs_paths_data(rel, path, sizeof path)) {
        root[0] = 0;
        return 0;
    }
    return snprintf(root, cap, "%s", path) >= (int)cap ? -1 : 0;
}

int gw_config_parse(const json_t *cfg, gw_config *c, char *err, size_t errlen)
{
    memset(c, 0, sizeof *c);
    err[0] = 0;
    c->port = 8080;
    strcpy(c->bind, "127.0.0.1");
    c->web_root[0] = 0; /* resolved below: the data dir's web/ */
    c->session_grace_s = 10;
    c->ping_s = 10;
    c->hangup_s = 30;
    c->max_message_bytes = 65536;
    c->rate_per_s = 200; /* DEFAULT [P]: 4x a 50 Hz joystick plus requests */
    c->burst = 400;
    c->send_queue_bytes = 1u << 20;
    /* DEFAULT [P]: small kernel buffers keep a slow client's backlog short, so
     * latest-wins coalescing (not the kernel) decides what it gets. */
    c->socket_send_buffer = 65536;
    c->max_clients = 2048;
    c->max_subscriptions = 64;
    c->max_rate_hz = 1000;
    /* The operator mapping files, found beside the program (fs_paths.h);
     * empty when there are none, and GET /mappings/ then answers 404. */
    if (fs_paths_data("config", c->mappings_dir, sizeof c->mappings_dir) != 0)
        c->mappings_dir[0] = '\0';
    if (!cfg)
        goto done;
    if (!json_is_object(cfg))
        return fail(err, errlen, "must be an object");
    static const char *const known[] = {"port",     "bind",     "tokens",          "origins",
                                        "tls",      "web_root", "session_grace_s", "ping_s",
                                        "hangup_s", "limits",   "mappings_dir"};
    const char *key;
    json_t *v;
    json_object_foreach((json_t *)cfg, key, v)
    {
        int ok = 0;
        for (size_t i = 0; i < sizeof known / sizeof known[0]; i++)
            ok |= strcmp(key, known[i]) == 0;
        if (!ok) {
            char m[96];
            snprintf(m, sizeof m, "unknown key \"%.40s\"", key);
            return fail(err, errlen, m);
        }
    }
    double d = c->port;
    if (get_number(cfg, "port", 0, 65535, &d, err, errlen))
        return -1;
    c->port = (int)d;
    if (get_string(cfg, "bind", c->bind, sizeof c->bind, err, errlen) ||
        get_string(cfg, "web_root", c->web_root, sizeof c->web_root, err, errlen) ||
        get_string(cfg, "mappings_dir", c->mappings_dir, sizeof c->mappings_dir, err, errlen) ||
        get_number(cfg, "session_grace_s", 0, 3600, &c->session_grace_s, err, errlen))
        return -1;
    d = c->ping_s;
    if (get_number(cfg, "ping_s", 1, 3600, &d, err, errlen))
        return -1;
    c->ping_s = (unsigned)d;
    d = c->hangup_s;
    if (get_number(cfg, "hangup_s", 2, 7200, &d, err, errlen))
        return -1;
    c->hangup_s = (unsigned)d;
    if ((v = json_object_get(cfg, "tokens")) && parse_tokens(v, c, err, errlen))
        return -1;
    if ((v = json_object_get(cfg, "origins"))) {
        if (!json_is_array(v))
            return fail(err, errlen, "\"origins\" must be an array of strings");
        size_t i;
        json_t *o;
        json_array_foreach(v, i, o)
        {
            if (!json_is_string(o) || json_string_length(o) >= sizeof c->origins[0] ||
                c->n_origins == GW_MAX_ORIGINS)
                return fail(err, errlen, "\"origins\" must be up to 32 short strings");
            if (strcmp(json_string_value(o), "*") == 0)
                c->any_origin = 1;
            else
                strcpy(c->origins[c->n_origins++], json_string_value(o));
        }
    }
    if ((v = json_object_get(cfg, "tls"))) {
        if (!json_is_object(v) ||
            get_string(v, "cert", c->tls_cert, sizeof c->tls_cert, err, errlen) ||
            get_string(v, "key", c->tls_key, sizeof c->tls_key, err, errlen))
            return err[0] ? -1 : fail(err, errlen, "\"tls\" must be {\"cert\", \"key\"}");
        if (!c->tls_cert[0] || !c->tls_key[0])
            return fail(err, errlen, "\"tls\" needs both \"cert\" and \"key\"");
    }
    if ((v = json_object_get(cfg, "limits"))) {
        if (!json_is_object(v))
            return fail(err, errlen, "\"limits\" must be an object");
        double mm = (double)c->max_message_bytes, sq = (double)c->send_queue_bytes;
        double mc = c->max_clients, ms = c->max_subscriptions, sb = c->socket_send_buffer;
        if (get_number(v, "max_message_bytes", 256, 16 << 20, &mm, err, errlen) ||
            get_number(v, "rate_per_s", 1, 1e6, &c->rate_per_s, err, errlen) ||
            get_number(v, "burst", 1, 1e6, &c->burst, err, errlen) ||
            get_number(v, "send_queue_bytes", 4096, 1 << 30, &sq, err, errlen) ||
            get_number(v, "max_clients", 1, 100000, &mc, err, errlen) ||
            get_number(v, "max_subscriptions", 1, 10000, &ms, err, errlen) ||
            get_number(v, "max_rate_hz", 1, 100000, &c->max_rate_hz, err, errlen) ||
            get_number(v, "socket_send_buffer", 4096, 64 << 20, &sb, err, errlen))
            return -1;
        c->max_message_bytes = (size_t)mm;
        c->send_queue_bytes = (size_t)sq;
        c->max_clients = (unsigned)mc;
        c->max_subscriptions = (unsigned)ms;
        c->socket_send_buffer = (int)sb;
    }
done:
    if (resolve_web_root(c->web_root, sizeof c->web_root))
        return fail(err, errlen, "\"web_root\" too long");
    if (c->n_tokens == 0) {
        if (!gw_is_loopback(c->bind))
            return fail(err, errlen, "binding a non-loopback address needs \"tokens\"");
        c->local_mode = 1;
    }
    return 0;
}
