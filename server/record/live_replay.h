/* live_replay.h — play a recording into a live engine instance, at a
 * real-time factor, observable like any other instance (an instructor's
 * debrief), with a seek to a recorded step.
 *
 * The instance is created paused from the recorded params, initial state
 * (what a reset returns to) and the state and command in force when
 * recording began; a driver thread advances it with step requests paced to
 * the wall clock and posts every recorded command at its step and every
 * reset, holding the instance's lease so nobody else commands it. States
 * are computed by the model, not copied from the file, so the instance is
 * the recording re-simulated (bit for bit, replay.h says where that ends).
 *
 * Threading: control threads; never from an engine listener. Ownership: the
 * replay owns its thread; the instance belongs to the engine (destroying it
 * ends the replay; fs_live_replay_stop destroys it if still there).
 */
#ifndef FS_LIVE_REPLAY_H
#define FS_LIVE_REPLAY_H

#include <stddef.h>
#include <stdint.h>

#include "engine.h"
#include "replay.h"

typedef struct fs_live_replay fs_live_replay;

/* Load instance `instance` (0 = the first) of the recording at path and
 * start playing it at rtf (0 = as fast as possible, else FS_RTF_MIN..MAX).
 * Stores the new instance's id. NULL on failure (reason in err). */
fs_live_replay *fs_live_replay_start(fs_engine *e, const char *path, uint32_t instance, double rtf,
                                     fs_model_lookup lookup, fs_instance_id *id_out, char *err,
                                     size_t errlen);

/* Jump to step `step` of the recording's first segment (before any reset),
 * counted as the replay instance counts its steps: 0 where the recording
 * began. Forward: re-simulated as fast as possible, then play on at the rate.
 * Backward: back to the start, then forward — only for recordings that
 * began at their initial state (recorded from creation or right after a
 * reset); others answer FS_ESTATE. FS_OK, FS_EINVAL (past the end). */
int fs_live_replay_seek(fs_live_replay *lr, uint64_t step, char *err, size_t errlen);

fs_instance_id fs_live_replay_instance(const fs_live_replay *lr);
/* Nonzero once the whole recording has been played (or the instance is gone). */
int fs_live_replay_done(const fs_live_replay *lr);

/* Stop the thread, destroy the instance if it is still there, free. */
void fs_live_replay_stop(fs_live_replay *lr);

#endif
