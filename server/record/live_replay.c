/* live_replay.c — a recording played into a live instance (live_replay.h).
 * The driver walks the recording with fs_replay_drive: `advance` asks the
 * paused instance for step batches paced to the wall clock, `command` posts
 * each recorded command between batches (so it is applied from the next
 * step on, as recorded), `reset` resets. */
#include "live_replay.h"

#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define TICK_NS       5000000       /* pacing granularity [P] */
#define WAIT_LIMIT_NS 30000000000LL /* a batch that does not finish in 30 s: give up [P] */

enum { GO_ON = 0, STOPPED = 1, RESTART = 2 };

struct fs_live_replay {
    fs_engine *e;
    fs_replay *rp;
    const fs_model *model;
    fs_instance_id id;
    fs_client_id client;
    double rtf, dt;
    pthread_t thread;
    atomic_int stop, done;
    pthread_mutex_t mu; /* seek requests */
    int seek_pending;
    uint64_t seek_to;
    int restartable;
    /* driver thread only */
    uint64_t at;         /* the instance's step counter */
    uint64_t offset;     /* recorded step = at + offset (begin_step before the first reset) */
    atomic_int segment;  /* resets passed (the driver writes; seek reads) */
    uint64_t fast_until; /* recorded step to reach as fast as possible (0: none) */
    int64_t pace_t0;
    uint64_t paced;
    uint64_t seq;
};

static void sleep_ns(long ns)
{
    struct timespec ts = {ns / 1000000000L, ns % 1000000000L};
    nanosleep(&ts, NULL);
}

/* Wait until the instance's step counter reads `want`. */
static int wait_step(fs_live_replay *lr, uint64_t want)
{
    int64_t t0 = fs_engine_now_ns();
    for (;;) {
        fs_instance_info info;
        if (fs_engine_instance_info(lr->e, lr->id, &info) != FS_OK)
            return STOPPED;
        if (info.step == want && info.status != FS_STATUS_STEPPING)
            return GO_ON;
        if (atomic_load(&lr->stop) || fs_engine_now_ns() - t0 > WAIT_LIMIT_NS)
            return STOPPED;
        sleep_ns(200000);
    }
}

/* A pending seek: forward ones become a fast-forward target. */
static int take_seek(fs_live_replay *lr)
{
    pthread_mutex_lock(&lr->mu);
    int rc = GO_ON;
    if (lr->seek_pending) {
        uint64_t now = lr->at + lr->offset;
        if (atomic_load(&lr->segment) == 0 && lr->seek_to >= now) {
            lr->fast_until = lr->seek_to;
            lr->seek_pending = 0;
        } else {
            rc = RESTART; /* the thread restarts; seek_pending stays for it */
        }
    }
    pthread_mutex_unlock(&lr->mu);
    return rc;
}

static int d_advance(void *user, uint64_t to_step)
{
    fs_live_replay *lr = user;
    uint64_t target = to_step - lr->offset;
    while (lr->at < target) {
        if (atomic_load(&lr->stop))
            return STOPPED;
        int s = take_seek(lr);
        if (s != GO_ON)
            return s;
        uint64_t n = target - lr->at;
        int fast = lr->rtf == 0 || (lr->fast_until && lr->at + lr->offset < lr->fast_until);
        if (fast && lr->fast_until && lr->fast_until - lr->offset < target)
            n = lr->fast_until - lr->offset - lr->at; /* stop there, then pace */
        if (!fast) {
            double due = (double)(fs_engine_now_ns() - lr->pace_t0) * 1e-9 * lr->rtf / lr->dt;
            uint64_t allowed = due > (double)lr->paced ? (uint64_t)due - lr->paced : 0;
            if (allowed == 0) {
                sleep_ns(TICK_NS);
                continue;
            }
            n = allowed < n ? allowed : n;
        }
        if (n > UINT32_MAX)
            n = UINT32_MAX;
        if (fs_engine_step(lr->e, lr->id, (uint32_t)n) != FS_OK)
            return STOPPED;
        if (wait_step(lr, lr->at + n) != GO_ON)
            return STOPPED;
        lr->at += n;
        if (fast) {
            if (lr->fast_until && lr->at + lr->offset >= lr->fast_until) {
                lr->fast_until = 0; /* there: play on at the rate from now */
                lr->pace_t0 = fs_engine_now_ns();
                lr->paced = 0;
            }
        } else {
            lr->paced += n;
        }
    }
    return GO_ON;
}

static int d_command(void *user, uint64_t step, const void *cmd)
{
    (void)step;
    fs_live_replay *lr = user;
    int rc = fs_engine_command(lr->e, lr->id, lr->client, ++lr->seq, cmd, lr->model->command_size);
    return rc == FS_OK ? GO_ON : STOPPED;
}

static int d_fault(void *user, uint64_t step, const fs_fault *f)
{
    (void)step;
    fs_live_replay *lr = user;
    int rc;
    /* Posted between batches like a command: applied before the next step. */
    while ((rc = fs_engine_fault(lr->e, lr->id, f)) == FS_EFULL)
        sleep_ns(TICK_NS);
    return rc == FS_OK ? GO_ON : STOPPED;
}

static int d_reset(void *user)
{
    fs_live_replay *lr = user;
    if (fs_engine_reset(lr->e, lr->id) != FS_OK)
        return STOPPED;
    if (lr->at == 0)
        sleep_ns(20000000); /* nothing to see change: give the worker a pass */
    else if (wait_step(lr, 0) != GO_ON)
        return STOPPED;
    lr->at = 0;
    lr->offset = 0;
    atomic_fetch_add(&lr->segment, 1);
    return GO_ON;
}

/* Back to where the recording began (recordings that began at their
 * initial state only): reset, and the command in force then. */
static int restart(fs_live_replay *lr)
{
    pthread_mutex_lock(&lr->mu);
    lr->fast_until = lr->seek_to;
    lr->seek_pending = 0;
    pthread_mutex_unlock(&lr->mu);
    uint64_t was = lr->at;
    if (fs_engine_reset(lr->e, lr->id) != FS_OK)
        return STOPPED;
    if (was == 0)
        sleep_ns(20000000);
    else if (wait_step(lr, 0) != GO_ON)
        return STOPPED;
    lr->at = 0;
    lr->offset = fs_replay_begin_step(lr->rp);
    atomic_store(&lr->segment, 0);
    return d_command(lr, 0, fs_replay_begin_command(lr->rp));
}

static void *driver_main(void *arg)
{
    fs_live_replay *lr = arg;
    fs_replay_driver d = {NULL, d_advance, d_command, d_reset, lr, d_fault};
    char err[200];
    for (;;) {
        lr->pace_t0 = fs_engine_now_ns();
        lr->paced = 0;
        int rc = fs_replay_drive(lr->rp, &d, err, sizeof err);
        if (rc == RESTART && restart(lr) == GO_ON)
            continue;
        if (rc != GO_ON && rc != RESTART)
            break;
        /* Played to the end: wait for a seek back (or the stop). */
        while (!atomic_load(&lr->stop)) {
            atomic_store(&lr->done, 1);
            pthread_mutex_lock(&lr->mu);
            int pending = lr->seek_pending;
            pthread_mutex_unlock(&lr->mu);
            if (pending)
                break;
            sleep_ns(TICK_NS);
        }
        if (atomic_load(&lr->stop) || restart(lr) != GO_ON)
            break;
        atomic_store(&lr->done, 0);
    }
    atomic_store(&lr->done, 1);
    return NULL;
}

fs_live_replay *fs_live_replay_start(fs_engine *e, const char *path, uint32_t instance, double rtf,
                                     fs_model_lookup lookup, fs_instance_id *id_out, char *err,
                                     size_t errlen)
{
    if (!(rtf == 0 || (rtf >= FS_RTF_MIN && rtf <= FS_RTF_MAX))) {
        snprintf(err, errlen, "rate must be 0 or in [%g, %g]", FS_RTF_MIN, FS_RTF_MAX);
        return NULL;
    }
    fs_replay *rp = fs_replay_load(path, instance, lookup, err, errlen);
    if (!rp)
        return NULL;
    fs_live_replay *lr = calloc(1, sizeof *lr);
    if (!lr) {
        fs_replay_free(rp);
        snprintf(err, errlen, "out of memory");
        return NULL;
    }
    static atomic_uint_least64_t replay_clients;
    lr->e = e;
    lr->rp = rp;
    lr->model = fs_replay_model(rp);
    lr->rtf = rtf;
    lr->dt = fs_replay_dt(rp);
    lr->offset = fs_replay_begin_step(rp);
    lr->client =
        FS_CLIENT_ID(FS_TRANSPORT_LOCAL, 0x52504c0000000ull + atomic_fetch_add(&replay_clients, 1));
    lr->restartable =
        !memcmp(fs_replay_initial_state(rp), fs_replay_begin_state(rp), lr->model->state_size);
    pthread_mutex_init(&lr->mu, NULL);
    fs_instance_options o;
    fs_instance_options_default(&o);
    o.dt = lr->dt;
    o.start_paused = 1;
    o.initial_state = fs_replay_initial_state(rp);
    o.start_state = fs_replay_begin_state(rp);
    int rc = fs_engine_create_instance(e, lr->model, fs_replay_params(rp), &o, &lr->id);
    if (rc == FS_OK)
        rc = fs_engine_take_control(e, lr->id, lr->client, 1);
    if (rc == FS_OK)
        rc = fs_engine_command(e, lr->id, lr->client, ++lr->seq, fs_replay_begin_command(rp),
                               lr->model->command_size);
    if (rc == FS_OK && pthread_create(&lr->thread, NULL, driver_main, lr) != 0)
        rc = FS_ENOMEM;
    if (rc != FS_OK) {
        snprintf(err, errlen, "replay instance: %s", fs_engine_strerror(rc));
        if (lr->id)
            fs_engine_destroy_instance(e, lr->id);
        pthread_mutex_destroy(&lr->mu);
        fs_replay_free(rp);
        free(lr);
        return NULL;
    }
    if (id_out)
        *id_out = lr->id;
    return lr;
}

int fs_live_replay_seek(fs_live_replay *lr, uint64_t step, char *err, size_t errlen)
{
    /* `step` counts as the replay instance does: 0 where the recording
     * began, i.e. recorded step begin_step. */
    uint64_t first = fs_replay_begin_step(lr->rp), last = fs_replay_last_step(lr->rp);
    if (step > last - first) {
        snprintf(err, errlen, "step %llu is past the recording (0..%llu before any reset)",
                 (unsigned long long)step, (unsigned long long)(last - first));
        return FS_EINVAL;
    }
    pthread_mutex_lock(&lr->mu);
    int rc = FS_OK;
    /* Where the driver is, roughly (it may be mid-batch): a seek back needs
     * the recording's start again. */
    fs_instance_info info;
    int behind = fs_engine_instance_info(lr->e, lr->id, &info) == FS_OK &&
                 (atomic_load(&lr->segment) > 0 || step < info.step);
    if (behind && !lr->restartable) {
        snprintf(err, errlen,
                 "this recording began mid-run (recorded step %llu, not its initial state): "
                 "only forward seeks",
                 (unsigned long long)first);
        rc = FS_ESTATE;
    } else {
        lr->seek_to = step + first;
        lr->seek_pending = 1;
    }
    pthread_mutex_unlock(&lr->mu);
    return rc;
}

fs_instance_id fs_live_replay_instance(const fs_live_replay *lr)
{
    return lr->id;
}

int fs_live_replay_done(const fs_live_replay *lr)
{
    return atomic_load(&((fs_live_replay *)lr)->done);
}

void fs_live_replay_stop(fs_live_replay *lr)
{
    if (!lr)
        return;
    atomic_store(&lr->stop, 1);
    pthread_join(lr->thread, NULL);
    fs_engine_destroy_instance(lr->e, lr->id); /* FS_ENOINST if already gone: fine */
    pthread_mutex_destroy(&lr->mu);
    fs_replay_free(lr->rp);
    free(lr);
}
