/* live.h — exercises run live on this process's engine: an instance made
 * from the exercise (params, terrain and initial command by the catalog's
 * override rules), recorded, scored as it runs, ended at the goal, the time
 * limit, an admin's stop or the instance's end, with events for the
 * trainee's station and the instructors (docs/training.md, docs/protocol.md).
 *
 * Scoring off the step path: the exercise's recording is started with a tee
 * (recorder.h, fs_recorder_start_tee), whose callback on the instance's
 * worker only copies every step's state and every applied command into a
 * bounded single-producer ring of the run; the service's own thread drains
 * the rings, observes each state (model->observe, a pure function of the
 * state, so the same bits as the worker's) and feeds the scorer (score.h)
 * with the command in force — the same records, in the same order, as the
 * offline scoring of the recording (run.h, fs_score_recording), so the two
 * give the same score bit for bit. A full ring never makes a worker wait:
 * the run ends with an error and the recording (scored offline) stands.
 *
 * Events are JSON objects, {"type": "event", "event": "exercise_...",
 * "instance": "7", "station": "bay-1" | null, ...}, queued (bounded) for
 * the transport, which routes them by "station" (fs_live_take_events).
 *
 * Threading: every function is for control threads (never from an engine
 * listener or tap); they serialise on the service's mutex, which its thread
 * holds for one pass over the rings (short: a few hundred records per
 * run). notify is called from the service's thread (and from any caller of
 * fs_live_stop) when events are queued; it must not block.
 * Ownership: the service borrows the engine and the recorder (both must
 * outlive it); it owns its runs, their exercises and their files' names.
 */
#ifndef FS_TRAINING_LIVE_H
#define FS_TRAINING_LIVE_H

#include <stddef.h>
#include <stdint.h>

#include <jansson.h>

#include "engine.h"
#include "recorder.h"

typedef struct fs_live fs_live;

/* Runs kept: running ones, and ended ones for the instructor's list (the
 * oldest ended run is forgotten first). DEFAULT [P]. */
#define FS_LIVE_MAX_RUNS  64
#define FS_LIVE_MAX_ENDED 32
/* Events waiting for the transport; beyond it score updates are dropped
 * (counted), rule firings and ends never (they are bounded by the rules). */
#define FS_LIVE_MAX_EVENTS 4096

/* exercises_dir: where exercise_start by name looks (NULL: names refused).
 * Returns NULL with the reason in err. */
fs_live *fs_live_create(fs_engine *e, fs_recorder *r, const char *exercises_dir, char *err,
                        size_t errlen);
/* Ends every running exercise ("server_stopping"), joins the thread. NULL ok. */
void fs_live_destroy(fs_live *lv);

/* Called (any thread but a worker) when events are waiting. Set once,
 * before the first start. */
void fs_live_set_notify(fs_live *lv, void (*notify)(void *ctx), void *ctx);

/* Where the exercise named `name` (letters, digits, '-', '_', '.', no
 * leading '.') is: <exercises_dir>/<name>.json. 0, or -1 with the reason. */
int fs_live_exercise_path(const fs_live *lv, const char *name, char *out, size_t cap, char *err,
                          size_t errlen);

typedef struct fs_live_started {
    fs_instance_id instance;
    char exercise[64];
    char machine[64];
    char recording[600]; /* the MCAP file */
    /* The command the instance starts under (initial.command applied):
     * where a transport's lease to the trainee starts. command_size bytes. */
    _Alignas(16) unsigned char command[FS_HOLD_MAX_COMMAND]; /* aligned: a model casts it */
    size_t command_size;
} fs_live_started;

/* Start an exercise from its JSON document (validated: errors name the
 * field) for station (NULL or "": no trainee named). Creates the instance
 * paused, starts its recording (plus <recording>.exercise.json beside it,
 * for offline scoring), applies the start command. The caller hands the
 * lease to the trainee, then calls fs_live_go. 0, or -1 with the reason in
 * err (*bad_request 1 when the exercise itself is at fault). */
int fs_live_start(fs_live *lv, const json_t *doc, const char *station, fs_live_started *out,
                  int *bad_request, char *err, size_t errlen);
/* The run of instance id starts (the instance resumes) and the
 * exercise_started event goes out. FS_OK or FS_ENOINST (no such run). */
int fs_live_go(fs_live *lv, fs_instance_id id);

/* End the run of instance id now (reason "stopped"): the instance pauses,
 * every step it took is scored, the lease ends (the machine holds), the
 * recording is completed. *result (may be NULL) gets the result (owned by
 * the caller). FS_OK, FS_ENOINST (no running exercise on it). */
int fs_live_stop(fs_live *lv, fs_instance_id id, json_t **result);

/* Running and ended runs (docs/protocol.md, exercise_list). New reference. */
json_t *fs_live_list(fs_live *lv);

/* Whether instance id runs an exercise now (1) and for which station
 * (copied into station, "" if none). */
int fs_live_station_of(fs_live *lv, fs_instance_id id, char *station, size_t cap);

/* The queued events in order (a JSON array, NULL if none); the caller owns it. */
json_t *fs_live_take_events(fs_live *lv);

#endif
