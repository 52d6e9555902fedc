/* gw_config.h — the "gateway" section of fieldsimd.json, checked and with
 * defaults (keys and defaults documented in gateway.h). */
#ifndef FS_GW_CONFIG_H
#define FS_GW_CONFIG_H

#include <stddef.h>
#include <jansson.h>

#include "gw_proto.h"

#define GW_MAX_TOKENS  64
#define GW_MAX_ORIGINS 32

typedef struct gw_token {
    char token[128];
    char name[64];
    gw_role role;
} gw_token;

/* Tokens shorter than this are refused beyond loopback [16]; "min_token_length". */
#define GW_MIN_TOKEN_LENGTH_DEFAULT 16

typedef struct gw_config {
    int port;
    char bind[64];
    gw_token tokens[GW_MAX_TOKENS];
    unsigned n_tokens;
    char tokens_file[256];     /* where the tokens came from ("" = the config itself) */
    unsigned min_token_length; /* enforced beyond loopback */
    int local_mode;            /* no tokens on loopback: everyone is admin */
    char origins[GW_MAX_ORIGINS][128];
    unsigned n_origins; /* 0 = only the gateway's own origin (gw_server.c) */
    int any_origin;
    char tls_cert[256], tls_key[256];
    char web_root[1024];     /* absolute after parsing (or empty: none found) */
    char mappings_dir[1024]; /* joystick-<machine>.json, served at /mappings/ */
    int metrics_only;        /* serve /metrics and /healthz only (a sim host) */
    double session_grace_s;
    unsigned ping_s, hangup_s;
    size_t max_message_bytes;
    double rate_per_s, burst;
    size_t send_queue_bytes;
    size_t send_queue_total_bytes; /* over every client together */
    int socket_send_buffer;        /* SO_SNDBUF per client, bytes */
    unsigned max_clients;          /* connections that have said hello */
    unsigned max_unauthenticated;  /* connections that have not (yet) */
    double hello_timeout_s;        /* time to say hello after the upgrade */
    unsigned max_bad_tokens;       /* unknown tokens on one connection before closing it */
    unsigned max_sessions_per_token;
    unsigned max_subscriptions;
    double max_rate_hz;
    char trace_hops[1024]; /* per-hop trace file (gw_trace.h); "" = off */
    int rt_priority;       /* service thread: 0 normal scheduling, 1..99 SCHED_FIFO */
} gw_config;

/* Parse (cfg may be NULL = defaults); reads "tokens_file" if given. Returns
 * 0 or -1 with a reason. A reason never contains a token. */
int gw_config_parse(const json_t *cfg, gw_config *out, char *err, size_t errlen);

/* Whether t is one of the example tokens the documentation and the shipped
 * configurations show (refused beyond loopback: everyone can read them). */
int gw_token_is_example(const char *t);

/* Is this a loopback address (127.0.0.0/8, ::1, localhost)? */
int gw_is_loopback(const char *addr);

#endif
