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

int gw_token_is_example(const char *t)
{
    /* Every token a document or a shipped file of this repository shows, and
     * the placeholder prefixes they use. */
    static const char *const exact[] = {"s3cret", "secret", "token", "password", "admin"};
    static const char *const prefix[] = {"example-", "change-me", "changeme", "replace-me"};
    for (size_t i = 0; i < sizeof exact / sizeof exact[0]; i++)
        if (strcmp(t, exact[i]) == 0)
            return 1;
    for (size_t i = 0; i < sizeof prefix / sizeof prefix[0]; i++)
        if (strncmp(t, prefix[i], strlen(prefix[i])) == 0)
            return 1;
    return 0;
}

/* Messages about tokens name the token's "name" or index, never its text. */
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
        char role[16] = "", m[128];
        if (!json_is_object(t))
            return fail(err, errlen, "a token must be an object");
        const char *key;
        json_t *v;
        json_object_foreach(t, key, v)
        {
            if (strcmp(key, "token") && strcmp(key, "name") && strcmp(key, "role")) {
                snprintf(m, sizeof m, "token %zu: unknown key (only token, role, name)", i);
                return fail(err, errlen, m);
            }
        }
        v = json_object_get(t, "token");
        if (!json_is_string(v) || json_string_length(v) == 0 ||
            json_string_length(v) >= sizeof k->token ||
            memchr(json_string_value(v), 0, json_string_length(v))) {
            snprintf(m, sizeof m, "token %zu: \"token\" must be a string of 1..%zu bytes", i,
                     sizeof k->token - 1);
            return fail(err, errlen, m);
        }
        memcpy(k->token, json_string_value(v), json_string_length(v) + 1);
        if (get_string(t, "name", k->name, sizeof k->name, err, errlen) ||
            get_string(t, "role", role, sizeof role, err, errlen))
            return -1;
        k->role = gw_role_parse(role);
        if (k->role == GW_ROLE_NONE) {
            snprintf(m, sizeof m, "token %zu: \"role\" must be observer, operator or admin", i);
            return fail(err, errlen, m);
        }
        if (!k->name[0])
            snprintf(k->name, sizeof k->name, "token-%zu", i);
        for (unsigned j = 0; j < c->n_tokens; j++)
            if (strcmp(c->tokens[j].token, k->token) == 0) {
                snprintf(m, sizeof m, "tokens \"%.40s\" and \"%.40s\" are the same",
                         c->tokens[j].name, k->name);
                return fail(err, errlen, m);
            }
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

/* The tokens from a file of their own (a mounted secret): a JSON array like
 * "tokens", or an object {"tokens": [...]}. Errors give the position only:
 * jansson's own message quotes the text near the error, which is a token. */
static int load_tokens_file(gw_config *c, char *err, size_t errlen)
{
    json_error_t je;
    json_t *j = json_load_file(c->tokens_file, JSON_REJECT_DUPLICATES, &je);
    char m[400];
    if (!j) {
        FILE *f = fopen(c->tokens_file, "r");
        if (!f)
            snprintf(m, sizeof m, "cannot read \"tokens_file\" %.256s", c->tokens_file);
        else
            snprintf(m, sizeof m, "\"tokens_file\" %.256s is not JSON (line %d, column %d)",
                     c->tokens_file, je.line, je.column);
        if (f)
            fclose(f);
        return fail(err, errlen, m);
    }
    const json_t *arr = json_is_object(j) ? json_object_get(j, "tokens") : j;
    int rc = parse_tokens(arr ? arr : j, c, err, errlen);
    json_decref(j);
    if (rc != 0) {
        snprintf(m, sizeof m, "%.256s: %.120s", c->tokens_file, err);
        return fail(err, errlen, m);
    }
    return 0;
}

/* Beyond loopback anyone on the network can try: no open mode, no short
 * tokens, none that everyone can read in this repository. */
static int check_exposed(const gw_config *c, char *err, size_t errlen)
{
    char m[200];
    if (c->n_tokens == 0)
        return fail(err, errlen,
                    "binding a non-loopback address needs \"tokens\" or \"tokens_file\"");
    if (c->any_origin)
        return fail(err, errlen,
                    "\"origins\": [\"*\"] beyond loopback lets any web page use a "
                    "station's token; list the origins");
    for (unsigned i = 0; i < c->n_tokens; i++) {
        const gw_token *k = &c->tokens[i];
        if (strlen(k->token) < c->min_token_length) {
            snprintf(m, sizeof m, "token \"%.64s\" is shorter than %u characters", k->name,
                     c->min_token_length);
            return fail(err, errlen, m);
        }
        if (gw_token_is_example(k->token)) {
            snprintf(m, sizeof m,
                     "token \"%.64s\" is an example token from the documentation; make "
                     "your own (e.g. openssl rand -hex 24)",
                     k->name);
            return fail(err, errlen, m);
        }
    }
    return 0;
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
    /* DEFAULT [P]: a hello takes one round trip; 5 s covers a slow link and
     * a TLS handshake, and a socket that says nothing is let go soon. */
    c->hello_timeout_s = 5;
    c->max_unauthenticated = 64;
    c->max_bad_tokens = 3;
    c->max_sessions_per_token = 32;
    /* DEFAULT [P]: 64 busy clients' worth of the per-client bound. */
    c->send_queue_total_bytes = 64u << 20;
    c->min_token_length = GW_MIN_TOKEN_LENGTH_DEFAULT;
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
    static const char *const known[] = {"port",
                                        "bind",
                                        "tokens",
                                        "tokens_file",
                                        "min_token_length",
                                        "hello_timeout_s",
                                        "origins",
                                        "tls",
                                        "web_root",
                                        "session_grace_s",
                                        "ping_s",
                                        "hangup_s",
                                        "limits",
                                        "mappings_dir",
                                        "metrics_only",
                                        "trace_hops",
                                        "rt_priority"};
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
    if ((v = json_object_get(cfg, "metrics_only"))) {
        if (!json_is_boolean(v))
            return fail(err, errlen, "\"metrics_only\" must be true or false");
        c->metrics_only = json_is_true(v);
    }
    double d = c->port;
    if (get_number(cfg, "port", 0, 65535, &d, err, errlen))
        return -1;
    c->port = (int)d;
    if (get_string(cfg, "bind", c->bind, sizeof c->bind, err, errlen) ||
        get_string(cfg, "web_root", c->web_root, sizeof c->web_root, err, errlen) ||
        get_string(cfg, "mappings_dir", c->mappings_dir, sizeof c->mappings_dir, err, errlen) ||
        get_string(cfg, "trace_hops", c->trace_hops, sizeof c->trace_hops, err, errlen) ||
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
    /* libwebsockets hangs up hangup_s after the last pong and pings ping_s
     * after it: with the hang-up first it never pings, and every client,
     * however live, is hung up on as unanswering (ping_timeout). */
    if (c->hangup_s <= c->ping_s) {
        char m[160];
        snprintf(m, sizeof m,
                 "\"hangup_s\" (%u) must be greater than \"ping_s\" (%u): otherwise every "
                 "client is hung up on before it is ever pinged",
                 c->hangup_s, c->ping_s);
        return fail(err, errlen, m);
    }
    d = c->rt_priority;
    if (get_number(cfg, "rt_priority", 0, 99, &d, err, errlen))
        return -1;
    if (d != (double)(int)d)
        return fail(err, errlen, "\"rt_priority\" must be an integer 0..99");
    c->rt_priority = (int)d;
    d = c->min_token_length;
    if (get_number(cfg, "min_token_length", 8, 127, &d, err, errlen) ||
        get_number(cfg, "hello_timeout_s", 0.5, 600, &c->hello_timeout_s, err, errlen) ||
        get_string(cfg, "tokens_file", c->tokens_file, sizeof c->tokens_file, err, errlen))
        return -1;
    c->min_token_length = (unsigned)d;
    if ((v = json_object_get(cfg, "tokens")) && c->tokens_file[0])
        return fail(err, errlen, "give \"tokens\" or \"tokens_file\", not both");
    if ((v = json_object_get(cfg, "tokens")) && parse_tokens(v, c, err, errlen))
        return -1;
    if (c->tokens_file[0] && load_tokens_file(c, err, errlen))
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
        double mu = c->max_unauthenticated, bt = c->max_bad_tokens;
        double st = c->max_sessions_per_token, sqt = (double)c->send_queue_total_bytes;
        static const char *const lkeys[] = {"max_message_bytes",
                                            "rate_per_s",
                                            "burst",
                                            "send_queue_bytes",
                                            "send_queue_total_bytes",
                                            "max_clients",
                                            "max_unauthenticated",
                                            "max_bad_tokens",
                                            "max_sessions_per_token",
                                            "max_subscriptions",
                                            "max_rate_hz",
                                            "socket_send_buffer"};
        json_t *lv;
        json_object_foreach(v, key, lv)
        {
            (void)lv;
            int ok = 0;
            for (size_t i = 0; i < sizeof lkeys / sizeof lkeys[0]; i++)
                ok |= strcmp(key, lkeys[i]) == 0;
            if (!ok) {
                char m[96];
                snprintf(m, sizeof m, "unknown key \"limits.%.40s\"", key);
                return fail(err, errlen, m);
            }
        }
        if (get_number(v, "max_message_bytes", 256, 16 << 20, &mm, err, errlen) ||
            get_number(v, "rate_per_s", 1, 1e6, &c->rate_per_s, err, errlen) ||
            get_number(v, "burst", 1, 1e6, &c->burst, err, errlen) ||
            get_number(v, "send_queue_bytes", 4096, 1 << 30, &sq, err, errlen) ||
            get_number(v, "send_queue_total_bytes", 65536, 16.0 * (1u << 30), &sqt, err, errlen) ||
            get_number(v, "max_clients", 1, 100000, &mc, err, errlen) ||
            get_number(v, "max_unauthenticated", 1, 100000, &mu, err, errlen) ||
            get_number(v, "max_bad_tokens", 1, 100, &bt, err, errlen) ||
            get_number(v, "max_sessions_per_token", 1, 100000, &st, err, errlen) ||
            get_number(v, "max_subscriptions", 1, 10000, &ms, err, errlen) ||
            get_number(v, "max_rate_hz", 1, 100000, &c->max_rate_hz, err, errlen) ||
            get_number(v, "socket_send_buffer", 4096, 64 << 20, &sb, err, errlen))
            return -1;
        c->max_message_bytes = (size_t)mm;
        c->send_queue_bytes = (size_t)sq;
        c->max_clients = (unsigned)mc;
        c->max_unauthenticated = (unsigned)mu;
        c->max_bad_tokens = (unsigned)bt;
        c->max_sessions_per_token = (unsigned)st;
        c->send_queue_total_bytes = (size_t)sqt;
        c->max_subscriptions = (unsigned)ms;
        c->socket_send_buffer = (int)sb;
    }
done:
    if (resolve_web_root(c->web_root, sizeof c->web_root))
        return fail(err, errlen, "\"web_root\" too long");
    /* metrics only: no WebSocket, no files, nothing a token would guard */
    if (!c->metrics_only && !gw_is_loopback(c->bind) && check_exposed(c, err, errlen))
        return -1;
    if (c->n_tokens == 0) {
        /* Local mode makes every client admin: a foreign web page must not be one. */
        if (c->any_origin)
            return fail(err, errlen,
                        "\"origins\": [\"*\"] without tokens would make any web page "
                        "admin; list the origins or configure tokens");
        c->local_mode = 1;
    }
    if (c->send_queue_total_bytes < c->send_queue_bytes)
        c->send_queue_total_bytes = c->send_queue_bytes;
    return 0;
}
