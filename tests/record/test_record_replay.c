/* test_record_replay.c — record an operator session on both machines
 * (joystick input, lease take-over, pause, step requests, injected and
 * cleared faults, a reset) and
 * replay it bit for bit from the file; a recording with one state changed
 * must fail the check; a full queue and a failing disk stop the recording
 * with an error while the simulation goes on. */
#include <stdarg.h>
#include <setjmp.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <signal.h>
#include <sys/resource.h>
#include <time.h>
#include <math.h>
#include <cmocka.h>
#include <jansson.h>

#include "forwarder/forwarder.h"
#include "mcap_reader.h"
#include "mcap_writer.h"
#include "record_session.h"
#include "live_replay.h"
#include "replay.h"

static void sleep_ms(int ms)
{
    struct timespec ts = {ms / 1000, (long)(ms % 1000) * 1000000L};
    nanosleep(&ts, NULL);
}

static void check_replay(const char *path, uint32_t id, const char *machine, int every_step)
{
    char err[256];
    fs_replay *rp = fs_replay_load(path, id, fs_test_model, err, sizeof err);
    if (!rp)
        fail_msg("%s", err);
    fs_replay_report rep;
    assert_int_equal(fs_replay_run(rp, 1, &rep, err, sizeof err), 0);
    printf("# %s %u: %llu steps, %llu commands, %llu resets, %llu/%llu states bit-identical, "
           "%.0f steps/s\n",
           machine, id, (unsigned long long)rep.steps, (unsigned long long)rep.commands,
           (unsigned long long)rep.resets, (unsigned long long)rep.states_matched,
           (unsigned long long)rep.states, rep.wall_s > 0 ? (double)rep.steps / rep.wall_s : 0);
    assert_string_equal(rep.machine, machine);
    assert_false(rep.mismatch);
    assert_false(rep.truncated);
    assert_int_equal(rep.resets, 1);
    assert_int_equal(rep.faults, 3); /* injected, cleared, injected after the reset */
    /* How many of the joystick commands the model saw depends on how often
     * the (loaded) worker stepped — latest wins in the mailbox — but the one
     * sent between the two paused step requests is always applied, and
     * those 35 steps always run. */
    assert_true(rep.commands >= 1);
    assert_true(rep.steps >= 35);
    assert_int_equal(rep.states_matched, rep.states);
    if (every_step) /* one state per step, plus begin and reset */
        assert_int_equal(rep.states, rep.steps + 2);
    else
        assert_true(rep.states > 10);
    fs_replay_free(rp);
}

static void session(double hz, int every_step)
{
    const char *path = every_step ? "session_every_step.mcap" : "session_50hz.mcap";
    fs_session_result res;
    char err[256];
    if (fs_record_session(path, hz, &res, err, sizeof err) != 0)
        fail_msg("%s", err);
    assert_int_equal(res.rec.dropped, 0);
    uint32_t ids[4];
    assert_int_equal(fs_replay_instances(path, ids, 4, err, sizeof err), 2);
    check_replay(path, res.ids[0], "forwarder", every_step);
    check_replay(path, res.ids[1], "shovel", every_step);
}

static void test_session_replays_bit_identically_50hz(void **st)
{
    (void)st;
    session(50, 0);
}

static void test_session_replays_bit_identically_every_step(void **st)
{
    (void)st;
    session(0, 1);
}

/* Copy a recording, changing the last digit of one state message: the
 * replay check must find that state. */
typedef struct copy_ctx {
    fs_mcap_writer *w;
    uint16_t state_channel;
    unsigned n_state, tamper_at;
} copy_ctx;

static int c_schema(void *u, uint16_t id, const char *name, const char *enc, const uint8_t *d,
                    size_t n)
{
    copy_ctx *c = u;
    assert_int_equal(fs_mcap_add_schema(c->w, name, enc, d, n), id);
    return 0;
}

static int c_channel(void *u, uint16_t id, uint16_t schema, const char *topic, const char *enc)
{
    copy_ctx *c = u;
    assert_int_equal(fs_mcap_add_channel(c->w, schema, topic, enc, NULL, NULL, 0), id);
    if (strstr(topic, "/state") && !c->state_channel)
        c->state_channel = id;
    return 0;
}

static int c_message(void *u, uint16_t ch, uint32_t seq, uint64_t t, const uint8_t *d, size_t n)
{
    copy_ctx *c = u;
    uint8_t *copy = malloc(n);
    memcpy(copy, d, n);
    if (ch == c->state_channel && c->n_state++ == c->tamper_at) {
        /* the last number before the closing brace: flip its last digit */
        for (size_t i = n - 2; i > 0; i--)
            if (copy[i] >= '0' && copy[i] <= '9') {
                copy[i] = copy[i] == '9' ? '8' : (uint8_t)(copy[i] + 1);
                break;
            }
    }
    assert_int_equal(fs_mcap_write(c->w, ch, seq, t, t, copy, n), 0);
    free(copy);
    return 0;
}

static void test_changed_state_fails_the_check(void **st)
{
    (void)st;
    fs_session_result res;
    char err[256];
    if (fs_record_session("session_tamper.mcap", 50, &res, err, sizeof err) != 0)
        fail_msg("%s", err);
    copy_ctx c = {0};
    c.tamper_at = 7;
    c.w = fs_mcap_open("session_tampered.mcap", NULL, err, sizeof err);
    assert_non_null(c.w);
    fs_mcap_visitor v = {c_schema, c_channel, c_message};
    assert_int_equal(fs_mcap_read_file("session_tamper.mcap", &v, &c, NULL, err, sizeof err), 0);
    assert_int_equal(fs_mcap_close(c.w), 0);

    fs_replay *rp =
        fs_replay_load("session_tampered.mcap", res.ids[0], fs_test_model, err, sizeof err);
    assert_non_null(rp);
    fs_replay_report rep;
    assert_int_equal(fs_replay_run(rp, 1, &rep, err, sizeof err), 0);
    assert_true(rep.mismatch);
    assert_int_equal(rep.states_matched, rep.states - 1);
    fs_replay_free(rp);
}

/* An as-fast-as-possible forwarder recorded every step into a tiny queue:
 * the queue fills, the recording stops with an error and a drop count,
 * and the instance keeps stepping. */
static void *fw_params(void)
{
    void *p = calloc(1, fs_forwarder_model.params_size);
    char err[128];
    fs_forwarder_model.params_default(p);
    assert_int_equal(fs_forwarder_model.params_finalize(p, err, sizeof err), 0);
    return p;
}

/* An engine with one worker (not started) and one forwarder of default
 * params created with options o in it. */
static fs_engine *engine_with_forwarder(const fs_instance_options *o, fs_instance_id *id)
{
    char err[256];
    fs_engine_config ec;
    fs_engine_config_default(&ec);
    ec.n_workers = 1;
    fs_engine *e = fs_engine_create(&ec, err, sizeof err);
    assert_non_null(e);
    void *p = fw_params();
    assert_int_equal(fs_engine_create_instance(e, &fs_forwarder_model, p, o, id), FS_OK);
    free(p);
    return e;
}

/* Poll the recorder's list until recording rec is listed as ended (info
 * keeps its last listing). */
static void wait_recording_ended(fs_recorder *r, uint32_t rec, fs_recording_info *info)
{
    for (int i = 0; i < 5000; i++) {
        fs_recording_info all[4];
        size_t n = fs_recorder_list(r, all, 4);
        for (size_t k = 0; k < n; k++)
            if (all[k].id == rec)
                *info = all[k];
        if (!info->active)
            break;
        sleep_ms(2);
    }
    assert_false(info->active);
}

static void run_until_stopped(fs_recorder *r, fs_engine *e, fs_instance_id id, uint32_t rec,
                              fs_recording_info *info)
{
    wait_recording_ended(r, rec, info);
    fs_instance_info a, b;
    assert_int_equal(fs_engine_instance_info(e, id, &a), FS_OK);
    sleep_ms(50);
    assert_int_equal(fs_engine_instance_info(e, id, &b), FS_OK);
    assert_true(b.step > a.step); /* the simulation went on */
}

static void test_full_queue_stops_recording_not_simulation(void **st)
{
    (void)st;
    char err[256];
    fs_instance_options o;
    fs_instance_options_default(&o);
    o.rtf = 0; /* as fast as possible: far more records than the writer drains per 10 ms */
    fs_instance_id id;
    fs_engine *e = engine_with_forwarder(&o, &id);
    fs_recorder_config rc;
    fs_recorder_config_default(&rc);
    rc.queue_bytes = 8192; /* a handful of forwarder states */
    fs_recorder *r = fs_recorder_create(e, &rc, err, sizeof err);
    assert_non_null(r);
    assert_int_equal(fs_engine_start(e), FS_OK);
    uint32_t rec;
    assert_int_equal(
        fs_recorder_start(r, &id, 1, "overflow.mcap", 0, &rec, NULL, 0, err, sizeof err), 0);
    fs_recording_info info = {.active = 1};
    run_until_stopped(r, e, id, rec, &info);
    assert_true(info.dropped > 0);
    assert_non_null(strstr(info.error, "queue full"));
    fs_recorder_stats s;
    fs_recorder_get_stats(r, &s);
    assert_int_equal(s.failed, 1);
    assert_true(s.dropped > 0);
    fs_recorder_destroy(r);
    fs_engine_destroy(e);
    /* the file is still a valid recording up to the error */
    fs_mcap_read_info ri;
    assert_int_equal(fs_mcap_read_file("overflow.mcap", NULL, NULL, &ri, err, sizeof err), 0);
    assert_true(ri.complete);
}

/* One recording of more instances than are attached per hold of the
 * recorder's lock (ATTACH_BATCH, recorder.c): every instance is attached
 * (its setup and first state are in the file), nothing is dropped, and the
 * writer ran between the batches without tripping over the half-attached
 * file (run under TSan in the threaded label). Paused instances: the
 * attach, not the stepping, is under test. */
typedef struct setups {
    uint16_t setup_ch[128];
    unsigned n_ch, n_setup, n_state;
} setups;

static int su_channel(void *u, uint16_t id, uint16_t schema, const char *topic, const char *enc)
{
    (void)schema, (void)enc;
    setups *s = u;
    if (strstr(topic, "/setup") && s->n_ch < 128)
        s->setup_ch[s->n_ch++] = id;
    return 0;
}

static int su_message(void *u, uint16_t ch, uint32_t seq, uint64_t t, const uint8_t *d, size_t n)
{
    (void)seq, (void)t;
    setups *s = u;
    for (unsigned i = 0; i < s->n_ch; i++)
        if (s->setup_ch[i] == ch)
            s->n_setup++;
    if (n > 8 && !memcmp(d, "{\"step\":", 8))
        s->n_state++;
    return 0;
}

static void test_many_instances_attach_in_batches(void **st)
{
    (void)st;
    enum { N = 70 }; /* three batches of 32 */
    char err[256];
    fs_engine_config ec;
    fs_engine_config_default(&ec);
    ec.n_workers = 1;
    fs_engine *e = fs_engine_create(&ec, err, sizeof err);
    void *p = fw_params();
    fs_instance_options o;
    fs_instance_options_default(&o);
    o.start_paused = 1;
    fs_instance_id ids[N];
    for (int i = 0; i < N; i++)
        assert_int_equal(fs_engine_create_instance(e, &fs_forwarder_model, p, &o, &ids[i]), FS_OK);
    free(p);
    fs_recorder *r = fs_recorder_create(e, NULL, err, sizeof err);
    assert_non_null(r);
    assert_int_equal(fs_engine_start(e), FS_OK);
    uint32_t rec;
    assert_int_equal(
        fs_recorder_start(r, ids, N, "batches.mcap", 50, &rec, NULL, 0, err, sizeof err), 0);
    sleep_ms(100);
    fs_recording_info info;
    assert_int_equal(fs_recorder_stop(r, rec, &info), FS_OK);
    assert_int_equal(info.n_instances, N);
    assert_int_equal(info.dropped, 0);
    assert_string_equal(info.error, "");
    fs_recorder_destroy(r);
    fs_engine_destroy(e);
    setups s = {0};
    fs_mcap_visitor v = {NULL, su_channel, su_message};
    assert_int_equal(fs_mcap_read_file("batches.mcap", &v, &s, NULL, err, sizeof err), 0);
    assert_int_equal(s.n_ch, N);
    assert_int_equal(s.n_setup, N);        /* every instance attached */
    assert_true(s.n_state >= (unsigned)N); /* each with its state at the attach */
}

/* The disk fills up mid-recording (a file size limit stands in for it):
 * the recording stops with the write error; the simulation goes on; the
 * file reads up to its last complete chunk. */
static void test_disk_full_stops_recording_not_simulation(void **st)
{
    (void)st;
    char err[256];
    struct rlimit old, lim;
    getrlimit(RLIMIT_FSIZE, &old);
    lim = old;
    lim.rlim_cur = 200000;
    signal(SIGXFSZ, SIG_IGN); /* writes past the limit fail with EFBIG instead */
    assert_int_equal(setrlimit(RLIMIT_FSIZE, &lim), 0);
    fs_instance_options o;
    fs_instance_options_default(&o);
    o.rtf = 5;
    fs_instance_id id;
    fs_engine *e = engine_with_forwarder(&o, &id);
    fs_recorder *r = fs_recorder_create(e, NULL, err, sizeof err);
    assert_int_equal(fs_engine_start(e), FS_OK);
    uint32_t rec;
    assert_int_equal(
        fs_recorder_start(r, &id, 1, "diskfull.mcap", 0, &rec, NULL, 0, err, sizeof err), 0);
    fs_recording_info info = {.active = 1};
    run_until_stopped(r, e, id, rec, &info);
    setrlimit(RLIMIT_FSIZE, &old);
    printf("# disk full: %s\n", info.error);
    assert_true(info.error[0] != 0);
    fs_recorder_destroy(r);
    fs_engine_destroy(e);
    fs_mcap_read_info ri;
    assert_int_equal(fs_mcap_read_file("diskfull.mcap", NULL, NULL, &ri, err, sizeof err), 0);
    assert_true(ri.truncated);
    assert_true(ri.messages > 0);
}

/* An instance destroyed while recorded: the file ends with a "destroyed"
 * event naming the instance's last step (the newest state recorded), and
 * every message is JSON that jansson reads (before, the event carried an
 * uninitialised step, often above 2^63: unreadable). */
typedef struct destroyed_scan {
    uint16_t state_ch, event_ch;
    uint64_t last_state_step;
    long long destroyed_step;
    unsigned destroyed, unreadable;
} destroyed_scan;

static int ds_channel(void *u, uint16_t id, uint16_t schema, const char *topic, const char *enc)
{
    (void)schema, (void)enc;
    destroyed_scan *s = u;
    if (strstr(topic, "/state"))
        s->state_ch = id;
    else if (strstr(topic, "/event"))
        s->event_ch = id;
    return 0;
}

static int ds_message(void *u, uint16_t ch, uint32_t seq, uint64_t t, const uint8_t *d, size_t n)
{
    (void)seq, (void)t;
    destroyed_scan *s = u;
    json_error_t je;
    json_t *o = json_loadb((const char *)d, n, 0, &je);
    if (!o) {
        s->unreadable++;
        return 0;
    }
    json_t *step = json_object_get(o, "step");
    if (ch == s->state_ch && json_is_integer(step) &&
        (uint64_t)json_integer_value(step) > s->last_state_step)
        s->last_state_step = (uint64_t)json_integer_value(step);
    if (ch == s->event_ch &&
        strcmp(json_string_value(json_object_get(o, "kind")) ?: "", "destroyed") == 0) {
        s->destroyed++;
        s->destroyed_step = json_is_integer(step) ? json_integer_value(step) : -1;
    }
    json_decref(o);
    return 0;
}

static void test_destroyed_event_names_the_last_step(void **st)
{
    (void)st;
    char err[256];
    fs_instance_options o;
    fs_instance_options_default(&o);
    fs_instance_id id;
    fs_engine *e = engine_with_forwarder(&o, &id);
    fs_recorder *r = fs_recorder_create(e, NULL, err, sizeof err);
    assert_non_null(r);
    assert_int_equal(fs_engine_start(e), FS_OK);
    uint32_t rec;
    assert_int_equal(
        fs_recorder_start(r, &id, 1, "destroyed.mcap", 0, &rec, NULL, 0, err, sizeof err), 0);
    sleep_ms(100);
    assert_int_equal(fs_engine_destroy_instance(e, id), FS_OK);
    fs_recording_info info = {.active = 1};
    wait_recording_ended(r, rec, &info); /* ends by itself: all its instances gone */
    fs_recorder_destroy(r);
    fs_engine_destroy(e);
    destroyed_scan s = {0};
    fs_mcap_visitor v = {NULL, ds_channel, ds_message};
    assert_int_equal(fs_mcap_read_file("destroyed.mcap", &v, &s, NULL, err, sizeof err), 0);
    assert_int_equal(s.unreadable, 0);
    assert_int_equal(s.destroyed, 1);
    assert_true(s.last_state_step > 0);
    assert_int_equal(s.destroyed_step, (long long)s.last_state_step);
}

/* ---- Live replay ---------------------------------------------------------- */

/* The /state messages of a recording's first instance, in order. */
typedef struct states {
    uint16_t channel;
    unsigned n;
    uint64_t step[4096];
    char *text[4096];
} states;

static int st_channel(void *u, uint16_t id, uint16_t schema, const char *topic, const char *enc)
{
    (void)schema, (void)enc;
    states *s = u;
    if (!s->channel && strstr(topic, "/state"))
        s->channel = id;
    return 0;
}

static int st_message(void *u, uint16_t ch, uint32_t seq, uint64_t t, const uint8_t *d, size_t n)
{
    (void)seq, (void)t;
    states *s = u;
    if (ch != s->channel || s->n == 4096)
        return 0;
    s->text[s->n] = strndup((const char *)d, n);
    sscanf(s->text[s->n], "{\"step\":%lu", &s->step[s->n]);
    s->n++;
    return 0;
}

static states *read_states(const char *path)
{
    states *s = calloc(1, sizeof *s);
    char err[200];
    fs_mcap_visitor v = {NULL, st_channel, st_message};
    assert_int_equal(fs_mcap_read_file(path, &v, s, NULL, err, sizeof err), 0);
    return s;
}

static void free_states(states *s)
{
    for (unsigned i = 0; i < s->n; i++)
        free(s->text[i]);
    free(s);
}

/* A forwarder recorded from its creation (step 0) through joystick input,
 * pause, step requests, a reset: played into a live instance, recorded
 * again from its creation, every recorded state must come out the same. */
static fs_instance_id record_from_creation(fs_engine *e, const char *path)
{
    char err[256];
    void *p = calloc(1, fs_forwarder_model.params_size);
    fs_forwarder_model.params_default(p);
    assert_int_equal(fs_forwarder_model.params_set(p, "control", 0, "joystick", err, sizeof err),
                     0);
    assert_int_equal(fs_forwarder_model.params_finalize(p, err, sizeof err), 0);
    fs_instance_options o;
    fs_instance_options_default(&o);
    o.start_paused = 1;
    o.rtf = 2;
    fs_instance_id id;
    assert_int_equal(fs_engine_create_instance(e, &fs_forwarder_model, p, &o, &id), FS_OK);
    void *cmd = calloc(1, fs_forwarder_model.command_size);
    fs_forwarder_model.command_neutral(p, cmd);
    free(p);
    fs_recorder *r = fs_recorder_create(e, NULL, err, sizeof err);
    uint32_t rec;
    assert_int_equal(fs_recorder_start(r, &id, 1, path, 50, &rec, NULL, 0, err, sizeof err), 0);
    sleep_ms(20); /* the tap attaches while paused: the recording begins at step 0 */
    const fs_field *axis = NULL;
    for (unsigned i = 0; i < fs_forwarder_model.n_command_fields; i++)
        if (!strcmp(fs_forwarder_model.command_fields[i].name, "axis"))
            axis = &fs_forwarder_model.command_fields[i];
    assert_non_null(axis);
    fs_client_id c = FS_CLIENT_ID(FS_TRANSPORT_LOCAL, 7);
    uint64_t seq = 0;
    fs_engine_resume(e, id);
    for (int phase = 0; phase < 3; phase++) {
        for (int k = 0; k < 25; k++) {
            double v = 0.5 * sin(0.2 * (k + 25 * phase));
            memcpy((char *)cmd + axis->offset, &v, sizeof v);
            fs_engine_command(e, id, c, ++seq, cmd, fs_forwarder_model.command_size);
            sleep_ms(4);
        }
        if (phase == 0) {
            fs_engine_pause(e, id);
            sleep_ms(10);
            fs_engine_step(e, id, 30);
            sleep_ms(30);
            fs_engine_resume(e, id);
        } else if (phase == 1) {
            fs_engine_reset(e, id);
        }
    }
    fs_recording_info info;
    assert_int_equal(fs_recorder_stop(r, rec, &info), FS_OK);
    assert_string_equal(info.error, "");
    fs_recorder_destroy(r);
    free(cmd);
    return id;
}

static void test_live_replay_reproduces_recording(void **st)
{
    (void)st;
    char err[256];
    fs_engine_config ec;
    fs_engine_config_default(&ec);
    ec.n_workers = 1;
    fs_engine *e = fs_engine_create(&ec, err, sizeof err);
    assert_int_equal(fs_engine_start(e), FS_OK);
    fs_instance_id orig = record_from_creation(e, "live_source.mcap");
    fs_engine_destroy_instance(e, orig);

    /* The replayed instance is recorded from its creation too. */
    fs_recorder_config rc;
    fs_recorder_config_default(&rc);
    rc.record_all = 1;
    rc.dir = ".";
    fs_recorder *r2 = fs_recorder_create(e, &rc, err, sizeof err);
    fs_instance_id live;
    fs_live_replay *lr =
        fs_live_replay_start(e, "live_source.mcap", 0, 0, fs_test_model, &live, err, sizeof err);
    if (!lr)
        fail_msg("%s", err);
    for (int i = 0; i < 3000 && !fs_live_replay_done(lr); i++)
        sleep_ms(2);
    assert_true(fs_live_replay_done(lr));
    fs_recording_info infos[4];
    size_t n = fs_recorder_list(r2, infos, 4);
    assert_int_equal(n, 1);
    char copy_path[600];
    snprintf(copy_path, sizeof copy_path, "%s", infos[0].path);
    fs_recorder_destroy(r2); /* completes the live instance's recording */
    fs_live_replay_stop(lr);
    fs_engine_destroy(e);

    states *a = read_states("live_source.mcap"), *b = read_states(copy_path);
    unsigned matched = 0, seg_a = 0;
    for (unsigned i = 0, j = 0; i < a->n; i++) {
        if (i && a->step[i] < a->step[i - 1])
            seg_a++; /* a reset */
        /* find the same step of the same segment in b */
        unsigned seg_b = 0;
        for (j = 0; j < b->n; j++) {
            if (j && b->step[j] < b->step[j - 1])
                seg_b++;
            if (seg_b == seg_a && b->step[j] == a->step[i])
                break;
        }
        if (j == b->n)
            fail_msg("state at step %lu (segment %u) not replayed", a->step[i], seg_a);
        assert_string_equal(a->text[i], b->text[j]);
        matched++;
    }
    printf("# live replay: %u recorded states reproduced bit for bit\n", matched);
    assert_true(matched > 10);
    assert_int_equal(seg_a, 1);
    free_states(a);
    free_states(b);
    remove(copy_path);
}

/* Seek: a slow replay (0.05x) jumps forward to its last step at once, and
 * back to an early step (the recording began at its initial state). */
static void test_live_replay_seeks(void **st)
{
    (void)st;
    char err[256];
    fs_engine_config ec;
    fs_engine_config_default(&ec);
    ec.n_workers = 1;
    fs_engine *e = fs_engine_create(&ec, err, sizeof err);
    assert_int_equal(fs_engine_start(e), FS_OK);
    fs_instance_id orig = record_from_creation(e, "live_seek.mcap");
    fs_engine_destroy_instance(e, orig);
    fs_replay *rp = fs_replay_load("live_seek.mcap", 0, fs_test_model, err, sizeof err);
    uint64_t last = fs_replay_last_step(rp);
    fs_replay_free(rp);
    assert_true(last > 100);
    fs_instance_id live;
    fs_live_replay *lr =
        fs_live_replay_start(e, "live_seek.mcap", 0, 0.05, fs_test_model, &live, err, sizeof err);
    assert_non_null(lr);
    assert_int_equal(fs_live_replay_seek(lr, last + 1, err, sizeof err), FS_EINVAL);
    /* 40 steps before the recorded reset: then on at 1 step per 20 ms */
    uint64_t target = last - 40;
    assert_int_equal(fs_live_replay_seek(lr, target, err, sizeof err), FS_OK);
    fs_instance_info info = {0};
    for (int i = 0; i < 2500; i++) { /* at 0.05x this would take 8 s */
        fs_engine_instance_info(e, live, &info);
        if (info.step >= target)
            break;
        sleep_ms(2);
    }
    if (info.step < target || info.step >= last)
        fail_msg("at step %llu after the seek to %llu", (unsigned long long)info.step,
                 (unsigned long long)target);
    assert_int_equal(fs_live_replay_seek(lr, 60, err, sizeof err), FS_OK);
    for (int i = 0; i < 2500; i++) {
        fs_engine_instance_info(e, live, &info);
        if (info.step >= 60 && info.step < 80) /* back there, then 1 step per 20 ms */
            break;
        sleep_ms(2);
    }
    assert_true(info.step >= 60 && info.step < 60 + 20); /* then on at 0.05x: 1 step / 20 ms */
    fs_live_replay_stop(lr);
    assert_int_equal(fs_engine_instance_info(e, live, &info), FS_ENOINST);
    fs_engine_destroy(e);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_session_replays_bit_identically_50hz),
        cmocka_unit_test(test_session_replays_bit_identically_every_step),
        cmocka_unit_test(test_changed_state_fails_the_check),
        cmocka_unit_test(test_full_queue_stops_recording_not_simulation),
        cmocka_unit_test(test_many_instances_attach_in_batches),
        cmocka_unit_test(test_live_replay_reproduces_recording),
        cmocka_unit_test(test_live_replay_seeks),
        cmocka_unit_test(test_disk_full_stops_recording_not_simulation),
        cmocka_unit_test(test_destroyed_event_names_the_last_step),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
