/* exercise.h — a training exercise: a machine, its params, terrain and
 * initial state, a task with a goal, a time limit and the scoring rules,
 * read from a JSON file (the schema is docs/training.md) and validated
 * against the machine catalog and the machine's own field tables.
 *
 * Every error names the field it is about, as a JSON path
 * ("scoring.rules[2].when: ..."), so a trainer writing an exercise by hand
 * sees what to fix.
 *
 * Ownership: fs_exercise_load/_parse fill a caller-owned struct; the one
 * heap block it holds (params_json) is released by fs_exercise_free.
 * Threading: no shared state; any thread.
 */
#ifndef FS_EXERCISE_H
#define FS_EXERCISE_H

#include <stddef.h>

#include <jansson.h>

#include "fieldref.h"
#include "model.h"

#define FS_EX_NAME        64
#define FS_EX_TEXT        256
#define FS_EX_MAX_METRICS 24
#define FS_EX_MAX_RULES   32
#define FS_EX_MAX_ZONES   16
#define FS_EX_MAX_TARGETS 6
#define FS_EX_MAX_INIT    8

/* What a metric computes from the records (docs/training.md lists each
 * with its formula). The running value is defined at every sample; the
 * final value is the running value after the last sample. */
typedef enum {
    FS_MET_VALUE,            /* the field now */
    FS_MET_MIN,              /* smallest so far */
    FS_MET_MAX,              /* largest so far */
    FS_MET_MAX_ABS,          /* largest |field| (norm for a vector) so far */
    FS_MET_WORK,             /* ∫ Σ|field_i · times_i| dt (or ∫ Σ|field_i| dt) */
    FS_MET_CONTACTS,         /* rising edges of norm(field) > threshold */
    FS_MET_AMPLITUDE,        /* (max − min)/2 over the trailing window_s */
    FS_MET_ACTIVE,           /* how many of the vector's values have |v| > threshold now */
    FS_MET_IDLE_TIME,        /* time with every |v| <= threshold */
    FS_MET_CYCLES,           /* passes (the scoring's cycle edges) */
    FS_MET_CYCLE_TIME,       /* mean time between successive cycle edges */
    FS_MET_PAYLOAD_PER_PASS, /* mean load field at the cycle edges */
    FS_MET_PAYLOAD_MOVED,    /* sum of the load at the cycle edges */
    FS_MET_PRODUCTIVITY,     /* moved load per elapsed time, in t/h (load in kg) */
    FS_MET_RATIO,            /* metric num / metric den (0 while den is 0) */
    FS_MET_ZONES,            /* target zones reached, in order (zones task) */
    FS_MET_DUMPS_OFF_TRUCK,  /* cycle edges with the truck field outside the truck */
    FS_MET_TRUCK_CONTACTS,   /* rising edges of "below the rim while over the truck" */
    FS_MET_N_KINDS
} fs_metric_kind;

typedef struct fs_ex_metric {
    char name[FS_EX_NAME];
    fs_metric_kind kind;
    fs_fieldref field; /* the signal, for kinds that read one */
    fs_fieldref times; /* FS_MET_WORK: the second factor (has_times) */
    int has_field, has_times;
    double threshold; /* contacts, active, idle_time */
    double window_s;  /* amplitude */
    int num, den;     /* ratio: metric indices (earlier metrics only) */
    char unit[16];
} fs_ex_metric;

typedef enum {
    FS_TRIG_GREATER,     /* becomes > value */
    FS_TRIG_SMALLER,     /* becomes < value */
    FS_TRIG_EQUAL,       /* becomes |m − value| <= tolerance */
    FS_TRIG_GREATER_FOR, /* stays > value for window_s */
    FS_TRIG_SMALLER_FOR, /* stays < value for window_s */
    FS_TRIG_RISES,       /* each record the metric is larger than at the one before
                          * (a count: each contact, each dump off the truck) */
    FS_TRIG_N
} fs_trigger_kind;

typedef struct fs_ex_rule {
    int metric; /* index into metrics */
    fs_trigger_kind when;
    double value, tolerance, window_s;
    double points; /* < 0 deduction, > 0 bonus */
    int repeat;    /* 1: fires again each time the condition re-arms */
    int at_end;    /* 1: evaluated once on the final value, not live */
    char message[FS_EX_TEXT];
} fs_ex_rule;

typedef enum { FS_TASK_ZONES, FS_TASK_TARGETS, FS_TASK_PASSES } fs_task_kind;

typedef struct fs_ex_zone {
    double center[3]; /* [m], in the frame of the task's point field */
    double radius;    /* [m] */
} fs_ex_zone;

typedef struct fs_ex_target {
    fs_fieldref field; /* one element */
    double value, tolerance;
} fs_ex_target;

typedef struct fs_ex_task {
    fs_task_kind kind;
    char text[FS_EX_TEXT]; /* the instruction shown to the trainee */
    /* zones: the point (a 3-vector field) visits zones[0..n) in order */
    fs_fieldref point;
    fs_ex_zone zones[FS_EX_MAX_ZONES];
    unsigned n_zones;
    /* targets: every target within tolerance at once for hold_s */
    fs_ex_target targets[FS_EX_MAX_TARGETS];
    unsigned n_targets;
    double hold_s;
    /* passes: the goal is `passes` cycle edges; the truck (optional) */
    unsigned passes;
    int has_truck;
    fs_fieldref truck_field;             /* the swing angle, one element */
    double truck_swing, truck_tolerance; /* [rad] */
    fs_fieldref truck_height;            /* the bucket height, one element */
    double truck_rim;                    /* [m]: below it over the truck = contact */
} fs_ex_task;

typedef struct fs_ex_init {
    fs_fieldref field; /* a command element */
    double value;
} fs_ex_init;

typedef struct fs_exercise {
    char name[FS_EX_NAME];
    char title[FS_EX_TEXT];
    char machine[FS_EX_NAME];
    const fs_model *model;
    /* params, terrain and initial.params merged: one JSON object of
     * catalog overrides (catalog.h), malloc'ed. */
    char *params_json;
    fs_ex_init init[FS_EX_MAX_INIT]; /* initial.command */
    unsigned n_init;
    fs_ex_task task;
    double time_limit_s;
    double base_score;
    /* The cycle of the passes: a rising edge of cycle_field > cycle_above
     * is one pass; load_field is the payload at that edge. */
    int has_cycle;
    fs_fieldref cycle_field, load_field;
    double cycle_above;
    fs_ex_metric metrics[FS_EX_MAX_METRICS];
    unsigned n_metrics;
    fs_ex_rule rules[FS_EX_MAX_RULES];
    unsigned n_rules;
} fs_exercise;

/* Parse and validate an exercise from a JSON document. Returns 0, or -1
 * with "path: reason" in err (ex is then freed and zeroed). */
int fs_exercise_parse(const json_t *doc, fs_exercise *ex, char *err, size_t errlen);
/* The same from a file (a JSON syntax error names line and column). */
int fs_exercise_load(const char *path, fs_exercise *ex, char *err, size_t errlen);
void fs_exercise_free(fs_exercise *ex);

/* The params of the exercise's instance (catalog rules); malloc'ed, or
 * NULL with the reason in err. */
void *fs_exercise_params(const fs_exercise *ex, char *err, size_t errlen);
/* The command the instance starts under: the model's neutral command of
 * params, with initial.command applied. command: model->command_size. */
void fs_exercise_start_command(const fs_exercise *ex, const void *params, void *command);

/* Names for docs, errors and reports. */
const char *fs_metric_kind_name(fs_metric_kind k);
const char *fs_trigger_kind_name(fs_trigger_kind k);
const char *fs_task_kind_name(fs_task_kind k);

#endif
