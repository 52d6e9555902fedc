/* test_exercise.c — exercise files (server/training/exercise.h): every
 * shipped exercise validates and means what it says; a malformed one is
 * refused with an error that names the offending field. */
#include <dirent.h>
#include <stdlib.h>
#include <string.h>

#include "fs_test.h"

#include "exercise.h"
#include "forwarder/forwarder.h"
#include "shovel/shovel_types.h"

#ifndef FS_EXERCISE_DIR
#error "FS_EXERCISE_DIR: the repository's exercises/ directory"
#endif

static void every_shipped_exercise_validates(void **st)
{
    (void)st;
    DIR *d = opendir(FS_EXERCISE_DIR);
    assert_non_null(d);
    unsigned per_machine[2] = {0, 0};
    struct dirent *e;
    while ((e = readdir(d))) {
        size_t n = strlen(e->d_name);
        if (n < 6 || strcmp(e->d_name + n - 5, ".json"))
            continue;
        char path[1024], err[400];
        snprintf(path, sizeof path, "%s/%s", FS_EXERCISE_DIR, e->d_name);
        fs_exercise ex;
        if (fs_exercise_load(path, &ex, err, sizeof err))
            fail_msg("%s: %s", e->d_name, err);
        /* The file is named after the exercise. */
        char want[FS_EX_NAME + 6];
        snprintf(want, sizeof want, "%s.json", ex.name);
        assert_string_equal(e->d_name, want);
        void *params = fs_exercise_params(&ex, err, sizeof err);
        if (!params)
            fail_msg("%s: params: %s", e->d_name, err);
        free(params);
        per_machine[!strcmp(ex.machine, "shovel")]++;
        assert_true(ex.n_metrics > 0);
        fs_exercise_free(&ex);
    }
    closedir(d);
    assert_true(per_machine[0] >= 3); /* forwarder */
    assert_true(per_machine[1] >= 3); /* shovel */
}

static void exercise_sections_reach_the_params_and_command(void **st)
{
    (void)st;
    char err[400];
    fs_exercise ex;
    assert_int_equal(
        fs_exercise_load(FS_EXERCISE_DIR "/forwarder-side-slope.json", &ex, err, sizeof err), 0);
    fs_fw_params *p = fs_exercise_params(&ex, err, sizeof err);
    assert_non_null(p);
    /* terrain and initial.params are the catalog overrides they name. */
    assert_close_abs(p->terrain.slope, 0.2, 0);
    assert_close_abs(p->terrain.heading, 1.5708, 0);
    assert_close_abs(p->tree_mass, 600, 0);
    assert_int_equal(ex.task.kind, FS_TASK_TARGETS);
    assert_int_equal(ex.task.n_targets, 1);
    assert_string_equal(ex.task.targets[0].field.field->name, "q");
    assert_int_equal(ex.task.targets[0].field.index, 0);
    assert_close_abs(ex.task.hold_s, 3, 0);
    free(p);
    fs_exercise_free(&ex);

    assert_int_equal(
        fs_exercise_load(FS_EXERCISE_DIR "/shovel-truck-hard.json", &ex, err, sizeof err), 0);
    void *sp = fs_exercise_params(&ex, err, sizeof err);
    fs_shovel_command c;
    fs_exercise_start_command(&ex, sp, &c);
    assert_int_equal(c.digging, 1); /* initial.command */
    fs_shovel_command neutral;
    ex.model->command_neutral(sp, &neutral);
    assert_int_equal(neutral.digging, 0); /* ...which the neutral command is not */
    assert_int_equal(ex.task.kind, FS_TASK_PASSES);
    assert_int_equal(ex.task.passes, 3);
    assert_true(ex.has_cycle);
    assert_true(ex.task.has_truck);
    /* The ratio names earlier metrics by index. */
    int ratio = -1;
    for (unsigned i = 0; i < ex.n_metrics; i++)
        if (ex.metrics[i].kind == FS_MET_RATIO)
            ratio = (int)i;
    assert_true(ratio > 0);
    assert_string_equal(ex.metrics[ex.metrics[ratio].num].name, "motor_work");
    assert_string_equal(ex.metrics[ex.metrics[ratio].den].name, "moved");
    free(sp);
    fs_exercise_free(&ex);
}

/* A small valid exercise, as text, that each case below breaks once. */
static const char *VALID =
    "{\"schema\":\"fieldsim-exercise/1\",\"name\":\"t\",\"title\":\"T\",\"machine\":\"forwarder\","
    "\"params\":{\"control\":\"joystick\"},\"terrain\":{\"ground\":\"level\"},"
    "\"initial\":{\"params\":{\"tree_mass\":100},\"command\":{\"axis[1]\":0}},"
    "\"task\":{\"kind\":\"zones\",\"text\":\"go\",\"point\":\"grapple\","
    "\"zones\":[{\"center\":[1,2,3],\"radius\":0.5},{\"center\":[4,5,6],\"radius\":0.5}]},"
    "\"time_limit_s\":60,\"scoring\":{\"metrics\":["
    "{\"name\":\"m\",\"kind\":\"min\",\"field\":\"stability\"},"
    "{\"name\":\"s\",\"kind\":\"amplitude\",\"field\":\"q[3]\",\"window_s\":2},"
    "{\"name\":\"z\",\"kind\":\"zones\"}],"
    "\"rules\":[{\"metric\":\"m\",\"when\":\"smaller\",\"value\":0.3,\"points\":-10,"
    "\"message\":\"low\"},{\"metric\":\"s\",\"when\":\"greater_for\",\"value\":0.1,"
    "\"window_s\":1,\"points\":-5,\"message\":\"sway\"}]}}";

/* Apply one edit (a JSON pointer-ish path and a new value, or NULL to
 * delete) to VALID and return the parse error (empty when it parsed). */
static void parse_edited(const char *const *path, json_t *value, char *err, size_t errlen)
{
    json_error_t je;
    json_t *doc = json_loads(VALID, 0, &je);
    assert_non_null(doc);
    json_t *at = doc;
    int n = 0;
    while (path[n + 1])
        n++;
    for (int i = 0; i < n; i++) {
        char *end;
        long k = strtol(path[i], &end, 10);
        at = *end ? json_object_get(at, path[i]) : json_array_get(at, (size_t)k);
        assert_non_null(at);
    }
    if (value)
        json_object_set_new(at, path[n], value);
    else
        json_object_del(at, path[n]);
    fs_exercise ex;
    err[0] = 0;
    if (fs_exercise_parse(doc, &ex, err, errlen) == 0) {
        err[0] = 0;
        fs_exercise_free(&ex);
    }
    json_decref(doc);
}

#define EXPECT(want, value, ...)                                                                   \
    do {                                                                                           \
        const char *p_[] = {__VA_ARGS__, NULL};                                                    \
        char e_[400];                                                                              \
        parse_edited(p_, value, e_, sizeof e_);                                                    \
        if (!strstr(e_, want))                                                                     \
            fail_msg("editing %s: error \"%s\" does not contain \"%s\"", p_[0], e_, want);         \
    } while (0)

static void the_valid_base_parses(void **st)
{
    (void)st;
    json_error_t je;
    json_t *doc = json_loads(VALID, 0, &je);
    fs_exercise ex;
    char err[400];
    if (fs_exercise_parse(doc, &ex, err, sizeof err))
        fail_msg("%s", err);
    assert_int_equal(ex.task.n_zones, 2);
    assert_close_abs(ex.task.zones[1].center[2], 6, 0);
    assert_int_equal(ex.n_rules, 2);
    assert_int_equal(ex.rules[1].when, FS_TRIG_GREATER_FOR);
    assert_close_abs(ex.rules[1].window_s, 1, 0);
    assert_close_abs(ex.base_score, 100, 0); /* the documented default */
    fs_exercise_free(&ex);
    json_decref(doc);
}

static void malformed_exercises_name_the_field(void **st)
{
    (void)st;
    EXPECT("machine: missing", NULL, "machine");
    EXPECT("machine: unknown machine \"digger\"", json_string("digger"), "machine");
    EXPECT("schema:", json_string("fieldsim-exercise/9"), "schema");
    EXPECT("colour: unknown key", json_string("red"), "colour");
    EXPECT("time_limit_s: must be a number", json_string("soon"), "time_limit_s");
    EXPECT("time_limit_s: -5 is outside", json_real(-5), "time_limit_s");
    EXPECT("params: override \"wings\": unknown forwarder parameter", json_integer(2), "params",
           "wings");
    EXPECT("params.ground: a terrain key", json_string("plane"), "params", "ground");
    EXPECT("params.tree_mass: an initial-state key", json_integer(5), "params", "tree_mass");
    EXPECT("terrain.control: not a terrain key", json_string("joystick"), "terrain", "control");
    EXPECT("terrain_slope", json_real(3.0), "terrain", "terrain_slope");
    EXPECT("initial.params.l2: not a initial-state key", json_real(3.0), "initial", "params", "l2");
    EXPECT("initial.command.nosuch:", json_real(1), "initial", "command", "nosuch");
    EXPECT("initial.command.axis: name one element", json_real(1), "initial", "command", "axis");
    EXPECT("task.kind: unknown kind \"fly\"", json_string("fly"), "task", "kind");
    EXPECT("task.point: \"tip_speed\" has 1 values, want 3", json_string("tip_speed"), "task",
           "point");
    EXPECT("task.zones[1].radius: -1 is outside", json_real(-1), "task", "zones", "1", "radius");
    EXPECT("task.zones[0].center: must be [x, y, z]", json_integer(3), "task", "zones", "0",
           "center");
    EXPECT("scoring.metrics[0].field: field \"nosuch\": forwarder has no observation field",
           json_string("nosuch"), "scoring", "metrics", "0", "field");
    EXPECT("scoring.metrics[0].field: field \"q[7]\": index 7 past the end", json_string("q[7]"),
           "scoring", "metrics", "0", "field");
    EXPECT("scoring.metrics[1].window_s: missing", NULL, "scoring", "metrics", "1", "window_s");
    EXPECT("scoring.metrics[1].kind: unknown metric kind \"wobble\"", json_string("wobble"),
           "scoring", "metrics", "1", "kind");
    EXPECT("scoring.metrics[1].name: \"m\" is used twice", json_string("m"), "scoring", "metrics",
           "1", "name");
    EXPECT("scoring.metrics[2].kind: a cycles metric needs scoring.cycle", json_string("cycles"),
           "scoring", "metrics", "2", "kind");
    EXPECT("scoring.rules[0].when: unknown trigger \"bigger\"", json_string("bigger"), "scoring",
           "rules", "0", "when");
    EXPECT("scoring.rules[0].metric: no metric named \"x\"", json_string("x"), "scoring", "rules",
           "0", "metric");
    EXPECT("scoring.rules[1].window_s: missing", NULL, "scoring", "rules", "1", "window_s");
    EXPECT("scoring.rules[0].points: must not be 0", json_integer(0), "scoring", "rules", "0",
           "points");
    EXPECT("scoring.rules[0].message: missing", NULL, "scoring", "rules", "0", "message");
    EXPECT("scoring.rules[0].at: must be", json_string("later"), "scoring", "rules", "0", "at");
    EXPECT("scoring.rules[0].when: a rises rule takes no value", json_string("rises"), "scoring",
           "rules", "0", "when");
    EXPECT("task: missing", NULL, "task");
}

static void a_syntax_error_names_line_and_column(void **st)
{
    (void)st;
    const char *path = "bad-syntax.json";
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs("{\n  \"schema\": \"fieldsim-exercise/1\",\n  \"name\" \"x\"\n}\n", f);
    fclose(f);
    fs_exercise ex;
    char err[400];
    assert_int_equal(fs_exercise_load(path, &ex, err, sizeof err), -1);
    if (!strstr(err, "bad-syntax.json:3:"))
        fail_msg("no line number in \"%s\"", err);
    remove(path);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(every_shipped_exercise_validates),
        cmocka_unit_test(exercise_sections_reach_the_params_and_command),
        cmocka_unit_test(the_valid_base_parses),
        cmocka_unit_test(malformed_exercises_name_the_field),
        cmocka_unit_test(a_syntax_error_names_line_and_column),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
