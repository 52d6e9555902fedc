/* gateway.h — the WebSocket + HTTP gateway of fieldsimd.
 *
 * One TCP port serves:
 *   GET /            the browser joystick station (static files from web_root)
 *   GET /mappings/<machine>.json  the operator mapping file of a machine
 *                    (both stations use it; docs/rigs.md)
 *   GET /healthz     "ok\n" while the service thread runs
 *   GET /metrics     Prometheus text (instances, clients, messages in/out,
 *                    drops, late steps, command-to-state latency histogram)
 *   WebSocket        subprotocol "fieldsim.v1", JSON text frames; the messages
 *                    are specified in docs/protocol.md.
 *
 * The gateway talks to simulations through a small backend interface
 * (gw_backend.h): a local engine (the default inside fieldsimd, used by
 * `make run`) or, where built, the DDS client (fieldsimd --gateway-only).
 *
 * Threading: libwebsockets runs on one service thread owned by the gateway.
 * Every client, session and send queue is touched only by that thread. The
 * backend's publication callbacks (engine worker threads) copy the state
 * record into a per-instance slot under that slot's own short mutex (workers
 * publishing different instances share no lock) and wake the service
 * thread with lws_cancel_service(); JSON encoding happens on the service
 * thread, never on a simulation thread. Backend requests that wait on the
 * network (the DDS backend's request/replies) run on a second, gateway-owned
 * request thread; the asking client's reading is paused until its answer is
 * queued, so its requests stay in order while every other client is served
 * (gw_async.c). The functions below are called from
 * one control thread (main), in the order create, start, stop, destroy.
 *
 * Configuration (the "gateway" object of config/fieldsimd.json; every key is
 * optional, defaults in brackets):
 *   "port"            TCP port [8080]; 0 picks a free port (tests), read it
 *                     back with fs_gateway_port().
 *   "bind"            listen address ["127.0.0.1"]. Beyond loopback the
 *                     gateway refuses to start without tokens, with a token
 *                     shorter than "min_token_length" [16], with an example
 *                     token from the documentation (gw_token_is_example), or
 *                     with "origins": ["*"].
 *   "tokens"          [{"token": "<secret>", "role": "observer"|"operator"|"admin",
 *                       "name": "station-1"}]. Roles: observer reads (list,
 *                     subscribe); operator also takes a control lease and
 *                     commands the instance it holds; admin also creates,
 *                     destroys and controls time. When absent and bound to
 *                     loopback the gateway runs in "local mode": any token
 *                     (or none) is admin, and the log says so.
 *   "tokens_file"     the same array (or {"tokens": [...]}) in a file of its
 *                     own, e.g. a mounted secret; not with "tokens".
 *   "hello_timeout_s" a connection that has not said hello this long after
 *                     the upgrade is closed 1008 [5].
 *   "origins"         allowed Origin headers for WebSocket upgrades, e.g.
 *                     ["https://station.example"]; "*" allows any (refused
 *                     in local mode and beyond loopback). [the gateway's own:
 *                     http://127.0.0.1:PORT, localhost, [::1], and with
 *                     tokens scheme://<Host header>]. A request without an
 *                     Origin header (a non-browser client) is allowed; one
 *                     with an Origin that cannot be read whole is refused.
 *   "tls"             {"cert": "server.pem", "key": "server.key"}: serve
 *                     https/wss only. [plain http/ws]
 *   "web_root"        directory of the station [the data dir's "web"; a
 *                     relative path is taken inside the data dir, fs_paths.h].
 *   "mappings_dir"    directory of the operator mapping files
 *                     joystick-<machine>.json, served at
 *                     GET /mappings/<machine>.json [the data dir's config/:
 *                     <prefix>/share/fieldsim/config, fs_paths.h].
 *   "metrics_only"    true: serve GET /metrics and /healthz only, no
 *                     WebSocket and no files (fieldsimd --metrics-port on a
 *                     host without a gateway); needs no tokens [false].
 *   "trace_hops"      a file: append one CSV line of per-hop timestamps per
 *                     operator command (gw_trace.h; fieldsimd --trace-hops)
 *                     [off].
 *   "rt_priority"     0: the service thread runs at normal scheduling;
 *                     1..99: SCHED_FIFO at that priority (needs
 *                     CAP_SYS_NICE, else fs_gateway_start fails). Above the
 *                     workers' server.rt_priority, an operator's command is
 *                     read and its state written as soon as they are there,
 *                     not when a core is free (fieldsimd --io-rt-priority)
 *                     [0].
 *   "session_grace_s" how long a disconnected session keeps its
 *                     subscriptions and lease for a resume [10].
 *   "ping_s"          time after the upgrade or the peer's last pong
 *                     before a WebSocket ping [10]; a peer with no pong
 *                     for "hangup_s" [30] is closed (ping_timeout);
 *                     hangup_s must be greater than ping_s.
 *   "limits"          {"max_message_bytes": 65536   frame/message size; larger
 *                                                    closes with 1009,
 *                      "rate_per_s": 200, "burst": 400  token bucket of
 *                                                    messages in; excess gets
 *                                                    error "rate_limited",
 *                      "send_queue_bytes": 1048576  replies/errors queued and
 *                                                    not yet read; beyond it
 *                                                    the client is closed 1008,
 *                      "send_queue_total_bytes": 67108864  the same over all
 *                                                    clients; at it, the one
 *                                                    holding most is closed,
 *                      "max_clients": 2048          connections after hello,
 *                      "max_unauthenticated": 64    connections before hello;
 *                                                    beyond it the oldest is
 *                                                    closed 1013,
 *                      "max_bad_tokens": 3          unknown tokens before a
 *                                                    connection is closed,
 *                      "max_sessions_per_token": 32 sessions (attached or in
 *                                                    grace) per token,
 *                      "max_subscriptions": 64      per session,
 *                      "max_rate_hz": 1000,         subscription rate cap,
 *                      "socket_send_buffer": 65536} SO_SNDBUF per client: keeps
 *                                                    a slow client's kernel
 *                                                    backlog short.
 */
#ifndef FS_GATEWAY_H
#define FS_GATEWAY_H

#include <stddef.h>
#include <jansson.h>

struct fs_engine;
struct fs_dds_client;

typedef struct fs_gateway fs_gateway;

/* Build a gateway over a local engine (engine != NULL), over a DDS client
 * (engine == NULL, dds_client != NULL; server/dds/dds_client.h), or over both (local instances
 * through the engine, every other server's through DDS; this process's own DDS server, if any, is
 * recognised by host and pid and not listed twice). The gateway borrows both: they must outlive it.
 * gateway_cfg may be NULL (all defaults). Validates the configuration and
 * loads the TLS files but does not listen yet. Returns NULL with a one-line
 * reason in err on failure. */
fs_gateway *fs_gateway_create(struct fs_engine *engine, struct fs_dds_client *dds_client,
                              const json_t *gateway_cfg, char *err, size_t errlen);

/* Let admins record this process's engine instances with the record op
 * (docs/protocol.md) through `recorder` (server/record/recorder.h), which
 * must outlive the gateway. Call before fs_gateway_start. Without it the
 * op answers that recording is not available here. */
struct fs_recorder;
void fs_gateway_set_recorder(fs_gateway *gw, struct fs_recorder *recorder);

/* Let admins run live exercises (exercise_start, exercise_stop,
 * exercise_list; docs/protocol.md) through `live`
 * (server/training/live.h), which must outlive the gateway; its events go
 * to the trainee's station and to admins. Call before fs_gateway_start.
 * Without it the ops answer that exercises are not available here. */
struct fs_live;
void fs_gateway_set_exercises(fs_gateway *gw, struct fs_live *live);

/* Listen and start the service thread. Returns 0, or -1 with a reason
 * (port in use, TLS failure). Logs the URL and the auth mode to stderr. */
int fs_gateway_start(fs_gateway *gw, char *err, size_t errlen);

/* The TCP port actually listened on (after start), or -1. */
int fs_gateway_port(const fs_gateway *gw);

/* Close every client (1001 going away), release every lease the gateway
 * holds, and join the service thread. Safe to call twice. */
void fs_gateway_stop(fs_gateway *gw);

/* Reload the "gateway" section (fieldsimd on SIGHUP): new tokens (also a
 * re-read tokens_file) take effect for the next hello, the TLS certificate
 * and key are re-read from their paths; connected clients and sessions are
 * kept. Parsed here (any thread), applied on the service thread. Returns 0,
 * or -1 with a reason (a bad section, or a change of bind/port/TLS paths,
 * which needs a restart) and nothing changed. */
int fs_gateway_reload(fs_gateway *gw, const json_t *section, char *err, size_t errlen);

/* Free everything. Calls fs_gateway_stop() if needed. NULL is a no-op. */
void fs_gateway_destroy(fs_gateway *gw);

#endif
