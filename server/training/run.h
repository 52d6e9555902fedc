/* run.h — an exercise run end to end: score a recording offline, run an
 * exercise in-process with a scripted operator (recorded and scored live),
 * and the JSON result of a run.
 *
 * Offline and live scoring see the same records: every model step of the
 * instance from its first, at t = step · dt, with the command that step
 * used, until the exercise is over (fs_scorer_done); so the live score of
 * a run equals the offline score of its recording, bit for bit.
 *
 * Threading: each call is self-contained (fs_exercise_run starts and stops
 * its own engine). Ownership: results are the caller's (json_decref).
 */
#ifndef FS_TRAINING_RUN_H
#define FS_TRAINING_RUN_H

#include <stdint.h>

#include <jansson.h>

#include "exercise.h"
#include "operator.h"
#include "score.h"

#define FS_SCORE_LOG_MAX 512

/* The rules that fired during a run, in order (the first FS_SCORE_LOG_MAX;
 * `lost` counts the rest, which still count in the score). */
/* A fault injected or cleared during the run (an instructor's; recorded as
 * an event, docs/recording.md), at run time t [s]; the names point into the
 * model's static fault table. */
#define FS_FAULT_LOG_MAX 32
typedef struct fs_fault_note {
    double t;
    const char *fault, *target;
    int clear;
    double value;
} fs_fault_note;

typedef struct fs_score_log {
    fs_score_event ev[FS_SCORE_LOG_MAX];
    unsigned n, lost;
    fs_fault_note faults[FS_FAULT_LOG_MAX]; /* the first FS_FAULT_LOG_MAX */
    unsigned n_faults, faults_lost;
} fs_score_log;

/* Every metric's running value sampled at a fixed rate, for report plots:
 * v[k * n_metrics + i] is metric i at t[k]. Owned by the caller
 * (fs_score_series_free). */
typedef struct fs_score_series {
    double dt; /* sample interval [s] */
    unsigned n_metrics;
    size_t n, cap;
    double *t, *v;
} fs_score_series;
void fs_score_series_free(fs_score_series *series);

/* Note fault f of model m, applied before the step after `step` (dt s each),
 * in log (the first FS_FAULT_LOG_MAX; faults_lost counts the rest); s: the
 * run's scorer, whose first record is the run's time 0. */
void fs_score_log_fault(fs_score_log *log, const fs_scorer *s, const fs_model *m, uint64_t step,
                        double dt, const fs_fault *f);

/* Score instance `instance` (0 = the first) of the recording at path.
 * The machine must be the exercise's. With series non-NULL, also sample
 * every metric every series_dt seconds (series_dt > 0) into it.
 * 0, or -1 with the reason in err. */
int fs_score_recording(const char *path, uint32_t instance, const fs_exercise *ex, fs_scorer *s,
                       fs_score_log *log, fs_score_series *series, double series_dt, char *err,
                       size_t errlen);

/* Run ex on an in-process engine (dt 1 ms) with a scripted operator that
 * commands every 20 ms, recording every command into record_path
 * (states at 10 Hz), scoring live. 0, or -1 with the reason in err. */
int fs_exercise_run(const fs_exercise *ex, fs_operator_kind kind, uint64_t seed,
                    const char *record_path, fs_scorer *live, fs_score_log *log, char *err,
                    size_t errlen);

/* {"exercise", "title", "machine", "score", "base", "goal", "goal_t",
 *  "duration_s", "metrics": [...], "rules": [...], "events": [...],
 *  "faults": [...]}
 * (docs/training.md). trainee and recording may be NULL. */
json_t *fs_score_result_json(const fs_scorer *s, const fs_score_log *log, const char *trainee,
                             const char *recording);

#endif
