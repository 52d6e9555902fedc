/* gw_internal.h — the gateway's private structures. Everything here except
 * gw_pub is owned and touched by the service thread alone. */
#ifndef FS_GW_INTERNAL_H
#define FS_GW_INTERNAL_H

#include <pthread.h>
#include <stdatomic.h>
#include <stdint.h>
#include <libwebsockets.h>

#include "engine.h" /* fs_hold_reason: the routes a session ends by */
#include "gateway.h"
#include "gw_backend.h"
#include "gw_config.h"
#include "gw_fields.h"
#include "gw_metrics.h"
#include "gw_msg.h"
#include "gw_proto.h"
#include "gw_sendq.h"
#include "gw_trace.h"

/* Latest published state of one watched instance: written by backend threads
 * (an engine worker, or the service thread for a snapshot), read by the
 * service thread, both under this slot's own mu (held for one memcpy). One
 * lock per slot: two workers publishing different instances never wait for
 * each other, and a worker waits at most for one copy of its own slot. */
typedef struct gw_pub {
    struct fs_gateway *gw; /* immutable */
    pthread_mutex_t mu;
    unsigned char *obs; /* model->obs_size bytes */
    size_t obs_size;
    uint64_t step, seq;
    double t;
    int64_t cmd_taken_ns, published_ns; /* gw_state_in's, for the trace */
    int dirty;
} gw_pub;

#define GW_ENC_CACHE 4

/* An instance someone subscribed to or commands. */
typedef struct gw_inst {
    gw_iid iid;
    char id[GW_ID_MAX]; /* iid in decimal, for the JSON it appears in */
    const fs_model *model;
    gw_pub *pub;
    int watched;
    struct gw_sub **subs;
    unsigned n_subs, cap_subs;
    /* Latest state copied out of pub, and its encodings by field set. */
    unsigned char *obs;
    uint64_t step, seq;
    double t;
    int have_state;
    int fresh; /* copied out in this pass */
    struct {
        gw_mask mask;
        gw_msg *msg;
    } cache[GW_ENC_CACHE];
    unsigned n_cache;
    /* Command-to-state latency: the newest forwarded command not yet seen. */
    uint64_t lat_seq;
    double lat_t0;
    gw_trace_cmd trace; /* the command followed by the per-hop trace (gw->trace only) */
    int64_t cmd_taken_ns, published_ns;
    double max_rate_asked;     /* publish rate last asked of the backend (Hz; 0 = none) */
    gw_msg *fox_state;         /* the latest state as Foxglove JSON, or NULL (gw_foxglove.c) */
    gw_msg *fox_tf;            /* its link frames as foxglove.FrameTransforms, or NULL */
    unsigned char *fox_params; /* the instance's params, once a frames channel needs them */
    struct gw_inst *next;
} gw_inst;

typedef struct gw_sub {
    gw_inst *inst;
    struct gw_session *s;
    double rate, period, next_due;
    gw_mask mask;
    gw_msg *pending;   /* latest-wins slot: at most one unsent state */
    uint64_t seq_sent; /* highest command seq in a state queued to it */
    uint64_t sent, coalesced;
    uint32_t fox_id;    /* the client's subscription id (Foxglove connections) */
    int fox_tf;         /* Foxglove: this subscription is of the frames channel */
    gw_trace_cmd trace; /* a traced command whose state is pending here (gw->trace only) */
} gw_sub;

typedef struct gw_lease {
    gw_inst *inst;
    unsigned char *cmd; /* the session's current full command */
    uint64_t seq;       /* last seq sent */
} gw_lease;

#define GW_MAX_LEASES 8
#define GW_MAX_FROZEN 64 /* instances an instructor may hold frozen at once */

typedef struct gw_session {
    char sid[40];
    uint64_t num; /* backend client number */
    gw_role role;
    char name[64];
    char station[64]; /* the trainee seat it names (gw_exercise.c) */
    /* The token that authenticated ("" in local mode): resume and the
     * per-token session count need the same token. Kept by value, not by
     * its index in the token table, because a SIGHUP reload may reorder or
     * remove tokens (gw_reload.c) and an index would then name another. */
    char token[sizeof(((gw_token *)0)->token)];
    struct gw_conn *conn; /* NULL while detached */
    double detached_at;
    gw_sub **subs;
    unsigned n_subs, cap_subs;
    gw_lease leases[GW_MAX_LEASES];
    unsigned n_leases;
    int watching;
    /* Answers to requests whose backend call completed while the session
     * was detached (a JSON array, or NULL): sent after the hello that
     * resumes it; a create among them whose session expires instead is an
     * orphan and is destroyed (gw_session_free). */
    json_t *parked;
    struct gw_session *next;
} gw_session;

typedef struct gw_conn {
    struct lws *wsi;
    struct fs_gateway *gw;
    gw_session *s; /* NULL until hello */
    gw_sendq q;
    gw_msg *dir_pending; /* latest-wins directory snapshot */
    unsigned n_state_pending;
    unsigned rr; /* round-robin start among subscriptions */
    unsigned char *rx;
    size_t rx_len, rx_cap;
    int rx_binary;
    int64_t rx_ns; /* first fragment of the frame in rx received (the per-hop trace only) */
    double tokens, last_refill;
    unsigned strikes;       /* rate-limit violations in a row */
    int close_code;         /* nonzero: close at the next writeable */
    int linger_code;        /* nonzero: close once the send queue is drained */
    int authed;             /* has said hello (counts toward max_clients) */
    double opened_at;       /* gw_now() at the upgrade (hello deadline) */
    unsigned bad_tokens;    /* unknown tokens tried on this connection */
    uint64_t serial;        /* unique per connection (async replies find it) */
    unsigned async_pending; /* requests on the request thread; reading paused */
    char close_reason[64];
    int peer_closed;    /* the peer sent a close frame */
    double last_pong;   /* gw_now() of the upgrade or the peer's last pong: what lws's
                           validity timer (ping_s, hangup_s) counts from */
    struct gw_fox *fox; /* non-NULL: a foxglove.websocket.v1 connection (gw_foxglove.c) */
    struct gw_conn *next;
} gw_conn;

/* A backend call run on the request thread (gw_async.c). */
typedef enum {
    GW_JOB_CREATE,
    GW_JOB_DESTROY,
    GW_JOB_TIME,
    GW_JOB_TAKE,
    GW_JOB_RELEASE,   /* no answer: the local lease is already dropped */
    GW_JOB_WANT_RATE, /* no answer */
    GW_JOB_REPORT     /* an exercise run's report (gw_instructor.c): re-simulates, seconds */
} gw_job_kind;

typedef struct gw_job {
    gw_job_kind kind;
    gw_iid iid;           /* instance */
    char id[GW_ID_MAX];   /* iid in decimal (replies) */
    uint64_t session;     /* backend client number of the asking session */
    uint64_t conn_serial; /* connection paused for it; 0 = nobody waits for an answer */
    gw_request req;       /* the request (owned: freed with the job), or zeroed */
    gw_time_op time_op;
    double arg; /* time-control argument, or the publish rate (Hz) */
    int rc;     /* result, filled by the request thread */
    gw_error err;
    gw_iid out_id;  /* create: the new instance */
    char *path;     /* report: the recording's path (owned) */
    json_t *result; /* report: the reply body built on the request thread (owned) */
    struct gw_job *next;
} gw_job;

typedef struct gw_async {
    pthread_t thread;
    int running;
    pthread_mutex_t mu; /* guards the two lists and stop */
    pthread_cond_t cv;
    gw_job *todo, *todo_tail; /* FIFO */
    gw_job *done;             /* newest first */
    int stop;
} gw_async;

struct fs_gateway {
    gw_config cfg;
    gw_backend be;
    struct lws_context *ctx;
    /* The context other threads may wake (NULL before start and from the
     * moment stop begins tearing it down), under wake_mu: a read lock for
     * each waker, so wakers never wait for each other, the write lock for
     * stop. */
    pthread_rwlock_t wake_mu;
    struct lws_context *wake_ctx;
    struct lws_vhost *vhost;
    int port;
    pthread_t thread;
    int thread_started;
    atomic_int stop;
    atomic_int wake_pending;
    atomic_int wake_deferred; /* a state came with defer_wake since the last flush */
    atomic_int dir_dirty;
    atomic_int started;
    atomic_int async_done;
    gw_async async;
    uint64_t next_conn_serial;

    gw_inst *insts;
    gw_session *sessions;
    gw_conn *conns;
    unsigned n_conns, n_sessions;
    unsigned n_authed;      /* connections that have said hello */
    gw_sendq_budget queued; /* bytes in every client's send queue */
    uint64_t next_session_num;
    json_t *directory; /* last instance list */
    lws_sorted_usec_list_t sweep_sul;
    lws_retry_bo_t retry;
    struct lws_protocols protocols[4];
    char origin_defaults[4][96];
    gw_metrics m;
    struct fs_recorder *recorder; /* the record op's recorder, or NULL (gw_record.c) */
    struct fs_live *live;         /* live exercises, or NULL (gw_exercise.c) */
    gw_iid frozen[GW_MAX_FROZEN]; /* instances an instructor froze (gw_instructor.c) */
    unsigned n_frozen;
    /* /metrics' own instance listing, at most one per second (gw_http.c) */
    json_t *metrics_dir;
    double metrics_dir_t;
    /* a reloaded config waiting for the service thread (gw_reload.c) */
    struct gw_config *_Atomic reload_pending;
    /* The per-hop trace file (gw_trace.h), or NULL: off. Service thread. */
    FILE *trace;
    unsigned trace_sweeps;
};

double gw_now(void); /* CLOCK_MONOTONIC, s */
/* Wake the service thread; any thread, any time (a no-op once stopping). */
void gw_wake(struct fs_gateway *gw);

/* gw_record.c: the record op (admin; this process's engine instances). */
int gw_op_record(gw_conn *c, const gw_request *r, gw_error *e);
/* gw_record.c: replay and replay_seek (admin; recordings in the record dir). */
int gw_op_replay(gw_conn *c, const gw_request *r, gw_error *e);

/* gw_instructor.c: fault, freeze, unfreeze, report (admin); the faults
 * list_models names; nonzero (with e) when r would resume, step or
 * lock-step an instance an instructor froze. */
int gw_op_instructor(gw_conn *c, gw_request *r, gw_error *e);
/* The report of the exercise run recorded at path (named name in the
 * reply): scores the recording (re-simulating it) and renders the HTML.
 * Touches no gateway state: the request thread runs it (gw_async.c). */
int gw_instructor_report(const char *path, const char *name, json_t **reply, gw_error *e);
json_t *gw_describe_faults(const fs_model *m);
int gw_frozen_refuses(gw_conn *c, const gw_request *r, gw_error *e);

/* gw_exercise.c: exercise_start / _stop / _list (admin); the station a
 * hello names (added to its reply); the live exercise events, sent to their
 * station and to admins (service thread, at each wake-up). */
int gw_op_exercise(gw_conn *c, const gw_request *r, gw_error *e);
void gw_exercise_hello(gw_session *s, const gw_request *r, json_t *reply);
void gw_exercise_poll(struct fs_gateway *gw);

/* gw_lifecycle.c: a connection's start (after the upgrade; wsi may be NULL
 * in tests) and end (its session detached, freed at once with grace 0);
 * connections without hello past the deadline closed. */
gw_conn *gw_conn_open(struct fs_gateway *gw, struct lws *wsi);
void gw_conn_closed(struct fs_gateway *gw, gw_conn *c);
void gw_close_silent(struct fs_gateway *gw, double now);

/* gw_conn.c: queueing to one client (never drops replies/errors). */
void gw_conn_send(gw_conn *c, json_t *j);                          /* steals j */
void gw_conn_reply(gw_conn *c, const gw_request *r, json_t *body); /* steals body (may be NULL) */
/* The same answers as JSON, for one that waits for its session's resume
 * (NULL only when memory is out). */
json_t *gw_answer_reply(const gw_request *r, json_t *body); /* steals body */
json_t *gw_answer_error(const gw_request *r, gw_op op, const gw_error *e);
void gw_conn_error(gw_conn *c, const gw_request *r, gw_op op, const gw_error *e);
void gw_conn_close(gw_conn *c, int code, const char *reason); /* now; unsent replies dropped */
/* Close after what is queued (e.g. the error that says why) has been sent. */
void gw_conn_close_after_replies(gw_conn *c, int code, const char *reason);
int gw_conn_writeable(gw_conn *c); /* -1: close now */

/* gw_reload.c: swap in a pending reload (service thread). */
void gw_reload_apply(fs_gateway *gw);

/* gw_dispatch.c */
void gw_dispatch(gw_conn *c, const char *text, size_t len);
/* One message's worth of c's token bucket (rate_per_s, burst): 0 when empty. */
int gw_conn_rate_ok(gw_conn *c);
/* The reply body of a successful create. */
json_t *gw_created_reply(gw_iid id, const char *model);

/* gw_session.c */
gw_session *gw_session_new(struct fs_gateway *gw, gw_role role, const char *name,
                           const char *token);
gw_session *gw_session_find(struct fs_gateway *gw, const char *sid);
void gw_session_attach(gw_session *s, gw_conn *c);
/* The connection is gone (reason: an fs_hold_reason, why): its leased
 * machines hold, the grace period starts. */
void gw_session_detach(gw_session *s, int reason);
/* After the hello that resumed s: send what was parked for it, in order. */
void gw_session_deliver_parked(gw_session *s);
/* Ends the session for good: its machines hold for `reason` as their leases
 * end; subscriptions go. */
void gw_session_free(struct fs_gateway *gw, gw_session *s, int reason);
void gw_session_sweep(struct fs_gateway *gw); /* free expired detached sessions */
/* Whether one more session may open with token (at most
 * max_sessions_per_token); makes room by freeing that token's oldest
 * detached session. 0 when all of them are attached. */
int gw_session_room_for_token(struct fs_gateway *gw, const char *token);
/* Whether session s was opened with token (every byte compared, so the
 * time taken tells little about s's token). */
int gw_session_token_is(const gw_session *s, const char *token);
gw_lease *gw_session_lease(gw_session *s, gw_iid id);
/* Record a lease the backend granted (cmd: command_size bytes, taken). */
void gw_session_add_lease(struct fs_gateway *gw, gw_session *s, gw_inst *in, unsigned char *cmd);
void gw_session_drop_lease(struct fs_gateway *gw, gw_session *s, gw_lease *l, int tell_backend);
gw_sub *gw_session_sub(gw_session *s, gw_iid id);
/* A new subscription of s to in (a state every 1/rate_hz s; 0: every
 * publication) with these fields; NULL with e (the limit, memory). The
 * caller checks that s has none to in yet and releases in on failure. */
gw_sub *gw_session_add_sub(struct fs_gateway *gw, gw_session *s, gw_inst *in, double rate_hz,
                           const gw_mask *mask, gw_error *e);
void gw_session_drop_sub(struct fs_gateway *gw, gw_session *s, gw_sub *sub);

/* gw_fanout.c */
gw_inst *gw_inst_get(struct fs_gateway *gw, gw_iid id, gw_error *err); /* find or create */
int gw_inst_add_sub(struct fs_gateway *gw, gw_inst *in, gw_sub *sub, gw_error *err);
void gw_inst_release(struct fs_gateway *gw, gw_inst *in); /* free if unused */
void gw_inst_remove_sub(struct fs_gateway *gw, gw_inst *in, gw_sub *sub);
/* Tell the backend the publication rate in's subscribers need now (off the
 * service thread when that may block); see want_rate in gw_backend.h. */
void gw_want_rate(struct fs_gateway *gw, gw_inst *in, double hz);
/* A subscription of in came, went or changed its rate: ask for what the
 * remaining ones need, if that differs from what was asked. */
void gw_inst_rates_changed(struct fs_gateway *gw, gw_inst *in);
void gw_fanout(struct fs_gateway *gw);            /* move fresh states to subscribers */
void gw_directory_refresh(struct fs_gateway *gw); /* re-list, notify watchers */
void gw_sink_on_state(void *cookie, const gw_state_in *st);
void gw_sink_on_directory(void *ctx);
void gw_sink_on_flush(void *ctx);

/* gw_async.c: blocking backend calls off the service thread. */
int gw_async_start(struct fs_gateway *gw);
void gw_async_stop(struct fs_gateway *gw); /* runs what is queued, then joins */
/* Whether a call about instance id (options != NULL: a create with these
 * options instead) may block, and so must go through the request thread. */
int gw_async_blocks(struct fs_gateway *gw, gw_iid id, const gw_create_opts *options);
gw_job *gw_job_new(gw_job_kind kind, gw_iid id, uint64_t session);
/* Queue j; with c, pause reading from c until j is answered. */
void gw_async_submit(struct fs_gateway *gw, gw_conn *c, gw_job *j);
void gw_async_complete(struct fs_gateway *gw); /* service thread: answer finished jobs */
/* Destroy an instance created for a session that no longer exists (on the
 * request thread when the backend blocks); nobody is answered. */
void gw_destroy_orphan(struct fs_gateway *gw, gw_iid id);

/* gw_http.c */
/* The /metrics text (service thread; never lists instances: see gw_http.c). */
size_t gw_metrics_text(struct fs_gateway *gw, char *buf, size_t cap);
int gw_http(struct lws *wsi, enum lws_callback_reasons reason, void *user, void *in, size_t len);

#endif
