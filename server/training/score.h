/* score.h — scoring a run of an exercise (exercise.h) from its state
 * records: the metrics, the rules that fire, the goal, the score.
 *
 * A scorer is a plain struct advanced by pure functions: feed it every
 * record of a run in time order (t, the observation, the command in force),
 * live from the engine or offline from a recording; the same records give
 * the same bits. It reads the records only through the field references of
 * the exercise, so it knows no machine struct.
 *
 * Discretisation (docs/training.md): integrals are trapezoids between
 * successive records; idle time counts the interval [t_prev, t] when the
 * record at t is idle; the amplitude window is kept as FS_SCORE_BUCKETS
 * min/max buckets of window_s / FS_SCORE_BUCKETS each, so it forgets in
 * steps of one bucket.
 *
 * Ownership: the scorer points at the exercise, which must outlive it.
 * Threading: one scorer per thread; no shared state.
 */
#ifndef FS_SCORE_H
#define FS_SCORE_H

#include "exercise.h"

#define FS_SCORE_BUCKETS 64

typedef struct fs_metric_state {
    double value; /* the running value */
    double acc;   /* integral, count or sum behind value */
    double prev;  /* previous integrand (work) */
    int above;    /* edge detectors: condition at the previous record */
    /* amplitude: min/max per bucket, ring indexed by bucket number */
    double bmin[FS_SCORE_BUCKETS], bmax[FS_SCORE_BUCKETS];
    long bucket; /* the current bucket's number (-1: none yet) */
} fs_metric_state;

typedef struct fs_rule_state {
    int armed;    /* may fire */
    int cond;     /* condition at the previous record */
    double since; /* when the condition last became true */
    double last;  /* the metric at the previous record (rises) */
    unsigned fired;
} fs_rule_state;

/* One rule firing. */
typedef struct fs_score_event {
    double t;      /* [s] from the first record */
    unsigned rule; /* index into the exercise's rules */
    double value;  /* the metric's value when it fired */
    double points;
    double score; /* the score after it */
} fs_score_event;

typedef struct fs_scorer {
    const fs_exercise *ex;
    int started;  /* 0 no record yet, 1 after the first, 2 after later ones */
    double t0, t; /* first and latest record time [s] */
    fs_metric_state m[FS_EX_MAX_METRICS];
    fs_rule_state r[FS_EX_MAX_RULES];
    /* cycles */
    int cycle_above;
    unsigned cycles, off_truck;
    double first_cycle_t, last_cycle_t, load_sum;
    int over_truck_low;
    unsigned truck_contacts;
    /* task */
    unsigned zones_reached;
    int targets_in;
    double targets_since;
    int goal;      /* the goal is reached */
    double goal_t; /* ... at this time from the first record */
    int finished;  /* fs_scorer_finish ran */
    double score;
} fs_scorer;

void fs_scorer_init(fs_scorer *s, const fs_exercise *ex);

/* Feed one record: t [s] (any origin, increasing), obs and cmd the
 * machine's observation and command structs. Writes the rules that fired
 * at this record to out (up to cap; more are still counted in the score)
 * and returns how many fired. Records after finish are ignored. */
int fs_scorer_sample(fs_scorer *s, double t, const void *obs, const void *cmd, fs_score_event *out,
                     int cap);

/* The run ended: evaluate the "at": "end" rules on the final values.
 * Returns how many fired (written to out as above). Idempotent. */
int fs_scorer_finish(fs_scorer *s, fs_score_event *out, int cap);

/* Whether the run is over: goal reached or the time limit passed. */
int fs_scorer_done(const fs_scorer *s);

#endif
