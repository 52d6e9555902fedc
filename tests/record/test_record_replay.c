/* test_record_replay.c — record an operator session on both machines
 * (joystick input, lease take-over, pause, step requests, a reset) and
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
#include <cmocka.h>

#include "forwarder/forwarder.h"
#include "mcap_reader.h"
#include "mcap_writer.h"
#include "record_session.h"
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

static void run_until_stopped(fs_recorder *r, fs_engine *e, fs_instance_id id, uint32_t rec,
                              fs_recording_info *info)
{
    for (int i = 0; i < 5000; i++) {
        fs_recorder_list(r, NULL, 0);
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
    fs_engine_config ec;
    fs_engine_config_default(&ec);
    ec.n_workers = 1;
    fs_engine *e = fs_engine_create(&ec, err, sizeof err);
    void *p = fw_params();
    fs_instance_options o;
    fs_instance_options_default(&o);
    o.rtf = 0; /* as fast as possible: far more records than the writer drains per 10 ms */
    fs_instance_id id;
    assert_int_equal(fs_engine_create_instance(e, &fs_forwarder_model, p, &o, &id), FS_OK);
    free(p);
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
    fs_engine_config ec;
    fs_engine_config_default(&ec);
    ec.n_workers = 1;
    fs_engine *e = fs_engine_create(&ec, err, sizeof err);
    void *p = fw_params();
    fs_instance_options o;
    fs_instance_options_default(&o);
    o.rtf = 5;
    fs_instance_id id;
    assert_int_equal(fs_engine_create_instance(e, &fs_forwarder_model, p, &o, &id), FS_OK);
    free(p);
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

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_session_replays_bit_identically_50hz),
        cmocka_unit_test(test_session_replays_bit_identically_every_step),
        cmocka_unit_test(test_changed_state_fails_the_check),
        cmocka_unit_test(test_full_queue_stops_recording_not_simulation),
        cmocka_unit_test(test_disk_full_stops_recording_not_simulation),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
