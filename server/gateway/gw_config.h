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

typedef struct gw_config {
    int port;
    char bind[64];
    gw_token tokens[GW_MAX_TOKENS];
    unsigned n_tokens;
    int local_mode; /* no tokens on loopback: everyone is admin */
    char origins[GW_MAX_ORIGINS][128];
    unsigned n_origins; /* 0 = only our own http://127.0.0.1|localhost:PORT */
    int any_origin;
    char tls_cert[256], tls_key[256];
    char web_root[1024];     /* absolute after parsing (or empty: none found) */
    char mappings_dir[1024]; /* joystick-<machine>.json, served at /mappings/ */
    double session_grace_s;
    unsigned ping_s, hangup_s;
    size_t max_message_bytes;
    double rate_per_s, burst;
    size_t send_queue_bytes;
    int socket_send_buffer; /* SO_SNDBUF per client, bytes */
    unsigned max_clients;
    unsigned max_subscriptions;
    double max_rate_hz;
} gw_config;

/* Parse (cfg may be NULL = defaults). Returns 0 or -1 with a reason. */
int gw_config_parse(const json_t *cfg, gw_config *out, char *err, size_t errlen);

/* Is this a loopback address (127.0.0.0/8, ::1, localhost)? */
int gw_is_loopback(const char *addr);

#endif
