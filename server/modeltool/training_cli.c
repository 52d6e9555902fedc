/* training_cli.c — `fieldsim-model score FILE.mcap --exercise FILE.json`
 * (score a recorded run offline) and `fieldsim-model exercise check|run`
 * (validate exercise files; run one with a scripted operator, recorded and
 * scored live). Results are JSON on stdout (docs/training.md).
 * Exit status: 0 done, 1 the run's live and offline scores differ, 2 usage
 * or an unreadable file. */
#include <getopt.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "exercise_files.h"
#include "report.h"
#include "run.h"

/* An exercise by path or by the name of a shipped one (exercise_files.h). */
static int load_exercise(const char *arg, fs_exercise *ex, char *err, size_t errlen)
{
    char path[PATH_MAX];
    fs_exercise_find(arg, path, sizeof path);
    return fs_exercise_load(path, ex, err, errlen);
}

static int print_result(const fs_scorer *s, const fs_score_log *log, const char *trainee,
                        const char *recording)
{
    json_t *j = fs_score_result_json(s, log, trainee, recording);
    char *text = json_dumps(j, JSON_INDENT(2) | JSON_REAL_PRECISION(17));
    json_decref(j);
    if (!text)
        return 2;
    puts(text);
    free(text);
    return 0;
}

int score_cli(int argc, char **argv)
{
    static const struct option opts[] = {{"exercise", required_argument, NULL, 'e'},
                                         {"instance", required_argument, NULL, 'i'},
                                         {"help", no_argument, NULL, 'h'},
                                         {NULL, 0, NULL, 0}};
    const char *exercise = NULL;
    unsigned long id = 0;
    int c;
    optind = 1;
    while ((c = getopt_long(argc, argv, "e:i:h", opts, NULL)) != -1) {
        if (c == 'e')
            exercise = optarg;
        else if (c == 'i')
            id = strtoul(optarg, NULL, 10);
        else {
            fprintf(c == 'h' ? stdout : stderr,
                    "usage: fieldsim-model score FILE.mcap --exercise FILE.json [--instance ID]\n"
                    "  score a recorded run of an exercise; the result (score, metrics, rules,\n"
                    "  fired events) as JSON on stdout\n");
            return c == 'h' ? 0 : 2;
        }
    }
    if (!exercise || optind + 1 != argc) {
        fprintf(stderr, "fieldsim-model score: want FILE.mcap and --exercise FILE.json\n");
        return 2;
    }
    char err[400];
    fs_exercise ex;
    if (load_exercise(exercise, &ex, err, sizeof err)) {
        fprintf(stderr, "fieldsim-model score: %s\n", err);
        return 2;
    }
    fs_scorer *s = malloc(sizeof *s);
    fs_score_log *log = malloc(sizeof *log);
    int rc = 2;
    if (s && log &&
        fs_score_recording(argv[optind], (uint32_t)id, &ex, s, log, NULL, 0, err, sizeof err) == 0)
        rc = print_result(s, log, NULL, argv[optind]);
    else
        fprintf(stderr, "fieldsim-model score: %s\n", s && log ? err : "out of memory");
    free(s), free(log);
    fs_exercise_free(&ex);
    return rc;
}

int report_cli(int argc, char **argv)
{
    static const struct option opts[] = {{"exercise", required_argument, NULL, 'e'},
                                         {"instance", required_argument, NULL, 'i'},
                                         {"html", required_argument, NULL, 'H'},
                                         {"json", required_argument, NULL, 'j'},
                                         {"trainee", required_argument, NULL, 't'},
                                         {"help", no_argument, NULL, 'h'},
                                         {NULL, 0, NULL, 0}};
    const char *exercise = NULL, *html = NULL, *jpath = NULL, *trainee = NULL;
    unsigned long id = 0;
    int c;
    optind = 1;
    while ((c = getopt_long(argc, argv, "e:i:H:j:t:h", opts, NULL)) != -1) {
        switch (c) {
        case 'e':
            exercise = optarg;
            break;
        case 'i':
            id = strtoul(optarg, NULL, 10);
            break;
        case 'H':
            html = optarg;
            break;
        case 'j':
            jpath = optarg;
            break;
        case 't':
            trainee = optarg;
            break;
        default:
            fprintf(c == 'h' ? stdout : stderr,
                    "usage: fieldsim-model report FILE.mcap --exercise FILE.json --html OUT.html\n"
                    "                             [--json OUT.json] [--trainee NAME] "
                    "[--instance ID]\n"
                    "  the report of a recorded run: score, breakdown, fired rules, every\n"
                    "  metric plotted over time (HTML with SVG), and the same as JSON\n");
            return c == 'h' ? 0 : 2;
        }
    }
    if (!exercise || !html || optind + 1 != argc) {
        fprintf(stderr, "fieldsim-model report: want FILE.mcap, --exercise and --html\n");
        return 2;
    }
    char err[400];
    fs_exercise ex;
    if (load_exercise(exercise, &ex, err, sizeof err)) {
        fprintf(stderr, "fieldsim-model report: %s\n", err);
        return 2;
    }
    fs_scorer *s = malloc(sizeof *s);
    fs_score_log *log = malloc(sizeof *log);
    fs_score_series series = {0};
    int rc = 2;
    if (!s || !log ||
        fs_score_recording(argv[optind], (uint32_t)id, &ex, s, log, &series, 0.1, err,
                           sizeof err) != 0) {
        fprintf(stderr, "fieldsim-model report: %s\n", s && log ? err : "out of memory");
        goto out;
    }
    FILE *f = fopen(html, "w");
    if (!f || fs_report_html(f, s, log, &series, trainee, argv[optind]) != 0) {
        fprintf(stderr, "fieldsim-model report: cannot write %s\n", html);
        if (f)
            fclose(f);
        goto out;
    }
    if (fclose(f) != 0)
        goto out;
    if (jpath) {
        json_t *j = fs_report_json(s, log, &series, trainee, argv[optind]);
        int w = json_dump_file(j, jpath, JSON_INDENT(1) | JSON_REAL_PRECISION(17));
        json_decref(j);
        if (w != 0) {
            fprintf(stderr, "fieldsim-model report: cannot write %s\n", jpath);
            goto out;
        }
    }
    rc = 0;
out:
    fs_score_series_free(&series);
    free(s), free(log);
    fs_exercise_free(&ex);
    return rc;
}

static int exercise_check(int argc, char **argv)
{
    int rc = argc < 2 ? 2 : 0;
    for (int i = 1; i < argc; i++) {
        char err[400];
        fs_exercise ex;
        if (load_exercise(argv[i], &ex, err, sizeof err)) {
            fprintf(stderr, "%s: %s\n", argv[i], err);
            rc = 2;
            continue;
        }
        printf("%s: %s (%s, %u metrics, %u rules)\n", argv[i], ex.name, ex.machine, ex.n_metrics,
               ex.n_rules);
        fs_exercise_free(&ex);
    }
    return rc;
}

static int exercise_run(int argc, char **argv)
{
    static const struct option opts[] = {{"operator", required_argument, NULL, 'o'},
                                         {"record", required_argument, NULL, 'r'},
                                         {"seed", required_argument, NULL, 's'},
                                         {"help", no_argument, NULL, 'h'},
                                         {NULL, 0, NULL, 0}};
    const char *record = NULL, *opname = "good";
    unsigned long long seed = 1;
    int c;
    optind = 1;
    while ((c = getopt_long(argc, argv, "o:r:s:h", opts, NULL)) != -1) {
        if (c == 'o')
            opname = optarg;
        else if (c == 'r')
            record = optarg;
        else if (c == 's')
            seed = strtoull(optarg, NULL, 10);
        else {
            fprintf(c == 'h' ? stdout : stderr,
                    "usage: fieldsim-model exercise run FILE.json --record OUT.mcap\n"
                    "                                  [--operator good|careless] [--seed N]\n"
                    "  run the exercise with a scripted operator on an in-process engine,\n"
                    "  record it, score it live and again offline from the recording\n");
            return c == 'h' ? 0 : 2;
        }
    }
    fs_operator_kind kind;
    if (!record || optind + 1 != argc || fs_operator_parse(opname, &kind)) {
        fprintf(stderr, "fieldsim-model exercise run: want FILE.json, --record OUT.mcap and "
                        "--operator good|careless\n");
        return 2;
    }
    char err[400];
    fs_exercise ex;
    if (load_exercise(argv[optind], &ex, err, sizeof err)) {
        fprintf(stderr, "fieldsim-model exercise run: %s\n", err);
        return 2;
    }
    fs_scorer *live = malloc(sizeof *live), *off = malloc(sizeof *off);
    fs_score_log *llog = malloc(sizeof *llog), *olog = malloc(sizeof *olog);
    int rc = 2;
    if (!live || !off || !llog || !olog)
        snprintf(err, sizeof err, "out of memory");
    else if (fs_exercise_run(&ex, kind, seed, record, live, llog, err, sizeof err) == 0 &&
             fs_score_recording(record, 0, &ex, off, olog, NULL, 0, err, sizeof err) == 0) {
        rc = print_result(live, llog, opname, record);
        if (memcmp(&live->score, &off->score, sizeof live->score) || llog->n != olog->n) {
            fprintf(stderr,
                    "fieldsim-model exercise run: live score %.17g, offline score of the "
                    "recording %.17g: they differ\n",
                    live->score, off->score);
            rc = 1;
        }
    }
    if (rc == 2)
        fprintf(stderr, "fieldsim-model exercise run: %s\n", err);
    free(live), free(off), free(llog), free(olog);
    fs_exercise_free(&ex);
    return rc;
}

static int exercise_list(void)
{
    char err[300];
    int n = fs_exercise_list(stdout, err, sizeof err);
    if (n < 0)
        fprintf(stderr, "fieldsim-model exercise list: %s\n", err);
    return n < 0 ? 1 : 0;
}

int exercise_cli(int argc, char **argv)
{
    if (argc == 2 && !strcmp(argv[1], "list"))
        return exercise_list();
    if (argc >= 2 && !strcmp(argv[1], "check"))
        return exercise_check(argc - 1, argv + 1);
    if (argc >= 2 && !strcmp(argv[1], "run"))
        return exercise_run(argc - 1, argv + 1);
    fprintf(argc >= 2 && !strcmp(argv[1], "--help") ? stdout : stderr,
            "usage: fieldsim-model exercise list\n"
            "       fieldsim-model exercise check EXERCISE...\n"
            "       fieldsim-model exercise run EXERCISE --record OUT.mcap "
            "[--operator good|careless] [--seed N]\n"
            "EXERCISE (also for score/report --exercise) is a file, or the name of a\n"
            "shipped exercise (exercise list) found in the data dir's exercises/\n");
    return argc >= 2 && !strcmp(argv[1], "--help") ? 0 : 2;
}
