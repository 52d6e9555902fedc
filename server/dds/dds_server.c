/* dds_server.c — setup, state publication and command intake of the DDS
 * adapter (dds_server.h). Requests: dds_requests.c; directory: dds_directory.c. */
#include "dds_server_int.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "catalog.h"
#include "fs_thread.h"

fs_client_id fs_dds_client_hash(const char *name, const dds_guid_t *participant)
{
    uint64_t h = 1469598103934665603ull;
    for (const unsigned char *p = (const unsigned char *)name; *p; p++) {
        h ^= *p;
        h *= 1099511628211ull;
    }
    h ^= 0xff; /* separator: no name is a prefix of name + GUID */
    h *= 1099511628211ull;
    for (size_t i = 0; i < sizeof participant->v; i++) {
        h ^= participant->v[i];
        h *= 1099511628211ull;
    }
    h &= 0x00FFFFFFFFFFFFFFull;
    if (h == 0)
        h = 1;
    return FS_CLIENT_ID(FS_TRANSPORT_DDS, h);
}

static int machine_index(const fs_dds_server *s, const fs_model *m)
{
    for (int i = 0; i < FS_WIRE_N_MACHINES; i++)
        if (s->have_map[i] && s->maps[i].model == m)
            return i;
    return -1;
}

/* ---- state: engine worker threads ---------------------------------------- */

/* Large enough for either machine's IDL state sample. */
typedef union {
    fieldsim_ForwarderState f;
    fieldsim_ShovelState s;
} any_state;

/* What the workers (and, for unregisters, control threads) hand to the
 * publisher thread: a whole IDL sample, plain data (no pointers). */
enum { PUB_WRITE = 0, PUB_UNREGISTER = 1 };
typedef struct pub_item {
    int kind, machine;
    any_state sample;
} pub_item;

/* DEFAULT: 2048 states in flight (about 2 MB): 40 ms of 1000 instances at
 * 50 Hz before a publisher that fell behind drops the newest. */
#define PUBQ_CAPACITY 2048
/* The reply writer's offered deadline (see fs_dds_server_create): long
 * enough never to be missed by a server that answers at all. */
#define REPLY_DEADLINE DDS_SECS(365LL * 24 * 3600)

static void *publisher_main(void *arg)
{
    fs_dds_server *s = arg;
    pub_item it;
    for (;;) {
        while (fs_dds_pubq_pop(&s->pubq, &it)) {
            dds_entity_t w = s->state_writer[it.machine];
            if (it.kind == PUB_WRITE) {
                /* Nobody to receive it (volatile: a reader that matches later
                 * would not get it either): no serialisation, no send. At
                 * 100 instances published every step that was a third of a
                 * core spent on nothing, beside the workers and the gateway
                 * (docs/benchmarks.md). */
                if (atomic_load_explicit(&s->state_readers[it.machine], memory_order_relaxed) ==
                    0) {
                    atomic_fetch_add_explicit(&s->n_states_unread, 1, memory_order_relaxed);
                    continue;
                }
                /* Best-effort, keep-last 1: never waits for a reader. */
                if (dds_write(w, &it.sample) == DDS_RETCODE_OK)
                    atomic_fetch_add_explicit(&s->n_states, 1, memory_order_relaxed);
            } else {
                /* An instance that never published (destroyed at once) is
                 * not registered: the error then is expected and harmless. */
                (void)dds_unregister_instance(w, &it.sample);
            }
        }
        /* Stop only once drained: an unregister queued before stop is done. */
        if (atomic_load(&s->pub_stop))
            break;
        fs_dds_pubq_wait(&s->pubq, 100000000);
    }
    return NULL;
}

static void on_state(void *user, const fs_state_record *rec)
{
    fs_dds_server *s = user;
    int mi = machine_index(s, rec->model);
    if (mi < 0)
        return;
    /* No reader: not even the conversion, on the worker's step path. */
    if (atomic_load_explicit(&s->state_readers[mi], memory_order_relaxed) == 0) {
        atomic_fetch_add_explicit(&s->n_states_unread, 1, memory_order_relaxed);
        return;
    }
    const fs_wire_types *t = s->maps[mi].types;
    pub_item it;
    it.kind = PUB_WRITE;
    it.machine = mi;
    memset(&it.sample, 0, t->state_size);
    *fs_wire_state_instance(t, &it.sample) = FS_DDS_GID(s->server_id, rec->id);
    fieldsim_StateHeader *h = fs_wire_state_hdr(t, &it.sample);
    h->step = rec->step;
    h->sim_time = rec->sim_time;
    h->cmd_seq = rec->cmd_seq;
    /* the mode at this publication comes with the record: no lookup here */
    if (rec->status == FS_STATUS_PAUSED)
        h->flags |= fieldsim_FLAG_PAUSED;
    if (rec->lockstep)
        h->flags |= fieldsim_FLAG_LOCKSTEP;
    if (rec->lease_holder)
        h->flags |= fieldsim_FLAG_CONTROLLED;
    fs_wire_obs_to_state(&s->maps[mi], rec->obs, &it.sample);
    if (s->write_on_worker) { /* the old way, for comparison (dds_server_int.h) */
        if (dds_write(s->state_writer[mi], &it.sample) == DDS_RETCODE_OK)
            atomic_fetch_add_explicit(&s->n_states, 1, memory_order_relaxed);
        return;
    }
    /* The worker's part ends here: a copy into the queue, never a wait.
     * A state showing a new command (its controller waits for it) wakes the
     * publisher now; the others wait for the end of the worker's pass
     * (on_pass_end), so the publisher wakes once per pass and not once per
     * state, each wake-up taking a core from the worker mid-pass. */
    int rc =
        rec->cmd_fresh ? fs_dds_pubq_push(&s->pubq, &it) : fs_dds_pubq_push_quiet(&s->pubq, &it);
    if (rc != 0)
        atomic_fetch_add_explicit(&s->n_states_dropped, 1, memory_order_relaxed);
    else if (!rec->cmd_fresh)
        atomic_store(&s->pub_deferred, true);
}

/* A worker's pass is over: wake the publisher for the states it left queued.
 * Any worker's call serves every worker's deferred states: the item stores,
 * the flag store, this exchange and the publisher's sleep announcement are
 * all sequentially consistent, so a publisher that this call finds awake
 * sees every item queued before the flag was set. */
static void on_pass_end(void *user)
{
    fs_dds_server *s = user;
    if (atomic_load_explicit(&s->pub_deferred, memory_order_relaxed) &&
        atomic_exchange(&s->pub_deferred, false))
        fs_dds_pubq_wake(&s->pubq);
}

/* A destroyed instance's state key is unregistered from the state writer.
 * A DDS writer keeps every key it has written registered (its instance
 * table, and an ALIVE instance in every matched reader: the gateway's own
 * DDS client, remote stations) until it is unregistered; without this each
 * instance ever created stayed in those tables for the life of the server,
 * and the heap grew with create/destroy churn (found with heaptrack over the
 * soak rig). Unregistering also disposes it (the writer's default
 * autodispose), so readers drop it too. The engine delivers DESTROYED after
 * the worker has let go of the instance, so every state write for it is in
 * the publisher's queue already: the unregister goes through the same queue,
 * behind them (a write after it would register the key again). A control
 * thread may wait here for room; a worker never does. */
static void unregister_state(fs_dds_server *s, const fs_instance_info *info)
{
    int mi = machine_index(s, info->model);
    if (mi < 0)
        return;
    pub_item it;
    it.kind = PUB_UNREGISTER;
    it.machine = mi;
    memset(&it.sample, 0, s->maps[mi].types->state_size);
    *fs_wire_state_instance(s->maps[mi].types, &it.sample) = FS_DDS_GID(s->server_id, info->id);
    struct timespec ts = {0, 200000};
    while (fs_dds_pubq_push(&s->pubq, &it) != 0 && s->pub_started)
        nanosleep(&ts, NULL);
}

static void on_event(void *user, fs_lifecycle_event ev, const fs_instance_info *info)
{
    fs_dds_server *s = user;
    if (ev == FS_EVENT_DESTROYED && info) {
        unregister_state(s, info);
        /* Here, not in the DDS destroy request: an instance destroyed any
         * other way (the gateway, a lock-step fallback) kept its overrides
         * text in the table for the life of the server. */
        fs_dds_overrides_forget(s, info->id);
    }
    atomic_store(&s->dirty, true);
    if (s->wake)
        dds_set_guardcondition(s->wake, true);
}

/* ---- commands: Cyclone's receive thread ----------------------------------- */

typedef union {
    fieldsim_ForwarderCommand f;
    fieldsim_ShovelCommand s;
} any_command;

#define CMD_BATCH     8
#define MAX_MODEL_CMD 4096

static bool all_finite(const fs_wire_map *m, const void *sample)
{
    for (unsigned i = 0; i < m->n_cmd; i++) {
        if (!m->cmd[i].is_f64)
            continue;
        const char *p = (const char *)sample + m->cmd[i].wire_off;
        for (size_t j = 0; j < m->cmd[i].bytes / sizeof(double); j++) {
            double v;
            memcpy(&v, p + j * sizeof v, sizeof v);
            if (!isfinite(v))
                return false;
        }
    }
    return true;
}

/* The engine client id of a command's sender: its client_id string bound to
 * the participant of the writer it came from (dds_peers.h). A sender
 * without a name is identified by its writer. false when the writer is no
 * longer known (the sample is dropped). */
static bool command_sender(fs_dds_server *s, int mi, dds_entity_t reader,
                           const dds_sample_info_t *info, const char *client_id, fs_client_id *out)
{
    fs_dds_peer peer;
    if (!fs_dds_peer_lookup(&s->cmd_peers[mi], reader, info->publication_handle, &peer))
        return false;
    char anon[40];
    const char *name = client_id;
    if (!name[0]) {
        snprintf(anon, sizeof anon, "writer-%llx", (unsigned long long)info->publication_handle);
        name = anon;
    }
    *out = fs_dds_client_hash(name, &peer.participant);
    return true;
}

static void take_commands(fs_dds_server *s, int mi, dds_entity_t reader)
{
    const fs_wire_map *m = &s->maps[mi];
    const fs_wire_types *t = m->types;
    any_command buf[CMD_BATCH];
    void *ptrs[CMD_BATCH];
    dds_sample_info_t infos[CMD_BATCH];
    _Alignas(max_align_t) unsigned char cmd[MAX_MODEL_CMD];
    for (int i = 0; i < CMD_BATCH; i++)
        ptrs[i] = &buf[i];
    for (;;) {
        int n = dds_take(reader, ptrs, infos, CMD_BATCH, CMD_BATCH);
        if (n <= 0)
            return;
        for (int i = 0; i < n; i++) {
            if (!infos[i].valid_data)
                continue;
            atomic_fetch_add_explicit(&s->n_commands, 1, memory_order_relaxed);
            uint64_t gid = *fs_wire_command_instance(t, &buf[i]);
            if (FS_DDS_GID_SERVER(gid) != s->server_id)
                continue; /* another server's instance: not ours to count */
            fs_instance_id id = FS_DDS_GID_LOCAL(gid);
            fieldsim_CommandHeader *h = fs_wire_command_hdr(t, &buf[i]);
            h->client_id[sizeof h->client_id - 1] = '\0';
            fs_instance_info ii;
            if (fs_engine_instance_info(s->engine, id, &ii) != FS_OK || ii.model != m->model ||
                m->model->command_size > sizeof cmd || !all_finite(m, &buf[i])) {
                atomic_fetch_add_explicit(&s->n_commands_dropped, 1, memory_order_relaxed);
                continue;
            }
            fs_client_id sender;
            if (!command_sender(s, mi, reader, &infos[i], h->client_id, &sender)) {
                atomic_fetch_add_explicit(&s->n_commands_dropped, 1, memory_order_relaxed);
                continue;
            }
            memset(cmd, 0, m->model->command_size);
            fs_wire_command_from_wire(m, &buf[i], cmd);
            if (fs_engine_command(s->engine, id, sender, h->seq, cmd, m->model->command_size) !=
                FS_OK)
                atomic_fetch_add_explicit(&s->n_commands_dropped, 1, memory_order_relaxed);
        }
    }
}

/* A state writer's matched readers, for the publisher's skip (Cyclone's
 * thread that handles discovery). */
static void on_state_matched(dds_entity_t writer, const dds_publication_matched_status_t st,
                             void *arg)
{
    (void)writer;
    fs_dds_cmd_ctx *ctx = arg;
    fs_dds_server *s = atomic_load_explicit(&ctx->s, memory_order_acquire);
    int mi = atomic_load_explicit(&ctx->machine, memory_order_acquire);
    atomic_store_explicit(&s->state_readers[mi], (int)st.current_count, memory_order_relaxed);
}

/* The listener's argument names the machine: the callback may run before
 * dds_create_reader has returned the reader's handle to us. */
static void on_command_data(dds_entity_t reader, void *arg)
{
    fs_dds_cmd_ctx *ctx = arg;
    fs_dds_server *s = atomic_load_explicit(&ctx->s, memory_order_acquire);
    take_commands(s, atomic_load_explicit(&ctx->machine, memory_order_acquire), reader);
}

/* ---- service thread --------------------------------------------------------- */

static double mono_s(void)
{
    return (double)fs_engine_now_ns() * 1e-9;
}

static void *service_main(void *arg)
{
    fs_dds_server *s = arg;
    const double period = s->cfg.directory_period_s;
    const double liveness_period = 0.2, event_coalesce = 0.02;
    double next_all = mono_s(), next_live = next_all + liveness_period, next_event = 0;
    dds_attach_t trig[4];
    while (!atomic_load(&s->stop)) {
        double now = mono_s();
        double until = next_all < next_live ? next_all : next_live;
        if (atomic_load(&s->dirty) && next_event < until)
            until = next_event;
        double wait = until - now;
        if (wait < 0)
            wait = 0;
        dds_waitset_wait(s->waitset, trig, 4, (dds_duration_t)(wait * 1e9));
        dds_set_guardcondition(s->wake, false);
        if (atomic_load(&s->stop))
            break;
        fs_dds_handle_requests(s);
        now = mono_s();
        if (now >= next_all) {
            atomic_store(&s->dirty, false);
            fs_dds_directory_sync(s, true);
            next_all = now + period;
        } else if (atomic_load(&s->dirty) && now >= next_event) {
            atomic_store(&s->dirty, false);
            fs_dds_directory_sync(s, false);
            next_event = now + event_coalesce;
        }
        if (now >= next_live) {
            fs_dds_check_liveness(s);
            next_live = now + liveness_period;
        }
    }
    return NULL;
}

/* ---- setup ------------------------------------------------------------------ */

static uint32_t derive_server_id(const char *host)
{
    uint64_t h = 1469598103934665603ull;
    char buf[128];
    snprintf(buf, sizeof buf, "%s/%ld/%lld", host, (long)getpid(), (long long)fs_engine_now_ns());
    for (const unsigned char *p = (const unsigned char *)buf; *p; p++) {
        h ^= *p;
        h *= 1099511628211ull;
    }
    uint32_t id = (uint32_t)(h ^ (h >> 32));
    return id ? id : 1;
}

#define CHECK_ENTITY(e, what)                                                                      \
    do {                                                                                           \
        if ((e) < 0) {                                                                             \
            snprintf(err, errlen, "DDS: cannot create %s: %s", what, dds_strretcode(e));           \
            goto fail;                                                                             \
        }                                                                                          \
    } while (0)

fs_dds_server *fs_dds_server_create(fs_engine *engine, const fs_dds_server_config *cfg, char *err,
                                    size_t errlen)
{
    fs_dds_server *s = calloc(1, sizeof *s);
    if (!s) {
        snprintf(err, errlen, "out of memory");
        return NULL;
    }
    s->engine = engine;
    s->cfg = *cfg;
    if (!(s->cfg.directory_period_s > 0))
        s->cfg.directory_period_s = 1.0;
    s->listener_handle = -1;
    s->start_ns = fs_engine_now_ns();
    pthread_mutex_init(&s->overrides_lock, NULL);
    for (int i = 0; i < FS_WIRE_N_MACHINES; i++)
        fs_dds_peer_cache_init(&s->cmd_peers[i]);
    fs_dds_peer_cache_init(&s->req_peers);
    if (gethostname(s->host, sizeof s->host - 1) != 0)
        snprintf(s->host, sizeof s->host, "unknown");
    s->server_id = cfg->server_id ? cfg->server_id : derive_server_id(s->host);

    for (int i = 0; i < FS_WIRE_N_MACHINES; i++) {
        const fs_model *model = fs_catalog_find(fs_wire_machines[i].machine);
        if (!model)
            continue;
        char why[512];
        if (fs_wire_map_build(&s->maps[i], model, &fs_wire_machines[i], why, sizeof why) != 0)
            fprintf(stderr,
                    "fieldsimd: dds: %s: IDL and model disagree (%s); those fields are "
                    "not on the wire\n",
                    model->name, why);
        s->have_map[i] = true;
    }

    fs_dds_default_uri();
    s->participant = dds_create_participant((dds_domainid_t)cfg->domain, NULL, NULL);
    CHECK_ENTITY(s->participant, "participant (check CYCLONEDDS_URI and the domain id)");
    fs_dds_fill_freelists(s->participant);
    if (fs_dds_keyref_init(&s->keyref, s->participant) != 0)
        fprintf(stderr, "fieldsimd: dds: cannot reach Cyclone's instance map; every instance "
                        "and client will leave about 280 bytes there (dds_keyref.c)\n");
    dds_qos_t *qs = fs_dds_qos_state(), *qc = fs_dds_qos_command(), *qr = fs_dds_qos_request(),
              *qd = fs_dds_qos_directory();
    /* Readers of what clients write (commands, requests) purge the instances
     * of writers that are gone: without it every departed client (and every
     * destroyed instance it commanded) left an empty instance in the reader
     * cache, and the server's memory grew with client churn (soak rig). */
    dds_qos_t *qcr = dds_create_qos(), *qrr = dds_create_qos();
    dds_copy_qos(qcr, qc);
    dds_copy_qos(qrr, qr);
    dds_qset_reader_data_lifecycle(qcr, DDS_SECS(2), DDS_SECS(2));
    dds_qset_reader_data_lifecycle(qrr, DDS_SECS(2), DDS_SECS(2));
    /* Requests come in the default partition (a domain without security) or
     * in the partition of the sender's role (dds_peers.h). */
    static const char *const request_partitions[] = {"", FS_DDS_PARTITION_ADMIN,
                                                     FS_DDS_PARTITION_OPERATOR};
    dds_qset_partition(qrr, 3, (const char **)request_partitions);
    for (int i = 0; i < FS_WIRE_N_MACHINES; i++) {
        if (!s->have_map[i])
            continue;
        atomic_store_explicit(&s->cmd_ctx[i].machine, i, memory_order_release);
        atomic_store_explicit(&s->cmd_ctx[i].s, s, memory_order_release);
        dds_listener_t *cl = dds_create_listener(&s->cmd_ctx[i]);
        dds_lset_data_available(cl, on_command_data);
        const fs_wire_types *t = &fs_wire_machines[i];
        dds_entity_t ts =
            dds_create_topic(s->participant, t->state_desc, t->state_topic, NULL, NULL);
        dds_entity_t tc =
            dds_create_topic(s->participant, t->command_desc, t->command_topic, NULL, NULL);
        dds_listener_t *wl = dds_create_listener(&s->cmd_ctx[i]);
        dds_lset_publication_matched(wl, on_state_matched);
        s->state_writer[i] = ts < 0 ? ts : dds_create_writer(s->participant, ts, qs, wl);
        dds_delete_listener(wl);
        s->command_reader[i] = tc < 0 ? tc : dds_create_reader(s->participant, tc, qcr, cl);
        dds_delete_listener(cl);
    }
    dds_entity_t treq =
        dds_create_topic(s->participant, &fieldsim_Request_desc, FS_DDS_TOPIC_REQUEST, NULL, NULL);
    dds_entity_t trep =
        dds_create_topic(s->participant, &fieldsim_Reply_desc, FS_DDS_TOPIC_REPLY, NULL, NULL);
    dds_entity_t tii = dds_create_topic(s->participant, &fieldsim_InstanceInfo_desc,
                                        FS_DDS_TOPIC_INSTANCE_INFO, NULL, NULL);
    dds_entity_t tsi = dds_create_topic(s->participant, &fieldsim_ServerInfo_desc,
                                        FS_DDS_TOPIC_SERVER_INFO, NULL, NULL);
    s->request_reader = treq < 0 ? treq : dds_create_reader(s->participant, treq, qrr, NULL);
    /* The reply writer offers a deadline it never misses in practice (a
     * year), for one side effect: Cyclone 0.10 keeps a reliable writer's
     * history only while a remote reliable reader is matched, unless the
     * writer has a finite deadline (q_transmit.c, insert_sample_in_whc).
     * Without it, a reply written while its client was there put the
     * client's key in the history's instance index, and the unregister
     * after the client had gone (client_forget), with no remote reader
     * left, never reached the history: about 850 bytes per departed DDS
     * client stayed for the life of the server (test_dds_reply_churn).
     * With a deadline every write and unregister goes through the history
     * (a sample nobody needs is dropped from it at once). Readers request
     * no deadline (infinite), which any offered one satisfies. */
    dds_qos_t *qrw = dds_create_qos();
    dds_copy_qos(qrw, qr);
    dds_qset_deadline(qrw, REPLY_DEADLINE);
    s->reply_writer = trep < 0 ? trep : dds_create_writer(s->participant, trep, qrw, NULL);
    dds_delete_qos(qrw);
    s->info_writer = tii < 0 ? tii : dds_create_writer(s->participant, tii, qd, NULL);
    s->server_writer = tsi < 0 ? tsi : dds_create_writer(s->participant, tsi, qd, NULL);
    dds_delete_qos(qs);
    dds_delete_qos(qc);
    dds_delete_qos(qr);
    dds_delete_qos(qd);
    dds_delete_qos(qcr);
    dds_delete_qos(qrr);
    for (int i = 0; i < FS_WIRE_N_MACHINES; i++) {
        if (!s->have_map[i])
            continue;
        CHECK_ENTITY(s->state_writer[i], "state writer");
        CHECK_ENTITY(s->command_reader[i], "command reader");
    }
    CHECK_ENTITY(s->request_reader, "request reader");
    CHECK_ENTITY(s->reply_writer, "reply writer");
    CHECK_ENTITY(s->info_writer, "InstanceInfo writer");
    CHECK_ENTITY(s->server_writer, "ServerInfo writer");

    s->waitset = dds_create_waitset(s->participant);
    CHECK_ENTITY(s->waitset, "waitset");
    s->wake = dds_create_guardcondition(s->participant);
    CHECK_ENTITY(s->wake, "guard condition");
    s->request_cond = dds_create_readcondition(s->request_reader, DDS_ANY_STATE);
    CHECK_ENTITY(s->request_cond, "read condition");
    dds_waitset_attach(s->waitset, s->wake, 0);
    dds_waitset_attach(s->waitset, s->request_cond, 1);

    if (fs_dds_pubq_init(&s->pubq, PUBQ_CAPACITY, sizeof(pub_item)) != 0) {
        snprintf(err, errlen, "out of memory (state queue)");
        goto fail;
    }
    if (pthread_create(&s->pub_thread, NULL, publisher_main, s) != 0) {
        snprintf(err, errlen, "cannot start the DDS publisher thread");
        goto fail;
    }
    s->pub_started = true;
    fs_thread_name(s->pub_thread, "fs-dds-publish");
    int sched_err = fs_thread_set_rt_priority(s->pub_thread, s->cfg.rt_priority);
    if (sched_err) {
        snprintf(err, errlen, "DDS publisher thread SCHED_FIFO %d not permitted: %s%s",
                 s->cfg.rt_priority, strerror(sched_err),
                 sched_err == EPERM ? " (needs CAP_SYS_NICE)" : "");
        goto fail;
    }
    const char *how = getenv("FIELDSIM_DDS_STATE_WRITES");
    s->write_on_worker = how && strcmp(how, "worker") == 0;
    if (s->write_on_worker)
        fprintf(stderr, "fieldsimd: dds: state writes on the workers "
                        "(FIELDSIM_DDS_STATE_WRITES=worker, for comparison)\n");
    fs_listener l = {
        .on_state = on_state, .on_event = on_event, .user = s, .on_pass_end = on_pass_end};
    s->listener_handle = fs_engine_add_listener(engine, &l);
    if (s->listener_handle < 0) {
        snprintf(err, errlen, "engine: cannot add a listener: %s",
                 fs_engine_strerror(s->listener_handle));
        goto fail;
    }
    return s;
fail:
    fs_dds_server_destroy(s);
    return NULL;
}

int fs_dds_server_start(fs_dds_server *s, char *err, size_t errlen)
{
    if (pthread_create(&s->thread, NULL, service_main, s) != 0) {
        snprintf(err, errlen, "cannot start the DDS service thread");
        return -1;
    }
    s->thread_started = true;
    fs_thread_name(s->thread, "fs-dds-service");
    return 0;
}

uint32_t fs_dds_server_id(const fs_dds_server *s)
{
    return s->server_id;
}

void fs_dds_server_note_overrides(fs_dds_server *s, fs_instance_id id, const char *json)
{
    if (!json || !json[0])
        return;
    char *copy = strdup(json);
    if (!copy)
        return;
    pthread_mutex_lock(&s->overrides_lock);
    if (s->n_overrides == s->cap_overrides) {
        size_t cap = s->cap_overrides ? 2 * s->cap_overrides : 16;
        fs_dds_overrides *n = realloc(s->overrides, cap * sizeof *n);
        if (!n) {
            pthread_mutex_unlock(&s->overrides_lock);
            free(copy);
            return;
        }
        s->overrides = n;
        s->cap_overrides = cap;
    }
    s->overrides[s->n_overrides++] = (fs_dds_overrides){id, copy};
    pthread_mutex_unlock(&s->overrides_lock);
}

void fs_dds_overrides_get(fs_dds_server *s, fs_instance_id id, char *buf, size_t len)
{
    buf[0] = '\0';
    pthread_mutex_lock(&s->overrides_lock);
    for (size_t i = 0; i < s->n_overrides; i++)
        if (s->overrides[i].id == id)
            snprintf(buf, len, "%s", s->overrides[i].json);
    pthread_mutex_unlock(&s->overrides_lock);
}

void fs_dds_overrides_forget(fs_dds_server *s, fs_instance_id id)
{
    pthread_mutex_lock(&s->overrides_lock);
    for (size_t i = 0; i < s->n_overrides; i++)
        if (s->overrides[i].id == id) {
            free(s->overrides[i].json);
            s->overrides[i] = s->overrides[--s->n_overrides];
            break;
        }
    pthread_mutex_unlock(&s->overrides_lock);
}

void fs_dds_server_stats_get(fs_dds_server *s, fs_dds_server_stats *out)
{
    out->requests = atomic_load(&s->n_requests);
    out->replies_error = atomic_load(&s->n_replies_error);
    out->duplicates = atomic_load(&s->n_duplicates);
    out->commands = atomic_load(&s->n_commands);
    out->commands_dropped = atomic_load(&s->n_commands_dropped);
    out->states_written = atomic_load(&s->n_states);
    out->states_dropped = atomic_load(&s->n_states_dropped);
    out->states_unread = atomic_load(&s->n_states_unread);
}

void fs_dds_server_destroy(fs_dds_server *s)
{
    if (!s)
        return;
    if (s->thread_started) {
        atomic_store(&s->stop, true);
        dds_set_guardcondition(s->wake, true);
        pthread_join(s->thread, NULL);
    }
    /* No engine callback may run once the writers are gone. */
    if (s->listener_handle >= 0)
        fs_engine_remove_listener(s->engine, s->listener_handle);
    /* After the listener: every queued write and unregister is done first. */
    if (s->pub_started) {
        atomic_store(&s->pub_stop, true);
        fs_dds_pubq_kick(&s->pubq);
        pthread_join(s->pub_thread, NULL);
        s->pub_started = false;
    }
    fs_dds_pubq_fini(&s->pubq);
    if (s->participant > 0) {
        /* Stop command intake before the rest goes. */
        for (int i = 0; i < FS_WIRE_N_MACHINES; i++)
            if (s->command_reader[i] > 0)
                dds_set_listener(s->command_reader[i], NULL);
        if (s->info_writer > 0 && s->server_writer > 0)
            fs_dds_directory_dispose_all(s);
        dds_delete(s->participant);
    }
    for (size_t i = 0; i < s->n_overrides; i++)
        free(s->overrides[i].json);
    free(s->overrides);
    free(s->published);
    free(s->list);
    free(s->alive);
    pthread_mutex_destroy(&s->overrides_lock);
    for (int i = 0; i < FS_WIRE_N_MACHINES; i++)
        fs_dds_peer_cache_destroy(&s->cmd_peers[i]);
    fs_dds_peer_cache_destroy(&s->req_peers);
    free(s);
}
