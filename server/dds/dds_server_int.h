/* dds_server_int.h — internals shared by dds_server.c (setup, state,
 * commands), dds_requests.c (request/reply) and dds_directory.c. Not a public
 * header. */
#ifndef FS_DDS_SERVER_INT_H
#define FS_DDS_SERVER_INT_H

#include <pthread.h>
#include <stdatomic.h>
#include <stdbool.h>

#include <dds/dds.h>

#include "dds_server.h"
#include "dds_peers.h"
#include "dds_pubq.h"
#include "dds_qos.h"
#include "fieldsim.h"
#include "wire.h"

#define FS_DDS_MAX_CLIENTS 256

/* dds_keyref.c: unregister a key a writer's history indexes and hand back
 * the instance-map reference Cyclone DDS 0.x forgets there (why: there). */
struct ddsi_domaingv;
typedef struct fs_dds_keyref {
    struct ddsi_domaingv *gv; /* NULL: nothing to hand back (a fixed Cyclone) */
} fs_dds_keyref;

/* A client known from its requests (service thread only): the pair of the
 * participant that wrote them and the client_id they carry, so a peer that
 * copies another client's id is a different client (dds_peers.h). */
typedef struct fs_dds_client_rec {
    bool used;
    char name[fieldsim_CLIENT_ID_LEN + 1];
    dds_guid_t participant;
    fs_client_id id; /* fs_dds_client_hash(name, participant) */
    uint64_t last_request;
    bool have_reply;
    /* A reply to this client was written since its name's reply key was
     * last unregistered: the reply writer's history indexes the key
     * (dds_keyref.c). Records of the same name share the key. */
    bool reply_indexed;
    fieldsim_Reply last_reply; /* reason points to last_reason, record_path
                                  to last_path, record_error to last_rec_error */
    char last_reason[256];
    char last_path[512];
    char last_rec_error[160];
    dds_instance_handle_t pub; /* its Request writer, for liveness */
    bool holds_lease;          /* holds at least one control lease */
    int64_t last_seen_ns;
} fs_dds_client_rec;

/* What the directory last wrote for an instance (service thread only). */
typedef struct fs_dds_published {
    fs_instance_id id;
    fs_instance_status status;
    int lockstep;
    double rtf, publish_hz;
    fs_client_id holder;
    fs_hold_reason hold_reason;
    double held_since;
} fs_dds_published;

typedef struct fs_dds_overrides {
    fs_instance_id id;
    char *json;
} fs_dds_overrides;

/* Argument of a command reader's listener. Stored with release and loaded
 * with acquire: Cyclone hands the listener to its receive thread through
 * its own (uninstrumented, partly lock-free) structures, and this pair is
 * what makes everything set up before the reader existed visibly published
 * to that thread, for ThreadSanitizer too. */
typedef struct fs_dds_cmd_ctx {
    _Atomic(struct fs_dds_server *) s;
    atomic_int machine;
} fs_dds_cmd_ctx;

struct fs_dds_server {
    fs_engine *engine;
    /* OP_RECORD_*; NULL = recording unavailable. Atomic: set by the owner
     * (fs_dds_server_set_recorder), also while the service thread runs. */
    struct fs_recorder *_Atomic recorder;
    fs_dds_server_config cfg;
    uint32_t server_id;
    char host[64];
    int64_t start_ns;

    fs_wire_map maps[FS_WIRE_N_MACHINES];
    bool have_map[FS_WIRE_N_MACHINES];

    dds_entity_t participant;
    dds_entity_t state_writer[FS_WIRE_N_MACHINES];
    /* Readers matched to each state writer (its publication-matched
     * listener): with none, the publisher thread skips the write (a
     * best-effort, volatile sample nobody can receive). */
    atomic_int state_readers[FS_WIRE_N_MACHINES];
    dds_entity_t command_reader[FS_WIRE_N_MACHINES];
    fs_dds_cmd_ctx cmd_ctx[FS_WIRE_N_MACHINES];
    fs_dds_peer_cache cmd_peers[FS_WIRE_N_MACHINES]; /* command writers, receive threads */
    fs_dds_peer_cache req_peers;                     /* request writers, service thread */
    dds_entity_t request_reader, reply_writer;
    dds_entity_t info_writer, server_writer;
    /* for the keys of the directory and the reply writer (dds_keyref.c) */
    fs_dds_keyref keyref;
    dds_entity_t waitset, wake, request_cond;

    int listener_handle;
    pthread_t thread;
    bool thread_started;
    /* States (and unregisters) from the workers to the publisher thread,
     * which alone calls dds_write on the state writers (dds_server.c). */
    fs_dds_pubq pubq;
    pthread_t pub_thread;
    bool pub_started;
    atomic_bool pub_stop;
    /* A worker queued a state without waking the publisher (only a state
     * showing a new command wakes it at once); the worker's on_pass_end
     * wakes it. seq_cst: see on_pass_end in dds_server.c. */
    atomic_bool pub_deferred;
    /* FIELDSIM_DDS_STATE_WRITES=worker: write on the workers as before the
     * publisher thread existed (for before/after benchmarks only). */
    bool write_on_worker;
    atomic_bool stop;
    atomic_bool dirty; /* a lifecycle event since the last directory sync */

    /* service thread only */
    fs_dds_client_rec clients[FS_DDS_MAX_CLIENTS];
    fs_dds_published *published;
    size_t n_published, cap_published;
    fs_instance_info *list;
    size_t cap_list;
    dds_instance_handle_t *alive; /* matched Request writers (liveness) */
    size_t cap_alive;

    pthread_mutex_t overrides_lock;
    fs_dds_overrides *overrides;
    size_t n_overrides, cap_overrides;

    atomic_uint_fast64_t n_requests, n_replies_error, n_duplicates;
    atomic_uint_fast64_t n_commands, n_commands_dropped, n_states, n_states_dropped;
    atomic_uint_fast64_t n_states_unread; /* not written: no reader matched */
};

/* dds_keyref.c (fs_dds_keyref above) */
/* For the writers of participant's domain. 0, or -1 (then gv is NULL). */
int fs_dds_keyref_init(fs_dds_keyref *k, dds_entity_t participant);
/* dds_unregister_instance(writer, key), for a key writer has written since
 * it last unregistered it, and no other (see dds_keyref.c). */
dds_return_t fs_dds_unregister_indexed(const fs_dds_keyref *k, dds_entity_t writer,
                                       const void *key);

/* dds_freelists.c: fill Cyclone's free lists of samples and writer-history
 * nodes at start-up, so they do not grow the heap for hours (why: there). */
void fs_dds_fill_freelists(dds_entity_t participant);

/* dds_requests.c */
void fs_dds_handle_requests(fs_dds_server *s);
void fs_dds_check_liveness(fs_dds_server *s);

/* dds_directory.c: write InstanceInfo for new/changed instances (all when
 * `all`), dispose the ones gone; write ServerInfo when `all`. */
void fs_dds_directory_sync(fs_dds_server *s, bool all);
void fs_dds_directory_dispose_all(fs_dds_server *s);
const char *fs_dds_client_name(fs_dds_server *s, fs_client_id id, char *buf, size_t len);

/* the overrides text of an instance, copied into buf ("" if none) */
void fs_dds_overrides_get(fs_dds_server *s, fs_instance_id id, char *buf, size_t len);
void fs_dds_overrides_forget(fs_dds_server *s, fs_instance_id id);

/* OP_RECORD_START / OP_RECORD_STOP of a local instance (dds_record.c), on
 * the service thread: fills r's record numbers, writes the file's path into
 * path and a stopped recording's error into rec_error (r->record_path and
 * r->record_error are the caller's to point at them), and returns
 * STATUS_OK, or another status with a one-line reason in why. */
fieldsim_Status fs_dds_record_op(fs_dds_server *s, const fieldsim_Request *q, fieldsim_Reply *r,
                                 char *path, size_t path_len, char *rec_error, size_t rec_error_len,
                                 char *why, size_t whylen);

#endif
