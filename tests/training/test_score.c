/* test_score.c — scoring (server/training/score.h) against values computed
 * by hand, on synthetic series of a small test machine whose observation
 * is set directly: a known cycle, a known sway amplitude, a known margin
 * crossing, known work, contacts, coordination and idle time. */
#include <stdlib.h>
#include <string.h>

#include "fs_test.h"

#include "catalog.h"
#include "score.h"

/* The test machine: only its field tables matter to scoring. */
typedef struct tm_obs {
    double phase, payload, swing, height, margin, sway, force[3], power[2], torque[2], speed[2],
        point[3];
} tm_obs;
typedef struct tm_cmd {
    double axis[3];
} tm_cmd;
typedef struct tm_params {
    double unused;
} tm_params;

static void tm_default(void *p)
{
    memset(p, 0, sizeof(tm_params));
}
static int tm_set(void *p, const char *key, double number, const char *text, char *err,
                  size_t errlen)
{
    (void)p, (void)number, (void)text;
    snprintf(err, errlen, "no parameter \"%s\"", key);
    return -1;
}
static int tm_finalize(void *p, char *err, size_t errlen)
{
    (void)p, (void)err, (void)errlen;
    return 0;
}
static void tm_neutral(const void *p, void *c)
{
    (void)p;
    memset(c, 0, sizeof(tm_cmd));
}

#define O(n, c)                                                                                    \
    {                                                                                              \
#n, FS_FIELD_F64, offsetof(tm_obs, n), c, "", ""                                           \
    }
static const fs_field TM_OBS[] = {O(phase, 1),  O(payload, 1), O(swing, 1), O(height, 1),
                                  O(margin, 1), O(sway, 1),    O(force, 3), O(power, 2),
                                  O(torque, 2), O(speed, 2),   O(point, 3)};
static const fs_field TM_CMD[] = {{"axis", FS_FIELD_F64, offsetof(tm_cmd, axis), 3, "1", ""}};
static const fs_model TM = {.name = "scoretest",
                            .params_size = sizeof(tm_params),
                            .command_size = sizeof(tm_cmd),
                            .obs_size = sizeof(tm_obs),
                            .params_default = tm_default,
                            .params_set = tm_set,
                            .params_finalize = tm_finalize,
                            .command_neutral = tm_neutral,
                            .command_fields = TM_CMD,
                            .n_command_fields = 1,
                            .obs_fields = TM_OBS,
                            .n_obs_fields = sizeof TM_OBS / sizeof TM_OBS[0]};

static void load(const char *text, fs_exercise *ex)
{
    json_error_t je;
    json_t *doc = json_loads(text, 0, &je);
    if (!doc)
        fail_msg("test exercise: %s (line %d)", je.text, je.line);
    char err[400];
    if (fs_exercise_parse(doc, ex, err, sizeof err))
        fail_msg("test exercise: %s", err);
    json_decref(doc);
}

static double metric(const fs_scorer *s, const char *name)
{
    for (unsigned i = 0; i < s->ex->n_metrics; i++)
        if (!strcmp(s->ex->metrics[i].name, name))
            return s->m[i].value;
    fail_msg("no metric %s", name);
    return 0;
}

#define HEAD                                                                                       \
    "{\"schema\":\"fieldsim-exercise/"                                                             \
    "1\",\"name\":\"t\",\"title\":\"t\",\"machine\":\"scoretest\","

/* A known cycle: passes (phase rising above 2.5) at t = 10, 40, 70 s with
 * 9, 10 and 11 t in the bucket, the last one swung to 0.9 rad instead of
 * the truck's 1.5708 ± 0.35. */
static void a_known_cycle(void **st)
{
    (void)st;
    fs_exercise ex;
    load(HEAD "\"task\":{\"kind\":\"passes\",\"text\":\"x\",\"passes\":3,\"truck\":{"
              "\"swing_field\":\"swing\",\"swing\":1.5708,\"tolerance\":0.35,"
              "\"height_field\":\"height\",\"rim\":3}},\"time_limit_s\":100,"
              "\"scoring\":{\"cycle\":{\"field\":\"phase\",\"above\":2.5,\"load\":\"payload\"},"
              "\"metrics\":[{\"name\":\"n\",\"kind\":\"cycles\"},"
              "{\"name\":\"ct\",\"kind\":\"cycle_time\"},"
              "{\"name\":\"ppp\",\"kind\":\"payload_per_pass\"},"
              "{\"name\":\"moved\",\"kind\":\"payload_moved\"},"
              "{\"name\":\"prod\",\"kind\":\"productivity\"},"
              "{\"name\":\"off\",\"kind\":\"dumps_off_truck\"},"
              "{\"name\":\"hit\",\"kind\":\"truck_contacts\"},"
              "{\"name\":\"work\",\"kind\":\"work\",\"field\":\"power\"},"
              "{\"name\":\"jpk\",\"kind\":\"ratio\",\"num\":\"work\",\"den\":\"moved\"}],"
              "\"rules\":[{\"metric\":\"off\",\"when\":\"rises\",\"points\":-20,\"message\":\"o\"},"
              "{\"metric\":\"hit\",\"when\":\"rises\",\"points\":-25,\"message\":\"h\"},"
              "{\"metric\":\"n\",\"when\":\"smaller\",\"value\":3,\"at\":\"end\","
              "\"points\":-40,\"message\":\"few\"}]}}",
         &ex);
    fs_scorer s;
    fs_scorer_init(&s, &ex);
    fs_score_event ev[8];
    const double pass_t[3] = {10, 40, 70}, load_kg[3] = {9000, 10000, 11000},
                 swing[3] = {1.5708, 1.6, 0.9};
    int off_fired_at = -1, hits = 0;
    for (int k = 0; k <= 800; k++) { /* 0 .. 80 s at 0.1 s */
        double t = k * 0.1;
        tm_obs o = {0};
        tm_cmd c = {{0}};
        o.height = 5;
        o.power[0] = 2000, o.power[1] = -1000; /* |2000| + |-1000| = 3 kW throughout */
        for (int p = 0; p < 3; p++)
            if (t >= pass_t[p] - 1e-9 && t < pass_t[p] + 2 - 1e-9) {
                o.phase = 3, o.payload = load_kg[p], o.swing = swing[p];
                /* the second pass dips below the rim over the truck for 0.5 s */
                if (p == 1 && t >= 40.5 - 1e-9 && t < 41 - 1e-9)
                    o.height = 2.5;
            }
        int n = fs_scorer_sample(&s, 100 + t, &o, &c, ev, 8); /* any time origin */
        for (int i = 0; i < n; i++) {
            if (!strcmp(ex.rules[ev[i].rule].message, "o"))
                off_fired_at = k;
            if (!strcmp(ex.rules[ev[i].rule].message, "h"))
                hits++;
        }
        if (k < 700)
            assert_false(s.goal);
    }
    assert_true(s.goal);
    assert_close_abs(s.goal_t, 170, 1e-9); /* the third pass, at t0 + 70 s */
    assert_close_abs(metric(&s, "n"), 3, 0);
    assert_close_abs(metric(&s, "ct"), 30, 1e-9);          /* (70 - 10) / 2 */
    assert_close_abs(metric(&s, "ppp"), 10000, 1e-9);      /* (9 + 10 + 11) t / 3 */
    assert_close_abs(metric(&s, "moved"), 30000, 1e-9);    /* kg */
    assert_close_abs(metric(&s, "prod"), 1350, 1e-9);      /* 30 t in 80 s = 1350 t/h */
    assert_close_abs(metric(&s, "off"), 1, 0);             /* only 0.9 rad is outside */
    assert_close_abs(metric(&s, "hit"), 1, 0);             /* one dip below the rim */
    assert_close_abs(metric(&s, "work"), 3000 * 80, 1e-6); /* 3 kW for 80 s */
    assert_close_abs(metric(&s, "jpk"), 240000.0 / 30000, 1e-9);
    assert_int_equal(off_fired_at, 700);
    assert_int_equal(hits, 1);
    assert_int_equal(fs_scorer_finish(&s, ev, 8), 0); /* three passes: no end deduction */
    assert_close_abs(s.score, 100 - 20 - 25, 0);
    fs_exercise_free(&ex);
}

/* A known sway amplitude: 0.2 sin(πt) (period 2 s) for 10 s, then 0.05
 * sin(πt): over a 4 s window the amplitude is 0.2, then — once the window
 * holds only the small swing — 0.05. A greater_for rule at 0.15 for 2 s
 * fires where hand computation puts it. */
static void a_known_sway_amplitude(void **st)
{
    (void)st;
    fs_exercise ex;
    load(HEAD "\"task\":{\"kind\":\"targets\",\"text\":\"x\",\"hold_s\":1000,\"targets\":[{"
              "\"field\":\"swing\",\"value\":0,\"tolerance\":1}]},\"time_limit_s\":100,"
              "\"scoring\":{\"metrics\":[{\"name\":\"sway\",\"kind\":\"amplitude\","
              "\"field\":\"sway\",\"window_s\":4}],\"rules\":[{\"metric\":\"sway\","
              "\"when\":\"greater_for\",\"value\":0.15,\"window_s\":2,\"points\":-5,"
              "\"message\":\"s\"}]}}",
         &ex);
    fs_scorer s;
    fs_scorer_init(&s, &ex);
    fs_score_event ev[4];
    int fired_at = -1;
    double at_10 = 0;
    for (int k = 0; k <= 2000; k++) { /* 0 .. 20 s at 0.01 s */
        double t = k * 0.01;
        tm_obs o = {0};
        tm_cmd c = {{0}};
        o.sway = (k <= 1000 ? 0.2 : 0.05) * sin(M_PI * t);
        if (fs_scorer_sample(&s, t, &o, &c, ev, 4) > 0) {
            assert_int_equal(fired_at, -1);
            fired_at = k;
        }
        if (k == 1000)
            at_10 = s.m[0].value;
    }
    /* The amplitude (max − min)/2 passes 0.15 when the minimum passes −0.1
     * (the maximum 0.2 came at t = 0.5): sin(πt) < −1/2 first at t = 1.17;
     * 2 s later, at 3.17 s, the rule fires. */
    assert_int_equal(fired_at, 317);
    assert_close_abs(at_10, 0.2, 1e-9);
    /* At 20 s the window (16 s .. 20 s, in 1/16 s buckets) holds only the
     * 0.05 swing. */
    assert_close_abs(s.m[0].value, 0.05, 1e-9);
    assert_close_abs(s.score, 95, 0);
    fs_exercise_free(&ex);
}

/* A known margin crossing: the margin falls 0.8 − 0.1 t; a "smaller than
 * 0.45" rule fires once, at the first record past 3.5 s; a smaller_for
 * rule with repeat fires on each stay under 0.6 of 1 s, re-arming when the
 * margin comes back. The zones and the targets goal on the same series. */
static void a_known_margin_crossing(void **st)
{
    (void)st;
    fs_exercise ex;
    load(HEAD "\"task\":{\"kind\":\"zones\",\"text\":\"x\",\"point\":\"point\",\"zones\":["
              "{\"center\":[1,0,0],\"radius\":0.1},{\"center\":[0,1,0],\"radius\":0.1}]},"
              "\"time_limit_s\":100,\"scoring\":{\"metrics\":["
              "{\"name\":\"min\",\"kind\":\"min\",\"field\":\"margin\"},"
              "{\"name\":\"now\",\"kind\":\"value\",\"field\":\"margin\"},"
              "{\"name\":\"z\",\"kind\":\"zones\"}],\"rules\":["
              "{\"metric\":\"min\",\"when\":\"smaller\",\"value\":0.45,\"points\":-25,"
              "\"message\":\"low\"},"
              "{\"metric\":\"now\",\"when\":\"smaller_for\",\"value\":0.6,\"window_s\":1,"
              "\"repeat\":true,\"points\":-1,\"message\":\"under\"},"
              "{\"metric\":\"z\",\"when\":\"equal\",\"value\":2,\"tolerance\":0,"
              "\"at\":\"end\",\"points\":10,\"message\":\"zones\"}]}}",
         &ex);
    fs_scorer s;
    fs_scorer_init(&s, &ex);
    fs_score_event ev[4];
    int low_at = -1, under = 0;
    for (int k = 0; k <= 100; k++) { /* 0 .. 10 s at 0.1 s */
        double t = k * 0.1;
        tm_obs o = {0};
        tm_cmd c = {{0}};
        /* down from 0.8 to 0.3 at 5 s, back up to 0.8 by 6 s, down again */
        o.margin = t <= 5 ? 0.8 - 0.1 * t : t <= 6 ? 0.3 + 0.5 * (t - 5) : 0.8 - 0.1 * (t - 6);
        /* the point visits zone 2 first (ignored: out of order), then 1, then 2 */
        if (k == 20)
            o.point[1] = 1;
        if (k == 40)
            o.point[0] = 1.05;
        if (k == 60)
            o.point[1] = 0.95;
        int n = fs_scorer_sample(&s, t, &o, &c, ev, 4);
        for (int i = 0; i < n; i++) {
            if (!strcmp(ex.rules[ev[i].rule].message, "low")) {
                assert_int_equal(low_at, -1);
                low_at = k;
                assert_true(ev[i].value < 0.45);
            } else {
                under++;
            }
        }
        if (k == 39)
            assert_int_equal(s.zones_reached, 0);
    }
    assert_int_equal(low_at, 36); /* 0.8 − 0.36 = 0.44 < 0.45; 0.45 at 3.5 s is not */
    /* under 0.6 from 2.1 s; fires at 3.1 s; back over 0.6 at 5.7 s (re-arms);
     * under again from 8.1 s, fires at 9.1 s */
    assert_int_equal(under, 2);
    assert_close_abs(metric(&s, "min"), 0.3, 1e-12);
    assert_int_equal(s.zones_reached, 2);
    assert_true(s.goal);
    assert_close_abs(s.goal_t, 6.0, 1e-9);
    assert_int_equal(fs_scorer_finish(&s, ev, 4), 1);
    assert_int_equal(fs_scorer_finish(&s, ev, 4), 0); /* idempotent */
    assert_close_abs(s.score, 100 - 25 - 2 + 10, 0);
    fs_exercise_free(&ex);
}

/* Coordination, idle time, contacts, peaks and work with a second factor. */
static void coordination_idle_contacts_work(void **st)
{
    (void)st;
    fs_exercise ex;
    load(HEAD "\"task\":{\"kind\":\"targets\",\"text\":\"x\",\"hold_s\":1000,\"targets\":[{"
              "\"field\":\"swing\",\"value\":5,\"tolerance\":0.1}]},\"time_limit_s\":9,"
              "\"scoring\":{\"metrics\":["
              "{\"name\":\"act\",\"kind\":\"active\",\"field\":\"cmd.axis\",\"threshold\":0.05},"
              "{\"name\":\"act_max\",\"kind\":\"max\",\"field\":\"cmd.axis[0]\"},"
              "{\"name\":\"idle\",\"kind\":\"idle_time\",\"field\":\"cmd.axis\","
              "\"threshold\":0.05},"
              "{\"name\":\"touch\",\"kind\":\"contacts\",\"field\":\"force\",\"threshold\":50},"
              "{\"name\":\"fpeak\",\"kind\":\"max_abs\",\"field\":\"force\"},"
              "{\"name\":\"w\",\"kind\":\"work\",\"field\":\"torque\",\"times\":\"speed\"}],"
              "\"rules\":[{\"metric\":\"act\",\"when\":\"greater\",\"value\":1.5,\"repeat\":true,"
              "\"points\":2,\"message\":\"two at once\"}]}}",
         &ex);
    fs_scorer s;
    fs_scorer_init(&s, &ex);
    fs_score_event ev[4];
    int bonuses = 0;
    for (int k = 0; k <= 100; k++) { /* 0 .. 10 s at 0.1 s */
        double t = k * 0.1;
        tm_obs o = {0};
        tm_cmd c = {{0}};
        /* 0–2 s idle; 2–4 s one axis; 4–5 s two axes; 5–6 s idle (0.04 is
         * inside the dead band); 6–7 s three axes; 7–10 s idle */
        if (k >= 20 && k < 40)
            c.axis[0] = 0.5;
        if (k >= 40 && k < 50)
            c.axis[0] = 0.5, c.axis[2] = -0.3;
        if (k >= 50 && k < 60)
            c.axis[1] = 0.04;
        if (k >= 60 && k < 70)
            c.axis[0] = c.axis[1] = c.axis[2] = 1;
        /* contacts: two pulses of 3-4-0 N = 500 N (norm), one of 30 N */
        if ((k >= 10 && k < 15) || (k >= 30 && k < 32))
            o.force[0] = 300, o.force[1] = 400;
        if (k >= 50 && k < 55)
            o.force[2] = 30;
        o.torque[0] = 2, o.torque[1] = 3, o.speed[0] = 4, o.speed[1] = -5; /* 8 + 15 W */
        bonuses += fs_scorer_sample(&s, t, &o, &c, ev, 4);
        if (k == 45)
            assert_close_abs(metric(&s, "act"), 2, 0);
        if (k == 65)
            assert_close_abs(metric(&s, "act"), 3, 0);
        if (k == 89)
            assert_false(fs_scorer_done(&s));
    }
    assert_true(fs_scorer_done(&s)); /* the 9 s time limit passed */
    assert_false(s.goal);
    assert_int_equal(bonuses, 2); /* two separate stretches with >= 2 axes */
    /* Idle counts the interval ending at an idle record: the records
     * k = 1..19 (1.9 s; axis[0] moves from k = 20), k = 50..59 (1.0 s; 0.04
     * is inside the 0.05 dead band) and k = 70..100 (3.1 s). */
    assert_close_abs(metric(&s, "idle"), 1.9 + 1.0 + 3.1, 1e-9);
    assert_close_abs(metric(&s, "touch"), 2, 0);
    assert_close_abs(metric(&s, "fpeak"), 500, 1e-9);
    assert_close_abs(metric(&s, "act_max"), 1, 0);
    assert_close_abs(metric(&s, "w"), 23 * 10, 1e-9);
    fs_exercise_free(&ex);
}

/* The same records give the same bits (the live score equals the offline
 * score as long as both see the same records). */
static void scoring_is_deterministic(void **st)
{
    (void)st;
    fs_exercise ex;
    load(HEAD "\"task\":{\"kind\":\"targets\",\"text\":\"x\",\"hold_s\":1,\"targets\":[{"
              "\"field\":\"swing\",\"value\":0.5,\"tolerance\":0.01}]},\"time_limit_s\":50,"
              "\"scoring\":{\"metrics\":[{\"name\":\"a\",\"kind\":\"amplitude\","
              "\"field\":\"sway\",\"window_s\":1.3},{\"name\":\"w\",\"kind\":\"work\","
              "\"field\":\"power\"}],\"rules\":[{\"metric\":\"a\",\"when\":\"greater\","
              "\"value\":0.3,\"repeat\":true,\"points\":-1,\"message\":\"a\"}]}}",
         &ex);
    fs_scorer a, b;
    fs_scorer_init(&a, &ex);
    fs_scorer_init(&b, &ex);
    fs_score_event ev[4];
    srand(7);
    for (int k = 0; k < 5000; k++) {
        tm_obs o = {0};
        tm_cmd c = {{0}};
        o.sway = (double)rand() / RAND_MAX - 0.5;
        o.power[0] = (double)rand() / RAND_MAX * 1e4;
        o.swing = 0.5 * (1 - exp(-k * 0.001));
        fs_scorer_sample(&a, k * 0.005, &o, &c, ev, 4);
        fs_scorer_sample(&b, k * 0.005, &o, &c, ev, 4);
    }
    assert_memory_equal(&a.score, &b.score, sizeof a.score);
    assert_memory_equal(a.m, b.m, sizeof a.m);
    assert_true(a.score < 100); /* the random sway crossed 0.3 */
    fs_exercise_free(&ex);
}

int main(void)
{
    if (fs_catalog_add(&TM)) {
        fprintf(stderr, "cannot add the test machine\n");
        return 1;
    }
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(a_known_cycle),
        cmocka_unit_test(a_known_sway_amplitude),
        cmocka_unit_test(a_known_margin_crossing),
        cmocka_unit_test(coordination_idle_contacts_work),
        cmocka_unit_test(scoring_is_deterministic),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
