/* dds_client.h — the client side of the fieldsim DDS API: what fieldsim-ctl,
 * the controller examples, fieldsim-latency and the gateway's DDS backend
 * use to reach the fieldsimd servers of a domain.
 *
 * One fs_dds_client is one DDS participant with:
 *   - request/reply: fs_dds_request() sends a Request and waits for its
 *     Reply (resending the same request id until the timeout, so a request
 *     sent before discovery completes is not lost; the server answers a
 *     repeat with its cached reply, so nothing is done twice);
 *   - the directory: readers of InstanceInfo / ServerInfo (transient-local:
 *     a client started late sees everything);
 *   - commands: fs_dds_send_command() on the machine's command topic;
 *   - state: readers of both state topics, polled (fs_dds_wait_state) or
 *     pushed to a callback (fs_dds_client_on_state, from Cyclone's thread).
 *
 * Types are the idlc-generated ones from idl/fieldsim.idl (fieldsim.h); the
 * machine-specific members can also be converted to/from the model's
 * command and observation structs with wire.h.
 *
 * Threading: every function may be called from any thread. Requests are
 * serialized by an internal mutex (one outstanding request per client). The
 * state callback runs on a Cyclone thread and must not block.
 * Ownership: the client owns its participant; samples returned by the list
 * and wait functions are copies the caller owns (InstanceInfo.overrides is
 * copied into a fixed buffer, truncated to FS_DDS_OVERRIDES_MAX - 1).
 */
#ifndef FS_DDS_CLIENT_H
#define FS_DDS_CLIENT_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include <dds/dds.h>

#include "fieldsim.h"
#include "dds_qos.h"
#include "wire.h"

typedef struct fs_dds_client fs_dds_client;

/* Join `domain` (CYCLONEDDS_URI or config/cyclonedds.xml, see
 * fs_dds_default_uri). client_id: up to 31 characters, unique in the domain;
 * NULL = fs_dds_random_client_id("client"). subscribe_state: create the
 * state readers (a client that only sends requests can skip them).
 * Under DDS Security (a secure CYCLONEDDS_URI, docs/dds.md) the client takes
 * the strongest role its permissions grant: requests in the admin partition,
 * else the operator one, else none (an observer: fs_dds_request answers
 * STATUS_NOT_PERMITTED, fs_dds_send_command fails). Returns NULL with a
 * reason in err. */
fs_dds_client *fs_dds_client_create(int domain, const char *client_id, bool subscribe_state,
                                    char *err, size_t errlen);
/* As fs_dds_client_create with state readers, except that the states of
 * server skip_server_id's instances (instance >> 32 == skip_server_id) never
 * reach this client: for a client inside that server's own process (the
 * gateway of a fieldsimd), which has those states from its engine already.
 * Its state readers do not match any writer of this process (Cyclone's
 * ignore-local), so the server's writers see no reader of theirs here and
 * deliver nothing; a state of skip_server_id that arrives otherwise is
 * dropped in Cyclone's delivery path, before any copy. States of servers in
 * other processes arrive as usual. */
fs_dds_client *fs_dds_client_create_skipping(int domain, const char *client_id,
                                             uint32_t skip_server_id, char *err, size_t errlen);
void fs_dds_client_destroy(fs_dds_client *c);

/* "<prefix>-<16 hex digits from getrandom>" (prefix cut to 14 characters):
 * a client id nobody can guess (who reads the domain's traffic can still
 * learn it: without DDS Security ids are names, not credentials; the server
 * binds them to the sending participant, dds_peers.h). len >= 32. */
void fs_dds_random_client_id(const char *prefix, char *out, size_t len);

const char *fs_dds_client_id(const fs_dds_client *c);
dds_entity_t fs_dds_client_participant(const fs_dds_client *c);
/* Take and drop the replies no request of this client waits for: every
 * client receives every Reply (keyed by the asking client's id), so a client
 * that asks nothing for a long time (the gateway's, a watcher) would keep an
 * instance, with up to 64 replies, for every client that ever asked, for the
 * life of the process. Does nothing while a request of this client is in
 * flight (that request's wait takes them). Call now and then (the gateway's
 * DDS backend: every sweep); requests do it themselves. Any thread. Returns
 * the number of samples dropped. */
int fs_dds_client_drop_replies(fs_dds_client *c);
/* Its reply reader (tests and diagnostics: what it still holds). */
dds_entity_t fs_dds_client_reply_reader(const fs_dds_client *c);

/* ---- request / reply ---- */

typedef struct fs_dds_reply {
    fieldsim_Status status;
    uint32_t server_id;
    uint64_t instance;
    char reason[256];
    /* OP_RECORD_START / OP_RECORD_STOP answered OK (Reply.recording, ...):
     * the recording's id and file on the server's host; after a stop what
     * it holds and "" or the error that ended it early. */
    uint32_t recording;
    char record_path[512];
    uint64_t record_messages, record_bytes, record_dropped;
    char record_error[160];
    /* OP_TAKE_CONTROL: the command the lease starts from (Reply.start_command,
     * wire.h fs_wire_command_unflatten); start_count 0 = none. */
    uint32_t start_count;
    double start_command[fieldsim_START_MAX];
} fs_dds_reply;

/* Send req (op and its members filled by the caller; client_id and
 * request_id are set here) and wait up to timeout_s for the reply.
 * Only a reply written by the participant that announces the answering
 * server's ServerInfo (the first to announce that id), and for an addressed
 * request only one from the addressed server, is taken.
 * Returns 0 with *out filled (check out->status), or -1 on timeout / DDS
 * error (out->reason says which). */
int fs_dds_request(fs_dds_client *c, fieldsim_Request *req, double timeout_s, fs_dds_reply *out);

/* A Request with every member at its "default" value (rate -1 = server
 * default, everything else 0/empty). */
void fs_dds_request_init(fieldsim_Request *req, fieldsim_Op op, uint64_t instance);

/* Human names. */
const char *fs_dds_status_name(fieldsim_Status st);
const char *fs_dds_op_name(fieldsim_Op op);

/* Create an instance; server_id 0 = the least loaded server in the
 * directory (waits up to timeout_s for one to appear). overrides_json may be
 * NULL. Returns 0 and *instance, or -1 with the reason in reply. */
int fs_dds_create(fs_dds_client *c, uint32_t server_id, const char *machine,
                  const char *overrides_json, double dt, double rate, double publish_hz,
                  double timeout_s, uint64_t *instance, fs_dds_reply *reply);

/* An instance op with no arguments (DESTROY, PAUSE, RESUME, RESET,
 * TAKE_CONTROL, RELEASE_CONTROL). 0 when the server said OK. */
int fs_dds_simple(fs_dds_client *c, fieldsim_Op op, uint64_t instance, double timeout_s,
                  fs_dds_reply *reply);

/* Start (start = true) or stop an MCAP recording of `instance` on its server
 * (admin role; docs/dds.md). name: a plain file name ending in .mcap in the
 * server's recording directory, or NULL for the server's choice; state_hz:
 * sim-time Hz of the recorded states, 0 every step, < 0 the server's default
 * (start only). 0 when the server said OK (reply->record_* filled). */
int fs_dds_record(fs_dds_client *c, uint64_t instance, bool start, const char *name,
                  double state_hz, double timeout_s, fs_dds_reply *reply);

/* ---- directory ---- */

#define FS_DDS_OVERRIDES_MAX 512

typedef struct fs_dds_instance_entry {
    fieldsim_InstanceInfo info; /* info.overrides points to overrides below */
    char overrides[FS_DDS_OVERRIDES_MAX];
} fs_dds_instance_entry;

/* Copy up to cap live entries; return how many there are (may exceed cap).
 * Servers whose ServerInfo is implausible (load negative or not finite, no
 * workers, id 0) are left out. */
int fs_dds_list_servers(fs_dds_client *c, fieldsim_ServerInfo *out, int cap);
int fs_dds_list_instances(fs_dds_client *c, fs_dds_instance_entry *out, int cap);
/* Wait until at least n servers are listed (0 on success, -1 on timeout). */
int fs_dds_wait_servers(fs_dds_client *c, int n, double timeout_s);
/* Wait until instance is listed (present=true) or gone (present=false);
 * out (may be NULL) gets its entry. A lookup by key, cheap: timeout_s 0 looks
 * once (use it rather than a full listing to find one instance). */
int fs_dds_wait_instance(fs_dds_client *c, uint64_t instance, bool present, double timeout_s,
                         fs_dds_instance_entry *out);

/* ---- commands and state ---- */

/* Write one command sample of machine (a fieldsim_ForwarderCommand or
 * fieldsim_ShovelCommand; the caller sets instance, hdr.seq and the machine
 * members; hdr.client_id is set here). Returns 0 or -1. */
int fs_dds_send_command(fs_dds_client *c, fs_wire_machine machine, void *sample);
/* A fresh command sequence number (increasing, never 0). */
uint64_t fs_dds_next_seq(fs_dds_client *c);

/* Wait up to timeout_s for a state sample of `instance` newer than the one
 * last returned for it, copy it into out (the machine's IDL state type).
 * Returns 0, or -1 on timeout. Samples of other instances are dropped (use
 * one client per watcher, or the callback, to follow many). */
int fs_dds_wait_state(fs_dds_client *c, fs_wire_machine machine, uint64_t instance,
                      double timeout_s, void *out);

/* Push every state sample (any instance, either machine) to cb on a Cyclone
 * thread; cb must copy what it keeps and not block. One callback per client;
 * NULL removes it. Polling with fs_dds_wait_state then stops working. */
typedef void (*fs_dds_state_cb)(void *user, fs_wire_machine machine, const void *sample);
int fs_dds_client_on_state(fs_dds_client *c, fs_dds_state_cb cb, void *user);

/* CLOCK_MONOTONIC in ns (for latency measurements). */
int64_t fs_dds_now_ns(void);

#endif
