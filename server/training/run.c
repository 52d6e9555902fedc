/* run.c — offline scoring of recordings, scripted runs, results (run.h). */
#include "run.h"

#include <math.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "catalog.h"
#include "engine.h"
#include "recorder.h"
#include "replay.h"

static void log_events(fs_score_log *log, const fs_score_event *ev, int n)
{
    for (int i = 0; i < n; i++) {
        if (log->n < FS_SCORE_LOG_MAX)
            log->ev[log->n++] = ev[i];
        else
            log->lost++;
    }
}

/* Feed one record unless the run is already over. */
static void feed(fs_scorer *s, fs_score_log *log, double t, const void *obs, const void *cmd)
{
    if (fs_scorer_done(s))
        return;
    fs_score_event ev[FS_EX_MAX_RULES];
    log_events(log, ev, fs_scorer_sample(s, t, obs, cmd, ev, FS_EX_MAX_RULES));
}

static void finish(fs_scorer *s, fs_score_log *log)
{
    fs_score_event ev[FS_EX_MAX_RULES];
    log_events(log, ev, fs_scorer_finish(s, ev, FS_EX_MAX_RULES));
}

/* ---- offline ------------------------------------------------------------ */

typedef struct offline {
    const fs_model *m;
    const void *params;
    double dt;
    void *state, *cmd, *obs;
    uint64_t step;
    fs_scorer *s;
    fs_score_log *log;
    fs_score_series *series;
    double next_sample; /* [s] */
    int oom;
} offline;

void fs_score_series_free(fs_score_series *series)
{
    if (!series)
        return;
    free(series->t);
    free(series->v);
    memset(series, 0, sizeof *series);
}

static void sample_series(offline *o, double t)
{
    fs_score_series *se = o->series;
    if (!se || t + 1e-12 < o->next_sample || o->oom)
        return;
    o->next_sample = t + se->dt;
    if (se->n == se->cap) {
        size_t cap = se->cap ? 2 * se->cap : 1024;
        double *nt = realloc(se->t, cap * sizeof *nt);
        if (nt)
            se->t = nt;
        double *nv = nt ? realloc(se->v, cap * se->n_metrics * sizeof *nv) : NULL;
        if (!nv) {
            o->oom = 1;
            return;
        }
        se->v = nv;
        se->cap = cap;
    }
    se->t[se->n] = t - o->s->t0;
    for (unsigned i = 0; i < se->n_metrics; i++)
        se->v[se->n * se->n_metrics + i] = o->s->m[i].value;
    se->n++;
}

static int off_begin(void *user, uint64_t step, const void *state, const void *command)
{
    offline *o = user;
    memcpy(o->state, state, o->m->state_size);
    memcpy(o->cmd, command, o->m->command_size);
    o->step = step;
    return 0;
}

static int off_advance(void *user, uint64_t to)
{
    offline *o = user;
    while (o->step < to && !fs_scorer_done(o->s)) {
        o->m->step(o->params, o->state, o->cmd, o->dt);
        o->step++;
        o->m->observe(o->params, o->state, o->obs);
        feed(o->s, o->log, (double)o->step * o->dt, o->obs, o->cmd);
        sample_series(o, (double)o->step * o->dt);
    }
    return 0;
}

static int off_command(void *user, uint64_t step, const void *command)
{
    offline *o = user;
    (void)step;
    memcpy(o->cmd, command, o->m->command_size);
    return 0;
}

void fs_score_log_fault(fs_score_log *log, const fs_scorer *s, const fs_model *m, uint64_t step,
                        double dt, const fs_fault *f)
{
    if (log->n_faults >= FS_FAULT_LOG_MAX) {
        log->faults_lost++;
        return;
    }
    const fs_fault_kind *k = &m->fault_kinds[f->kind];
    log->faults[log->n_faults++] =
        (fs_fault_note){.t = (double)step * dt - (s->started ? s->t0 : 0.0),
                        .fault = k->name,
                        .target = k->targets[f->target],
                        .clear = (int)f->clear,
                        .value = f->value};
}

/* A recorded fault: into the re-simulated state at its step, and named in
 * the log (the report's "Faults" section). */
static int off_fault(void *user, uint64_t step, const fs_fault *f)
{
    offline *o = user;
    o->m->fault(o->params, o->state, f);
    if (o->log)
        fs_score_log_fault(o->log, o->s, o->m, step, o->dt, f);
    return 0;
}

static int off_reset(void *user)
{
    (void)user;
    return 1; /* an exercise run has no reset: refuse the recording */
}

int fs_score_recording(const char *path, uint32_t instance, const fs_exercise *ex, fs_scorer *s,
                       fs_score_log *log, fs_score_series *series, double series_dt, char *err,
                       size_t errlen)
{
    if (series) {
        memset(series, 0, sizeof *series);
        series->dt = series_dt > 0 ? series_dt : 0.1;
        series->n_metrics = ex->n_metrics;
    }
    fs_replay *rp = fs_replay_load(path, instance, fs_catalog_find, err, errlen);
    if (!rp)
        return -1;
    int rc = -1;
    const fs_model *m = fs_replay_model(rp);
    offline o = {.m = m,
                 .params = fs_replay_params(rp),
                 .dt = fs_replay_dt(rp),
                 .s = s,
                 .log = log,
                 .series = series};
    o.state = malloc(m->state_size), o.cmd = malloc(m->command_size), o.obs = malloc(m->obs_size);
    memset(log, 0, sizeof *log);
    fs_scorer_init(s, ex);
    if (m != ex->model) {
        snprintf(err, errlen, "the recording is of a %s, the exercise of a %s", m->name,
                 ex->model->name);
        goto out;
    }
    if (!o.state || !o.cmd || !o.obs) {
        snprintf(err, errlen, "out of memory");
        goto out;
    }
    fs_replay_driver d = {.begin = off_begin,
                          .advance = off_advance,
                          .command = off_command,
                          .reset = off_reset,
                          .user = &o,
                          .fault = off_fault};
    int r = fs_replay_drive(rp, &d, err, errlen);
    if (r > 0)
        snprintf(err, errlen, "the recording has a reset: not one exercise run");
    if (r != 0)
        goto out;
    off_advance(&o, fs_replay_last_step(rp)); /* the steps after the last command */
    finish(s, log);
    if (series && s->started && (series->n == 0 || series->t[series->n - 1] < s->t - s->t0)) {
        o.next_sample = -INFINITY; /* the final values, at the end of the run */
        sample_series(&o, s->t);
    }
    if (o.oom) {
        snprintf(err, errlen, "out of memory for the metric series");
        goto out;
    }
    rc = 0;
out:
    free(o.state), free(o.cmd), free(o.obs);
    fs_replay_free(rp);
    return rc;
}

/* ---- live, in-process --------------------------------------------------- */

#define RUN_DT          0.001
#define RUN_BATCH       20   /* steps between operator commands: 20 ms */
#define RUN_CMDS        4    /* commands kept by seq for the listener */
#define RUN_MAX_COMMAND 4096 /* bytes: larger than any machine's command */

typedef struct live {
    const fs_model *m;
    fs_instance_id id;
    fs_scorer *s;
    fs_score_log *log;
    unsigned char cmds[RUN_CMDS][RUN_MAX_COMMAND]; /* by seq % RUN_CMDS */
    uint64_t last_step;
    /* The scorer belongs to the worker's listener while the run goes on;
     * the operator thread sees it only through these (release/acquire),
     * and takes it over once `done` is set (the listener then leaves it). */
    _Atomic uint64_t scored; /* the last step fed */
    _Atomic unsigned zones;  /* zones reached so far */
    _Atomic int done;        /* the exercise is over */
} live;

static void on_state(void *user, const fs_state_record *rec)
{
    live *l = user;
    if (rec->id != l->id || rec->step == 0 || rec->step <= l->last_step || rec->cmd_seq == 0 ||
        atomic_load_explicit(&l->done, memory_order_relaxed))
        return;
    l->last_step = rec->step;
    feed(l->s, l->log, (double)rec->step * RUN_DT, rec->obs, l->cmds[rec->cmd_seq % RUN_CMDS]);
    atomic_store_explicit(&l->zones, l->s->zones_reached, memory_order_relaxed);
    atomic_store_explicit(&l->scored, rec->step, memory_order_release);
    if (fs_scorer_done(l->s))
        atomic_store_explicit(&l->done, 1, memory_order_release);
}

static void sleep_us(long us)
{
    struct timespec ts = {us / 1000000, (us % 1000000) * 1000L};
    nanosleep(&ts, NULL);
}

int fs_exercise_run(const fs_exercise *ex, fs_operator_kind kind, uint64_t seed,
                    const char *record_path, fs_scorer *live_s, fs_score_log *log, char *err,
                    size_t errlen)
{
    const fs_model *m = ex->model;
    if (m->command_size > RUN_MAX_COMMAND) {
        snprintf(err, errlen, "command too large");
        return -1;
    }
    fs_engine_config ec;
    fs_engine_config_default(&ec);
    ec.n_workers = 1;
    fs_engine *e = fs_engine_create(&ec, err, errlen);
    if (!e)
        return -1;
    live *l = calloc(1, sizeof *l);
    void *params = fs_exercise_params(ex, err, errlen);
    void *obs = calloc(1, m->obs_size), *cmd = calloc(1, m->command_size);
    fs_recorder *r = NULL;
    int rc = -1, handle = -1;
    uint32_t rec = 0;
    if (!l || !params || !obs || !cmd)
        goto out;
    memset(log, 0, sizeof *log);
    fs_scorer_init(live_s, ex);
    l->m = m, l->s = live_s, l->log = log;
    fs_instance_options o;
    fs_instance_options_default(&o);
    o.dt = RUN_DT;
    o.publish_hz = 0; /* every step: the scorer sees what the replay sees */
    int c = fs_engine_create_instance(e, m, params, &o, &l->id);
    if (c != FS_OK) {
        snprintf(err, errlen, "create: %s", fs_engine_strerror(c));
        goto out;
    }
    fs_engine_pause(e, l->id);
    fs_listener lis = {.on_state = on_state, .user = l};
    handle = fs_engine_add_listener(e, &lis);
    fs_recorder_config rcfg;
    fs_recorder_config_default(&rcfg);
    rcfg.queue_bytes = (size_t)16 << 20;
    r = fs_recorder_create(e, &rcfg, err, errlen);
    if (!r || handle < 0 || fs_engine_start(e) != FS_OK)
        goto out;
    if (fs_recorder_start(r, &l->id, 1, record_path, 10.0, &rec, NULL, 0, err, errlen) != FS_OK)
        goto out;
    fs_client_id trainee = FS_CLIENT_ID(FS_TRANSPORT_LOCAL, 1);
    fs_engine_take_control(e, l->id, trainee, 0);
    fs_operator op;
    fs_operator_init(&op, kind, seed);
    fs_exercise_start_command(ex, params, cmd);
    void *state0 = malloc(m->state_size); /* the initial observation, for the first command */
    if (!state0)
        goto out;
    m->state_init(params, state0);
    m->observe(params, state0, obs);
    free(state0);
    uint64_t seq = 0, step = 0;
    while (!atomic_load_explicit(&l->done, memory_order_acquire)) {
        unsigned zones = atomic_load_explicit(&l->zones, memory_order_relaxed);
        if (fs_operator_command(&op, ex, (double)step * RUN_DT, obs, zones, cmd) != 0) {
            snprintf(err, errlen, "the scripted operator knows no %s %s task", m->name,
                     fs_task_kind_name(ex->task.kind));
            goto out;
        }
        seq++;
        memcpy(l->cmds[seq % RUN_CMDS], cmd, m->command_size);
        if (fs_engine_command(e, l->id, trainee, seq, cmd, m->command_size) != FS_OK ||
            fs_engine_step(e, l->id, RUN_BATCH) != FS_OK) {
            snprintf(err, errlen, "the engine refused the command or step");
            goto out;
        }
        step += RUN_BATCH;
        for (long waited = 0; atomic_load_explicit(&l->scored, memory_order_acquire) < step &&
                              !atomic_load_explicit(&l->done, memory_order_acquire);
             waited++) {
            if (waited > 20000000) { /* 20 s wall for one batch: the engine is gone */
                snprintf(err, errlen, "the engine stopped stepping");
                goto out;
            }
            sleep_us(1);
        }
        fs_state_record sr;
        if (fs_engine_snapshot(e, l->id, &sr, obs, m->obs_size) != FS_OK) {
            snprintf(err, errlen, "no state published");
            goto out;
        }
    }
    finish(live_s, log);
    /* The run is over: the trainee's controls go to the hold (a machine
     * whose controller goes away holds still), applied for one step, so
     * that the recording's last command lies past the end of the run and
     * its replay covers every step the live scorer saw. */
    if (fs_engine_hold_command(e, l->id, cmd, m->command_size) != FS_OK ||
        fs_engine_command(e, l->id, trainee, ++seq, cmd, m->command_size) != FS_OK ||
        fs_engine_step(e, l->id, 1) != FS_OK) {
        snprintf(err, errlen, "the engine refused the closing hold");
        goto out;
    }
    for (long waited = 0;; waited++) {
        fs_instance_info info;
        if (fs_engine_instance_info(e, l->id, &info) != FS_OK || waited > 20000000) {
            snprintf(err, errlen, "the engine stopped stepping");
            goto out;
        }
        if (info.step >= step + 1 && info.status != FS_STATUS_STEPPING)
            break;
        sleep_us(1);
    }
    fs_recording_info info;
    if (fs_recorder_stop(r, rec, &info) != FS_OK || info.error[0] || info.dropped) {
        snprintf(err, errlen, "recording: %s", info.error[0] ? info.error : "records dropped");
        rec = 0;
        goto out;
    }
    rec = 0;
    rc = 0;
out:
    if (handle >= 0)
        fs_engine_remove_listener(e, handle);
    fs_recorder_destroy(r);
    fs_engine_destroy(e);
    free(l), free(params), free(obs), free(cmd);
    return rc;
}

/* ---- result ------------------------------------------------------------- */

json_t *fs_score_result_json(const fs_scorer *s, const fs_score_log *log, const char *trainee,
                             const char *recording)
{
    const fs_exercise *ex = s->ex;
    json_t *o = json_object(), *metrics = json_array(), *rules = json_array(),
           *events = json_array();
    json_object_set_new(o, "exercise", json_string(ex->name));
    json_object_set_new(o, "title", json_string(ex->title));
    json_object_set_new(o, "machine", json_string(ex->machine));
    if (trainee)
        json_object_set_new(o, "trainee", json_string(trainee));
    if (recording)
        json_object_set_new(o, "recording", json_string(recording));
    json_object_set_new(o, "score", json_real(s->score));
    json_object_set_new(o, "base", json_real(ex->base_score));
    json_object_set_new(o, "goal", json_boolean(s->goal));
    json_object_set_new(o, "goal_t", s->goal ? json_real(s->goal_t - s->t0) : json_null());
    json_object_set_new(o, "duration_s", json_real(s->started ? s->t - s->t0 : 0));
    for (unsigned i = 0; i < ex->n_metrics; i++) {
        json_t *m = json_object();
        json_object_set_new(m, "name", json_string(ex->metrics[i].name));
        json_object_set_new(m, "kind", json_string(fs_metric_kind_name(ex->metrics[i].kind)));
        json_object_set_new(m, "unit", json_string(ex->metrics[i].unit));
        json_object_set_new(m, "value", json_real(s->m[i].value));
        json_array_append_new(metrics, m);
    }
    for (unsigned i = 0; i < ex->n_rules; i++) {
        json_t *r = json_object();
        json_object_set_new(r, "message", json_string(ex->rules[i].message));
        json_object_set_new(r, "metric", json_string(ex->metrics[ex->rules[i].metric].name));
        json_object_set_new(r, "points", json_real(ex->rules[i].points));
        json_object_set_new(r, "fired", json_integer(s->r[i].fired));
        json_object_set_new(r, "total", json_real(ex->rules[i].points * s->r[i].fired));
        json_array_append_new(rules, r);
    }
    for (unsigned i = 0; i < log->n; i++) {
        const fs_score_event *ev = &log->ev[i];
        json_t *v = json_object();
        json_object_set_new(v, "t", json_real(ev->t));
        json_object_set_new(v, "rule", json_integer(ev->rule));
        json_object_set_new(v, "message", json_string(ex->rules[ev->rule].message));
        json_object_set_new(v, "points", json_real(ev->points));
        json_object_set_new(v, "value", json_real(ev->value));
        json_object_set_new(v, "score", json_real(ev->score));
        json_array_append_new(events, v);
    }
    json_object_set_new(o, "metrics", metrics);
    json_object_set_new(o, "rules", rules);
    json_object_set_new(o, "events", events);
    json_object_set_new(o, "events_lost", json_integer(log->lost));
    json_t *faults = json_array();
    for (unsigned i = 0; i < log->n_faults; i++) {
        const fs_fault_note *n = &log->faults[i];
        json_array_append_new(faults, json_pack("{s:f, s:s, s:s, s:s, s:f}", "t", n->t, "fault",
                                                n->fault, "target", n->target, "action",
                                                n->clear ? "clear" : "inject", "value", n->value));
    }
    json_object_set_new(o, "faults", faults);
    return o;
}
