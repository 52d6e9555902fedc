/* test_live.c — the live exercise service (server/training/live.h) in
 * process, for the sanitizers (label threaded: TSan sees the worker's tee,
 * the scoring thread and the control thread together): an exercise started
 * on a running engine ends at its time limit by itself, another at a stop;
 * each run's live result equals the offline score of its recording
 * (fs_score_recording, a second path to the score: it re-simulates the
 * file), compared as doubles, bit for bit; a malformed exercise is refused
 * with the field's path; the rule events of the run are the result's. */
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "fs_test.h"

#include "catalog.h"
#include "engine.h"
#include "live.h"
#include "recorder.h"
#include "run.h"

static char tmpdir[] = "/tmp/fs_test_live_XXXXXX";

static json_t *setpoint_exercise(double time_limit_s)
{
    json_error_t jerr;
    json_t *doc = json_load_file(FS_EXERCISE_DIR "/forwarder-setpoint.json", 0, &jerr);
    assert_non_null(doc);
    json_object_set_new(doc, "time_limit_s", json_real(time_limit_s));
    return doc;
}

static void sleep_ms(long ms)
{
    struct timespec ts = {ms / 1000, (ms % 1000) * 1000000L};
    nanosleep(&ts, NULL);
}

/* Wait (up to 30 s) for instance id's exercise_end; counts its
 * exercise_rule events. */
static json_t *wait_end(fs_live *lv, fs_instance_id id, unsigned *rules)
{
    char want[16];
    snprintf(want, sizeof want, "%u", id);
    for (int i = 0; i < 3000; i++) {
        json_t *evs = fs_live_take_events(lv);
        size_t k;
        json_t *ev;
        json_t *end = NULL;
        json_array_foreach(evs, k, ev)
        {
            const char *kind = json_string_value(json_object_get(ev, "event"));
            if (strcmp(json_string_value(json_object_get(ev, "instance")), want) != 0)
                continue;
            if (!strcmp(kind, "exercise_rule"))
                (*rules)++;
            if (!strcmp(kind, "exercise_end"))
                end = json_incref(ev);
        }
        json_decref(evs);
        if (end)
            return end;
        sleep_ms(10);
    }
    fail_msg("no exercise_end for instance %u", id);
    return NULL;
}

/* The live result against the recording scored offline, value for value. */
static void assert_offline_equal(const json_t *result, const char *recording)
{
    char err[300], expath[700];
    snprintf(expath, sizeof expath, "%s.exercise.json", recording);
    fs_exercise ex;
    assert_int_equal(fs_exercise_load(expath, &ex, err, sizeof err), 0);
    fs_scorer *s = malloc(sizeof *s);
    fs_score_log *log = malloc(sizeof *log);
    if (fs_score_recording(recording, 0, &ex, s, log, NULL, 0, err, sizeof err) != 0)
        fail_msg("offline: %s", err);
    json_t *off = fs_score_result_json(s, log, NULL, recording);
    static const char *const keys[] = {"score", "duration_s"};
    for (unsigned i = 0; i < 2; i++)
        if (json_real_value(json_object_get(result, keys[i])) !=
            json_real_value(json_object_get(off, keys[i])))
            fail_msg("%s: live %.17g, offline %.17g", keys[i],
                     json_real_value(json_object_get(result, keys[i])),
                     json_real_value(json_object_get(off, keys[i])));
    json_t *lm = json_object_get(result, "metrics"), *om = json_object_get(off, "metrics");
    assert_int_equal(json_array_size(lm), ex.n_metrics);
    for (size_t i = 0; i < ex.n_metrics; i++) {
        double a = json_real_value(json_object_get(json_array_get(lm, i), "value"));
        double b = json_real_value(json_object_get(json_array_get(om, i), "value"));
        if (a != b)
            fail_msg("metric %s: live %.17g, offline %.17g", ex.metrics[i].name, a, b);
    }
    assert_int_equal(json_array_size(json_object_get(result, "events")), log->n);
    /* the faults an instructor put on the run, named at the same times */
    json_t *lf = json_object_get(result, "faults"), *of = json_object_get(off, "faults");
    assert_int_equal(json_array_size(lf), json_array_size(of));
    for (size_t i = 0; i < json_array_size(lf); i++) {
        json_t *a = json_array_get(lf, i), *b = json_array_get(of, i);
        assert_true(json_real_value(json_object_get(a, "t")) ==
                    json_real_value(json_object_get(b, "t")));
        assert_string_equal(json_string_value(json_object_get(a, "fault")),
                            json_string_value(json_object_get(b, "fault")));
        assert_string_equal(json_string_value(json_object_get(a, "target")),
                            json_string_value(json_object_get(b, "target")));
    }
    assert_true(json_real_value(json_object_get(off, "duration_s")) > 0.1);
    json_decref(off);
    free(s), free(log);
    fs_exercise_free(&ex);
}

/* A careless local controller: full deflection back and forth. */
static void drive(fs_engine *e, fs_instance_id id, int ms)
{
    fs_client_id me = FS_CLIENT_ID(FS_TRANSPORT_LOCAL, 7);
    _Alignas(16) unsigned char cmd[FS_HOLD_MAX_COMMAND];
    const fs_model *m = fs_catalog_find("forwarder");
    assert_int_equal(fs_engine_hold_command(e, id, cmd, m->command_size), FS_OK);
    const fs_field *axis = NULL;
    for (unsigned i = 0; i < m->n_command_fields; i++)
        if (!strcmp(m->command_fields[i].name, "axis"))
            axis = &m->command_fields[i];
    assert_non_null(axis);
    for (int t = 0; t < ms; t += 10) {
        double a[3] = {(t / 300) % 2 ? -1.0 : 1.0, 0.6, -0.6};
        memcpy(cmd + axis->offset, a, sizeof a);
        fs_engine_command(e, id, me, (uint64_t)t + 1, cmd, m->command_size);
        sleep_ms(10);
    }
}

static void live_runs_score_as_their_recordings(void **state)
{
    (void)state;
    char err[300];
    assert_non_null(mkdtemp(tmpdir));
    fs_engine_config ec;
    fs_engine_config_default(&ec);
    ec.n_workers = 1;
    fs_engine *e = fs_engine_create(&ec, err, sizeof err);
    assert_non_null(e);
    assert_int_equal(fs_engine_start(e), FS_OK);
    fs_recorder_config rc;
    fs_recorder_config_default(&rc);
    rc.dir = tmpdir;
    fs_recorder *r = fs_recorder_create(e, &rc, err, sizeof err);
    assert_non_null(r);
    fs_live *lv = fs_live_create(e, r, FS_EXERCISE_DIR, err, sizeof err);
    assert_non_null(lv);

    /* Refused, naming the field. */
    json_t *bad = setpoint_exercise(1);
    json_object_set_new(json_object_get(bad, "task"), "hold_s", json_string("long"));
    fs_live_started *st = malloc(sizeof *st);
    int is_bad = 0;
    assert_int_equal(fs_live_start(lv, bad, NULL, st, &is_bad, err, sizeof err), -1);
    assert_int_equal(is_bad, 1);
    assert_non_null(strstr(err, "task.hold_s"));
    json_decref(bad);

    /* 1. The time limit (1 s of sim time), driven carelessly. */
    json_t *doc = setpoint_exercise(1);
    if (fs_live_start(lv, doc, "bay-1", st, &is_bad, err, sizeof err) != 0)
        fail_msg("start: %s", err);
    fs_instance_id id = st->instance;
    assert_int_equal(fs_live_go(lv, id), FS_OK);
    json_t *rows = fs_live_list(lv);
    assert_int_equal(json_array_size(rows), 1);
    assert_string_equal(json_string_value(json_object_get(json_array_get(rows, 0), "station")),
                        "bay-1");
    json_decref(rows);
    drive(e, id, 600);
    unsigned rules = 0;
    json_t *end = wait_end(lv, id, &rules);
    assert_string_equal(json_string_value(json_object_get(end, "reason")), "time_limit");
    json_t *result = json_object_get(end, "result");
    assert_int_equal(json_array_size(json_object_get(result, "events")), rules);
    assert_offline_equal(result, json_string_value(json_object_get(end, "recording")));
    json_decref(end);

    /* 2. A stop, mid-run. */
    assert_int_equal(fs_live_start(lv, doc, NULL, st, &is_bad, err, sizeof err), 0);
    id = st->instance;
    assert_int_equal(fs_live_go(lv, id), FS_OK);
    drive(e, id, 300);
    /* an instructor's fault mid-run: in the state the scorer sees, named in
     * both results */
    const fs_model *fw = fs_catalog_find("forwarder");
    int kind = fs_fault_kind_find(fw, "line_pressure_loss");
    assert_true(kind >= 0);
    fs_fault f = {.kind = (uint32_t)kind, .target = 1, .clear = 0, .value = 0.5};
    assert_int_equal(fs_engine_fault(e, id, &f), FS_OK);
    drive(e, id, 400);
    json_t *stopped = NULL;
    assert_int_equal(fs_live_stop(lv, id, &stopped), FS_OK);
    assert_non_null(stopped);
    assert_string_equal(json_string_value(json_object_get(stopped, "reason")), "stopped");
    assert_int_equal(json_array_size(json_object_get(stopped, "faults")), 1);
    assert_offline_equal(stopped, st->recording);
    assert_int_equal(fs_live_stop(lv, id, NULL), FS_ENOINST);
    json_decref(stopped);
    json_decref(doc);
    free(st);

    fs_live_destroy(lv);
    fs_recorder_destroy(r);
    fs_engine_destroy(e);
    char cmd[200];
    snprintf(cmd, sizeof cmd, "rm -rf %s", tmpdir);
    assert_int_equal(system(cmd), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(live_runs_score_as_their_recordings),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
