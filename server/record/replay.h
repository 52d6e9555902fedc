/* replay.h — re-simulate a recorded instance from its MCAP recording
 * (recorder.h) and, optionally, check that every recorded state comes out
 * bit for bit the same.
 *
 * A replay starts from the recorded params and the state and command in
 * force when recording began, applies every recorded command at the step
 * it took effect, every recorded fault at its step and every reset, and steps the model with the
 * recorded dt. Pauses, step requests, rates and lease changes decide when steps ran on the wall
 * clock, never what they computed, so they need no replaying. Determinism ends where the inputs
 * end: the same model code built the same way on the same kind of CPU (the raw params and state
 * blocks are this build's structs; their sizes are checked), and seeded noise is reproduced because
 * its seed is in the params and its generator state in the model state.
 *
 * Threading: no shared state; any thread. Ownership: everything returned is
 * owned by the caller (fs_replay_free).
 */
#ifndef FS_REPLAY_H
#define FS_REPLAY_H

#include <stddef.h>
#include <stdint.h>

#include "model.h"

typedef const fs_model *(*fs_model_lookup)(const char *machine);

/* One recorded instance, loaded: its setup and its events in order. */
typedef struct fs_replay fs_replay;

typedef struct fs_replay_report {
    uint32_t instance;
    char machine[32];
    uint64_t steps;    /* model steps re-simulated */
    uint64_t commands; /* commands applied */
    uint64_t resets;
    uint64_t faults;         /* faults injected or cleared */
    uint64_t states;         /* recorded states met */
    uint64_t states_matched; /* ... reproduced bit for bit (when checking) */
    uint64_t first_mismatch_step;
    int mismatch;  /* nonzero: some state differed (first_mismatch_step) */
    int truncated; /* the file ends without its summary (a crash) */
    double wall_s; /* time the re-simulation took */
    double sim_s;  /* simulated time it covered */
} fs_replay_report;

/* Load instance `instance` (0 = the first in the file) of the recording at
 * path. NULL on error (reason in err). */
fs_replay *fs_replay_load(const char *path, uint32_t instance, fs_model_lookup lookup, char *err,
                          size_t errlen);
void fs_replay_free(fs_replay *rp);

/* The instance ids in a recording (up to cap); returns how many. -1 on a
 * file that cannot be read (err). */
int fs_replay_instances(const char *path, uint32_t *ids, size_t cap, char *err, size_t errlen);

/* Re-simulate the whole recording; with check, compare every recorded state
 * (the full model state's hash and every observation field's exact text).
 * Returns 0 (report filled; a mismatch is reported, not an error) or -1
 * (inconsistent recording; reason in err). */
int fs_replay_run(fs_replay *rp, int check, fs_replay_report *report, char *err, size_t errlen);

/* For live replay: the model, params, the state at a recorded step and the
 * commands from there on. */
const fs_model *fs_replay_model(const fs_replay *rp);
const void *fs_replay_params(const fs_replay *rp);
double fs_replay_dt(const fs_replay *rp);

/* Walk the recording as a driver would: calls `apply` with each command at
 * its step and `reset` at each reset, in order, after `advance` brought the
 * replayed instance to that step. Used by live replay. The callbacks return
 * 0 to go on. Returns 0, -1 (err) or the callback's value. */
typedef struct fs_replay_driver {
    int (*begin)(void *user, uint64_t step, const void *state, const void *command);
    int (*advance)(void *user, uint64_t to_step);
    int (*command)(void *user, uint64_t step, const void *command);
    int (*reset)(void *user);
    void *user;
    /* A recorded fault (injected or cleared) before the step after `step`;
     * NULL: faults are not replayed (a driver that ignores them goes wrong
     * from there). */
    int (*fault)(void *user, uint64_t step, const fs_fault *fault);
} fs_replay_driver;
int fs_replay_drive(fs_replay *rp, const fs_replay_driver *d, char *err, size_t errlen);

/* The recorded blocks a live replay starts from (model->*_size bytes). */
const void *fs_replay_initial_state(const fs_replay *rp);
const void *fs_replay_begin_state(const fs_replay *rp);
const void *fs_replay_begin_command(const fs_replay *rp);
uint64_t fs_replay_begin_step(const fs_replay *rp);
/* The last recorded step of the first segment, and whether the recording
 * has a reset. */
uint64_t fs_replay_last_step(const fs_replay *rp);

#endif
