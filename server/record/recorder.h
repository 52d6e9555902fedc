/* recorder.h — record engine instances into MCAP files.
 *
 * A recording is one file holding one or more instances. Per instance it
 * holds (channel layout in docs/recording.md):
 *   /fieldsim/<id>/setup    machine, dt, params, initial state and the state
 *                           when recording began (raw blocks in base64)
 *   /fieldsim/<id>/command  every command as applied, with the step it
 *                           took effect at (fields by name + raw block)
 *   /fieldsim/<id>/state    the observation every k steps (fields by name)
 *                           and a hash of the full model state
 *   /fieldsim/<id>/event    time control: mode (pause/resume/lock-step/rtf),
 *                           step requests, resets, lease changes, errors
 * JSON messages, one JSON Schema per channel from the model's field tables.
 *
 * Threads: the engine's workers hand records to the recorder through the
 * engine's recording tap (engine.h) into one bounded single-producer queue
 * per instance; a single writer thread drains them, encodes and writes. A
 * worker never waits: when a queue is full or the disk fails the recording
 * stops with an error event and a counter; the simulation goes on.
 * Every function here is for control threads (never from an engine
 * listener or tap).
 *
 * Ownership: the recorder borrows the engine (which must outlive it); it
 * owns its files, queues and thread.
 */
#ifndef FS_RECORDER_H
#define FS_RECORDER_H

#include <stddef.h>
#include <stdint.h>

#include "engine.h"

typedef struct fs_recorder fs_recorder;

typedef struct fs_recorder_config {
    const char *dir;    /* where recordings go when no path is given; NULL = "." */
    double state_hz;    /* sample rate of /state in sim-time Hz; 0 = every step;
                           DEFAULT 50 (pass a negative value for the default) */
    int record_all;     /* nonzero: record every instance from its creation,
                           one file per instance in dir */
    size_t queue_bytes; /* per instance; 0 = two seconds of its sampled states, 64 KiB
                           .. 8 MiB (DEFAULT [P]: a 50 Hz forwarder ~0.4 MB, every
                           step at 1 kHz 8 MiB) */
    int compress;       /* nonzero: zstd chunks (DEFAULT 1) */
} fs_recorder_config;

void fs_recorder_config_default(fs_recorder_config *c);

/* Create and start the writer thread; registers an engine listener (for
 * record_all and for instances destroyed while recorded). NULL on failure
 * with the reason in err. */
fs_recorder *fs_recorder_create(fs_engine *e, const fs_recorder_config *c, char *err,
                                size_t errlen);
/* Stop every recording (files completed), stop the thread, free. NULL ok. */
void fs_recorder_destroy(fs_recorder *r);

/* Start recording `n` instances into `path` (NULL: a new file in dir named
 * after the first instance and the UTC time). state_hz < 0 = the
 * recorder's rate. Stores the recording id (> 0) and copies the path used
 * into path_out. 0, or a negative FS_* code with the reason in err
 * (FS_ENOINST, FS_EINVAL, FS_ESTATE when an instance is already recorded,
 * FS_ENOMEM, FS_EPERM for a file that cannot be created). */
int fs_recorder_start(fs_recorder *r, const fs_instance_id *ids, unsigned n, const char *path,
                      double state_hz, uint32_t *rec_id, char *path_out, size_t path_len, char *err,
                      size_t errlen);

/* The same for one instance, with a tee: tee->on_event hears every tap
 * event of the instance (engine.h: BEGIN, every STEPPED with the full
 * state, every COMMAND, ...) on the instance's worker, before the
 * recorder's own sampling, with the tap's rules (must not block, must not
 * call the engine). For a consumer that must see every step the file's
 * replay will reproduce (the live exercise scorer, server/training/live.h)
 * without a second tap. The tee must stay valid until fs_recorder_stop of
 * this recording returns or the instance is destroyed. */
int fs_recorder_start_tee(fs_recorder *r, fs_instance_id id, const char *path, double state_hz,
                          const fs_tap *tee, uint32_t *rec_id, char *path_out, size_t path_len,
                          char *err, size_t errlen);

typedef struct fs_recording_info {
    uint32_t id;
    char path[512];
    unsigned n_instances;
    fs_instance_id instances[8]; /* the first 8 */
    int active;                  /* 0 once stopped, failed or all instances gone */
    uint64_t messages, bytes, dropped;
    char error[160]; /* "" unless it stopped on an error */
} fs_recording_info;

/* Stop a recording: detach, write what is queued, complete the file.
 * Returns once the file is complete. FS_OK or FS_ENOINST (no such
 * recording); info (may be NULL) gets the final figures. */
int fs_recorder_stop(fs_recorder *r, uint32_t rec_id, fs_recording_info *info);
/* The recording an instance is in (0: none). */
uint32_t fs_recorder_find(fs_recorder *r, fs_instance_id id);
/* Fill up to cap infos of recordings (active and finished, newest last);
 * returns how many there are. */
size_t fs_recorder_list(fs_recorder *r, fs_recording_info *out, size_t cap);

/* Live replays of recordings in the directory (live_replay.h), owned by the
 * recorder so that they end with it: play file `name` (a plain file name
 * in dir; instance `source` of it, 0 = the first) into a new instance at
 * rtf. At most FS_RECORDER_MAX_REPLAYS at once (finished ones whose
 * instance was destroyed are reaped). 0 or a negative FS_* code (reason in
 * err). */
#define FS_RECORDER_MAX_REPLAYS 16
int fs_recorder_replay(fs_recorder *r, const char *name, uint32_t source, double rtf,
                       const fs_model *(*lookup)(const char *machine), fs_instance_id *id_out,
                       char *err, size_t errlen);
/* Seek a live replay (fs_live_replay_seek). FS_ENOINST: not a replay. */
int fs_recorder_replay_seek(fs_recorder *r, fs_instance_id id, uint64_t step, char *err,
                            size_t errlen);

/* The directory recordings go to (config dir, "." by default). */
const char *fs_recorder_dir(const fs_recorder *r);

typedef struct fs_recorder_stats {
    uint64_t started, active, failed; /* recordings */
    uint64_t dropped;                 /* records lost to full queues */
    uint64_t bytes;                   /* written, all recordings */
    double writer_cpu_s;              /* CPU time of the writer thread so far, s */
} fs_recorder_stats;
void fs_recorder_get_stats(fs_recorder *r, fs_recorder_stats *out);

#endif
