/* recorder.c — engine instances into MCAP files (see recorder.h for the
 * threads and the channel layout; docs/recording.md for the why). */
#define _GNU_SOURCE
#include "recorder.h"

#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <sched.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "live_replay.h"
#include "mcap_buf.h"
#include "mcap_writer.h"
#include "rec_json.h"
#include "rec_ring.h"

#define WRITER_PERIOD_NS   10000000   /* drain every 10 ms [P] */
#define FLUSH_PERIOD_NS    1000000000 /* a chunk at least every 1 s: what a crash loses [P] */
#define LIVENESS_PERIOD_NS 200000000  /* look for destroyed instances every 0.2 s [P] */
#define MAX_FINISHED       64         /* finished recordings kept for list [P] */
#define ATTACH_BATCH       32         /* taps attached per hold of mu [P] */

/* One record from a tap, as queued (followed by the state or command). */
typedef struct rec_item {
    uint32_t size, kind;
    uint64_t step, seq, client, n;
    int64_t wall_ns;
    double rtf;
    int32_t paused, lockstep;
} rec_item;

enum { CH_SETUP, CH_COMMAND, CH_STATE, CH_EVENT, N_CH };

typedef struct rec_inst {
    struct rec_file *file;
    fs_instance_id id;
    const fs_model *model;
    void *params, *state0, *obs;
    double dt;
    uint64_t sample_every; /* steps between /state messages */
    fs_tap tap;
    const fs_tap *tee; /* also hears every tap event (fs_recorder_start_tee), or NULL */
    fs_rec_ring ring;
    atomic_int overflow;
    atomic_uint_least64_t dropped;
    int attached, gone;
    uint64_t last_step; /* the step of the newest record drained (the "destroyed" event's) */
    uint16_t ch[N_CH];
    uint32_t seq[N_CH];
} rec_inst;

typedef struct rec_file {
    uint32_t id;
    char path[512];
    double state_hz;
    fs_mcap_writer *w;
    rec_inst *inst;
    unsigned n;
    int active, stop_req, done;
    char error[160];
    uint64_t messages, bytes;
    int64_t last_flush_ns, last_live_ns;
    uint16_t schema_event, schema_setup;
} rec_file;

struct fs_recorder {
    fs_engine *e;
    fs_recorder_config cfg;
    char dir[400];
    int listener;
    pthread_t thread;
    pthread_mutex_t mu;
    pthread_cond_t cv; /* writer wakes; stop waits for `done` */
    int quit;
    rec_file **files;
    unsigned n_files, cap_files;
    uint32_t next_id;
    int64_t real_minus_mono;
    uint64_t started, failed;
    double writer_cpu_s;       /* the writer's CLOCK_THREAD_CPUTIME_ID, refreshed each pass */
    pthread_mutex_t replay_mu; /* replays[] (control threads only) */
    fs_live_replay *replays[FS_RECORDER_MAX_REPLAYS];
};

/* ---- Producer side (engine worker) -------------------------------------- */

static void on_tap(void *user, const fs_tap_event *ev)
{
    rec_inst *ri = user;
    if (ri->tee) /* before any filtering: the tee sees every step */
        ri->tee->on_event(ri->tee->user, ev);
    if (atomic_load_explicit(&ri->overflow, memory_order_relaxed)) {
        atomic_fetch_add_explicit(&ri->dropped, 1, memory_order_relaxed);
        return;
    }
    const void *payload = NULL;
    size_t plen = 0;
    switch (ev->kind) {
    case FS_TAP_STEPPED:
        if (ev->step % ri->sample_every != 0)
            return;
        /* fall through */
    case FS_TAP_RESET:
        payload = ev->state;
        plen = ri->model->state_size;
        break;
    case FS_TAP_BEGIN: /* state, then the command in force */
        payload = ev->state;
        plen = ri->model->state_size + ri->model->command_size;
        break;
    case FS_TAP_COMMAND:
        payload = ev->command;
        plen = ri->model->command_size;
        break;
    case FS_TAP_FAULT:
        payload = ev->fault;
        plen = sizeof *ev->fault;
        break;
    default:
        break;
    }
    size_t size = FS_REC_ALIGN(sizeof(rec_item) + plen);
    uint64_t head;
    unsigned char *slot = fs_rec_ring_reserve(&ri->ring, size, &head);
    if (!slot) { /* the writer is behind (slow disk): stop, never wait */
        atomic_store_explicit(&ri->overflow, 1, memory_order_relaxed);
        atomic_fetch_add_explicit(&ri->dropped, 1, memory_order_relaxed);
        return;
    }
    rec_item it = {.size = (uint32_t)size,
                   .kind = (uint32_t)ev->kind,
                   .step = ev->step,
                   .seq = ev->seq,
                   .client = ev->client,
                   .n = ev->n,
                   .wall_ns = ev->wall_ns,
                   .rtf = ev->rtf,
                   .paused = ev->paused,
                   .lockstep = ev->lockstep};
    memcpy(slot, &it, sizeof it);
    if (ev->kind == FS_TAP_BEGIN) {
        memcpy(slot + sizeof it, ev->state, ri->model->state_size);
        memcpy(slot + sizeof it + ri->model->state_size, ev->command, ri->model->command_size);
    } else if (plen) {
        memcpy(slot + sizeof it, payload, plen);
    }
    fs_rec_ring_commit(&ri->ring, head);
}

/* ---- Encoding (writer thread) ------------------------------------------- */

static uint64_t log_time(const fs_recorder *r, int64_t mono_ns)
{
    return (uint64_t)(mono_ns + r->real_minus_mono);
}

static void file_fail(fs_recorder *r, rec_file *f, const char *why)
{
    if (!f->error[0]) {
        snprintf(f->error, sizeof f->error, "%s", why);
        r->failed++;
    }
}

static void emit(fs_recorder *r, rec_file *f, rec_inst *ri, int ch, int64_t mono_ns,
                 const fs_buf *b)
{
    if (f->error[0] || b->oom)
        return;
    uint64_t t = log_time(r, mono_ns);
    if (fs_mcap_write(f->w, ri->ch[ch], ri->seq[ch]++, t, t, b->p, b->n) != 0) {
        file_fail(r, f, fs_mcap_error(f->w));
        return;
    }
    f->messages++;
}

static void put_event_head(fs_buf *b, const char *kind, uint64_t step, int *first)
{
    fs_buf_u8(b, '{');
    fs_rec_put_str(b, "kind", kind, first);
    fs_rec_put_u64(b, "step", step, first);
}

static void write_event(fs_recorder *r, rec_file *f, rec_inst *ri, const char *kind, uint64_t step,
                        int64_t mono, const char *reason)
{
    fs_buf b = {0};
    int first = 1;
    put_event_head(&b, kind, step, &first);
    if (reason)
        fs_rec_put_str(&b, "reason", reason, &first);
    fs_buf_u8(&b, '}');
    emit(r, f, ri, CH_EVENT, mono, &b);
    fs_buf_free(&b);
}

static void write_state(fs_recorder *r, rec_file *f, rec_inst *ri, uint64_t step, int64_t mono,
                        const void *state)
{
    const fs_model *m = ri->model;
    m->observe(ri->params, state, ri->obs);
    char hash[20];
    snprintf(hash, sizeof hash, "%016llx", (unsigned long long)fs_rec_hash(state, m->state_size));
    fs_buf b = {0};
    int first = 1;
    fs_buf_u8(&b, '{');
    fs_rec_put_u64(&b, "step", step, &first);
    fs_rec_put_num(&b, "sim_time", (double)step * ri->dt, &first);
    fs_rec_put_str(&b, "state_hash", hash, &first);
    fs_rec_put_fields(&b, m->obs_fields, m->n_obs_fields, ri->obs, &first);
    fs_buf_u8(&b, '}');
    emit(r, f, ri, CH_STATE, mono, &b);
    fs_buf_free(&b);
}

static void write_setup(fs_recorder *r, rec_file *f, rec_inst *ri, const rec_item *it,
                        const void *state)
{
    const fs_model *m = ri->model;
    fs_buf b = {0};
    int first = 1;
    fs_buf_u8(&b, '{');
    fs_rec_put_str(&b, "machine", m->name, &first);
    fs_rec_put_u64(&b, "instance", ri->id, &first);
    fs_rec_put_num(&b, "dt", ri->dt, &first);
    fs_rec_put_u64(&b, "begin_step", it->step, &first);
    fs_rec_put_num(&b, "state_hz", f->state_hz, &first);
    fs_rec_put_u64(&b, "sample_every", ri->sample_every, &first);
    fs_rec_put_u64(&b, "params_size", m->params_size, &first);
    fs_rec_put_u64(&b, "state_size", m->state_size, &first);
    fs_rec_put_u64(&b, "command_size", m->command_size, &first);
    fs_rec_put_id(&b, "lease_holder", it->client, &first);
    fs_rec_put_b64(&b, "params", ri->params, m->params_size, &first);
    fs_rec_put_b64(&b, "initial_state", ri->state0, m->state_size, &first);
    fs_rec_put_b64(&b, "begin_state", state, m->state_size, &first);
    fs_rec_put_b64(&b, "begin_command", (const unsigned char *)state + m->state_size,
                   m->command_size, &first);
    fs_buf_u8(&b, '}');
    emit(r, f, ri, CH_SETUP, it->wall_ns, &b);
    fs_buf_free(&b);
    write_state(r, f, ri, it->step, it->wall_ns, state);
}

static void write_command(fs_recorder *r, rec_file *f, rec_inst *ri, const rec_item *it,
                          const void *cmd)
{
    const fs_model *m = ri->model;
    fs_buf b = {0};
    int first = 1;
    fs_buf_u8(&b, '{');
    fs_rec_put_u64(&b, "step", it->step, &first);
    fs_rec_put_u64(&b, "seq", it->seq, &first);
    fs_rec_put_id(&b, "client", it->client, &first);
    fs_rec_put_fields(&b, m->command_fields, m->n_command_fields, cmd, &first);
    fs_rec_put_b64(&b, "raw", cmd, m->command_size, &first);
    fs_buf_u8(&b, '}');
    emit(r, f, ri, CH_COMMAND, it->wall_ns, &b);
    fs_buf_free(&b);
}

static void write_item(fs_recorder *r, rec_file *f, rec_inst *ri, const rec_item *it)
{
    const void *payload = (const unsigned char *)it + sizeof *it;
    fs_buf b = {0};
    int first = 1;
    switch ((fs_tap_kind)it->kind) {
    case FS_TAP_BEGIN:
        write_setup(r, f, ri, it, payload);
        break;
    case FS_TAP_COMMAND:
        write_command(r, f, ri, it, payload);
        break;
    case FS_TAP_STEPPED:
        write_state(r, f, ri, it->step, it->wall_ns, payload);
        break;
    case FS_TAP_RESET:
        put_event_head(&b, "reset", 0, &first);
        fs_rec_put_u64(&b, "steps_before", it->n, &first);
        fs_buf_u8(&b, '}');
        emit(r, f, ri, CH_EVENT, it->wall_ns, &b);
        write_state(r, f, ri, 0, it->wall_ns, payload);
        break;
    case FS_TAP_MODE:
        put_event_head(&b, "mode", it->step, &first);
        fs_rec_put_str(&b, "status",
                       it->lockstep ? "lockstep"
                       : it->paused ? "paused"
                                    : "running",
                       &first);
        fs_rec_put_num(&b, "rtf", it->rtf, &first);
        fs_buf_u8(&b, '}');
        emit(r, f, ri, CH_EVENT, it->wall_ns, &b);
        break;
    case FS_TAP_BATCH:
        put_event_head(&b, "step_request", it->step, &first);
        fs_rec_put_u64(&b, "n", it->n, &first);
        fs_buf_u8(&b, '}');
        emit(r, f, ri, CH_EVENT, it->wall_ns, &b);
        break;
    case FS_TAP_FAULT: {
        /* By name, as the replay and the reports read it back. */
        fs_fault fl;
        memcpy(&fl, payload, sizeof fl);
        const fs_fault_kind *k = &ri->model->fault_kinds[fl.kind];
        put_event_head(&b, "fault", it->step, &first);
        fs_rec_put_str(&b, "fault", k->name, &first);
        fs_rec_put_str(&b, "target", k->targets[fl.target], &first);
        fs_rec_put_str(&b, "action", fl.clear ? "clear" : "inject", &first);
        fs_rec_put_num(&b, "value", fl.value, &first);
        fs_buf_u8(&b, '}');
        emit(r, f, ri, CH_EVENT, it->wall_ns, &b);
        break;
    }
    case FS_TAP_LEASE:
        put_event_head(&b, "lease", it->step, &first);
        fs_rec_put_id(&b, "holder", it->client, &first);
        fs_buf_u8(&b, '}');
        emit(r, f, ri, CH_EVENT, it->wall_ns, &b);
        break;
    }
    fs_buf_free(&b);
}

/* ---- Channels ------------------------------------------------------------ */

static const char *const STATE_INTS[] = {"step", NULL};
static const char *const STATE_STRS[] = {"state_hash", NULL};
static const char *const CMD_INTS[] = {"step", "seq", NULL};
static const char *const CMD_STRS[] = {"client", "raw", NULL};

static uint16_t add_schema_text(fs_mcap_writer *w, const char *name, char *text)
{
    uint16_t id = text ? fs_mcap_add_schema(w, name, "jsonschema", text, strlen(text)) : 0;
    free(text);
    return id;
}

static int add_channels(rec_file *f, rec_inst *ri)
{
    const fs_model *m = ri->model;
    char name[128], topic[128];
    if (!f->schema_event) {
        static const fs_field ev_nums[] = {
            {"rtf", FS_FIELD_F64, 0, 1, "1",
             "real-time factor (mode events; 0 = as fast as possible)"},
            {"value", FS_FIELD_F64, 0, 1, "1", "fault events: the fault's size (its unit)"}};
        static const char *const ev_ints[] = {"step", "n", "steps_before", NULL};
        static const char *const ev_strs[] = {"kind",  "status", "reason", "holder",
                                              "fault", "target", "action", NULL};
        f->schema_event =
            add_schema_text(f->w, "fieldsim.Event",
                            fs_rec_schema("fieldsim.Event", "time control and recorder events",
                                          ev_nums, 2, ev_ints, ev_strs, 0));
        static const fs_field su_nums[] = {
            {"dt", FS_FIELD_F64, 0, 1, "s", "fixed step"},
            {"state_hz", FS_FIELD_F64, 0, 1, "Hz", "state sample rate asked for (0: every step)"}};
        static const char *const su_ints[] = {"instance",    "begin_step", "sample_every",
                                              "params_size", "state_size", "command_size",
                                              NULL};
        static const char *const su_strs[] = {"machine",     "params",        "initial_state",
                                              "begin_state", "begin_command", "lease_holder",
                                              NULL};
        f->schema_setup = add_schema_text(
            f->w, "fieldsim.Setup",
            fs_rec_schema("fieldsim.Setup",
                          "machine, params and states to re-simulate from (raw blocks in base64)",
                          su_nums, 2, su_ints, su_strs, 1));
    }
    snprintf(name, sizeof name, "fieldsim.%s.State", m->name);
    /* sim_time first, then the observation fields */
    fs_field *sf = malloc((m->n_obs_fields + 1u) * sizeof *sf);
    if (!sf)
        return -1;
    sf[0] = (fs_field){"sim_time", FS_FIELD_F64, 0, 1, "s", "simulated time (step * dt)"};
    memcpy(sf + 1, m->obs_fields, m->n_obs_fields * sizeof *sf);
    uint16_t s_state =
        add_schema_text(f->w, name,
                        fs_rec_schema(name, "observation fields by name", sf, m->n_obs_fields + 1u,
                                      STATE_INTS, STATE_STRS, 1));
    free(sf);
    snprintf(name, sizeof name, "fieldsim.%s.Command", m->name);
    uint16_t s_cmd = add_schema_text(
        f->w, name,
        fs_rec_schema(name, "command fields by name, as applied at step", m->command_fields,
                      m->n_command_fields, CMD_INTS, CMD_STRS, 1));
    char id[16];
    snprintf(id, sizeof id, "%u", ri->id);
    const char *keys[] = {"machine", "instance"};
    const char *vals[] = {m->name, id};
    static const char *const suffix[N_CH] = {"setup", "command", "state", "event"};
    uint16_t schema[N_CH] = {f->schema_setup, s_cmd, s_state, f->schema_event};
    for (int c = 0; c < N_CH; c++) {
        snprintf(topic, sizeof topic, "/fieldsim/%u/%s", ri->id, suffix[c]);
        ri->ch[c] = fs_mcap_add_channel(f->w, schema[c], topic, "json", keys, vals, 2);
        if (!schema[c] || !ri->ch[c])
            return -1;
    }
    return 0;
}

/* ---- Writer thread ------------------------------------------------------- */

static void detach_all(fs_recorder *r, rec_file *f)
{
    for (unsigned i = 0; i < f->n; i++) {
        if (f->inst[i].attached) {
            (void)fs_engine_set_tap(r->e, f->inst[i].id, NULL);
            f->inst[i].attached = 0;
        }
    }
}

/* Write what the queue holds now, not what arrives meanwhile: a producer
 * faster than the writer must not keep it here forever (then the queue
 * fills and the overflow path stops the recording, as it should). */
static void drain(fs_recorder *r, rec_file *f, rec_inst *ri)
{
    uint64_t until = atomic_load_explicit(&ri->ring.head, memory_order_acquire);
    const unsigned char *p;
    while (atomic_load_explicit(&ri->ring.tail, memory_order_relaxed) < until &&
           (p = fs_rec_ring_peek(&ri->ring)) != NULL) {
        rec_item it;
        memcpy(&it, p, sizeof it);
        if (!f->error[0])
            write_item(r, f, ri, (const rec_item *)p);
        ri->last_step = it.step;
        fs_rec_ring_pop(&ri->ring, it.size);
    }
}

static void finish(fs_recorder *r, rec_file *f)
{
    detach_all(r, f);
    for (unsigned i = 0; i < f->n; i++)
        drain(r, f, &f->inst[i]);
    if (f->w) {
        f->bytes = fs_mcap_bytes(f->w);
        if (fs_mcap_close(f->w) != 0 && !f->error[0])
            file_fail(r, f, "closing the file failed");
        f->w = NULL;
    }
    for (unsigned i = 0; i < f->n; i++) {
        rec_inst *ri = &f->inst[i];
        free(ri->ring.buf);
        free(ri->params);
        free(ri->state0);
        free(ri->obs);
        ri->ring.buf = NULL;
        ri->params = ri->state0 = ri->obs = NULL;
    }
    f->active = 0;
    f->done = 1;
}

static void service(fs_recorder *r, rec_file *f, int64_t now)
{
    int all_gone = 1;
    int check_live = now - f->last_live_ns >= LIVENESS_PERIOD_NS;
    if (check_live)
        f->last_live_ns = now;
    for (unsigned i = 0; i < f->n; i++) {
        rec_inst *ri = &f->inst[i];
        drain(r, f, ri);
        if (atomic_load_explicit(&ri->overflow, memory_order_relaxed) && !f->error[0]) {
            char why[160];
            snprintf(why, sizeof why,
                     "instance %u: recording queue full (disk too slow); recording stopped",
                     ri->id);
            write_event(r, f, ri, "error", 0, now, why);
            file_fail(r, f, why);
        }
        if (check_live && !ri->gone) {
            fs_instance_info info;
            if (fs_engine_instance_info(r->e, ri->id, &info) == FS_ENOINST) {
                ri->gone = 1;
                ri->attached = 0; /* destroy detached it */
                drain(r, f, ri);
                /* Not info.step: the instance is gone, so the lookup filled
                 * nothing (it was stack garbage, often above 2^63). */
                write_event(r, f, ri, "destroyed", ri->last_step, now, NULL);
            }
        }
        all_gone &= ri->gone;
    }
    if (!f->error[0] && now - f->last_flush_ns >= FLUSH_PERIOD_NS) {
        f->last_flush_ns = now;
        if (fs_mcap_flush(f->w) != 0)
            file_fail(r, f, fs_mcap_error(f->w));
    }
    if (f->w)
        f->bytes = fs_mcap_bytes(f->w);
    if (f->error[0] || all_gone || f->stop_req)
        finish(r, f);
}

static void *writer_main(void *arg)
{
    fs_recorder *r = arg;
    pthread_mutex_lock(&r->mu);
    while (!r->quit) {
        int64_t now = fs_engine_now_ns();
        for (unsigned i = 0; i < r->n_files; i++)
            if (r->files[i]->active)
                service(r, r->files[i], now);
        pthread_cond_broadcast(&r->cv);
        struct timespec ts;
        clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
        r->writer_cpu_s = (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
        clock_gettime(CLOCK_REALTIME, &ts);
        ts.tv_nsec += WRITER_PERIOD_NS;
        if (ts.tv_nsec >= 1000000000) {
            ts.tv_sec++;
            ts.tv_nsec -= 1000000000;
        }
        pthread_cond_timedwait(&r->cv, &r->mu, &ts);
    }
    for (unsigned i = 0; i < r->n_files; i++)
        if (r->files[i]->active)
            finish(r, r->files[i]);
    pthread_cond_broadcast(&r->cv);
    pthread_mutex_unlock(&r->mu);
    return NULL;
}

/* ---- Control ------------------------------------------------------------- */

void fs_recorder_config_default(fs_recorder_config *c)
{
    memset(c, 0, sizeof *c);
    c->state_hz = 50.0;
    c->compress = 1;
}

static void on_engine_event(void *user, fs_lifecycle_event ev, const fs_instance_info *info)
{
    fs_recorder *r = user;
    if (ev != FS_EVENT_CREATED || !r->cfg.record_all)
        return;
    char err[160];
    if (fs_recorder_start(r, &info->id, 1, NULL, -1, NULL, NULL, 0, err, sizeof err) != 0)
        fprintf(stderr, "fieldsimd: recording instance %u: %s\n", info->id, err);
}

fs_recorder *fs_recorder_create(fs_engine *e, const fs_recorder_config *c, char *err, size_t errlen)
{
    fs_recorder *r = calloc(1, sizeof *r);
    if (!r || !e) {
        snprintf(err, errlen, "recorder: %s", e ? "out of memory" : "no engine");
        free(r);
        return NULL;
    }
    if (c)
        r->cfg = *c;
    else
        fs_recorder_config_default(&r->cfg);
    if (r->cfg.state_hz < 0)
        r->cfg.state_hz = 50.0;
    if (!isfinite(r->cfg.state_hz)) {
        snprintf(err, errlen, "recorder: state_hz must be a finite number");
        free(r);
        return NULL;
    }
    r->cfg.queue_bytes = FS_REC_ALIGN(r->cfg.queue_bytes); /* 0: sized per instance */
    snprintf(r->dir, sizeof r->dir, "%s", r->cfg.dir && r->cfg.dir[0] ? r->cfg.dir : ".");
    r->cfg.dir = r->dir;
    r->e = e;
    r->next_id = 1;
    struct timespec real, mono;
    clock_gettime(CLOCK_REALTIME, &real);
    clock_gettime(CLOCK_MONOTONIC, &mono);
    r->real_minus_mono =
        ((int64_t)real.tv_sec - (int64_t)mono.tv_sec) * 1000000000 + (real.tv_nsec - mono.tv_nsec);
    pthread_mutex_init(&r->mu, NULL);
    pthread_mutex_init(&r->replay_mu, NULL);
    pthread_condattr_t ca;
    pthread_condattr_init(&ca);
    pthread_cond_init(&r->cv, &ca);
    pthread_condattr_destroy(&ca);
    if (pthread_create(&r->thread, NULL, writer_main, r) != 0) {
        snprintf(err, errlen, "recorder: cannot start its thread");
        pthread_mutex_destroy(&r->mu);
        pthread_mutex_destroy(&r->replay_mu);
        pthread_cond_destroy(&r->cv);
        free(r);
        return NULL;
    }
    fs_listener l = {.on_event = on_engine_event, .user = r};
    r->listener = fs_engine_add_listener(e, &l);
    if (r->listener < 0) {
        snprintf(err, errlen, "recorder: engine listener table full");
        fs_recorder_destroy(r);
        return NULL;
    }
    return r;
}

void fs_recorder_destroy(fs_recorder *r)
{
    if (!r)
        return;
    for (unsigned i = 0; i < FS_RECORDER_MAX_REPLAYS; i++)
        fs_live_replay_stop(r->replays[i]); /* destroys their instances */
    if (r->listener >= 0)
        fs_engine_remove_listener(r->e, r->listener);
    pthread_mutex_lock(&r->mu);
    r->quit = 1;
    pthread_cond_broadcast(&r->cv);
    pthread_mutex_unlock(&r->mu);
    pthread_join(r->thread, NULL);
    for (unsigned i = 0; i < r->n_files; i++) {
        free(r->files[i]->inst);
        free(r->files[i]);
    }
    free(r->files);
    pthread_cond_destroy(&r->cv);
    pthread_mutex_destroy(&r->mu);
    pthread_mutex_destroy(&r->replay_mu);
    free(r);
}

/* Caller holds mu. The recording (active) holding instance id, or NULL. */
static rec_file *file_of(fs_recorder *r, fs_instance_id id)
{
    for (unsigned i = 0; i < r->n_files; i++) {
        rec_file *f = r->files[i];
        for (unsigned k = 0; f->active && k < f->n; k++)
            if (f->inst[k].id == id)
                return f;
    }
    return NULL;
}

static void default_path(fs_recorder *r, const fs_model *m, fs_instance_id id, char *out,
                         size_t len)
{
    time_t now = time(NULL);
    struct tm tm;
    gmtime_r(&now, &tm);
    char stamp[32];
    strftime(stamp, sizeof stamp, "%Y%m%dT%H%M%SZ", &tm);
    struct stat st;
    for (int k = 0; k < 1000; k++) {
        if (k == 0)
            snprintf(out, len, "%s/fieldsim-%s-%u-%s.mcap", r->dir, m->name, id, stamp);
        else
            snprintf(out, len, "%s/fieldsim-%s-%u-%s-%d.mcap", r->dir, m->name, id, stamp, k);
        if (stat(out, &st) != 0)
            return;
    }
}

/* Keep the list bounded: drop the oldest finished recordings. Holds mu. */
static void prune(fs_recorder *r)
{
    unsigned finished = 0;
    for (unsigned i = 0; i < r->n_files; i++)
        finished += r->files[i]->done;
    for (unsigned i = 0; i < r->n_files && finished > MAX_FINISHED;) {
        if (r->files[i]->done) {
            free(r->files[i]->inst);
            free(r->files[i]);
            memmove(&r->files[i], &r->files[i + 1], (r->n_files - i - 1) * sizeof *r->files);
            r->n_files--;
            finished--;
        } else {
            i++;
        }
    }
}

static int inst_init(fs_recorder *r, rec_inst *ri, fs_instance_id id, double hz, char *err,
                     size_t errlen)
{
    fs_instance_info info;
    if (fs_engine_instance_info(r->e, id, &info) != FS_OK) {
        snprintf(err, errlen, "no instance %u", id);
        return FS_ENOINST;
    }
    const fs_model *m = info.model;
    ri->id = id;
    ri->model = m;
    ri->dt = info.dt;
    double k = hz > 0 ? floor(1.0 / (hz * info.dt) + 0.5) : 1.0;
    ri->sample_every = k >= 1 ? (uint64_t)k : 1;
    ri->params = malloc(m->params_size ? m->params_size : 1);
    ri->state0 = malloc(m->state_size ? m->state_size : 1);
    ri->obs = malloc(m->obs_size ? m->obs_size : 1);
    /* DEFAULT [P]: two seconds of this instance's sampled states (commands
     * and events are small beside them), 64 KiB .. 8 MiB. */
    double per_s = (double)(m->state_size + sizeof(rec_item)) / ((double)ri->sample_every * ri->dt);
    double want = 2.0 * per_s;
    want = want < 65536.0 ? 65536.0 : want > 8388608.0 ? 8388608.0 : want;
    ri->ring.cap = r->cfg.queue_bytes ? r->cfg.queue_bytes : FS_REC_ALIGN((size_t)want);
    ri->ring.buf = malloc(ri->ring.cap);
    if (!ri->params || !ri->state0 || !ri->obs || !ri->ring.buf) {
        snprintf(err, errlen, "out of memory");
        return FS_ENOMEM;
    }
    if (fs_engine_instance_setup(r->e, id, ri->params, m->params_size, ri->state0, m->state_size) !=
        FS_OK) {
        snprintf(err, errlen, "no instance %u", id);
        return FS_ENOINST;
    }
    ri->tap.on_event = on_tap;
    ri->tap.user = ri;
    return FS_OK;
}

static int start(fs_recorder *r, const fs_instance_id *ids, unsigned n, const char *path,
                 double state_hz, const fs_tap *tee, uint32_t *rec_id, char *path_out,
                 size_t path_len, char *err, size_t errlen)
{
    if (!r || !ids || n == 0 || n > 1024 || (state_hz >= 0 && !isfinite(state_hz))) {
        snprintf(err, errlen, "bad recording request");
        return FS_EINVAL;
    }
    double hz = state_hz < 0 ? r->cfg.state_hz : state_hz;
    rec_file *f = calloc(1, sizeof *f);
    rec_inst *inst = calloc(n, sizeof *inst);
    if (!f || !inst) {
        free(f);
        free(inst);
        snprintf(err, errlen, "out of memory");
        return FS_ENOMEM;
    }
    f->inst = inst;
    f->n = n;
    f->state_hz = hz;
    int rc = FS_OK;
    for (unsigned i = 0; i < n && rc == FS_OK; i++) {
        inst[i].file = f;
        inst[i].tee = tee;
        rc = inst_init(r, &inst[i], ids[i], hz, err, errlen);
        for (unsigned k = 0; k < i && rc == FS_OK; k++)
            if (ids[k] == ids[i]) {
                snprintf(err, errlen, "instance %u named twice", ids[i]);
                rc = FS_EINVAL;
            }
    }
    if (rc == FS_OK) {
        if (path)
            snprintf(f->path, sizeof f->path, "%s", path);
        else
            default_path(r, inst[0].model, ids[0], f->path, sizeof f->path);
        fs_mcap_writer_options opt = {.compression = r->cfg.compress ? FS_MCAP_ZSTD : FS_MCAP_NONE,
                                      .library = "fieldsim recorder"};
        f->w = fs_mcap_open(f->path, &opt, err, errlen);
        if (!f->w)
            rc = FS_EPERM;
    }
    for (unsigned i = 0; i < n && rc == FS_OK; i++)
        if (add_channels(f, &inst[i]) != 0) {
            snprintf(err, errlen, "%s", fs_mcap_error(f->w));
            rc = FS_ENOMEM;
        }

    pthread_mutex_lock(&r->mu);
    for (unsigned i = 0; i < n && rc == FS_OK; i++)
        if (file_of(r, ids[i])) {
            snprintf(err, errlen, "instance %u is already being recorded", ids[i]);
            rc = FS_ESTATE;
        }
    if (rc == FS_OK && r->n_files == r->cap_files) {
        unsigned cap = r->cap_files ? 2 * r->cap_files : 16;
        rec_file **nf = realloc(r->files, cap * sizeof *nf);
        if (!nf) {
            snprintf(err, errlen, "out of memory");
            rc = FS_ENOMEM;
        } else {
            r->files = nf;
            r->cap_files = cap;
        }
    }
    if (rc == FS_OK) {
        prune(r);
        f->id = r->next_id++;
        f->active = 1;
        f->last_flush_ns = f->last_live_ns = fs_engine_now_ns();
        r->files[r->n_files++] = f;
        r->started++;
        /* Attach under mu (attached is the writer's to read when it
         * finishes the file; a tap's first event only reaches the ring,
         * never this lock), but in batches: each fs_engine_set_tap waits a
         * worker pass, and the writer must drain the instances already
         * attached meanwhile (1000 at once held it off for seconds, and the
         * first queues overflowed). A file the writer finished meanwhile
         * (an error, every instance gone) gets no more taps. */
        for (unsigned i = 0; i < n; i++) {
            if (i && i % ATTACH_BATCH == 0) {
                pthread_mutex_unlock(&r->mu);
                sched_yield(); /* the writer, woken by the unlock, gets its turn */
                pthread_mutex_lock(&r->mu);
            }
            if (f->active && fs_engine_set_tap(r->e, ids[i], &inst[i].tap) == FS_OK)
                inst[i].attached = 1;
            else
                inst[i].gone = 1;
        }
    }
    pthread_mutex_unlock(&r->mu);
    if (rc != FS_OK) {
        if (f->w) {
            fs_mcap_abandon(f->w);
            remove(f->path);
        }
        for (unsigned i = 0; i < n; i++) {
            free(inst[i].ring.buf);
            free(inst[i].params);
            free(inst[i].state0);
            free(inst[i].obs);
        }
        free(inst);
        free(f);
        return rc;
    }
    if (rec_id)
        *rec_id = f->id;
    if (path_out && path_len)
        snprintf(path_out, path_len, "%s", f->path);
    return FS_OK;
}

int fs_recorder_start(fs_recorder *r, const fs_instance_id *ids, unsigned n, const char *path,
                      double state_hz, uint32_t *rec_id, char *path_out, size_t path_len, char *err,
                      size_t errlen)
{
    return start(r, ids, n, path, state_hz, NULL, rec_id, path_out, path_len, err, errlen);
}

int fs_recorder_start_tee(fs_recorder *r, fs_instance_id id, const char *path, double state_hz,
                          const fs_tap *tee, uint32_t *rec_id, char *path_out, size_t path_len,
                          char *err, size_t errlen)
{
    if (!tee || !tee->on_event) {
        snprintf(err, errlen, "bad recording request");
        return FS_EINVAL;
    }
    return start(r, &id, 1, path, state_hz, tee, rec_id, path_out, path_len, err, errlen);
}

static void fill_info(const rec_file *f, fs_recording_info *out)
{
    memset(out, 0, sizeof *out);
    out->id = f->id;
    snprintf(out->path, sizeof out->path, "%s", f->path);
    out->n_instances = f->n;
    for (unsigned i = 0; i < f->n && i < 8; i++)
        out->instances[i] = f->inst[i].id;
    out->active = f->active;
    out->messages = f->messages;
    out->bytes = f->bytes;
    for (unsigned i = 0; i < f->n; i++)
        out->dropped += atomic_load_explicit(&f->inst[i].dropped, memory_order_relaxed);
    snprintf(out->error, sizeof out->error, "%s", f->error);
}

int fs_recorder_stop(fs_recorder *r, uint32_t rec_id, fs_recording_info *info)
{
    if (!r)
        return FS_EINVAL;
    pthread_mutex_lock(&r->mu);
    rec_file *f = NULL;
    for (unsigned i = 0; i < r->n_files; i++)
        if (r->files[i]->id == rec_id)
            f = r->files[i];
    if (!f) {
        pthread_mutex_unlock(&r->mu);
        return FS_ENOINST;
    }
    if (f->active) {
        f->stop_req = 1;
        pthread_cond_broadcast(&r->cv);
        while (!f->done && !r->quit)
            pthread_cond_wait(&r->cv, &r->mu);
    }
    if (info)
        fill_info(f, info);
    pthread_mutex_unlock(&r->mu);
    return FS_OK;
}

uint32_t fs_recorder_find(fs_recorder *r, fs_instance_id id)
{
    if (!r)
        return 0;
    pthread_mutex_lock(&r->mu);
    rec_file *f = file_of(r, id);
    uint32_t rid = f ? f->id : 0;
    pthread_mutex_unlock(&r->mu);
    return rid;
}

size_t fs_recorder_list(fs_recorder *r, fs_recording_info *out, size_t cap)
{
    if (!r)
        return 0;
    pthread_mutex_lock(&r->mu);
    size_t n = r->n_files;
    for (size_t i = 0; out && i < n && i < cap; i++)
        fill_info(r->files[i], &out[i]);
    pthread_mutex_unlock(&r->mu);
    return n;
}

int fs_recorder_replay(fs_recorder *r, const char *name, uint32_t source, double rtf,
                       const fs_model *(*lookup)(const char *machine), fs_instance_id *id_out,
                       char *err, size_t errlen)
{
    if (!r || !name || strchr(name, '/') || !lookup) {
        snprintf(err, errlen, "a recording is named by its file name in the recording directory");
        return FS_EINVAL;
    }
    char path[1024];
    snprintf(path, sizeof path, "%s/%s", r->dir, name);
    pthread_mutex_lock(&r->replay_mu);
    int slot = -1;
    for (int i = 0; i < FS_RECORDER_MAX_REPLAYS; i++) {
        fs_live_replay *lr = r->replays[i];
        fs_instance_info info;
        if (lr && fs_live_replay_done(lr) &&
            fs_engine_instance_info(r->e, fs_live_replay_instance(lr), &info) == FS_ENOINST) {
            fs_live_replay_stop(lr); /* finished and its instance destroyed: reap */
            r->replays[i] = NULL;
        }
        if (!r->replays[i] && slot < 0)
            slot = i;
    }
    int rc = FS_OK;
    if (slot < 0) {
        snprintf(err, errlen, "%d replays are playing: destroy one first", FS_RECORDER_MAX_REPLAYS);
        rc = FS_EFULL;
    } else {
        r->replays[slot] =
            fs_live_replay_start(r->e, path, source, rtf, lookup, id_out, err, errlen);
        if (!r->replays[slot])
            rc = FS_EINVAL;
    }
    pthread_mutex_unlock(&r->replay_mu);
    return rc;
}

int fs_recorder_replay_seek(fs_recorder *r, fs_instance_id id, uint64_t step, char *err,
                            size_t errlen)
{
    if (!r)
        return FS_EINVAL;
    pthread_mutex_lock(&r->replay_mu);
    int rc = FS_ENOINST;
    for (int i = 0; i < FS_RECORDER_MAX_REPLAYS; i++)
        if (r->replays[i] && fs_live_replay_instance(r->replays[i]) == id)
            rc = fs_live_replay_seek(r->replays[i], step, err, errlen);
    if (rc == FS_ENOINST)
        snprintf(err, errlen, "instance %u is not a replay", id);
    pthread_mutex_unlock(&r->replay_mu);
    return rc;
}

const char *fs_recorder_dir(const fs_recorder *r)
{
    return r ? r->dir : ".";
}

void fs_recorder_get_stats(fs_recorder *r, fs_recorder_stats *out)
{
    memset(out, 0, sizeof *out);
    if (!r)
        return;
    pthread_mutex_lock(&r->mu);
    out->started = r->started;
    out->failed = r->failed;
    out->writer_cpu_s = r->writer_cpu_s;
    for (unsigned i = 0; i < r->n_files; i++) {
        rec_file *f = r->files[i];
        out->active += f->active;
        out->bytes += f->bytes;
        for (unsigned k = 0; k < f->n; k++)
            out->dropped += atomic_load_explicit(&f->inst[k].dropped, memory_order_relaxed);
    }
    pthread_mutex_unlock(&r->mu);
}
