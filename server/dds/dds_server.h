/* dds_server.h — fieldsimd's DDS adapter: the engine on a DDS domain.
 *
 * What it does (topics and QoS: dds_qos.h, docs/dds.md):
 *   - state:    an engine listener converts every published state record to
 *               the machine's IDL state type and writes it (best-effort).
 *   - commands: a reader per machine; each sample for an instance of this
 *               server becomes fs_engine_command() (client id = hash of the
 *               sample's client_id string, seq echoed in the state).
 *   - requests: a service thread answers Request samples addressed to this
 *               server with a Reply (create, destroy, time control, leases,
 *               lock-step); duplicates (a client's retry) get the cached reply.
 *   - directory: the same thread keeps one InstanceInfo per instance (written
 *               on change and every directory period, disposed on destroy)
 *               and one ServerInfo for the process.
 *   - liveness: a client whose Request writer disappears (process killed)
 *               loses its leases (fs_engine_client_gone), so a lock-step
 *               instance falls back at once.
 * Nothing a peer sends is trusted: ids, enums, numbers and JSON are checked,
 * bad requests get STATUS_* with a reason, bad commands are dropped and
 * counted.
 *
 * Threading: create / start / destroy from one control thread (main). The
 * state listener runs on engine workers: it converts the record and hands
 * it to the adapter's publisher thread through a bounded lock-free queue
 * (dds_pubq.h), so no worker ever runs dds_write or waits for Cyclone's
 * writer lock; when the queue is full the state is dropped and counted.
 * Command intake runs on Cyclone's receive thread. Requests and the directory
 * run on the adapter's own thread.
 * Ownership: the adapter borrows the engine, which must outlive it.
 */
#ifndef FS_DDS_SERVER_H
#define FS_DDS_SERVER_H

#include <stddef.h>
#include <stdint.h>

#include <dds/dds.h>

#include "engine.h"

typedef struct fs_dds_server_config {
    int domain;                /* DDS domain id */
    uint32_t server_id;        /* 0 = derive from host name and pid */
    int accept_any_create;     /* handle OP_CREATE / OP_PING addressed to server 0 */
    double directory_period_s; /* > 0 */
    /* defaults for OP_CREATE members left 0 / negative */
    double default_dt, default_rate, default_publish_hz;
    /* The publisher thread (the states' hop from the workers to dds_write):
     * 0 normal scheduling, 1..99 SCHED_FIFO at that priority (needs
     * CAP_SYS_NICE, else create fails); best above the workers'. */
    int rt_priority;
} fs_dds_server_config;

typedef struct fs_dds_server fs_dds_server;

typedef struct fs_dds_server_stats {
    uint64_t requests, replies_error, duplicates;
    uint64_t commands, commands_dropped; /* dropped: unknown instance, wrong
                                            machine, non-finite value, rejected */
    uint64_t states_written;
    uint64_t states_dropped; /* the publisher's queue was full (best-effort: superseded) */
    uint64_t states_unread;  /* not written: no state reader matched (nobody to receive) */
} fs_dds_server_stats;

/* Join the domain, create topics, readers and writers, register the engine
 * listener. Returns NULL with a reason in err. */
fs_dds_server *fs_dds_server_create(fs_engine *engine, const fs_dds_server_config *cfg, char *err,
                                    size_t errlen);
/* Start the request/directory thread. 0 or -1. */
int fs_dds_server_start(fs_dds_server *s, char *err, size_t errlen);
/* This server's id on the domain (never 0). */
uint32_t fs_dds_server_id(const fs_dds_server *s);
/* Remember the overrides text an instance was created with (shown in its
 * InstanceInfo). Any thread. */
void fs_dds_server_note_overrides(fs_dds_server *s, fs_instance_id id, const char *json);
/* The recorder behind OP_RECORD_START / OP_RECORD_STOP (server/record/
 * recorder.h; borrowed, must outlive the server; NULL = the ops answer that
 * recording is unavailable). Any thread, also while the server runs (an
 * atomic pointer: a request sees the old or the new recorder). */
struct fs_recorder;
void fs_dds_server_set_recorder(fs_dds_server *s, struct fs_recorder *recorder);
void fs_dds_server_stats_get(fs_dds_server *s, fs_dds_server_stats *out);
/* The engine client id of a DDS client: the client_id string its samples
 * carry together with the GUID of the participant that wrote them (FNV-1a
 * over both, 56 bits, transport FS_TRANSPORT_DDS). What
 * fs_engine_instance_info().lease_holder shows for a DDS client; a peer
 * that copies the string from another participant gets another id. */
fs_client_id fs_dds_client_hash(const char *name, const dds_guid_t *participant);
/* Stop the thread, dispose the directory entries, leave the domain. NULL ok. */
void fs_dds_server_destroy(fs_dds_server *s);

#endif
