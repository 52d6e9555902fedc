/* record_run.h — record one instance of a model through the real engine
 * and recorder (the path fieldsimd takes), deterministically: the instance
 * is created paused, the recording starts, then each block's command is
 * sent and the block's steps are run with fs_engine_step. For tests that
 * need a recording of a simulated run with known parameters and inputs. */
#ifndef FS_RECORD_RUN_H
#define FS_RECORD_RUN_H

#include <stddef.h>
#include <stdint.h>

#include "model.h"

/* Called before each block: fill `command` (holding the previous block's
 * command) for block k. */
typedef void (*fs_record_run_command)(void *user, int block, void *command);

/* Record `blocks` blocks of `steps_per_block` steps of dt [s] of a model
 * with finalized `params` into path, states every step (state_hz 0) or at
 * state_hz. 0 or -1 (reason in err). */
int fs_record_run(const char *path, const fs_model *model, const void *params, double dt,
                  double state_hz, int blocks, uint32_t steps_per_block,
                  fs_record_run_command command, void *user, char *err, size_t errlen);

#endif
