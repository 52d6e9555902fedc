/* live.c — exercises on the live engine, scored off the step path (live.h). */
#define _GNU_SOURCE
#include "live.h"

#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "exercise.h"
#include "rec_ring.h"
#include "run.h"
#include "score.h"

#define PASS_NS         5000000LL  /* the thread's pass: every 5 ms [P] */
#define SCORE_PERIOD_NS 1000000000 /* an exercise_score event every 1 s of wall time [P] */
#define ALIVE_PERIOD_NS 200000000  /* look for a destroyed instance every 0.2 s [P] */
#define PAUSE_WAIT_NS   500000000  /* an end waits this long for the pause to land [P] */
/* The recording's /state rate: with dt 1 ms a state every 20 steps. */
#define RECORD_STATE_HZ 50.0
/* The service's own client id: it sends the start command before the lease
 * goes to the trainee. */
#define LIVE_CLIENT FS_CLIENT_ID(FS_TRANSPORT_LOCAL, 0x6c697665ull /* "live" */)

/* One tee record as queued (followed by the state, or the command, or the
 * state then the command for BEGIN). */
typedef struct live_item {
    uint32_t size, kind;
    uint64_t step;
} live_item;

typedef enum { RUN_STARTING, RUN_RUNNING, RUN_ENDED } run_state;

typedef struct live_run {
    struct fs_live *lv;
    run_state state;
    fs_exercise ex;
    fs_scorer s;
    fs_score_log log;
    fs_instance_id id;
    const fs_model *m;
    void *params, *st, *obs, *cmd;
    double dt;
    fs_tap tee;
    fs_rec_ring ring;
    atomic_int overflow;
    atomic_uint_least64_t lost;
    uint32_t rec;
    char station[64], recording[600];
    char reason[32], error[160];
    unsigned log_sent; /* log entries already sent as exercise_rule events */
    int64_t next_score_ns, next_alive_ns;
    char started_at[32]; /* UTC, ISO 8601 */
    json_t *result;      /* once ended */
} live_run;

struct fs_live {
    fs_engine *e;
    fs_recorder *r;
    char dir[512]; /* "" : names refused */
    pthread_t thread;
    pthread_mutex_t mu; /* runs[] and everything in them */
    pthread_cond_t cv;
    int quit;
    live_run *runs[FS_LIVE_MAX_RUNS];
    unsigned n_runs;
    pthread_mutex_t out_mu; /* the outbox */
    json_t *out;
    size_t n_out;
    uint64_t dropped;
    void (*notify)(void *ctx);
    void *notify_ctx;
};

/* ---- Producer side (engine worker, through the recorder's tee) ---------- */

static void on_tee(void *user, const fs_tap_event *ev)
{
    live_run *run = user;
    size_t plen = 0;
    const fs_model *m = run->m;
    switch (ev->kind) {
    case FS_TAP_BEGIN:
        plen = m->state_size + m->command_size;
        break;
    case FS_TAP_STEPPED:
    case FS_TAP_RESET:
        plen = m->state_size;
        break;
    case FS_TAP_COMMAND:
        plen = m->command_size;
        break;
    case FS_TAP_FAULT: /* in the state already; named in the result */
        plen = sizeof *ev->fault;
        break;
    default:
        return; /* mode, batch, lease: nothing the score depends on */
    }
    if (atomic_load_explicit(&run->overflow, memory_order_relaxed)) {
        atomic_fetch_add_explicit(&run->lost, 1, memory_order_relaxed);
        return;
    }
    size_t size = FS_REC_ALIGN(sizeof(live_item) + plen);
    uint64_t head;
    unsigned char *slot = fs_rec_ring_reserve(&run->ring, size, &head);
    if (!slot) { /* the scorer is behind: give up the live score, never wait */
        atomic_store_explicit(&run->overflow, 1, memory_order_relaxed);
        atomic_fetch_add_explicit(&run->lost, 1, memory_order_relaxed);
        return;
    }
    live_item it = {.size = (uint32_t)size, .kind = (uint32_t)ev->kind, .step = ev->step};
    memcpy(slot, &it, sizeof it);
    if (ev->kind == FS_TAP_BEGIN) {
        memcpy(slot + sizeof it, ev->state, m->state_size);
        memcpy(slot + sizeof it + m->state_size, ev->command, m->command_size);
    } else if (ev->kind == FS_TAP_COMMAND) {
        memcpy(slot + sizeof it, ev->command, m->command_size);
    } else if (ev->kind == FS_TAP_FAULT) {
        memcpy(slot + sizeof it, ev->fault, sizeof *ev->fault);
    } else {
        memcpy(slot + sizeof it, ev->state, m->state_size);
    }
    fs_rec_ring_commit(&run->ring, head);
}

/* ---- Events --------------------------------------------------------------- */

static void post(fs_live *lv, json_t *ev, int droppable)
{
    pthread_mutex_lock(&lv->out_mu);
    if (droppable && lv->n_out >= FS_LIVE_MAX_EVENTS) {
        lv->dropped++;
        json_decref(ev);
    } else {
        json_array_append_new(lv->out, ev);
        lv->n_out++;
    }
    pthread_mutex_unlock(&lv->out_mu);
    if (lv->notify)
        lv->notify(lv->notify_ctx);
}

static json_t *event_head(const live_run *run, const char *name)
{
    char id[16];
    snprintf(id, sizeof id, "%u", run->id);
    return json_pack("{s:s, s:s, s:s, s:o, s:s}", "type", "event", "event", name, "instance", id,
                     "station", run->station[0] ? json_string(run->station) : json_null(),
                     "exercise", run->ex.name);
}

static json_t *metric_values(const live_run *run)
{
    json_t *o = json_object();
    for (unsigned i = 0; i < run->ex.n_metrics; i++)
        json_object_set_new(o, run->ex.metrics[i].name, json_real(run->s.m[i].value));
    return o;
}

static double elapsed(const live_run *run)
{
    return run->s.started ? run->s.t - run->s.t0 : 0;
}

static void post_score(fs_live *lv, live_run *run)
{
    json_t *ev = event_head(run, "exercise_score");
    json_object_set_new(ev, "t", json_real(elapsed(run)));
    json_object_set_new(ev, "score", json_real(run->s.score));
    json_object_set_new(ev, "goal", json_boolean(run->s.goal));
    json_object_set_new(ev, "metrics", metric_values(run));
    post(lv, ev, 1);
}

/* The rules that fired since the last call, one event each. */
static void post_rules(fs_live *lv, live_run *run)
{
    for (; run->log_sent < run->log.n; run->log_sent++) {
        const fs_score_event *se = &run->log.ev[run->log_sent];
        json_t *ev = event_head(run, "exercise_rule");
        json_object_set_new(ev, "t", json_real(se->t));
        json_object_set_new(ev, "rule", json_integer(se->rule));
        json_object_set_new(ev, "message", json_string(run->ex.rules[se->rule].message));
        json_object_set_new(ev, "points", json_real(se->points));
        json_object_set_new(ev, "value", json_real(se->value));
        json_object_set_new(ev, "score", json_real(se->score));
        post(lv, ev, 0);
    }
}

/* ---- Scoring (the service's thread, or a stopper, under mu) ------------- */

static void log_events(fs_score_log *log, const fs_score_event *ev, int n)
{
    for (int i = 0; i < n; i++) {
        if (log->n < FS_SCORE_LOG_MAX)
            log->ev[log->n++] = ev[i];
        else
            log->lost++;
    }
}

/* Everything queued so far, in order; the same records the offline scorer
 * replays (run.c, off_advance): each step's observation with the command
 * that step used, until the exercise is over. 1 when the instance was
 * reset (not one exercise run any more). */
static int drain(live_run *run, uint64_t last_step)
{
    const fs_model *m = run->m;
    const unsigned char *p;
    int reset = 0;
    while ((p = fs_rec_ring_peek(&run->ring)) != NULL) {
        live_item it;
        memcpy(&it, p, sizeof it);
        const unsigned char *payload = p + sizeof it;
        switch (it.kind) {
        case FS_TAP_BEGIN:
            memcpy(run->st, payload, m->state_size);
            memcpy(run->cmd, payload + m->state_size, m->command_size);
            break;
        case FS_TAP_COMMAND:
            memcpy(run->cmd, payload, m->command_size);
            break;
        case FS_TAP_STEPPED:
            if (fs_scorer_done(&run->s) || it.step > last_step)
                break;
            memcpy(run->st, payload, m->state_size);
            m->observe(run->params, run->st, run->obs);
            fs_score_event ev[FS_EX_MAX_RULES];
            log_events(&run->log, ev,
                       fs_scorer_sample(&run->s, (double)it.step * run->dt, run->obs, run->cmd, ev,
                                        FS_EX_MAX_RULES));
            break;
        case FS_TAP_FAULT: {
            fs_fault f;
            memcpy(&f, payload, sizeof f);
            if (!fs_scorer_done(&run->s))
                fs_score_log_fault(&run->log, &run->s, m, it.step, run->dt, &f);
            break;
        }
        case FS_TAP_RESET:
            reset = 1;
            break;
        default:
            break;
        }
        fs_rec_ring_pop(&run->ring, it.size);
    }
    return reset;
}

static void sleep_ns(long ns)
{
    struct timespec ts = {ns / 1000000000L, ns % 1000000000L};
    nanosleep(&ts, NULL);
}

/* Wait (bounded) until the worker has applied the pause and taken at least
 * `step` steps; info gets the instance's info. FS_OK or FS_ENOINST. */
static int wait_paused(fs_live *lv, live_run *run, uint64_t step, fs_instance_info *info)
{
    int64_t until = fs_engine_now_ns() + PAUSE_WAIT_NS;
    int rc;
    while ((rc = fs_engine_instance_info(lv->e, run->id, info)) == FS_OK &&
           (info->status != FS_STATUS_PAUSED || info->step < step) && fs_engine_now_ns() < until)
        sleep_ns(1000000);
    return rc;
}

/* The instance paused after step P; close its recording the way the
 * offline scorer reads it. The replay re-simulates up to the last step the
 * file holds an event for (a command, or a sampled state), so the run's
 * last command goes in at step P: the trainee's lease ends (the engine
 * holds) and the hold is applied for one more step. The offline scorer
 * then sees the steps up to P, and P + 1 when that step's state is a
 * sampled one — which is what the live scorer is fed up to (the return
 * value). */
static uint64_t close_run(fs_live *lv, live_run *run, const fs_instance_info *paused)
{
    uint64_t p = paused->step;
    if (paused->lease_holder)
        fs_engine_release_control(lv->e, run->id, paused->lease_holder); /* the engine holds */
    _Alignas(16) unsigned char hold[FS_HOLD_MAX_COMMAND]; /* aligned: model->hold casts it */
    fs_instance_info info;
    if (fs_engine_hold_command(lv->e, run->id, hold, run->m->command_size) == FS_OK &&
        fs_engine_command(lv->e, run->id, LIVE_CLIENT, 2, hold, run->m->command_size) == FS_OK &&
        fs_engine_step(lv->e, run->id, 1) == FS_OK)
        wait_paused(lv, run, p + 1, &info);
    /* The recorder's sampling rule (recorder.c, inst_init): a state every
     * k steps, at the steps that are multiples of k. */
    double k = floor(1.0 / (RECORD_STATE_HZ * run->dt) + 0.5);
    uint64_t every = k >= 1 ? (uint64_t)k : 1;
    return (p + 1) % every == 0 ? p + 1 : p;
}

static void write_json_beside(const char *recording, const char *suffix, const json_t *j)
{
    char path[700];
    snprintf(path, sizeof path, "%s%s", recording, suffix);
    json_dump_file(j, path, JSON_INDENT(1) | JSON_REAL_PRECISION(17));
}

/* The run is over: the machine stops and holds, the score is final, the
 * recording is completed, the world is told. */
static void end_run(fs_live *lv, live_run *run, const char *reason, const char *error)
{
    fs_engine_pause(lv->e, run->id);
    fs_instance_info info;
    if (wait_paused(lv, run, 0, &info) == FS_OK) {
        uint64_t last = close_run(lv, run, &info);
        /* goal, time limit: the scorer is done already; a stop: every step
         * the recording holds counts */
        drain(run, last);
    }
    fs_score_event ev[FS_EX_MAX_RULES];
    log_events(&run->log, ev, fs_scorer_finish(&run->s, ev, FS_EX_MAX_RULES));
    fs_recording_info ri;
    memset(&ri, 0, sizeof ri);
    if (run->rec && fs_recorder_stop(lv->r, run->rec, &ri) == FS_OK && ri.error[0] && !error)
        error = ri.error;
    run->rec = 0;
    snprintf(run->reason, sizeof run->reason, "%s", reason);
    snprintf(run->error, sizeof run->error, "%s", error ? error : "");
    post_rules(lv, run);
    json_t *res = fs_score_result_json(&run->s, &run->log, run->station[0] ? run->station : NULL,
                                       run->recording);
    json_object_set_new(res, "reason", json_string(reason));
    json_object_set_new(res, "error", json_string(run->error));
    json_object_set_new(res, "instance", json_integer(run->id));
    write_json_beside(run->recording, ".result.json", res);
    run->result = res;
    json_t *end = event_head(run, "exercise_end");
    json_object_set_new(end, "reason", json_string(reason));
    json_object_set_new(end, "error", json_string(run->error));
    json_object_set_new(end, "score", json_real(run->s.score));
    json_object_set_new(end, "goal", json_boolean(run->s.goal));
    json_object_set_new(end, "recording", json_string(run->recording));
    json_object_set_new(end, "result", json_incref(res));
    post(lv, end, 0);
    run->state = RUN_ENDED;
    free(run->ring.buf);
    run->ring.buf = NULL;
}

static void run_free(live_run *run)
{
    if (!run)
        return;
    json_decref(run->result);
    free(run->ring.buf);
    free(run->params), free(run->st), free(run->obs), free(run->cmd);
    fs_exercise_free(&run->ex);
    free(run);
}

/* Forget the oldest ended runs beyond FS_LIVE_MAX_ENDED. */
static void prune(fs_live *lv)
{
    unsigned ended = 0;
    for (unsigned i = 0; i < lv->n_runs; i++)
        ended += lv->runs[i]->state == RUN_ENDED;
    for (unsigned i = 0; i < lv->n_runs && ended > FS_LIVE_MAX_ENDED;) {
        if (lv->runs[i]->state == RUN_ENDED) {
            run_free(lv->runs[i]);
            memmove(&lv->runs[i], &lv->runs[i + 1], (lv->n_runs - i - 1) * sizeof lv->runs[0]);
            lv->n_runs--;
            ended--;
        } else {
            i++;
        }
    }
}

static void service(fs_live *lv, live_run *run, int64_t now)
{
    if (atomic_load_explicit(&run->overflow, memory_order_relaxed)) {
        char why[160];
        snprintf(why, sizeof why,
                 "live scoring fell behind (%llu records lost); score the recording",
                 (unsigned long long)atomic_load(&run->lost));
        end_run(lv, run, "error", why);
        return;
    }
    if (drain(run, UINT64_MAX)) {
        end_run(lv, run, "error", "the instance was reset: not one exercise run any more");
        return;
    }
    post_rules(lv, run);
    if (fs_scorer_done(&run->s)) {
        end_run(lv, run, run->s.goal ? "goal" : "time_limit", NULL);
        return;
    }
    if (now >= run->next_alive_ns) {
        run->next_alive_ns = now + ALIVE_PERIOD_NS;
        fs_instance_info info;
        if (fs_engine_instance_info(lv->e, run->id, &info) == FS_ENOINST) {
            end_run(lv, run, "instance_gone", NULL);
            return;
        }
    }
    if (run->state == RUN_RUNNING && now >= run->next_score_ns) {
        run->next_score_ns = now + SCORE_PERIOD_NS;
        post_score(lv, run);
    }
}

static void *live_main(void *arg)
{
    fs_live *lv = arg;
    pthread_mutex_lock(&lv->mu);
    while (!lv->quit) {
        int64_t now = fs_engine_now_ns();
        for (unsigned i = 0; i < lv->n_runs; i++)
            if (lv->runs[i]->state != RUN_ENDED)
                service(lv, lv->runs[i], now);
        prune(lv);
        struct timespec ts;
        clock_gettime(CLOCK_MONOTONIC, &ts);
        long long ns = (long long)ts.tv_nsec + PASS_NS;
        ts.tv_sec += (time_t)(ns / 1000000000LL);
        ts.tv_nsec = (long)(ns % 1000000000LL);
        pthread_cond_timedwait(&lv->cv, &lv->mu, &ts);
    }
    pthread_mutex_unlock(&lv->mu);
    return NULL;
}

/* ---- Control -------------------------------------------------------------- */

fs_live *fs_live_create(fs_engine *e, fs_recorder *r, const char *exercises_dir, char *err,
                        size_t errlen)
{
    if (!e || !r) {
        snprintf(err, errlen, "live exercises need an engine and a recorder");
        return NULL;
    }
    fs_live *lv = calloc(1, sizeof *lv);
    if (!lv) {
        snprintf(err, errlen, "out of memory");
        return NULL;
    }
    lv->e = e;
    lv->r = r;
    snprintf(lv->dir, sizeof lv->dir, "%s", exercises_dir ? exercises_dir : "");
    lv->out = json_array();
    pthread_mutex_init(&lv->mu, NULL);
    pthread_mutex_init(&lv->out_mu, NULL);
    pthread_condattr_t ca;
    pthread_condattr_init(&ca);
    pthread_condattr_setclock(&ca, CLOCK_MONOTONIC);
    pthread_cond_init(&lv->cv, &ca);
    pthread_condattr_destroy(&ca);
    if (!lv->out || pthread_create(&lv->thread, NULL, live_main, lv) != 0) {
        snprintf(err, errlen, "cannot start the live exercise thread");
        json_decref(lv->out);
        free(lv);
        return NULL;
    }
    return lv;
}

void fs_live_destroy(fs_live *lv)
{
    if (!lv)
        return;
    pthread_mutex_lock(&lv->mu);
    lv->quit = 1;
    pthread_cond_signal(&lv->cv);
    pthread_mutex_unlock(&lv->mu);
    pthread_join(lv->thread, NULL);
    for (unsigned i = 0; i < lv->n_runs; i++) {
        if (lv->runs[i]->state != RUN_ENDED)
            end_run(lv, lv->runs[i], "server_stopping", NULL);
        run_free(lv->runs[i]);
    }
    json_decref(lv->out);
    pthread_mutex_destroy(&lv->mu);
    pthread_mutex_destroy(&lv->out_mu);
    pthread_cond_destroy(&lv->cv);
    free(lv);
}

void fs_live_set_notify(fs_live *lv, void (*notify)(void *ctx), void *ctx)
{
    lv->notify = notify;
    lv->notify_ctx = ctx;
}

static int plain_name(const char *s)
{
    if (!s || !s[0] || s[0] == '.' || strlen(s) > 64)
        return 0;
    for (const char *p = s; *p; p++)
        if (!((*p >= 'a' && *p <= 'z') || (*p >= 'A' && *p <= 'Z') || (*p >= '0' && *p <= '9') ||
              *p == '-' || *p == '_' || *p == '.'))
            return 0;
    return 1;
}

int fs_live_exercise_path(const fs_live *lv, const char *name, char *out, size_t cap, char *err,
                          size_t errlen)
{
    if (!lv->dir[0]) {
        snprintf(err, errlen, "this server has no exercises directory: send the exercise itself");
        return -1;
    }
    if (!plain_name(name)) {
        snprintf(err, errlen,
                 "\"exercise\": a name is letters, digits, '-', '_', '.' (not a path)");
        return -1;
    }
    if ((size_t)snprintf(out, cap, "%s/%s.json", lv->dir, name) >= cap) {
        snprintf(err, errlen, "\"exercise\": name too long");
        return -1;
    }
    return 0;
}

/* exercise-<name>-<instance>-<UTC>.mcap in the recording directory; the
 * name's characters outside [A-Za-z0-9_-] become '_'. */
static void recording_path(fs_live *lv, live_run *run, char *out, size_t cap)
{
    char name[FS_EX_NAME];
    snprintf(name, sizeof name, "%s", run->ex.name);
    for (char *p = name; *p; p++)
        if (!((*p >= 'a' && *p <= 'z') || (*p >= 'A' && *p <= 'Z') || (*p >= '0' && *p <= '9') ||
              *p == '-' || *p == '_'))
            *p = '_';
    time_t now = time(NULL);
    struct tm tm;
    gmtime_r(&now, &tm);
    char stamp[32];
    strftime(stamp, sizeof stamp, "%Y%m%dT%H%M%SZ", &tm);
    strftime(run->started_at, sizeof run->started_at, "%Y-%m-%dT%H:%M:%SZ", &tm);
    snprintf(out, cap, "%s/exercise-%s-%u-%s.mcap", fs_recorder_dir(lv->r), name, run->id, stamp);
}

int fs_live_start(fs_live *lv, const json_t *doc, const char *station, fs_live_started *out,
                  int *bad_request, char *err, size_t errlen)
{
    *bad_request = 0;
    memset(out, 0, sizeof *out);
    if (station && strlen(station) >= sizeof(((live_run *)0)->station)) {
        *bad_request = 1;
        snprintf(err, errlen, "\"station\": too long");
        return -1;
    }
    live_run *run = calloc(1, sizeof *run);
    if (!run) {
        snprintf(err, errlen, "out of memory");
        return -1;
    }
    run->lv = lv;
    if (fs_exercise_parse(doc, &run->ex, err, errlen) != 0) {
        *bad_request = 1;
        free(run);
        return -1;
    }
    const fs_model *m = run->ex.model;
    run->m = m;
    if (m->command_size > FS_HOLD_MAX_COMMAND) {
        snprintf(err, errlen, "%s: command too large", m->name);
        run_free(run);
        return -1;
    }
    run->params = fs_exercise_params(&run->ex, err, errlen);
    if (!run->params) {
        *bad_request = 1;
        run_free(run);
        return -1;
    }
    run->st = malloc(m->state_size), run->obs = malloc(m->obs_size);
    run->cmd = malloc(m->command_size);
    fs_instance_options o;
    fs_instance_options_default(&o);
    o.start_paused = 1;
    run->dt = o.dt;
    /* DEFAULT [P]: two seconds of every step's state; 1 .. 64 MiB. */
    double want = 2.0 / o.dt * (double)FS_REC_ALIGN(sizeof(live_item) + m->state_size);
    want = want < 1048576.0 ? 1048576.0 : want > 67108864.0 ? 67108864.0 : want;
    run->ring.cap = FS_REC_ALIGN((size_t)want);
    run->ring.buf = malloc(run->ring.cap);
    if (!run->st || !run->obs || !run->cmd || !run->ring.buf) {
        snprintf(err, errlen, "out of memory");
        run_free(run);
        return -1;
    }
    snprintf(run->station, sizeof run->station, "%s", station ? station : "");
    fs_scorer_init(&run->s, &run->ex);
    run->tee.on_event = on_tee;
    run->tee.user = run;

    pthread_mutex_lock(&lv->mu);
    unsigned running = 0;
    for (unsigned i = 0; i < lv->n_runs; i++)
        running += lv->runs[i]->state != RUN_ENDED;
    if (running >= FS_LIVE_MAX_RUNS - FS_LIVE_MAX_ENDED || lv->n_runs >= FS_LIVE_MAX_RUNS) {
        prune(lv);
        if (lv->n_runs >= FS_LIVE_MAX_RUNS || running >= FS_LIVE_MAX_RUNS - FS_LIVE_MAX_ENDED) {
            pthread_mutex_unlock(&lv->mu);
            snprintf(err, errlen, "%u exercises are running (the limit)", running);
            run_free(run);
            return -1;
        }
    }
    int rc = fs_engine_create_instance(lv->e, m, run->params, &o, &run->id);
    if (rc != FS_OK) {
        pthread_mutex_unlock(&lv->mu);
        snprintf(err, errlen, "create: %s", fs_engine_strerror(rc));
        run_free(run);
        return -1;
    }
    char path[600], used[600] = "";
    recording_path(lv, run, path, sizeof path);
    char why[200];
    rc = fs_recorder_start_tee(lv->r, run->id, path, RECORD_STATE_HZ, &run->tee, &run->rec, used,
                               sizeof used, why, sizeof why);
    uint32_t all = rc == FS_ESTATE ? fs_recorder_find(lv->r, run->id) : 0;
    if (all) { /* "record.all" took it at its creation: the exercise's recording instead */
        fs_recorder_stop(lv->r, all, NULL);
        rc = fs_recorder_start_tee(lv->r, run->id, path, RECORD_STATE_HZ, &run->tee, &run->rec,
                                   used, sizeof used, why, sizeof why);
    }
    if (rc != FS_OK) {
        pthread_mutex_unlock(&lv->mu);
        fs_engine_destroy_instance(lv->e, run->id);
        snprintf(err, errlen, "recording: %s", why);
        run_free(run);
        return -1;
    }
    snprintf(run->recording, sizeof run->recording, "%s", used);
    write_json_beside(run->recording, ".exercise.json", doc);
    fs_exercise_start_command(&run->ex, run->params, out->command);
    fs_engine_command(lv->e, run->id, LIVE_CLIENT, 1, out->command, m->command_size);
    run->state = RUN_STARTING;
    lv->runs[lv->n_runs++] = run;
    out->instance = run->id;
    out->command_size = m->command_size;
    snprintf(out->exercise, sizeof out->exercise, "%s", run->ex.name);
    snprintf(out->machine, sizeof out->machine, "%s", m->name);
    snprintf(out->recording, sizeof out->recording, "%s", run->recording);
    pthread_mutex_unlock(&lv->mu);
    return 0;
}

static live_run *find_run(fs_live *lv, fs_instance_id id, int active)
{
    /* newest first: an id is not reused, but be exact anyway */
    for (unsigned i = lv->n_runs; i-- > 0;)
        if (lv->runs[i]->id == id && (!active || lv->runs[i]->state != RUN_ENDED))
            return lv->runs[i];
    return NULL;
}

int fs_live_go(fs_live *lv, fs_instance_id id)
{
    pthread_mutex_lock(&lv->mu);
    live_run *run = find_run(lv, id, 1);
    if (!run || run->state != RUN_STARTING) {
        pthread_mutex_unlock(&lv->mu);
        return FS_ENOINST;
    }
    run->state = RUN_RUNNING;
    run->next_score_ns = fs_engine_now_ns() + SCORE_PERIOD_NS;
    json_t *ev = event_head(run, "exercise_started");
    json_object_set_new(ev, "title", json_string(run->ex.title));
    json_object_set_new(ev, "machine", json_string(run->m->name));
    json_object_set_new(ev, "task", json_string(run->ex.task.text));
    json_object_set_new(ev, "time_limit_s", json_real(run->ex.time_limit_s));
    json_object_set_new(ev, "recording", json_string(run->recording));
    post(lv, ev, 0);
    int rc = fs_engine_resume(lv->e, id);
    pthread_mutex_unlock(&lv->mu);
    return rc;
}

int fs_live_stop(fs_live *lv, fs_instance_id id, json_t **result)
{
    if (result)
        *result = NULL;
    pthread_mutex_lock(&lv->mu);
    live_run *run = find_run(lv, id, 1);
    if (!run) {
        pthread_mutex_unlock(&lv->mu);
        return FS_ENOINST;
    }
    end_run(lv, run, "stopped", NULL);
    if (result)
        *result = json_incref(run->result);
    pthread_mutex_unlock(&lv->mu);
    return FS_OK;
}

static const char *state_name(run_state s)
{
    return s == RUN_STARTING ? "starting" : s == RUN_RUNNING ? "running" : "ended";
}

json_t *fs_live_list(fs_live *lv)
{
    json_t *a = json_array();
    pthread_mutex_lock(&lv->mu);
    for (unsigned i = 0; i < lv->n_runs; i++) {
        const live_run *run = lv->runs[i];
        json_t *row = event_head(run, "");
        json_object_del(row, "type");
        json_object_del(row, "event");
        json_object_set_new(row, "title", json_string(run->ex.title));
        json_object_set_new(row, "machine", json_string(run->m->name));
        json_object_set_new(row, "state", json_string(state_name(run->state)));
        json_object_set_new(row, "started_at", json_string(run->started_at));
        json_object_set_new(row, "elapsed_s", json_real(elapsed(run)));
        json_object_set_new(row, "time_limit_s", json_real(run->ex.time_limit_s));
        json_object_set_new(row, "score", json_real(run->s.score));
        json_object_set_new(row, "goal", json_boolean(run->s.goal));
        json_object_set_new(row, "rules_fired", json_integer(run->log.n + run->log.lost));
        json_object_set_new(row, "metrics", metric_values(run));
        json_object_set_new(row, "recording", json_string(run->recording));
        json_object_set_new(row, "reason",
                            run->state == RUN_ENDED ? json_string(run->reason) : json_null());
        json_array_append_new(a, row);
    }
    pthread_mutex_unlock(&lv->mu);
    return a;
}

int fs_live_station_of(fs_live *lv, fs_instance_id id, char *station, size_t cap)
{
    pthread_mutex_lock(&lv->mu);
    live_run *run = find_run(lv, id, 1);
    if (run && station)
        snprintf(station, cap, "%s", run->station);
    pthread_mutex_unlock(&lv->mu);
    return run != NULL;
}

json_t *fs_live_take_events(fs_live *lv)
{
    pthread_mutex_lock(&lv->out_mu);
    json_t *a = NULL;
    if (lv->n_out) {
        a = lv->out;
        lv->out = json_array();
        lv->n_out = 0;
    }
    pthread_mutex_unlock(&lv->out_mu);
    return a;
}
